"""Closed-form dynamics: against the sympy derivation, a Newton-Euler reference and static equilibrium."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from pawjump.simple import TABLE_4_2, TABLE_4_3, SolveOptions, solve_stance
from pawjump.simple.dynamics import (
    cg_position_m,
    cg_velocity_m_s,
    newton_euler_terms,
    stance_terms,
)

THETA0, THETADOT0 = TABLE_4_3.theta0, TABLE_4_3.thetadot0


def random_states(n, seed=1):
    rng = np.random.default_rng(seed)
    return np.column_stack([
        rng.uniform(0.0, 0.3, n),      # t [s]
        rng.uniform(-0.6, 0.6, n),     # gamma [rad]
        rng.uniform(-4.0, 4.0, n),     # gamma' [rad/s]
        rng.uniform(0.12, 0.23, n),    # d [m] (some beyond d_e = 0.212: spring off)
        rng.uniform(-1.5, 1.5, n),     # d' [m/s]
    ])


@pytest.mark.parametrize("params", [TABLE_4_2, TABLE_4_2.replace(l=0.42, m=10.7, I=0.0372, k=12400.0)])
def test_newton_euler_agrees_with_lagrangian(params):
    for t, g, gd, d, dd in random_states(40):
        lag = np.array(stance_terms(t, g, gd, d, dd, THETA0, THETADOT0, params))
        ne = np.array(newton_euler_terms(t, g, gd, d, dd, THETA0, THETADOT0, params))
        np.testing.assert_allclose(lag, ne, rtol=1e-9, atol=1e-9 * params.m * params.g)


def test_vectorized_terms_match_scalar():
    states = random_states(25)
    vec = stance_terms(*states.T, THETA0, THETADOT0, TABLE_4_2, xp=np)
    for i, (t, g, gd, d, dd) in enumerate(states):
        scalar = stance_terms(t, g, gd, d, dd, THETA0, THETADOT0, TABLE_4_2)
        np.testing.assert_allclose([v[i] for v in vec], scalar, rtol=1e-12, atol=1e-12)


def test_closed_form_matches_sympy_derivation():
    sp = pytest.importorskip("sympy", reason="sympy (test extra) derives the reference equations")
    from pawjump.simple.derivation import derive

    ref = derive()
    s = ref["symbols"]
    p = TABLE_4_2
    for t, g, gd, d, dd in random_states(8, seed=7):
        th = THETA0 + THETADOT0 * t
        values = {s["G"]: g, s["Gd"]: gd, s["D"]: d, s["Dd"]: dd, s["TH"]: th, s["THd"]: THETADOT0,
                  s["l"]: p.l, s["m"]: p.m, s["k"]: p.k, s["I"]: p.I, s["d_e"]: p.d_e, s["g"]: p.g}
        M = np.array(ref["M"].subs(values), dtype=float)
        f = np.array([fi.subs(values) for fi in ref["f"]], dtype=float)
        if d >= p.d_e:  # the derivation keeps the spring on; the model switches it off beyond d_e
            f[1] -= p.k * (p.d_e - d) / p.m
        gdd, ddd = np.linalg.solve(M, f)
        values.update({s["Gdd"]: gdd, s["Ddd"]: ddd})
        terms = stance_terms(t, g, gd, d, dd, THETA0, THETADOT0, p)
        expected = [gdd, ddd, float(ref["x_ddot"].subs(values)), float(ref["y_ddot"].subs(values)),
                    float(ref["hip_torque"].subs(values))]
        got = [terms.gamma_ddot, terms.d_ddot, terms.x_ddot, terms.y_ddot, terms.hip_torque_nm]
        np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-10)
    assert sp is not None


def test_velocity_is_derivative_of_position():
    p, h = TABLE_4_2, 1e-6
    for t, g, gd, d, dd in random_states(10):
        x1, y1 = cg_position_m(t + h, g + gd * h, d + dd * h, THETA0, THETADOT0, p)
        x0, y0 = cg_position_m(t - h, g - gd * h, d - dd * h, THETA0, THETADOT0, p)
        vx, vy = cg_velocity_m_s(t, g, gd, d, dd, THETA0, THETADOT0, p)
        np.testing.assert_allclose([(x1 - x0) / (2 * h), (y1 - y0) / (2 * h)], [vx, vy], rtol=1e-6, atol=1e-8)


def equilibrium_initial(gamma0=0.1):
    """CG above the toe, leg at rest, spring carrying the weight: d cos(phi) = l/2 cos(gamma),
    mg sin(phi) = k (d_e - d) with phi = theta - gamma."""
    p = TABLE_4_2

    def residual(d):
        phi = math.acos(0.5 * p.l * math.cos(gamma0) / d)
        return p.m * p.g * math.sin(phi) - p.k * (p.d_e - d)

    d = brentq(residual, 0.5 * p.l * math.cos(gamma0) + 1e-9, p.d_e)
    phi = math.acos(0.5 * p.l * math.cos(gamma0) / d)
    return TABLE_4_3.replace(theta0=phi + gamma0, thetadot0=0.0, gamma0=gamma0, gammadot0=0.0, d0=d, d0dot=0.0)


def test_static_equilibrium_has_zero_acceleration_and_carries_the_weight():
    ic = equilibrium_initial()
    terms = stance_terms(0.0, ic.gamma0, 0.0, ic.d0, 0.0, ic.theta0, 0.0, TABLE_4_2)
    assert abs(terms.gamma_ddot) < 1e-9 and abs(terms.d_ddot) < 1e-9
    assert terms.normal_force_n == pytest.approx(TABLE_4_2.m * TABLE_4_2.g, rel=1e-12)
    assert abs(terms.friction_force_n) < 1e-9


def test_static_equilibrium_stays_put():
    ic = equilibrium_initial()
    result = solve_stance(TABLE_4_2, ic, options=SolveOptions(t_max_s=0.3))
    assert result.takeoff_event == "time_limit" and not result.took_off
    gamma, gamma_dot, d, d_dot, work = result.states
    assert np.max(np.abs(gamma - ic.gamma0)) < 1e-8
    assert np.max(np.abs(d - ic.d0)) < 1e-8
    assert np.max(np.abs(gamma_dot)) < 1e-7 and np.max(np.abs(d_dot)) < 1e-7
    assert result.hip_work_j == 0.0
    assert result.min_normal_force_n == pytest.approx(TABLE_4_2.m * TABLE_4_2.g, rel=1e-6)


def test_newton_euler_trajectory_gives_the_same_takeoff():
    p, ic = TABLE_4_2, TABLE_4_3

    def rhs(t, y):
        terms = newton_euler_terms(t, y[0], y[1], y[2], y[3], ic.theta0, ic.thetadot0, p)
        return [y[1], terms.gamma_ddot, y[3], terms.d_ddot]

    def extended(t, y):
        return y[2] - p.d_e

    extended.terminal, extended.direction = True, 1.0
    y0 = [ic.gamma0, ic.gammadot0, ic.d0, ic.d0dot]
    sol = solve_ivp(rhs, (0, 1), y0, rtol=1e-10, atol=1e-12, events=extended)
    g, gd, d, dd = sol.y[:, -1]
    vx, vy = cg_velocity_m_s(sol.t[-1], g, gd, d, dd, ic.theta0, ic.thetadot0, p)
    lag = solve_stance(p, ic, options=SolveOptions(rtol=1e-10, atol=1e-12))
    assert lag.takeoff_event == "leg_extended"
    assert lag.takeoff_time_s == pytest.approx(sol.t[-1], rel=1e-7)
    assert lag.takeoff_velocity_m_s == pytest.approx(math.hypot(vx, vy), rel=1e-7)
    assert lag.takeoff_angle_rad == pytest.approx(math.atan2(vy, vx), abs=1e-7)
