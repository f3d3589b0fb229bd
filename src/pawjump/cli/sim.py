"""CLI commands of the co-simulation: simulate, standup, standing-jump, animate.

Library imports inside the command functions are lazy imports (start-up cost): ``pawjump --help``
loads no MuJoCo, numba or Optuna.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer
from rich.console import Console
from rich.table import Table

from pawjump.cli import preflight
from pawjump.cli.options import ROBOT_HELP, parse_assignments, scene_options_given
from pawjump.cli.contract import emit
from pawjump.cli.output import fail, print_error, print_written
from pawjump.behaviours.presets import BEHAVIOUR_PRESETS, jump_preset, presets_help
from pawjump.parameters import PARAMETER_NAMES, ParameterError
from pawjump.robot.spec import RobotSpecError, load_robot
from pawjump.study.tables import check_table_path, write_table

console = Console(markup=False, emoji=False)   # robot names, presets and paths show as written, never as Rich markup
err_console = Console(stderr=True, markup=False, emoji=False)
BEHAVIOUR_HELP = ("Behaviour: jump, landing-jump, rolling-jump, flight-law-jump, rolling-flight-law-jump, stairs-jump, "
                  "step-down (pawjump.behaviours.registry; --set sets its parameters).")
PRESET_HELP = presets_help()
ENGINE_HELP = ("Physics engine: mujoco (the numba kernel around MuJoCo) or drake (the same controller and "
               "drivetrain on Drake's MultibodyPlant, open ground only; pip install pawjump[drake]; docs/validation.md).")


def _robot_or_fail(robot: str | None):
    """``load_robot(robot)``, or the one-line error and exit status 2."""
    try:
        return load_robot(robot)
    except RobotSpecError as exc:
        fail(str(exc))


def _print_metrics(title: str, metrics: dict[str, Any]) -> None:
    table = Table(title=title, show_header=False)
    for key, value in metrics.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    console.print(table)


def headlined(metrics: dict[str, Any], height_reference: str) -> dict[str, Any]:
    """``metrics`` with the crossing height and step clearance of convention ``height_reference`` (tyre,
    hub) first: the rows a table headlines (`pawjump.metrics.conventions`)."""
    from pawjump.metrics.conventions import HEIGHT_KEYS

    first = [k for k in HEIGHT_KEYS[height_reference] if k in metrics]
    return {**{k: metrics[k] for k in first}, **{k: v for k, v in metrics.items() if k not in first}}


def simulate_command(
    ctx: typer.Context,
    preset_name: str = typer.Option("optimized", "--preset", help=PRESET_HELP),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="Override a parameter, NAME=VALUE (SI, radians)."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    battery_v: Optional[float] = typer.Option(None, "--battery-v", help="Battery voltage override (V)."),
    obstacle_height: Optional[float] = typer.Option(None, "--obstacle-height", help="Put a step of this height (m) in the path."),
    obstacle_distance: float = typer.Option(2.5, "--obstacle-distance", help="Its near edge, m ahead of the start."),
    time_to_obstacle: bool = typer.Option(True, "--time-to-obstacle/--no-time-to-obstacle",
                                          help="Roll at omega1 until the jump's crossing point meets the edge."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the thesis-style figures to this folder."),
    trace: Optional[Path] = typer.Option(None, "--trace", help="Write the run's time series to this .csv or .parquet file, with its provenance (version, robot, preset, parameters, engine, git commit): Parquet schema metadata, or a CSV's first line '# pawjump_provenance: {...}' (pandas: read_csv(..., comment='#'))."),
    behaviour_name: str = typer.Option("jump", "--behaviour",
                                       help=BEHAVIOUR_HELP),
    obstacle_length: Optional[float] = typer.Option(None, "--obstacle-length", help="Length of the step's top, m [default: 3]."),
    steps: Optional[int] = typer.Option(None, "--steps", help="Stairs of this many steps (first face at --obstacle-distance)."),
    step_rise: float = typer.Option(0.15, "--step-rise", help="Rise of each stair, m."),
    step_tread: float = typer.Option(0.5, "--step-tread", help="Tread (depth) of each stair, m."),
    drop: Optional[float] = typer.Option(None, "--drop", help="Start on a platform this high (m) ending at --obstacle-distance."),
    start_speed: float = typer.Option(0.0, "--start-speed", help="Rolling start at this speed, m/s (rolling-jump, step-down)."),
    allow_body_contact: str = typer.Option("none", "--allow-body-contact",
                                           help="none (any body contact is a strike) or rear (thesis Figure 6.9)."),
    duration: Optional[float] = typer.Option(None, "--duration", help="Simulated time, s [default: the behaviour's]."),
    timing: str = typer.Option("run-up", "--timing",
                               help="How a jump is timed to a step: run-up (roll at omega1 after the acceleration "
                                    "phase) or approach (roll at --start-speed before a rolling-start behaviour: "
                                    "the same jump from every distance)."),
    engine: str = typer.Option("mujoco", "--engine", help=ENGINE_HELP),
    height_reference: str = typer.Option("tyre", "--height-reference",
                                         help="Height convention the table headlines: tyre (the wheels' lowest "
                                              "points, jump_height_m) or hub (the wheel centres, jump_height_hub_m); "
                                              "both are in the metrics (docs/calibration.md)."),
) -> None:
    """Simulate the five-phase running jump (thesis section 5.1), or another --behaviour, and print its metrics.

    With --obstacle-height the robot runs at a real step (--steps: stairs, --drop: a step down); by default
    the jump is timed from the distance to it and the wheels roll on after landing. The metrics include
    the outcome: obstacle_cleared, landed_on_step, steps_climbed, final_speed_m_s, max_landing_impact_n.
    """
    from pawjump.metrics.conventions import check_height_reference
    from pawjump.plant.drake_engine import check_engine
    from pawjump.runs.jump import simulate
    from pawjump.runs.request import (behaviour_preset_run, check_behaviour_preset, scenario_from_options,
                                      scene_run_from_options, uses_scene_run, with_outcome)

    scene_options = dict(behaviour_name=behaviour_name, obstacle_length=obstacle_length, steps=steps,
                         step_rise=step_rise, step_tread=step_tread, drop=drop, start_speed=start_speed,
                         allow_body_contact=allow_body_contact, duration=duration, timing=timing)
    try:
        check_height_reference(height_reference)
        preflight.output_dir(plot, "--plot")
        if trace is not None:
            check_table_path(trace, "--trace")
            preflight.output_file(trace, "--trace")
        keep = plot is not None or trace is not None
        check_engine(engine, obstacle=obstacle_height)
        if engine != "mujoco" and (preset_name in BEHAVIOUR_PRESETS or uses_scene_run(**scene_options)):
            raise ValueError(f"--engine {engine}: runs the thesis jump only (a jump preset, --behaviour jump)")
        if preset_name in BEHAVIOUR_PRESETS:
            from pawjump.runs.scene import simulate_run

            overrides = scene_options_given(ctx, obstacle_height=obstacle_height, obstacle_distance=obstacle_distance,
                                            obstacle_length=obstacle_length, steps=steps, step_rise=step_rise,
                                            step_tread=step_tread, drop=drop)
            given = scene_options_given(ctx, start_speed=start_speed, timing=timing)
            check_behaviour_preset(preset_name, behaviour_given=behaviour_name != "jump")
            run = behaviour_preset_run(preset_name, parse_assignments(set_), robot, battery_v, duration,
                                       scene_overrides=overrides, start_speed=given.get("start_speed"),
                                       timing=given.get("timing"))
            result, spec = simulate_run(run, keep_trace=keep), run.robot
        else:
            values = parse_assignments(set_)
            scene_run = uses_scene_run(**scene_options)
            # with a behaviour, --set mixes the eight jump parameters and the behaviour's own (run_behaviour checks those)
            params = jump_preset(preset_name).replace(**({k: v for k, v in values.items() if k in PARAMETER_NAMES}
                                                    if scene_run else values))
            spec = load_robot(robot)
            if scene_run:
                result = scene_run_from_options(params, values, spec, battery_v, obstacle_height, obstacle_distance,
                                                time_to_obstacle, keep_trace=keep, **scene_options)
            else:
                scenario = scenario_from_options(params, spec, battery_v, obstacle_height, obstacle_distance,
                                                 time_to_obstacle)
                result = with_outcome(simulate(params, robot=spec, scenario=scenario, keep_trace=True,
                                               engine=engine), spec,
                                      obstacle_height, obstacle_distance)
    except (ParameterError, RobotSpecError, ValueError) as exc:
        fail(str(exc))
    payload = {**result.metrics, "params": result.params.as_dict() if result.params is not None else None,
               "preset": preset_name, "robot": spec.name, "height_reference": height_reference}
    label = preset_name if not set_ else f"{preset_name} with --set"   # what the figures and the trace name
    written = []
    try:   # checked before the run; a disk that fills meanwhile is still one line (the old file or none is left)
        if trace is not None:
            from pawjump.study.provenance import trace_provenance

            provenance = trace_provenance(spec, preset=label, params=payload["params"], engine=engine)
            payload["trace"] = str(write_table(result.to_dataframe(), trace, "--trace", provenance=provenance))
        if plot is not None:
            from pawjump.viz.plots import jump_figures

            written = jump_figures(result, plot, spec, preset=label)
            payload["figures"] = [str(w.path) for w in written]
    except OSError as exc:
        fail(f"cannot write {getattr(exc, 'filename', None) or trace or plot!s}: {exc.strerror or exc}")
    if as_json:
        emit("simulate", payload)
        print_written(written, as_json=True)
        return
    _print_metrics(f"{spec.name} running jump, preset {preset_name} (heights: {height_reference} convention)",
                   headlined(result.metrics, height_reference))
    if trace is not None:
        console.print(f"wrote {payload['trace']}", highlight=False)
    print_written(written, as_json=False)


def standup_command(
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the hip angle and torque figures here."),
    engine: str = typer.Option("mujoco", "--engine", help=ENGINE_HELP),
) -> None:
    """Stand up from lying on the belly (thesis section 2.6)."""
    from pawjump.plant.drake_engine import check_engine
    from pawjump.runs.manoeuvres import stand_up

    try:
        preflight.output_dir(plot, "--plot")
        check_engine(engine)
    except ValueError as exc:
        fail(str(exc))
    spec = _robot_or_fail(robot)
    try:
        result = stand_up(robot=spec, engine=engine)
    except ValueError as exc:   # a robot the engine does not run (Drake: torque motors only)
        fail(str(exc))
    payload = dict(result.metrics)
    written = []
    if plot is not None:
        from pawjump.viz.plots import standup_figures

        written = standup_figures(result, plot, robot_name=spec.name)
        payload["figures"] = [str(w.path) for w in written]
    if as_json:
        emit("standup", payload)
        print_written(written, as_json=True)
        return
    _print_metrics(f"{spec.name} stand-up", payload)
    print_written(written, as_json=False)


def standing_jump_command(
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Standing jump without run-up (thesis section 4.3): CG velocity when the rear wheels leave the ground."""
    from pawjump.runs.manoeuvres import standing_jump

    spec = _robot_or_fail(robot)
    result = standing_jump(robot=spec)
    if as_json:
        emit("standing-jump", dict(result.metrics))
        return
    _print_metrics(f"{spec.name} standing jump", result.metrics)


def animate_command(
    ctx: typer.Context,
    preset_name: str = typer.Option("optimized", "--preset", help=PRESET_HELP),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="Override a parameter, NAME=VALUE."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    out: Path = typer.Option(Path("jump.gif"), "--out", help="Output file (.gif or .mp4)."),
    fps: int = typer.Option(50, "--fps", min=5, max=200, help="Frames per second of simulated time."),
    renderer: str = typer.Option("auto", "--renderer", help="auto, mujoco (offscreen GL) or matplotlib."),
    obstacle_height: Optional[float] = typer.Option(None, "--obstacle-height", help="Put a step of this height (m) in the path."),
    obstacle_distance: float = typer.Option(2.5, "--obstacle-distance", help="Its near edge, m ahead of the start."),
    time_to_obstacle: bool = typer.Option(True, "--time-to-obstacle/--no-time-to-obstacle",
                                          help="Roll at omega1 until the jump's crossing point meets the edge."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (the wrote line goes to stderr)."),
) -> None:
    """Side-view animation of the jump: MuJoCo offscreen rendering where GL works, else a matplotlib side view."""
    from pawjump.runs.request import behaviour_preset_run, scenario_from_options
    from pawjump.viz.animate import animate_behaviour, animate_jump

    if renderer not in ("auto", "mujoco", "matplotlib"):
        fail(f"--renderer: must be auto, mujoco or matplotlib, got {renderer!r}")
    try:
        preflight.output_file(out, "--out", suffixes=(".gif", ".mp4"))
        if preset_name in BEHAVIOUR_PRESETS:
            overrides = scene_options_given(ctx, obstacle_height=obstacle_height, obstacle_distance=obstacle_distance)
            run = behaviour_preset_run(preset_name, parse_assignments(set_), robot, None, None, scene_overrides=overrides)
            used, _ = animate_behaviour(run, out, fps=fps, renderer=renderer,
                                        preset=preset_name if not set_ else f"{preset_name} with --set")
            _animation_written(out, used, fps, preset_name, run.robot.name, as_json,
                               f"side-view animation of the {preset_name} behaviour with its scene")
            return
        params = jump_preset(preset_name).replace(**parse_assignments(set_))
        spec = load_robot(robot)
        scenario = scenario_from_options(params, spec, None, obstacle_height, obstacle_distance, time_to_obstacle)
        used = animate_jump(params, spec, out, fps=fps, renderer=renderer, scenario=scenario,
                            preset=preset_name if not set_ else f"{preset_name} with --set")
    except (ParameterError, RobotSpecError, ValueError) as exc:
        fail(str(exc))
    except OSError as exc:   # checked before the run; a disk that fills while encoding (the old file or none is left)
        print_error(f"--out: cannot write {str(out)!r}: {exc.strerror or exc}", console=err_console)
        raise typer.Exit(1) from None
    _animation_written(out, used, fps, preset_name, spec.name, as_json,
                       f"side-view animation of the {preset_name} jump, time stamp and distance marks")


def _animation_written(out: Path, renderer: str, fps: int, preset: str, robot: str, as_json: bool, what: str) -> None:
    """The animation's JSON object (--json) and its wrote line (on stderr beside --json)."""
    if as_json:
        emit("animate", {"file": str(out), "renderer": renderer, "fps": fps, "preset": preset, "robot": robot})
    (err_console if as_json else console).print(f"wrote {out}: {what}, {fps} frames per simulated second "
                                                f"({renderer} renderer)", highlight=False)


def register(app: typer.Typer) -> None:
    app.command("simulate")(simulate_command)
    app.command("standup")(standup_command)
    app.command("standing-jump")(standing_jump_command)
    app.command("animate")(animate_command)
