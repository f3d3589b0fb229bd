"""Outcome metrics in a scene (pawjump.metrics.outcome) on constructed traces: the rule, not today's model."""

import math

import numpy as np
import pytest

from pawjump.metrics import flight as F
from pawjump.metrics import jump as M
from pawjump.metrics import outcome as O
from pawjump.robot.spec import load_robot
from pawjump.plant.scene import box_scene, drop_scene, stairs_scene
from pawjump.plant.trace import COL, LOG_COLUMNS, Trace

ROBOT = load_robot("paw-light-drive")
R = ROBOT.wheel_radius_m
DT = 0.001


def _trace(wheel_x, wheel_low, *, up_z=1.0, pitch=0.0, body_x=None, body_z=0.3, touch=None, cg_x=None):
    """A trace of n samples with every wheel's centre x and lowest point z given as (n, 4) arrays."""
    wheel_x, wheel_low = np.atleast_2d(wheel_x).astype(float), np.atleast_2d(wheel_low).astype(float)
    n = len(wheel_x)
    data = np.zeros((n, len(LOG_COLUMNS)))
    data[:, 0] = np.arange(n) * DT
    for j, leg in enumerate(("fl", "fr", "rl", "rr")):
        data[:, COL[f"wheel_x_m_{leg}"]] = wheel_x[:, j]
        data[:, COL[f"wheel_z_m_{leg}"]] = wheel_low[:, j] + R
        data[:, COL[f"wheel_normal_force_n_{leg}"]] = 50.0 if touch is None else touch[:, j]
    data[:, COL["body_up_z"]] = up_z
    data[:, COL["body_pitch_rad"]] = pitch
    data[:, COL["body_x_m"]] = wheel_x.mean(axis=1) if body_x is None else body_x
    data[:, COL["body_z_m"]] = body_z
    data[:, COL["cg_x_m"]] = data[:, COL["body_x_m"]] if cg_x is None else cg_x
    return Trace(data)


BOX = box_scene(0.15, 2.0, 1.0)          # top face x in [2, 3] at 0.15 m
ON_TOP_X = [2.6, 2.6, 2.3, 2.3]


def test_landed_on_step_true_when_all_four_wheels_rest_on_the_top_upright():
    tr = _trace([ON_TOP_X], [[0.15, 0.151, 0.149, 0.15]])
    assert O.landed_on_step(tr, ROBOT, BOX) is True
    assert O.obstacle_cleared(tr, ROBOT, BOX, failed=False) is True
    assert O.steps_climbed(tr, ROBOT, BOX) == 1


def test_landed_on_step_false_cases():
    rear_on_floor = _trace([[2.2, 2.2, 1.9, 1.9]], [[0.15, 0.15, 0.0, 0.0]])
    assert O.landed_on_step(rear_on_floor, ROBOT, BOX) is False
    assert O.obstacle_cleared(rear_on_floor, ROBOT, BOX, failed=False) is False
    on_side = _trace([ON_TOP_X], [[0.15] * 4], up_z=math.cos(math.radians(50)))
    assert O.landed_on_step(on_side, ROBOT, BOX) is False
    rolled_off = _trace([[3.4, 3.4, 3.1, 3.1]], [[0.0] * 4])       # past the far end, back on the floor
    assert O.landed_on_step(rolled_off, ROBOT, BOX) is False
    in_the_air = _trace([ON_TOP_X], [[0.25] * 4])
    assert O.landed_on_step(in_the_air, ROBOT, BOX) is False


def test_drop_lands_on_the_floor_past_the_platform():
    drop = drop_scene(0.15, 1.0)
    below = _trace([[1.6, 1.6, 1.3, 1.3]], [[0.0] * 4])
    still_up = _trace([[0.9, 0.9, 0.6, 0.6]], [[0.15] * 4])
    assert O.landed_on_step(below, ROBOT, drop) is True and O.obstacle_cleared(below, ROBOT, drop, False) is True
    assert O.landed_on_step(still_up, ROBOT, drop) is False and O.obstacle_cleared(still_up, ROBOT, drop, False) is False


def test_steps_climbed_counts_steps_all_four_wheels_stood_on():
    stairs = stairs_scene(3, 0.15, 0.5, 2.0)   # steps at x 2.0, 2.5, 3.0 (tops 0.15, 0.30, 0.45)
    floor = ([1.5, 1.5, 1.2, 1.2], [0.0] * 4)
    step1 = ([2.45, 2.45, 2.1, 2.1], [0.15] * 4)
    straddle = ([2.7, 2.7, 2.4, 2.4], [0.30, 0.30, 0.15, 0.15])   # front on step 2, rear still on step 1
    tr = _trace([floor[0], step1[0], straddle[0]], [floor[1], step1[1], straddle[1]])
    assert O.steps_climbed(tr, ROBOT, stairs) == 1
    assert O.landed_on_step(tr, ROBOT, stairs) is False


def test_max_landing_impact_is_the_peak_after_touchdown():
    touch = np.full((6, 4), 40.0)
    touch[0] = [300.0] * 4                   # before takeoff: not a landing
    touch[1:3] = 0.0                         # airborne
    touch[3] = [120.0, 0.0, 0.0, 0.0]
    touch[4] = [90.0, 80.0, 250.0, 60.0]
    assert O.max_landing_impact_n(touch, 1) == pytest.approx(250.0)
    assert O.max_landing_impact_n(np.zeros((5, 4)), 1) is None


def test_final_speed_reads_the_last_tenth_of_a_second():
    n = 400
    x = np.concatenate([np.zeros(200), np.arange(200) * DT * 0.8])   # still, then 0.8 m/s
    tr = _trace(np.zeros((n, 4)), np.zeros((n, 4)), cg_x=x)
    assert O.final_speed_m_s(tr) == pytest.approx(0.8, rel=1e-6)


def test_rear_body_contact_rule_uses_the_chassis_geometry():
    half_l, half_h = ROBOT.body_length_m / 2, ROBOT.body_height_m / 2
    pitch = math.radians(20)                 # nose up: the rear bottom corner is the lowest point
    z_rear_on_ground = half_l * math.sin(pitch) + half_h * math.cos(pitch)
    tipped = _trace(np.zeros((1, 4)), np.zeros((1, 4)), pitch=pitch, body_x=0.0, body_z=z_rear_on_ground)
    flat = _trace(np.zeros((1, 4)), np.zeros((1, 4)), pitch=0.0, body_x=0.0, body_z=half_h)
    nose_down = _trace(np.zeros((1, 4)), np.zeros((1, 4)), pitch=-pitch, body_x=0.0, body_z=z_rear_on_ground)
    assert O.body_contact_allowed(tipped, ROBOT, "rear").tolist() == [True]
    assert O.body_contact_allowed(flat, ROBOT, "rear").tolist() == [False]       # the whole belly is down
    assert O.body_contact_allowed(nose_down, ROBOT, "rear").tolist() == [False]
    assert O.body_contact_allowed(tipped, ROBOT, "none").tolist() == [False]
    with pytest.raises(ValueError, match="allow_body_contact: must be one of none, rear"):
        O.body_contact_allowed(tipped, ROBOT, "front")


def test_a_rear_contact_is_a_strike_by_default_and_allowed_under_rear():
    half_l, half_h = ROBOT.body_length_m / 2, ROBOT.body_height_m / 2
    pitch = math.radians(25)
    tr = _trace(np.zeros((3, 4)), np.zeros((3, 4)), pitch=pitch, body_x=0.0,
                body_z=half_l * math.sin(pitch) + half_h * math.cos(pitch))
    tr.data[1, COL["body_normal_force_n"]] = 30.0
    flight = F.FlightPhase(None, None)
    assert "body struck the ground" in M.failure_reason(tr, flight, None)
    assert M.failure_reason(tr, flight, None, O.body_contact_allowed(tr, ROBOT, "rear")) is None


def test_a_wheel_bouncing_on_the_top_is_on_it_but_one_that_fell_off_is_not():
    n = 200   # 0.2 s
    x = np.tile(ON_TOP_X, (n, 1))
    low = np.full((n, 4), 0.15)
    low[-30:, 0] = 0.165                       # the front-left tyre bounces 15 mm up at the very end
    assert O.landed_on_step(_trace(x, low), ROBOT, BOX) is True
    low[-30:, 0] = 0.0                         # ... or drops to the floor
    assert O.landed_on_step(_trace(x, low), ROBOT, BOX) is False
    low[:, 0] = 0.165                          # never touches the top in the last 0.1 s
    assert O.landed_on_step(_trace(x, low), ROBOT, BOX) is False


def test_a_wheel_pressed_on_the_near_face_is_off_face_contact():
    n = 10
    x = np.tile([2.3, 2.3, 2.0 - R, 2.0 - R], (n, 1))      # rear wheels' tyres against the face at x = 2.0
    low = np.tile([0.15, 0.15, 0.05, 0.05], (n, 1))        # front on the top, rear 50 mm up the face
    assert O.wheel_off_face_contact_s(_trace(x, low), ROBOT, BOX) == pytest.approx(n * DT)
    low[:, 2:] = 0.0                                        # rear on the floor: every wheel on a face
    assert O.wheel_off_face_contact_s(_trace(x, low), ROBOT, BOX) == 0.0


STAIRS = stairs_scene(3, 0.15, 0.5, 2.0)   # steps at x 2.0, 2.5, 3.0 (tops 0.15, 0.30, 0.45)


def test_all_four_wheels_on_the_first_stair_have_cleared_the_obstacle():
    """Issue 24: obstacle_cleared reads the first step ahead (its near face and its top), not the last
    one: a run ending with every wheel on stair 1 (tops 0.15 m; the last stair is at 0.45 m) got past the
    first edge. Rear wheels still on the floor have not."""
    on_stair_1 = _trace([[2.45, 2.45, 2.1, 2.1]], [[0.15] * 4])
    assert O.obstacle_cleared(on_stair_1, ROBOT, STAIRS, failed=False) is True
    assert O.obstacle_cleared(on_stair_1, ROBOT, STAIRS, failed=True) is False
    assert O.landed_on_step(on_stair_1, ROBOT, STAIRS) is False          # the target is the top stair
    rear_on_floor = _trace([[2.3, 2.3, 1.95, 1.95]], [[0.15, 0.15, 0.0, 0.0]])
    assert O.obstacle_cleared(rear_on_floor, ROBOT, STAIRS, failed=False) is False


def test_a_jump_from_the_floor_straight_onto_a_higher_stair_climbs_every_step_below_it():
    """Issue 24: a step counts when all four wheels stood on a face at least as high as its top (not
    exactly at it): floor straight onto stair 2 is 2 steps climbed, straight onto stair 3 is 3."""
    floor = ([1.5, 1.5, 1.2, 1.2], [0.0] * 4)
    stair_2 = ([2.95, 2.95, 2.6, 2.6], [0.30] * 4)
    stair_3 = ([3.5, 3.5, 3.1, 3.1], [0.45] * 4)
    assert O.steps_climbed(_trace([floor[0], stair_2[0]], [floor[1], stair_2[1]]), ROBOT, STAIRS) == 2
    assert O.steps_climbed(_trace([floor[0], stair_3[0]], [floor[1], stair_3[1]]), ROBOT, STAIRS) == 3
    assert O.steps_climbed(_trace([floor[0]], [floor[1]]), ROBOT, STAIRS) == 0


def test_a_body_upside_down_on_the_top_has_not_landed():
    """Issue 24: upright reads the body's z axis with its sign (up_z = cos of the tilt): upside down
    (up_z = -1) is a tilt of 180 deg, not upright, though every wheel's low point is at the face height."""
    upside_down = _trace([ON_TOP_X, ON_TOP_X], [[0.15] * 4, [0.15] * 4], up_z=-1.0)   # two samples: a final speed
    assert O.upright(upside_down) is False
    assert O.landed_on_step(upside_down, ROBOT, BOX) is False
    assert O.outcome_metrics(upside_down, ROBOT, BOX, False, None)["upright_at_end"] is False
    tilted_29 = _trace([ON_TOP_X], [[0.15] * 4], up_z=math.cos(math.radians(29.0)))
    tilted_151 = _trace([ON_TOP_X], [[0.15] * 4], up_z=math.cos(math.radians(151.0)))
    assert O.upright(tilted_29) is True and O.upright(tilted_151) is False


def test_first_flight_index_is_the_first_pair_airborne_for_the_minimum_flight():
    """first_flight_index: the first sample after ``after_s`` where the front or the rear pair has been off
    the ground (below CONTACT_FORCE_N) for at least MIN_FLIGHT_S; a shorter hop does not count."""
    touch = np.full((200, 4), 40.0)
    touch[10:15, :2] = 0.0          # a 5 ms front hop: too short
    touch[60:120, 2:] = 0.0         # the rear pair up for 60 ms
    touch[80:150, :2] = 0.0         # the fronts later
    t = np.arange(200) * DT
    assert F.first_flight_index(t, touch) == 60
    assert F.first_flight_index(t, touch, after_s=0.065) == 66       # the rear run's part after 65 ms
    assert F.first_flight_index(t, np.full((200, 4), 40.0)) is None


def test_chassis_underside_is_the_bottom_edge_of_the_pitched_body():
    """chassis_underside_m: CHASSIS_SAMPLES points from the rear end (s = -L/2) to the front end (+L/2)
    of the body's bottom edge, H/2 below its centre line; at pitch p the point s is at
    x = x_b + s cos p + (H/2) sin p, z = z_b + s sin p - (H/2) cos p."""
    half_l, half_h = ROBOT.body_length_m / 2, ROBOT.body_height_m / 2
    pitch = math.radians(15)
    tr = _trace(np.zeros((1, 4)), np.zeros((1, 4)), pitch=pitch, body_x=1.0, body_z=0.3)
    s, x, z = O.chassis_underside_m(tr, ROBOT)
    assert len(s) == O.CHASSIS_SAMPLES and s[0] == -half_l and s[-1] == half_l
    np.testing.assert_allclose(x[0], 1.0 + s * math.cos(pitch) + half_h * math.sin(pitch), rtol=1e-12)
    np.testing.assert_allclose(z[0], 0.3 + s * math.sin(pitch) - half_h * math.cos(pitch), rtol=1e-12)


def test_face_edges_touchdown_threshold_and_a_short_final_window_are_inclusive():
    """Boundaries of the outcome rules: a wheel centre exactly at a face's near edge is over it; a wheel
    force of exactly CONTACT_FORCE_N is a touchdown (at least the threshold), at the first such sample;
    a trace shorter than the final-speed window reads its speed from the first to the last sample."""
    assert O.on_face(np.array([2.0, 3.0, 1.99]), np.array([0.15, 0.15, 0.15]), 2.0, 3.0, 0.15).tolist() == [True, True, False]
    touch = np.full((8, 4), 40.0)
    touch[1:5] = 0.0                         # airborne
    touch[4, 2] = F.CONTACT_FORCE_N          # exactly the threshold: the touchdown
    assert F.touchdown_index(touch, 1) == 4
    touch[4, 2] = 0.0
    assert F.touchdown_index(touch, 1) == 5
    short = _trace([[0.0] * 4, [0.0] * 4], [[0.0] * 4, [0.0] * 4], cg_x=np.array([1.0, 1.3]))
    short.data[1, 0] = 0.2                   # two samples 0.2 s apart: longer than the 0.1 s window
    assert O.final_speed_m_s(short) == pytest.approx(0.3 / 0.2)
