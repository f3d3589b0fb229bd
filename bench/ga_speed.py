"""Speed of the default GA (issue 4, item 10): under 45 s wall for the thesis's 1500 jumps on the 2-core
machine, with optimizer and store overhead under 10% of simulation time.

Usage:
    python bench/ga_speed.py [--workers 2] [--population 30] [--generations 50]
                             [--survivors keep|reevaluate] [--objective simulation|synthetic]

Runs the GA from the manual seed on the co-simulation with the default SQLite store (a fresh temporary
file) and prints the machine, jumps simulated, wall time, and where the time went: evaluation (the
workers, as seen by the driver), the workers' own simulation time per jump, and the overhead of the
optimizer (ask + tell) and of the store, as a share of the evaluation wall time (the stricter measure)
and of the workers' summed simulation time. The default ``--survivors reevaluate`` evaluates the whole
population every generation: the thesis's 30 x 50 = 1500 jumps, the issue's target; ``--survivors keep``
is what ``pawjump optimize`` does (survivors keep their heights; the model is deterministic), about half
as many jumps. The caller runs it on the calibrated model and records the figures in docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from pawjump.optimize import OptimizerSettings, StopRules, default_space
from pawjump.optimize.evaluators import make_evaluator
from pawjump.optimize.objectives import SimulationObjective
from pawjump.optimize.plan import RunPlan, run_study
from pawjump.optimize.synthetic import Bowl

sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parent))
from _machine import machine  # noqa: E402

WALL_TARGET_S = 45.0
OVERHEAD_TARGET = 0.10


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--population", type=int, default=30)
    parser.add_argument("--generations", type=int, default=50)
    parser.add_argument("--survivors", choices=("keep", "reevaluate"), default="reevaluate")
    parser.add_argument("--objective", choices=("simulation", "synthetic"), default="simulation")
    parser.add_argument("--delay", type=float, default=0.0, help="synthetic: seconds per evaluation")
    args = parser.parse_args(argv)

    space = default_space()
    objective = SimulationObjective() if args.objective == "simulation" else Bowl.in_space(space, delay_s=args.delay)
    settings = OptimizerSettings(optimizer="ga", population=args.population, seed=0,
                                 reevaluate_survivors=args.survivors == "reevaluate",
                                 stop_rules=StopRules(generations=args.generations))
    print(f"machine: {machine()}")
    print(f"objective: {args.objective}; GA population {args.population}, {args.generations} generations, "
          f"survivors {args.survivors}, {args.workers} workers")
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'ga_speed.db'}"
        plan = RunPlan(settings, space, objective, url, "ga-speed")
        evaluator = make_evaluator(objective, workers=args.workers)
        try:
            warm_start = time.perf_counter()
            evaluator.evaluate([space.mapping(space.lower + 0.5 * (space.upper - space.lower))] * max(args.workers, 1))
            warm = time.perf_counter() - warm_start
            result = run_study(plan, evaluator, resume=False)
        finally:
            evaluator.close()
    t = result.timings
    jumps = result.new_evaluations
    per_jump = result.simulated_s / max(jumps, 1)
    overhead = (t.ask_s + t.tell_s + t.store_s) / max(t.evaluate_s, 1e-9)
    print(f"worker start-up and first jump (not counted): {warm:.1f} s")
    print(f"jumps simulated: {jumps}; best height {1e3 * result.best_height_m:.1f} mm")
    print(f"wall time: {t.total_s:.1f} s (target < {WALL_TARGET_S:.0f} s for 1500 jumps) -> "
          f"{1500 * t.total_s / max(jumps, 1):.1f} s per 1500 jumps")
    print(f"evaluation (driver waiting on workers): {t.evaluate_s:.1f} s; workers' time per jump {1e3 * per_jump:.1f} ms "
          f"({result.simulated_s:.1f} s in all, {result.simulated_s / max(t.evaluate_s, 1e-9):.2f} workers busy on average)")
    print(f"optimizer ask {t.ask_s:.3f} s + tell {t.tell_s:.3f} s; store {t.store_s:.3f} s "
          f"({1e3 * t.store_s / max(jumps, 1):.2f} ms per trial)")
    print(f"overhead / evaluation wall time: {100 * overhead:.1f}% (target < {100 * OVERHEAD_TARGET:.0f}%); "
          f"/ summed simulation time: {100 * (t.ask_s + t.tell_s + t.store_s) / max(result.simulated_s, 1e-9):.1f}%")
    ok = overhead < OVERHEAD_TARGET and 1500 * t.total_s / max(jumps, 1) < WALL_TARGET_S
    print("PASS" if ok else "FAIL")
    return 0


if __name__ == "__main__":
    sys.exit(main())
