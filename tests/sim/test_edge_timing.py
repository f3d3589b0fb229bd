"""The edge-timing solver on synthetic crossing-point curves with known roots."""

import math

import pytest

from pawjump.runs.edge_timing import X_TOLERANCE_M, TimingError, solve_rolling_s


def _overshooting(rolling_s: float) -> float:
    """A crossing point that moves on at 1.9 m/s with a decaying speed oscillation (as the run-up does)."""
    return 1.15 + 1.9 * rolling_s + 0.15 * math.exp(-2.0 * rolling_s) * math.sin(8.0 * rolling_s)


@pytest.mark.parametrize("edge_m", [1.5, 2.0, 2.5, 3.0, 4.0])
def test_solves_an_oscillating_run_up(edge_m):
    calls = []

    def f(r):
        calls.append(r)
        return _overshooting(r)

    rolling = solve_rolling_s(f, edge_m, speed_guess_m_s=1.6)
    assert abs(_overshooting(rolling) - edge_m) <= X_TOLERANCE_M
    assert len(calls) <= 16


def test_edge_at_the_jump_needs_no_rolling():
    assert solve_rolling_s(_overshooting, 1.15, speed_guess_m_s=1.9) == 0.0


def test_too_close_names_the_distance():
    with pytest.raises(TimingError, match=r"distance_m: 0.8 m is too close .* at least 1.150 m"):
        solve_rolling_s(_overshooting, 0.8, speed_guess_m_s=1.9)


def test_no_crossing_point_is_a_clear_error():
    with pytest.raises(TimingError, match="no crossing point"):
        solve_rolling_s(lambda r: None, 2.0, speed_guess_m_s=1.9)
