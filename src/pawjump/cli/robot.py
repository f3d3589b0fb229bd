"""CLI commands about the robot itself: robot (its values, sources and derived quantities), identify-belt
(thesis section 2.4.5) and robustness (the jump under perturbed uncertain values).

The library imports sit inside the commands (lazy, for start-up cost: `pawjump --help` stays quick)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Optional

import typer
from rich.console import Console
from rich.table import Table

from pawjump.cli.options import ROBOT_HELP
from pawjump.cli.contract import emit
from pawjump.cli.output import fail, print_written
from pawjump.behaviours.presets import preset_entry, presets_help
from pawjump.parameters import PARAMETER_NAMES, ParameterError
from pawjump.robot.spec import RobotSpecError

console = Console(markup=False, emoji=False)   # user input (names, sources, paths) shows as written, never as markup


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return str(value)


def robot_command(
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Every value of the robot spec with its unit, allowed range and source, and the derived quantities
    (reflected hip inertia, unsprung mass, friction, motor limits at the nominal battery, belt zeta)."""
    from pawjump.robot.spec import load_robot
    from pawjump.plant.derived import derived_values
    from pawjump.robot.sources import spec_values

    try:
        spec = load_robot(robot)
        values = spec_values(spec, robot)
    except RobotSpecError as exc:
        fail(str(exc))
    derived = {k: v.as_dict() for k, v in derived_values(spec).items()}
    if as_json:   # "derived": plain numbers (name -> value); their units, ranges and meanings beside them
        emit("robot", {"robot": spec.name, "file": str(robot) if robot else "bundled paw.toml",
                       "values": values, "derived": {k: d["value"] for k, d in derived.items()},
                       "derived_info": {k: {f: x for f, x in d.items() if f != "value"} for k, d in derived.items()}})
        return
    table = Table(title=f"{spec.name} robot values")
    for col in ("field", "value", "unit", "source"):
        table.add_column(col)
    for name, v in values.items():
        table.add_row(name, _fmt(v["value"]), v["unit"], v["source"])
    console.print(table)
    dtable = Table(title="derived")
    for col in ("quantity", "value", "unit", "meaning"):
        dtable.add_column(col)
    for name, v in derived.items():
        dtable.add_row(name, _fmt(v["value"]), v["unit"], v["description"])
    console.print(dtable)


def identify_belt_command(
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    trace: Optional[Path] = typer.Option(None, "--trace", help="Fit a measured CSV (time_s, torque_nm, "
                                                                 "shaft_angle_rad) instead of simulating the test."),
    inertia: Optional[float] = typer.Option(None, "--inertia", help="I_belt in kg m^2 at the leg for --trace "
                                                                      "(default: the robot's armature + shaft)."),
    threshold: Optional[float] = typer.Option(None, "--threshold-nm", help="Simulated test: switch the motors off "
                                                                             "at this torque (default 40 % of the "
                                                                             "current-limited torque)."),
    save_trace: Optional[Path] = typer.Option(None, "--save-trace", help="Simulated test: write hip fl's trace "
                                                                           "as a CSV that --trace reads."),
    gearbox_loss: bool = typer.Option(True, "--gearbox-loss/--no-gearbox-loss",
                                      help="Simulated test: keep the gearbox Coulomb + viscous loss on the "
                                           "shafts (the real test had it; eq. 2.33 then lumps it into C)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write Figures 2.7 and 2.8 into this folder."),
) -> None:
    """Identify the hip belt (thesis section 2.4.5): K_belt from the stretch (eq. 2.31), zeta from the first
    two ring-down peaks (eq. 2.32), C_belt = 2 zeta sqrt(K I_belt) (eq. 2.33).

    Without --trace the test runs in simulation: the robot held down on its belly with its legs and wheels
    clamped, the legs commanded to stand up until the motor torque reaches the threshold, then the motors
    switched off. I_belt is in leg-angle coordinates: the rotor and gearbox inertia times (nG nT)^2.
    """
    from pawjump.analysis.belt import BeltFitError, identify_from_trace, read_trace_csv, write_trace_csv
    from pawjump.analysis.belt_sim import identify_belt_in_simulation, robot_belt
    from pawjump.runs.belt_rig import BeltTestError, BeltTestParams
    from pawjump.robot.spec import load_robot

    from pawjump.cli import preflight

    try:
        preflight.output_dir(plot, "--plot")
        preflight.output_file(save_trace, "--save-trace")
        if inertia is not None and not (math.isfinite(inertia) and inertia > 0):
            fail(f"--inertia: must be a positive number of kg m^2, got {inertia}")
        if inertia is not None and trace is None:
            fail("--inertia: only used with --trace (the simulated test takes I_belt from the robot)")
        if save_trace is not None and trace is not None:
            fail("--save-trace: only used without --trace (it writes the simulated test's trace)")
        spec = load_robot(robot)
        if trace is not None:
            i_belt = inertia if inertia is not None else robot_belt(spec)["i_belt_kg_m2"]
            try:
                columns = read_trace_csv(trace)
            except (UnicodeDecodeError, OSError, csv.Error) as exc:
                fail(f"--trace: cannot read {str(trace)!r} as a CSV text file ({type(exc).__name__}); "
                      "give a CSV with columns time_s, torque_nm, shaft_angle_rad")
            ident = identify_from_trace(*columns, i_belt, source=str(trace))
        else:
            ident = identify_belt_in_simulation(spec, BeltTestParams(threshold_nm=threshold, gearbox_loss=gearbox_loss))
            if save_trace is not None:
                write_trace_csv(save_trace, ident.time_s, ident.torque_nm[:, 0], ident.shaft_angle_rad[:, 0])
    except (RobotSpecError, BeltFitError, BeltTestError, ValueError) as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"--save-trace: cannot write {str(save_trace)!r}: {exc.strerror or exc}")
    payload = ident.as_dict()
    written = []
    if plot is not None:
        from pawjump.analysis.belt_figures import belt_figures

        written = belt_figures(ident, plot, robot_name=spec.name)
        payload["figures"] = [str(w.path) for w in written]
    if as_json:
        emit("identify-belt", payload)
        print_written(written, as_json=True)
        return
    table = Table(title=f"{spec.name} hip belt identification ({ident.source})")
    for col in ("hip", "K_belt (N m/rad)", "zeta", "C_belt (N m s/rad)", "A1 (rad)", "A2 (rad)", "T (s)"):
        table.add_column(col)
    for h in payload["hips"]:
        table.add_row(h["hip"], *(_fmt(h[k]) for k in ("k_belt_nm_rad", "zeta", "c_belt_nm_s_rad", "a1_rad",
                                                       "a2_rad", "period_s")))
    table.add_row("mean", *(_fmt(payload[k]) for k in ("k_belt_nm_rad", "zeta", "c_belt_nm_s_rad", "a1_rad",
                                                       "a2_rad", "period_s")))
    console.print(table)
    console.print(f"I_belt = {payload['i_belt_kg_m2']:.4g} kg m^2 (leg coordinates)")
    if ident.robot_belt is not None:
        rb = ident.robot_belt
        console.print(f"robot declares K = {rb['k_belt_nm_rad']:.4g} N m/rad, C = {rb['c_belt_nm_s_rad']:.4g} "
                      f"N m s/rad (zeta = {rb['zeta']:.3g})")
    print_written(written, as_json=False)


def robustness_command(
    preset_name: str = typer.Option("optimized", "--preset", help=presets_help()),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="Override a jump parameter, NAME=VALUE."),
    perturb: float = typer.Option(0.01, "--perturb", help="Relative perturbation: each value times 1 + U(-p, p)."),
    samples: int = typer.Option(30, "--samples", help="Number of perturbed robots."),
    seed: int = typer.Option(0, "--seed", help="Random seed (same seed, same samples)."),
    field: Optional[list[str]] = typer.Option(None, "--field", help="Perturb only these robot fields "
                                                                     "(default: every value not from a thesis table)."),
    robot: Optional[str] = typer.Option(None, "--robot", help=ROBOT_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """The jump under small perturbations: every uncertain robot value (source not a thesis table T2.x) scaled
    by a uniform relative amount and the battery drawn in 36.5-38.5 V; the distribution of jump_height_m and
    step_clearance_m over the jumps that did not fail."""
    from pawjump.analysis.robustness import METRICS, robustness
    from pawjump.cli.options import parse_assignments
    from pawjump.runs.perturb import uncertain_fields
    from pawjump.robot.spec import load_robot
    from pawjump.robot.sources import robot_sources

    try:
        entry = preset_entry(preset_name)
        values = parse_assignments(set_)
        params = entry.params.replace(**{k: v for k, v in values.items() if k in PARAMETER_NAMES}
                                      if entry.kind == "behaviour" else values)
        if entry.kind == "behaviour" and robot is None:
            robot = entry.robot          # a behaviour preset carries its robot
        spec = load_robot(robot)
        fields = tuple(field) if field else uncertain_fields(robot_sources(robot))
        if not (1 <= samples <= 100_000):
            raise ParameterError(f"--samples: must be in [1, 100000], got {samples}")
        run = None
        if entry.kind == "behaviour":    # the behaviour preset in its scene, on each perturbed robot
            from pawjump.runs.jump import Scenario
            from pawjump.runs.scene import preset_run

            def run(perturbed, battery_v):
                return preset_run(entry.behaviour, values=values, robot=perturbed,
                                  scenario=Scenario(battery_voltage_v=battery_v))
        result = robustness(params, spec, fields=fields, samples=samples, perturb=perturb, seed=seed, run=run)
    except (ParameterError, RobotSpecError, ValueError) as exc:
        fail(str(exc))
    payload = {**result.as_dict(), "preset": preset_name, "params": params.as_dict(), "robot": spec.name}
    if as_json:
        emit("robustness", payload)
        return
    table = Table(title=f"{spec.name} preset {preset_name}: {samples} samples, perturb +-{perturb:.1%}, "
                        f"battery {result.battery_range_v[0]}-{result.battery_range_v[1]} V, seed {seed}")
    for col in ("metric", "mean (mm)", "std (mm)", "min (mm)", "max (mm)", "spread (mm)"):
        table.add_column(col)
    for m in METRICS:
        s = result.stats(m)
        table.add_row(m, *("-" if s[k] is None else f"{1e3 * s[k]:.1f}" for k in ("mean", "std", "min", "max", "spread")))
    console.print(table)
    console.print(f"perturbed: {', '.join(result.fields) or 'nothing'}; failures: {result.failures}"
                  + (f" ({result.failure_reasons})" if result.failures else ""))


def register(app: typer.Typer) -> None:
    app.command("robot")(robot_command)
    app.command("identify-belt")(identify_belt_command)
    app.command("robustness")(robustness_command)
