"""Throughput at the physics floor (issue 10): every figure of docs/benchmarks.md's throughput section.

    python bench/throughput.py [--quick] [--skip-ga] [--skip-dask] [--skip-steps]

Prints the machine and its load, then, measured in the same run:
- the bare ``mj_step`` cost per step of the jump model along its own run's states (the floor) and from
  rest, contacts and constraint-solver iterations per step, and the PAW-like reference model's step
  (bench/_states.py) from rest, as a ratio;
- one jump (the default run: the whole manoeuvre) and jumps per second;
- a batch of 30 jumps on 1 and 2 threads (``simulate_many``) and the speed-up; the share of a jump's wall
  time spent holding the GIL (outside the numba kernels);
- the local optimizer workers as threads against processes (90 jumps, start-up included);
- the thesis GA (1500 jumps, ``--reevaluate-survivors``) and the default ``pawjump optimize`` (772
  jumps) wall, jumps/s, the mean simulated seconds per jump, and the ratio wall / (jumps x bare step
  cost x steps per jump / 2 cores);
- the cold-shell ``pawjump simulate --preset manual --json`` time, as a ratio to a bare
  ``import mujoco, numpy, scipy`` in the same shell;
- the ``--dask`` overhead per evaluation on a LocalCluster against local threads;
- the step-size/integrator table: cost and height difference against a 0.125 ms run, Euler and
  implicitfast at 0.25/0.5/1 ms, both presets, on the robot that jumps (paw-light-drive).

No figure here is asserted anywhere: the targets are printed beside them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import best_of, machine  # noqa: E402
from _states import PHYSICS, cpu_per_step, from_rest_per_step, recorded_states, reference_model  # noqa: E402

from pawjump.runs import jump as S   # noqa: E402
from pawjump.plant.kernel import run_profile  # noqa: E402
from pawjump.metrics.jump import jump_metrics  # noqa: E402
from pawjump.parameters import PRESETS, random_params  # noqa: E402
from pawjump.robot.spec import default_robot, load_robot  # noqa: E402
from pawjump.plant.trace import Trace  # noqa: E402

CORES = 2
# the numba kernels a jump calls with the GIL released (nogil=True): the closed loop, the wheel-path
# crossings, the profile packing and the rear-takeoff scan
NOGIL_KERNELS = ("_run_chunk", "_crossings", "_interleave", "_rear_takeoff")


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"



def bare_step(robot, params) -> tuple[float, float, float, float]:
    """(s per bare mj_step along the jump's own states, s per bare mj_step from rest, mean contacts per
    step, mean solver iterations per step): each step of the closed loop's run recorded (state, controls,
    tyre forces, warm start) and one bare step taken from each in MuJoCo's rollout (so the contacts and
    solver work are the jump's; thread CPU time, least of 5)."""
    scenario = S.Scenario()
    plant, profile, qpos0 = S.jump_setup(params, S.robot_for_scenario(robot, scenario), scenario)
    recorded = recorded_states(plant, profile, qpos0, S.jump_stop_rule(params, scenario))
    on_states = cpu_per_step(plant.model, recorded, 5)
    from_rest = from_rest_per_step(plant.model, len(recorded[0]), 5)
    model, data = plant.model, mujoco.MjData(plant.model)
    ncon, niter = [], []
    for state in recorded[0][:: max(len(recorded[0]) // 400, 1)]:
        mujoco.mj_setState(model, data, state, PHYSICS)
        mujoco.mj_step(model, data)
        ncon.append(data.ncon)
        niter.append(int(data.solver_niter[0]))
    return on_states, from_rest, float(np.mean(ncon)), float(np.mean(niter))


def gil_share(robot, sets) -> float:
    """Share of the wall time of a serial batch spent outside the nogil numba kernels (GIL held)."""
    import cProfile
    import pstats

    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    S.simulate_many(sets, robot=robot, workers=1)
    prof.disable()
    wall = time.perf_counter() - t0
    nogil = sum(v[2] for k, v in pstats.Stats(prof).stats.items() if k[2] in NOGIL_KERNELS)
    return 1.0 - nogil / wall


def ga_run(generations: int, reevaluate: bool, workers: int = 2) -> tuple[float, int, float]:
    """(wall s, jumps, mean simulated s per jump) of the default GA from the manual seed."""
    from pawjump.optimize import OptimizerSettings, StopRules, default_space
    from pawjump.optimize.evaluators import make_evaluator
    from pawjump.optimize.objectives import SimulationObjective
    from pawjump.optimize.plan import RunPlan, run_study

    space, inner, seen = default_space(), SimulationObjective(), []

    def objective(param_sets):   # local threads: the records come back here, with their metrics
        records = inner(param_sets)
        seen.extend(r.metrics.get("simulated_time_s") for r in records)
        return records

    objective.check_names = inner.check_names
    settings = OptimizerSettings(optimizer="ga", population=30, seed=0, reevaluate_survivors=reevaluate,
                                 stop_rules=StopRules(generations=generations))
    with tempfile.TemporaryDirectory() as tmp:
        plan = RunPlan(settings, space, objective, f"sqlite:///{Path(tmp) / 'bench.db'}", "bench")
        t0 = time.perf_counter()
        evaluator = make_evaluator(objective, workers=workers)
        try:
            result = run_study(plan, evaluator, resume=False)
        finally:
            evaluator.close()
        wall = time.perf_counter() - t0
    sim = [s for s in seen if s is not None]
    return wall, result.new_evaluations, float(np.mean(sim)) if sim else float("nan")


def cold_cli() -> tuple[float, float]:
    """(cold shell ``pawjump simulate --preset manual --json``, bare ``import mujoco, numpy, scipy``), s,
    least of 3 each, the numba cache warm."""
    env = dict(os.environ)
    cmd = [sys.executable, "-c", "from pawjump.cli import main; main()", "simulate", "--preset", "manual", "--json"]
    bare = [sys.executable, "-c", "import mujoco, numpy, scipy"]
    subprocess.run(cmd, env=env, capture_output=True, check=True)   # fills the numba cache once
    return min(_timed(cmd, env) for _ in range(3)), min(_timed(bare, env) for _ in range(3))


def _timed(cmd, env) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, capture_output=True, check=True)
    return time.perf_counter() - t0


def evaluators(n: int = 90) -> dict[str, float]:
    from pawjump.optimize.evaluators import make_evaluator
    from pawjump.optimize.objectives import SimulationObjective

    sets = [p.as_dict() for p in random_params(n, seed=2)]
    objective = SimulationObjective()
    out = {}
    for local, workers in (("threads", 1), ("threads", 2), ("processes", 2)):
        t0 = time.perf_counter()
        ev = make_evaluator(objective, workers=workers, local=local)
        try:
            for g in range(0, n, 30):
                ev.evaluate(sets[g:g + 30])
        finally:
            ev.close()
        out[f"{local} x{workers}"] = time.perf_counter() - t0
    return out


def dask_overhead(n: int = 60) -> tuple[float, float]:
    """(s per evaluation on a 2-worker LocalCluster, on 2 local threads), cluster start-up excluded."""
    from distributed import LocalCluster

    from pawjump.optimize.evaluators import make_evaluator
    from pawjump.optimize.objectives import SimulationObjective

    sets = [p.as_dict() for p in random_params(n, seed=3)]
    objective = SimulationObjective()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        ev = make_evaluator(objective, dask=cluster.scheduler_address)
        try:
            ev.evaluate(sets[:4])   # warm the workers
            t0 = time.perf_counter()
            ev.evaluate(sets)
            t_dask = time.perf_counter() - t0
        finally:
            ev.close()
    ev = make_evaluator(objective, workers=2)
    try:
        ev.evaluate(sets[:4])
        t0 = time.perf_counter()
        ev.evaluate(sets)
        t_local = time.perf_counter() - t0
    finally:
        ev.close()
    return t_dask / n, t_local / n


def step_table(robot) -> list[tuple[str, str, float, float, float]]:
    """(preset, integrator, step ms, ms per jump, height difference mm vs 0.125 ms Euler)."""
    rows = []
    for preset in ("manual", "optimized"):
        p = PRESETS[preset]
        ref = None
        for integrator, dt in [("euler", 0.125e-3)] + [(i, d) for i in ("euler", "implicitfast") for d in (0.25e-3, 0.5e-3, 1e-3)]:
            scenario = S.Scenario(timestep_s=dt)
            plant, profile, qpos0 = S.jump_setup(p, S.robot_for_scenario(robot, scenario), scenario)
            opt = plant.model.opt
            saved = opt.integrator
            opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
            try:
                stop = S.jump_stop_rule(p, scenario)
                cost = best_of(lambda: run_profile(plant, profile, qpos0, stop=stop), repeats=2)
                out = run_profile(plant, profile, qpos0, stop=stop)
            finally:
                opt.integrator = saved
            height = jump_metrics(Trace(out.log), plant.robot, out.energy_j, out.diverged, p.t_w,
                                  S.takeoff_deadline_s(p, scenario))[0]
            if ref is None:
                ref = height
            rows.append((preset, integrator, dt * 1e3, cost * 1e3, (height - ref) * 1e3))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-ga", action="store_true")
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--skip-steps", action="store_true")
    ap.add_argument("--quick", action="store_true", help="GA: 5 generations, scaled to the full runs")
    args = ap.parse_args(argv)
    print(f"machine: {machine()}, mujoco {mujoco.__version__}; {load()}")
    robot = default_robot()
    p = PRESETS["manual"]
    S.simulate(p)   # numba caches and the plant
    step_s, rest_s, ncon, niter = bare_step(robot, p)
    ref_s = from_rest_per_step(reference_model(robot), 2400, 5)
    print(f"bare mj_step of the jump model: {step_s * 1e6:.1f} us/step on its own run's states, "
          f"{rest_s * 1e6:.1f} from rest; {ncon:.1f} contacts, {niter:.1f} solver iterations per step (manual "
          f"preset, default PAW); reference model (bench/_states.reference_model) {ref_s * 1e6:.1f} us/step from "
          f"rest: jump model {rest_s / ref_s:.2f}x from rest (target <= 1.1), {step_s / ref_s:.2f}x on its states")
    one = best_of(lambda: S.simulate(p, keep_trace=False))
    sim_s = S.simulate(p, keep_trace=False).metrics["simulated_time_s"]
    print(f"one jump (whole manoeuvre, {sim_s:.2f} s simulated): {one * 1e3:.1f} ms -> {1 / one:.1f} jumps/s on one core")
    sets = random_params(30)
    t1 = best_of(lambda: S.simulate_many(sets, workers=1), repeats=2)
    t2 = best_of(lambda: S.simulate_many(sets, workers=2), repeats=2)
    print(f"batch of 30 jumps: 1 thread {t1:.2f} s, 2 threads {t2:.2f} s: speed-up {t1 / t2:.2f}x (target >= 1.8x); "
          f"{30 / t2:.1f} jumps/s on 2 threads")
    print(f"GIL held (outside the numba kernels): {100 * gil_share(robot, sets):.1f}% of a jump's wall time")
    ev = evaluators()
    print("optimizer local workers, 90 jumps incl. start-up: " + ", ".join(f"{k} {v:.2f} s" for k, v in ev.items()))
    cold, bare_import = cold_cli()
    print(f"cold shell `pawjump simulate --preset manual --json`: {cold:.2f} s = {cold / bare_import:.1f}x a bare "
          f"`import mujoco, numpy, scipy` ({bare_import:.2f} s; target <= 3x)")
    if not args.skip_ga:
        scale = 5 if args.quick else 50
        for name, reeval, target in (("thesis GA (--reevaluate-survivors)", True, 15.0), ("default pawjump optimize", False, 8.0)):
            wall, jumps, mean_sim = ga_run(scale, reeval)
            steps = mean_sim / S.Scenario().timestep_s
            floor = jumps * step_s * steps / CORES
            print(f"{name}: {jumps} jumps in {wall:.1f} s ({jumps / wall:.1f} jumps/s; target {target:.0f} s for the "
                  f"full run), mean {mean_sim:.3f} s simulated per jump, wall / (jumps x bare step x steps / 2 cores) "
                  f"= {wall / floor:.2f} (target <= 1.15); against the reference model's 2400 steps: "
                  f"{wall / (jumps * ref_s * 2400 / CORES):.2f}")
    if not args.skip_dask:
        d, loc = dask_overhead()
        print(f"--dask LocalCluster (2 workers): {d * 1e3:.1f} ms per evaluation vs {loc * 1e3:.1f} ms on 2 local "
              f"threads: overhead {1e3 * (d - loc):.1f} ms per evaluation")
    if not args.skip_steps:
        light = load_robot("paw-light-drive")
        print("step size and integrator (paw-light-drive; height difference vs 0.125 ms Euler):")
        print("  preset     integrator     step ms   ms/jump   dh mm")
        for preset, integ, dt, cost, dh in step_table(light):
            print(f"  {preset:10s} {integ:13s} {dt:7.3f} {cost:9.1f} {dh:+7.2f}")
    print(f"end: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
