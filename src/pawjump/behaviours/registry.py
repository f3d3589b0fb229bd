"""Behaviours beyond the thesis's five phases, each a named entry with its own parameter registry.

``BEHAVIOURS`` maps a name to a `Behaviour`: its parameter registry (a `Registry` of
`pawjump.parameters.Parameter`: name, unit, bounds, nominal default), whether it also takes the thesis's
eight jump parameters, whether it may start rolling, and the function that turns its parameters into a
desired `Profile`:

- ``jump``: the thesis's five-phase running jump (`pawjump.behaviours.profiles.running_jump_profile`), as it is.
- ``landing-jump``: the five-phase jump plus a landing routine: during the flight the legs swing to
  landing angles and every wheel spins up to the ground speed (wheel speed matching, thesis ref. [25]),
  so the tyres touch down without skidding and the robot rolls on.
- ``rolling-jump``: the landing jump from a rolling start (thesis 7.2.2): the robot rolls at the start
  speed with its legs in a rolling pose, moves them to the crouch while the wheels change to omega1
  during the acceleration phase, then jumps, lands and rolls on.
- ``step-down``: roll off the edge of a platform (``pawjump.plant.scene.drop_scene``): roll at a set speed
  in a rolling pose, swing the legs to reach angles as the front wheels pass the edge (timed from the
  edge distance), hold them through the drop and return to the rolling pose.

These are behaviours, not results: their nominal values are a sensible start, not tuned jumps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Mapping

import numpy as np

from pawjump.behaviours.profiles import JumpTiming, initial_hip_angles, running_jump_profile
from pawjump.plant.control import Profile, cumulative_angle, piecewise_linear, segment_starts
from pawjump.plant.legs import FRONT
from pawjump.plant.model import hip_positions_m, wheel_centre_depth_m
from pawjump.parameters import ACCELERATION_TIME_S, PARAMETER_NAMES, JumpParams, Parameter, ParameterError
from pawjump.robot.spec import RobotSpec
from pawjump.plant.scene import Scene

MAX_START_SPEED_M_S = 3.0


BehaviourParameter = Parameter   # a behaviour's parameter is the one parameter type (name kept for the API)
_NOMINAL_SOURCE = "a sensible start for the behaviour, not a tuned value"


def _behaviour(name: str, unit: str, description: str, lower: float, upper: float, nominal: float) -> Parameter:
    """One behaviour parameter: accepted and searched within [lower, upper], ``nominal`` when not set."""
    return Parameter(name, unit, lower, upper, nominal, description, _NOMINAL_SOURCE)


@dataclass(frozen=True)
class Registry:
    """The parameters of one behaviour, in order (a thin named collection of `Parameter`)."""

    parameters: tuple[Parameter, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def nominal(self) -> dict[str, float]:
        """The parameters' defaults (the nominal values), name -> value."""
        return {p.name: p.default for p in self.parameters}

    def bounds_array(self) -> np.ndarray:
        """(n, 2) [lower, upper] in registry order."""
        return np.array([[p.lower, p.upper] for p in self.parameters], dtype=float).reshape(-1, 2)

    def validate(self, values: Mapping[str, float], behaviour: str) -> dict[str, float]:
        """Nominal values updated with ``values``; ParameterError (one line, naming the parameter and its
        range; `Parameter.check`) for an unknown name, a non-number or a value outside the bounds."""
        by_name = {p.name: p for p in self.parameters}
        out = self.nominal()
        for name, value in values.items():
            if name not in by_name:
                allowed = ", ".join(self.names) or "none"
                raise ParameterError(f"unknown parameter {name!r} for behaviour {behaviour!r}; allowed: {allowed}")
            out[name] = by_name[name].check(value)
        return out

    def __add__(self, other: "Registry") -> "Registry":
        return Registry(self.parameters + other.parameters)


LANDING = Registry((
    _behaviour("land_delay_s", "s", "time after t_r2 at which the landing routine starts (after the takeoff)", 0.0, 0.5, 0.22),
    _behaviour("swing_s", "s", "duration of the legs' swing to the landing angles", 0.02, 0.3, 0.08),
    _behaviour("front_land_rad", "rad", "front hip angle at touchdown", -0.8, 0.6, 0.0),
    _behaviour("rear_land_rad", "rad", "rear hip angle at touchdown", -0.6, 0.8, 0.087),
    _behaviour("land_speed_ratio", "1", "wheel surface speed at touchdown / run-up speed (omega1 r)",
                       0.0, 1.5, 1.0),
    _behaviour("spin_s", "s", "time the wheels take to change to the landing speed (a ramp)", 0.0, 0.5, 0.2),
))
ROLLING_START = Registry((
    _behaviour("roll_front_rad", "rad", "front hip angle while rolling before the jump", -1.2, 0.6, -0.5),
    _behaviour("roll_rear_rad", "rad", "rear hip angle while rolling before the jump", -0.3, 0.9, 0.4),
    _behaviour("crouch_s", "s", "time to move from the rolling pose to the crouch (within tau)", 0.05,
                       ACCELERATION_TIME_S, 0.3),
))
STEP_DOWN = Registry((
    _behaviour("roll_speed_rad_s", "rad/s", "wheel speed while rolling to and off the edge", 5.0, 60.0, 15.0),
    _behaviour("accel_s", "s", "time to reach roll_speed from the start speed", 0.1, 2.0, 0.5),
    _behaviour("roll_front_rad", "rad", "front hip angle while rolling", -0.8, 0.6, -0.3),
    _behaviour("roll_rear_rad", "rad", "rear hip angle while rolling", -0.6, 0.8, 0.3),
    _behaviour("front_reach_rad", "rad", "front hip angle held through the drop", -1.2, 0.6, -0.5),
    _behaviour("rear_reach_rad", "rad", "rear hip angle held through the drop", -0.6, 1.2, 0.6),
    _behaviour("lead_s", "s", "how long before the front wheels reach the edge the swing starts", -0.3, 0.3, 0.0),
    _behaviour("reach_s", "s", "duration of the swing to the reach angles", 0.02, 0.5, 0.1),
    _behaviour("hold_s", "s", "time from the front wheels' edge crossing to the return swing", 0.05, 1.5, 0.6),
    _behaviour("recover_s", "s", "duration of the return swing to the rolling pose", 0.05, 1.0, 0.3),
))


FRONT_HIP_RANGE_RAD = (-1.2, 0.6)   # the hip angles the flight law may command (the other registries' range)
REAR_HIP_RANGE_RAD = (-0.6, 1.2)
FLIGHT_LAW = Registry((
    _behaviour("law_delay_s", "s", "time after the rear wheels leave the ground at which the law takes "
                       "over the hips (at least the minimum flight, 0.02 s)", 0.0, 0.4, 0.02),
    _behaviour("front_law_rad", "rad", "front hip angle a_front the law holds at zero pitch",
                       *FRONT_HIP_RANGE_RAD, 0.0),
    _behaviour("rear_law_rad", "rad", "rear hip angle a_rear the law holds at zero pitch",
                       *REAR_HIP_RANGE_RAD, 0.087),
    _behaviour("front_kp", "1", "front hip angle per rad of pitch (nose up positive)", -3.0, 3.0, 0.0),
    _behaviour("front_kd_s", "s", "front hip angle per rad/s of pitch rate", -0.3, 0.3, 0.0),
    _behaviour("rear_kp", "1", "rear hip angle per rad of pitch", -3.0, 3.0, 0.0),
    _behaviour("rear_kd_s", "s", "rear hip angle per rad/s of pitch rate", -0.3, 0.3, 0.0),
    _behaviour("wheel_match", "1", "wheel surface speed / body forward speed under the law (wheel speed "
                       "matching; 0: the wheels keep the jump's profile)", 0.0, 1.5, 1.0),
    _behaviour("roll_on_ratio", "1", "wheel speed after the landing / omega1 (rolling on), reached at "
                       "roll_on_accel", 0.0, 1.5, 1.0),
    _behaviour("roll_on_accel_rad_s2", "rad/s^2", "wheel acceleration from the matched speed to the "
                       "roll-on speed after the landing (0: the matched speed is held)", 0.0, 200.0, 0.0),
    _behaviour("ground_blend", "1", "after the landing the law's angles and gains move this share of the "
                       "way to the ground ones below (0: the flight law throughout)", 0.0, 1.0, 0.0),
    _behaviour("front_ground_rad", "rad", "front hip angle the ground law holds at zero pitch",
                       *FRONT_HIP_RANGE_RAD, 0.0),
    _behaviour("rear_ground_rad", "rad", "rear hip angle the ground law holds at zero pitch",
                       *REAR_HIP_RANGE_RAD, 0.087),
    _behaviour("front_ground_kp", "1", "ground law: front hip angle per rad of pitch", -3.0, 3.0, 0.0),
    _behaviour("rear_ground_kp", "1", "ground law: rear hip angle per rad of pitch", -3.0, 3.0, 0.0),
    _behaviour("ground_kd_s", "s", "ground law: hip angle per rad/s of pitch rate (both pairs)",
                       -0.3, 0.3, 0.0),
))


SECOND_JUMP = Registry((
    _behaviour("jump2_roll_s", "s", "rolling time from the first landing to the second jump's thrust "
                       "(its tau)", 0.2, 3.0, 0.8),
    _behaviour("crouch2_s", "s", "time to move from the law's angles to the crouch before the second "
                       "jump (the wheels change to omega1 meanwhile)", 0.05, 0.6, 0.25),
))


@dataclass(frozen=True)
class SecondJumpStart:
    """Where a second jump starts from, read off a first run of the same behaviour (identical up to there):
    the first landing (s), and the desired hip angles (rad) and wheel speeds (rad/s) the flight law
    commanded when the crouch for the second jump begins ((4,), LEGS order)."""

    landing_s: float
    hip_rad: np.ndarray
    wheel_rad_s: np.ndarray


@dataclass(frozen=True)
class Setting:
    """Everything a behaviour's profile is built from: its own parameters (``values``), the eight jump
    parameters where it takes them (``jump``), the time grid (s) and step (s), the robot, the scene, the
    start speed (m/s) and the rolling inserted before the jump (``timing``)."""

    values: Mapping[str, float]
    jump: JumpParams | None
    time_s: np.ndarray
    dt_s: float
    robot: RobotSpec
    scene: Scene
    start_speed_m_s: float = 0.0
    timing: JumpTiming | None = None
    second: SecondJumpStart | None = None


@dataclass(frozen=True)
class Behaviour:
    """A named behaviour: its registry, whether it takes the eight jump parameters (``uses_jump``) and may
    start rolling (``rolling_start``), its profile and start pose (hip angles, rad, LEGS order), and the
    run length it needs by default (s)."""

    name: str
    description: str
    registry: Registry
    uses_jump: bool
    rolling_start: bool
    profile: Callable[[Setting], Profile]
    initial_hips: Callable[[Setting], np.ndarray]
    default_duration_s: Callable[[Setting], float]


def _ramp(time_s: np.ndarray, t0: float, t1: float, v0: np.ndarray, v1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(value, rate) per leg (n, 4): ``v0`` before t0, linear to ``v1`` at t1, ``v1`` after (v0, v1: (4,))."""
    end = max(time_s[-1], t1) + 1.0
    cols = [piecewise_linear(time_s, [t0, t1, end], [a, b, b]) for a, b in zip(v0, v1)]
    return np.stack([c[0] for c in cols], axis=1), np.stack([c[1] for c in cols], axis=1)


def _jump_timing(s: Setting) -> JumpTiming:
    return JumpTiming(rolling_s=s.timing.rolling_s if s.timing is not None else 0.0,
                      resume_rolling_s=s.timing.resume_rolling_s if s.timing is not None else None)


def _thesis_jump(s: Setting) -> Profile:
    return running_jump_profile(s.jump, s.time_s, s.dt_s, _jump_timing(s))


def _with_wheels(profile: Profile, speed: np.ndarray, dt_s: float, **changes) -> Profile:
    """``profile`` with new wheel speeds (their angles integrated from them) and other fields changed."""
    return replace(profile, wheel_speed_rad_s=speed, wheel_angle_rad=cumulative_angle(speed, dt_s), **changes)


def _landing(s: Setting, base: Profile) -> Profile:
    """The landing routine on top of a five-phase profile: from t_r2 + rolling + land_delay_s the hips swing
    to the landing angles in swing_s and every wheel (amplifiers on) ramps from its desired speed there to
    land_speed_ratio x omega1 in spin_s (a ramp, not a step: a step of the braked rear wheels' speed
    throws the body back)."""
    v, p, t = s.values, s.jump, s.time_s
    rolling = s.timing.rolling_s if s.timing is not None else 0.0
    start = p.t_r2 + rolling + v["land_delay_s"]
    after = t >= start
    k = int(np.searchsorted(t, start))
    held = base.hip_angle_rad[min(k, len(t) - 1)]
    target = np.where(FRONT, v["front_land_rad"], v["rear_land_rad"])
    angle, rate = _ramp(t, start, start + v["swing_s"], held, target)
    hip = np.where(after[:, None], angle, base.hip_angle_rad)
    hip_rate = np.where(after[:, None], rate, base.hip_rate_rad_s)
    w_start = base.wheel_speed_rad_s[min(k, len(t) - 1)]
    w_ramp, _ = _ramp(t, start, start + v["spin_s"], w_start, np.full(4, v["land_speed_ratio"] * p.omega1))
    speed = np.where(after[:, None], w_ramp, base.wheel_speed_rad_s)
    enabled = np.where(after[:, None], 1.0, base.wheel_enabled)
    reanchor = np.maximum(base.wheel_reanchor, segment_starts(t, [start])[:, None])
    return _with_wheels(base, speed, s.dt_s, hip_angle_rad=hip, hip_rate_rad_s=hip_rate, wheel_enabled=enabled,
                        wheel_reanchor=reanchor)


def _landing_jump(s: Setting) -> Profile:
    return _landing(s, running_jump_profile(s.jump, s.time_s, s.dt_s, JumpTiming(rolling_s=_jump_timing(s).rolling_s)))


def flight_law_columns(s: Setting, on_from_s: float) -> dict[str, np.ndarray]:
    """The `Profile` columns (`pawjump.plant.control.FLIGHT_LAW_BLOCKS`, (n, 4)) of the flight law with the
    setting's FLIGHT_LAW values, on from ``on_from_s`` (s) for every leg (`pawjump.plant.flight_law`)."""
    v, n = s.values, len(s.time_s)

    def per_leg(front: float, rear: float) -> np.ndarray:
        return np.broadcast_to(np.where(FRONT, front, rear), (n, 4)).copy()

    on = np.repeat((s.time_s >= on_from_s)[:, None], 4, axis=1).astype(float)
    return dict(law_on=on, law_delay_s=per_leg(v["law_delay_s"], v["law_delay_s"]),
                law_angle_rad=per_leg(v["front_law_rad"], v["rear_law_rad"]),
                law_kp=per_leg(v["front_kp"], v["rear_kp"]), law_kd_s=per_leg(v["front_kd_s"], v["rear_kd_s"]),
                law_min_rad=per_leg(FRONT_HIP_RANGE_RAD[0], REAR_HIP_RANGE_RAD[0]),
                law_max_rad=per_leg(FRONT_HIP_RANGE_RAD[1], REAR_HIP_RANGE_RAD[1]),
                law_wheel_per_m=per_leg(*[s.robot.rolling_wheel_speed_rad_s(v["wheel_match"])] * 2),
                law_roll_rad_s=per_leg(*[v["roll_on_ratio"] * s.jump.omega1] * 2),
                law_roll_accel_rad_s2=per_leg(*[v["roll_on_accel_rad_s2"]] * 2),
                law_ground_blend=per_leg(*[v["ground_blend"]] * 2),
                law_ground_angle_rad=per_leg(v["front_ground_rad"], v["rear_ground_rad"]),
                law_ground_kp=per_leg(v["front_ground_kp"], v["rear_ground_kp"]),
                law_ground_kd_s=per_leg(*[v["ground_kd_s"]] * 2))


def _flight_law_jump(s: Setting) -> Profile:
    """The five-phase jump; the flight law armed from the end of the rear rotation (t_r2, after any rolling)."""
    rolling = _jump_timing(s).rolling_s
    base = running_jump_profile(s.jump, s.time_s, s.dt_s, JumpTiming(rolling_s=rolling))
    return replace(base, **flight_law_columns(s, s.jump.t_r2 + rolling))


def second_jump_times_s(s: Setting, landing_s: float) -> tuple[float, float]:
    """(start of the crouch, the second jump's tau) of the stairs jump, s, from the first landing."""
    t2 = landing_s + s.values["jump2_roll_s"]
    return t2 - s.values["crouch2_s"], t2


def _stairs_jump(s: Setting) -> Profile:
    """The flight-law jump; with ``s.second`` (the first landing, from a first run) a second one: from the
    crouch's start the law hands the hips back (a ramp from its last angles to the crouch) and the wheels
    (a ramp to omega1), then the five-phase jump from its tau on, its flight law re-armed on the rear
    wheels' own takeoff (`pawjump.plant.flight_law.REARM`)."""
    first = _flight_law_jump(s)
    if s.second is None:
        return first
    p, t, tau = s.jump, s.time_s, ACCELERATION_TIME_S
    t_crouch, t2 = second_jump_times_s(s, s.second.landing_s)
    base = running_jump_profile(p, t - (t2 - tau), s.dt_s)
    hip_ramp, hip_rate = _ramp(t, t_crouch, t2, s.second.hip_rad, initial_hip_angles(p))
    w_ramp, _ = _ramp(t, t_crouch, t2, s.second.wheel_rad_s, np.full(4, p.omega1))
    crouching, jumping = ((t >= t_crouch) & (t < t2))[:, None], (t >= t2)[:, None]
    second = crouching | jumping

    def pick(ramp, jump, old):
        return np.where(jumping, jump, np.where(crouching, ramp, old))

    speed = pick(w_ramp, base.wheel_speed_rad_s, first.wheel_speed_rad_s)
    law = flight_law_columns(s, p.t_r2 + (t2 - tau))
    law_on = np.where(second, np.where(law["law_on"] > 0.5, 3.0, 0.0), first.law_on)
    reanchor = np.where(second, base.wheel_reanchor, first.wheel_reanchor)
    reanchor[int(np.searchsorted(t, t_crouch))] = 1.0
    return _with_wheels(first, speed, s.dt_s, hip_angle_rad=pick(hip_ramp, base.hip_angle_rad, first.hip_angle_rad),
                        hip_rate_rad_s=pick(hip_rate, base.hip_rate_rad_s, first.hip_rate_rad_s),
                        wheel_enabled=pick(1.0, base.wheel_enabled, first.wheel_enabled), wheel_reanchor=reanchor,
                        law_on=law_on)


def _stairs_duration(s: Setting) -> float:
    """The first landing (or, before it is known, the latest it comes: t_r2 + 1.2 s) plus the rolling, the
    second jump's strokes and 1.2 s to land and roll on."""
    landing = s.second.landing_s if s.second is not None else _jump_duration(s)
    return min(landing + s.values["jump2_roll_s"] + (s.jump.t_r2 - ACCELERATION_TIME_S) + 1.2, 30.0)


def _rolling_jump(s: Setting) -> Profile:
    """The landing jump whose acceleration phase starts rolling: wheels from start_speed / r to omega1 over
    tau, hips from the rolling pose to the crouch over crouch_s."""
    return _rolling_start(s, _landing_jump)


def _rolling_flight_law_jump(s: Setting) -> Profile:
    """The flight-law jump with `_rolling_jump`'s rolling start."""
    return _rolling_start(s, _flight_law_jump)


def _rolling_start(s: Setting, jump: Callable[[Setting], Profile]) -> Profile:
    """``jump``'s profile whose acceleration phase starts rolling (ROLLING_START's values)."""
    v, p, t, tau = s.values, s.jump, s.time_s, ACCELERATION_TIME_S
    rolling = _jump_timing(s).rolling_s
    if p.t_r1 + rolling < v["crouch_s"]:
        raise ParameterError(f"crouch_s: must end before the rear rotation starts (t_r1 = {p.t_r1} s), got {v['crouch_s']}")
    base = jump(s)
    w0 = s.robot.rolling_wheel_speed_rad_s(s.start_speed_m_s)
    early = t < tau
    speed = base.wheel_speed_rad_s.copy()
    speed[early] = (w0 + (p.omega1 - w0) * t[early] / tau)[:, None]
    roll = _roll_pose(s)
    angle, rate = _ramp(t, 0.0, v["crouch_s"], roll, initial_hip_angles(p))
    crouching = (t < v["crouch_s"])[:, None]
    hip = np.where(crouching, angle, base.hip_angle_rad)
    hip_rate = np.where(crouching, rate, base.hip_rate_rad_s)
    return _with_wheels(base, speed, s.dt_s, hip_angle_rad=hip, hip_rate_rad_s=hip_rate)


def _roll_pose(s: Setting) -> np.ndarray:
    return np.where(FRONT, s.values["roll_front_rad"], s.values["roll_rear_rad"])


def time_to_cover_s(distance_m: float, v0_m_s: float, v1_m_s: float, accel_s: float) -> float:
    """Time (s) to cover ``distance_m`` when the speed goes linearly from v0 to v1 over accel_s, then holds."""
    ramp_m = 0.5 * (v0_m_s + v1_m_s) * accel_s
    if distance_m <= 0.0:
        return 0.0
    if distance_m >= ramp_m:
        return accel_s + (distance_m - ramp_m) / v1_m_s
    a = (v1_m_s - v0_m_s) / accel_s
    if abs(a) < 1e-12:
        return distance_m / v0_m_s
    return float((-v0_m_s + math.sqrt(max(v0_m_s ** 2 + 2 * a * distance_m, 0.0))) / a)


def front_edge_time_s(s: Setting) -> float:
    """When the front wheels' centres reach the drop's edge, from the edge distance, the start speed and the
    rolling speed (the rolling pose's front wheel position from the robot's geometry)."""
    if s.scene.kind != "drop":
        raise ParameterError("step-down: needs a drop scene (--drop H); the scene is "
                             f"{s.scene.kind!r}")
    v = s.values
    hip_x = hip_positions_m(s.robot)[0, 0]
    wheel_x = hip_x - wheel_centre_depth_m(s.robot) * math.sin(v["roll_front_rad"])
    v1 = s.robot.rolling_ground_speed_m_s(v["roll_speed_rad_s"])
    return time_to_cover_s(s.scene.first_edge_m - wheel_x, s.start_speed_m_s, v1, v["accel_s"])


def _step_down(s: Setting) -> Profile:
    v, t = s.values, s.time_s
    w0 = s.robot.rolling_wheel_speed_rad_s(s.start_speed_m_s)
    wheel, _ = piecewise_linear(t, [0.0, v["accel_s"], max(t[-1], v["accel_s"]) + 1.0],
                                [w0, v["roll_speed_rad_s"], v["roll_speed_rad_s"]])
    speed = np.repeat(wheel[:, None], 4, axis=1)
    edge = front_edge_time_s(s)
    t_reach, t_back = edge - v["lead_s"], edge + v["hold_s"]
    if t_back < t_reach + v["reach_s"]:
        raise ParameterError(f"hold_s: the return swing must start after the reach swing ends "
                             f"(hold_s >= reach_s - lead_s = {v['reach_s'] - v['lead_s']:g} s), got {v['hold_s']}")
    roll = _roll_pose(s)
    reach = np.where(FRONT, v["front_reach_rad"], v["rear_reach_rad"])
    out_a, out_r = _ramp(t, t_reach, t_reach + v["reach_s"], roll, reach)
    back_a, back_r = _ramp(t, t_back, t_back + v["recover_s"], reach, roll)
    returning = (t >= t_back)[:, None]
    zeros = np.zeros((len(t), 4))
    return Profile(time_s=t, hip_angle_rad=np.where(returning, back_a, out_a),
                   hip_rate_rad_s=np.where(returning, back_r, out_r),
                   wheel_angle_rad=cumulative_angle(speed, s.dt_s), wheel_speed_rad_s=speed,
                   wheel_enabled=np.ones((len(t), 4)), wheel_reanchor=zeros)


def _jump_duration(s: Setting) -> float:
    """A run long enough to see the landing and the rolling on: t_r2 plus 1.2 s."""
    return min(s.jump.t_r2 + 1.2, 30.0)


BEHAVIOURS: dict[str, Behaviour] = {b.name: b for b in (
    Behaviour("jump", "the thesis's five-phase running jump (section 5.1), from standstill", Registry(), True,
              False, _thesis_jump, lambda s: initial_hip_angles(s.jump), _jump_duration),
    Behaviour("landing-jump", "the five-phase jump with a landing routine (leg placement, wheel speed matching)",
              LANDING, True, False, _landing_jump, lambda s: initial_hip_angles(s.jump), _jump_duration),
    Behaviour("rolling-jump", "the landing jump from a rolling start (thesis 7.2.2)", ROLLING_START + LANDING,
              True, True, _rolling_jump, _roll_pose, _jump_duration),
    Behaviour("flight-law-jump", "the five-phase jump with hip feedback on the body's pitch from the rear "
              "takeoff on (flight and landing) and wheel speed matching", FLIGHT_LAW, True, False, _flight_law_jump,
              lambda s: initial_hip_angles(s.jump), _jump_duration),
    Behaviour("rolling-flight-law-jump", "the flight-law jump from a rolling start (thesis 7.2.2)",
              ROLLING_START + FLIGHT_LAW, True, True, _rolling_flight_law_jump, _roll_pose, _jump_duration),
    Behaviour("stairs-jump", "the flight-law jump twice: the second jump starts a set rolling time after the "
              "first landing (two steps of stairs)", FLIGHT_LAW + SECOND_JUMP, True, False, _stairs_jump,
              lambda s: initial_hip_angles(s.jump), _stairs_duration),
    Behaviour("step-down", "roll off a platform's edge (--drop) and roll on", STEP_DOWN, False, True, _step_down,
              _roll_pose, lambda s: min(front_edge_time_s(s) + 1.5, 30.0)),
)}


def behaviour(name: str) -> Behaviour:
    """The behaviour ``name``; ParameterError listing the behaviours for any other name."""
    try:
        return BEHAVIOURS[name]
    except KeyError:
        raise ParameterError(f"behaviour: unknown {name!r}; allowed: {', '.join(BEHAVIOURS)}") from None


def split_values(b: Behaviour, values: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """(the eight jump parameters' overrides, the behaviour's own values) of a mixed NAME=VALUE mapping."""
    jump = {k: v for k, v in values.items() if k in PARAMETER_NAMES}
    if jump and not b.uses_jump:
        name = next(iter(jump))
        raise ParameterError(f"unknown parameter {name!r} for behaviour {b.name!r}; allowed: "
                             f"{', '.join(b.registry.names)}")
    return jump, {k: v for k, v in values.items() if k not in PARAMETER_NAMES}


def check_start_speed(b: Behaviour, start_speed_m_s: float) -> float:
    """The start speed (m/s), or ParameterError: in [0, MAX_START_SPEED_M_S], and 0 for a behaviour that
    starts from standstill."""
    v = float(start_speed_m_s)
    if not (math.isfinite(v) and 0.0 <= v <= MAX_START_SPEED_M_S):
        raise ParameterError(f"start_speed_m_s: must be in [0, {MAX_START_SPEED_M_S:g}] m/s, got {v:g}")
    if v > 0.0 and not b.rolling_start:
        rolling = ", ".join(n for n, x in BEHAVIOURS.items() if x.rolling_start)
        raise ParameterError(f"start_speed_m_s: behaviour {b.name!r} starts from standstill (0 m/s); "
                             f"a rolling start needs one of: {rolling}")
    return v
