"""Behaviours as desired hip-angle and wheel-speed profiles: the five-phase running jump (section 5.1),
the stand-up manoeuvre (section 2.6) and the standing jump (section 4.3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pawjump.plant.control import FLIGHT_LAW_BLOCKS, Profile, cumulative_angle, piecewise_linear, segment_starts
from pawjump.plant.legs import FRONT
from pawjump.parameters import (ACCELERATION_TIME_S, FRONT_ANGLE_FINAL_RAD, FRONT_ANGLE_INITIAL_RAD,
                                FRONT_WHEEL_FREE_END_S, REAR_ANGLE_FINAL_RAD, JumpParams)


def _per_leg(front: np.ndarray, rear: np.ndarray) -> np.ndarray:
    return np.stack([front, front, rear, rear], axis=1)


@dataclass(frozen=True)
class JumpTiming:
    """Transitions around the jump (thesis future work): ``rolling_s`` of steady rolling at omega1 between
    the acceleration phase and the jump (every jump time shifts by it), and, if ``resume_rolling_s`` is
    set, all wheels return to omega1 that long after t_r2 (rolling away after landing)."""

    rolling_s: float = 0.0
    resume_rolling_s: float | None = None

    def __post_init__(self) -> None:
        if not (0.0 <= self.rolling_s <= 20.0):
            raise ValueError(f"rolling_s: must be in [0, 20] s, got {self.rolling_s}")
        if self.resume_rolling_s is not None and not (0.0 < self.resume_rolling_s <= 20.0):
            raise ValueError(f"resume_rolling_s: must be in (0, 20] s, got {self.resume_rolling_s}")


def brake_start_s(params: JumpParams, rolling_s: float = 0.0, approach_s: float = 0.0) -> float:
    """When the rear wheels switch from omega2 to omega3 and start braking (s): t_w, shifted by the
    steady rolling inserted before the jump (``rolling_s``, `JumpTiming`) and by the approach rolled
    before a rolling-start behaviour (``approach_s``). The one place the brake start is computed."""
    return params.t_w + rolling_s + approach_s


@dataclass(frozen=True, eq=False)
class RunningJump:
    """The running jump as a run needs it, computed once: the desired ``profile``, the crouch it starts
    from (``initial_hip_angles_rad``, LEGS order) and the brake start the metrics read (``brake_start_s``,
    the profile's switch from omega2 to omega3)."""

    profile: Profile
    initial_hip_angles_rad: tuple[float, ...]
    brake_start_s: float


def running_jump(params: JumpParams, time_s: np.ndarray, dt_s: float, timing: JumpTiming | None = None) -> RunningJump:
    """`running_jump_profile` with its start crouch and its brake start (computed once, for the profile's
    switch and for the metrics)."""
    timing = timing or JumpTiming()
    t_brake = brake_start_s(params, timing.rolling_s)
    return RunningJump(_running_jump_profile(params, time_s, dt_s, timing, t_brake),
                       tuple(initial_hip_angles(params)), t_brake)


def running_jump_profile(params: JumpParams, time_s: np.ndarray, dt_s: float,
                         timing: JumpTiming | None = None) -> Profile:
    """Figures 5.1/5.2/5.4/5.5 reconstructed from the text.

    Hips: front legs hold delta_f1 until tau, then thrust linearly to delta_f2 at t_f; rear legs hold
    delta_r1 until t_r1, then rotate linearly to delta_r2 at t_r2; all hold afterwards (landing).
    Wheels: all accelerate linearly from rest to omega1 over [0, tau]; then the front wheels spin freely
    until 0.7 s (amplifier off) and afterwards track omega1 again; the rear wheels step to omega2 at tau
    and to omega3 at t_w. ``timing`` adds steady rolling before the jump and rolling away after it.
    """
    timing = timing or JumpTiming()
    return _running_jump_profile(params, time_s, dt_s, timing, brake_start_s(params, timing.rolling_s))


def _running_jump_profile(params: JumpParams, time_s: np.ndarray, dt_s: float, timing: JumpTiming,
                          t_brake: float) -> Profile:
    """`running_jump_profile` with its brake start ``t_brake`` (s) given."""
    p, tau = params, ACCELERATION_TIME_S
    s = timing.rolling_s
    end = max(time_s[-1], p.t_r2 + s, p.t_f + s, t_brake) + 1.0
    front_hip = piecewise_linear(time_s, [0, tau + s, p.t_f + s, end],
                                 [FRONT_ANGLE_INITIAL_RAD] * 2 + [FRONT_ANGLE_FINAL_RAD] * 2)
    rear_hip = piecewise_linear(time_s, [0, p.t_r1 + s, p.t_r2 + s, end], [p.delta_r1] * 2 + [REAR_ANGLE_FINAL_RAD] * 2)
    front_knots, front_values = [0, tau, end], [0.0, p.omega1, p.omega1]
    rear_knots = [0, tau, tau + s, tau + s, t_brake, t_brake, end]
    rear_values = [0.0, p.omega1, p.omega1, p.omega2, p.omega2, p.omega3, p.omega3]
    front_switch, rear_switch = [FRONT_WHEEL_FREE_END_S + s], [tau + s, t_brake]
    if timing.resume_rolling_s is not None:
        back = max(p.t_r2, p.t_w, FRONT_WHEEL_FREE_END_S) + s + timing.resume_rolling_s
        rear_knots, rear_values = rear_knots[:-1] + [back, back, end], rear_values[:-1] + [p.omega3, p.omega1, p.omega1]
        front_switch, rear_switch = front_switch + [back], rear_switch + [back]
    front_wheel, _ = piecewise_linear(time_s, front_knots, front_values)
    rear_wheel, _ = piecewise_linear(time_s, rear_knots, rear_values)
    wheel_speed = _per_leg(front_wheel, rear_wheel)
    front_enabled = ~((time_s >= tau + s) & (time_s < FRONT_WHEEL_FREE_END_S + s))
    enabled = _per_leg(front_enabled, np.ones_like(front_enabled))
    reanchor = _per_leg(segment_starts(time_s, front_switch), segment_starts(time_s, rear_switch))
    return Profile(time_s=time_s, hip_angle_rad=_per_leg(front_hip[0], rear_hip[0]),
                   hip_rate_rad_s=_per_leg(front_hip[1], rear_hip[1]),
                   wheel_angle_rad=cumulative_angle(wheel_speed, dt_s), wheel_speed_rad_s=wheel_speed,
                   wheel_enabled=enabled, wheel_reanchor=reanchor)


def initial_hip_angles(params: JumpParams) -> np.ndarray:
    """The crouch the running jump starts from: delta_f1 at the front, delta_r1 at the rear."""
    return np.where(FRONT, FRONT_ANGLE_INITIAL_RAD, params.delta_r1)


def _hold_wheels(time_s: np.ndarray) -> dict[str, np.ndarray]:
    zeros = np.zeros((len(time_s), 4))
    return dict(wheel_angle_rad=zeros, wheel_speed_rad_s=zeros.copy(), wheel_enabled=np.ones((len(time_s), 4)),
                wheel_reanchor=zeros.copy())


@dataclass(frozen=True)
class StandUpParams:
    """Stand-up (section 2.6): lying on the belly, legs parallel to the ground, commanded to vertical.

    The legs follow a smooth (cosine) trajectory from their start angles to 0 over ``duration_s``.
    """

    start_s: float = 0.2
    duration_s: float = 1.5
    front_start_rad: float = -np.pi / 2
    rear_start_rad: float = np.pi / 2
    total_s: float = 2.5


def stand_up_profile(sp: StandUpParams, time_s: np.ndarray) -> Profile:
    s = np.clip((time_s - sp.start_s) / sp.duration_s, 0.0, 1.0)
    blend = 0.5 * (1 - np.cos(np.pi * s))
    rate = np.where((s > 0) & (s < 1), 0.5 * np.pi * np.sin(np.pi * s) / sp.duration_s, 0.0)
    front = sp.front_start_rad * (1 - blend)
    rear = sp.rear_start_rad * (1 - blend)
    return Profile(time_s=time_s, hip_angle_rad=_per_leg(front, rear),
                   hip_rate_rad_s=_per_leg(-sp.front_start_rad * rate, -sp.rear_start_rad * rate),
                   **_hold_wheels(time_s))


@dataclass(frozen=True)
class StandingJumpParams:
    """Standing jump (section 4.3): no run-up; crouch, front legs thrust (robot leans back on its hind
    legs), then the rear legs rotate back to throw the body up. Wheels hold their angle."""

    front_initial_rad: float = -1.05
    rear_initial_rad: float = -0.35
    front_start_s: float = 0.3
    front_end_s: float = 0.36
    front_final_rad: float = 0.3
    rear_start_s: float = 0.28
    rear_end_s: float = 0.40
    rear_final_rad: float = 0.6
    total_s: float = 1.0


def standing_jump_profile(sj: StandingJumpParams, time_s: np.ndarray) -> Profile:
    end = time_s[-1] + 1.0
    front = piecewise_linear(time_s, [0, sj.front_start_s, sj.front_end_s, end],
                             [sj.front_initial_rad] * 2 + [sj.front_final_rad] * 2)
    rear = piecewise_linear(time_s, [0, sj.rear_start_s, sj.rear_end_s, end],
                            [sj.rear_initial_rad] * 2 + [sj.rear_final_rad] * 2)
    return Profile(time_s=time_s, hip_angle_rad=_per_leg(front[0], rear[0]), hip_rate_rad_s=_per_leg(front[1], rear[1]),
                   **_hold_wheels(time_s))


def with_approach(profile: Profile, approach_steps: int, wheel_speed_rad_s: float, dt_s: float) -> Profile:
    """``profile`` started ``approach_steps`` later, after steady rolling (the approach to a step): through
    the approach the hips hold the profile's first desired angles (rate 0), every wheel tracks
    ``wheel_speed_rad_s`` (its desired angle advancing from 0) with the amplifiers as at the profile's first
    step, and the flight law is off; the profile's own rows follow, their wheel angles carried on from the
    approach. A robot started rolling at that speed in that pose is in the same state when its behaviour
    begins whatever the approach lasts, so its reach from there does not depend on it."""
    m = int(approach_steps)
    if m < 0:
        raise ValueError(f"approach_steps: must be >= 0, got {approach_steps}")
    if m == 0:
        return profile
    n = len(profile.time_s)

    def prefixed(rows: np.ndarray | None, head: np.ndarray | float | None) -> np.ndarray | None:
        if rows is None or np.ndim(rows) != 2 or np.shape(rows)[0] != n:
            return rows   # absent, or one value per leg for every step
        lead = np.broadcast_to(rows[0] if head is None else head, (m, rows.shape[1]))
        return np.concatenate([lead, rows])

    lead_angle = wheel_speed_rad_s * dt_s * np.arange(m)
    wheel_angle = np.concatenate([np.repeat(lead_angle[:, None], 4, axis=1),
                                  profile.wheel_angle_rad + wheel_speed_rad_s * dt_s * m])
    reanchor = prefixed(profile.wheel_reanchor, 0.0)
    reanchor[0] = 1.0
    law = {name: prefixed(getattr(profile, name), 0.0 if name == "law_on" else None) for name in FLIGHT_LAW_BLOCKS}
    return Profile(time_s=np.arange(n + m) * dt_s, hip_angle_rad=prefixed(profile.hip_angle_rad, None),
                   hip_rate_rad_s=prefixed(profile.hip_rate_rad_s, 0.0), wheel_angle_rad=wheel_angle,
                   wheel_speed_rad_s=prefixed(profile.wheel_speed_rad_s, wheel_speed_rad_s),
                   wheel_enabled=prefixed(profile.wheel_enabled, None), wheel_reanchor=reanchor, **law)


def concat_profiles(first: Profile, then: Profile, dt_s: float) -> Profile:
    """``first`` followed by ``then`` on one time grid: the desired wheel angles integrated over both (the
    wheels re-anchored where ``then`` begins), the flight law's columns zero where a part has none."""
    n1, n2 = len(first.time_s), len(then.time_s)
    speed = np.concatenate([first.wheel_speed_rad_s, then.wheel_speed_rad_s])
    reanchor = np.concatenate([first.wheel_reanchor, then.wheel_reanchor])
    reanchor[n1] = 1.0

    def joined(name: str) -> np.ndarray | None:
        a, b = getattr(first, name), getattr(then, name)
        if a is None and b is None:
            return None
        rows = lambda x, n: np.zeros((n, 4)) if x is None else np.array(np.broadcast_to(x, (n, 4)))
        return np.concatenate([rows(a, n1), rows(b, n2)])

    return Profile(time_s=np.arange(n1 + n2) * dt_s,
                   hip_angle_rad=np.concatenate([first.hip_angle_rad, then.hip_angle_rad]),
                   hip_rate_rad_s=np.concatenate([first.hip_rate_rad_s, then.hip_rate_rad_s]),
                   wheel_angle_rad=cumulative_angle(speed, dt_s), wheel_speed_rad_s=speed,
                   wheel_enabled=np.concatenate([first.wheel_enabled, then.wheel_enabled]), wheel_reanchor=reanchor,
                   **{name: joined(name) for name in FLIGHT_LAW_BLOCKS})


def slow_down_profile(after: Profile, pose_rad: np.ndarray, wheel_speed_rad_s: float, slow_s: float, settle_s: float,
                      dt_s: float) -> Profile:
    """What follows ``after`` to bring a landed robot back to steady rolling: over ``slow_s`` the hips move
    linearly from ``after``'s last desired angles to ``pose_rad`` (rad, LEGS order) and every wheel from its
    last desired speed to ``wheel_speed_rad_s``, amplifiers on; then both hold for ``settle_s``."""
    m1, m2 = int(round(slow_s / dt_s)), int(round(settle_s / dt_s))
    if m1 < 1 or m2 < 0:
        raise ValueError(f"slow_s, settle_s: must be at least one step and >= 0, got {slow_s}, {settle_s}")
    share = (np.arange(m1) / m1)[:, None]
    h0, w0 = after.hip_angle_rad[-1], after.wheel_speed_rad_s[-1]
    w1 = np.full(4, wheel_speed_rad_s)
    hip = np.concatenate([h0 + (pose_rad - h0) * share, np.broadcast_to(pose_rad, (m2, 4))])
    rate = np.concatenate([np.broadcast_to((pose_rad - h0) / slow_s, (m1, 4)), np.zeros((m2, 4))])
    speed = np.concatenate([w0 + (w1 - w0) * share, np.broadcast_to(w1, (m2, 4))])
    n = m1 + m2
    reanchor = np.zeros((n, 4))
    reanchor[0] = 1.0
    return Profile(time_s=np.arange(n) * dt_s, hip_angle_rad=hip, hip_rate_rad_s=rate,
                   wheel_angle_rad=cumulative_angle(speed, dt_s), wheel_speed_rad_s=speed,
                   wheel_enabled=np.ones((n, 4)), wheel_reanchor=reanchor)
