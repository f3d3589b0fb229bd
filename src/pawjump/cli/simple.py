"""CLI commands of the simple model: ``simple`` (one stance) and ``pi-sweep`` (the chapter 4 study).

Library imports inside the command functions are lazy imports (start-up cost): ``pawjump --help``
loads no MuJoCo, numba or Optuna.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Annotated, Optional

import typer

from pawjump.cli.contract import emit
from pawjump.cli.output import fail

SET_HELP = (
    "Override an input, NAME=VALUE in SI units and radians; repeatable. Names: l, m, k, I, d_e, g, "
    "theta0, thetadot0, gamma0, gammadot0, d0, d0dot. Defaults: thesis Tables 4.2 and 4.3."
)


def _parse_sets(items: list[str]) -> dict[str, float]:
    values: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            fail(f"--set: expected NAME=VALUE, got {item!r}")
        try:
            values[name.strip()] = float(text)
        except ValueError:
            fail(f"--set {name.strip()}: expected a number, got {text!r}")
    return values


def simple(
    set_: Annotated[list[str], typer.Option("--set", help=SET_HELP)] = [],  # noqa: B006 - typer default
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    method: Annotated[str, typer.Option(help="solve_ivp method.")] = "RK45",
    rtol: Annotated[float, typer.Option(help="Relative tolerance.")] = 1e-6,
    atol: Annotated[float, typer.Option(help="Absolute tolerance.")] = 1e-9,
    t_max: Annotated[float, typer.Option("--t-max", help="Stance time limit [s].")] = 1.0,
    max_step: Annotated[float, typer.Option("--max-step", help="Largest solver step [s] (inf: no limit).")] = math.inf,
) -> None:
    """Solve the simple 2-DOF model's stance to takeoff (exit status 1 when it never takes off)."""
    from pawjump.simple import SimpleModelError, SolveOptions, pi_groups_of, solve_stance, split_inputs
    from pawjump.simple.params import INPUT_NAMES

    try:
        params, initial = split_inputs(_parse_sets(set_))
        options = SolveOptions(method=method, rtol=rtol, atol=atol, t_max_s=t_max, max_step_s=max_step)
        result = solve_stance(params, initial, options=options)
    except SimpleModelError as exc:
        fail(f"--set {exc}" if str(exc).split(":")[0] in INPUT_NAMES else str(exc))
    summary = {**result.to_dict(), "pi_groups": pi_groups_of(result).as_dict()}
    if as_json:
        emit("simple", summary)
    else:
        _print_result(result)
    if not result.took_off:
        if not as_json:
            typer.echo(f"no takeoff: the stance ended by {result.takeoff_event} at t = {result.end_time_s:.4g} s", err=True)
        raise typer.Exit(1)


def _print_result(result) -> None:
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    table = Table(title="simple model stance", show_header=True)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [("ended by", result.takeoff_event), ("end of stance [s]", f"{result.end_time_s:.4f}")]
    if result.took_off:
        direction = "upward" if result.upward else "descending"
        rows += [
            ("takeoff velocity [m/s]", f"{result.takeoff_velocity_m_s:.4f}"),
            ("takeoff angle [rad]", f"{result.takeoff_angle_rad:.4f} ({direction})"),
        ]
    rows += [
        ("min normal force [N]", f"{result.min_normal_force_n:.2f}"),
        ("peak friction ratio |Fx/N|", f"{result.peak_friction_ratio:.3f}"),
        ("peak hip torque [N m]", f"{result.peak_hip_torque_nm:.3f}"),
        ("hip work [J]", f"{result.hip_work_j:.4f}"),
        ("energy balance error [J]", f"{result.energy_balance_error_j:.2e}"),
    ]
    for name, value in rows:
        table.add_row(Text(name), Text(value))
    Console(markup=False, emoji=False).print(table)


def pi_sweep(
    vary: Annotated[str, typer.Option(help="Comma-separated Table 4.7 variables: d_e, d0, l, m, I, k.")] = "d_e,d0,l,m,I,k",
    grid: Annotated[str, typer.Option(help="full (factorial) or oat (one at a time about the base).")] = "full",
    out: Annotated[str, typer.Option(help="Output folder for runs, trends and figures: new, empty or an earlier "
                                          "sweep's (--force for another).")] = "out/pi-sweep",
    fmt: Annotated[str, typer.Option("--format", help="Runs file format: csv or parquet.")] = "csv",
    workers: Annotated[Optional[int], typer.Option(help="Worker processes (default: all CPUs).")] = None,
    figures: Annotated[bool, typer.Option(help="Write Figures 4.3-4.6.")] = True,
    force: Annotated[bool, typer.Option(help="Write into a folder that is not empty and holds no earlier sweep.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object (the wrote lines go to stderr).")] = False,
) -> None:
    """Sweep the simple model over the Table 4.7 ranges; write runs, pi groups, trends and figures."""
    from rich.progress import Progress

    from pawjump.simple import SimpleModelError
    from pawjump.simple.sweep import build_grid, parse_vary, run_sweep, write_runs
    from pawjump.simple.trends import trends_markdown, trends_table

    from pawjump.cli import preflight
    from pawjump.files import atomic_path, write_text

    if fmt not in ("csv", "parquet"):
        fail(f"--format: must be csv or parquet, got {fmt!r}")
    try:
        points = build_grid(parse_vary(vary), grid)
        preflight.output_folder(out, "--out", force=force, markers=("summary.json",))
    except (SimpleModelError, preflight.PreflightError) as exc:
        fail(str(exc))
    out = Path(out)
    if workers is not None and not 1 <= workers <= 1024:
        fail(f"--workers: must be in [1, 1024], got {workers}")
    start = time.perf_counter()
    from rich.console import Console

    with Progress(transient=True, console=Console(stderr=True)) as bar:   # progress on stderr: stdout holds the results
        task = bar.add_task(f"{len(points)} runs", total=len(points))
        try:
            runs = run_sweep(points, workers=workers, progress=lambda n: bar.advance(task, n))
        except SimpleModelError as exc:
            fail(str(exc))
    wall_s = time.perf_counter() - start
    runs_path = out / f"runs.{fmt}"
    try:   # checked before the sweep; a disk that fills meanwhile is one line, not a traceback
        out.mkdir(parents=True, exist_ok=True)
        write_runs(runs, runs_path)
        table = trends_table(runs)
        with atomic_path(out / "trends.csv") as tmp:
            table.to_csv(tmp, index=False)
        write_text(out / "trends.md", trends_markdown(table))
        written = []
        if figures:
            from pawjump.simple.figures import write_figures

            written = write_figures(runs, out)
    except SimpleModelError as exc:
        fail(f"--format: {exc}")
    except OSError as exc:
        fail(f"--out: cannot write {str(exc.filename or out)!r}: {exc.strerror or exc}", code=1)
    summary = {
        "runs": len(runs),
        "took_off": int(runs["took_off"].sum()),
        "upward": int(runs["upward"].sum()),
        "events": {str(k): int(v) for k, v in runs["takeoff_event"].value_counts().items()},
        "wall_time_s": wall_s,
        "runs_file": str(runs_path),
        "figures": [str(w.path) for w in written],
    }
    try:
        write_text(out / "summary.json", json.dumps(summary, indent=2))
    except OSError as exc:
        fail(f"--out: cannot write {str(out / 'summary.json')!r}: {exc.strerror or exc}", code=1)
    if as_json:
        emit("pi-sweep", summary)
    typer.echo(f"{len(runs)} runs in {wall_s:.1f} s ({summary['took_off']} took off, {summary['upward']} upward); "
               f"wrote {runs_path}, trends.md, {len(written)} figures to {out}", err=as_json)
    for w in written:
        typer.echo(w.line(), err=as_json)


def register(app: typer.Typer) -> None:
    app.command("simple")(simple)
    app.command("pi-sweep")(pi_sweep)
