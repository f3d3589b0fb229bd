"""CLI command ``pawjump calibrate``: fit a robot's uncertain values to a targets file
(`pawjump.optimize.calibrate`) and write the calibrated robot TOML.

Library imports sit inside the command (lazy, for start-up cost: ``pawjump --help`` stays quick)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import List, Optional

import typer

from pawjump.cli.contract import emit
from pawjump.cli.output import fail, print_error


def _shown(value: float, unit: str) -> tuple[str, str]:
    if unit == "m":
        return f"{1e3 * value:.1f}", "mm"
    if not math.isfinite(value):
        return "-", unit
    return f"{value:.4g}", unit


def calibrate_command(
    targets: str = typer.Option(..., "--targets", help="thesis (the thesis's simulated 93 / 166 mm, 82 rad/s), robot (the physical robot's 89 / 168 mm, 77 rad/s) or a targets TOML file."),
    robot: Optional[str] = typer.Option(None, "--robot", help="Robot to calibrate: paw (default), paw-light-drive, wlq-light or a TOML file."),
    range_: List[str] = typer.Option([], "--range", help="NAME=LO,HI: search an uncertain field in this range (repeatable; inside its allowed range; LO = HI holds it)."),
    free: Optional[str] = typer.Option(None, "--free", help="Search only these uncertain fields (comma separated; --range fields are added); default every uncertain field."),
    evaluations: int = typer.Option(120, "--evaluations", help="Candidates to evaluate (CMA-ES, whole generations of --population)."),
    seed: int = typer.Option(0, "--seed", help="Random seed (CMA-ES and the perturbed copies)."),
    storage: Optional[str] = typer.Option(None, "--storage", help="SQLAlchemy URL or SQLite file [default: the --out file with the suffix .db]."),
    study: Optional[str] = typer.Option(None, "--study", help="Study name [default: calibrate]; an existing study started with the same settings is continued."),
    engine: str = typer.Option("mujoco", "--engine", help="Simulation engine: mujoco or drake (where a Drake engine is installed)."),
    out: Path = typer.Option(..., "--out", help="The calibrated robot TOML to write."),
    population: int = typer.Option(12, "--population", help="CMA-ES population (candidates per generation)."),
    perturb: float = typer.Option(0.01, "--perturb", help="Relative size of the perturbed copies the loss is averaged over."),
    copies: int = typer.Option(2, "--copies", help="Perturbed copies per candidate (0: the candidate alone)."),
    workers: int = typer.Option(2, "--workers", help="Local threads (0: in this process)."),
    json_out: bool = typer.Option(False, "--json", help="Print one JSON object instead of the tables."),
) -> None:
    """Calibrate a robot's uncertain values (those not from a thesis table) against measured targets: CMA-ES
    on a loss averaged over small perturbations, stored in an Optuna study (resumable); writes the
    calibrated robot with a provenance header, prints the achieved-against-target table and every value
    within 2 % of a bound."""
    from pawjump.cli import preflight
    from pawjump.optimize.calibrate import CalibrationError, calibrate, parse_range
    from pawjump.optimize.space import OptimizeError
    from pawjump.study.store import StoreError

    try:
        ranges = {}
        for text in range_:
            name, pair = parse_range(text)
            ranges[name] = pair
        free_names = None if free is None else [n.strip() for n in free.split(",") if n.strip()]
        preflight.output_file(out, "--out", suffixes=(".toml",))
    except (CalibrationError, ValueError) as exc:
        fail(exc)
    progress = None if json_out else _progress
    try:
        result = calibrate(targets, robot=robot, out=out, ranges=ranges, free=free_names, evaluations=evaluations,
                           seed=seed, storage=storage, study=study, engine=engine, population=population,
                           perturb=perturb, copies=copies, workers=workers, on_generation=progress)
    except KeyboardInterrupt:
        print_error("interrupted; stored candidates are kept: the same command continues the study")
        raise typer.Exit(130) from None
    except (CalibrationError, OptimizeError, StoreError, ValueError) as exc:
        fail(exc)
    if json_out:
        emit("calibrate", result.as_dict())
        return
    _print(result)


def _progress(summary) -> None:
    typer.echo(f"generation {summary.generation + 1}: {summary.evaluations} evaluations, best loss "
               f"{-summary.best_height_m:.4g} ({summary.wall_time_s:.0f} s)", err=True)


def _print(result) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(markup=False, emoji=False,   # target and study names, paths show as written
                      width=max(Console().width, 110))   # the field names stay whole when piped
    table = Table(title=f"achieved against target ({result.targets.name}; at the calibrated values)")
    for column in ("target", "value", "achieved", "perturbed mean", "unit"):
        table.add_column(column, justify="left" if column in ("target", "unit") else "right", no_wrap=column == "target")
    for row in result.rows:
        target, unit = _shown(row.target, row.unit)
        achieved, _ = _shown(row.achieved, row.unit)
        perturbed, _ = _shown(row.achieved_perturbed, row.unit)
        table.add_row(row.name, target, achieved, perturbed, unit)
    console.print(table)
    values = Table(title="calibrated values")
    for column in ("field", "start", "calibrated", "range", "at a bound"):
        values.add_column(column, justify="left" if column == "field" else "right", no_wrap=column in ("field", "range"))
    for d in result.dims:
        values.add_row(d.name, f"{result.start_values[d.name]:.4g}", f"{result.values[d.name]:.4g}",
                       f"{d.lower:.4g} .. {d.upper:.4g} {d.unit}" + (" (log)" if d.log else ""),
                       result.at_bounds.get(d.name, ""))
    console.print(values)
    console.print("within 2 % of a bound: " + (", ".join(f"{n} at its {s}" for n, s in result.at_bounds.items()) or "none"),
                  highlight=False)
    for note in result.notes:
        console.print(f"note: {note}", highlight=False)
    console.print(f"loss {result.loss:.4g} (mean over the perturbed copies; {result.nominal_loss:.4g} at the calibrated "
                  f"values" + (f"; {result.start_loss:.4g} for the robot as given" if result.start_loss is not None else "")
                  + f"); {result.evaluations} evaluations ({result.replayed_evaluations} from the store), "
                  f"{result.wall_time_s:.0f} s; study {result.study!r} in {result.storage}", highlight=False)
    console.print(f"wrote {result.robot_file}", highlight=False)


def register(app: typer.Typer) -> None:
    app.command("calibrate")(calibrate_command)
