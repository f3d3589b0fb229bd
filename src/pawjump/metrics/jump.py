"""The thesis jump metrics (section 5.3): pure functions from a trace to the jump's height, step
clearance, takeoff, tip-back and failure reason. The flights they measure are found by
`pawjump.metrics.flight`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from pawjump.metrics.flight import FlightPhase, find_rear_takeoff, jump_window_end, true_runs, wheels_off_ground
from pawjump.parameters import ACCELERATION_TIME_S
from pawjump.plant.jit import njit
from pawjump.plant.legs import FRONT
from pawjump.plant.stoprule import CONTACT_FORCE_N
from pawjump.plant.trace import C_W_POS, Trace
from pawjump.robot.spec import RobotSpec

if TYPE_CHECKING:   # only a type: the metrics need no MuJoCo
    from pawjump.plant.model import Obstacle

CLEAR_OF_GROUND_M = 0.002    # wheel paths count only above this height (contact penetration is ~1 mm)
CHATTER_GAP_M = 0.001        # a tyre whose lowest point is this close to the ground should be touching it


@njit(cache=True, nogil=True)
def _airborne_segments(h, clear):
    """Indices i of the segments (i, i+1) of a path whose two ends are both above ``clear``."""
    out = np.empty(max(len(h) - 1, 0), dtype=np.int64)
    n = 0
    for i in range(len(h) - 1):
        if h[i] > clear and h[i + 1] > clear:
            out[n] = i
            n += 1
    return out[:n]


@njit(cache=True, nogil=True)
def _crossings(px, ph, qx, qh, clear, first_only=False):
    """Points (k, 2) where the polylines (px, ph) and (qx, qh) cross, using only segments whose two ends
    are both above ``clear`` (so a path is never bridged across a touchdown). Bounding boxes first.
    Points come in the order of (segment of p, segment of q). Each row is (x, height, i, t): the point
    lies on p's segment (i, i + 1), a fraction t along it.

    The q segments are sorted by their left end once; a p segment is tested only against those whose
    left end lies within the longest q segment's width of its own x range (every other one fails the
    bounding-box test), in q's order, so the points and their order are those of testing every pair:
    O(n log n) for the paths of a jump instead of O(n m). ``first_only``: stop at the first point (the
    question is whether the paths cross at all)."""
    out = []
    q_air = _airborne_segments(qh, clear)
    # bounding boxes of the airborne q segments, computed once
    qx0 = np.empty(len(q_air))
    qx1 = np.empty(len(q_air))
    qy0 = np.empty(len(q_air))
    qy1 = np.empty(len(q_air))
    width = 0.0
    for n in range(len(q_air)):
        j = q_air[n]
        qx0[n], qx1[n] = min(qx[j], qx[j + 1]), max(qx[j], qx[j + 1])
        qy0[n], qy1[n] = min(qh[j], qh[j + 1]), max(qh[j], qh[j + 1])
        if qx1[n] - qx0[n] > width:
            width = qx1[n] - qx0[n]
    by_left = np.argsort(qx0, kind="mergesort")
    left_sorted = qx0[by_left]
    margin = width + 1e-9 * (1.0 + width)   # widened past rounding: a window too wide costs only a test
    for i in _airborne_segments(ph, clear):
        ax0, ax1 = min(px[i], px[i + 1]), max(px[i], px[i + 1])
        ay0, ay1 = min(ph[i], ph[i + 1]), max(ph[i], ph[i + 1])
        rx, ry = px[i + 1] - px[i], ph[i + 1] - ph[i]
        lo = np.searchsorted(left_sorted, ax0 - margin, side="left")
        hi = np.searchsorted(left_sorted, ax1, side="right")
        for n in np.sort(by_left[lo:hi]):
            if qx1[n] < ax0 or qx0[n] > ax1 or qy1[n] < ay0 or qy0[n] > ay1:
                continue
            j = q_air[n]
            sx, sy = qx[j + 1] - qx[j], qh[j + 1] - qh[j]
            cross = rx * sy - ry * sx
            if abs(cross) <= 1e-15:
                continue
            dx, dy = qx[j] - px[i], qh[j] - ph[i]
            t = (dx * sy - dy * sx) / cross
            u = (dx * ry - dy * rx) / cross
            if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
                out.append((px[i] + t * rx, ph[i] + t * ry, float(i), t))
                if first_only:
                    break
        if first_only and len(out):
            break
    result = np.empty((len(out), 4))
    for k in range(len(out)):
        result[k, 0], result[k, 1], result[k, 2], result[k, 3] = out[k]
    return result


def obstacle_height_m(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> float:
    """Height of the obstacle a jump clears, from one side's wheel lowest-point paths (side view).

    The front and rear paths, each where the wheel is clear of the ground, are intersected; the highest
    intersection is the tallest step edge both wheels pass over. No intersection (no flight, or the rear
    wheel never rises to the front wheel's path) gives 0.
    """
    return path_crossing(front_x, front_h, rear_x, rear_h)[1]


def path_crossing(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> tuple[float | None, float]:
    """(x, height) of the highest crossing of the two wheel paths above the ground; (None, 0) if none."""
    best = _highest_crossing(front_x, front_h, rear_x, rear_h)
    if best is None:
        return None, 0.0
    return float(best[0]), float(best[1])


def _highest_crossing(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> np.ndarray | None:
    """The row (x, height, i, t) of `_crossings` of the highest crossing of the two paths; None if none."""
    f = [np.ascontiguousarray(a, dtype=np.float64) for a in (front_x, front_h, rear_x, rear_h)]
    points = _crossings(*f, CLEAR_OF_GROUND_M)
    if not len(points):
        return None
    return points[int(np.argmax(points[:, 1]))]


def obstacle_height_hub_m(front_x: np.ndarray, front_low_m: np.ndarray, rear_x: np.ndarray, rear_low_m: np.ndarray,
                          wheel_radius_m: float) -> float:
    """`obstacle_height_m` in the hub convention: the highest crossing of the two hub (wheel-centre) paths,
    measured from the ground, from one side's tyre paths ``*_low_m`` (lowest points above the ground).

    A hub path is its tyre path raised by ``wheel_radius_m``: the two hub paths cross where the tyre paths
    cross (the same segments, the same fraction along them), under the same airborne rule (each tyre more
    than CLEAR_OF_GROUND_M above the ground). The height is read on the front hub path there, so it is the
    tyre crossing plus the radius (to rounding), and 0 where the tyre paths do not cross.
    """
    best = _highest_crossing(front_x, front_low_m, rear_x, rear_low_m)
    return 0.0 if best is None else _hub_height_at(best, front_low_m, wheel_radius_m)


def _hub_height_at(crossing: np.ndarray, front_low_m: np.ndarray, wheel_radius_m: float) -> float:
    """The front hub path's height (m) at a tyre-path ``crossing`` row (x, height, i, t) of `_crossings`."""
    i, t = int(crossing[2]), float(crossing[3])
    hub_m = np.asarray(front_low_m[i:i + 2], dtype=np.float64) + wheel_radius_m
    return float(hub_m[0] + t * (hub_m[1] - hub_m[0]))


def _first_arrival(x: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The path's height when it first reaches each x: the samples where x sets a new running maximum."""
    new_max = np.concatenate([[True], x[1:] > np.maximum.accumulate(x)[:-1]])
    return x[new_max], h[new_max]


def step_clearance_m(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> float:
    """Tallest step (near edge anywhere ahead) that both wheels pass over: max over x of the lower of the
    two wheels' heights when each first reaches x.

    Where the paths cross this equals the crossing height; unlike the crossing it varies continuously
    with the paths (a near-tangent touch cannot add or remove a crossing), and it is non-zero when the
    rear path stays below the front one (the rear apex is then the edge height).
    """
    return _clear_of_ground(_lower_path_peak_m(front_x, front_h, rear_x, rear_h))


def _clear_of_ground(peak_m: float) -> float:
    """The step clearance's ground rule: ``peak_m`` where the lower wheel clears CLEAR_OF_GROUND_M, else 0."""
    return peak_m if peak_m > CLEAR_OF_GROUND_M else 0.0


def step_clearance_hub_m(front_x: np.ndarray, front_low_m: np.ndarray, rear_x: np.ndarray, rear_low_m: np.ndarray,
                         wheel_radius_m: float) -> float:
    """`step_clearance_m` in the hub convention: the same max over x of the lower wheel's height on the hub
    (wheel-centre) paths, the tyre paths ``*_low_m`` raised by ``wheel_radius_m``, measured from the ground;
    0 where the tyre clearance is 0 (the same ground rule: the lower tyre must clear CLEAR_OF_GROUND_M)."""
    if step_clearance_m(front_x, front_low_m, rear_x, rear_low_m) == 0.0:
        return 0.0
    return _hub_lower_path_peak_m(front_x, front_low_m, rear_x, rear_low_m, wheel_radius_m)


def _hub_lower_path_peak_m(front_x: np.ndarray, front_low_m: np.ndarray, rear_x: np.ndarray, rear_low_m: np.ndarray,
                           wheel_radius_m: float) -> float:
    """`_lower_path_peak_m` of the hub paths: the tyre paths raised by ``wheel_radius_m``."""
    front_hub_m = np.asarray(front_low_m, dtype=np.float64) + wheel_radius_m
    rear_hub_m = np.asarray(rear_low_m, dtype=np.float64) + wheel_radius_m
    return _lower_path_peak_m(front_x, front_hub_m, rear_x, rear_hub_m)


def _lower_path_peak_m(front_x: np.ndarray, front_h: np.ndarray, rear_x: np.ndarray, rear_h: np.ndarray) -> float:
    """Max over x of the lower of the two paths' heights when each first reaches x (0 without a common x
    range): `step_clearance_m` before its ground rule."""
    fx, fh = _first_arrival(front_x, front_h)
    rx, rh = _first_arrival(rear_x, rear_h)
    lo, hi = max(fx[0], rx[0]), min(fx[-1], rx[-1])
    if hi <= lo:
        return 0.0
    # the grid is the union of both paths' samples in [lo, hi]: each path at its own samples is its
    # sample (np.interp returns fp there exactly), and the max needs neither order nor uniqueness
    f_in, r_in = (fx >= lo) & (fx <= hi), (rx >= lo) & (rx <= hi)
    lower = np.concatenate([np.minimum(fh[f_in], np.interp(fx[f_in], rx, rh)),
                            np.minimum(np.interp(rx[r_in], fx, fh), rh[r_in])])
    return float(lower.max()) if lower.size else 0.0


def simple_model_state(trace: Trace, i: int, robot: RobotSpec) -> dict[str, float]:
    """Rear-leg state at sample ``i`` in the simple model's coordinates (theta = pi/2 + hip angle, gamma =
    nose-up pitch, d = leg length; rad, rad/s, m, m/s)."""
    t = trace.time_s
    rear_hip = trace["hip_angle_rad"][:, ~FRONT].mean(axis=1)
    rear_len = robot.leg_length_m - trace["leg_compression_m"][:, ~FRONT].mean(axis=1)
    pitch = trace["body_pitch_rad"]

    def rate(x: np.ndarray) -> float:
        return float(np.gradient(x, t)[i])

    return {"theta0": float(math.pi / 2 + rear_hip[i]), "thetadot0": rate(rear_hip), "gamma0": float(pitch[i]),
            "gammadot0": rate(pitch), "d0": float(rear_len[i]), "d0dot": rate(rear_len)}


def cg_velocity(time_s: np.ndarray, cg_m: np.ndarray, index: int) -> np.ndarray:
    """CG velocity (3,) at a sample, by central difference of the logged CG position."""
    lo, hi = max(index - 1, 0), min(index + 1, len(time_s) - 1)
    return (cg_m[hi] - cg_m[lo]) / (time_s[hi] - time_s[lo])


def takeoff_velocity_and_angle(v: np.ndarray) -> tuple[float, float]:
    """Speed in the sagittal plane and its direction atan2(vz, vx) (negative: descending)."""
    return float(math.hypot(v[0], v[2])), float(math.atan2(v[2], v[0]))


# ---------------------------------------------------------------------------------------------------
# Metrics of a running jump from its trace

def failure_reason(trace: Trace, flight: FlightPhase, diverged: str | None,
                   allowed_body_contact: np.ndarray | None = None) -> str | None:
    """Why the run failed, or None. ``allowed_body_contact`` (n,) marks the samples where a body contact is
    allowed (`body_contact_allowed`); None: every body contact before the landing is a strike."""
    if diverged:
        return diverged
    pitch, up = trace["body_pitch_rad"], trace["body_up_z"]
    flipped = np.flatnonzero((np.abs(pitch) > math.pi / 2) | (up < 0.0))
    if flipped.size:
        return f"flipped: body pitched past 90 deg at t={trace.time_s[flipped[0]]:.3f} s"
    end = flight.landing_index if flight.landing_index is not None else len(trace.time_s)
    touching = trace["body_normal_force_n"] > CONTACT_FORCE_N
    if allowed_body_contact is not None:
        touching &= ~allowed_body_contact
    strike = np.flatnonzero(touching[:end])
    if strike.size:
        return f"body struck the ground at t={trace.time_s[strike[0]]:.3f} s"
    return None


TIPBACK_WINDOW_S = (0.05, ACCELERATION_TIME_S)   # after the start-up settling, before the front thrust (tau)
TIPBACK_MIN_LIFT_S = 0.05   # contact chatter lifts the front wheels for a few ms; a tip-back holds them up


def tip_back_metrics(time_s: np.ndarray, wheel_touch_n: np.ndarray, front_clearance_m: np.ndarray) -> dict[str, Any]:
    """Tip-back (thesis section 6.3): the front wheels leave the ground during the acceleration phase,
    before the front legs thrust, so the thrust kicks the air.

    ``tipped_back`` is True when both front wheels are off the ground (normal force below
    CONTACT_FORCE_N) without a break for at least TIPBACK_MIN_LIFT_S inside TIPBACK_WINDOW_S. Shorter
    lifts are the tyres chattering on a lightly loaded front axle (PAW's own jumps show 2-6 ms ones).
    ``front_clearance_m`` (n, 2): the front wheels' lowest points above their start height.
    ``front_wheels_lift_before_thrust`` is the same flag under its earlier name.
    """
    t0, t1 = TIPBACK_WINDOW_S
    window = (time_s > t0) & (time_s <= t1)
    lifted = wheels_off_ground(wheel_touch_n, FRONT) & window
    runs = [(int(a), int(b)) for a, b in true_runs(lifted)]
    durations = [float(time_s[b - 1] - time_s[a]) for a, b in runs]
    longest = max(durations, default=0.0)
    start = next((time_s[a] for (a, _), dur in zip(runs, durations) if dur >= TIPBACK_MIN_LIFT_S), None)
    clearance = float(np.min(front_clearance_m, axis=1)[window].max()) if window.any() else 0.0
    tipped = start is not None
    return {"tipped_back": tipped, "tip_back_time_s": None if start is None else float(start),
            "front_lift_longest_s": longest, "front_clearance_max_m": max(clearance, 0.0),
            "front_wheels_lift_before_thrust": tipped}


def rear_contact_chatter_fraction(time_s: np.ndarray, wheel_touch_n: np.ndarray, wheel_low_m: np.ndarray,
                                  start_s: float, takeoff_index: int | None) -> float | None:
    """Fraction of the steps from ``start_s`` (t_w: the rear wheels start braking) to the rear takeoff in
    which a rear tyre whose lowest point is within CHATTER_GAP_M of the ground reads zero normal force
    (below CONTACT_FORCE_N): a tyre that should be pressed on the floor but is not (numerical chatter).

    ``wheel_low_m`` (n, 4): each wheel's lowest point above the floor (centre z minus radius). Without a
    takeoff (``takeoff_index`` None) the braked tyres roll or skid on to the end of the arrays given (the
    jump's window), and the window runs there. None when no step is in the window.
    """
    window = np.zeros(len(time_s), dtype=bool)
    window[:len(time_s) if takeoff_index is None else takeoff_index] = True
    window &= time_s >= start_s
    if not window.any():
        return None
    rear = ~FRONT
    near = wheel_low_m[:, rear] <= CHATTER_GAP_M
    unloaded = wheel_touch_n[:, rear] < CONTACT_FORCE_N
    chatter = np.any(near & unloaded, axis=1) & window
    return float(chatter.sum() / window.sum())


SIDES = ((0, 2), (1, 3))   # (front, rear) wheel columns of the left and the right side, LEGS order


def _side_heights_m(front_x: np.ndarray, front_low_m: np.ndarray, rear_x: np.ndarray, rear_low_m: np.ndarray,
                    wheel_radius_m: float) -> tuple[float, float, float, float]:
    """One side's (obstacle_height_m, obstacle_height_hub_m, step_clearance_m, step_clearance_hub_m), each
    search done once: the hub crossing is read at the tyre crossing, and the hub clearance is 0 where the
    tyre clearance is (the same values as the four functions, without repeating the tyre searches)."""
    best = _highest_crossing(front_x, front_low_m, rear_x, rear_low_m)
    height, height_hub = (0.0, 0.0) if best is None else (float(best[1]), _hub_height_at(best, front_low_m, wheel_radius_m))
    clearance = _clear_of_ground(_lower_path_peak_m(front_x, front_low_m, rear_x, rear_low_m))
    clearance_hub = (0.0 if clearance == 0.0 else
                     _hub_lower_path_peak_m(front_x, front_low_m, rear_x, rear_low_m, wheel_radius_m))
    return height, height_hub, clearance, clearance_hub


def side_heights_m(wheel_x: np.ndarray, tyre_low_m: np.ndarray, wheel_radius_m: float) -> tuple[float, float, float, float]:
    """(jump_height_m, jump_height_hub_m, step_clearance_m, step_clearance_hub_m) of a jump: each the lower
    side's (`obstacle_height_m`, `obstacle_height_hub_m`, `step_clearance_m`, `step_clearance_hub_m`), from
    the wheels' x and tyre lowest points above the ground, (n, 4) in LEGS order."""
    x, low = wheel_x, tyre_low_m
    sides = [_side_heights_m(x[:, f], low[:, f], x[:, b], low[:, b], wheel_radius_m) for f, b in SIDES]
    return tuple(float(min(values)) for values in zip(*sides))


def jump_metrics(trace: Trace, robot: RobotSpec, energy_j: float, diverged: str | None,
                 brake_start_s: float | None = None, takeoff_by_s: float | None = None, *,
                 allowed_body_contact: np.ndarray | None = None) -> tuple[float, str | None, dict]:
    """All metrics of a running jump from its trace; returns (height, failure reason, metrics).

    ``brake_start_s``: when the rear wheels switch to omega3 (t_w, plus any rolling time); it starts the
    window of ``rear_contact_chatter_fraction`` (None: not measured). ``takeoff_by_s``: the latest start
    of the takeoff (t_r2 plus any rolling time plus TAKEOFF_WINDOW_S; None: any time).
    ``allowed_body_contact``: as `failure_reason`.

    The height (``jump_height_m``) and ``step_clearance_m`` are the tyre convention (the wheels' lowest
    points); ``jump_height_hub_m`` and ``step_clearance_hub_m`` the hub convention (the wheel centres),
    both from the same ground and 0 together (`pawjump.metrics.conventions`).
    """
    t = trace.time_s
    touch = trace["wheel_normal_force_n"]
    flight = find_rear_takeoff(t, touch, FRONT, after_s=ACCELERATION_TIME_S, before_s=takeoff_by_s)
    reason = failure_reason(trace, flight, diverged, allowed_body_contact)
    rear = ~FRONT
    r = robot.wheel_radius_m
    end = jump_window_end(t, touch, flight)
    whole, trace = trace, Trace(trace.data[:end])   # paths and peaks: the jump's part of the run
    wx, wz = trace.data[:, C_W_POS::3][:, :4], trace.data[:, C_W_POS + 2::3][:, :4]
    low = wz - r
    chatter = (None if brake_start_s is None else
               rear_contact_chatter_fraction(t[:end], touch[:end], low, brake_start_s, flight.takeoff_index))
    low = low - low[0]
    height, height_hub, clearance, clearance_hub = 0.0, 0.0, 0.0, 0.0
    if reason is None and flight.takeoff_index is not None:
        height, height_hub, clearance, clearance_hub = side_heights_m(wx, low, r)
    metrics: dict[str, Any] = {
        "jump_height_m": height,
        "jump_height_hub_m": height_hub,
        "step_clearance_m": float(clearance),
        "step_clearance_hub_m": clearance_hub,
        "takeoff_time_s": None, "takeoff_velocity_m_s": None, "takeoff_angle_rad": None,
        "landing_time_s": None, "flight_time_s": None,
        "max_rear_leg_compression_m": float(trace["leg_compression_m"][:, rear].max()),
        "max_front_leg_compression_m": float(trace["leg_compression_m"][:, FRONT].max()),
        "max_rear_wheel_speed_rad_s": float(trace["wheel_speed_rad_s"][:, rear].max()),
        "min_rear_wheel_speed_rad_s": float(trace["wheel_speed_rad_s"][:, rear].min()),   # signed: braking spins them back
        "peak_hip_torque_nm": float(np.abs(trace["hip_torque_nm"]).max()),
        "peak_hip_current_a": float(np.abs(trace["hip_current_a"]).max()),
        "peak_wheel_current_a": float(np.abs(trace["wheel_current_a"]).max()),
        "min_battery_voltage_v": float(trace["battery_voltage_v"].min()),
        "energy_drawn_j": energy_j,
        "max_body_pitch_rad": float(trace["body_pitch_rad"].max()),
        "min_body_pitch_rad": float(trace["body_pitch_rad"].min()),
        "rear_contact_chatter_fraction": chatter,
        **tip_back_metrics(t[:end], touch[:end], low[:, FRONT]),
        "jump_end_time_s": float(t[end - 1]),
        "simulated_time_s": float(whole.time_s[-1]),
        "failed": reason is not None,
        "failure_reason": reason,
    }
    if flight.takeoff_index is not None:
        i = flight.takeoff_index
        v = cg_velocity(t[:end], np.column_stack([trace["cg_x_m"], trace["cg_y_m"], trace["cg_z_m"]]), i)
        speed, angle = takeoff_velocity_and_angle(v)
        metrics.update(takeoff_time_s=float(t[i]), takeoff_velocity_m_s=speed, takeoff_angle_rad=angle)
        if flight.landing_index is not None:
            metrics.update(landing_time_s=float(t[flight.landing_index]),
                           flight_time_s=float(t[flight.landing_index] - t[i]))
    if reason is None and flight.takeoff_index is None:
        metrics["note"] = "no takeoff: the rear wheels never left the ground after the front wheels did"
    metrics["zero_height_reason"] = zero_height_reason(height, reason, flight.takeoff_index, wx, low)
    return height, reason, metrics


def zero_height_reason(height: float, reason: str | None, takeoff_index: int | None, wheel_x: np.ndarray,
                       low: np.ndarray) -> str | None:
    """Why a jump scores ``jump_height_m`` 0 (None when it does not): it failed (``reason``), it never took
    off, or it took off but a side's front and rear wheel paths (``wheel_x``, ``low``: (n, 4) in LEGS
    order, heights above the ground) make no crossing that counts: they cross only within
    CLEAR_OF_GROUND_M of the ground, or not at all."""
    if height > 0.0:
        return None
    if reason is not None:
        return f"failed: {reason}"
    if takeoff_index is None:
        return "no takeoff: the rear wheels never left the ground after the front wheels did"
    words = []
    for side, (f, b) in zip(("left", "right"), SIDES):
        paths = [np.ascontiguousarray(a, dtype=np.float64) for a in (wheel_x[:, f], low[:, f], wheel_x[:, b], low[:, b])]
        if len(_crossings(*paths, CLEAR_OF_GROUND_M, True)):
            continue
        if len(_crossings(*paths, -np.inf, True)):
            words.append(f"the {side} front and rear wheel paths cross only within {CLEAR_OF_GROUND_M * 1e3:g} mm "
                         "of the ground (in contact, not in flight)")
        else:
            words.append(f"the {side} rear wheel path never meets the front wheel path above the ground")
    return ("took off, but " + "; ".join(words)) if words else "took off, but no crossing above the ground"


def crossing_and_obstacle_metrics(trace: Trace, robot: RobotSpec, obstacle: Obstacle | None,
                                  failed: bool, jump_end_s: float | None = None) -> dict[str, Any]:
    """Where the wheel paths cross (the edge of the tallest step the jump clears; paths up to
    ``jump_end_s``, the ``jump_end_time_s`` metric, None: the whole trace) and, with an obstacle in the
    scene, whether the robot ended up on top of it (all four wheels past its edge, on its top, at the
    end of the run)."""
    data = trace.data
    end = len(data) if jump_end_s is None else int(np.searchsorted(trace.time_s, jump_end_s, side="right"))
    r = robot.wheel_radius_m
    start_low = data[0, C_W_POS + 2::3][:4] - r
    # the two wheels' paths up to the jump's end only (each sample's arithmetic as on the whole trace)
    x, _ = path_crossing(data[:end, C_W_POS], (data[:end, C_W_POS + 2] - r) - start_low[0],
                         data[:end, C_W_POS + 6], (data[:end, C_W_POS + 8] - r) - start_low[2])
    out: dict[str, Any] = {"crossing_x_m": x}
    if obstacle is not None:
        wx_end, low_end = data[-1, C_W_POS::3][:4], (data[-1, C_W_POS + 2::3][:4] - r) - start_low
        on_top = (wx_end > obstacle.distance_m) & (low_end > obstacle.height_m - 0.01)
        out.update(obstacle_height_m=obstacle.height_m, obstacle_distance_m=obstacle.distance_m,
                   obstacle_cleared=bool(on_top.all() and not failed))
    return out


def finite_metrics(metrics: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """``metrics`` with every non-finite float (NaN, inf) replaced by None, and the names replaced.

    No NaN leaves the simulation: a result, its JSON and the store see None ("not measured") instead.
    """
    bad = [k for k, v in metrics.items() if isinstance(v, float) and not math.isfinite(v)]
    return {k: (None if k in bad else v) for k, v in metrics.items()}, bad
