"""Simulation: close the loop between the MuJoCo plant and the controller/drivetrain kernel.

``simulate(params)`` is a pure function of (jump parameters, robot, scenario) to a JumpResult; the
optimizers, analyses and the CLI are built on it. One MjModel is built per (robot, timestep) and
process; every run gets a fresh MjData.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Mapping, Sequence

import mujoco
import numpy as np
from numba import njit

from pawjump import metrics as M
from pawjump.behaviours import (JumpTiming, StandingJumpParams, StandUpParams, initial_hip_angles,
                                running_jump_profile, stand_up_profile, standing_jump_profile)
from pawjump.control import Profile, pid_torque
from pawjump.drivetrain import (battery_voltage, drivetrain_constants, hip_amp_motor_step, wheel_duty_factor,
                                wheel_motor_current)
from pawjump.model import DEFAULT_TIMESTEP_S, FRONT, Obstacle, Plant, build_plant
from pawjump.parameters import ACCELERATION_TIME_S, JumpParams, ParameterError
from pawjump.robot import RobotSpec, default_robot, load_robot
from pawjump.metrics import (TIPBACK_MIN_LIFT_S, TIPBACK_WINDOW_S, crossing_and_obstacle_metrics,  # noqa: F401
                             jump_metrics, tip_back_metrics)
from pawjump.trace import (C_B_TOUCH, C_BODY, C_CG, C_COMPRESSION, C_HIP_ANGLE, C_HIP_DES, C_HIP_I, C_HIP_T,  # noqa: F401
                           C_IB, C_PITCH, C_SHAFT, C_UP, C_VB, C_W_DES, C_W_POS, C_W_SPEED, C_W_TOUCH, C_WHEEL_I,
                           C_WHEEL_T, COL, LOG_COLUMNS, Trace)


@dataclass(frozen=True)
class Scenario:
    """What the robot jumps in: duration, time step, the battery's state, an optional obstacle, and the
    transitions around the jump (rolling before it, rolling away after it)."""

    duration_s: float = 1.2
    timestep_s: float = DEFAULT_TIMESTEP_S
    battery_voltage_v: float | None = None   # None: the robot spec's V_bf
    stop_after_landing_s: float = 0.05       # end the run this long after touchdown (metrics are complete)
    obstacle: Obstacle | None = None
    timing: JumpTiming | None = None

    def __post_init__(self) -> None:
        if not (0.1 <= self.duration_s <= 30.0):
            raise ParameterError(f"duration_s: must be in [0.1, 30] s, got {self.duration_s}")
        if not (1e-5 <= self.timestep_s <= 0.005):
            raise ParameterError(f"timestep_s: must be in [1e-5, 0.005] s, got {self.timestep_s}")
        if self.battery_voltage_v is not None and not (0 < self.battery_voltage_v <= 100):
            raise ParameterError(f"battery_voltage_v: must be in (0, 100] V, got {self.battery_voltage_v}")


_N_STATE = 30
# state layout
_S_HIP_INT, _S_WHEEL_INT, _S_HIP_I, _S_AMP_E, _S_W_OFFSET, _S_W_ENABLED, _S_IB, _S_ENERGY = 0, 4, 8, 12, 16, 20, 24, 25


@njit(cache=True, nogil=True)
def _control_step(k, qpos, qvel, sensordata, xpos, xmat, subtree_com, ctrl, prof, c, state, ix, log):
    """Controller + drivetrain for one step (four hips, four wheels, the shared battery); logs row k.

    ix: int array [shaft_qpos 4, shaft_dof 4, belt_qpos 4, spring_qpos 4, wheel_qpos 4, wheel_dof 4,
    hip_act 4, wheel_act 4, wheel_body 4, wheel_touch 4, body_touch, root_body]. The battery voltage
    uses the previous step's total current (the thesis's memory block). Returns 1 if not finite.
    """
    dt = c[0]
    vb = max(battery_voltage(c[1], c[2], state[_S_IB]), 0.5)
    ib = 0.0
    log[k, 0] = k * dt
    for j in range(4):
        theta = qpos[ix[j]]
        rate = qvel[ix[4 + j]]
        t_hip, state[_S_HIP_INT + j] = pid_torque(theta, rate, prof[k, j], prof[k, 4 + j], state[_S_HIP_INT + j],
                                                  c[3], c[4], c[5], c[6], dt)
        i_desired = c[13] * (t_hip / c[11] / c[13])      # eqs. 2.7, 2.9, 2.14: torque -> v_a -> i_d
        i_end, i_mean, state[_S_AMP_E + j], v_m = hip_amp_motor_step(
            i_desired, state[_S_HIP_I + j], state[_S_AMP_E + j], rate * c[12], vb,
            c[14], c[15], c[16], c[17], c[18], c[19], dt)
        state[_S_HIP_I + j] = i_end
        torque = c[11] * i_mean
        ctrl[ix[24 + j]] = torque
        ib += v_m * i_mean / vb
        log[k, C_HIP_ANGLE + j] = theta + qpos[ix[8 + j]]
        log[k, C_SHAFT + j] = theta
        log[k, C_HIP_DES + j] = prof[k, j]
        log[k, C_COMPRESSION + j] = qpos[ix[12 + j]]
        log[k, C_HIP_I + j] = i_mean
        log[k, C_HIP_T + j] = torque
    for j in range(4):
        w_angle = qpos[ix[16 + j]]
        w_rate = qvel[ix[20 + j]]
        enabled = prof[k, 16 + j] > 0.5
        i_m = 0.0
        torque = 0.0
        if enabled:
            if (state[_S_W_ENABLED + j] < 0.5 and k > 0) or prof[k, 20 + j] > 0.5:   # new segment or re-engaging
                state[_S_W_OFFSET + j] = w_angle - prof[k, 8 + j]
                state[_S_WHEEL_INT + j] = 0.0
            t_w, state[_S_WHEEL_INT + j] = pid_torque(w_angle, w_rate, prof[k, 8 + j] + state[_S_W_OFFSET + j],
                                                      prof[k, 12 + j], state[_S_WHEEL_INT + j],
                                                      c[7], c[8], c[9], c[10], dt)
            motor_speed = w_rate * c[21]
            duty = wheel_duty_factor(t_w / c[20], motor_speed, vb, c[22], c[23], c[24])
            i_m = wheel_motor_current(duty, motor_speed, vb, c[22], c[23], c[24])
            torque = c[20] * i_m
            ib += duty * i_m
        state[_S_W_ENABLED + j] = 1.0 if enabled else 0.0
        ctrl[ix[28 + j]] = torque
        log[k, C_W_SPEED + j] = w_rate
        log[k, C_W_DES + j] = prof[k, 12 + j]
        log[k, C_WHEEL_I + j] = i_m
        log[k, C_WHEEL_T + j] = torque
        log[k, C_W_TOUCH + j] = sensordata[ix[36 + j]]
        for a in range(3):
            log[k, C_W_POS + 3 * j + a] = xpos[ix[32 + j], a]
    state[_S_IB] = ib
    state[_S_ENERGY] += vb * ib * dt
    log[k, C_VB] = vb
    log[k, C_IB] = ib
    log[k, C_B_TOUCH] = sensordata[ix[40]]
    root = ix[41]
    for a in range(3):
        log[k, C_CG + a] = subtree_com[root, a]
        log[k, C_BODY + a] = xpos[root, a]
    log[k, C_PITCH] = math.atan2(xmat[root, 6], xmat[root, 0])   # body x axis in world; nose up positive
    log[k, C_UP] = xmat[root, 8]
    if not (math.isfinite(ib) and math.isfinite(qpos[2]) and math.isfinite(qvel[0])):
        return 1
    return 0


# ---------------------------------------------------------------------------------------------------
# The time loop: controller kernel and mj_step both run inside one numba loop (no Python per step,
# GIL released), calling MuJoCo's C mj_step through ctypes on the MjModel/MjData the bindings own.

def _load_mj_step():
    import ctypes
    import glob

    here = os.path.dirname(mujoco.__file__)
    candidates = sorted(glob.glob(os.path.join(here, "libmujoco.so*")) + glob.glob(os.path.join(here, "libmujoco*.dylib"))
                        + glob.glob(os.path.join(here, "mujoco.dll")))
    if not candidates:   # pragma: no cover - every wheel ships the library beside the bindings
        raise ImportError(f"libmujoco not found beside the mujoco bindings in {here}")
    step = ctypes.CDLL(candidates[0]).mj_step
    step.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    step.restype = None
    return step


_mj_step_c = _load_mj_step()


@njit(nogil=True)
def _run_chunk(k0, k1, model_ptr, data_ptr, qpos, qvel, qacc, sens, xpos, xmat, com, ctrl, prof, consts, state,
               ix, log, frames, every):
    """Steps k0..k1-1; returns (next k, status): status 1 = non-finite state, 0 = fine."""
    for k in range(k0, k1):
        if every > 0 and k % every == 0:
            frames[k // every, :] = qpos
        if _control_step(k, qpos, qvel, sens, xpos, xmat, com, ctrl, prof, consts, state, ix, log):
            return k, 1
        _mj_step_c(model_ptr, data_ptr)
        for i in range(qacc.shape[0]):
            if not math.isfinite(qacc[i]):
                return k + 1, 1
    return k1, 0


# ---------------------------------------------------------------------------------------------------
# Plant cache

@lru_cache(maxsize=8)
def plant_for(robot: RobotSpec, timestep_s: float, obstacle: Obstacle | None = None) -> Plant:
    """One compiled model per (robot, timestep, obstacle) and process."""
    return build_plant(robot, timestep_s=timestep_s, obstacle=obstacle)


def _index_array(plant: Plant) -> np.ndarray:
    i = plant.index
    return np.concatenate([i.shaft_qpos, i.shaft_dof, i.belt_qpos, i.spring_qpos, i.wheel_qpos, i.wheel_dof,
                           i.hip_actuator, i.wheel_actuator, i.wheel_body, i.wheel_touch_adr,
                           [i.body_touch_adr, i.root_body]]).astype(np.int64)


@dataclass(frozen=True)
class RunOutcome:
    log: np.ndarray
    energy_j: float
    diverged: str | None
    qpos_frames: np.ndarray | None = None


def _robot_with_scenario(robot: RobotSpec, scenario: Scenario) -> RobotSpec:
    if scenario.battery_voltage_v is None:
        return robot
    return robot.replace(battery_voltage_v=scenario.battery_voltage_v)


def run_profile(plant: Plant, profile: Profile, qpos0: np.ndarray, *, should_stop=None,
                check_every: int = 40, qpos_every: int = 0) -> RunOutcome:
    """Step the closed loop along a desired profile from qpos0 at rest. ``should_stop(log, k)`` may end it.

    ``qpos_every > 0`` also records the full qpos every that many steps (for rendering).
    """
    model = plant.model
    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    n = len(profile.time_s)
    prof = profile.packed()
    consts = drivetrain_constants(plant.robot, model.opt.timestep)
    state = np.zeros(_N_STATE)
    state[_S_W_ENABLED:_S_W_ENABLED + 4] = 1.0
    ix = _index_array(plant)
    log = np.zeros((n, len(LOG_COLUMNS)))
    every = int(qpos_every)
    frames = np.zeros(((n + every - 1) // every if every else 1, model.nq))
    bad_qacc = mujoco.mjtWarning.mjWARN_BADQACC
    args = (model._address, data._address, data.qpos, data.qvel, data.qacc, data.sensordata, data.xpos, data.xmat,
            data.subtree_com, data.ctrl, prof, consts, state, ix, log, frames, every)
    diverged = None
    k = 0
    while k < n:
        k, status = _run_chunk(k, min(k + check_every, n), *args)
        if status or data.warning[bad_qacc].number > 0:
            diverged = f"simulation diverged (non-finite or bad accelerations) at t={k * model.opt.timestep:.4f} s"
            break
        if should_stop is not None and should_stop(log, k - 1):
            break
    k = max(k - 1, 0)
    return RunOutcome(log=log[: k + 1], energy_j=float(state[_S_ENERGY]), diverged=diverged,
                      qpos_frames=frames[: k // every + 1] if every else None)


# ---------------------------------------------------------------------------------------------------
# Results

@dataclass(frozen=True)
class JumpResult:
    """The outcome of one running jump, as `simulate` returns it.

    Attributes:
        params: The eight jump parameters simulated.
        jump_height_m: The obstacle height the jump clears, in m (thesis section 5.2): the height of the
            crossing point of the front and rear wheel paths; 0.0 when the jump failed.
        failed: True when the jump failed (tipped over or back, diverged, never took off, ...).
        failure_reason: One line saying why, or None.
        metrics: Every measurement by name (``takeoff_time_s``, ``takeoff_velocity_m_s``,
            ``landing_time_s``, ``max_rear_wheel_speed_rad_s``, ``min_battery_voltage_v``, ...), SI units in
            the names; the JSON that ``pawjump simulate --json`` prints.
        trace: The time series of the run (`pawjump.trace.Trace`), or None with ``keep_trace=False``.
    """

    params: JumpParams | None
    jump_height_m: float
    failed: bool
    failure_reason: str | None
    metrics: dict[str, Any]
    trace: Trace | None = field(default=None, repr=False)

    def to_dataframe(self):
        """The trace as a pandas DataFrame, one row per time step and one column per logged signal.

        Raises:
            ValueError: The result was computed with ``keep_trace=False``.
        """
        if self.trace is None:
            raise ValueError("this result was computed without its trace (keep_trace=False)")
        return self.trace.to_dataframe()


def _landed_stop(dt: float, linger_s: float):
    """should_stop rule: end a run once it has flown, landed and lingered, or once it flipped."""
    linger = int(round(linger_s / dt))
    start = int(round((ACCELERATION_TIME_S + M.MIN_FLIGHT_S + linger_s) / dt))

    def should_stop(log: np.ndarray, k: int) -> bool:
        if log[k, C_UP] < 0.0 or abs(log[k, C_PITCH]) > math.pi / 2:
            return True
        if k < start:
            return False
        t = log[: k + 1, 0]
        touch = log[: k + 1, C_W_TOUCH:C_W_TOUCH + 4]
        flight = M.find_rear_takeoff(t, touch, FRONT, after_s=ACCELERATION_TIME_S)
        if flight.landing_index is None:
            return False
        # all four wheels down again and lingering: both wheel paths are complete
        down = np.any(touch[flight.landing_index:] >= M.CONTACT_FORCE_N, axis=0)
        return bool(down.all()) and (k - flight.landing_index) > linger

    return should_stop


def _coerce_params(params: JumpParams | Mapping[str, float]) -> JumpParams:
    if isinstance(params, JumpParams):
        return params
    if isinstance(params, Mapping):
        return JumpParams.from_mapping(params)
    raise ParameterError(f"params: expected JumpParams or a mapping of the eight parameters, got {type(params).__name__}")


def _coerce_robot(robot: RobotSpec | str | os.PathLike | None) -> RobotSpec:
    if robot is None:
        return default_robot()
    if isinstance(robot, RobotSpec):
        return robot
    return load_robot(robot)


def time_grid(duration_s: float, dt_s: float) -> np.ndarray:
    return np.arange(int(round(duration_s / dt_s))) * dt_s


def jump_setup(params: JumpParams, robot: RobotSpec, scenario: Scenario) -> tuple[Plant, Profile, np.ndarray]:
    """The plant, desired profile and initial crouch of a running jump."""
    plant = plant_for(robot, scenario.timestep_s, scenario.obstacle)
    rolling = scenario.timing.rolling_s if scenario.timing is not None else 0.0
    t = time_grid(scenario.duration_s + rolling, scenario.timestep_s)
    profile = running_jump_profile(params, t, scenario.timestep_s, scenario.timing)
    return plant, profile, _static_crouch(plant, tuple(initial_hip_angles(params)))


def simulate(params: JumpParams | Mapping[str, float], *, robot: RobotSpec | str | None = None,
             scenario: Scenario | None = None, keep_trace: bool = True) -> JumpResult:
    """Simulate PAW's five-phase running jump (thesis section 5.1) and measure it.

    The robot accelerates from a crouch to wheel speed omega1 during the first 0.5 s (tau), then the front
    legs thrust, the rear wheels speed up to omega2 (pitching the body up), slow to omega3 (compressing
    the rear springs) and the rear legs rotate, throwing the robot into the air.

    Args:
        params: The eight jump parameters, as a `pawjump.parameters.JumpParams` or a mapping of
            name to value (SI units, radians). Their meaning, unit and Table 5.4 search bounds (the
            bounds are what the optimizers search; any value that forms a valid profile is simulated):

            | name | unit | Table 5.4 bounds | meaning |
            |---|---|---|---|
            | `delta_r1` | rad | 0.54 to 0.68 | initial rear leg angle relative to the body |
            | `omega1` | rad/s | 30 to 70 | wheel speed at the end of the acceleration phase |
            | `t_f` | s | 0.52 to 0.64 | end time of the front leg thrust segment |
            | `omega2` | rad/s | 40 to 80 | increased rear wheel speed, pitches the body up |
            | `t_r1` | s | 0.53 to 0.66 | start time of the rear leg rotation segment |
            | `omega3` | rad/s | -20 to 50 | slow rear wheel speed, compresses the rear springs |
            | `t_w` | s | 0.58 to 0.73 | time the rear wheel speed switches from omega2 to omega3 |
            | `t_r2` | s | 0.67 to 0.79 | end time of the rear leg rotation segment |

            Times are measured from the start of the run. ``pawjump.PRESETS`` holds the thesis's manual
            (Table 5.3) and optimized (Table 5.5) sets.
        robot: The robot: a `pawjump.robot.RobotSpec`, the path of a robot TOML file, or None for
            the bundled PAW.
        scenario: Duration, time step, battery voltage, an optional obstacle and the rolling before and
            after the jump (`Scenario`); None gives the defaults.
        keep_trace: Keep the full time series in the result (set False in large batches to save memory).

    Returns:
        The `JumpResult`. A failed or diverging jump is not an exception: it returns
        ``failed=True`` with a reason and a height of 0.

    Raises:
        ParameterError: A parameter is unknown, missing, non-finite or cannot form a profile.
        RobotSpecError: The robot description is invalid.
    """
    p = _coerce_params(params)
    scenario = scenario or Scenario()
    spec = _robot_with_scenario(_coerce_robot(robot), scenario)
    plant, profile, qpos0 = jump_setup(p, spec, scenario)
    try:
        outcome = run_profile(plant, profile, qpos0,
                              should_stop=_landed_stop(scenario.timestep_s, scenario.stop_after_landing_s))
    except mujoco.FatalError as exc:   # pragma: no cover - MuJoCo aborts only on corrupt models
        return JumpResult(p, 0.0, True, f"simulation diverged: {exc}", {"failed": True, "failure_reason": str(exc)})
    trace = Trace(outcome.log)
    height, reason, metrics = jump_metrics(trace, spec, outcome.energy_j, outcome.diverged)
    if not math.isfinite(height):
        height, reason = 0.0, reason or "non-finite jump height"
    metrics.update(crossing_and_obstacle_metrics(trace, spec, scenario.obstacle, reason is not None))
    if scenario.timing is not None:
        metrics["rolling_s"] = scenario.timing.rolling_s
    return JumpResult(p, height, reason is not None, reason, metrics, trace if keep_trace else None)


@lru_cache(maxsize=256)
def _static_crouch(plant: Plant, hip_angles: tuple[float, ...]) -> np.ndarray:
    from pawjump.model import static_crouch_pose

    q = static_crouch_pose(plant, np.array(hip_angles))
    q.setflags(write=False)
    return q


def plan_for_obstacle(params: JumpParams | Mapping[str, float], obstacle: Obstacle, *,
                      robot: RobotSpec | str | None = None, scenario: Scenario | None = None,
                      resume_rolling_s: float | None = 0.3) -> JumpTiming:
    """Time the jump from the distance to an obstacle: roll steadily at omega1 for as long as it takes
    to bring the wheel paths' crossing point (found on open ground) onto the obstacle's near edge.

    Raises ValueError (naming the distance) when the obstacle is closer than this jump can reach.
    """
    p = _coerce_params(params)
    base = scenario or Scenario()
    open_ground = Scenario(duration_s=base.duration_s, timestep_s=base.timestep_s,
                           battery_voltage_v=base.battery_voltage_v)
    free = simulate(p, robot=robot, scenario=open_ground)
    x_cross = free.metrics["crossing_x_m"]
    if free.failed or x_cross is None:
        raise ValueError(f"cannot time this jump to an obstacle: on open ground it clears nothing "
                         f"({free.failure_reason or free.metrics.get('note', 'no crossing')})")
    k = int(np.searchsorted(free.trace.time_s, ACCELERATION_TIME_S))
    speed = float(np.gradient(free.trace["cg_x_m"], free.trace.time_s)[k])
    rolling = (obstacle.distance_m - x_cross) / speed
    if rolling < 0:
        raise ValueError(f"obstacle distance_m: {obstacle.distance_m} m is too close for this jump; its edge "
                         f"must be at least {x_cross:.3f} m ahead of the start")
    return JumpTiming(rolling_s=float(rolling), resume_rolling_s=resume_rolling_s)


def _simulate_one(args) -> JumpResult:
    params, robot, scenario, keep_trace = args
    return simulate(params, robot=robot, scenario=scenario, keep_trace=keep_trace)


def simulate_many(param_sets: Sequence[JumpParams | Mapping[str, float]], *, robot: RobotSpec | str | None = None,
                  scenario: Scenario | None = None, workers: int | None = None, keep_trace: bool = False,
                  executor=None) -> list[JumpResult]:
    """Simulate many parameter sets (same order as given) on ``workers`` threads (default: all cores).

    The time loop runs in numba with the GIL released, so threads use every core without process
    start-up. Any ``concurrent.futures`` executor may be passed instead (e.g. a process pool).
    """
    sets = [_coerce_params(p) for p in param_sets]   # validate everything before any work
    spec = _coerce_robot(robot)
    jobs = [(p, spec, scenario, keep_trace) for p in sets]
    if executor is not None:
        return list(executor.map(_simulate_one, jobs, chunksize=max(1, len(jobs) // 8)))
    workers = os.cpu_count() or 1 if workers is None else workers
    if workers <= 1 or len(jobs) <= 1:
        return [_simulate_one(j) for j in jobs]
    plant_for(spec if scenario is None or scenario.battery_voltage_v is None else _robot_with_scenario(spec, scenario),
              (scenario or Scenario()).timestep_s)   # build the shared model once, before the threads
    with ThreadPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
        return list(pool.map(_simulate_one, jobs))


# ---------------------------------------------------------------------------------------------------
# Stand-up (section 2.6) and standing jump (section 4.3)

@dataclass(frozen=True)
class StandUpResult:
    """The stand-up (thesis section 2.6): hip-axis height at the end (m), the largest hip torque (N m) and
    hip tracking error (rad), whether it failed and why, and the trace."""

    final_hip_height_m: float
    max_hip_torque_nm: float
    max_hip_tracking_error_rad: float
    failed: bool
    failure_reason: str | None
    trace: Trace = field(repr=False)
    qpos_frames: np.ndarray | None = field(default=None, repr=False)   # every ``qpos_every`` steps, if asked

    def metrics(self) -> dict[str, Any]:
        return {"final_hip_height_m": self.final_hip_height_m, "max_hip_torque_nm": self.max_hip_torque_nm,
                "max_hip_tracking_error_rad": self.max_hip_tracking_error_rad, "failed": self.failed,
                "failure_reason": self.failure_reason}


def _belly_pose(plant: Plant, hip_angles_rad: np.ndarray) -> np.ndarray:
    qpos = plant.model.qpos0.copy()
    qpos[2] = plant.robot.body_height_m / 2.0 + 0.001
    qpos[3:7] = [1.0, 0.0, 0.0, 0.0]
    qpos[plant.index.shaft_qpos] = hip_angles_rad
    return qpos


def stand_up(*, robot: RobotSpec | str | None = None, params: StandUpParams | None = None,
             scenario: Scenario | None = None, qpos_every: int = 0) -> StandUpResult:
    """Lying on the belly with the legs parallel to the ground, command the legs to vertical.

    ``qpos_every > 0`` also keeps the full qpos every that many steps (for replay and rendering)."""
    sp = params or StandUpParams()
    scenario = scenario or Scenario(duration_s=sp.total_s)
    spec = _robot_with_scenario(_coerce_robot(robot), scenario)
    plant = plant_for(spec, scenario.timestep_s)
    t = time_grid(sp.total_s, scenario.timestep_s)
    start = np.where(FRONT, sp.front_start_rad, sp.rear_start_rad)
    outcome = run_profile(plant, stand_up_profile(sp, t), _belly_pose(plant, start), qpos_every=qpos_every)
    trace = Trace(outcome.log)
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
        return {"takeoff_time_s": self.takeoff_time_s, "takeoff_velocity_m_s": self.takeoff_velocity_m_s,
                "takeoff_angle_rad": self.takeoff_angle_rad, "front_liftoff_time_s": self.front_liftoff_time_s,
                "front_liftoff_state": self.front_liftoff_state, "failed": self.failed,
                "failure_reason": self.failure_reason}


def _first_sustained(mask: np.ndarray, time_s: np.ndarray, after_s: float, hold_s: float = M.MIN_FLIGHT_S) -> int | None:
    for start, stop in M._runs(mask & (time_s > after_s)):
        if time_s[stop - 1] - time_s[start] >= hold_s:
            return int(start)
    return None


def _simple_model_state(trace: Trace, i: int, robot: RobotSpec) -> dict[str, float]:
    """Rear-leg state in the simple model's coordinates (theta = pi/2 + hip angle, gamma = nose-up pitch)."""
    t = trace.time_s
    rear_hip = trace["hip_angle_rad"][:, ~FRONT].mean(axis=1)
    rear_len = robot.leg_length_m - trace["leg_compression_m"][:, ~FRONT].mean(axis=1)
    pitch = trace["body_pitch_rad"]
    rate = lambda x: float(np.gradient(x, t)[i])   # noqa: E731 - tiny local helper
    return {"theta0": float(math.pi / 2 + rear_hip[i]), "thetadot0": rate(rear_hip), "gamma0": float(pitch[i]),
            "gammadot0": rate(pitch), "d0": float(rear_len[i]), "d0dot": rate(rear_len)}


def standing_jump(*, robot: RobotSpec | str | None = None, params: StandingJumpParams | None = None,
                  scenario: Scenario | None = None) -> StandingJumpResult:
    """Standing jump without run-up; takeoff is when the rear wheels leave the ground."""
    sj = params or StandingJumpParams()
    scenario = scenario or Scenario(duration_s=sj.total_s)
    spec = _robot_with_scenario(_coerce_robot(robot), scenario)
    plant = plant_for(spec, scenario.timestep_s)
    t = time_grid(sj.total_s, scenario.timestep_s)
    qpos0 = _static_crouch(plant, tuple(np.where(FRONT, sj.front_initial_rad, sj.rear_initial_rad)))
    outcome = run_profile(plant, standing_jump_profile(sj, t), qpos0)
    trace = Trace(outcome.log)
    touch = trace["wheel_normal_force_n"]
    time_s = trace.time_s
    front_off = _first_sustained(np.all(touch[:, FRONT] < M.CONTACT_FORCE_N, axis=1), time_s, sj.front_start_s)
    rear_off = _first_sustained(np.all(touch[:, ~FRONT] < M.CONTACT_FORCE_N, axis=1), time_s, sj.rear_start_s)
    reason = outcome.diverged
    takeoff = dict(takeoff_time_s=None, takeoff_velocity_m_s=None, takeoff_angle_rad=None)
    if rear_off is not None:
        v = M.cg_velocity(time_s, np.column_stack([trace["cg_x_m"], trace["cg_y_m"], trace["cg_z_m"]]), rear_off)
        speed, angle = M.takeoff_velocity_and_angle(v)
        takeoff = dict(takeoff_time_s=float(time_s[rear_off]), takeoff_velocity_m_s=speed, takeoff_angle_rad=angle)
    elif reason is None:
        reason = "no takeoff: the rear wheels never left the ground"
    state = _simple_model_state(trace, front_off, spec) if front_off is not None else None
    return StandingJumpResult(**takeoff, front_liftoff_time_s=None if front_off is None else float(time_s[front_off]),
                              front_liftoff_state=state, failed=reason is not None, failure_reason=reason,
                              trace=trace)
