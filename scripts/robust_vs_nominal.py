"""The nominal and the robust optimum side by side: jump height against battery voltage (issue 11, item 3).

Usage:
    PYTHONPATH=src python scripts/robust_vs_nominal.py [--robot paw-light-drive] [--optimizer auto]
        [--objective clearance] [--budget 250] [--robust 8] [--robust-stat q10] [--seed 0]
        [--voltages 36.5:38.5:9] [--bounds table|wide] [--workers 2] [--out docs/figures/optimization]

Runs two studies with the same optimizer, objective, budget and seed (stored in OUT/robust_vs_nominal.db,
resumed when rerun): the nominal one (each candidate jumps once, at the scenario's battery voltage) and
the robust one (each candidate under ``--robust`` perturbed conditions, the sampler of ``pawjump robustness``:
battery U(36.5, 38.5) V, the robot's uncertain values x U(0.99, 1.01); ``--robust-stat`` of them is
optimized). Then it jumps both optima on the nominal robot at each battery voltage of the sweep and writes
``robust_vs_nominal.png`` (crossing height and clearance against voltage) and ``robust_vs_nominal.json``,
and prints each optimum's nominal height, worst case over the sweep and their ratio (issue 11 asks the
robust optimum's worst case to be at least 0.85x its nominal height).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from pawjump.study import store
from pawjump.optimize import OptimizerSettings, StopRules, default_space
from pawjump.optimize.evaluators import make_evaluator
from pawjump.optimize.objectives import SimulationObjective
from pawjump.optimize.optuna_samplers import quiet_optuna
from pawjump.optimize.plan import RunPlan, Scoring, run_study
from pawjump.parameters import JumpParams, wide_bounds
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import Scenario, simulate


def parse_voltages(text: str) -> list[float]:
    """LOW:HIGH:N -> N voltages from LOW to HIGH (V)."""
    try:
        low, high, n = text.split(":")
        values = list(np.linspace(float(low), float(high), int(n)))
    except ValueError:
        raise SystemExit(f"--voltages: expected LOW:HIGH:N, got {text!r}") from None
    if len(values) < 2 or not 0 < values[0] <= values[-1] <= 100:
        raise SystemExit(f"--voltages: need N >= 2 and 0 < LOW <= HIGH <= 100 V, got {text!r}")
    return [float(v) for v in values]


def optimum(args, robot, scoring: Scoring, url: str) -> dict[str, float]:
    """The best parameters (by the optimized value) of one study, run or resumed."""
    settings = OptimizerSettings(optimizer=args.optimizer, population=args.population, seed=args.seed,
                                 stop_rules=StopRules(generations=None))
    objective = scoring.wrap(SimulationObjective(robot=robot), robot=robot)
    tag = "nominal" if scoring.robust_n is None else f"robust{scoring.robust_n}-{scoring.robust_stat}"
    name = f"{robot.name}-{args.optimizer}-{scoring.objective}-{tag}-seed{args.seed}-{args.budget}"
    space = default_space() if args.bounds == "table" else default_space().with_bounds(wide_bounds())
    name += "" if args.bounds == "table" else "-wide"
    plan = RunPlan(settings, space, objective, url, name, args.budget, scoring=scoring)
    evaluator = make_evaluator(objective, workers=args.workers)
    try:
        with quiet_optuna():
            result = run_study(plan, evaluator, resume=store.study_exists(url, name))
    finally:
        evaluator.close()
    print(f"{tag}: best {scoring.metric_name} {1e3 * result.best_height_m:.1f} mm after {result.evaluations} "
          f"evaluations (study {name!r})", flush=True)
    return dict(result.best_params)


def sweep(params: dict[str, float], robot, voltages: list[float]) -> dict[str, list[float]]:
    jump = JumpParams.from_mapping(params)
    results = [simulate(jump, robot=robot, scenario=Scenario(battery_voltage_v=v), keep_trace=False) for v in voltages]
    return {"jump_height_m": [0.0 if r.failed else float(r.jump_height_m) for r in results],
            "step_clearance_m": [0.0 if r.failed else float(r.metrics.get("step_clearance_m") or 0.0) for r in results]}


def summary(curve: dict[str, list[float]], nominal_v: float, voltages: list[float]) -> dict[str, float]:
    heights = np.asarray(curve["jump_height_m"])
    nominal = float(heights[int(np.argmin(np.abs(np.asarray(voltages) - nominal_v)))])
    worst = float(heights.min())
    return {"nominal_height_m": nominal, "worst_height_m": worst, "worst_over_nominal": worst / nominal if nominal else 0.0}


def plot(curves: dict[str, dict[str, list[float]]], voltages: list[float], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharex=True)
    for (label, curve), style in zip(curves.items(), ("o-", "s--")):
        axes[0].plot(voltages, 1e3 * np.asarray(curve["jump_height_m"]), style, label=label)
        axes[1].plot(voltages, 1e3 * np.asarray(curve["step_clearance_m"]), style, label=label)
    axes[0].set_ylabel("crossing height jump_height_m (mm)")
    axes[1].set_ylabel("step clearance (mm)")
    for ax in axes:
        ax.set_xlabel("battery voltage (V)")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="paw-light-drive")
    parser.add_argument("--optimizer", default="auto")
    parser.add_argument("--objective", default="clearance", choices=("crossing", "clearance"))
    parser.add_argument("--budget", type=int, default=250)
    parser.add_argument("--population", type=int, default=10)
    parser.add_argument("--robust", type=int, default=8)
    parser.add_argument("--robust-stat", default="q10", choices=("mean", "q10"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--voltages", default="36.5:38.5:9")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--bounds", choices=("table", "wide"), default="wide")
    parser.add_argument("--out", type=Path, default=Path("docs/figures/optimization"))
    args = parser.parse_args(argv)
    voltages = parse_voltages(args.voltages)
    args.out.mkdir(parents=True, exist_ok=True)
    url = f"sqlite:///{(args.out / 'robust_vs_nominal.db').resolve()}"
    robot = load_robot(args.robot)
    nominal_v = Scenario().battery_voltage_v or robot.battery_voltage_v
    nominal = optimum(args, robot, Scoring(args.objective), url)
    robust = optimum(args, robot, Scoring(args.objective, args.robust, args.robust_stat, args.seed), url)
    curves = {"nominal optimum": sweep(nominal, robot, voltages),
              f"robust optimum ({args.robust_stat} of {args.robust} conditions)": sweep(robust, robot, voltages)}
    summaries = {label: summary(c, nominal_v, voltages) for label, c in curves.items()}
    title = (f"{robot.name}: {args.optimizer} on {args.objective}, {args.bounds} bounds, {args.budget} evaluations, seed {args.seed}; "
             f"nominal battery {nominal_v:g} V")
    plot(curves, voltages, args.out / "robust_vs_nominal.png", title)
    payload = {"robot": robot.name, "optimizer": args.optimizer, "objective": args.objective, "budget": args.budget, "bounds": args.bounds,
               "seed": args.seed, "robust": args.robust, "robust_stat": args.robust_stat, "voltages_v": voltages,
               "nominal_battery_v": nominal_v, "params": {"nominal": nominal, "robust": robust},
               "curves": curves, "summary": summaries}
    (args.out / "robust_vs_nominal.json").write_text(json.dumps(payload, indent=2))
    print("| optimum | height at the nominal battery (mm) | worst over 36.5-38.5 V (mm) | worst / nominal |")
    print("|---|---|---|---|")
    for label, s in summaries.items():
        print(f"| {label} | {1e3 * s['nominal_height_m']:.1f} | {1e3 * s['worst_height_m']:.1f} | {s['worst_over_nominal']:.2f} |")
    print(f"wrote {args.out / 'robust_vs_nominal.png'} and .json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
