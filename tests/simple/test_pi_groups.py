"""Pi groups (Table 4.6), time scale (eqs. 4.11-4.12) and Buckingham similarity of the simple model."""

import math

import numpy as np
import pytest

from pawjump.simple import TABLE_4_2, TABLE_4_3, SolveOptions, pi_groups, pi_groups_of, solve_stance, time_scale_s


def test_time_scale_is_one_for_the_base_and_matches_the_gravity_group():
    assert time_scale_s(TABLE_4_2.l) == pytest.approx(1.0)
    for l in (0.222, 0.422):
        t = time_scale_s(l)
        assert 9.81 * t**2 / l == pytest.approx(9.81 * 1.0**2 / 0.322)  # eq. 4.11


def test_pi_groups_of_the_base():
    r = solve_stance()
    groups = pi_groups_of(r)
    assert groups.pi_v == pytest.approx(r.takeoff_velocity_m_s / 0.322)
    assert groups.pi_d0 == pytest.approx(0.199 / 0.322)
    assert groups.pi_de == pytest.approx(0.212 / 0.322)
    assert groups.pi_k == pytest.approx(8400 / 15.7)
    assert groups.pi_I == pytest.approx(0.372 / (15.7 * 0.322**2))
    assert groups.pi_g == pytest.approx(9.81 / 0.322)


def test_pi_groups_vectorize():
    out = pi_groups(v_m_s=np.array([1.0, 2.0]), l_m=np.array([0.322, 0.644]), m_kg=15.7, k_n_m=8400.0,
                    I_kg_m2=0.372, d0_m=0.199, d_e_m=0.212)
    assert out["pi_v"][1] == pytest.approx(2.0 * math.sqrt(2.0) / 0.644)


@pytest.mark.parametrize("length_scale,mass_scale", [(0.5, 1.0), (1.4, 0.6), (2.0, 3.0)])
def test_dimensionally_similar_models_share_the_velocity_group(length_scale, mass_scale):
    """Scale lengths by a, masses by b with g fixed: times scale by sqrt(a), so k ~ b/a, I ~ b a^2,
    rates of angle ~ 1/sqrt(a), speeds ~ sqrt(a). Every pi group matches, so must pi_v and the angle."""
    a, b = length_scale, mass_scale
    p, ic = TABLE_4_2, TABLE_4_3
    scaled_p = p.replace(l=p.l * a, d_e=p.d_e * a, m=p.m * b, k=p.k * b / a, I=p.I * b * a * a)
    scaled_ic = ic.replace(d0=ic.d0 * a, d0dot=ic.d0dot * math.sqrt(a), thetadot0=ic.thetadot0 / math.sqrt(a),
                           gammadot0=ic.gammadot0 / math.sqrt(a))
    options = SolveOptions(rtol=1e-10, atol=1e-13)
    base, scaled = solve_stance(p, ic, options=options), solve_stance(scaled_p, scaled_ic, options=options)
    g_base, g_scaled = pi_groups_of(base), pi_groups_of(scaled)
    for name in ("pi_d0", "pi_de", "pi_k", "pi_I", "pi_g"):
        assert getattr(g_scaled, name) == pytest.approx(getattr(g_base, name), rel=1e-12)
    assert g_scaled.pi_v == pytest.approx(g_base.pi_v, rel=1e-7)
    assert scaled.takeoff_angle_rad == pytest.approx(base.takeoff_angle_rad, abs=1e-7)
    assert scaled.takeoff_time_s == pytest.approx(base.takeoff_time_s * math.sqrt(a), rel=1e-7)
    assert scaled.takeoff_event == base.takeoff_event
