"""Timing a jump to an edge from the distance alone: how long to roll at omega1 before the jump so that the
jump's crossing point (the wheel paths' crossing, thesis section 5.2) lands on the edge.

The run-up does not reach a steady speed at tau: held at omega1, the body keeps accelerating and then
overshoots and oscillates about omega1 r for about a second (PAW-light-drive's optimized set: 1.60 m/s at
tau, 2.20 m/s 0.2 s later, 1.79 m/s 0.5 s later, 1.91 m/s from 1 s on), and the jump's reach from its
start changes with the speed and acceleration it starts from. So the crossing point is not the one found
without rolling moved on at one speed: ``solve_rolling_s`` simulates the jump on open ground for each
candidate rolling time and solves ``crossing_x(rolling) = edge`` (a secant step, kept inside a bracket,
bisection where the secant would leave it).
"""

from __future__ import annotations

from typing import Callable

X_TOLERANCE_M = 0.003     # the crossing point within this of the edge: timed
MAX_RUNS = 16             # open-ground simulations one plan may use
MAX_ROLLING_S = 20.0      # JumpTiming's limit


class TimingError(ValueError):
    """The jump cannot be timed to the edge (too close, no crossing point, no solution found)."""


def solve_rolling_s(crossing_x_at: Callable[[float], float | None], edge_x_m: float, *,
                    speed_guess_m_s: float, tolerance_m: float = X_TOLERANCE_M, max_runs: int = MAX_RUNS) -> float:
    """Rolling time (s) before the jump that puts its crossing point within ``tolerance_m`` of ``edge_x_m``.

    Args:
        crossing_x_at: rolling time (s) -> the crossing point's x on open ground (m), or None when the
            jump makes none (no takeoff, or paths that never cross; a simulation per call). What happens
            after the landing (a failure there included) does not move the crossing point.
        edge_x_m: The edge, m ahead of the start.
        speed_guess_m_s: The steady run-up speed (omega1 r), m/s: the first step's slope.

    Raises:
        TimingError: the edge is nearer than the jump's crossing without rolling (naming the distance),
            a candidate makes no crossing point, or no rolling time within ``max_runs`` simulations.
    """
    def f(rolling_s: float) -> float:
        x = crossing_x_at(rolling_s)
        if x is None:
            raise TimingError(f"cannot time this jump to an obstacle: rolling {rolling_s:.3f} s before it, "
                              "on open ground it makes no crossing point (no takeoff, or the wheel paths never cross); "
                              "time a jump that takes off on this robot: on the bundled PAW --preset physical-wide "
                              "(or the behaviour preset paw-step70 for a 70 mm box), or --robot paw-light-drive")
        return x - edge_x_m

    lo, f_lo = 0.0, f(0.0)
    if f_lo > tolerance_m:
        raise TimingError(f"obstacle distance_m: {edge_x_m:g} m is too close for this jump; its edge "
                          f"must be at least {edge_x_m + f_lo:.3f} m ahead of the start")
    if f_lo >= -tolerance_m:
        return 0.0
    runs, hi, f_hi = 1, None, None
    x, slope = min(-f_lo / speed_guess_m_s, MAX_ROLLING_S), speed_guess_m_s
    while runs < max_runs:
        fx = f(x)
        runs += 1
        if abs(fx) <= tolerance_m:
            return float(x)
        if fx < 0:
            slope = (fx - f_lo) / (x - lo) if x > lo else slope
            lo, f_lo = x, fx
        else:
            hi, f_hi = x, fx
        if hi is None:                        # no bracket yet: step on with the last slope, at least 5 cm
            slope = slope if slope > 0.1 else speed_guess_m_s
            x = min(lo + max(-f_lo / slope, 0.05 / speed_guess_m_s), MAX_ROLLING_S)
            if lo >= MAX_ROLLING_S:
                break
            continue
        secant = lo - f_lo * (hi - lo) / (f_hi - f_lo)
        margin = 0.1 * (hi - lo)
        x = secant if lo + margin < secant < hi - margin else 0.5 * (lo + hi)
    raise TimingError(f"obstacle distance_m: no rolling time puts this jump's crossing point within "
                      f"{tolerance_m * 1000:.0f} mm of the edge at {edge_x_m:g} m in {max_runs} runs")
