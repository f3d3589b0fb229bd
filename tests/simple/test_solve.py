"""Stance solver: Table 4.2/4.3 defaults, energy balance, events, bad inputs."""

import math

import numpy as np
import pytest

from pawjump.simple import (
    TABLE_4_2,
    TABLE_4_3,
    InitialConditions,
    SimpleModelError,
    SimpleParams,
    SolveOptions,
    solve_stance,
    split_inputs,
)
from pawjump.simple.dynamics import body_heights_m, cg_velocity_m_s, stance_terms


def test_defaults_are_tables_4_2_and_4_3():
    assert TABLE_4_2.as_dict() == {"l": 0.322, "m": 15.7, "k": 8400.0, "I": 0.372, "d_e": 0.212, "g": 9.81}
    assert TABLE_4_3.as_dict() == {"theta0": 1.22, "thetadot0": 5.0, "gamma0": 0.087, "gammadot0": 0.5,
                                   "d0": 0.199, "d0dot": 0.0}


def _takeoff(r):
    return np.array([r.takeoff_time_s, r.takeoff_velocity_m_s, r.takeoff_angle_rad])


def test_default_takeoff():
    """The default stance's takeoff against an independent reference, not one run's digits.

    Reference: the same stance with two other integrators at tight tolerances, DOP853 (explicit
    Runge-Kutta, order 8) at rtol 1e-12 and LSODA (Adams / BDF) at rtol 1e-11. They agree to 1e-10
    (measured 2026-12-22: 0.2293028115 s, 1.509474411 m/s, -0.777847801 rad on both), so the reference's
    uncertainty is taken as 10 times their difference plus 1e-12. The numbers docs/simple_model.md and the
    CLI test print (0.229303 s, 1.509474 m/s, -0.777848 rad) are the reference rounded: each lies within
    half a unit of its last digit (5e-7) of it. The default solve (RK45, rtol 1e-6, atol 1e-9) lies within
    the sum of its steps' error budgets, n_steps (rtol |y| + atol), of the reference (the global error of a
    stance whose errors are not amplified; measured 4.6e-8 s, 3.1e-7 m/s, 1.7e-6 rad against budgets
    of 7e-6, 4.7e-5, 2.4e-5)."""
    r = solve_stance()
    assert r.takeoff_event == "leg_extended" and r.took_off
    dop = solve_stance(options=SolveOptions(method="DOP853", rtol=1e-12, atol=1e-14))
    lsoda = solve_stance(options=SolveOptions(method="LSODA", rtol=1e-11, atol=1e-14))
    assert dop.takeoff_event == lsoda.takeoff_event == "leg_extended"
    reference, spread = _takeoff(dop), np.abs(_takeoff(dop) - _takeoff(lsoda))
    assert np.all(spread < 1e-8)
    uncertainty = 10 * spread + 1e-12
    printed = np.array([0.229303, 1.509474, -0.777848])
    assert np.all(np.abs(printed - reference) <= 5e-7 + uncertainty)
    budget = r.n_steps * (r.options.rtol * np.abs(reference) + r.options.atol) + uncertainty
    assert np.all(np.abs(_takeoff(r) - reference) <= budget), (_takeoff(r) - reference, budget)
    # physical: a descending takeoff (the body vaults over the toe) well inside the stance time limit
    assert not r.upward and r.takeoff_angle_rad < 0.0
    assert 0.0 < r.takeoff_time_s < r.options.t_max_s
    s = r.end_state
    assert s["d_m"] == pytest.approx(TABLE_4_2.d_e, abs=1e-12) and s["ddot_m_s"] > 0.0
    assert r.takeoff_angle_rad == math.atan2(s["vy_m_s"], s["vx_m_s"])
    assert r.takeoff_velocity_m_s == pytest.approx(math.hypot(r.takeoff_vx_m_s, r.takeoff_vy_m_s))
    assert 0.0 < r.min_normal_force_n < TABLE_4_2.m * TABLE_4_2.g * 1.0
    assert r.peak_friction_ratio > 0.0 and r.peak_hip_torque_nm > 0.0

CASES = [
    ("default", {}),
    ("deep compression", {"d0": 0.189}),
    ("normal force takeoff", {"d0": 0.194}),
    ("light stiff", {"m": 10.7, "k": 12400.0, "I": 0.0372}),
    ("long leg", {"d_e": 0.312, "d0": 0.299, "l": 0.422}),
    ("hip sweeping forward", {"thetadot0": -5.0}),
]


@pytest.mark.parametrize("name,overrides", CASES, ids=[c[0] for c in CASES])
def test_energy_balance_default_tolerances(name, overrides):
    r = solve_stance(*split_inputs(overrides))
    assert r.took_off
    assert r.energy_balance_relative < 1e-4, (name, r.energy_balance_error_j)
    assert abs(r.hip_work_j) > 0.1  # the hip does real work; the balance is not trivially zero


def test_energy_is_conserved_with_the_hip_locked():
    r = solve_stance(initial=TABLE_4_3.replace(thetadot0=0.0), options=SolveOptions(rtol=1e-9, atol=1e-12))
    assert r.hip_work_j == 0.0
    total = r.delta_kinetic_j + r.delta_gravity_j + r.delta_spring_j
    assert abs(total) < 1e-6 * abs(r.delta_kinetic_j)


def test_hip_work_matches_torque_integral():
    r = solve_stance(options=SolveOptions(rtol=1e-10, atol=1e-12))
    g, gd, d, dd, _ = r.states
    tau = stance_terms(r.t_s, g, gd, d, dd, TABLE_4_3.theta0, TABLE_4_3.thetadot0, TABLE_4_2, xp=np).hip_torque_nm
    power = tau * TABLE_4_3.thetadot0
    trapezoid = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(r.t_s)))
    assert trapezoid == pytest.approx(r.hip_work_j, rel=2e-3)


def test_normal_force_event_is_directed_and_exact():
    params, initial = split_inputs({"d0": 0.194})
    r = solve_stance(params, initial)
    assert r.takeoff_event == "normal_force_zero" and r.took_off
    g, gd, d, dd, _ = r.states
    normal = stance_terms(r.t_s, g, gd, d, dd, initial.theta0, initial.thetadot0, params, xp=np).normal_force_n
    assert abs(normal[-1]) < 1e-6 * params.m * params.g
    assert np.all(normal[:-1] > 0.0) and normal[-2] > normal[-1]
    assert r.end_state["d_m"] < params.d_e
    # the friction ratio needed is taken while the toe carries >= 5 % of the weight (it diverges as N -> 0)
    friction = stance_terms(r.t_s, g, gd, d, dd, initial.theta0, initial.thetadot0, params, xp=np).friction_force_n
    loaded = normal >= 0.05 * params.m * params.g
    assert r.peak_friction_ratio == pytest.approx(np.max(np.abs(friction[loaded] / normal[loaded])))
    assert math.isfinite(r.peak_friction_ratio) and r.peak_friction_ratio < 50.0


def test_front_strike_is_not_a_takeoff():
    r = solve_stance(initial=TABLE_4_3.replace(thetadot0=0.0, gammadot0=-2.0))
    assert r.takeoff_event == "front_strike" and not r.took_off
    assert math.isnan(r.takeoff_velocity_m_s) and math.isnan(r.takeoff_angle_rad)
    hip, front = body_heights_m(r.end_time_s, r.end_state["gamma_rad"], r.end_state["d_m"], 1.22, 0.0, TABLE_4_2)
    assert abs(front) < 1e-9 and hip > 0.0


def test_hip_strike():
    r = solve_stance(initial=TABLE_4_3.replace(theta0=0.4, thetadot0=0.0, gammadot0=0.0))
    assert r.takeoff_event == "hip_strike" and not r.took_off
    assert abs(r.end_state["d_m"] * math.sin(r.end_state["theta_rad"] - r.end_state["gamma_rad"])) < 1e-9


def test_time_limit_ends_a_stance_that_never_takes_off():
    r = solve_stance(options=SolveOptions(t_max_s=0.05))
    assert r.takeoff_event == "time_limit" and not r.took_off
    assert r.end_time_s == pytest.approx(0.05)
    assert r.to_dict()["takeoff_velocity_m_s"] is None


def test_immediate_takeoff_when_already_extended_and_lengthening():
    r = solve_stance(initial=TABLE_4_3.replace(d0=TABLE_4_2.d_e, d0dot=0.1))
    assert r.takeoff_event == "leg_extended" and r.takeoff_time_s == 0.0
    vx, vy = cg_velocity_m_s(0.0, 0.087, 0.5, 0.212, 0.1, 1.22, 5.0, TABLE_4_2, math)
    assert r.takeoff_velocity_m_s == pytest.approx(math.hypot(vx, vy))


def test_methods_agree():
    base = solve_stance(options=SolveOptions(rtol=1e-9, atol=1e-12))
    for method in ("DOP853", "Radau"):
        other = solve_stance(options=SolveOptions(method=method, rtol=1e-9, atol=1e-12))
        assert other.takeoff_velocity_m_s == pytest.approx(base.takeoff_velocity_m_s, rel=1e-6)
        assert other.takeoff_angle_rad == pytest.approx(base.takeoff_angle_rad, abs=1e-6)


@pytest.mark.parametrize("name", ["l", "m", "k", "I", "d_e"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_non_positive_parameters_are_rejected(name, value):
    with pytest.raises(SimpleModelError, match=rf"^{name}: must be > 0"):
        SimpleParams(**{name: value})


@pytest.mark.parametrize("name", ["l", "k", "d_e", "theta0", "gammadot0", "d0", "d0dot"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_are_rejected(name, value):
    with pytest.raises(SimpleModelError, match=rf"^{name}: must be finite"):
        split_inputs({name: value})


def test_d0_above_d_e_is_rejected():
    with pytest.raises(SimpleModelError, match=r"^d0: must be in \(0, d_e = 0.212\] m, got 0.25"):
        split_inputs({"d0": 0.25})
    with pytest.raises(SimpleModelError, match="d0"):
        solve_stance(TABLE_4_2.replace(d_e=0.15), TABLE_4_3)


def test_other_bad_inputs():
    with pytest.raises(SimpleModelError, match="unknown input 'mass'"):
        split_inputs({"mass": 3.0})
    with pytest.raises(SimpleModelError, match="m: expected a number"):
        SimpleParams(m="heavy")
    with pytest.raises(SimpleModelError, match="d0: must be > 0"):
        InitialConditions(d0=0.0)
    with pytest.raises(SimpleModelError, match="rtol: must be a finite number > 0"):
        SolveOptions(rtol=0.0)
    with pytest.raises(SimpleModelError, match="method: must be one of"):
        SolveOptions(method="Euler")
    with pytest.raises(SimpleModelError, match="theta0/gamma0/d0: the body's hip starts at or below the ground"):
        solve_stance(initial=TABLE_4_3.replace(theta0=0.0, gamma0=0.2))
    assert isinstance(SimpleModelError("x"), ValueError)


def test_results_are_frozen_and_deterministic():
    a, b = solve_stance(), solve_stance()
    assert a == b
    with pytest.raises(AttributeError):
        a.takeoff_event = "x"  # type: ignore[misc]
