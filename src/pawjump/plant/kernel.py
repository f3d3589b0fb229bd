"""The closed loop: the numba controller + drivetrain step, the time loop around MuJoCo's C ``mj_step``,
and the compiled-plant cache.

Every array that crosses into the kernel is indexed by name: the drivetrain constants by
``drivetrain.CONSTANT_NAMES`` (``K``), the model addresses by ``INDEX_BLOCKS`` (``IX``), the controller
state by ``STATE_BLOCKS`` (``S``) and the desired profile by ``control.PROFILE_BLOCKS`` (``P``). Each
layout is generated once from its tuple of names; the kernel reads e.g. ``c[K.hip_kp]`` or
``ix[IX.hip_actuator + j]`` (numba freezes the named tuples as compile-time constants).
"""

from __future__ import annotations

import math
import threading
from collections import namedtuple
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import mujoco
import numpy as np
from pawjump.plant.jit import njit

from pawjump.plant.control import PROFILE_BLOCKS, Profile, pid_torque
from pawjump.plant.drivetrain import (CONSTANT_NAMES, battery_voltage, drivetrain_constants, held_voltage_for_current,
                                hip_amp_motor_step, transmitted_torque, wheel_duty_factor, wheel_motor_current)
from pawjump.plant.flight_law import apply_flight_law
from pawjump.plant.libmujoco import mj_com_vel_c, mj_step_c
from pawjump.plant.model import (Obstacle, Plant, build_plant, mujoco_warning, static_crouch_pose,
                           wheel_axle_inertia_kg_m2)
from pawjump.robot.spec import RobotSpec
from pawjump.plant.trace import (C_B_TOUCH, C_BODY, C_CG, C_COMPRESSION, C_HIP_ANGLE, C_HIP_DES, C_HIP_I, C_HIP_T, C_IB,
                           C_PITCH, C_SHAFT, C_UP, C_VB, C_W_DES, C_W_POS, C_W_SPEED, C_W_TOUCH, C_WHEEL_I,
                           C_WHEEL_T, LOG_COLUMNS, Trace)
from pawjump.plant.stoprule import OUTCOME_NAMES, SS, initial_stop_state, never_stop, stop_update
from pawjump.plant.scene import tyre_tops
from pawjump.plant.tyre import apply_tyre_friction, tyre_constants
from pawjump.plant.trace import C_HIP_I_END, C_HIP_RATE, C_HIP_V, C_W_DUTY


def offsets(type_name: str, blocks: tuple[tuple[str, int], ...]):
    """(named tuple of each block's first index, total length) of arrays laid out as ``blocks``
    ((name, width) pairs, side by side)."""
    starts, at = {}, 0
    for name, width in blocks:
        starts[name] = at
        at += width
    return namedtuple(type_name, starts)(**starts), at


# drivetrain constants: c[K.name]
K, N_CONSTANTS = offsets("ConstantIndex", tuple((name, 1) for name in CONSTANT_NAMES))
# desired profile columns: prof[k, P.name + leg]
P, N_PROFILE = offsets("ProfileIndex", tuple((name, 4) for name in PROFILE_BLOCKS))
# model addresses (fields of model.PlantIndex): ix[IX.name + leg]
INDEX_BLOCKS: tuple[tuple[str, int], ...] = (
    ("shaft_qpos", 4), ("shaft_dof", 4), ("belt_qpos", 4), ("spring_qpos", 4), ("wheel_qpos", 4), ("wheel_dof", 4),
    ("hip_actuator", 4), ("wheel_actuator", 4), ("wheel_body", 4), ("wheel_touch_adr", 4), ("body_touch_adr", 1),
    ("root_body", 1), ("hip_current_act", 4),
)
IX, N_INDEX = offsets("PlantAddress", INDEX_BLOCKS)
# controller state carried from step to step: state[S.name + leg]
STATE_BLOCKS: tuple[tuple[str, int], ...] = (
    ("hip_integral", 4),        # hip PID error integral, rad s
    ("wheel_integral", 4),      # wheel PID error integral, rad s
    ("hip_current", 4),         # hip motor current at the end of the last step, A
    ("amp_integral", 4),        # hip amplifier PI integral, A s
    ("wheel_offset", 4),        # wheel angle where the current wheel-speed segment started, rad
    ("wheel_enabled", 4),       # 1 while the wheel amplifier was on last step
    ("battery_current", 1),     # total battery current of the last step, A (the thesis's memory block)
    ("energy", 1),              # energy drawn from the battery so far, J
)
S, N_STATE = offsets("StateIndex", STATE_BLOCKS)


@njit(cache=True, nogil=True)
def _control_step(k, qpos, qvel, sensordata, xpos, xmat, subtree_com, ctrl, prof, c, state, ix, log, act, qfrc):
    """Controller + drivetrain for one step (four hips, four wheels, the shared battery); logs row k.

    The battery voltage uses the previous step's total current (the thesis's memory block). Returns 1
    if not finite. With ``c[K.mujoco_motor]`` set the motors are MuJoCo dcmotors: ``ctrl`` gets each
    motor's terminal voltage (`_drive_dcmotor`), the hip current comes from MuJoCo's activation ``act``,
    and the transmission loss MuJoCo's actuator lacks goes into ``qfrc`` (qfrc_applied).
    """
    dt = c[K.dt]
    mujoco_motor = c[K.mujoco_motor] > 0.5
    vb = max(battery_voltage(c[K.v_bf], c[K.r_b], state[S.battery_current]), 0.5)
    ib = 0.0
    log[k, 0] = k * dt
    for j in range(4):
        theta = qpos[ix[IX.shaft_qpos + j]]
        rate = qvel[ix[IX.shaft_dof + j]]
        t_hip, state[S.hip_integral + j] = pid_torque(
            theta, rate, prof[k, P.hip_angle_rad + j], prof[k, P.hip_rate_rad_s + j], state[S.hip_integral + j],
            c[K.hip_kp], c[K.hip_kd], c[K.hip_ki], c[K.hip_ilim], dt)
        # eqs. 2.7, 2.9, 2.14: torque -> v_a -> i_d
        i_desired = c[K.hip_amp_gain] * (t_hip / c[K.hip_alpha_kt] / c[K.hip_amp_gain])
        i_start = act[ix[IX.hip_current_act + j]] if mujoco_motor else state[S.hip_current + j]
        i_end, i_mean, state[S.amp_integral + j], v_m = hip_amp_motor_step(
            i_desired, i_start, state[S.amp_integral + j], rate * c[K.hip_reduction], vb,
            c[K.hip_amp_kp], c[K.hip_amp_ki], c[K.hip_r], c[K.hip_l], c[K.hip_kw], c[K.hip_ilimit], dt)
        state[S.hip_current + j] = i_end
        if mujoco_motor:   # MuJoCo's current ends the step at i_end and its torque is K n i_end
            torque = transmitted_torque(c[K.hip_kt] * i_end, rate, c[K.hip_reduction], c[K.hip_eta],
                                        c[K.hip_inertia], dt)
            ctrl[ix[IX.hip_actuator + j]] = held_voltage_for_current(
                i_start, i_end, rate * c[K.hip_reduction], c[K.hip_r], c[K.hip_l], c[K.hip_k_mujoco], dt)
            qfrc[ix[IX.shaft_dof + j]] = torque - c[K.hip_reduction] * c[K.hip_k_mujoco] * i_end
        else:
            torque = transmitted_torque(c[K.hip_kt] * i_mean, rate, c[K.hip_reduction], c[K.hip_eta],
                                        c[K.hip_inertia], dt)
            ctrl[ix[IX.hip_actuator + j]] = torque
        ib += v_m * i_mean / vb
        log[k, C_HIP_ANGLE + j] = theta + qpos[ix[IX.belt_qpos + j]]
        log[k, C_SHAFT + j] = theta
        log[k, C_HIP_DES + j] = prof[k, P.hip_angle_rad + j]
        log[k, C_COMPRESSION + j] = qpos[ix[IX.spring_qpos + j]]
        log[k, C_HIP_I + j] = i_mean
        log[k, C_HIP_T + j] = torque
        log[k, C_HIP_RATE + j], log[k, C_HIP_V + j], log[k, C_HIP_I_END + j] = rate, v_m, i_end
    for j in range(4):
        w_angle = qpos[ix[IX.wheel_qpos + j]]
        w_rate = qvel[ix[IX.wheel_dof + j]]
        enabled = prof[k, P.wheel_enabled + j] > 0.5
        i_m = 0.0
        torque = 0.0
        duty = 0.0
        if enabled:
            new_segment = (state[S.wheel_enabled + j] < 0.5 and k > 0) or prof[k, P.wheel_reanchor + j] > 0.5
            if new_segment:   # a new segment or re-engaging: restart the desired angle from the actual one
                state[S.wheel_offset + j] = w_angle - prof[k, P.wheel_angle_rad + j]
                state[S.wheel_integral + j] = 0.0
            wheel_torque, state[S.wheel_integral + j] = pid_torque(
                w_angle, w_rate, prof[k, P.wheel_angle_rad + j] + state[S.wheel_offset + j],
                prof[k, P.wheel_speed_rad_s + j], state[S.wheel_integral + j],
                c[K.wheel_kp], c[K.wheel_kd], c[K.wheel_ki], c[K.wheel_ilim], dt)
            motor_speed = w_rate * c[K.wheel_reduction]
            duty = wheel_duty_factor(wheel_torque / c[K.wheel_alpha_kt], motor_speed, vb,
                                     c[K.wheel_r_amp], c[K.wheel_r], c[K.wheel_kw])
            i_m = wheel_motor_current(duty, motor_speed, vb, c[K.wheel_r_amp], c[K.wheel_r], c[K.wheel_kw])
            torque = transmitted_torque(c[K.wheel_kt] * i_m, w_rate, c[K.wheel_reduction], c[K.wheel_eta],
                                        c[K.wheel_inertia], dt)
            ib += duty * i_m
        state[S.wheel_enabled + j] = 1.0 if enabled else 0.0
        if mujoco_motor:   # stateless dcmotor: current (V - K w) / R at this step's speed is i_m
            motor_speed = w_rate * c[K.wheel_reduction]
            ctrl[ix[IX.wheel_actuator + j]] = c[K.wheel_r] * i_m + c[K.wheel_k_mujoco] * motor_speed
            qfrc[ix[IX.wheel_dof + j]] = torque - c[K.wheel_reduction] * c[K.wheel_k_mujoco] * i_m
        else:
            ctrl[ix[IX.wheel_actuator + j]] = torque
        log[k, C_W_SPEED + j] = w_rate
        log[k, C_W_DES + j] = prof[k, P.wheel_speed_rad_s + j]
        log[k, C_WHEEL_I + j] = i_m
        log[k, C_WHEEL_T + j] = torque
        log[k, C_W_DUTY + j] = duty
        log[k, C_W_TOUCH + j] = sensordata[ix[IX.wheel_touch_adr + j]]
        for a in range(3):
            log[k, C_W_POS + 3 * j + a] = xpos[ix[IX.wheel_body + j], a]
    state[S.battery_current] = ib
    state[S.energy] += vb * ib * dt
    log[k, C_VB] = vb
    log[k, C_IB] = ib
    log[k, C_B_TOUCH] = sensordata[ix[IX.body_touch_adr]]
    root = ix[IX.root_body]
    for a in range(3):
        log[k, C_CG + a] = subtree_com[root, a]
        log[k, C_BODY + a] = xpos[root, a]
    log[k, C_PITCH] = math.atan2(xmat[root, 6], xmat[root, 0])   # body x axis in world; nose up positive
    log[k, C_UP] = xmat[root, 8]
    if not (math.isfinite(ib) and math.isfinite(qpos[2]) and math.isfinite(qvel[0])):
        return 1
    return 0


@njit(cache=True, nogil=True)
def _run_chunk(k0, k1, model_ptr, data_ptr, qpos, qvel, qacc, sens, xpos, xmat, com, ctrl, prof, consts, state,
               ix, log, frames, every, cvel, xfrc, tyre_consts, stop_consts, stop_state, warnings, act, qfrc):
    """Steps k0..k1-1; returns (next k, status): status 1 = non-finite state or a MuJoCo warning
    (``warnings``: the view of ``data.warning.number``, checked after every step), 2 = the stop rule
    (``pawjump.plant.stoprule``) ended the run after logging row next k - 1, 0 = fine. Before each step the
    flight law (``pawjump.plant.flight_law``, where the profile has it on) may rewrite its row. Before each ``mj_step``
    the tyre-floor friction (``pawjump.plant.tyre``) is applied from the current velocities."""
    for k in range(k0, k1):
        if every > 0 and k % every == 0:
            frames[k // every, :] = qpos
        apply_flight_law(k, prof, qvel, xmat, ix[IX.root_body], stop_consts, stop_state, consts[K.dt])
        if _control_step(k, qpos, qvel, sens, xpos, xmat, com, ctrl, prof, consts, state, ix, log, act, qfrc):
            return k, 1
        code = stop_update(k, log, qvel, stop_consts, stop_state)
        if code != 0:
            stop_state[SS.outcome] = code
            return k + 1, 2
        mj_com_vel_c(model_ptr, data_ptr)
        apply_tyre_friction(xpos, cvel, com, sens, xfrc, ix[IX.wheel_body:IX.wheel_body + 4],
                            ix[IX.wheel_touch_adr:IX.wheel_touch_adr + 4], ix[IX.root_body], tyre_consts)
        mj_step_c(model_ptr, data_ptr)
        for i in range(qacc.shape[0]):
            if not math.isfinite(qacc[i]):
                return k + 1, 1
        for i in range(warnings.shape[0]):
            if warnings[i] > 0:
                return k + 1, 1
    return k1, 0


@lru_cache(maxsize=8)
def plant_for(robot: RobotSpec, timestep_s: float, obstacle: Obstacle | None = None) -> Plant:
    """One compiled model per (robot, timestep, obstacle) and process."""
    return build_plant(robot, timestep_s=timestep_s, obstacle=obstacle)


@lru_cache(maxsize=256)
def static_crouch(plant: Plant, hip_angles: tuple[float, ...]) -> np.ndarray:
    """The (read-only, cached) static crouch pose of ``plant`` at these hip angles (rad, LEGS order)."""
    q = static_crouch_pose(plant, np.array(hip_angles))
    q.setflags(write=False)
    return q


def plant_addresses(plant: Plant) -> np.ndarray:
    """The plant's MjData addresses laid out as INDEX_BLOCKS (int64)."""
    i = plant.index
    return np.concatenate([np.atleast_1d(getattr(i, name)) for name, _ in INDEX_BLOCKS]).astype(np.int64)


@lru_cache(maxsize=32)
def plant_constants(plant: Plant, timestep_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(drivetrain constants, plant addresses, tyre constants) of ``plant`` at this step, built once per
    plant and step (read-only, shared by every thread; `closed_loop` hands the kernel copies)."""
    arrays = (drivetrain_constants(plant.robot, timestep_s), plant_addresses(plant),
              tyre_constants(plant.robot, timestep_s, wheel_axle_inertia_kg_m2(plant.robot), tyre_tops(plant.model)))
    for a in arrays:
        a.setflags(write=False)
    return arrays


def initial_state() -> np.ndarray:
    """The controller state at rest: integrals and currents zero, the wheel amplifiers on."""
    state = np.zeros(N_STATE)
    state[S.wheel_enabled:S.wheel_enabled + 4] = 1.0
    return state


@dataclass(frozen=True)
class ClosedLoop:
    """The arrays one run of the closed loop reads and writes; ``step`` advances it. ``run_profile`` is
    this plus the stop rules; the energy books step it one step at a time."""

    args: tuple             # _run_chunk's arguments after (k0, k1)
    state: np.ndarray       # controller state, STATE_BLOCKS
    log: np.ndarray         # (n steps, LOG_COLUMNS)
    frames: np.ndarray      # qpos every ``every`` steps
    every: int
    stop_state: np.ndarray  # the stop machine's state (pawjump.plant.stoprule)
    fill_profile: Callable[[int], None] = lambda k: None   # packs the profile's rows up to k (Profile.packed_lazily)

    def step(self, k0: int, k1: int) -> tuple[int, int]:
        """Steps k0..k1-1 (control, tyre law, mj_step); returns _run_chunk's (next k, status)."""
        self.fill_profile(k1)
        return _run_chunk(k0, k1, *self.args)


def _act_view(data: mujoco.MjData) -> np.ndarray:
    """``data.act``, or a one-element placeholder when the model has no activation (torque motors)."""
    return data.act if data.act.shape[0] else np.zeros(1)


def closed_loop(plant: Plant, profile: Profile, data: mujoco.MjData, *, qpos_every: int = 0,
                stop: np.ndarray | None = None) -> ClosedLoop:
    """The closed loop of ``plant`` (whose model ``data`` belongs to) along ``profile``, at step 0;
    ``stop``: the stop machine's constants (None: never stop)."""
    model = plant.model
    n = len(profile.time_s)
    prof, fill_profile = profile.packed_lazily()
    consts, ix, tyre = (a.copy() for a in plant_constants(plant, model.opt.timestep))
    state = initial_state()
    log = np.empty((n, len(LOG_COLUMNS)))   # every column of every step run is written by the kernel
    every = int(qpos_every)
    frames = np.zeros(((n + every - 1) // every if every else 1, model.nq))
    stop_state = initial_stop_state()
    args = (model._address, data._address, data.qpos, data.qvel, data.qacc, data.sensordata, data.xpos, data.xmat,
            data.subtree_com, data.ctrl, prof, consts, state, ix, log, frames, every, data.cvel, data.xfrc_applied, tyre,
            never_stop() if stop is None else np.ascontiguousarray(stop, dtype=np.float64), stop_state,
            data.warning.number, _act_view(data), data.qfrc_applied)
    return ClosedLoop(args=args, state=state, log=log, frames=frames, every=every, stop_state=stop_state,
                      fill_profile=fill_profile)


@dataclass(frozen=True)
class RunOutcome:
    log: np.ndarray
    energy_j: float
    diverged: str | None
    qpos_frames: np.ndarray | None = None
    stop_reason: str = "cap"   # what ended the run: a stoprule.OUTCOME_NAMES value, "diverged" or "callback"

    @property
    def trace(self) -> Trace:
        return Trace(self.log)


_THREAD_DATA = threading.local()
FIRST_CHUNK_STEPS = 2400   # steps in the first call into the kernel (1.2 s at 0.5 ms: a GA jump's mean is 0.85 s)


def _fresh_data(model: mujoco.MjModel) -> mujoco.MjData:
    """An MjData of ``model`` in its reset state, reused per thread and model: mj_resetData is what a new
    MjData starts from, and costs a fraction of allocating one (start-up work held under the GIL)."""
    cache = getattr(_THREAD_DATA, "by_model", None)
    if cache is None:
        cache = _THREAD_DATA.by_model = {}
    entry = cache.get(id(model))
    if entry is None or entry[0] is not model:
        if len(cache) > 16:
            cache.clear()
        entry = cache[id(model)] = (model, mujoco.MjData(model))
    mujoco.mj_resetData(model, entry[1])
    return entry[1]


def run_profile(plant: Plant, profile: Profile, qpos0: np.ndarray, *, should_stop=None,
                check_every: int = 40, qpos_every: int = 0, qvel0: np.ndarray | None = None,
                stop: np.ndarray | None = None) -> RunOutcome:
    """Step the closed loop along a desired profile from qpos0, at rest or moving with ``qvel0`` (a
    rolling start).

    ``stop``: the stop machine's constants (``stoprule.stop_constants``; None: run the whole profile),
    evaluated every step inside the kernel, as are non-finite states and MuJoCo's warnings (a
    divergence). ``should_stop(log, k)``, a Python callback, may also end it (checked every
    ``check_every`` steps; without it the whole run is one call into the kernel, GIL released). ``qpos_every > 0`` also records the
    full qpos every that many steps (for rendering).
    """
    model = plant.model
    data = _fresh_data(model)
    data.qpos[:] = qpos0
    if qvel0 is not None:
        data.qvel[:] = qvel0
    mujoco.mj_forward(model, data)
    n = len(profile.time_s)
    loop = closed_loop(plant, profile, data, qpos_every=qpos_every, stop=stop)
    state, log, frames, every, stop_state = loop.state, loop.log, loop.frames, loop.every, loop.stop_state
    # without a callback: the first chunk covers most jumps (they stop by then), so the profile's rows
    # past it are packed only for the runs that go on
    chunk = check_every if should_stop is not None else min(n, FIRST_CHUNK_STEPS)
    diverged = None
    reason = "cap"
    k = 0
    while k < n:
        k, status = loop.step(k, min(k + chunk, n))
        warned = mujoco_warning(data)   # every MuJoCo warning, not only bad accelerations
        if status == 1 or warned:
            diverged = f"simulation diverged ({warned or 'non-finite state'}) at t={k * model.opt.timestep:.4f} s"
            reason = "diverged"
            break
        if status == 2:
            reason = OUTCOME_NAMES[int(stop_state[SS.outcome])]
            break
        if should_stop is not None and should_stop(log, k - 1):
            reason = "callback"
            break
    k = max(k - 1, 0)
    return RunOutcome(log=log[: k + 1], energy_j=float(state[S.energy]), diverged=diverged,
                      qpos_frames=frames[: k // every + 1] if every else None, stop_reason=reason)
