"""Flight and contact detection on a trace: when the wheels leave the ground and touch it again.

The contact rule is the stop machine's (`pawjump.plant.stoprule`: CONTACT_FORCE_N, MIN_FLIGHT_S), so the
time loop and the metrics decide "airborne" alike. Pure functions of the logged wheel normal forces and
times; the jump metrics (`pawjump.metrics.jump`) and the scene outcomes (`pawjump.metrics.outcome`) read
their flights here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pawjump.plant.jit import njit
from pawjump.plant.legs import FRONT
from pawjump.plant.stoprule import CONTACT_FORCE_N, MIN_FLIGHT_S

TAKEOFF_WINDOW_S = 0.45     # the jump's takeoff starts at most this long after the rear legs stop (t_r2):
                            # a later lift is the rolling robot bouncing (the 1.2 s run of old ended there)
JUMP_END_AFTER_LANDING_S = 0.05   # the jump's part of a run ends this long after the landing (once every
                                  # wheel is down again): its wheel paths and peaks are measured there


def true_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the True runs of a boolean array."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2], edges[1::2]))


def wheels_off_ground(wheel_touch_n: np.ndarray, legs: np.ndarray) -> np.ndarray:
    """(n,) True where every wheel of ``legs`` (a LEGS-order boolean mask) reads a normal force below
    CONTACT_FORCE_N: ``np.all(wheel_touch_n[:, legs] < CONTACT_FORCE_N, axis=1)`` column by column,
    without the (n, k) copies."""
    cols = np.flatnonzero(legs)
    off = np.ones(len(wheel_touch_n), dtype=bool)
    for c in cols:
        off &= wheel_touch_n[:, c] < CONTACT_FORCE_N
    return off


@dataclass(frozen=True)
class FlightPhase:
    takeoff_index: int | None
    landing_index: int | None


def find_flight(time_s: np.ndarray, wheel_touch_n: np.ndarray, after_s: float = 0.0) -> FlightPhase:
    """First interval (after ``after_s``) with no wheel on the ground lasting at least MIN_FLIGHT_S."""
    airborne = np.all(wheel_touch_n < CONTACT_FORCE_N, axis=1) & (time_s > after_s)
    for start, stop in true_runs(airborne):
        if time_s[stop - 1] - time_s[start] >= MIN_FLIGHT_S:
            landing = stop if stop < len(time_s) else None
            return FlightPhase(int(start), None if landing is None else int(landing))
    return FlightPhase(None, None)


def find_rear_takeoff(time_s: np.ndarray, wheel_touch_n: np.ndarray, front: np.ndarray,
                      after_s: float = 0.0, before_s: float | None = None) -> FlightPhase:
    """Takeoff of a running jump: the rear wheels leave the ground (for at least MIN_FLIGHT_S) after the
    front wheels have already left it once since ``after_s``. Landing: the rear wheels' next touch.

    The front wheels may be down again by then (a bound): stepping onto an obstacle needs each wheel
    path to pass over its edge, not all four wheels in the air at once. ``before_s``: the takeoff
    starts at the latest then (None: any time).
    """
    front = np.asarray(front, dtype=bool)
    touch = np.asarray(wheel_touch_n, dtype=np.float64)
    if touch.ndim != 2 or front.shape != (touch.shape[1],):
        raise ValueError(f"front: must be a boolean mask of the {touch.shape[-1]} wheel columns, got shape {front.shape}")
    start, stop = _rear_takeoff(np.asarray(time_s, dtype=np.float64), touch, front, float(after_s),
                                0.0 if before_s is None else float(before_s), before_s is not None,
                                MIN_FLIGHT_S, CONTACT_FORCE_N)
    if start < 0:
        return FlightPhase(None, None)
    return FlightPhase(int(start), int(stop) if stop < len(touch) else None)


@njit(cache=True, nogil=True)
def _legs_off(touch, i, legs, contact_n):
    """Every wheel of ``legs`` below ``contact_n`` at row i."""
    for j in range(touch.shape[1]):
        if legs[j] and not touch[i, j] < contact_n:
            return False
    return True


@njit(cache=True, nogil=True)
def _rear_takeoff(time_s, touch, front, after_s, before_s, has_before, min_flight_s, contact_n):
    """(start, stop) of `find_rear_takeoff`'s rear flight in one pass over the rows ((-1, -1): none): from
    the first row after ``after_s`` with the front wheels off, the first run of rows with the rear
    wheels off lasting min_flight_s, none starting after ``before_s``."""
    n = len(time_s)
    rear = ~front
    i = 0
    while i < n and not (time_s[i] > after_s and _legs_off(touch, i, front, contact_n)):
        i += 1
    while i < n:
        if not (time_s[i] > after_s and _legs_off(touch, i, rear, contact_n)):
            i += 1
            continue
        start = i
        while i < n and time_s[i] > after_s and _legs_off(touch, i, rear, contact_n):
            i += 1
        if has_before and time_s[start] > before_s:
            return -1, -1
        if time_s[i - 1] - time_s[start] >= min_flight_s:
            return start, i
    return -1, -1


def jump_window_end(time_s: np.ndarray, wheel_touch_n: np.ndarray, flight: FlightPhase) -> int:
    """End (exclusive index) of the jump's part of a run: through the landing, until every wheel has
    touched the ground since it and JUMP_END_AFTER_LANDING_S has passed (the old run's stop rule); the
    whole trace without a landing. What comes later (rolling on, rocking, bouncing) is not the jump:
    its wheel paths could cross again and its peaks are the suspension's, not the jump's."""
    n = len(time_s)
    if flight.landing_index is None:
        return n
    land = flight.landing_index
    hit = wheel_touch_n[land:] >= CONTACT_FORCE_N
    if not hit.any(axis=0).all():   # some wheel never touches again
        return n
    all_down = land + int(hit.argmax(axis=0).max())   # the last wheel's first touch
    linger = land + int(np.searchsorted(time_s[land:] - time_s[land], JUMP_END_AFTER_LANDING_S, side="right"))
    return min(max(all_down, linger) + 1, n)


def first_sustained(mask: np.ndarray, time_s: np.ndarray, after_s: float, hold_s: float = MIN_FLIGHT_S) -> int | None:
    """Index of the first True run of ``mask`` after ``after_s`` (s) lasting at least ``hold_s`` (s); None if none."""
    for start, stop in true_runs(mask & (time_s > after_s)):
        if time_s[stop - 1] - time_s[start] >= hold_s:
            return int(start)
    return None


def touchdown_index(wheel_touch_n: np.ndarray, airborne_index: int) -> int | None:
    """First sample at or after ``airborne_index`` at which a wheel that was in the air there touches
    down (normal force at least CONTACT_FORCE_N); None if none does."""
    in_air = wheel_touch_n[airborne_index] < CONTACT_FORCE_N
    if not in_air.any():
        return None
    down = np.flatnonzero(np.any(wheel_touch_n[airborne_index:, in_air] >= CONTACT_FORCE_N, axis=1))
    return int(airborne_index + down[0]) if down.size else None


def first_flight_index(time_s: np.ndarray, wheel_touch_n: np.ndarray, after_s: float = 0.0) -> int | None:
    """First sample after ``after_s`` (s) where the front or the rear wheel pair leaves the ground for at
    least MIN_FLIGHT_S (a takeoff, or rolling off a drop's edge)."""
    pairs = [first_sustained(np.all(wheel_touch_n[:, side] < CONTACT_FORCE_N, axis=1), time_s, after_s)
             for side in (FRONT, ~FRONT)]
    found = [k for k in pairs if k is not None]
    return min(found) if found else None
