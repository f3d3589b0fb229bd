"""CLI command of the behaviour search on a step: step-search (`pawjump.optimize.step_search`).

Library imports inside the command are lazy imports (start-up cost): ``pawjump --help`` loads no MuJoCo,
numba or Optuna.
"""

from __future__ import annotations

import json
import sys
from typing import Optional

import typer

from pawjump.cli.contract import emit
from pawjump.cli.output import fail
from pawjump.parameters import PRESETS, ParameterError
from pawjump.robot.spec import RobotSpecError

TIMINGS = ("run-up", "approach")
BOUNDS = ("table", "wide")


def _one_of(option: str, value: str, allowed) -> str:
    """``value``, or ParameterError naming ``option`` and what it takes."""
    if value not in allowed:
        raise ParameterError(f"{option}: must be one of {', '.join(allowed)}, got {value!r}")
    return value


def step_search_command(
    robot: str = typer.Option("paw-light-drive", "--robot", help="Robot: a bundled name or a TOML file."),
    behaviour: str = typer.Option("landing-jump", "--behaviour", help="Behaviour to search (pawjump.behaviours.registry)."),
    height: float = typer.Option(0.15, "--height", help="Box height, m (with --steps: the stair rise)."),
    distance: str = typer.Option("2.5", "--distance",
                                 help="Distance to the box's near face, m, or comma-separated distances (the score is their mean)."),
    population: int = typer.Option(8, "--population", help="CMA-ES candidates per generation."),
    generations: int = typer.Option(6, "--generations", help="CMA-ES generations."),
    seed: int = typer.Option(1, "--seed", help="Random seed."),
    start_speed: float = typer.Option(0.0, "--start-speed", help="Rolling start, m/s (rolling-jump)."),
    sigma0: float = typer.Option(0.2, "--sigma0", help="CMA-ES initial step size (in the unit cube)."),
    max_face_contact: float = typer.Option(0.01, "--max-face-contact",
                                           help="Landing bonuses only with at most this wheel contact with a face or edge, s (negative: any)."),
    graded_face: bool = typer.Option(False, "--graded-face",
                                     help="Weight the bonuses by max-face-contact / contact instead of counting only within it."),
    timestep: Optional[float] = typer.Option(None, "--timestep", help="Simulation step, s [default: the Scenario's]."),
    min_final_speed: Optional[float] = typer.Option(None, "--min-final-speed",
                                                    help="Landing bonuses only when the run ends rolling at least this fast, m/s."),
    steps: int = typer.Option(0, "--steps", help="Stairs of this many steps instead of one box (0: a box)."),
    duration: Optional[float] = typer.Option(None, "--duration", help="Simulated time, s [default: the behaviour's]."),
    tread: float = typer.Option(1.0, "--tread", help="Stair tread, m (with --steps)."),
    freeze: str = typer.Option("", "--freeze", help="Comma-separated parameters held at their nominal values."),
    timing: str = typer.Option("run-up", "--timing", help="How the jump is timed to the step: run-up or approach."),
    jump: str = typer.Option("optimized", "--jump", help="Jump preset of the jump parameters not searched: " + ", ".join(sorted(PRESETS)) + "."),
    bounds: str = typer.Option("table", "--bounds", help="The jump parameters' bounds: table (Table 5.4) or wide (parameters.WIDE_BOUNDS)."),
    start: Optional[str] = typer.Option(None, "--start",
                                        help="JSON file whose 'values' (a search's printed result) or top level start the search."),
) -> None:
    """Search a behaviour that lands on a step (CMA-ES): one JSON line per generation on stderr as it runs,
    then the best set as one JSON object on stdout, with the `pawjump simulate` line that re-runs it."""
    from pawjump.optimize.step_search import StepSearch, parse_distances, run_step_search

    try:
        search = StepSearch(robot=robot, behaviour=behaviour, height_m=height, distances_m=tuple(parse_distances(distance)),
                            population=population, generations=generations, seed=seed, start_speed_m_s=start_speed,
                            sigma0=sigma0, max_face_contact_s=None if max_face_contact < 0 else max_face_contact,
                            graded_face=graded_face, timestep_s=timestep, min_final_speed_m_s=min_final_speed,
                            steps=steps, duration_s=duration, tread_m=tread,
                            frozen=tuple(n for n in freeze.split(",") if n), timing=_one_of("--timing", timing, TIMINGS),
                            jump=_one_of("--jump", jump, sorted(PRESETS)),
                            wide=_one_of("--bounds", bounds, BOUNDS) == "wide", start=start)
        best = run_step_search(search, on_generation=lambda line: print(json.dumps(line), file=sys.stderr, flush=True))
    except (ParameterError, RobotSpecError, ValueError) as exc:
        fail(str(exc))
    except OSError as exc:   # --start names a file that cannot be read
        fail(f"--start: cannot read {start!r}: {exc.strerror or exc}")
    emit("step-search", best)


def register(app: typer.Typer) -> None:
    app.command("step-search")(step_search_command)
