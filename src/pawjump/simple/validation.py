"""Validation of the simple model against the full model's standing jump (thesis section 4.3).

The full model (``pawjump.runs.manoeuvres.standing_jump``, see docs/CONTRACTS.md) is run once; its rear-leg
state when the front legs leave the ground becomes the simple model's initial conditions, and the two
models' takeoff velocity and angle are compared. The simple model is also run from the thesis's own
Table 4.3 initial conditions for reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from pawjump.robot.spec import load_robot
from pawjump.simple.params import TABLE_4_3, InitialConditions, SimpleParams
from pawjump.simple.solve import SolveOptions, StanceResult, solve_stance


@dataclass(frozen=True)
class ValidationResult:
    """Takeoff velocity [m/s] and angle [rad] of both models, and the simple model's runs."""

    full_takeoff_velocity_m_s: float
    full_takeoff_angle_rad: float
    initial: InitialConditions
    simple: StanceResult
    simple_table_4_3: StanceResult

    @property
    def velocity_difference_m_s(self) -> float:
        """Simple minus full takeoff velocity [m/s]."""
        return self.simple.takeoff_velocity_m_s - self.full_takeoff_velocity_m_s

    @property
    def velocity_relative_difference(self) -> float:
        return self.velocity_difference_m_s / self.full_takeoff_velocity_m_s

    @property
    def angle_difference_rad(self) -> float:
        """Simple minus full takeoff angle [rad]."""
        return self.simple.takeoff_angle_rad - self.full_takeoff_angle_rad


def simple_params_from_robot(robot: object) -> SimpleParams:
    """Table 4.2 from a robot spec (``pawjump.robot.spec.RobotSpec``), as section 4.3 derives it from Table 2.2.

    l: front-rear hip separation; m: body mass (legs massless in the simple model); k: twice the
    per-leg spring constant (both rear legs in the sagittal plane); d_e: leg length fully extended;
    I: the pitch inertia ``body_inertia_kg_m2[1]`` (the spec stores [roll, pitch, yaw]; Table 2.2's
    [Ixx, Iyy, Izz] is in the ADAMS y-up frame, so its Izz = 0.372 kg m^2 is the pitch inertia Table 4.2 uses).
    """
    return SimpleParams(
        l=robot.hip_separation_m,
        m=robot.body_mass_kg,
        k=2.0 * robot.leg_stiffness_n_m,
        I=robot.body_inertia_kg_m2[1],
        d_e=robot.leg_length_m,
    )


def _params_for(robot: object | None) -> SimpleParams:
    """The robot's simple-model parameters; Table 4.2 when no robot spec module is available."""
    return simple_params_from_robot(load_robot(robot))


def _full_model_standing_jump() -> Callable[..., object]:
    """``pawjump.runs.manoeuvres.standing_jump``, imported lazily: MuJoCo loads only when the full model runs."""
    from pawjump.runs.manoeuvres import standing_jump   # lazy import (start-up cost of MuJoCo and numba)

    return standing_jump


def validate_against_full_model(
    *,
    params: SimpleParams | None = None,
    robot: object | None = None,
    options: SolveOptions | None = None,
    standing_jump: Callable[..., object] | None = None,
) -> ValidationResult:
    """Run the full standing jump, seed the simple model with its front-liftoff state, compare takeoffs.

    params: the simple model's mechanical parameters (default: :func:`simple_params_from_robot` of the
    same robot, which for the bundled PAW is Table 4.2). robot is passed to the full model unchanged.
    standing_jump replaces ``pawjump.runs.manoeuvres.standing_jump`` (tests; other full models).
    """
    standing_jump = standing_jump or _full_model_standing_jump()
    params = params if params is not None else _params_for(robot)
    full = standing_jump(robot=robot)
    initial = InitialConditions.from_mapping(dict(full.front_liftoff_state))
    return ValidationResult(
        full_takeoff_velocity_m_s=float(full.takeoff_velocity_m_s),
        full_takeoff_angle_rad=float(full.takeoff_angle_rad),
        initial=initial,
        simple=solve_stance(params, initial, options=options),
        simple_table_4_3=solve_stance(params, TABLE_4_3, options=options),
    )


def _cell(value: float, digits: int = 3) -> str:
    return "n/a" if math.isnan(value) else f"{value:.{digits}f}"


def validation_table_markdown(result: ValidationResult) -> str:
    """Table 4.4 for docs/simple_model.md: both models' takeoffs and the initial conditions used."""
    s, t = result.simple, result.simple_table_4_3
    ic = result.initial
    rows = [
        "| model | initial conditions | takeoff velocity [m/s] | takeoff angle [rad] | event |",
        "|---|---|---:|---:|---|",
        f"| full (MuJoCo standing jump) | - | {_cell(result.full_takeoff_velocity_m_s)} | "
        f"{_cell(result.full_takeoff_angle_rad)} | - |",
        f"| simple | full model at front liftoff | {_cell(s.takeoff_velocity_m_s)} | {_cell(s.takeoff_angle_rad)} | "
        f"{s.takeoff_event} |",
        f"| simple | thesis Table 4.3 | {_cell(t.takeoff_velocity_m_s)} | {_cell(t.takeoff_angle_rad)} | "
        f"{t.takeoff_event} |",
        "",
        f"Difference (simple - full): velocity {_cell(result.velocity_difference_m_s)} m/s "
        f"({_cell(100 * result.velocity_relative_difference, 1)} %), angle {_cell(result.angle_difference_rad)} rad.",
        "",
        "Initial conditions from the full model at front liftoff: "
        + ", ".join(f"{name} = {value:.4g}" for name, value in ic.as_dict().items())
        + ".",
    ]
    return "\n".join(rows) + "\n"


def main() -> None:  # pragma: no cover - needs the full model
    print(validation_table_markdown(validate_against_full_model()))


if __name__ == "__main__":  # pragma: no cover
    main()
