"""Hip belt identification (thesis section 2.4.5, eqs. 2.31-2.33): the fit on synthetic damped-oscillator
traces with known K, C, I; the simulated clamped test on PAW with robot overrides; the CLI."""

from __future__ import annotations

import json
import math
import re
from importlib import resources

import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.analysis.belt import (BeltFitError, damping_from_ratio, damping_ratio, damping_ratio_from_decrement,
                                   fit_belt_trace)
from pawjump.analysis.belt_sim import identify_belt_in_simulation
from pawjump.runs.belt_rig import BeltTestParams
from pawjump.cli import app
from pawjump.robot.spec import default_robot

runner = CliRunner()
PHYSICAL_ROTOR_KG_M2 = 7.7e-6   # a ~150 W motor's rotor: reflects ~0.074 kg m^2 through PAW's 98:1 drive


def synthetic_trace(k: float, c: float, i: float, *, ramp_nm_s: float = 50.0, peak_nm: float = 20.0,
                    ring_s: float = 0.8, dt: float = 5e-4, at_rest: bool = False, noise_rad: float = 0.0, seed: int = 0):
    """I x'' + C x' + K x = tau(t): tau ramps at ramp_nm_s to peak_nm, then drops to zero (motor off).

    The ramp starts on its steady solution x = (tau - C r / K) / K (no start-up transient), so the exact
    response is closed form; ``at_rest`` releases from x = peak / K at rest instead (the simulated test).
    """
    t_ramp = peak_nm / ramp_nm_s
    t1 = np.arange(0.0, t_ramp, dt)
    tau1 = ramp_nm_s * t1
    x1 = (tau1 - c * ramp_nm_s / k) / k
    if at_rest:
        x0, v0 = peak_nm / k, 0.0
    else:
        x0, v0 = (peak_nm - c * ramp_nm_s / k) / k, ramp_nm_s / k
    wn = math.sqrt(k / i)
    zeta = c / (2.0 * math.sqrt(k * i))
    sigma, wd = zeta * wn, wn * math.sqrt(1.0 - zeta ** 2) if zeta < 1 else 0.0
    s = np.arange(0.0, ring_s, dt)
    if zeta < 1:
        x2 = np.exp(-sigma * s) * (x0 * np.cos(wd * s) + (v0 + sigma * x0) / wd * np.sin(wd * s))
    else:   # overdamped: two real roots
        r1, r2 = -wn * (zeta - math.sqrt(zeta ** 2 - 1)), -wn * (zeta + math.sqrt(zeta ** 2 - 1))
        b = (v0 - r1 * x0) / (r2 - r1)
        x2 = (x0 - b) * np.exp(r1 * s) + b * np.exp(r2 * s)
    time_s = np.concatenate([t1, t_ramp + s])
    angle = np.concatenate([x1, x2])
    angle = angle + np.random.default_rng(seed).normal(0.0, noise_rad, angle.shape) if noise_rad else angle
    return time_s, np.concatenate([tau1, np.zeros_like(s)]), angle


@pytest.mark.parametrize("k,c,i,at_rest,noise", [
    (215.0, 2.34, 0.074, False, 0.0),        # PAW's belt on a physical rotor: zeta 0.29
    (215.0, 2.34, 0.074, True, 0.0),
    (400.0, 1.5, 0.02, False, 0.0),          # stiffer, lighter, zeta 0.27
    (120.0, 4.0, 0.12, True, 2e-6),          # zeta 0.53 with encoder-like noise
])
def test_fit_recovers_a_known_damped_oscillator(k, c, i, at_rest, noise):
    t, tau, x = synthetic_trace(k, c, i, at_rest=at_rest, noise_rad=noise)
    fit = fit_belt_trace(t, tau, x, i)
    assert fit.k_belt_nm_rad == pytest.approx(k, rel=0.01)
    assert fit.zeta == pytest.approx(damping_ratio(k, c, i), rel=0.01)
    assert fit.c_belt_nm_s_rad == pytest.approx(c, rel=0.01)
    zeta = damping_ratio(k, c, i)
    assert fit.period_s == pytest.approx(2 * math.pi / math.sqrt(k / i) / math.sqrt(1 - zeta ** 2), rel=0.01)
    assert fit.i_belt_from_period_kg_m2 == pytest.approx(i, rel=0.01)
    assert fit.a1_rad > fit.a2_rad > 0
    assert fit.a1_rad / fit.a2_rad == pytest.approx(math.exp(2 * math.pi * zeta / math.sqrt(1 - zeta ** 2)), rel=0.01)


def test_the_fit_is_the_thesis_equations():
    assert damping_ratio_from_decrement(2.0, 1.0) == pytest.approx(math.log(2) / math.sqrt(math.log(2) ** 2 + 4 * math.pi ** 2))
    assert damping_from_ratio(0.3, 215.0, 0.074) == pytest.approx(2 * 0.3 * math.sqrt(215 * 0.074))
    assert damping_ratio(215.0, damping_from_ratio(0.3, 215.0, 0.074), 0.074) == pytest.approx(0.3)


def test_an_overdamped_trace_has_no_second_peak():
    t, tau, x = synthetic_trace(215.0, 2.34, 9.7e-4)   # zeta 2.56: the calibrated PAW of issue 9
    with pytest.raises(BeltFitError, match="no second peak.*overdamped"):
        fit_belt_trace(t, tau, x, 9.7e-4)


def test_a_trace_without_switch_off_is_refused():
    t, tau, x = synthetic_trace(215.0, 2.34, 0.074)
    with pytest.raises(BeltFitError, match="no switch-off"):
        fit_belt_trace(t, np.abs(tau) + 5.0, x, 0.074)


def test_simulated_belt_test_on_paw_with_a_physical_rotor():
    """The belt alone (gearbox loss off): the test gives back the robot's own K, C and zeta."""
    paw = default_robot().replace(hip_rotor_inertia_kg_m2=PHYSICAL_ROTOR_KG_M2)
    ident = identify_belt_in_simulation(paw, BeltTestParams(gearbox_loss=False))
    mean = ident.mean()
    assert mean["k_belt_nm_rad"] == pytest.approx(paw.belt_stiffness_nm_rad, rel=0.05)
    assert mean["c_belt_nm_s_rad"] == pytest.approx(paw.belt_damping_nm_s_rad, rel=0.10)
    assert 0.0 < mean["zeta"] < 1.0 and all(f.a1_rad > f.a2_rad > 0 for f in ident.fits)
    assert mean["zeta"] == pytest.approx(ident.robot_belt["zeta"], rel=0.05)
    assert ident.robot_belt["i_belt_kg_m2"] == pytest.approx(PHYSICAL_ROTOR_KG_M2 * paw.hip_reduction ** 2, rel=0.01)
    assert ident.clamped_leg_motion_rad < 1e-3 * np.abs(ident.shaft_angle_rad).max()   # the clamps hold


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="with the bundled 1.5 N m gearbox Coulomb loss on the shafts (as the "
                   "thesis's real test had) the two-peak decrement reads C = 4.88 N m s/rad (zeta 0.61), 2.1x the "
                   "2.34 of Table 2.2: the Coulomb loss nearly stops the second peak (A2 0.0007 rad vs 0.014 "
                   "without); see docs/calibration.md")
def test_simulated_belt_test_with_the_gearbox_loss_gives_back_table_2_2():
    mean = identify_belt_in_simulation(default_robot()).mean()
    assert mean["k_belt_nm_rad"] == pytest.approx(215.0, rel=0.05)
    assert mean["c_belt_nm_s_rad"] == pytest.approx(2.34, rel=0.10)


def test_gearbox_coulomb_loss_reads_as_extra_belt_damping():
    """A Coulomb loss shortens the ring-down: eq. 2.33 lumps it into C (the thesis measured the belt so)."""
    with_loss = identify_belt_in_simulation(default_robot()).mean()
    alone = identify_belt_in_simulation(default_robot(), BeltTestParams(gearbox_loss=False)).mean()
    assert with_loss["k_belt_nm_rad"] == pytest.approx(alone["k_belt_nm_rad"], rel=0.02)
    assert with_loss["c_belt_nm_s_rad"] > 1.5 * alone["c_belt_nm_s_rad"]
    assert 0.0 < with_loss["zeta"] < 1.0


def test_simulated_belt_test_follows_the_robot_belt():
    robot = default_robot().replace(hip_rotor_inertia_kg_m2=4e-6, belt_stiffness_nm_rad=320.0,
                                    belt_damping_nm_s_rad=1.6)
    mean = identify_belt_in_simulation(robot, BeltTestParams(gearbox_loss=False)).mean()
    assert mean["k_belt_nm_rad"] == pytest.approx(320.0, rel=0.05)
    assert mean["c_belt_nm_s_rad"] == pytest.approx(1.6, rel=0.10)


def test_simulated_belt_test_on_an_overdamped_shaft_says_so():
    robot = default_robot().replace(hip_rotor_inertia_kg_m2=1e-7)   # reflects 1e-3 kg m^2: zeta ~2.5
    with pytest.raises(BeltFitError, match=r"no second peak.*zeta = 2\.\d"):
        identify_belt_in_simulation(robot, BeltTestParams(gearbox_loss=False))


def _robot_file(tmp_path, rotor_kg_m2: float):
    text = resources.files("pawjump.robots").joinpath("paw.toml").read_text()
    text, n = re.subn(r"(?m)^(\s*hip_rotor_inertia_kg_m2\s*=\s*)[^#\n]+", rf"\g<1>{rotor_kg_m2!r}  ", text)
    assert n == 1
    path = tmp_path / "paw_rotor.toml"
    path.write_text(text)
    return path


def test_cli_json_keys_figures_and_trace_round_trip(tmp_path):
    robot = _robot_file(tmp_path, PHYSICAL_ROTOR_KG_M2)
    csv = tmp_path / "hip.csv"
    r = runner.invoke(app, ["identify-belt", "--robot", str(robot), "--json", "--plot", str(tmp_path / "fig"),
                            "--save-trace", str(csv)])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert {"k_belt_nm_rad", "zeta", "c_belt_nm_s_rad", "i_belt_kg_m2", "a1_rad", "a2_rad", "period_s"} <= set(data)
    assert len(data["hips"]) == 4 and data["a1_rad"] > data["a2_rad"] > 0
    assert all((tmp_path / "fig" / name).stat().st_size > 1000 for name in
               ("belt_stretch_fig2_7.png", "belt_ring_down_fig2_8.png"))
    assert [ln.split(":")[0] for ln in r.stderr.splitlines() if ln.startswith("wrote ")] == [
        f"wrote {tmp_path / 'fig' / name}" for name in ("belt_stretch_fig2_7.png", "belt_ring_down_fig2_8.png")]
    r = runner.invoke(app, ["identify-belt", "--robot", str(robot), "--trace", str(csv), "--json"])
    assert r.exit_code == 0, r.output
    measured = json.loads(r.stdout)
    assert measured["k_belt_nm_rad"] == pytest.approx(data["hips"][0]["k_belt_nm_rad"], rel=1e-4)
    assert measured["c_belt_nm_s_rad"] == pytest.approx(data["hips"][0]["c_belt_nm_s_rad"], rel=1e-4)


def test_cli_overdamped_is_a_one_line_error(tmp_path):
    r = runner.invoke(app, ["identify-belt", "--robot", str(_robot_file(tmp_path, 1e-7)), "--no-gearbox-loss"])
    assert r.exit_code == 2
    assert "no second peak" in r.output and "zeta =" in r.output
    assert "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1


def test_cli_trace_missing_column(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,torque_nm\n0,1\n")
    r = runner.invoke(app, ["identify-belt", "--trace", str(bad)])
    assert r.exit_code == 2 and "missing column(s) shaft_angle_rad" in r.output
