"""Metrics: pure functions from a trace to the jump's measures (section 5.3) and failure reasons."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CONTACT_FORCE_N = 0.5        # a wheel or the body touches the ground above this normal force
CLEAR_OF_GROUND_M = 0.002    # wheel paths count only above this height (contact penetration is ~1 mm)
MIN_FLIGHT_S = 0.02          # a flight shorter than this is a bounce, not a takeoff


def _segment_intersections(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(k, 2) points where polylines p (n, 2) and q (m, 2) cross."""
    if len(p) < 2 or len(q) < 2:
        return np.empty((0, 2))
    a0, a1 = p[:-1, None, :], p[1:, None, :]
    b0, b1 = q[None, :-1, :], q[None, 1:, :]
    # bounding-box prefilter keeps the dense algebra small
    lo_a, hi_a = np.minimum(a0, a1), np.maximum(a0, a1)
    lo_b, hi_b = np.minimum(b0, b1), np.maximum(b0, b1)
    overlap = np.all((lo_a <= hi_b) & (lo_b <= hi_a), axis=-1)
    ia, ib = np.nonzero(overlap)
    if ia.size == 0:
        return np.empty((0, 2))
    pa, ra = p[ia], p[ia + 1] - p[ia]
    pb, rb = q[ib], q[ib + 1] - q[ib]
    cross = ra[:, 0] * rb[:, 1] - ra[:, 1] * rb[:, 0]
    ok = np.abs(cross) > 1e-15
    d = pb - pa
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (d[:, 0] * rb[:, 1] - d[:, 1] * rb[:, 0]) / cross
        u = (d[:, 0] * ra[:, 1] - d[:, 1] * ra[:, 0]) / cross
    hit = ok & (s >= 0) & (s <= 1) & (u >= 0) & (u <= 1)
    return pa[hit] + s[hit, None] * ra[hit]


def obstacle_height_m(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> float:
    """Height of the obstacle a jump clears, from one side's wheel lowest-point paths (side view).

    The front and rear paths, each restricted to where the wheel is clear of the ground, are intersected;
    the highest intersection is the tallest step edge both wheels pass over. No intersection (no flight,
    or the rear wheel never rises to the front wheel's path) gives 0.
    """
    return path_crossing(front_x, front_h, rear_x, rear_h)[1]


def path_crossing(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> tuple[float | None, float]:
    """(x, height) of the highest crossing of the two wheel paths above the ground; (None, 0) if none."""
    front = np.column_stack([front_x, front_h])[front_h > CLEAR_OF_GROUND_M]
    rear = np.column_stack([rear_x, rear_h])[rear_h > CLEAR_OF_GROUND_M]
    points = _segment_intersections(front, rear)
    if not len(points):
        return None, 0.0
    best = int(np.argmax(points[:, 1]))
    return float(points[best, 0]), float(points[best, 1])


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the True runs of a boolean array."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2], edges[1::2]))


@dataclass(frozen=True)
class FlightPhase:
    takeoff_index: int | None
    landing_index: int | None


def find_flight(time_s: np.ndarray, wheel_touch_n: np.ndarray, after_s: float = 0.0) -> FlightPhase:
    """First interval (after ``after_s``) with no wheel on the ground lasting at least MIN_FLIGHT_S."""
    airborne = np.all(wheel_touch_n < CONTACT_FORCE_N, axis=1) & (time_s > after_s)
    for start, stop in _runs(airborne):
        if time_s[stop - 1] - time_s[start] >= MIN_FLIGHT_S:
            landing = stop if stop < len(time_s) else None
            return FlightPhase(int(start), None if landing is None else int(landing))
    return FlightPhase(None, None)


def find_rear_takeoff(time_s: np.ndarray, wheel_touch_n: np.ndarray, front: np.ndarray,
                      after_s: float = 0.0) -> FlightPhase:
    """Takeoff of a running jump: the rear wheels leave the ground (for at least MIN_FLIGHT_S) after the
    front wheels have already left it once since ``after_s``. Landing: the rear wheels' next touch.

    The front wheels may be down again by then (a bound): stepping onto an obstacle needs each wheel
    path to pass over its edge, not all four wheels in the air at once.
    """
    late = time_s > after_s
    front_air = np.all(wheel_touch_n[:, front] < CONTACT_FORCE_N, axis=1) & late
    if not front_air.any():
        return FlightPhase(None, None)
    first_front = int(np.argmax(front_air))
    rear_air = np.all(wheel_touch_n[:, ~front] < CONTACT_FORCE_N, axis=1) & late
    rear_air[:first_front] = False
    for start, stop in _runs(rear_air):
        if time_s[stop - 1] - time_s[start] >= MIN_FLIGHT_S:
            return FlightPhase(int(start), int(stop) if stop < len(time_s) else None)
    return FlightPhase(None, None)


def cg_velocity(time_s: np.ndarray, cg_m: np.ndarray, index: int) -> np.ndarray:
    """CG velocity (3,) at a sample, by central difference of the logged CG position."""
    lo, hi = max(index - 1, 0), min(index + 1, len(time_s) - 1)
    return (cg_m[hi] - cg_m[lo]) / (time_s[hi] - time_s[lo])


def takeoff_velocity_and_angle(v: np.ndarray) -> tuple[float, float]:
    """Speed in the sagittal plane and its direction atan2(vz, vx) (negative: descending)."""
    return float(math.hypot(v[0], v[2])), float(math.atan2(v[2], v[0]))
