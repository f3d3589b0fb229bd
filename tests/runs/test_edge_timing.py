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


@pytest.mark.parametrize("edge_m", [1.5, 2.0, 3.0, 4.0, 6.0])
def test_a_straight_crossing_curve_is_solved_by_the_first_secant(edge_m):
    """Issue 24: a crossing point that moves on linearly (1.9 m/s) with a low slope guess (1.6 m/s): run 1
    at no rolling, run 2 overshoots (the guess is too slow) and brackets the root, and the secant through
    the bracket of a straight line is the root itself, so run 3 is timed. A secant pointing the wrong way
    falls back to bisection and needs 9-13 runs."""
    calls = []

    def f(r):
        calls.append(r)
        return 1.15 + 1.9 * r

    rolling = solve_rolling_s(f, edge_m, speed_guess_m_s=1.6)
    assert rolling == pytest.approx((edge_m - 1.15) / 1.9, abs=1e-9)
    assert len(calls) == 3


@pytest.mark.parametrize("edge_m, runs", [(1.5, 8), (2.0, 8), (2.5, 4), (3.0, 8), (4.0, 7)])
def test_the_oscillating_run_up_needs_few_runs(edge_m, runs):
    """The run counts of the secant solve on the oscillating curve (measured 2026-12-22: 8, 8, 4, 8, 7; the
    bracket's secant converges superlinearly); bisection alone needs more. The bound is the measured
    count: the solver is deterministic and the curve is a closed form, so any change is a real change."""
    calls = []
    solve_rolling_s(lambda r: calls.append(r) or _overshooting(r), edge_m, speed_guess_m_s=1.6)
    assert len(calls) <= runs


@pytest.mark.parametrize("edge_m", [2.0, 3.0])
def test_a_too_fast_guess_steps_on_with_the_measured_slope(edge_m):
    """A crossing point moving on at 1.0 m/s with a guess of 1.9 m/s: run 2 falls short (no bracket yet),
    and the next step uses the slope measured through runs 1 and 2 (1.0 m/s, exact for a line), so run 3
    is timed; stepping on with the guess again would fall short again, and a minimum step longer than
    the 0.40 m left at the 2 m edge would overshoot it."""
    calls = []
    rolling = solve_rolling_s(lambda r: calls.append(r) or 1.15 + 1.0 * r, edge_m, speed_guess_m_s=1.9)
    assert rolling == pytest.approx(edge_m - 1.15, abs=1e-9) and len(calls) == 3


def test_rolling_up_to_the_twenty_second_limit_and_no_further():
    """MAX_ROLLING_S (20 s, JumpTiming's limit) bounds the search: an edge 19.5 s of rolling away is
    timed, one 25 s away is refused naming the tolerance, the edge and the runs."""
    def line(r):
        return 1.15 + 1.9 * r

    assert solve_rolling_s(line, line(19.5), speed_guess_m_s=1.9) == pytest.approx(19.5, abs=1e-9)
    with pytest.raises(TimingError, match=r"within 3 mm of the edge at 48.65 m in 16 runs"):
        solve_rolling_s(line, line(25.0), speed_guess_m_s=1.9)
    with pytest.raises(TimingError, match=r"within 1000 mm of the edge at 48.65 m in 16 runs"):
        solve_rolling_s(line, line(25.0), speed_guess_m_s=1.9, tolerance_m=1.0)


def test_arguments_after_the_edge_are_keyword_only():
    with pytest.raises(TypeError):
        solve_rolling_s(_overshooting, 2.0, 1.6)                  # the speed guess must be named
    assert solve_rolling_s(crossing_x_at=_overshooting, edge_x_m=1.15, speed_guess_m_s=1.9) == 0.0


def test_a_crossing_exactly_at_the_tolerance_is_timed():
    """Within the tolerance includes its edge (binary-exact values: tolerance 0.25 m, edge 1 m): a first
    run at exactly +0.25 m needs no rolling (not "too close"), a later run at exactly +0.25 m is timed."""
    assert solve_rolling_s(lambda r: 1.25, 1.0, speed_guess_m_s=2.0, tolerance_m=0.25) == 0.0
    calls = []
    assert solve_rolling_s(lambda r: calls.append(r) or (0.0 if r == 0.0 else 1.25), 1.0,
                           speed_guess_m_s=2.0, tolerance_m=0.25) == 0.5
    assert calls == [0.0, 0.5]


@pytest.mark.parametrize("max_runs", [3, 5])
def test_an_unreachable_edge_is_given_up_after_max_runs(max_runs):
    """A crossing point that stops moving on at 1.53 m: the edge at 10 m is never reached, and the solve
    gives up after exactly max_runs simulations (each candidate one run; with the guess's steps the 20 s
    limit would end it at the sixth)."""
    calls = []
    with pytest.raises(TimingError, match=f"in {max_runs} runs"):
        solve_rolling_s(lambda r: calls.append(r) or 1.15 + 1.9 * min(r, 0.2), 10.0, speed_guess_m_s=1.9,
                        max_runs=max_runs)
    assert len(calls) == max_runs


def test_a_step_shorter_than_five_centimetres_is_lengthened_to_it():
    """The step on before a bracket is at least 5 cm of run-up (0.05 m / the guess): here the measured
    slope would step only 1.1 cm towards an edge that the creeping crossing point reaches much later."""
    calls = []

    def creeping(r):
        calls.append(r)
        return 1.15 + 1.9 * r if r <= 0.2 else 1.53 + 0.01 * (r - 0.2)

    with pytest.raises(TimingError):
        solve_rolling_s(creeping, 1.55, speed_guess_m_s=1.9, max_runs=3)
    assert calls[1] == pytest.approx(0.4 / 1.9) and calls[2] - calls[1] == pytest.approx(0.05 / 1.9)
