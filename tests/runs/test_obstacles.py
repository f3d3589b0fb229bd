"""Real obstacles, jumps timed from the distance to them, and rolling on after landing (thesis future work)."""

import numpy as np
import pytest

from pawjump.behaviours.profiles import JumpTiming, running_jump_profile
from pawjump.runs.edge_timing import X_TOLERANCE_M
from pawjump.plant.model import Obstacle
from pawjump.parameters import PRESETS
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import Scenario, plan_for_obstacle, simulate, time_grid

P = PRESETS["optimized"]
# The physical PAW's presets clear almost nothing (docs/calibration.md); the obstacle machinery is tested
# on the light-drive corner, which jumps like the thesis's simulation.
ROBOT = load_robot("paw-light-drive")


def _run(height, timing):
    ob = Obstacle(height_m=height, distance_m=2.5)
    return simulate(P, robot=ROBOT, scenario=Scenario(obstacle=ob, timing=timing, duration_s=1.6,
                                                      stop_after_landing_s=0.3), keep_trace=False)


@pytest.fixture(scope="module")
def timing():
    return plan_for_obstacle(P, Obstacle(height_m=0.1, distance_m=2.5), robot=ROBOT)


def test_timed_jump_lands_on_a_step_it_can_clear(timing):
    """A step well inside the free jump's step clearance (100 mm of 137.9 mm), met at the planned edge: the
    roll is timed from the simulated run-up (it keeps accelerating past tau and overshoots omega1 r), not
    from the speed at tau (a strict xfail until the timing changed: the tyre met the face 41 mm up)."""
    assert timing.rolling_s > 0
    result = _run(0.10, timing)
    assert not result.failed
    assert result.metrics["obstacle_cleared"] is True


@pytest.mark.parametrize("distance_m", [1.5, 4.0])
def test_timed_crossing_point_meets_the_edge_from_any_distance(distance_m):
    """Timed from the distance alone: on open ground, with the planned rolling, the wheel paths cross at
    the edge (within the planner's tolerance), at the shortest and longest distances of issue 12."""
    timing = plan_for_obstacle(P, Obstacle(height_m=0.1, distance_m=distance_m), robot=ROBOT)
    free = simulate(P, robot=ROBOT, scenario=Scenario(timing=timing), keep_trace=False)
    assert free.metrics["crossing_x_m"] == pytest.approx(distance_m, abs=X_TOLERANCE_M)


def test_step_taller_than_the_jump_is_not_cleared(timing):
    free = simulate(P, robot=ROBOT, keep_trace=False).jump_height_m
    result = _run(free + 0.04, timing)
    assert result.metrics["obstacle_cleared"] is False


def test_untimed_jump_runs_into_the_step():
    result = _run(0.10, JumpTiming(rolling_s=0.0, resume_rolling_s=0.3))
    assert result.metrics["obstacle_cleared"] is False


def test_obstacle_too_close_is_a_clear_error():
    with pytest.raises(ValueError, match="distance_m: 0.8 m is too close"):
        plan_for_obstacle(P, Obstacle(height_m=0.1, distance_m=0.8), robot=ROBOT)
    with pytest.raises(ValueError, match="height_m"):
        Obstacle(height_m=-0.1, distance_m=2.0)


def test_rolling_shifts_every_jump_event_and_wheels_roll_on_after():
    dt = 5e-4
    t = time_grid(2.0, dt)
    base = running_jump_profile(P, t, dt)
    shifted = running_jump_profile(P, t, dt, JumpTiming(rolling_s=0.3, resume_rolling_s=0.2))
    k = int(round(0.3 / dt))
    np.testing.assert_allclose(shifted.hip_angle_rad[k:k + 1500], base.hip_angle_rad[:1500])
    assert shifted.wheel_speed_rad_s[int(0.7 / dt), 2] == pytest.approx(P.omega1)        # still rolling
    assert shifted.wheel_speed_rad_s[int(0.8 / dt) + k, 2] == pytest.approx(P.omega3)     # braking
    assert shifted.wheel_speed_rad_s[int(1.3 / dt), :] == pytest.approx([P.omega1] * 4)   # rolling on
    back = int(np.searchsorted(t, max(P.t_r2, P.t_w, 0.7) + 0.3 + 0.2))
    assert shifted.wheel_reanchor[back].tolist() == [1, 1, 1, 1]      # every wheel restarts from where it is


def test_timing_bad_values():
    with pytest.raises(ValueError, match="rolling_s"):
        JumpTiming(rolling_s=-1.0)
