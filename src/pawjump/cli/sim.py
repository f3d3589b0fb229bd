"""CLI commands of the co-simulation: simulate, standup, standing-jump, animate.

Library imports inside the command functions are lazy imports (start-up cost): ``pawjump --help``
loads no MuJoCo, numba or Optuna.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from pawjump import preflight
from pawjump.parameters import PRESETS, ParameterError, preset
from pawjump.robot import RobotSpecError, load_robot
from pawjump.tables import check_table_path, write_table

console = Console()
err_console = Console(stderr=True)
ROBOT_HELP = "Robot: paw, paw-light-drive, wlq-light or a TOML file [default: paw]."


def parse_assignments(items: list[str] | None) -> dict[str, float]:
    """Parse ``NAME=VALUE`` strings into floats; the error names the offending item."""
    out: dict[str, float] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"--set {item!r}: expected NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            raise ParameterError(f"{name}: expected a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ParameterError(f"{name}: must be finite, got {value}")
        out[name] = number
    return out


def _fail(message: str) -> None:
    err_console.print(f"[red]error:[/red] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code=2)


def _robot_or_fail(robot: str | None):
    """``load_robot(robot)``, or the one-line error and exit status 2."""
    try:
        return load_robot(robot)
    except RobotSpecError as exc:
        _fail(str(exc))


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    return value


def _print_metrics(title: str, metrics: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in metrics.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    console.print(table)


def scenario_from_options(params, spec, battery_v, obstacle_height, obstacle_distance, time_to_obstacle):
    """The Scenario the simulate/animate options describe (an obstacle run lasts 1.6 s plus the rolling)."""
    from pawjump.behaviours import JumpTiming
    from pawjump.model import Obstacle
    from pawjump.simulation import Scenario, plan_for_obstacle

    scenario = Scenario(battery_voltage_v=battery_v)
    if obstacle_height is None:
        return scenario
    obstacle = Obstacle(height_m=obstacle_height, distance_m=obstacle_distance)
    timing = (plan_for_obstacle(params, obstacle, robot=spec, scenario=scenario) if time_to_obstacle
              else JumpTiming(resume_rolling_s=0.3))
    return Scenario(battery_voltage_v=battery_v, obstacle=obstacle, timing=timing, duration_s=1.6,
                    stop_after_landing_s=0.3)


def simulate_command(
    preset_name: str = typer.Option("optimized", "--preset", help=f"Parameter preset: {', '.join(PRESETS)}."),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="Override a parameter, NAME=VALUE (SI, radians)."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    battery_v: Optional[float] = typer.Option(None, "--battery-v", help="Battery voltage override (V)."),
    obstacle_height: Optional[float] = typer.Option(None, "--obstacle-height", help="Put a step of this height (m) in the path."),
    obstacle_distance: float = typer.Option(2.5, "--obstacle-distance", help="Its near edge, m ahead of the start."),
    time_to_obstacle: bool = typer.Option(True, "--time-to-obstacle/--no-time-to-obstacle",
                                          help="Roll at omega1 until the jump's crossing point meets the edge."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the thesis-style figures to this folder."),
    trace: Optional[Path] = typer.Option(None, "--trace", help="Write the run's time series to this .csv or .parquet file."),
) -> None:
    """Simulate the five-phase running jump (thesis section 5.1) and print its metrics.

    With --obstacle-height the robot runs at a real step; by default the jump is timed from the distance
    to it and the wheels roll on after landing (obstacle_cleared in the metrics).
    """
    from pawjump.simulation import simulate

    try:
        preflight.output_dir(plot, "--plot")
        params = preset(preset_name).replace(**parse_assignments(set_))
        spec = load_robot(robot)
        scenario = scenario_from_options(params, spec, battery_v, obstacle_height, obstacle_distance, time_to_obstacle)
        if trace is not None:
            check_table_path(trace, "--trace")
    except (ParameterError, RobotSpecError, ValueError) as exc:
        _fail(str(exc))
    result = simulate(params, robot=spec, scenario=scenario, keep_trace=plot is not None or trace is not None)
    payload = {**result.metrics, "params": params.as_dict(), "preset": preset_name, "robot": spec.name}
    if trace is not None:
        payload["trace"] = str(write_table(result.to_dataframe(), trace, "--trace"))
    if plot is not None:
        from pawjump.plots import jump_figures

        payload["figures"] = [str(p) for p in jump_figures(result, plot, spec)]
    if as_json:
        print(json.dumps(_jsonable(payload)))
        return
    _print_metrics(f"{spec.name} running jump, preset {preset_name}", result.metrics)
    if trace is not None:
        console.print(f"wrote {payload['trace']}", highlight=False)


def standup_command(
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the hip angle and torque figures here."),
) -> None:
    """Stand up from lying on the belly (thesis section 2.6)."""
    from pawjump.manoeuvres import stand_up

    try:
        preflight.output_dir(plot, "--plot")
    except ValueError as exc:
        _fail(str(exc))
    spec = _robot_or_fail(robot)
    result = stand_up(robot=spec)
    payload = result.metrics()
    if plot is not None:
        payload["figures"] = [str(p) for p in _standup_figures(result, plot)]
    if as_json:
        print(json.dumps(_jsonable(payload)))
        return
    _print_metrics(f"{spec.name} stand-up", payload)


def _standup_figures(result, out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    tr = result.trace
    paths = []
    for column, label, name in (("hip_angle_rad", "hip angle (rad)", "standup_hip_angles.png"),
                                ("hip_torque_nm", "hip torque (N m)", "standup_hip_torques.png")):
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(tr.time_s, tr[column][:, 0], label="front actual")
        if column == "hip_angle_rad":
            ax.plot(tr.time_s, tr["hip_desired_rad"][:, 0], "--", label="front desired")
        ax.plot(tr.time_s, tr[column][:, 2], label="rear actual")
        ax.set(xlabel="time (s)", ylabel=label, title="Stand-up (Figures 2.12/2.13)")
        ax.legend(fontsize=8); ax.grid(alpha=0.3)
        fig.tight_layout(); fig.savefig(out_dir / name, dpi=110); plt.close(fig)
        paths.append(out_dir / name)
    return paths


def standing_jump_command(
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Standing jump without run-up (thesis section 4.3): CG velocity when the rear wheels leave the ground."""
    from pawjump.manoeuvres import standing_jump

    spec = _robot_or_fail(robot)
    result = standing_jump(robot=spec)
    if as_json:
        print(json.dumps(_jsonable(result.metrics())))
        return
    _print_metrics(f"{spec.name} standing jump", result.metrics())


def animate_command(
    preset_name: str = typer.Option("optimized", "--preset", help=f"Parameter preset: {', '.join(PRESETS)}."),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="Override a parameter, NAME=VALUE."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    out: Path = typer.Option(Path("jump.gif"), "--out", help="Output file (.gif or .mp4)."),
    fps: int = typer.Option(50, "--fps", min=5, max=200, help="Frames per second of simulated time."),
    renderer: str = typer.Option("auto", "--renderer", help="auto, mujoco (offscreen GL) or matplotlib."),
    obstacle_height: Optional[float] = typer.Option(None, "--obstacle-height", help="Put a step of this height (m) in the path."),
    obstacle_distance: float = typer.Option(2.5, "--obstacle-distance", help="Its near edge, m ahead of the start."),
    time_to_obstacle: bool = typer.Option(True, "--time-to-obstacle/--no-time-to-obstacle",
                                          help="Roll at omega1 until the jump's crossing point meets the edge."),
) -> None:
    """Side-view animation of the jump: MuJoCo offscreen rendering where GL works, else a matplotlib side view."""
    from pawjump.animate import animate_jump

    if renderer not in ("auto", "mujoco", "matplotlib"):
        _fail(f"--renderer: must be auto, mujoco or matplotlib, got {renderer!r}")
    try:
        preflight.output_file(out, "--out", suffixes=(".gif", ".mp4"))
        params = preset(preset_name).replace(**parse_assignments(set_))
        spec = load_robot(robot)
        scenario = scenario_from_options(params, spec, None, obstacle_height, obstacle_distance, time_to_obstacle)
        used = animate_jump(params, spec, out, fps=fps, renderer=renderer, scenario=scenario)
    except (ParameterError, RobotSpecError, ValueError) as exc:
        _fail(str(exc))
    console.print(f"wrote {out} ({used} renderer)")


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_command)
    app.command("standup")(standup_command)
    app.command("standing-jump")(standing_jump_command)
    app.command("animate")(animate_command)
