"""Benchmark of the optimizers (issues 4 and 11): every optimizer on equal evaluation budgets.

Usage:
    python bench/optimizers.py [--budget 1500] [--seeds 5] [--population 30] [--workers 2]
                               [--optimizers ga,cmaes,...] [--function simulation|synthetic]
                               [--robot paw-light-drive] [--target-seed 1] [--bounds table|wide]
                               [--plot FILE.png] [--out bench/out/optimizers]

An optimizer entry is NAME or NAME:OBJECTIVE (crossing, the default, or clearance); the default list is
every optimizer (``OPTIMIZER_NAMES``: the GA, CMA-ES, TPE, the scikit-learn GP, Optuna's GPSampler,
IPOP-CMA-ES, ``auto`` and pycma's lq-CMA-ES), the continuous ones (GPSampler, auto, lq-CMA-ES) on the
clearance. Every curve is the best crossing height (jump_height_m) evaluated so far, whatever is optimized,
counted per trial from the store (a trial's position in its study). ``--target-seed S`` also runs the
default thesis GA (population 30, 50 generations, crossing) with seed S and reports the evaluations each
optimizer needs to reach its final best height (issue 11's target: the median over seeds within 250).

Runs every optimizer from the manual seed (Table 5.3) for ``--budget`` evaluations with seeds 0..N-1 on
the co-simulation (default) and prints: the machine; per optimizer the median and spread (min-max over
seeds) of the best height after 100, 250, 500, 1000 and 1500 evaluations; and the evaluations each needs
to reach the GA's final median height. Every run is a study in ``OUT/optimizers.db`` (rerunning resumes
unfinished runs), and the best-vs-evaluations curves go to ``OUT/curves.csv``. The markdown table it
prints is what docs/benchmarks.md records. ``--objective synthetic`` runs it on a bowl with a known
maximum (a smoke test of the script, not a result).

The full run (4 optimizers x 5 seeds x 1500 jumps = 30,000 jumps) takes roughly 10-20 minutes on the
project's 2-core machine; the caller runs it and records the table.
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import sys
import time
from pathlib import Path

from pawjump.study import store
from pawjump.optimize import OPTIMIZER_NAMES, OptimizerSettings, StopRules, default_space
from pawjump.optimize import driver
from pawjump.optimize.evaluators import make_evaluator
from pawjump.optimize.objectives import SimulationObjective
from pawjump.optimize.plan import RunPlan, Scoring, run_study
from pawjump.optimize.optuna_samplers import quiet_optuna
from pawjump.optimize.synthetic import Terraced

sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parent))
from _machine import machine  # noqa: E402

CHECKPOINTS = (100, 250, 500, 1000, 1500)
# the optimizers that search the continuous clearance by default (the rest the thesis's crossing)
ON_CLEARANCE = ("optuna-gp", "auto", "lq-cmaes")
DEFAULT_OPTIMIZERS = ",".join(f"{n}:clearance" if n in ON_CLEARANCE else n for n in OPTIMIZER_NAMES)


def best_curve(url: str, study_name: str) -> list[tuple[int, float]]:
    """(evaluations, best crossing height so far, whatever is optimized) after each trial of the study,
    in trial order (failed trials count 0 m)."""
    heights = store.trials_dataframe(url, study_name).sort_values("number")["jump_height_m"].fillna(0.0)
    best, curve = 0.0, []
    for n, h in enumerate(heights, start=1):
        best = max(best, float(h))
        curve.append((n, best))
    return curve


def load_average() -> str:
    try:
        return " ".join(f"{v:.1f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def best_at(curve: list[tuple[int, float]], evaluations: int) -> float:
    heights = [h for n, h in curve if n <= evaluations]
    return heights[-1] if heights else 0.0


def evaluations_to_reach(curve: list[tuple[int, float]], height: float) -> int | None:
    return next((n for n, h in curve if h >= height), None)


def run_one(entry: str, seed: int, *, budget: int | None, population: int, evaluator, url: str, tag: str = "",
            generations: int | None = None, space=None) -> tuple[driver.RunResult, str]:
    """Run (or resume) one optimizer entry; the result and its study's name."""
    name, _, objective = entry.partition(":")
    scoring = Scoring(objective or "crossing")
    space = space or default_space()
    settings = OptimizerSettings(optimizer=name, population=population, seed=seed, stop_rules=StopRules(generations=generations))
    if name == "auto":
        from pawjump.optimize import auto

        tag += "" if auto.RECIPE == "sobol-cma" else f"-{auto.RECIPE}"
    study = f"bench{tag}-{name}-{scoring.objective}-seed{seed}-pop{population}" + (f"-gen{generations}" if generations else "")
    plan = RunPlan(settings, space, scoring.wrap(evaluator.objective), url, study, budget, scoring=scoring)
    inner = evaluator.objective
    evaluator.objective = plan.objective
    try:
        return run_study(plan, evaluator, resume=store.study_exists(url, plan.study_name)), study
    finally:
        evaluator.objective = inner


def spread(values: list[float]) -> str:
    return f"{1e3 * statistics.median(values):.1f} ({1e3 * min(values):.1f}-{1e3 * max(values):.1f})"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--budget", type=int, default=1500)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--population", type=int, default=30)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--optimizers", default=DEFAULT_OPTIMIZERS)
    parser.add_argument("--function", "--objective", choices=("simulation", "synthetic"), default="simulation")
    parser.add_argument("--robot", default=None, help="robot name or TOML file (default: the PAW)")
    parser.add_argument("--target-seed", type=int, default=None)
    parser.add_argument("--auto-recipe", default=None, help="auto's recipe (pawjump.optimize.auto.RECIPES), default its RECIPE")
    parser.add_argument("--bounds", choices=("table", "wide"), default="table",
                        help="the optimizers' box: Table 5.4 or parameters.WIDE_BOUNDS (the target GA keeps Table 5.4)")
    parser.add_argument("--plot", type=Path, default=None, help="write the median curves to this PNG")
    parser.add_argument("--out", type=Path, default=Path("bench/out/optimizers"))
    args = parser.parse_args(argv)

    names = [n.strip() for n in args.optimizers.split(",") if n.strip()]
    if args.auto_recipe is not None:
        from pawjump.optimize import auto

        if args.auto_recipe not in auto.RECIPES:
            parser.error(f"--auto-recipe: unknown {args.auto_recipe!r}; allowed: {', '.join(auto.RECIPES)}")
        auto.RECIPE = args.auto_recipe
    args.out.mkdir(parents=True, exist_ok=True)
    url = f"sqlite:///{(args.out / 'optimizers.db').resolve()}"
    from pawjump.robot.spec import load_robot

    from pawjump.parameters import wide_bounds

    robot = load_robot(args.robot)
    space = default_space() if args.bounds == "table" else default_space().with_bounds(wide_bounds())
    objective = SimulationObjective(robot=robot) if args.function == "simulation" else Terraced.in_space(default_space())
    print(f"machine: {machine()}; load average (1, 5, 15 min) at the start: {load_average()}")
    print(f"function: {args.function} on {robot.name}, {args.bounds} bounds; budget {args.budget} evaluations, seeds 0-{args.seeds - 1}, "
          f"population (batch) {args.population}, {args.workers} workers; store {url}")
    curves: dict[str, list[list[tuple[int, float]]]] = {}
    times: dict[str, list[float]] = {}
    evaluator = make_evaluator(objective, workers=args.workers)
    target = None
    try:
        with quiet_optuna():
            if args.target_seed is not None:
                start = time.perf_counter()
                ga, study = run_one("ga", args.target_seed, budget=None, population=30, evaluator=evaluator, url=url,
                                    generations=50)
                target = ga.best_jump_height_m
                print(f"target: default thesis GA (seed {args.target_seed}, 50 generations): best {1e3 * target:.1f} mm "
                      f"after {ga.evaluations} evaluations, first reached at "
                      f"{evaluations_to_reach(best_curve(url, study), target)} ({time.perf_counter() - start:.0f} s)", flush=True)
            for name in names:
                for seed in range(args.seeds):
                    start = time.perf_counter()
                    result, study = run_one(name, seed, budget=args.budget, population=args.population,
                                            evaluator=evaluator, url=url, space=space,
                                            tag="" if args.bounds == "table" else "-wide")
                    elapsed = time.perf_counter() - start
                    curve = best_curve(url, study)[:args.budget]
                    curves.setdefault(name, []).append(curve)
                    times.setdefault(name, []).append(elapsed)
                    print(f"  {name} seed {seed}: best crossing {1e3 * result.best_jump_height_m:.1f} mm (best told value "
                          f"{1e3 * result.best_height_m:.1f} mm) after {result.evaluations} "
                          f"evaluations ({result.new_evaluations} new) in {elapsed:.0f} s "
                          f"[ask+tell {result.timings.ask_s + result.timings.tell_s:.1f} s]"
                          + ("" if target is None else f"; reaches the target at {evaluations_to_reach(curve, target)}"),
                          flush=True)
    finally:
        evaluator.close()
    write_curves(args.out / "curves.csv", curves)
    print_table(curves, times, args.budget, target)
    print(f"\nload average (1, 5, 15 min) at the end: {load_average()}")
    if args.plot is not None:
        plot_curves(args.plot, curves, args.budget, target, title=f"{robot.name}, {args.bounds} bounds")
    return 0


def write_curves(path: Path, curves: dict[str, list[list[tuple[int, float]]]]) -> None:
    """The best-so-far step curves: a row where the best changes, and the last evaluation of each run."""
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["optimizer", "seed", "evaluations", "best_height_m"])
        for name, runs in curves.items():
            for seed, curve in enumerate(runs):
                steps = [(n, h) for i, (n, h) in enumerate(curve) if i == 0 or h != curve[i - 1][1] or i == len(curve) - 1]
                writer.writerows([name, seed, n, h] for n, h in steps)


def read_curves(path: Path) -> dict[str, list[list[tuple[int, float]]]]:
    """What :func:`write_curves` wrote (step curves; :func:`best_at` reads them as they are)."""
    curves: dict[str, dict[int, list[tuple[int, float]]]] = {}
    with path.open(newline="") as handle:
        for row in csv.DictReader(handle):
            curves.setdefault(row["optimizer"], {}).setdefault(int(row["seed"]), []).append(
                (int(row["evaluations"]), float(row["best_height_m"])))
    return {name: [runs[s] for s in sorted(runs)] for name, runs in curves.items()}


def print_table(curves: dict[str, list[list[tuple[int, float]]]], times: dict[str, list[float]], budget: int,
                target: float | None = None) -> None:
    checkpoints = [c for c in CHECKPOINTS if c <= budget] or [budget]
    label = "default GA's final best"
    if target is None and "ga" in curves:
        target, label = statistics.median(best_at(c, budget) for c in curves["ga"]), "GA's final median"
    header = ["optimizer", *[f"best @ {c} (mm)" for c in checkpoints],
              f"evals to {label} ({'-' if target is None else f'{1e3 * target:.1f} mm'})", "wall per run (s)"]
    print()
    print("median (min-max) over seeds of the best height after N evaluations")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for name, runs in curves.items():
        cells = [name, *[spread([best_at(c, n) for c in runs]) for n in checkpoints]]
        if target is None:
            cells.append("-")
        else:
            median, hits = median_evaluations_to(runs, target)
            cells.append(f"{median:.0f} ({hits}/{len(runs)} seeds)" if median != float("inf") else f"> {budget} ({hits}/{len(runs)} seeds)")
        cells.append(f"{statistics.median(times[name]):.0f}")
        print("| " + " | ".join(cells) + " |")
    if target is not None:
        median, name = min((median_evaluations_to(runs, target)[0], name) for name, runs in curves.items())
        print(f"\nfewest evaluations to the GA's final median height (median over seeds, unreached = never): "
              f"{name} ({median:.0f})" if median != float("inf") else "\nno optimizer's median seed reached it")


def plot_curves(path: Path, curves: dict[str, list[list[tuple[int, float]]]], budget: int,
                target: float | None, *, title: str) -> None:
    """The median over seeds (line) and its range (band) of the best crossing height vs evaluations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = list(range(1, budget + 1))
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for name, runs in curves.items():
        heights = [[1e3 * best_at(c, k) for k in n] for c in runs]
        columns = list(zip(*heights))
        line, = ax.plot(n, [statistics.median(col) for col in columns], label=name)
        ax.fill_between(n, [min(col) for col in columns], [max(col) for col in columns], color=line.get_color(),
                        alpha=0.12, linewidth=0)
    if target is not None:
        ax.axhline(1e3 * target, color="k", linestyle="--", linewidth=1, label="default GA's final best")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best jump_height_m so far (mm)")
    ax.set_title(f"median and range over seeds: {title}")
    # the optimizers differ near the target: show from 80 % of it (a curve below is a failed search)
    ax.set_ylim(bottom=0.8e3 * target if target is not None else max(0.0, ax.get_ylim()[0]))
    ax.legend(fontsize=8, loc="lower right", ncol=2)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def median_evaluations_to(runs: list[list[tuple[int, float]]], height: float) -> tuple[float, int]:
    """(median over seeds of the evaluations needed to reach ``height``, unreached counted as never; seeds that did)."""
    reached = [evaluations_to_reach(c, height) for c in runs]
    return statistics.median(float("inf") if r is None else float(r) for r in reached), sum(r is not None for r in reached)

if __name__ == "__main__":
    sys.exit(main())
