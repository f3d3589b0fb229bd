"""When a running jump's outcome is known: the per-step stop state machine of the numba time loop.

A run ends as soon as its outcome is certain (issue 10 item 3, issue 13 item 1):

* **failed**: the body flipped (pitch past 90 deg or upside down) or struck the ground before the
  landing (the run ends ``fail_grace_s`` later, so that a divergence, which an exploding model shows
  first as a strike, is still caught and reported), or the state diverged (the kernel's own check);
* **landed and settled**: the rear wheels left the ground after the front wheels did (for at least
  ``metrics.MIN_FLIGHT_S``: the takeoff of ``metrics.find_rear_takeoff``), came down again (the
  landing), every wheel has touched since, ``linger_s`` has passed since the landing, and the body has
  been quiet (vertical speed and angular rate small, every wheel down but for tyre chatter) for
  ``settle_s``;
* **no takeoff**: past ``no_lift_deadline_s`` (the latest start of a takeoff the metrics count: the end
  of the rear leg rotation plus ``metrics.TAKEOFF_WINDOW_S``) no takeoff has started and the rear
  wheels are down (a later lift is the rolling robot bouncing, not the jump);

and at the latest at the end of the profile (the scenario's duration cap). The rules read the row the
kernel has just logged, with the same thresholds and comparisons as the metrics read the trace, so the
takeoff and landing steps found here are those ``pawjump.metrics.flight`` finds in the returned trace.

``STOP_CONSTANTS`` names the constants (``SC``) and ``STOP_STATE`` the state carried step to step
(``SS``); both are float64 arrays the kernel indexes by name, like ``kernel.K`` and ``kernel.S``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from pawjump.plant.jit import njit

from pawjump.plant.legs import FRONT
from pawjump.plant.trace import C_B_TOUCH, C_PITCH, C_UP, C_W_TOUCH

# shared by the time loop's stop rules, the flight law and the metrics (which read them from here)
CONTACT_FORCE_N = 0.5        # a wheel or the body touches the ground above this normal force
MIN_FLIGHT_S = 0.02          # a flight shorter than this is a bounce, not a takeoff

# stop outcomes (the kernel's stop code)
RUNNING, FLIPPED, STRUCK, SETTLED, NO_TAKEOFF = 0, 1, 2, 3, 4
OUTCOME_NAMES = {RUNNING: "cap", FLIPPED: "flipped", STRUCK: "body strike", SETTLED: "settled",
                 NO_TAKEOFF: "no takeoff"}


def _layout(type_name: str, names: tuple[str, ...]):
    return namedtuple(type_name, names)(*range(len(names))), len(names)


STOP_CONSTANTS: tuple[str, ...] = (
    "enabled",              # 0: never stop early (the run lasts the whole profile)
    "track",                # 1 with enabled 0: follow the takeoff and landing (for `pawjump.plant.flight_law`), never stop
    "after_s",              # wheel lifts count only after this time (metrics: ACCELERATION_TIME_S), s
    "contact_force_n",      # a wheel or the body touches above this normal force, N
    "min_flight_s",         # a rear lift shorter than this is a bounce, s
    "no_lift_deadline_s",   # the latest start of the takeoff (metrics: takeoff_by_s), s
    "linger_s",             # at least this long after the landing, s
    "settle_s",             # the body quiet for this long, s
    "settle_vz_m_s",        # quiet: |vertical speed of the body| below this, m/s
    "settle_rate_rad_s",    # quiet: |angular velocity of the body| below this, rad/s
    "chatter_s",            # quiet: every wheel touched within this long (tyre chatter), s
    "fail_grace_s",         # a flip or strike ends the run this long later (a divergence, caught in that
                            # time, is the failure to report: an exploding model strikes first), s
    "front_0", "front_1", "front_2", "front_3",   # 1 for a front leg (legs.FRONT), LEGS order
)
SC, N_STOP_CONSTANTS = _layout("StopConstantIndex", STOP_CONSTANTS)

STOP_STATE: tuple[str, ...] = (
    "outcome",              # the stop code once stopped
    "failed_at",            # step of the first flip or strike (-1: none)
    "failure",              # its stop code
    "front_seen",           # 1 once both front wheels were off the ground (after after_s)
    "rear_start",           # first step of the current rear-airborne run, -1 when the rear is down
    "takeoff",              # takeoff step (-1: none yet)
    "landing",              # landing step (-1: none yet)
    "all_down",             # first step at which every wheel has touched since the landing (-1: not yet)
    "quiet",                # steps the body has been quiet in a row
    "touched_0", "touched_1", "touched_2", "touched_3",          # wheel touched since the landing
    "last_touch_0", "last_touch_1", "last_touch_2", "last_touch_3",  # last step each wheel touched
)
SS, N_STOP_STATE = _layout("StopStateIndex", STOP_STATE)

# defaults of the settle rule (Scenario overrides linger and settle time)
SETTLE_VZ_M_S = 0.5        # the suspension rocks on for seconds at ~0.3 m/s and ~2 rad/s: "settled" is
SETTLE_RATE_RAD_S = 3.0    # back on four wheels, not at rest (docs/benchmarks.md, stop rules)
CHATTER_S = 0.01
FAIL_GRACE_S = 0.02


def stop_constants(*, enabled: bool, track: bool = False, after_s: float, contact_force_n: float, min_flight_s: float,
                   no_lift_deadline_s: float, linger_s: float, settle_s: float,
                   settle_vz_m_s: float = SETTLE_VZ_M_S, settle_rate_rad_s: float = SETTLE_RATE_RAD_S,
                   chatter_s: float = CHATTER_S, fail_grace_s: float = FAIL_GRACE_S) -> np.ndarray:
    """The stop constants laid out as STOP_CONSTANTS (float64)."""
    values = dict(enabled=float(enabled), track=float(track), after_s=after_s, contact_force_n=contact_force_n,
                  min_flight_s=min_flight_s, no_lift_deadline_s=no_lift_deadline_s, linger_s=linger_s,
                  settle_s=settle_s, settle_vz_m_s=settle_vz_m_s, settle_rate_rad_s=settle_rate_rad_s,
                  chatter_s=chatter_s, fail_grace_s=fail_grace_s)
    values.update({f"front_{j}": float(FRONT[j]) for j in range(4)})
    return np.array([values[name] for name in STOP_CONSTANTS], dtype=np.float64)


def never_stop() -> np.ndarray:
    """Constants that run the whole profile (the stop machine off)."""
    return stop_constants(enabled=False, after_s=0.0, contact_force_n=0.5, min_flight_s=0.02,
                          no_lift_deadline_s=math.inf, linger_s=0.0, settle_s=0.0)


def tracking_constants(after_s: float, contact_force_n: float, min_flight_s: float) -> np.ndarray:
    """Constants that follow the rear takeoff and the landing (the state `pawjump.plant.flight_law` reads) over
    the whole profile without ever stopping the run."""
    return stop_constants(enabled=False, track=True, after_s=after_s, contact_force_n=contact_force_n,
                          min_flight_s=min_flight_s, no_lift_deadline_s=math.inf, linger_s=0.0, settle_s=0.0)


def initial_stop_state() -> np.ndarray:
    state = np.zeros(N_STOP_STATE)
    for name in ("rear_start", "takeoff", "landing", "all_down", "failed_at"):
        state[getattr(SS, name)] = -1.0
    for j in range(4):
        state[SS.last_touch_0 + j] = -1e18
    return state


@njit(cache=True, nogil=True)
def stop_update(k, log, qvel, sc, ss):
    """Advance the stop machine by logged row ``k`` (``qvel``: the state of that row; the root free
    joint's dofs first: linear velocity in the world frame, angular velocity in the body frame).
    Returns the stop code (RUNNING to go on; always with ``enabled`` 0, ``track`` 1 only follows the state)."""
    if sc[SC.enabled] < 0.5:
        if sc[SC.track] > 0.5:
            _advance(k, log, qvel, sc, ss)
        return RUNNING
    return _advance(k, log, qvel, sc, ss)


@njit(cache=True, nogil=True)
def _advance(k, log, qvel, sc, ss):
    """One step of the stop machine (`stop_update`)."""
    cf = sc[SC.contact_force_n]
    t_now = log[k, 0]
    if ss[SS.failed_at] >= 0.0:
        return int(ss[SS.failure]) if t_now - log[int(ss[SS.failed_at]), 0] >= sc[SC.fail_grace_s] else RUNNING
    landed = ss[SS.landing] >= 0.0
    failure = RUNNING
    if log[k, C_UP] < 0.0 or abs(log[k, C_PITCH]) > math.pi / 2:
        failure = FLIPPED
    elif not landed and log[k, C_B_TOUCH] > cf:
        failure = STRUCK
    if failure != RUNNING:
        ss[SS.failed_at] = k
        ss[SS.failure] = failure
        return failure if sc[SC.fail_grace_s] <= 0.0 else RUNNING
    late = t_now > sc[SC.after_s]
    front_air = late
    rear_air = late
    for j in range(4):
        up = log[k, C_W_TOUCH + j] < cf
        if sc[SC.front_0 + j] > 0.5:
            front_air = front_air and up
        else:
            rear_air = rear_air and up
        if not up:
            ss[SS.last_touch_0 + j] = k
    if front_air:
        ss[SS.front_seen] = 1.0
    rear_air = rear_air and ss[SS.front_seen] > 0.5
    if not landed and ss[SS.takeoff] < 0.0:
        if rear_air:
            if ss[SS.rear_start] < 0.0 and t_now <= sc[SC.no_lift_deadline_s]:
                ss[SS.rear_start] = k
        elif ss[SS.rear_start] >= 0.0:
            start = int(ss[SS.rear_start])
            if log[k - 1, 0] - log[start, 0] >= sc[SC.min_flight_s]:   # metrics: t[stop-1] - t[start]
                ss[SS.takeoff] = start
                ss[SS.landing] = k
                landed = True
            ss[SS.rear_start] = -1.0
    rate = math.sqrt(qvel[3] * qvel[3] + qvel[4] * qvel[4] + qvel[5] * qvel[5])
    quiet = abs(qvel[2]) < sc[SC.settle_vz_m_s] and rate < sc[SC.settle_rate_rad_s]
    dt = log[k, 0] - log[k - 1, 0] if k > 0 else 0.0
    for j in range(4):
        quiet = quiet and (k - ss[SS.last_touch_0 + j]) * dt <= sc[SC.chatter_s]
    ss[SS.quiet] = ss[SS.quiet] + 1.0 if quiet else 0.0
    settled = k > 0 and ss[SS.quiet] * dt >= sc[SC.settle_s]
    if not landed:
        if ss[SS.rear_start] < 0.0 and t_now > sc[SC.no_lift_deadline_s]:
            return NO_TAKEOFF
        return RUNNING
    landing = int(ss[SS.landing])
    if ss[SS.all_down] < 0.0:
        every = True
        for j in range(4):
            if log[k, C_W_TOUCH + j] >= cf:
                ss[SS.touched_0 + j] = 1.0
            every = every and ss[SS.touched_0 + j] > 0.5
        if every:
            ss[SS.all_down] = k
    if ss[SS.all_down] < 0.0 or log[k, 0] - log[landing, 0] <= sc[SC.linger_s]:
        return RUNNING
    return SETTLED if settled else RUNNING
