"""zero_height_reason: a jump that scores 0 says why (issue 22 item 3), from the wheel paths alone."""

import numpy as np

from pawjump.metrics.jump import CLEAR_OF_GROUND_M, zero_height_reason


def _paths(front_h, rear_h, x=None):
    """(wheel_x, low) of four wheels, LEGS order (front left, front right, rear left, rear right)."""
    n = len(front_h)
    x = np.linspace(0.0, 1.0, n) if x is None else x
    wheel_x = np.column_stack([x + 0.5, x + 0.5, x, x])
    low = np.column_stack([front_h, front_h, rear_h, rear_h])
    return wheel_x, low


def test_a_height_above_zero_has_no_reason():
    wx, low = _paths(np.zeros(5), np.zeros(5))
    assert zero_height_reason(0.05, None, 3, wx, low) is None


def test_failed_and_no_takeoff_say_so():
    wx, low = _paths(np.zeros(5), np.zeros(5))
    assert zero_height_reason(0.0, "body struck the ground at t=1.2 s", 3, wx, low) == \
        "failed: body struck the ground at t=1.2 s"
    assert zero_height_reason(0.0, None, None, wx, low).startswith("no takeoff")


def test_took_off_but_the_rear_path_never_meets_the_front_one():
    x = np.linspace(0.0, 1.0, 50)
    front = 0.05 * np.sin(np.pi * x)            # the front wheels' arc, 0.5 m ahead of the rear ones
    rear = np.full(50, 0.5 * CLEAR_OF_GROUND_M)  # the rear wheels hardly lift
    wx, low = _paths(front, rear, x)
    reason = zero_height_reason(0.0, None, 10, wx, low)
    assert reason.startswith("took off, but") and "left" in reason and "right" in reason
