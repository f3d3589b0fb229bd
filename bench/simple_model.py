"""Benchmark of the simple model (issue 3, item 9): one solve < 5 ms, the 5625-run grid < 60 s on 2 cores.

Usage: python bench/simple_model.py [--repeats N] [--workers N] [--skip-grid] [--out DIR]
Prints the machine, the single-solve time at default tolerances (median of N), the default run's
takeoff and energy balance, and the full Table 4.7 factorial sweep's wall time. With --out it also
writes the sweep's runs.csv, trends.md and Figures 4.3-4.6 there.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import scipy

from pawjump.simple import SolveOptions, solve_stance
from pawjump.simple.sweep import build_grid, run_sweep, write_runs


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"{cpu}; {os.cpu_count()} CPUs; load {load:.2f}; Python {platform.python_version()}, "
            f"NumPy {np.__version__}, SciPy {scipy.__version__}")


def bench_single(repeats: int) -> None:
    solve_stance()  # warm up
    times, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = solve_stance()
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    opts = SolveOptions()
    median = statistics.median(times)
    print(f"single solve ({opts.method}, rtol {opts.rtol:g}, atol {opts.atol:g}, {result.n_steps} steps): wall median "
          f"{1e3 * median:.2f} ms, min {1e3 * min(times):.2f} ms; CPU mean {1e3 * statistics.fmean(cpu):.2f} ms "
          f"over {repeats} -> {'MET' if median < 5e-3 else 'NOT MET'} (< 5 ms wall median)")
    print(f"Table 4.2/4.3 default: event {result.takeoff_event}, t {result.takeoff_time_s:.5f} s, "
          f"v {result.takeoff_velocity_m_s:.5f} m/s, angle {result.takeoff_angle_rad:.5f} rad "
          f"({np.degrees(result.takeoff_angle_rad):.2f} deg), min N {result.min_normal_force_n:.2f} N, "
          f"peak |Fx/N| {result.peak_friction_ratio:.3f}, peak hip torque {result.peak_hip_torque_nm:.3f} N m, "
          f"hip work {result.hip_work_j:.5f} J")
    print(f"energy balance at default tolerances: error {result.energy_balance_error_j:.3e} J, "
          f"relative {result.energy_balance_relative:.3e}")
    tight = solve_stance(options=SolveOptions(rtol=1e-10, atol=1e-13))
    print(f"converged (rtol 1e-10): v {tight.takeoff_velocity_m_s:.7f} m/s, angle {tight.takeoff_angle_rad:.7f} rad, "
          f"energy relative {tight.energy_balance_relative:.2e}")


def bench_grid(workers: int, out: Path | None) -> None:
    points = build_grid()
    start = time.perf_counter()
    runs = run_sweep(points, workers=workers)
    wall = time.perf_counter() - start
    print(f"full Table 4.7 grid: {len(runs)} runs in {wall:.1f} s with {workers} workers "
          f"({1e3 * wall / len(runs):.2f} ms/run) -> {'MET' if wall < 60 else 'NOT MET'} (< 60 s)")
    took = runs[runs["took_off"]]
    print(f"events: {runs['takeoff_event'].value_counts().to_dict()}; took off {len(took)}, upward "
          f"{int(took['upward'].sum())}, descending {int((~took['upward']).sum())}; worst energy balance "
          f"{took['energy_balance_relative'].max():.2e}")
    if out is not None:
        from pawjump.simple.figures import write_figures
        from pawjump.simple.trends import trends_markdown, trends_table

        out.mkdir(parents=True, exist_ok=True)
        write_runs(runs, out / "runs.csv")
        table = trends_table(runs)
        table.to_csv(out / "trends.csv", index=False)
        (out / "trends.md").write_text(trends_markdown(table))
        written = write_figures(runs, out)
        print(f"wrote runs.csv, trends.md and {len(written)} figures to {out}")
        for w in written:
            print(w.line())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--skip-grid", action="store_true")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    bench_single(args.repeats)
    if not args.skip_grid:
        bench_grid(args.workers, args.out)


if __name__ == "__main__":
    main()
