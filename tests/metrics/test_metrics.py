import numpy as np
import pytest

from pawjump.metrics.flight import find_flight
from pawjump.metrics.jump import CLEAR_OF_GROUND_M, obstacle_height_m, takeoff_velocity_and_angle


def _parabola(x0, height, width, n=400):
    x = np.linspace(x0, x0 + width, n)
    return x, np.clip(height * (1 - ((x - x0 - width / 2) / (width / 2)) ** 2), 0, None)


def test_obstacle_height_is_the_intersection_of_the_wheel_paths():
    # front wheel: arc over [0, 0.6] peaking at 0.2 m; rear wheel: the same arc 0.3 m behind.
    fx, fz = _parabola(0.0, 0.2, 0.6)
    rx, rz = _parabola(-0.3, 0.2, 0.6)
    # they cross at x = 0.15 where each is at 0.2 * (1 - 0.5**2) = 0.15 m
    assert obstacle_height_m(fx, fz, rx, rz) == pytest.approx(0.15, abs=2e-4)


def test_obstacle_height_uses_the_highest_crossing_and_zero_without_one():
    fx, fz = _parabola(0.0, 0.2, 0.6)
    rx, rz = _parabola(0.0, 0.1, 0.6)       # rear always below the front: no crossing above ground
    assert obstacle_height_m(fx, fz, rx, rz) == 0.0
    flat = np.zeros_like(fx)
    assert obstacle_height_m(fx, flat, rx, flat) == 0.0   # no flight at all
    # paths that only meet at the ground do not count
    assert obstacle_height_m(fx, fz, fx + 1.0, fz) == 0.0
    assert CLEAR_OF_GROUND_M > 0


def test_find_flight_needs_a_sustained_airborne_interval():
    t = np.arange(0, 1, 0.001)
    touch = np.full((t.size, 4), 50.0)
    touch[(t > 0.3) & (t < 0.31)] = 0.0      # 10 ms bounce: not a flight
    touch[(t > 0.6) & (t < 0.8)] = 0.0
    flight = find_flight(t, touch, after_s=0.1)
    assert t[flight.takeoff_index] == pytest.approx(0.601, abs=2e-3)
    assert t[flight.landing_index] == pytest.approx(0.8, abs=2e-3)
    assert find_flight(t, np.full((t.size, 4), 50.0)).takeoff_index is None


def test_takeoff_angle_sign():
    speed, angle = takeoff_velocity_and_angle(np.array([1.0, 0.0, -1.0]))
    assert speed == pytest.approx(np.sqrt(2)) and angle == pytest.approx(-np.pi / 4)


def test_step_clearance_equals_the_crossing_and_is_continuous():
    from pawjump.metrics.jump import step_clearance_m

    fx, fz = _parabola(0.0, 0.2, 0.6)
    rx, rz = _parabola(-0.3, 0.2, 0.6)
    assert step_clearance_m(fx, fz, rx, rz) == pytest.approx(0.15, abs=1e-3)
    # a rear path just below the front apex: no crossing, but the rear apex still clears a step
    rz2 = 0.9 * fz                          # same arc, 10 % lower everywhere: the paths never cross
    assert obstacle_height_m(fx, fz, fx, rz2) == 0.0
    assert step_clearance_m(fx, fz, fx, rz2) == pytest.approx(0.18, abs=1e-3)
    # never off the ground: nothing cleared
    flat = np.zeros_like(fx)
    assert step_clearance_m(fx, flat, rx, flat) == 0.0
