"""CLI command ``pawjump optimize``: parse, check everything, then start the run (``optimize.plan.run_study``)
with a progress bar.

Library imports inside the command functions are lazy imports (start-up cost): ``pawjump --help``
loads no MuJoCo, numba or Optuna.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any, List, Optional

import typer

from pawjump.cli import preflight
from pawjump.cli.contract import emit
from pawjump.cli.output import print_error, print_written
from pawjump.study.urls import mask_url

OBJECTIVE_HELP = "simulation (default) or synthetic[:DELAY_S] (a bowl with a known maximum, for tests)"
FUNCTIONS = ("simulation", "synthetic")
MAX_STUDY_NAME = 512


def _split_objective(opts: dict[str, Any]) -> tuple[str, str]:
    """(what is optimized: crossing|clearance, the function evaluated: simulation|synthetic[:DELAY]).
    ``--objective simulation|synthetic[:DELAY]`` (the older, hidden use) names the function."""
    from pawjump.optimize.scoring import check_objective

    objective, function = opts["objective"], opts["function"]
    if objective is not None and objective.partition(":")[0] in FUNCTIONS:
        function, objective = objective, None
    if objective is None:   # the thesis GA (and every other) keeps the crossing; auto uses the clearance
        objective = "clearance" if opts["optimizer"] == "auto" else "crossing"
    return check_objective(objective), function


def _scoring(opts: dict[str, Any], objective: str, design):
    from pawjump.optimize.plan import Scoring
    from pawjump.optimize.space import OptimizeError

    if opts["robust"] is not None and design is not None and design.objective.design_names:
        raise OptimizeError("robust: not available with --design (the conditions perturb one robot)")
    return Scoring(objective, opts["robust"], opts["robust_stat"], robust_seed=opts["seed"],
                   height_reference=opts["height_reference"])


def _bounds(texts: List[str]) -> tuple[dict[str, tuple[float, float]], bool]:
    """``--bounds`` entries: NAME=LOWER:UPPER overrides; ``wide`` starts from parameters.WIDE_BOUNDS."""
    from pawjump.optimize.space import parse_bound
    from pawjump.parameters import wide_bounds

    wide = any(t.strip() == "wide" for t in texts)
    overrides = wide_bounds() if wide else {}
    overrides.update(dict(parse_bound(b) for b in texts if b.strip() != "wide"))
    return overrides, wide


def _parse_k(values: List[str]) -> float | dict[str, float]:
    from pawjump.optimize.space import OptimizeError

    if not values:
        return 1.0
    if len(values) == 1 and "=" not in values[0]:
        try:
            return float(values[0])
        except ValueError:
            raise OptimizeError(f"k: expected a number or NAME=K, got {values[0]!r}") from None
    out = {}
    for text in values:
        name, sep, number = text.partition("=")
        try:
            if not sep:
                raise ValueError
            out[name.strip()] = float(number)
        except ValueError:
            raise OptimizeError(f"k: expected NAME=K, got {text!r}") from None
    return out


def _objective(spec: str):
    from pawjump.optimize.objectives import SimulationObjective
    from pawjump.optimize.space import OptimizeError

    if spec == "simulation":
        return SimulationObjective()
    name, _, delay = spec.partition(":")
    if name == "synthetic":
        return ("synthetic", float(delay) if delay else 0.0)
    raise OptimizeError(f"objective: unknown {spec!r}; allowed: {OBJECTIVE_HELP}")


def _plan(opts: dict[str, Any]):
    from pawjump.optimize import OptimizerSettings, StopRules, default_space
    from pawjump.optimize.plan import RunPlan
    from pawjump.optimize.registry import check_optimizer_name
    from pawjump.optimize.space import OptimizeError, parse_bound
    from pawjump.optimize.synthetic import Bowl
    from pawjump.robot.spec import default_robot
    from pawjump.runs.jump import DEFAULT_TIMESTEP_S
    from pawjump.study.store import storage_url

    check_optimizer_name(opts["optimizer"])
    if opts["evaluations"] is not None and opts["evaluations"] < 1:
        raise OptimizeError(f"evaluations: must be at least 1, got {opts['evaluations']}")
    generations = opts["generations"]
    if generations is None and opts["evaluations"] is None:
        generations = 50
    overrides, wide = _bounds(opts["bound"])
    design = _design_plan(opts, overrides, wide)
    space = design.space if design is not None else default_space().with_bounds(overrides)
    settings = OptimizerSettings(
        optimizer=opts["optimizer"], population=opts["population"], seed=opts["seed"], start=opts["start"],
        ga_k=_parse_k(opts["k"]), ga_clip=opts["clip"], reevaluate_survivors=opts["reevaluate_survivors"],
        stop_rules=StopRules(generations=generations, goal_height_m=opts["goal_height"], patience=opts["patience"]),
        start_overrides=design.start_overrides if design is not None else None,
    )
    from pawjump.optimize.registry import make_optimizer

    make_optimizer(settings, space)  # checks k names, start preset, ... before any work
    target, function = _split_objective(opts)
    scoring = _scoring(opts, target, design)
    objective = _objective(function)
    if design is not None and not isinstance(objective, tuple):
        objective = design.objective
    if isinstance(objective, tuple):
        objective = Bowl.in_space(space, delay_s=objective[1])
        if scoring.robust_n is not None:
            raise OptimizeError("robust: needs the simulation (the conditions perturb the robot)")
        if scoring.height_reference != "tyre":
            raise OptimizeError("height-reference: hub needs the simulation (the synthetic bowl has no wheel paths)")
        objective = scoring.wrap(objective)
    else:
        robot = design.objective.base_robot if design is not None else None
        objective = scoring.wrap(objective, robot=robot)
        objective.check_names(space.names)
    prefix = "paw" if design is None else "design"
    study_name = opts["study"] or f"{prefix}-{settings.optimizer}-seed{settings.seed}"
    simulated = function == "simulation"
    robot = (design.objective.base_robot if design is not None else default_robot()) if simulated else None
    return RunPlan(settings, space, objective, storage_url(opts["storage"]), study_name, opts["evaluations"], design,
                   scoring, robot=robot, timestep_s=DEFAULT_TIMESTEP_S if simulated else None)


def _design_plan(opts: dict[str, Any], overrides: dict[str, tuple[float, float]], wide: bool = False):
    """The design run's plan, or None for a plain jump run (no --design, --robot, held variable or penalty)."""
    from pawjump.robot.design import DESIGN_NAMES, DesignError
    from pawjump.optimize import default_space
    from pawjump.optimize.objectives import TipBackPenalty
    from pawjump.optimize.plan import parse_design_names, plan_design, split_bounds
    from pawjump.robot.spec import load_robot

    names = parse_design_names(opts["design"])
    if opts["tipback_factor"] != 0.0 and not opts["penalize_tipback"]:
        raise DesignError("tipback factor: only used with --penalize-tipback")
    _, held = split_bounds(overrides)
    wanted = names or held or opts["penalize_tipback"] or opts["robot"] or any(n in DESIGN_NAMES for n in overrides)
    if wide and not wanted:
        return None
    if not wanted:
        return None
    penalty = TipBackPenalty(opts["tipback_factor"]) if opts["penalize_tipback"] else None
    return plan_design(default_space(), robot=load_robot(opts["robot"]), design_names=names,
                       overrides=overrides, penalty=penalty)


def optimize(
    optimizer: str = typer.Option("ga", "--optimizer", help="ga (thesis GA), cmaes (pycma), tpe (Optuna), gp (scikit-learn GP, Thompson sampling), optuna-gp (Optuna GPSampler, needs the gp extra), cmaes-ipop (pycma CMA-ES with IPOP restarts), lq-cmaes (pycma surrogate-assisted lq-CMA-ES, one evaluation at a time) or auto (Sobol global phase, then IPOP-CMA-ES; see docs/optimization.md)."),
    population: int = typer.Option(30, "--population", help="Individuals per generation (batch size for every optimizer)."),
    generations: Optional[int] = typer.Option(None, "--generations", help="Generations (default 50 unless --evaluations is given)."),
    evaluations: Optional[int] = typer.Option(None, "--evaluations", help="Stop once this many evaluations are stored."),
    seed: int = typer.Option(0, "--seed", help="Random seed (runs are reproducible)."),
    storage: Optional[str] = typer.Option(None, "--storage", help="SQLAlchemy URL or SQLite file [default: sqlite:///pawjump.db]."),
    study: Optional[str] = typer.Option(None, "--study", help="Study name [default: paw-OPTIMIZER-seedSEED]."),
    resume: bool = typer.Option(False, "--resume", help="Continue the study (same options as the run that started it)."),
    workers: int = typer.Option(2, "--workers", help="Local workers (0: in this process)."),
    local_workers: str = typer.Option("threads", "--local-workers",
                                      help="How local workers run: threads (no start-up) or processes (isolated)."),
    dask: Optional[str] = typer.Option(None, "--dask", help="Evaluate on the dask.distributed scheduler at ADDRESS."),
    dask_timeout: float = typer.Option(10.0, "--dask-timeout", help="Seconds to wait for the Dask scheduler."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object instead of the table."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write convergence.png and .csv to this folder."),
    goal_height: Optional[float] = typer.Option(None, "--goal-height", help="Stop once a jump reaches this height (m)."),
    patience: Optional[int] = typer.Option(None, "--patience", help="Stop after this many generations without improvement."),
    bound: List[str] = typer.Option([], "--bound", "--bounds", help="NAME=LOWER:UPPER, replaces a Table 5.4 or design bound (repeatable); LOWER = UPPER holds NAME fixed; 'wide': every jump parameter's physical limits (parameters.WIDE_BOUNDS)."),
    design: Optional[str] = typer.Option(None, "--design", help="Also optimize these design variables (section 6.3): any of d,l,k,m, comma separated."),
    robot: Optional[str] = typer.Option(None, "--robot", help="Base robot: paw, wlq-light or a TOML file (its drivetrain is held fixed); default paw."),
    penalize_tipback: bool = typer.Option(False, "--penalize-tipback", help="Multiply the height of a jump that tips back by --tipback-factor."),
    tipback_factor: float = typer.Option(0.0, "--tipback-factor", help="Height factor for a tipped-back jump under --penalize-tipback, in [0, 1)."),
    start: str = typer.Option("manual", "--start", help="Seed individual: the eight jump parameters of any preset (manual: Table 5.3, optimized: Table 5.5, physical-wide, or a behaviour preset such as paw-step70) or none."),
    k: List[str] = typer.Option([], "--k", help="GA spread: parents' distance from the mean in sigmas; K or NAME=K (repeatable)."),
    clip: bool = typer.Option(False, "--clip", help="GA: clip children to the bounds (the thesis did not)."),
    reevaluate_survivors: bool = typer.Option(False, "--reevaluate-survivors", help="GA: evaluate the whole population each generation."),
    batch_size: Optional[int] = typer.Option(None, "--batch-size", help="Individuals per worker task [default: batch / workers]."),
    objective: Optional[str] = typer.Option(None, "--objective", help="crossing (jump_height_m, the thesis metric; the default) or clearance (step_clearance_m, continuous; the default of auto); both are stored for every trial."),
    robust: Optional[int] = typer.Option(None, "--robust", help="Evaluate each candidate under N perturbed conditions (battery 36.5-38.5 V, uncertain robot values +-1 %) and optimize --robust-stat of them."),
    robust_stat: str = typer.Option("mean", "--robust-stat", help="Statistic over the --robust conditions: mean or q10 (10 % quantile)."),
    height_reference: str = typer.Option("tyre", "--height-reference", help="Height convention the objective reads: tyre (the wheels' lowest points: jump_height_m, step_clearance_m) or hub (the wheel centres: jump_height_hub_m, step_clearance_hub_m); stored with the study (docs/calibration.md)."),
    function: str = typer.Option("simulation", "--function", hidden=True, help=OBJECTIVE_HELP),
) -> None:
    """Optimize the running jump (thesis section 5.3): the thesis GA by default, on the default PAW."""
    opts = dict(locals())
    from rich.console import Console

    from pawjump.study.store import StoreError

    err = Console(stderr=True, soft_wrap=True, markup=False, emoji=False)
    try:
        if study is not None and not study.strip():
            raise ValueError("--study: an empty name; give a study name or leave --study out for "
                             "paw-OPTIMIZER-seedSEED")
        if study is not None and len(study) > MAX_STUDY_NAME:   # Optuna's study_name column: VARCHAR(512)
            raise ValueError(f"--study: {len(study)} characters; a study name may have at most {MAX_STUDY_NAME}")
        preflight.output_dir(plot, "--plot")
        with preflight.store_errors(opts["storage"] or "the default store"):
            plan, evaluator, storage = _prepare(opts)
    except (ValueError, RuntimeError) as exc:
        print_error(exc, console=err)
        raise typer.Exit(2) from None
    try:
        with preflight.store_errors(plan.storage_url):
            result = _run(plan, evaluator, err, resume=opts["resume"], quiet=json_out, storage=storage)
    except KeyboardInterrupt:
        err.print(f"interrupted; stored evaluations are kept. Continue with the same command and --resume "
                  f"(study {plan.study_name!r} in {mask_url(plan.storage_url)}).", highlight=False, markup=False)
        raise typer.Exit(130) from None
    except StoreError as exc:   # the study cannot be opened as asked: a setting error, before any work
        print_error(exc, console=err)
        raise typer.Exit(2) from None
    except RuntimeError as exc:
        print_error(exc, console=err)
        raise typer.Exit(1) from None
    finally:
        evaluator.close()
    plot_error = _report(plan, result, json_out=json_out, plot=plot)
    if plot_error:   # the run's result is printed and stored; only the figure is missing
        print_error(plot_error, console=err)
        raise typer.Exit(1)


def _prepare(opts: dict[str, Any]):
    """Check what can be checked before any work: options, the storage, the Dask address; returns the plan,
    the evaluator and the opened storage (the run uses it: opening an Optuna store costs ~0.3 s)."""
    from pawjump.study import store
    from pawjump.optimize.evaluators import check_options, make_evaluator

    plan = _plan(opts)
    check_options(workers=opts["workers"], dask=opts["dask"], batch_size=opts["batch_size"],
                  dask_timeout_s=opts["dask_timeout"], local=opts["local_workers"])   # before the store is created
    preflight.storage_url(plan.storage_url)
    storage = store.open_storage(plan.storage_url)
    preflight.writable_store(storage)
    evaluator = make_evaluator(plan.objective, workers=opts["workers"], dask=opts["dask"], batch_size=opts["batch_size"],
                               dask_timeout_s=opts["dask_timeout"], local=opts["local_workers"])
    return plan, evaluator, storage


def _run(plan, evaluator, console, *, resume: bool, quiet: bool, storage=None):
    """``run_study`` with a progress bar, shown from the first report on (after the study has opened)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from pawjump.optimize import driver
    from pawjump.optimize.plan import run_study

    by_evaluations = plan.budget is not None
    total = plan.budget if by_evaluations else plan.settings.stop_rules.generations
    started = time.perf_counter()
    columns = [
        TextColumn("gen {task.fields[gen]}"), BarColumn(),
        TextColumn("{task.completed:.0f}/{task.total:.0f} " + ("evals" if by_evaluations else "gens")),
        TextColumn("best {task.fields[best]:.1f} mm  mean {task.fields[mean]:.1f} mm  {task.fields[rate]:.1f} evals/s"),
        TimeRemainingColumn(),
    ]
    progress = Progress(*columns, console=console, disable=quiet, transient=False)
    task = progress.add_task("optimize", total=total, gen=0, best=0.0, mean=0.0, rate=0.0)
    state = {"new": 0, "shown": False}

    def show() -> None:
        if not state["shown"]:
            progress.start()
            state["shown"] = True

    def on_evaluations(n: int) -> None:
        show()
        state["new"] += n
        rate = state["new"] / max(time.perf_counter() - started, 1e-9)
        progress.update(task, rate=rate, advance=n if by_evaluations else 0)

    def on_generation(s: driver.GenerationSummary) -> None:
        show()
        if by_evaluations:
            progress.update(task, completed=min(s.evaluations, total))
        else:
            progress.update(task, completed=s.generation + 1)
        progress.update(task, gen=s.generation + 1, best=1e3 * s.best_height_m, mean=1e3 * s.mean_height_m)

    try:
        return run_study(plan, evaluator, resume=resume, on_generation=on_generation, on_evaluations=on_evaluations,
                         storage=storage)
    finally:
        if state["shown"]:
            progress.stop()


def _fmt(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.4g}"


def _report(plan, result, *, json_out: bool, plot: Path | None) -> str | None:
    """Print the result (JSON or table) and write the plot; returns the plot's error, if any."""
    from rich.console import Console
    from rich.table import Table

    from pawjump.optimize import report

    files, plot_error = [], None
    try:
        files = (report.write_convergence(result.history, plot, robot=plan.robot.name if plan.robot else "synthetic",
                                          preset=f"{plan.settings.optimizer} from {plan.settings.start or 'no seed'}")
                 if plot is not None else [])
    except OSError as exc:
        plot_error = f"--plot: cannot write the convergence plot to {str(plot)!r}: {exc.strerror or exc}"
    if json_out:
        summary = report.summary_json(result, optimizer=plan.settings.optimizer, study=plan.study_name,
                                      storage=plan.storage_url, bounds=plan.space.bounds, objective=plan.objective_name)
        summary["height_reference"] = plan.scoring.height_reference if plan.scoring is not None else "tyre"
        if plan.design is not None:
            summary.update(_design_json(plan.design, result.best_params))
        if files:
            summary["plot"] = [str(f.path) for f in files]
        summary["warnings"] = flat_scores_warnings(result)
        emit("optimize", summary)
        print_written(files, as_json=True)
        return plot_error
    out = Console(markup=False, emoji=False)   # study and robot names show as written
    table = Table(title=f"best of {result.evaluations} evaluations beside the thesis (Tables 5.3, 5.5)")
    for column in ("parameter", "unit", "best", "Table 5.5", "Table 5.3", "bounds", "active"):
        table.add_column(column, justify="left" if column in ("parameter", "unit") else "right")
    behaviour_bounds = {n: b for n, b in plan.space.bounds.items() if n in report.PARAMETERS_BY_NAME}
    for row in report.comparison_rows(result.best_params, behaviour_bounds):
        table.add_row(row["name"], row["unit"], _fmt(row["best"]), _fmt(row["table_5_5"]), _fmt(row["table_5_3"]),
                      f"{row['lower']:g} .. {row['upper']:g}", row["active"])
    if plan.objective_name != "jump_height_m":
        table.add_row(plan.objective_name, "mm", f"{1e3 * result.best_height_m:.1f}", "", "", "", "")
    table.add_row("jump height", "mm", f"{1e3 * result.best_jump_height_m:.1f}", f"{1e3 * report.THESIS_BEST_HEIGHT_M:.0f}",
                  f"{1e3 * report.THESIS_MANUAL_HEIGHT_M:.0f}", "", "")
    out.print(table)
    active = report.active_bounds(result.best_params, plan.space.bounds)
    out.print("active bounds (best within 1 % of the range of a bound): "
              + (", ".join(f"{n} at its {side}" for n, side in active.items()) or "none"), highlight=False)
    if plan.design is not None:
        out.print(_design_table(plan.design, result.best_params))
    out.print(
        f"{plan.settings.optimizer}: {result.generations} generations, {result.evaluations} evaluations "
        f"({result.replayed_evaluations} from the store), {result.timings.total_s:.1f} s; "
        f"stopped by {', '.join(f'{k}={v}' for k, v in result.stop_reasons.items())}; "
        f"study {plan.study_name!r} in {mask_url(plan.storage_url)}",
        highlight=False, markup=False,
    )
    out.print("Table 5.5 prints delta_r1 as 53.6 deg; the registry reads it as 0.536 rad.", style="dim", highlight=False)
    for w in flat_scores_warnings(result):
        out.print(f"warning: {w}", highlight=False, markup=False)
    print_written(files, as_json=False)
    return plot_error


def flat_scores_warnings(result) -> list[str]:
    """``pawjump.optimize.report.flat_scores_warnings`` with the command line's way out."""
    from pawjump.optimize import report

    return report.flat_scores_warnings(result, hint="on the bundled PAW the thesis's jump does not take off: try "
                                                    "--bounds wide, --start physical-wide, or --robot paw-light-drive")


def _design_json(design, best_params) -> dict[str, Any]:
    """best_params with every variable (held ones included), the best design and what was held."""
    from pawjump.optimize.report import best_design

    full = None if best_params is None else design.objective.individual(best_params)
    return {"best_params": full, "best_design": best_design(best_params, design.objective), **design.config()}


def _design_table(design, best_params):
    from rich.table import Table

    from pawjump.optimize.report import design_rows

    base = design.objective.base_robot.name
    table = Table(title=f"best design beside {base} (thesis Table 6.3)")
    for column in ("variable", "unit", "best", base, "bounds"):
        table.add_column(column, justify="left" if column in ("variable", "unit") else "right")
    for row in design_rows(best_params, design.objective, design.bounds):
        table.add_row(row["name"], row["unit"], _fmt(row["best"]), _fmt(row["base"]), row["bounds"])
    return table


def register(app: typer.Typer) -> None:
    app.command("optimize")(optimize)
