"""CLI commands that take the robot or its results out of pawjump: export-mjcf, view, export-trials."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from pawjump.cli.options import ROBOT_HELP
from pawjump.cli.output import fail
from pawjump.behaviours.presets import presets_help
from pawjump.parameters import ParameterError
from pawjump.robot.spec import RobotSpecError


def export_mjcf_command(
    out: str = typer.Option(..., "--out", help="Folder to write paw.xml, scene.xml and README.md into (new or empty; --force for another)."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    obstacle_height: Optional[float] = typer.Option(None, "--obstacle-height", help="Put a step of this height (m) in the scene."),
    obstacle_distance: float = typer.Option(2.5, "--obstacle-distance", help="Its near edge, m ahead of the start."),
    motor_model: Optional[str] = typer.Option(None, "--motor-model",
                                              help="kernel (torque servos) or mujoco (MuJoCo dcmotors with their "
                                                   "on-board PID) [default: the robot file's motor_model]."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (the wrote lines go to stderr)."),
    force: bool = typer.Option(False, "--force", help="Write into an existing folder that is not empty and is not an "
                                                      "earlier export (its paw.xml, scene.xml and README.md are replaced)."),
) -> None:
    """Write the robot as a MuJoCo Menagerie-style folder (open it with python -m mujoco.viewer --mjcf DIR/scene.xml)."""
    from pawjump.cli import preflight
    from pawjump.viz.mjcf_export import export_mjcf, robot_source_text
    from pawjump.plant.model import Obstacle
    from pawjump.robot.spec import load_robot

    try:
        preflight.output_folder(out, "--out", force=force, markers=("paw.xml", "scene.xml"))   # a re-export is fine
        spec = load_robot(robot)
        if motor_model is not None:
            spec = spec.replace(motor_model=motor_model)
        obstacle = None if obstacle_height is None else Obstacle(height_m=obstacle_height, distance_m=obstacle_distance)
        folder = export_mjcf(out, spec, robot_toml_text=robot_source_text(robot), obstacle=obstacle)
    except (RobotSpecError, ValueError, OSError) as exc:
        fail(str(exc))
    if as_json:
        from pawjump.cli.contract import emit

        emit("export-mjcf", {"robot": spec.name, "folder": str(out), "files": [str(p) for p in folder.files]})
    for path in folder.files:
        typer.echo(f"wrote {path}", err=as_json)


def view_command(
    preset_name: str = typer.Option("optimized", "--preset", help=presets_help()),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="Override a parameter, NAME=VALUE (SI, radians)."),
    standup: bool = typer.Option(False, "--standup", help="Replay the stand-up (thesis section 2.6) instead of the jump."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    fps: float = typer.Option(60.0, "--fps", help="Frames per second of simulated time shown."),
) -> None:
    """Replay a simulated jump (or the stand-up) in MuJoCo's viewer, in real time; close the window to quit."""
    from pawjump.behaviours.presets import preset_entry
    from pawjump.cli.options import parse_assignments
    from pawjump.runs.request import behaviour_preset_run
    from pawjump.runs.replay import behaviour_replay, jump_replay, standup_replay
    from pawjump.robot.spec import load_robot
    from pawjump.viz.viewer import NoDisplayError, check_display, play

    try:
        entry = preset_entry(preset_name)   # an unknown preset is named (with every preset) before the display
        check_display()
        spec = load_robot(robot)
        if standup:
            replay = standup_replay(spec, fps=fps)
        elif entry.kind == "behaviour":     # a behaviour preset: its robot (or --robot) in its scene
            run = behaviour_preset_run(preset_name, parse_assignments(set_), None if robot is None else str(robot), None, None)
            replay, _ = behaviour_replay(run, fps=fps)
        else:
            replay = jump_replay(entry.params.replace(**parse_assignments(set_)), spec, fps=fps)
    except NoDisplayError as exc:
        fail(str(exc), code=1)
    except (ParameterError, RobotSpecError, ValueError) as exc:
        fail(str(exc))
    try:
        play(replay)
    except NoDisplayError as exc:
        fail(str(exc), code=1)


def export_trials_command(
    storage: str = typer.Option(..., "--storage", help="Optuna storage: SQLAlchemy URL (sqlite:///file.db) or SQLite file."),
    study: str = typer.Option(..., "--study", help="Study name."),
    out: Path = typer.Option(..., "--out", help="Table to write: .csv or .parquet, with the study's provenance "
                                                 "(Parquet metadata, or a CSV's first line '# pawjump_provenance: ...')."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (the wrote line goes to stderr)."),
) -> None:
    """Write every trial of a study (parameters, height, state, failure reason, all metrics) as one table."""
    from pawjump.study.store import StoreError, trials_dataframe
    from pawjump.study.tables import check_table_path, write_table

    from pawjump.cli import preflight

    try:
        check_table_path(out)
        preflight.output_file(out, "--out")
        with preflight.store_errors(storage):
            frame = trials_dataframe(storage, study)
            provenance = _study_provenance(storage, study)
        path = write_table(frame, out, provenance=provenance)
    except (StoreError, ValueError) as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"--out: cannot write {str(out)!r}: {exc.strerror or exc}")
    if as_json:
        from pawjump.cli.contract import emit

        emit("export-trials", {"file": str(path), "study": study, "trials": len(frame),
                               "robot": provenance.get("robot_name"), "columns": [str(c) for c in frame.columns]})
    typer.echo(f"wrote {path} ({len(frame)} trials)", err=as_json)


def _study_provenance(storage: str, study: str) -> dict:
    """What the exported table records: the study's provenance (version, date, robot name and hash, step;
    the robot's whole spec left out) with the study's name and the exporting pawjump's version."""
    from pawjump import __version__
    from pawjump.analysis.data import reader_url
    from pawjump.study.provenance import git_commit
    from pawjump.study.store import study_metadata

    stored = dict(study_metadata(reader_url(storage), study).get("provenance") or {})
    stored.pop("robot_spec", None)
    return {**stored, "study": study, "exported_by": __version__, "git_sha": git_commit()}


def register(app: typer.Typer) -> None:
    app.command("export-mjcf")(export_mjcf_command)
    app.command("view")(view_command)
    app.command("export-trials")(export_trials_command)
