"""CLI command ``pawjump optimize``: parse, check everything, then run the driver with a progress bar."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, List, Optional

import typer

OBJECTIVE_HELP = "simulation (default) or synthetic[:DELAY_S] (a bowl with a known maximum, for tests)"


@dataclass(frozen=True)
class _Plan:
    settings: Any
    space: Any
    objective: Any
    budget: int | None
    storage_url: str
    study_name: str
    design: Any = None   # pawjump.design.DesignPlan for --design / held variables / --penalize-tipback / --robot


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
    from pawjump.optimize.evaluators import SimulationObjective
    from pawjump.optimize.space import OptimizeError

    if spec == "simulation":
        try:
            import pawjump.simulation  # noqa: F401  (fail before any work if the co-simulation is missing)
        except ImportError as exc:
            raise OptimizeError(f"objective: the co-simulation (pawjump.simulation) cannot be imported: {exc}") from exc
        return SimulationObjective()
    name, _, delay = spec.partition(":")
    if name == "synthetic":
        return ("synthetic", float(delay) if delay else 0.0)
    raise OptimizeError(f"objective: unknown {spec!r}; allowed: {OBJECTIVE_HELP}")


def _plan(opts: dict[str, Any]) -> _Plan:
    from pawjump.optimize import OptimizerSettings, StopRules, default_space
    from pawjump.optimize.registry import check_optimizer_name
    from pawjump.optimize.space import OptimizeError, parse_bound
    from pawjump.optimize.synthetic import Bowl
    from pawjump.store import storage_url

    check_optimizer_name(opts["optimizer"])
    if opts["evaluations"] is not None and opts["evaluations"] < 1:
        raise OptimizeError(f"evaluations: must be at least 1, got {opts['evaluations']}")
    generations = opts["generations"]
    if generations is None and opts["evaluations"] is None:
        generations = 50
    overrides = dict(parse_bound(b) for b in opts["bound"])
    design = _design_plan(opts, overrides)
    space = design.space if design is not None else default_space().with_bounds(overrides)
    settings = OptimizerSettings(
        optimizer=opts["optimizer"], population=opts["population"], seed=opts["seed"], start=opts["start"],
        ga_k=_parse_k(opts["k"]), ga_clip=opts["clip"], reevaluate_survivors=opts["reevaluate_survivors"],
        stop_rules=StopRules(generations=generations, goal_height_m=opts["goal_height"], patience=opts["patience"]),
        start_overrides=design.start_overrides if design is not None else None,
    )
    from pawjump.optimize.registry import make_optimizer

    make_optimizer(settings, space)  # checks k names, start preset, ... before any work
    objective = _objective(opts["objective"])
    if design is not None and not isinstance(objective, tuple):
        objective = design.objective
    if isinstance(objective, tuple):
        objective = Bowl.in_space(space, delay_s=objective[1])
    else:
        objective.check_names(space.names)
    prefix = "paw" if design is None else "design"
    study_name = opts["study"] or f"{prefix}-{settings.optimizer}-seed{settings.seed}"
    return _Plan(settings, space, objective, opts["evaluations"], storage_url(opts["storage"]), study_name, design)


def _design_plan(opts: dict[str, Any], overrides: dict[str, tuple[float, float]]):
    """The design run's plan, or None for a plain jump run (no --design, --robot, held variable or penalty)."""
    from pawjump import design as D

    names = D.parse_design_names(opts["design"])
    if opts["tipback_factor"] != 0.0 and not opts["penalize_tipback"]:
        raise D.DesignError("tipback factor: only used with --penalize-tipback")
    _, held = D.split_bounds(overrides)
    wanted = names or held or opts["penalize_tipback"] or opts["robot"] or any(n in D.DESIGN_NAMES for n in overrides)
    if not wanted:
        return None
    penalty = D.TipBackPenalty(opts["tipback_factor"]) if opts["penalize_tipback"] else None
    from pawjump.optimize import default_space

    return D.plan_design(default_space(), robot=D.resolve_robot(opts["robot"]), design_names=names,
                         overrides=overrides, penalty=penalty)


def optimize(
    optimizer: str = typer.Option("ga", "--optimizer", help="ga (thesis GA), cmaes (pycma), tpe (Optuna), gp (scikit-learn GP, Thompson sampling) or optuna-gp (Optuna GPSampler, needs the gp extra)."),
    population: int = typer.Option(30, "--population", help="Individuals per generation (batch size for every optimizer)."),
    generations: Optional[int] = typer.Option(None, "--generations", help="Generations (default 50 unless --evaluations is given)."),
    evaluations: Optional[int] = typer.Option(None, "--evaluations", help="Stop once this many evaluations are stored."),
    seed: int = typer.Option(0, "--seed", help="Random seed (runs are reproducible)."),
    storage: Optional[str] = typer.Option(None, "--storage", help="SQLAlchemy URL or SQLite file [default: sqlite:///pawjump.db]."),
    study: Optional[str] = typer.Option(None, "--study", help="Study name [default: paw-OPTIMIZER-seedSEED]."),
    resume: bool = typer.Option(False, "--resume", help="Continue the study (same options as the run that started it)."),
    workers: int = typer.Option(2, "--workers", help="Local worker processes (0: in this process)."),
    dask: Optional[str] = typer.Option(None, "--dask", help="Evaluate on the dask.distributed scheduler at ADDRESS."),
    dask_timeout: float = typer.Option(10.0, "--dask-timeout", help="Seconds to wait for the Dask scheduler."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object instead of the table."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write convergence.png and .csv to this folder."),
    goal_height: Optional[float] = typer.Option(None, "--goal-height", help="Stop once a jump reaches this height (m)."),
    patience: Optional[int] = typer.Option(None, "--patience", help="Stop after this many generations without improvement."),
    bound: List[str] = typer.Option([], "--bound", "--bounds", help="NAME=LOWER:UPPER, replaces a Table 5.4 or design bound (repeatable); LOWER = UPPER holds NAME fixed."),
    design: Optional[str] = typer.Option(None, "--design", help="Also optimize these design variables (section 6.3): any of d,l,k,m, comma separated."),
    robot: Optional[str] = typer.Option(None, "--robot", help="Base robot: paw, wlq-light or a TOML file (its drivetrain is held fixed); default paw."),
    penalize_tipback: bool = typer.Option(False, "--penalize-tipback", help="Multiply the height of a jump that tips back by --tipback-factor."),
    tipback_factor: float = typer.Option(0.0, "--tipback-factor", help="Height factor for a tipped-back jump under --penalize-tipback, in [0, 1)."),
    start: str = typer.Option("manual", "--start", help="Seed individual: manual (Table 5.3), optimized (Table 5.5) or none."),
    k: List[str] = typer.Option([], "--k", help="GA spread: parents' distance from the mean in sigmas; K or NAME=K (repeatable)."),
    clip: bool = typer.Option(False, "--clip", help="GA: clip children to the bounds (the thesis did not)."),
    reevaluate_survivors: bool = typer.Option(False, "--reevaluate-survivors", help="GA: evaluate the whole population each generation."),
    batch_size: Optional[int] = typer.Option(None, "--batch-size", help="Individuals per worker task [default: batch / workers]."),
    objective: str = typer.Option("simulation", "--objective", hidden=True, help=OBJECTIVE_HELP),
) -> None:
    """Optimize the running jump (thesis section 5.3): the thesis GA by default, on the default PAW."""
    opts = dict(locals())
    from rich.console import Console
    from rich.markup import escape

    err = Console(stderr=True, soft_wrap=True)
    try:
        plan, study_obj, evaluator = _prepare(opts)
    except (ValueError, RuntimeError) as exc:
        err.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False)
        raise typer.Exit(2) from None
    try:
        result = _run(plan, study_obj, evaluator, err, quiet=json_out)
    except KeyboardInterrupt:
        err.print(f"interrupted; stored evaluations are kept. Continue with the same command and --resume "
                  f"(study {plan.study_name!r} in {plan.storage_url}).", highlight=False)
        raise typer.Exit(130) from None
    except RuntimeError as exc:
        err.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False)
        raise typer.Exit(1) from None
    finally:
        evaluator.close()
    _report(plan, result, json_out=json_out, plot=plot)


def _prepare(opts: dict[str, Any]):
    """Check everything that can be checked (options, storage, study, Dask address) before any work."""
    from pawjump import store
    from pawjump.optimize.evaluators import make_evaluator

    plan = _plan(opts)
    config = plan.settings.resume_config(plan.space)
    if plan.design is not None:
        config["design"] = plan.design.config()
    storage = store.open_storage(plan.storage_url)
    evaluator = make_evaluator(plan.objective, workers=opts["workers"], dask=opts["dask"], batch_size=opts["batch_size"],
                               dask_timeout_s=opts["dask_timeout"])
    try:
        study = store.open_study(storage, plan.study_name, config=config, resume=opts["resume"])
    except Exception:
        evaluator.close()
        raise
    return plan, study, evaluator


def _run(plan: _Plan, study, evaluator, console, *, quiet: bool):
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from pawjump.optimize import driver
    from pawjump.optimize.registry import make_optimizer

    optimizer = make_optimizer(plan.settings, plan.space)
    by_evaluations = plan.budget is not None
    total = plan.budget if by_evaluations else plan.settings.stop_rules.generations
    started = time.perf_counter()
    columns = [
        TextColumn("gen {task.fields[gen]}"), BarColumn(),
        TextColumn("{task.completed:.0f}/{task.total:.0f} " + ("evals" if by_evaluations else "gens")),
        TextColumn("best {task.fields[best]:.1f} mm  mean {task.fields[mean]:.1f} mm  {task.fields[rate]:.1f} evals/s"),
        TimeRemainingColumn(),
    ]
    with Progress(*columns, console=console, disable=quiet, transient=False) as progress:
        task = progress.add_task("optimize", total=total, gen=0, best=0.0, mean=0.0, rate=0.0)
        state = {"new": 0}

        def on_evaluations(n: int) -> None:
            state["new"] += n
            rate = state["new"] / max(time.perf_counter() - started, 1e-9)
            progress.update(task, rate=rate, advance=n if by_evaluations else 0)

        def on_generation(s: driver.GenerationSummary) -> None:
            if by_evaluations:
                progress.update(task, completed=min(s.evaluations, total))
            else:
                progress.update(task, completed=s.generation + 1)
            progress.update(task, gen=s.generation + 1, best=1e3 * s.best_height_m, mean=1e3 * s.mean_height_m)

        return driver.run(optimizer, evaluator, study, budget=plan.budget,
                          on_generation=on_generation, on_evaluations=on_evaluations)


def _fmt(value: float | None) -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return f"{value:.4g}"


def _report(plan: _Plan, result, *, json_out: bool, plot: Path | None) -> None:
    from rich.console import Console
    from rich.table import Table

    from pawjump.optimize import report

    files = report.write_convergence(result.history, plot) if plot is not None else []
    if json_out:
        summary = report.summary_json(result, optimizer=plan.settings.optimizer, study=plan.study_name, storage=plan.storage_url)
        if plan.design is not None:
            summary.update(_design_json(plan.design, result.best_params))
        if files:
            summary["plot"] = [str(f) for f in files]
        typer.echo(json.dumps(summary, indent=2, default=str))
        return
    out = Console()
    table = Table(title=f"best of {result.evaluations} evaluations beside the thesis (Tables 5.3, 5.5)")
    for column in ("parameter", "unit", "best", "Table 5.5", "Table 5.3", "bounds"):
        table.add_column(column, justify="left" if column in ("parameter", "unit") else "right")
    behaviour_bounds = {n: b for n, b in plan.space.bounds.items() if n in report.PARAMETERS_BY_NAME}
    for row in report.comparison_rows(result.best_params, behaviour_bounds):
        table.add_row(row["name"], row["unit"], _fmt(row["best"]), _fmt(row["table_5_5"]), _fmt(row["table_5_3"]),
                      f"{row['lower']:g} .. {row['upper']:g}")
    table.add_row("jump height", "mm", f"{1e3 * result.best_height_m:.1f}", f"{1e3 * report.THESIS_BEST_HEIGHT_M:.0f}",
                  f"{1e3 * report.THESIS_MANUAL_HEIGHT_M:.0f}", "")
    out.print(table)
    if plan.design is not None:
        out.print(_design_table(plan.design, result.best_params))
    out.print(
        f"{plan.settings.optimizer}: {result.generations} generations, {result.evaluations} evaluations "
        f"({result.replayed_evaluations} from the store), {result.timings.total_s:.1f} s; "
        f"stopped by {', '.join(f'{k}={v}' for k, v in result.stop_reasons.items())}; "
        f"study {plan.study_name!r} in {plan.storage_url}",
        highlight=False,
    )
    out.print("Table 5.5 prints delta_r1 as 53.6 deg; the registry reads it as 0.536 rad.", style="dim", highlight=False)
    for f in files:
        out.print(f"wrote {f}", highlight=False)


def _design_json(design, best_params) -> dict[str, Any]:
    """best_params with every variable (held ones included), the best design and what was held."""
    from pawjump.design import best_design

    full = None if best_params is None else design.objective.individual(best_params)
    return {"best_params": full, "best_design": best_design(best_params, design.objective), **design.config()}


def _design_table(design, best_params):
    from rich.table import Table

    from pawjump.design import design_rows

    base = design.objective.base_robot.name
    table = Table(title=f"best design beside {base} (thesis Table 6.3)")
    for column in ("variable", "unit", "best", base, "bounds"):
        table.add_column(column, justify="left" if column in ("variable", "unit") else "right")
    for row in design_rows(best_params, design.objective, design.bounds):
        table.add_row(row["name"], row["unit"], _fmt(row["best"]), _fmt(row["base"]), row["bounds"])
    return table


def register(app: typer.Typer) -> None:
    app.command("optimize")(optimize)
