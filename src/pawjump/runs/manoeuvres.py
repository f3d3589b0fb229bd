"""Manoeuvres beside the running jump: the stand-up (thesis section 2.6) and the standing jump (section 4.3).

Each runs the closed loop of ``pawjump.plant.kernel`` along its behaviour's profile; their measurements
(sustained lift-off in ``pawjump.metrics.flight``, the simple model's state in ``pawjump.metrics.jump``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from pawjump.metrics import flight as F
from pawjump.metrics import jump as M
from pawjump.behaviours.profiles import StandingJumpParams, StandUpParams, stand_up_profile, standing_jump_profile
from pawjump.plant.drake_engine import check_engine, run_profile_drake
from pawjump.plant.kernel import plant_for, run_profile, static_crouch
from pawjump.plant.legs import FRONT
from pawjump.plant.model import Plant
from pawjump.robot.spec import RobotSpec
from pawjump.runs.jump import Scenario, robot_for_scenario, time_grid
from pawjump.plant.trace import Trace


@dataclass(frozen=True)
class StandUpResult:
    """The stand-up (thesis section 2.6): hip-axis height at the end (m), the largest hip torque (N m) and
    hip tracking error (rad), whether it failed and why, the trace, and the qpos frames if asked."""

    final_hip_height_m: float
    max_hip_torque_nm: float
    max_hip_tracking_error_rad: float
    failed: bool
    failure_reason: str | None
    trace: Trace = field(repr=False)
    qpos_frames: np.ndarray | None = field(default=None, repr=False)   # every ``qpos_every`` steps, if asked

    def metrics(self) -> dict[str, Any]:
        return _measures(self)


def _measures(result: Any) -> dict[str, Any]:
    """Every field of a manoeuvre's result but its trace and frames, in field order."""
    return {f.name: getattr(result, f.name) for f in fields(result) if f.name not in ("trace", "qpos_frames")}


def _setup(robot: RobotSpec | str | None, scenario: Scenario | None, total_s: float):
    """(robot spec, plant, time grid) of a manoeuvre lasting ``total_s`` (s), by default in a scenario of
    that duration."""
    scenario = scenario or Scenario(duration_s=total_s)
    spec = robot_for_scenario(robot, scenario)
    return spec, plant_for(spec, scenario.timestep_s), time_grid(total_s, scenario.timestep_s)


def _belly_pose(plant: Plant, hip_angles_rad: np.ndarray) -> np.ndarray:
    qpos = plant.model.qpos0.copy()
    qpos[2] = plant.robot.body_height_m / 2.0 + 0.001
    qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
    qpos[plant.index.shaft_qpos] = hip_angles_rad
    return qpos


def stand_up(*, robot: RobotSpec | str | None = None, params: StandUpParams | None = None,
             scenario: Scenario | None = None, qpos_every: int = 0, engine: str = "mujoco") -> StandUpResult:
    """Lying on the belly with the legs parallel to the ground, command the legs to vertical.

    ``qpos_every > 0`` also keeps the full qpos every that many steps (for replay and rendering).
    ``engine``: "mujoco" (the kernel) or "drake" (`pawjump.plant.drake_engine`: the same controller and
    drivetrain on Drake's MultibodyPlant; needs the ``drake`` extra)."""
    check_engine(engine)
    sp = params or StandUpParams()
    spec, plant, t = _setup(robot, scenario, sp.total_s)
    start = np.where(FRONT, sp.front_start_rad, sp.rear_start_rad)
    run = run_profile if engine == "mujoco" else run_profile_drake
    outcome = run(plant, stand_up_profile(sp, t), _belly_pose(plant, start), qpos_every=qpos_every)
    trace = outcome.trace
    error = np.abs(trace["hip_angle_rad"] - trace["hip_desired_rad"]).max()
    reason = outcome.diverged
    height = float(trace["body_z_m"][-1] + spec.hip_height_above_body_centre_m)   # hip axes above the ground
    if reason is None and height < 0.8 * (spec.leg_length_m - 2 * spec.leg_travel_m):
        reason = f"did not stand up: final body height {height:.3f} m"
    return StandUpResult(height, float(np.abs(trace["hip_torque_nm"]).max()), float(error), reason is not None,
                         reason, trace, outcome.qpos_frames)


@dataclass(frozen=True)
class StandingJumpResult:
    """The standing jump (thesis section 4.3): takeoff time (s), CG speed (m/s) and angle (rad) when the
    rear wheels leave the ground, the front lift-off time and the simple model's state there (its initial
    conditions), whether it failed and why, and the trace."""

    takeoff_time_s: float | None
    takeoff_velocity_m_s: float | None
    takeoff_angle_rad: float | None
    front_liftoff_time_s: float | None
    front_liftoff_state: dict[str, float] | None
    failed: bool
    failure_reason: str | None
    trace: Trace = field(repr=False)

    def metrics(self) -> dict[str, Any]:
        return _measures(self)


def standing_jump(*, robot: RobotSpec | str | None = None, params: StandingJumpParams | None = None,
                  scenario: Scenario | None = None) -> StandingJumpResult:
    """Standing jump without run-up; takeoff is when the rear wheels leave the ground."""
    sj = params or StandingJumpParams()
    spec, plant, t = _setup(robot, scenario, sj.total_s)
    qpos0 = static_crouch(plant, tuple(np.where(FRONT, sj.front_initial_rad, sj.rear_initial_rad)))
    outcome = run_profile(plant, standing_jump_profile(sj, t), qpos0)
    trace = outcome.trace
    touch = trace["wheel_normal_force_n"]
    time_s = trace.time_s
    front_off = F.first_sustained(np.all(touch[:, FRONT] < F.CONTACT_FORCE_N, axis=1), time_s, sj.front_start_s)
    rear_off = F.first_sustained(np.all(touch[:, ~FRONT] < F.CONTACT_FORCE_N, axis=1), time_s, sj.rear_start_s)
    reason = outcome.diverged
    takeoff = dict(takeoff_time_s=None, takeoff_velocity_m_s=None, takeoff_angle_rad=None)
    if rear_off is not None:
        v = M.cg_velocity(time_s, np.column_stack([trace["cg_x_m"], trace["cg_y_m"], trace["cg_z_m"]]), rear_off)
        speed, angle = M.takeoff_velocity_and_angle(v)
        takeoff = dict(takeoff_time_s=float(time_s[rear_off]), takeoff_velocity_m_s=speed, takeoff_angle_rad=angle)
    elif reason is None:
        reason = "no takeoff: the rear wheels never left the ground"
    state = M.simple_model_state(trace, front_off, spec) if front_off is not None else None
    return StandingJumpResult(**takeoff, front_liftoff_time_s=None if front_off is None else float(time_s[front_off]),
                              front_liftoff_state=state, failed=reason is not None, failure_reason=reason,
                              trace=trace)
