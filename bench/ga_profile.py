"""Where a GA's wall time goes (issue 25 item 1): start-up, the jump's parts, the store, the optimizer, idle cores.

    python bench/ga_profile.py [--generations 5] [--population 30] [--workers 2] [--cprofile FILE]

Runs the default GA (``pawjump optimize``'s settings: the manual seed, survivors kept, the co-simulation
on the default PAW, a fresh SQLite store) in this process and accounts for every second of its wall time:

- **start-up**: this interpreter's imports of the optimizer stack and the store's creation, before the
  first generation (a ``pawjump optimize`` process pays the same, plus the CLI's parsing);
- per worker thread, the CPU time (``time.thread_time``) of each part of a jump, by wrapping the
  functions the co-simulation calls: the plant lookup, the desired profile, the static crouch, the
  kernel (`pawjump.plant.kernel.run_profile`, as the runner calls it: the numba loop around ``mj_step``; the first call also loads
  the kernels' machine code from numba's cache), the metrics on the trace, the record for the store, and
  what is left of the objective;
- on the driver's thread: the optimizer's ask and tell, the time spent waiting for the store's writer
  thread, and the wall time that thread spends in its commits (overlapped with the next generation);
- **idle**: core-seconds of the evaluation phase when a worker had nothing to do (the generation's last
  jumps, the main thread's hand-offs): workers x evaluation wall - the workers' CPU.

``--cprofile FILE`` also writes a cProfile of the driver's thread (the workers' threads are not seen by
cProfile; their parts are the table above). The figures are printed, not asserted; docs/benchmarks.md
quotes one run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

STARTED = time.perf_counter()

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine  # noqa: E402

CPU: dict[tuple[int, str], float] = defaultdict(float)
CALLS: dict[str, int] = defaultdict(int)
_LOCK = threading.Lock()


def wrapped(module, name: str, label: str) -> None:
    """Replace ``module.name`` by a wrapper adding its calls' thread CPU time to CPU[(thread, label)]."""
    inner = getattr(module, name)

    def timed(*args, **kwargs):
        t0 = time.thread_time()
        try:
            return inner(*args, **kwargs)
        finally:
            spent = time.thread_time() - t0
            with _LOCK:
                CPU[(threading.get_ident(), label)] += spent
                CALLS[label] += 1

    setattr(module, name, timed)


def instrument() -> None:
    from pawjump.optimize import evaluators, objectives
    from pawjump.runs import jump as S
    from pawjump.runs import runner

    wrapped(S, "plant_for", "plant lookup (one model per process)")
    wrapped(S, "running_jump", "desired profile")
    wrapped(S, "static_crouch", "static crouch pose")
    wrapped(runner, "run_profile", "kernel (numba loop + mj_step)")
    wrapped(S, "jump_metrics", "metrics")
    wrapped(S, "crossing_and_obstacle_metrics", "metrics")
    wrapped(objectives, "record_from_result", "record for the store")
    wrapped(evaluators, "run_chunk", "objective (whole task)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generations", type=int, default=5)
    ap.add_argument("--population", type=int, default=30)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cprofile", type=Path, default=None)
    args = ap.parse_args(argv)

    from pawjump.optimize import OptimizerSettings, StopRules, default_space
    from pawjump.optimize.evaluators import make_evaluator
    from pawjump.optimize.objectives import SimulationObjective
    from pawjump.optimize.plan import RunPlan, run_study
    from pawjump.study import store

    instrument()
    space, objective = default_space(), SimulationObjective()
    settings = OptimizerSettings(optimizer="ga", population=args.population, seed=2,
                                 stop_rules=StopRules(generations=args.generations))
    per_generation: list[tuple[float, float]] = []   # (time at its end, the workers' task CPU so far)

    def on_generation(summary) -> None:
        per_generation.append((time.perf_counter(), sum(v for (_, k), v in CPU.items() if k == "objective (whole task)")))

    with tempfile.TemporaryDirectory() as tmp:
        plan = RunPlan(settings, space, objective, f"sqlite:///{Path(tmp) / 'profile.db'}", "profile")
        storage = store.open_storage(plan.storage_url)
        evaluator = make_evaluator(objective, workers=args.workers)
        ready = time.perf_counter()
        ready_cpu = time.process_time()
        profiler = None
        if args.cprofile:
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        try:
            result = run_study(plan, evaluator, resume=False, storage=storage, on_generation=on_generation)
        finally:
            evaluator.close()
            if profiler is not None:
                profiler.disable()
                profiler.dump_stats(args.cprofile)
        done = time.perf_counter()
        run_cpu = time.process_time() - ready_cpu
    t = result.timings
    wall = done - STARTED
    startup = ready - STARTED
    main_thread = threading.main_thread().ident
    workers: dict[str, float] = defaultdict(float)
    for (thread, label), seconds in CPU.items():
        if thread != main_thread or args.workers == 0:
            workers[label] += seconds
    task = workers.pop("objective (whole task)", 0.0)
    parts = sum(workers.values())
    workers["objective, the rest (coercion, result, hand-off)"] = max(task - parts, 0.0)
    lanes = max(args.workers, 1)
    idle = max(lanes * t.evaluate_s - task, 0.0)
    print(machine())
    print(f"GA: {result.new_evaluations} jumps, {result.generations} generations, population {args.population}, "
          f"{args.workers} workers; wall {wall:.2f} s (start-up included)")
    print(f"{'part':52s} {'s':>8s} {'share of wall x lanes':>22s}")
    total_lane_s = wall * lanes

    def row(label: str, seconds: float, note: str = "") -> None:
        print(f"{label:52s} {seconds:8.2f} {100 * seconds / total_lane_s:21.1f}% {note}")

    row("start-up (imports, store creation; one lane busy)", startup * lanes,
        f"({startup:.2f} s wall)")
    for label, seconds in sorted(workers.items(), key=lambda kv: -kv[1]):
        row(f"worker CPU: {label}", seconds, f"({CALLS.get(label, 0)} calls)" if label in CALLS else "")
    row("idle worker lanes during evaluation", idle)
    serial = t.ask_s + t.tell_s + t.store_s
    row("driver: ask + tell + waiting for the store (lanes idle)", serial * lanes,
        f"(ask {t.ask_s:.3f}, tell {t.tell_s:.3f}, store wait {t.store_s:.3f} s wall)")
    rest = total_lane_s - startup * lanes - task - idle - serial * lanes
    row("the rest (first-generation hand-off, summaries, close)", max(rest, 0.0))
    print(f"store writer thread busy (wall, in its commits, overlapped with evaluation): {t.store_write_s:.2f} s")
    if per_generation:
        first_wall, first_cpu = per_generation[0][0] - ready, per_generation[0][1]
        rest_wall = per_generation[-1][0] - per_generation[0][0]
        rest_cpu = per_generation[-1][1] - first_cpu
        print(f"idle lanes: first generation {max(lanes * first_wall - first_cpu, 0):.2f} core-s of "
              f"{lanes * first_wall:.2f} (the kernels' first load from numba's cache holds one lane), the other "
              f"{len(per_generation) - 1} generations {max(lanes * rest_wall - rest_cpu, 0):.2f} of {lanes * rest_wall:.2f}")
    kernel = workers.get("kernel (numba loop + mj_step)", 0.0)
    print(f"kernel share of the workers' CPU: {100 * kernel / max(task, 1e-9):.1f} %; "
          f"mean jump {1e3 * task / max(result.new_evaluations, 1):.1f} ms of worker CPU")
    print(f"cross-check: the process's CPU over the run, every thread (time.process_time): {run_cpu:.2f} s; the workers' "
          f"task CPU above {task:.2f} s, the store's writer and the driver the rest (per-thread clocks and "
          f"the wrappers attribute; the process clock is the one to compare runs with)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
