"""CLI of the analyses: ``analyze rsm``, ``analyze surrogate``, ``analyze battery``, ``sensitivity``, ``report``.

The commands only parse options, call :mod:`pawjump.analysis` and print; bad input exits with status 2
and a one-line ``error: ...`` on stderr.

Library imports inside the command functions are lazy imports (start-up cost): ``pawjump --help``
loads no MuJoCo, numba or Optuna.
"""

from __future__ import annotations

from functools import wraps
from pathlib import Path
from typing import Annotated, Any, Callable, Optional

import typer

from pawjump.cli.output import error_message, print_written


def _preflight():
    """pawjump.cli.preflight, imported on use (it loads Optuna, SQLAlchemy and pandas: start-up cost)."""
    from pawjump.cli import preflight
    return preflight

StorageOpt = Annotated[str, typer.Option("--storage", help="Optuna storage URL (sqlite:///file.db) or SQLite file")]
StudyOpt = Annotated[str, typer.Option("--study", help="study name")]
JsonOpt = Annotated[bool, typer.Option("--json", help="print one JSON object")]
PlotOpt = Annotated[Optional[Path], typer.Option("--plot", help="write PNG figures to this folder")]
ParamsOpt = Annotated[Optional[str], typer.Option("--params", help="comma-separated parameters (default: all)")]
FoldsOpt = Annotated[int, typer.Option("--folds", help="k of the k-fold cross-validation")]
SeedOpt = Annotated[int, typer.Option("--seed", help="seed of folds, GP restarts and Sobol sample")]
SobolOpt = Annotated[int, typer.Option("--sobol-n", help="Sobol base sample N (power of two)")]
GpPointsOpt = Annotated[int, typer.Option("--gp-max-points", help="GP training rows at most (cost ~ n^3)")]
ObjectiveOpt = Annotated[str, typer.Option("--objective", help="fit crossing (jump_height_m) or clearance (step_clearance_m)")]
VaryOpt = Annotated[Optional[list[str]], typer.Option("--vary", help="NAME=v1,v2,... (repeatable)")]


def _fails_cleanly(func: Callable) -> Callable:
    @wraps(func)
    def wrapper(*args, **kwargs):
        storage = kwargs.get("storage")
        try:
            if storage is None:
                return func(*args, **kwargs)
            with _preflight().store_errors(storage):   # a damaged store (StorageInternalError, a malformed page)
                return func(*args, **kwargs)
        except ValueError as exc:  # AnalysisError, ParameterError, StoreError lines
            typer.echo(f"error: {error_message(exc)}", err=True)
            raise typer.Exit(2) from None
        except RuntimeError as exc:   # StoreError (a RuntimeError): one line, not a traceback
            from pawjump.study.store import StoreError

            if not isinstance(exc, StoreError):
                raise
            typer.echo(f"error: {error_message(exc)}", err=True)
            raise typer.Exit(2) from None
    return wrapper


def _print_json(command: str, obj: Any) -> None:
    """``command``'s one compact JSON line (pawjump.cli.contract: every documented key, null where absent)."""
    from pawjump.cli.contract import emit

    emit(command, obj)


def _study_robot(storage: str, study: str) -> str | None:
    """The robot a study recorded (its provenance), for the figures' titles; None when it recorded none."""
    from pawjump.analysis.data import reader_url
    from pawjump.study.store import study_metadata

    try:
        return (study_metadata(reader_url(storage), study).get("provenance") or {}).get("robot_name")
    except (RuntimeError, ValueError, KeyError):
        return None


def _surrogate_warnings(comparison) -> list[str]:
    """A warning when even the best surrogate predicts new trials poorly: its Sobol indices describe the fit."""
    from pawjump.analysis.response_surface import MIN_CV_R2

    best = comparison.r2_cv.get(comparison.best_name)
    if best is None or best != best or best < MIN_CV_R2:
        return [f"the best surrogate ({comparison.best_name}) has a cross-validated R^2 of {best:.3f}, under "
                f"{MIN_CV_R2}: its Sobol indices describe a poor fit, not what the jump height depends on; "
                "run more trials (or a narrower space)"]
    return []


def _names(params: str | None) -> list[str] | None:
    return [p.strip() for p in params.split(",") if p.strip()] if params else None


def parse_vary(items: list[str]) -> dict[str, list[float]]:
    """``["t_w=0.68,0.7", ...]`` -> ``{"t_w": [0.68, 0.7]}``; errors name the offending item."""
    from pawjump.analysis.errors import AnalysisError

    vary: dict[str, list[float]] = {}
    for item in items:
        name, sep, values = item.partition("=")
        if not sep or not name.strip():
            raise AnalysisError(f"--vary: expected NAME=v1,v2,..., got {item!r}")
        try:
            vals = [float(v) for v in values.split(",") if v.strip()]
        except ValueError:
            raise AnalysisError(f"--vary: {name.strip()}: values must be numbers, got {values!r}") from None
        if not vals:
            raise AnalysisError(f"--vary: {name.strip()} has no values")
        vary.setdefault(name.strip(), []).extend(vals)
    return vary


def _table(title: str, df, columns: list[str], fmt: str = "{:.4g}") -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for c in columns:
        table.add_column(c, justify="right")
    for row in df[columns].itertuples(index=False):
        table.add_row(*[fmt.format(v) if isinstance(v, float) else str(v) for v in row])
    Console(markup=False, emoji=False).print(table)


def rsm(storage: StorageOpt, study: StudyOpt, params: ParamsOpt = None, folds: FoldsOpt = 5, seed: SeedOpt = 0,
        json_out: JsonOpt = False, plot: PlotOpt = None, objective: ObjectiveOpt = "crossing") -> None:
    """Full quadratic response surface with t ratios (thesis section 6.1)."""
    _preflight().output_dir(plot, "--plot")
    from pawjump.analysis import figures
    from pawjump.viz.captions import save_figure
    from pawjump.analysis.study import study_response_surface

    from pawjump.analysis.data import response_column

    from pawjump.analysis.response_surface import fit_warnings

    data, res = study_response_surface(storage, study, _names(params), folds=folds, seed=seed,
                                       response=response_column(objective))
    warnings = fit_warnings(res)
    named = {"robot": _study_robot(storage, study), "preset": f"study {study}"} if plot else {}
    written = ([save_figure(figures.actual_vs_predicted(res, **named), plot / "rsm_actual_vs_predicted.png")]
               if plot else [])
    if json_out:
        _print_json("analyze rsm", {"response": data.response, **res.to_json_dict(), "warnings": warnings,
                                    "figures": [str(w.path) for w in written] if plot else None})
        for w in warnings:
            typer.echo(f"warning: {w}", err=True)
        print_written(written, as_json=True)
        return
    typer.echo(f"{data.response}: n = {res.n}  R² = {res.r2:.3f}  adjusted R² = {res.r2_adj:.3f}  "
               f"CV R² ({res.cv_method}) = {res.r2_cv:.3f}")
    for w in warnings:
        typer.echo(f"warning: {w}")
    _table("terms with |t| > 2 (Table 6.1)" + (" (under the warning above)" if warnings else ""), res.significant(),
           ["label", "coef", "std_err", "t", "p"])
    print_written(written, as_json=False)


def surrogate(storage: StorageOpt, study: StudyOpt, params: ParamsOpt = None, folds: FoldsOpt = 5,
              seed: SeedOpt = 0, sobol_n: SobolOpt = 1024,
              models: Annotated[str, typer.Option(help="comma-separated: quadratic,gp,additive_spline")]
              = "quadratic,gp,additive_spline", gp_max_points: GpPointsOpt = 400,
              json_out: JsonOpt = False, plot: PlotOpt = None, objective: ObjectiveOpt = "crossing") -> None:
    """Surrogates compared by CV R²; Sobol indices of the best beside the t-ratio ranking."""
    from pawjump.analysis.errors import check_sizes

    check_sizes(folds=folds, sobol_n=sobol_n, gp_max_points=gp_max_points)   # before the study is read
    _preflight().output_dir(plot, "--plot")
    from pawjump.analysis import figures
    from pawjump.viz.captions import save_figure
    from pawjump.analysis.data import load_study, response_column
    from pawjump.analysis.study import surrogate_sensitivity

    data = load_study(storage, study, _names(params), response_column(objective))
    res = surrogate_sensitivity(data.X, data.y, data.names, models=_names(models) or (), folds=folds,
                                seed=seed, sobol_n=sobol_n, gp_max_points=gp_max_points)
    named = {"robot": _study_robot(storage, study), "preset": f"study {study}"} if plot else {}
    written = [save_figure(figures.sensitivity_bars(res.table, **named), plot / "sensitivity.png")] if plot else []
    warnings = _surrogate_warnings(res.comparison)
    if json_out:
        _print_json("analyze surrogate", {"response": data.response, **res.to_json_dict(), "warnings": warnings,
                                          "figures": [str(w.path) for w in written] if plot else None})
        for w in warnings:
            typer.echo(f"warning: {w}", err=True)
        print_written(written, as_json=True)
        return
    for w in warnings:
        typer.echo(f"warning: {w}")
    _table(f"{folds}-fold CV R² (n = {data.y.size})", res.comparison.to_df(), ["model", "r2_cv", "best"])
    _table("Sobol (best surrogate) beside t ratios", res.table, ["parameter", "S1", "ST", "max_abs_t", "t_rank", "ST_rank"])
    print_written(written, as_json=False)


def sensitivity(vary: VaryOpt = None,
                preset: Annotated[Optional[str], typer.Option(
                    "--preset", help="the base: any preset (pawjump.PRESETS; a behaviour preset runs in its scene "
                                     "on its robot) [default: optimized]")] = None,
                base: Annotated[Optional[str], typer.Option("--base", help="the same as --preset (its older name)")] = None,
                robot: Annotated[Optional[str], typer.Option(
                    "--robot", help="robot: paw, paw-light-drive, wlq-light or a TOML file [default: the preset's, "
                                    "else paw]")] = None,
                json_out: JsonOpt = False, plot: PlotOpt = None) -> None:
    """One-at-a-time sensitivity on the co-simulation (thesis section 6.2.2, Table 6.2)."""
    _preflight().output_dir(plot, "--plot")
    from pawjump.analysis import figures
    from pawjump.analysis.sensitivity import one_at_a_time, preset_evaluator, simulate_with_traces
    from pawjump.behaviours.presets import preset_entry
    from pawjump.robot.spec import load_robot
    from pawjump.viz.captions import save_figure

    if preset is not None and base is not None and preset != base:
        raise ValueError(f"--preset {preset} and --base {base}: give one (--base is --preset's older name)")
    name = preset or base or "optimized"
    entry = preset_entry(name)
    spec = load_robot(robot or (entry.robot if entry.kind == "behaviour" else None))
    evaluate = preset_evaluator(entry.behaviour, entry.params) if entry.kind == "behaviour" else simulate_with_traces
    res = one_at_a_time(parse_vary(vary or []), base=entry.params, robot=spec, evaluate=evaluate)
    written = ([save_figure(figures.one_at_a_time(res, robot=spec.name, preset=f"base {name}"),
                            plot / "one_at_a_time.png")] if plot else [])
    if json_out:
        _print_json("sensitivity", {**res.to_json_dict(), "preset": name, "robot": spec.name,
                                    "figures": [str(w.path) for w in written] if plot else None})
        print_written(written, as_json=True)
        return
    typer.echo(f"base {name} on {spec.name}: {res.base_height_m * 1000:.1f} mm")
    df = res.to_df()
    df["height_mm"] = df["jump_height_m"] * 1000
    df["failure_mode"] = df["failure_mode"].fillna("").astype(str)
    _table("one at a time", df, ["parameter", "value", "height_mm", "failed", "failure_mode"])
    print_written(written, as_json=False)


def battery(voltages: Annotated[str, typer.Option(help="comma-separated battery voltages, V")]
            = "36,36.5,37,37.2,37.5,38,38.5,39",
            preset: Annotated[str, typer.Option(help="jump preset")] = "optimized",
            json_out: JsonOpt = False, plot: PlotOpt = None) -> None:
    """Height of a preset for each battery voltage (the 36-39 V the physical trials drifted through)."""
    _preflight().output_dir(plot, "--plot")
    from pawjump.analysis import figures
    from pawjump.viz.captions import save_figure
    from pawjump.analysis.errors import AnalysisError
    from pawjump.analysis.sensitivity import battery_sweep

    try:
        volts = [float(v) for v in voltages.split(",") if v.strip()]
    except ValueError:
        raise AnalysisError(f"--voltages: expected comma-separated numbers, got {voltages!r}") from None
    from pawjump.robot.spec import default_robot

    res = battery_sweep(volts, params=preset)
    robot = default_robot().name   # battery_sweep runs the bundled PAW
    written = ([save_figure(figures.battery(res, robot=robot, preset=preset), plot / "battery_voltage.png")]
               if plot else [])
    if json_out:
        _print_json("analyze battery", {**res.to_json_dict(), "preset": preset, "robot": robot,
                                        "figures": [str(w.path) for w in written] if plot else None})
        print_written(written, as_json=True)
        return
    _table("height vs battery voltage", res.to_df(), ["battery_voltage_v", "jump_height_m", "failed"])
    print_written(written, as_json=False)


def report(storage: StorageOpt, study: StudyOpt,
           out: Annotated[str, typer.Option("--out", help="output folder (index.html, CSV tables, best_jump.gif): new, "
                                                          "empty or an earlier report's (--force for another)")],
           params: ParamsOpt = None, folds: FoldsOpt = 5, seed: SeedOpt = 0, sobol_n: SobolOpt = 1024,
           gp_max_points: GpPointsOpt = 400, vary: VaryOpt = None,
           robot: Annotated[Optional[str], typer.Option(
               "--robot", help="robot to re-simulate the best jump on when the study did not record one")] = None,
           best_jump: Annotated[bool, typer.Option(
               "--best-jump/--no-best-jump", help="re-simulate the best trial: its figures and animation")] = True,
           animation: Annotated[bool, typer.Option(
               "--animation/--no-animation", help="embed a small GIF of the best jump")] = True,
           renderer: Annotated[str, typer.Option(
               "--renderer", help="animation renderer: auto, mujoco or matplotlib")] = "auto",
           force: Annotated[bool, typer.Option(
               "--force", help="write into a folder that is not empty and holds no earlier report")] = False,
           json_out: JsonOpt = False) -> None:
    """One HTML page with every table and figure of the study, its provenance and the best jump."""
    _preflight().output_folder(out, "--out", force=force, markers=("index.html",))
    out = Path(out)
    from pawjump.analysis.report import build_report
    from pawjump.robot.spec import load_robot

    if renderer not in ("auto", "mujoco", "matplotlib"):
        raise ValueError(f"--renderer: must be auto, mujoco or matplotlib, got {renderer!r}")
    res = build_report(storage, study, out, names=_names(params), folds=folds, seed=seed, sobol_n=sobol_n,
                       gp_max_points=gp_max_points, vary=parse_vary(vary) if vary else None,
                       robot=load_robot(robot) if robot else None, best_jump=best_jump, animation=animation,
                       renderer=renderer)
    for note in res.notes:
        typer.echo(f"note: {note}", err=True)
    if json_out:
        _print_json("report", {"index": str(res.path), "study": study, "sections": list(res.sections),
                               "notes": list(res.notes), "files": [str(f.path) for f in res.files]})
    print_written(res.files, as_json=json_out)


def energy_books(robot: Annotated[str, typer.Option("--robot", help="robot: a bundled name or a TOML file")]
                 = "paw-light-drive",
                 preset: Annotated[str, typer.Option("--preset", help="jump preset the --set values apply to")]
                 = "optimized",
                 set_: Annotated[Optional[list[str]], typer.Option(
                     "--set", help="a jump parameter, NAME=VALUE (repeatable)")] = None) -> None:
    """Where a jump's energy comes from and goes, from its trace: the run-time energy book of a preset (JSON)."""
    from pawjump.analysis.energy_books import preset_energy_book
    from pawjump.cli.options import parse_assignments

    book = preset_energy_book(robot, preset, parse_assignments(set_))
    _print_json("analyze energy-books", {k: round(v, 4) for k, v in book.items()})


def register(app: typer.Typer) -> None:
    analyze = typer.Typer(help="Analyses of an optimization study (thesis chapter 6).", no_args_is_help=True)
    analyze.command("rsm")(_fails_cleanly(rsm))
    analyze.command("surrogate")(_fails_cleanly(surrogate))
    analyze.command("battery")(_fails_cleanly(battery))
    analyze.command("energy-books")(_fails_cleanly(energy_books))
    app.add_typer(analyze, name="analyze")
    app.command("sensitivity")(_fails_cleanly(sensitivity))
    app.command("report")(_fails_cleanly(report))
