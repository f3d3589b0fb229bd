"""Every rule of the jump metrics on constructed traces with a known answer (no simulation).

A trace is built column by column through ``pawjump.plant.trace``'s layout: each wheel rolls forward at 1 m/s
and flies a parabolic arc (in time, hence also in x) of chosen start, end and apex; a wheel touches the
ground (50 N) exactly while its arc is at zero. Two equal parabolas of width w in x whose starts are d
apart cross at the height H (1 - (d / w)^2), halfway between their apices: that is the known answer.
"""

import math

import numpy as np
import pytest

from pawjump.metrics.flight import CONTACT_FORCE_N, MIN_FLIGHT_S, find_rear_takeoff
from pawjump.metrics.jump import CLEAR_OF_GROUND_M, jump_metrics, obstacle_height_m, path_crossing, step_clearance_m
from pawjump.plant.legs import FRONT
from pawjump.parameters import ACCELERATION_TIME_S
from pawjump.robot.spec import default_robot
from pawjump.plant.trace import COL, LOG_COLUMNS, Trace

ROBOT = default_robot()
DT = 1e-3
N = 1500
T = np.arange(N) * DT
SPEED = 1.0                      # m/s, every wheel and the CG
START_X = (0.16, 0.16, -0.16, -0.16)   # fl, fr, rl, rr wheel x at t = 0
G = 9.81


def arc(t0, t1, apex):
    """Height above the ground of a wheel flying a parabola in time from t0 to t1 with the given apex."""
    half, mid = (t1 - t0) / 2, (t1 + t0) / 2
    return np.clip(apex * (1 - ((T - mid) / half) ** 2), 0.0, None)


def crossing_height(apex, width, shift):
    """Known answer: crossing of two equal parabolas (apex, width) whose starts are ``shift`` apart."""
    return apex * (1 - (shift / width) ** 2)


def make_trace(arcs, *, cg_vz_at_0p8=1.5, pitch=None, up=None, body_force=None, touch=None):
    """A trace whose wheel lowest points fly ``arcs`` (4 arrays, heights above ground, order fl fr rl rr)."""
    data = np.zeros((N, len(LOG_COLUMNS)))
    data[:, COL["time_s"]] = T
    data[:, COL["body_up_z"]] = 1.0
    for j, (leg, h) in enumerate(zip(("fl", "fr", "rl", "rr"), arcs)):
        data[:, COL[f"wheel_x_m_{leg}"]] = START_X[j] + SPEED * T
        data[:, COL[f"wheel_z_m_{leg}"]] = ROBOT.wheel_radius_m + h
        data[:, COL[f"wheel_normal_force_n_{leg}"]] = np.where(h > 1e-12, 0.0, 50.0)
    if touch is not None:
        for j, leg in enumerate(("fl", "fr", "rl", "rr")):
            data[:, COL[f"wheel_normal_force_n_{leg}"]] = touch[:, j]
    data[:, COL["cg_x_m"]] = SPEED * T
    data[:, COL["cg_z_m"]] = 0.2 + cg_vz_at_0p8 * (T - 0.8) - 0.5 * G * (T - 0.8) ** 2   # ballistic: exact central difference
    if pitch is not None:
        data[:, COL["body_pitch_rad"]] = pitch
    if up is not None:
        data[:, COL["body_up_z"]] = up
    if body_force is not None:
        data[:, COL["body_normal_force_n"]] = body_force
    return Trace(data)


# The reference jump: fronts fly 0.6-1.0 s, rears 0.8-1.2 s, all apices 0.2 m. In x each arc is 0.4 m
# wide; front starts at 0.16 + 0.6 = 0.76 m, rear at -0.16 + 0.8 = 0.64 m: shift 0.12 m.
FRONT_ARC, REAR_ARC = (0.6, 1.0), (0.8, 1.2)
WIDTH, SHIFT = 0.4, 0.12


def reference_arcs(left_apex=0.2, right_apex=0.2):
    return [arc(*FRONT_ARC, left_apex), arc(*FRONT_ARC, right_apex), arc(*REAR_ARC, left_apex), arc(*REAR_ARC, right_apex)]


def metrics_of(trace, energy_j=12.5, diverged=None):
    return jump_metrics(trace, ROBOT, energy_j, diverged)


def test_reference_jump_height_is_the_crossing_of_the_wheel_paths():
    height, reason, m = metrics_of(make_trace(reference_arcs()))
    expected = crossing_height(0.2, WIDTH, SHIFT)                    # 0.182 m
    assert reason is None and not m["failed"]
    assert height == pytest.approx(expected, abs=2e-4)
    assert m["jump_height_m"] == height
    assert m["step_clearance_m"] == pytest.approx(expected, abs=2e-4)  # equals the crossing where they cross
    assert m["energy_drawn_j"] == 12.5                                 # passed through unchanged


def test_takeoff_time_landing_and_cg_velocity_at_takeoff():
    _, _, m = metrics_of(make_trace(reference_arcs()))
    assert m["takeoff_time_s"] == pytest.approx(REAR_ARC[0] + DT, abs=1e-9)   # first sample with the rear wheels up
    assert m["landing_time_s"] == pytest.approx(REAR_ARC[1], abs=1e-9)        # rear wheels back on the ground
    assert m["flight_time_s"] == pytest.approx(REAR_ARC[1] - REAR_ARC[0] - DT, abs=1e-9)
    t0 = m["takeoff_time_s"]
    vz = 1.5 - G * (t0 - 0.8)                       # the ballistic CG's vertical speed at the takeoff sample
    assert m["takeoff_velocity_m_s"] == pytest.approx(math.hypot(SPEED, vz), rel=1e-9)
    assert m["takeoff_angle_rad"] == pytest.approx(math.atan2(vz, SPEED), rel=1e-9)


def test_height_is_the_lower_of_the_left_and_right_crossings():
    for left, right in ((0.15, 0.2), (0.2, 0.15)):
        height, _, m = metrics_of(make_trace(reference_arcs(left, right)))
        assert height == pytest.approx(crossing_height(min(left, right), WIDTH, SHIFT), abs=2e-4)
        assert m["step_clearance_m"] == pytest.approx(crossing_height(min(left, right), WIDTH, SHIFT), abs=2e-4)


@pytest.mark.parametrize("pitch_rad, up_z", [(1.7, 0.5), (-1.7, 0.5), (0.3, -0.2)])
def test_a_flip_fails_the_jump_with_zero_height(pitch_rad, up_z):
    pitch, up = np.zeros(N), np.ones(N)
    pitch[1300:] = pitch_rad                    # after landing: a flip fails the jump wherever it happens
    up[1300:] = up_z
    height, reason, m = metrics_of(make_trace(reference_arcs(), pitch=pitch, up=up))
    assert height == 0.0 and m["step_clearance_m"] == 0.0 and m["failed"]
    assert reason.startswith("flipped") and "t=1.300" in reason


def test_pitch_just_under_ninety_degrees_is_not_a_flip():
    pitch = np.full(N, math.pi / 2 - 1e-6)
    height, reason, _ = metrics_of(make_trace(reference_arcs(), pitch=pitch))
    assert reason is None and height > 0.1


def test_body_strike_before_landing_fails_after_landing_does_not():
    force = np.zeros(N)
    force[1000] = CONTACT_FORCE_N + 0.1          # body touches mid-flight
    height, reason, m = metrics_of(make_trace(reference_arcs(), body_force=force))
    assert height == 0.0 and m["failed"] and reason == "body struck the ground at t=1.000 s"
    force = np.zeros(N)
    force[1200:] = 30.0                          # from the rear landing on: a hard landing, not a failure
    height, reason, _ = metrics_of(make_trace(reference_arcs(), body_force=force))
    assert reason is None and height > 0.1
    force = np.full(N, CONTACT_FORCE_N)          # at the threshold: not a touch
    assert metrics_of(make_trace(reference_arcs(), body_force=force))[1] is None


def test_divergence_is_the_failure_reason():
    height, reason, m = metrics_of(make_trace(reference_arcs()), diverged="simulation diverged at t=0.9 s")
    assert height == 0.0 and reason == "simulation diverged at t=0.9 s" and m["failed"]


def test_crossings_count_only_above_the_two_millimetre_clearance():
    # low arcs: apex 20 mm, rear shifted so the paths cross at 5 mm (between 2 mm and 10 mm) ...
    apex, width = 0.02, 0.4
    shift = width * math.sqrt(1 - 0.005 / apex)          # crossing at 5 mm
    rear = (FRONT_ARC[0] + 0.32 - shift, FRONT_ARC[1] + 0.32 - shift)
    arcs = [arc(*FRONT_ARC, apex), arc(*FRONT_ARC, apex), arc(*rear, apex), arc(*rear, apex)]
    height, reason, m = metrics_of(make_trace(arcs))
    assert reason is None
    assert height == pytest.approx(0.005, abs=1e-4)
    assert m["step_clearance_m"] == pytest.approx(0.005, abs=1e-4)
    # ... and at 1.5 mm: below the clearance, the crossing is contact penetration, not a jump
    shift = width * math.sqrt(1 - 0.0015 / apex)
    rear = (FRONT_ARC[0] + 0.32 - shift, FRONT_ARC[1] + 0.32 - shift)
    arcs = [arc(*FRONT_ARC, apex), arc(*FRONT_ARC, apex), arc(*rear, apex), arc(*rear, apex)]
    height, _, m = metrics_of(make_trace(arcs))
    assert height == 0.0 and m["step_clearance_m"] == 0.0
    assert CLEAR_OF_GROUND_M == 0.002


def test_rear_takeoff_counts_only_after_the_front_wheels_have_left():
    # rear wheels hop for 40 ms at 0.52 s, before the fronts leave at 0.6 s: not the takeoff
    arcs = reference_arcs()
    hop = arc(0.52, 0.56, 0.003)
    arcs[2], arcs[3] = arcs[2] + hop, arcs[3] + hop
    trace = make_trace(arcs)
    flight = find_rear_takeoff(T, trace["wheel_normal_force_n"], FRONT, after_s=ACCELERATION_TIME_S)
    assert T[flight.takeoff_index] == pytest.approx(0.801, abs=1e-9)
    assert metrics_of(trace)[2]["takeoff_time_s"] == pytest.approx(0.801, abs=1e-9)


def test_rear_takeoff_ignores_short_hops_and_lifts_before_after_s():
    touch = np.full((N, 4), 50.0)
    touch[(T > 0.3) & (T < 0.4)] = 0.0                     # everything up before after_s
    touch[(T > 0.6) & (T < 0.7), :2] = 0.0                 # fronts leave at 0.6 s, land again (a bound)
    hop = (T > 0.75) & (T < 0.75 + MIN_FLIGHT_S - 2 * DT)  # rear hop shorter than MIN_FLIGHT_S
    touch[hop, 2:] = 0.0
    touch[(T > 0.9) & (T < 1.1), 2:] = 0.0                 # the real rear flight
    flight = find_rear_takeoff(T, touch, FRONT, after_s=0.5)
    assert T[flight.takeoff_index] == pytest.approx(0.901, abs=1e-9)
    assert T[flight.landing_index] == pytest.approx(1.1, abs=1e-9)
    # one rear wheel down is no takeoff
    touch[(T > 0.9) & (T < 1.1), 3] = 50.0
    assert find_rear_takeoff(T, touch, FRONT, after_s=0.5).takeoff_index is None


def test_rear_takeoff_without_landing_and_without_front_lift():
    touch = np.full((N, 4), 50.0)
    touch[T > 0.6, :2] = 0.0
    touch[T > 0.9, 2:] = 0.0                       # still in the air when the trace ends
    flight = find_rear_takeoff(T, touch, FRONT, after_s=0.5)
    assert T[flight.takeoff_index] == pytest.approx(0.901, abs=1e-9) and flight.landing_index is None
    touch[:, :2] = 50.0                            # fronts never leave
    flight = find_rear_takeoff(T, touch, FRONT, after_s=0.5)
    assert flight.takeoff_index is None and flight.landing_index is None


def test_no_takeoff_gives_zero_height_and_a_note():
    flat = [np.zeros(N)] * 4
    height, reason, m = metrics_of(make_trace(flat))
    assert height == 0.0 and reason is None and not m["failed"]
    assert m["takeoff_time_s"] is None and m["takeoff_velocity_m_s"] is None
    assert m["note"].startswith("no takeoff")


def test_no_crossing_gives_zero_height_but_the_step_clearance_is_the_rear_apex():
    arcs = reference_arcs()
    # rear arcs over exactly the fronts' x range (0.32 m wheelbase later in time), 50 mm high: always below
    arcs[2] = arcs[3] = arc(FRONT_ARC[0] + 0.32, FRONT_ARC[1] + 0.32, 0.05)
    height, reason, m = metrics_of(make_trace(arcs))
    assert reason is None and height == 0.0
    assert m["step_clearance_m"] == pytest.approx(0.05, abs=2e-4)   # the rear apex is the edge height
    assert m["takeoff_time_s"] == pytest.approx(0.921, abs=1e-9)


def test_several_crossings_give_the_highest():
    x = np.linspace(0.0, 1.0, 2001)
    front = 0.01 + 0.2 * x                                     # a rising straight path
    rear = np.interp(x, [0, 0.25, 0.5, 0.75, 1.0], [0.005, 0.3, 0.005, 0.3, 0.005])   # zigzag: 4 crossings
    # crossings by hand: front = rear on each zigzag leg; the last leg (0.75 -> 1.0) crosses highest
    slope = -0.295 / 0.25
    x_last = (0.3 - slope * 0.75 - 0.01) / (0.2 - slope)
    x_cross, h_cross = path_crossing(x, front, x, rear)
    assert x_cross == pytest.approx(x_last, abs=1e-9)
    assert h_cross == pytest.approx(0.01 + 0.2 * x_last, abs=1e-9)
    assert obstacle_height_m(x, front, x, rear) == h_cross


def test_near_tangent_paths_step_clearance_is_continuous_the_crossing_is_not():
    x = np.linspace(0.0, 0.6, 4001)
    front = 0.2 * (1 - ((x - 0.3) / 0.3) ** 2)

    def narrow(apex):
        return np.clip(apex * (1 - ((x - 0.3) / 0.05) ** 2), 0.0, None)

    above, below = narrow(0.2 + 1e-4), narrow(0.2 - 1e-4)     # the rear apex just over / just under
    assert obstacle_height_m(x, front, x, above) == pytest.approx(0.2, abs=2e-4)
    assert obstacle_height_m(x, front, x, below) == 0.0       # the crossing vanishes: a 0.2 m jump in the metric
    high, low = step_clearance_m(x, front, x, above), step_clearance_m(x, front, x, below)
    assert high == pytest.approx(0.2, abs=2e-4) and low == pytest.approx(0.2 - 1e-4, abs=2e-4)
    assert abs(high - low) <= 2.1e-4                          # moves no more than the paths moved


def test_step_clearance_uses_the_first_arrival_at_each_x():
    # the rear wheel rolls back under the edge after passing it: only its first arrival counts
    x = np.linspace(0.0, 0.6, 601)
    front = 0.1 * np.ones_like(x)
    rear_x = np.concatenate([x, x[::-1]])
    rear_h = np.concatenate([np.full_like(x, 0.05), np.full_like(x, 0.09)])
    assert step_clearance_m(x, front, rear_x, rear_h) == pytest.approx(0.05)
    assert step_clearance_m(x, front, x[:10] + 5.0, rear_h[:10]) == 0.0    # no common x range


def test_summary_metrics_read_the_right_legs_and_extremes():
    trace = make_trace(reference_arcs())
    d = trace.data
    legs = ("fl", "fr", "rl", "rr")
    for j, leg in enumerate(legs):
        d[:, COL[f"leg_compression_m_{leg}"]] = 0.01 * (j + 1) * np.sin(np.pi * T / T[-1])   # 0.01 .. 0.04 m peaks
        d[:, COL[f"wheel_speed_rad_s_{leg}"]] = np.where(T > 0.7, -90.0, 10.0 * (j + 1))     # negative ones ignored
    d[700, COL["hip_torque_nm_rl"]] = -41.0
    d[710, COL["hip_torque_nm_fl"]] = 30.0
    d[720, COL["hip_current_a_fr"]] = -17.0
    d[730, COL["wheel_current_a_rr"]] = -9.0
    d[:, COL["battery_voltage_v"]] = 37.2
    d[740, COL["battery_voltage_v"]] = 31.5
    d[750, COL["body_pitch_rad"]] = 0.9
    d[760, COL["body_pitch_rad"]] = -1.2                      # max pitch is signed: nose up
    _, _, m = metrics_of(trace)
    assert m["max_front_leg_compression_m"] == pytest.approx(0.02, abs=1e-5)
    assert m["max_rear_leg_compression_m"] == pytest.approx(0.04, abs=1e-5)
    assert m["max_rear_wheel_speed_rad_s"] == 40.0 and m["min_rear_wheel_speed_rad_s"] == -90.0   # signed extremes
    assert m["peak_hip_torque_nm"] == 41.0 and m["peak_hip_current_a"] == 17.0 and m["peak_wheel_current_a"] == 9.0
    assert m["min_battery_voltage_v"] == 31.5 and m["max_body_pitch_rad"] == 0.9 and m["min_body_pitch_rad"] == -1.2
    assert m["simulated_time_s"] == T[-1]


@pytest.mark.parametrize("lift, wheels, expected", [
    ((0.2, 0.3), [0, 1], (True, 0.201, 0.098)),      # both fronts up 100 ms inside the window: tip-back
    ((0.2, 0.23), [0, 1], (False, None, 0.028)),     # 30 ms: tyre chatter
    ((0.2, 0.3), [0], (False, None, 0.0)),           # one front wheel up is no lift
    ((0.1, 0.16), [0, 1], (True, 0.101, 0.058)),     # just over the 50 ms minimum
    ((0.55, 0.7), [0, 1], (False, None, 0.0)),       # after the acceleration phase: the jump itself
    ((0.0, 0.04), [0, 1], (False, None, 0.0)),       # start-up settling, before the window
])
def test_tip_back_window_and_minimum_lift(lift, wheels, expected):
    from pawjump.metrics.jump import TIPBACK_MIN_LIFT_S, TIPBACK_WINDOW_S, tip_back_metrics

    touch = np.full((N, 4), 50.0)
    up = (T > lift[0]) & (T < lift[1])
    touch[np.ix_(up, wheels)] = 0.0
    m = tip_back_metrics(T, touch, np.zeros((N, 2)))
    tipped, start, longest = expected
    assert m["tipped_back"] is tipped and m["front_wheels_lift_before_thrust"] is tipped
    assert m["tip_back_time_s"] == (None if start is None else pytest.approx(start, abs=1e-9))
    assert m["front_lift_longest_s"] == pytest.approx(longest, abs=1e-9)
    assert TIPBACK_WINDOW_S == (0.05, ACCELERATION_TIME_S) and TIPBACK_MIN_LIFT_S == 0.05


def test_tip_back_front_clearance_is_the_lower_front_wheel_inside_the_window():
    from pawjump.metrics.jump import tip_back_metrics

    clearance = np.zeros((N, 2))
    clearance[300, 0], clearance[300, 1] = 0.03, 0.02      # lower wheel 20 mm
    clearance[320, 0] = 0.05                               # only one wheel up: min is 0
    clearance[800, :] = 0.2                                # outside the window: ignored
    m = tip_back_metrics(T, np.full((N, 4), 50.0), clearance)
    assert m["front_clearance_max_m"] == pytest.approx(0.02)
    assert tip_back_metrics(T, np.full((N, 4), 50.0), np.full((N, 2), -0.01))["front_clearance_max_m"] == 0.0


def test_crossing_point_and_obstacle_cleared():
    from pawjump.metrics.jump import crossing_and_obstacle_metrics
    from pawjump.plant.model import Obstacle

    trace = make_trace(reference_arcs())
    x_cross = 0.76 + WIDTH / 2 - SHIFT / 2                 # halfway between the apices: 0.90 m
    out = crossing_and_obstacle_metrics(trace, ROBOT, None, failed=False)
    assert out == {"crossing_x_m": pytest.approx(x_cross, abs=1e-3)}
    # every wheel ends past x = 1.0 m at ground height: on top of a 5 mm step at 1.0 m, not of a 20 mm one
    # nor of one whose edge is past the rear wheels
    step = crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(height_m=0.005, distance_m=1.0), failed=False)
    assert step["obstacle_cleared"] is True and step["obstacle_height_m"] == 0.005 and step["obstacle_distance_m"] == 1.0
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.02, 1.0), failed=False)["obstacle_cleared"] is False
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.005, 1.4), failed=False)["obstacle_cleared"] is False
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.005, 1.0), failed=True)["obstacle_cleared"] is False
    flat = make_trace([np.zeros(N)] * 4)
    assert crossing_and_obstacle_metrics(flat, ROBOT, None, failed=False)["crossing_x_m"] is None


# ------------------------------------------------------------------------------------------ edge cases
# Found by mutation testing (docs/testing.md): each pins one rule of the crossing and clearance code.

def test_segments_that_touch_the_clearance_are_not_bridged():
    """A segment counts only when both of its ends are above the clearance (strictly): a coarse sample
    that dips to or below 2 mm is a touchdown, and the crossing on it is not a jump."""
    clear = CLEAR_OF_GROUND_M
    x = np.array([0.0, 1.0])
    rising = np.array([0.003, 0.006])                      # both ends above the clearance
    assert path_crossing(x, np.array([0.010, 0.004]), x, rising)[1] == pytest.approx(0.010 - 0.006 * 7 / 9, abs=1e-12)
    for front_end in (0.0, clear):                         # front segment ends on / at the clearance
        assert path_crossing(x, np.array([0.010, front_end]), x, rising) == (None, 0.0)
    # rear segments ending / starting exactly at the clearance, each crossing a front segment above it
    assert path_crossing(x, np.array([0.003, 0.010]), x, np.array([0.008, 0.004]))[1] > clear   # reference
    assert path_crossing(x, np.array([0.003, 0.010]), x, np.array([0.008, clear])) == (None, 0.0)
    assert path_crossing(x, np.array([0.010, 0.003]), x, np.array([0.004, 0.008]))[1] > clear   # reference
    assert path_crossing(x, np.array([0.010, 0.003]), x, np.array([clear, 0.008])) == (None, 0.0)
    assert path_crossing(x, np.array([clear, 0.010]), x, rising) == (None, 0.0)


def test_crossing_must_lie_on_both_segments_not_on_their_extension():
    # the front segment crosses the rear segment's line at x = 1.238, past the rear segment's end at 1.0
    front_x, front_h = np.array([0.9, 1.5]), np.array([0.5, 0.01])
    rear_x, rear_h = np.array([0.0, 1.0]), np.array([0.1, 0.2])
    assert path_crossing(front_x, front_h, rear_x, rear_h) == (None, 0.0)
    assert path_crossing(rear_x, rear_h, front_x, front_h) == (None, 0.0)


def test_coincident_stretches_are_not_crossings():
    x = np.array([0.0, 1.0])
    assert path_crossing(x, np.array([0.1, 0.1]), x + 0.5, np.array([0.1, 0.1])) == (None, 0.0)
    assert path_crossing(x, np.array([0.1, 0.2]), x, np.array([0.2, 0.3])) == (None, 0.0)   # parallel


def test_crossings_are_found_whatever_the_direction_and_sampling_of_the_paths():
    """Coarse and fine polylines, traversed forwards or backwards (a wheel rolling back), cross at the
    same point: the bounding-box pruning must not drop a segment that spans many of the other's."""
    x = np.linspace(0.0, 1.0, 2001)
    front = 0.01 + 0.2 * x
    zig_x, zig_h = np.array([0, 0.25, 0.5, 0.75, 1.0]), np.array([0.005, 0.3, 0.005, 0.3, 0.005])
    expected = path_crossing(x, front, zig_x, zig_h)
    for fx, fh in ((x, front), (x[::-1], front[::-1])):
        for rx, rh in ((zig_x, zig_h), (zig_x[::-1], zig_h[::-1])):
            assert path_crossing(fx, fh, rx, rh) == pytest.approx(expected, abs=1e-12)
            assert path_crossing(rx, rh, fx, fh) == pytest.approx(expected, abs=1e-12)
    # a falling coarse path over a fine one: the coarse segment spans hundreds of fine ones
    falling_x, falling_h = np.array([0.0, 1.0]), np.array([0.25, 0.003])
    hit = (0.25 - 0.01) / (0.2 + 0.247)
    for fx, fh in ((x, front), (x[::-1], front[::-1])):
        assert path_crossing(falling_x[::-1], falling_h[::-1], fx, fh)[0] == pytest.approx(hit, abs=1e-9)
        assert path_crossing(fx, fh, falling_x[::-1], falling_h[::-1])[0] == pytest.approx(hit, abs=1e-9)
        # the same falling line, traversed backwards with one more point first: the crossing is on its
        # second segment, whose x range is entered from beyond the other path's end
        back_x, back_h = np.array([1.2, 1.0, 0.0]), np.array([0.01, 0.003, 0.25])
        assert path_crossing(fx, fh, back_x, back_h)[0] == pytest.approx(hit, abs=1e-9)
        assert path_crossing(back_x, back_h, fx, fh)[0] == pytest.approx(hit, abs=1e-9)


def test_step_clearance_maximum_can_sit_on_either_paths_samples_or_at_the_range_end():
    # front apex at an interior front sample, rear high and coarse: the maximum is at the front's sample
    front_x, front_h = np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.1, 0.0])
    flat_x, flat_h = np.array([0.0, 1.0]), np.array([0.2, 0.2])
    assert step_clearance_m(front_x, front_h, flat_x, flat_h) == pytest.approx(0.1)
    assert step_clearance_m(flat_x, flat_h, front_x, front_h) == pytest.approx(0.1)
    # the rear path ends at its highest point, at the end of the common x range
    rising_x, rising_h = np.array([0.0, 0.5]), np.array([0.0, 0.1])
    assert step_clearance_m(flat_x, flat_h, rising_x, rising_h) == pytest.approx(0.1)
    assert step_clearance_m(rising_x, rising_h, flat_x, flat_h) == pytest.approx(0.1)
    # ... or starts at it, at the beginning of the range
    falling_x, falling_h = np.array([0.5, 1.0]), np.array([0.1, 0.0])
    assert step_clearance_m(flat_x, flat_h, falling_x, falling_h) == pytest.approx(0.1)
    assert step_clearance_m(falling_x, falling_h, flat_x, flat_h) == pytest.approx(0.1)


def test_flight_duration_boundary_is_min_flight_s():
    from pawjump.metrics.flight import find_flight

    for steps, counted in ((20, True), (19, False)):        # airborne samples span steps * DT
        touch = np.full((N, 4), 50.0)
        touch[600:600 + steps + 1] = 0.0
        assert (find_flight(T, touch).takeoff_index is not None) is counted
        rear = np.full((N, 4), 50.0)
        rear[550:1400, :2] = 0.0
        rear[600:600 + steps + 1, 2:] = 0.0
        assert (find_rear_takeoff(T, rear, FRONT).takeoff_index is not None) is counted
    touch = np.full((N, 4), 50.0)
    touch[1000:] = 0.0                                        # airborne until the trace ends
    flight = find_flight(T, touch)
    assert flight.takeoff_index == 1000 and flight.landing_index is None
    touch[1400:] = 50.0
    assert find_flight(T, touch).landing_index == 1400


def test_rear_takeoff_default_counts_from_the_start():
    touch = np.full((N, 4), 50.0)
    touch[100:200, :2] = 0.0
    touch[300:400, 2:] = 0.0
    assert find_rear_takeoff(T, touch, FRONT).takeoff_index == 300
    assert find_rear_takeoff(T, touch, FRONT, after_s=0.35).takeoff_index is None


def test_crossing_point_is_the_left_sides_and_the_last_sample_decides_on_top():
    from pawjump.metrics.jump import crossing_and_obstacle_metrics
    from pawjump.plant.model import Obstacle

    trace = make_trace(reference_arcs(left_apex=0.2, right_apex=0.12))
    assert crossing_and_obstacle_metrics(trace, ROBOT, None, False)["crossing_x_m"] == pytest.approx(0.90, abs=1e-3)
    d = trace.data
    for leg in ("fl", "fr", "rl", "rr"):
        d[-1, COL[f"wheel_x_m_{leg}"]] = 2.0
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.005, 2.0), False)["obstacle_cleared"] is False  # on the edge
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.005, 1.99), False)["obstacle_cleared"] is True
    d[-1, COL["wheel_z_m_rr"]] -= 0.1                         # the last sample: the wheel fell off
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.005, 1.99), False)["obstacle_cleared"] is False


def test_flight_of_exactly_min_flight_s_counts():
    from pawjump.metrics.flight import find_flight

    t = np.array([0.0, 0.01, 0.02, 0.03, 0.04])            # airborne from 0.0 to 0.02 s: exactly 20 ms
    touch = np.full((5, 4), 50.0)
    touch[:3] = 0.0
    assert t[2] - t[0] == MIN_FLIGHT_S
    assert find_flight(t, touch, after_s=-1.0).takeoff_index == 0
    rear = np.full((5, 4), 50.0)
    rear[:, :2] = 0.0
    rear[:3, 2:] = 0.0
    assert find_rear_takeoff(t, rear, FRONT, after_s=-1.0).takeoff_index == 0


def test_cg_velocity_is_one_sided_at_the_ends_of_the_trace():
    from pawjump.metrics.jump import cg_velocity

    t = np.arange(5) * 0.5
    cg = np.column_stack([t ** 2, np.zeros(5), 3 * t])
    assert cg_velocity(t, cg, 0) == pytest.approx([0.5, 0.0, 3.0])          # forward difference
    assert cg_velocity(t, cg, 4) == pytest.approx([3.5, 0.0, 3.0])          # backward difference
    assert cg_velocity(t, cg, 2) == pytest.approx([2.0, 0.0, 3.0])          # central: exact for t^2


def test_body_exactly_on_its_side_is_not_yet_flipped():
    up = np.ones(N)
    up[1300:] = 0.0                                          # body z axis horizontal: not past 90 deg
    assert metrics_of(make_trace(reference_arcs(), up=up))[1] is None


def test_paths_meeting_at_a_sample_point_or_a_path_end_cross_there():
    front_x, front_h = np.array([0.0, 1.0]), np.array([0.01, 0.02])
    through_end = (np.array([0.5, 1.5]), np.array([0.03, 0.01]))    # passes through the front's last point
    assert path_crossing(front_x, front_h, *through_end) == pytest.approx((1.0, 0.02), abs=1e-12)
    starts_there = (np.array([1.0, 2.0]), np.array([0.02, 0.05]))  # starts on the front's last point
    assert path_crossing(front_x, front_h, *starts_there) == pytest.approx((1.0, 0.02), abs=1e-12)
    assert path_crossing(*starts_there, front_x, front_h) == pytest.approx((1.0, 0.02), abs=1e-12)


def test_pitch_of_exactly_ninety_degrees_is_not_past_it():
    pitch = np.full(N, math.pi / 2)
    assert metrics_of(make_trace(reference_arcs(), pitch=pitch))[1] is None


def test_half_a_newton_is_the_touch_threshold():
    """Contact forces above 0.5 N are a touch: a 1 N graze of the body fails the jump, a wheel pressing
    1 N is on the ground (no takeoff while one rear wheel carries it)."""
    force = np.zeros(N)
    force[1000] = 1.0
    assert metrics_of(make_trace(reference_arcs(), body_force=force))[1].startswith("body struck")
    touch = np.full((N, 4), 50.0)
    touch[600:1400, :2] = 0.0
    touch[800:1000, 2:] = 0.0
    touch[800:1000, 3] = 1.0
    assert find_rear_takeoff(T, touch, FRONT, after_s=0.5).takeoff_index is None
    touch[800:1000, 3] = 0.4
    assert find_rear_takeoff(T, touch, FRONT, after_s=0.5).takeoff_index == 800


def test_rear_takeoff_default_after_s_excludes_the_first_sample():
    touch = np.zeros((N, 4))                                  # everything airborne from t = 0
    assert find_rear_takeoff(T, touch, FRONT).takeoff_index == 1


def test_heights_are_measured_from_each_wheels_resting_point_at_the_start():
    """Contact penetration (~1 mm at rest) is removed by measuring from the first sample, not the last:
    here every wheel rests 1 mm into the ground and ends the run 50 mm up, on top of a step."""
    from pawjump.metrics.jump import crossing_and_obstacle_metrics
    from pawjump.plant.model import Obstacle

    trace = make_trace(reference_arcs())
    d = trace.data
    for leg in ("fl", "fr", "rl", "rr"):
        d[:, COL[f"wheel_z_m_{leg}"]] -= 0.001
        d[-10:, COL[f"wheel_z_m_{leg}"]] += 0.05
    height, reason, m = metrics_of(trace)
    assert reason is None and height == pytest.approx(crossing_height(0.2, WIDTH, SHIFT), abs=2e-4)
    assert m["step_clearance_m"] == pytest.approx(crossing_height(0.2, WIDTH, SHIFT), abs=2e-4)
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.0595, 1.0), False)["obstacle_cleared"] is True
    assert crossing_and_obstacle_metrics(trace, ROBOT, Obstacle(0.0605, 1.0), False)["obstacle_cleared"] is False


def test_a_wheel_at_exactly_the_threshold_is_on_the_ground():
    touch = np.full((N, 4), 50.0)
    touch[600:1400, :2] = 0.0
    touch[800:1000, 2:] = 0.0
    touch[800:1000, 3] = CONTACT_FORCE_N
    assert find_rear_takeoff(T, touch, FRONT, after_s=0.5).takeoff_index is None


def test_find_flight_ignores_flights_before_after_s():
    from pawjump.metrics.flight import find_flight

    touch = np.full((N, 4), 50.0)
    touch[200:300] = 0.0
    assert find_flight(T, touch, after_s=0.5).takeoff_index is None
    assert find_flight(T, touch, after_s=0.1).takeoff_index == 200


def test_step_clearance_of_exactly_the_clearance_is_nothing():
    flat_x, flat_h = np.array([0.0, 1.0]), np.array([0.1, 0.1])
    bump_x, bump_h = np.array([0.0, 0.5, 1.0]), np.array([0.0, CLEAR_OF_GROUND_M, 0.0])
    assert step_clearance_m(flat_x, flat_h, bump_x, bump_h) == 0.0
    bump_h[1] = 0.0021
    assert step_clearance_m(flat_x, flat_h, bump_x, bump_h) == pytest.approx(0.0021)


def test_tip_back_window_opens_after_its_start():
    from pawjump.metrics.jump import tip_back_metrics

    t = np.array([0.0, 0.05, 0.075, 0.1, 0.2, 0.3])         # 0.1 - 0.05 is exactly the 50 ms minimum
    touch = np.full((6, 4), 50.0)
    touch[1:4, :2] = 0.0                                     # fronts up at 0.05, 0.075, 0.1 s
    m = tip_back_metrics(t, touch, np.zeros((6, 2)))
    assert not m["tipped_back"] and m["front_lift_longest_s"] == pytest.approx(0.025)
