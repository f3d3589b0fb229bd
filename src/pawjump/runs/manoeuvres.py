"""Manoeuvres beside the running jump: the stand-up (thesis section 2.6) and the standing jump (section 4.3).

Each goes through the one runner (`pawjump.runs.runner.run`) along its behaviour's profile and returns
its `RunResult` (``metrics`` a dict, ``trace``, ``failed``, ``failure_reason``); their measurements
(sustained lift-off in ``pawjump.metrics.flight``, the simple model's state in ``pawjump.metrics.jump``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from pawjump.metrics import flight as F
from pawjump.metrics import jump as M
from pawjump.behaviours.profiles import StandingJumpParams, StandUpParams, stand_up_profile, standing_jump_profile
from pawjump.plant.kernel import RunOutcome, plant_for, static_crouch
from pawjump.plant.legs import FRONT
from pawjump.plant.model import Plant
from pawjump.robot.spec import RobotSpec
from pawjump.runs import runner
from pawjump.runs.jump import Scenario, robot_for_scenario, time_grid
from pawjump.runs.runner import RunOptions, RunResult, RunSetup


class ManoeuvreMetrics(dict):
    """A manoeuvre's metrics: a plain dict (``result.metrics["final_hip_height_m"]``). Calling it,
    ``result.metrics()``, is the deprecated spelling of when ``metrics`` was a method: it warns and
    returns a copy."""

    def __call__(self) -> dict[str, Any]:
        warnings.warn("result.metrics() is deprecated: metrics is a dict now (result.metrics)", DeprecationWarning,
                      stacklevel=2)
        return dict(self)


def _metric(name: str, doc: str) -> property:
    """A read-only attribute of a manoeuvre's result that is its metric ``name``."""
    return property(lambda result: result.metrics[name], doc=doc)


@dataclass(frozen=True)
class StandUpResult(RunResult):
    """The stand-up (thesis section 2.6) as the runner's `RunResult`; its metrics, also attributes:
    hip-axis height at the end (m), the largest hip torque (N m) and hip tracking error (rad)."""

    final_hip_height_m = _metric("final_hip_height_m", "hip axes above the ground at the end, m")
    max_hip_torque_nm = _metric("max_hip_torque_nm", "the largest hip motor torque, N m")
    max_hip_tracking_error_rad = _metric("max_hip_tracking_error_rad", "the largest hip tracking error, rad")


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

    ``qpos_every > 0`` also records the full qpos every that many steps (``result.recording``, for replay
    and rendering). ``engine``: "mujoco" (the kernel) or "drake" (`pawjump.plant.drake_engine`: the same
    controller and drivetrain on Drake's MultibodyPlant; needs the ``drake`` extra)."""
    options = RunOptions(engine=engine, record_every_steps=qpos_every)
    sp = params or StandUpParams()
    spec, plant, t = _setup(robot, scenario, sp.total_s)
    start = np.where(FRONT, sp.front_start_rad, sp.rear_start_rad)
    setup = RunSetup(plant, stand_up_profile(sp, t), _belly_pose(plant, start))
    return runner.run(setup, lambda outcome: measure_stand_up(outcome, spec), options)


def measure_stand_up(outcome: RunOutcome, spec: RobotSpec) -> StandUpResult:
    """The `StandUpResult` of a stand-up stepped to ``outcome``: failed when it diverged or the hip axes
    end below 80 % of the shortest standing leg."""
    trace = outcome.trace
    error = np.abs(trace["hip_angle_rad"] - trace["hip_desired_rad"]).max()
    reason = outcome.diverged
    height = float(trace["body_z_m"][-1] + spec.hip_height_above_body_centre_m)   # hip axes above the ground
    if reason is None and height < 0.8 * (spec.leg_length_m - 2 * spec.leg_travel_m):
        reason = f"did not stand up: final body height {height:.3f} m"
    metrics = ManoeuvreMetrics(final_hip_height_m=height, max_hip_torque_nm=float(np.abs(trace["hip_torque_nm"]).max()),
                               max_hip_tracking_error_rad=float(error), failed=reason is not None, failure_reason=reason)
    return StandUpResult(failed=reason is not None, failure_reason=reason, metrics=metrics, trace=trace)


@dataclass(frozen=True)
class StandingJumpResult(RunResult):
    """The standing jump (thesis section 4.3) as the runner's `RunResult`; its metrics, also attributes:
    takeoff time (s), CG speed (m/s) and angle (rad) when the rear wheels leave the ground, the front
    lift-off time (s) and the simple model's state there (its initial conditions)."""

    takeoff_time_s = _metric("takeoff_time_s", "when the rear wheels leave the ground, s (None: never)")
    takeoff_velocity_m_s = _metric("takeoff_velocity_m_s", "CG speed at the takeoff, m/s")
    takeoff_angle_rad = _metric("takeoff_angle_rad", "CG velocity angle at the takeoff, rad")
    front_liftoff_time_s = _metric("front_liftoff_time_s", "when the front wheels leave the ground, s")
    front_liftoff_state = _metric("front_liftoff_state", "the simple model's state at the front lift-off")


def standing_jump(*, robot: RobotSpec | str | None = None, params: StandingJumpParams | None = None,
                  scenario: Scenario | None = None, engine: str = "mujoco") -> StandingJumpResult:
    """Standing jump without run-up; takeoff is when the rear wheels leave the ground. ``engine`` as
    `stand_up`."""
    options = RunOptions(engine=engine)
    sj = params or StandingJumpParams()
    spec, plant, t = _setup(robot, scenario, sj.total_s)
    qpos0 = static_crouch(plant, tuple(np.where(FRONT, sj.front_initial_rad, sj.rear_initial_rad)))
    setup = RunSetup(plant, standing_jump_profile(sj, t), qpos0)
    return runner.run(setup, lambda outcome: measure_standing_jump(outcome, sj, spec), options)


def measure_standing_jump(outcome: RunOutcome, sj: StandingJumpParams, spec: RobotSpec) -> StandingJumpResult:
    """The `StandingJumpResult` of a standing jump stepped to ``outcome``: the rear and front sustained
    lift-offs (`pawjump.metrics.flight.first_sustained`), the CG velocity at the rear one, the simple
    model's state at the front one; failed when it diverged or never took off."""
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
    metrics = ManoeuvreMetrics(**takeoff, front_liftoff_time_s=None if front_off is None else float(time_s[front_off]),
                               front_liftoff_state=state, failed=reason is not None, failure_reason=reason)
    return StandingJumpResult(failed=reason is not None, failure_reason=reason, metrics=metrics, trace=trace)
