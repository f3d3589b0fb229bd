"""One-at-a-time sweeps and the battery sweep with an injected simulate; the real-model sweep."""

from __future__ import annotations

import dataclasses
import importlib
from types import SimpleNamespace

import numpy as np
import pytest

from pawjump.analysis import AnalysisError, battery_sweep, one_at_a_time
from pawjump.parameters import ParameterError, preset

from .test_failure_modes import trace

OPT = preset("optimized")


def fake_simulate(params, *, robot=None, scenario=None):
    """Height peaks at the optimized t_w and t_r1 (2 m per s of error); far off t_r1 late fails."""
    err = abs(params.t_w - OPT.t_w) + abs(params.t_r1 - OPT.t_r1)
    volts = getattr(robot, "battery_voltage_v", 37.2)
    late = params.t_r1 > OPT.t_r1 + 0.03
    height = 0.0 if late else max(0.166 - 2.0 * err, 0.0) * volts / 37.2
    tr = trace(t_rot=0.76) if late else trace()
    return SimpleNamespace(params=params, jump_height_m=height, failed=height == 0.0,
                           failure_reason="no flight" if height == 0.0 else None, metrics={}, trace=tr)


def test_sweep_adds_the_base_and_peaks_there():
    calls = []

    def sim(params, **kw):
        calls.append(params)
        return fake_simulate(params, **kw)

    res = one_at_a_time({"t_w": [0.68, 0.70, 0.73], "t_r1": [0.58, 0.60, 0.613, 0.65]}, simulate=sim)
    assert len(calls) == 1 + 3 + 3  # the base once, then t_w and t_r1 without their base values
    assert [p.value for p in res.sweep("t_w")] == [0.68, 0.70, OPT.t_w, 0.73]
    peaks = res.peaks().set_index("parameter")
    assert peaks.loc["t_w", "peak_at_base"] and peaks.loc["t_r1", "peak_at_base"]
    late = res.sweep("t_r1")[-1]
    assert late.failed and late.failure_mode == "late_rotation"
    assert all(p.failure_mode is None for p in res.points if not p.failed)
    assert res.base_height_m == pytest.approx(0.166)


def test_sweep_json_layout_matches_the_cli_contract():
    js = one_at_a_time({"omega3": [-20.0, -10.0]}, simulate=fake_simulate).to_json_dict()
    assert set(js) >= {"base", "sweeps"} and js["base"] == OPT.as_dict()
    assert set(js["sweeps"]) == {"omega3"}
    assert set(js["sweeps"]["omega3"][0]) >= {"value", "jump_height_m", "failed", "failure_mode"}


def test_every_set_is_validated_before_anything_is_simulated():
    def never(*a, **k):
        raise AssertionError("simulated before validating")

    with pytest.raises(ParameterError, match="t_r2"):
        one_at_a_time({"t_w": [0.7], "t_r1": [0.80]}, simulate=never)  # t_r1 after t_r2 = 0.747
    with pytest.raises(ParameterError, match="unknown parameter 'omega9'"):
        one_at_a_time({"omega9": [1.0]}, simulate=never)
    with pytest.raises(AnalysisError, match="vary"):
        one_at_a_time({}, simulate=never)
    with pytest.raises(ParameterError, match="preset: unknown 'best'"):
        one_at_a_time({"t_w": [0.7]}, base="best", simulate=never)


@dataclasses.dataclass(frozen=True)
class FakeRobot:
    mass_kg: float = 20.0
    battery_voltage_v: float = 37.2


def test_battery_sweep_replaces_the_robot_voltage():
    res = battery_sweep([36.0, 37.2, 39.0], robot=FakeRobot(), simulate=fake_simulate)
    np.testing.assert_allclose(res.heights_m, [0.166 * 36 / 37.2, 0.166, 0.166 * 39 / 37.2])
    assert list(res.to_df().columns) == ["battery_voltage_v", "jump_height_m", "failed", "failure_reason"]


def test_battery_sweep_guards():
    with pytest.raises(AnalysisError, match="battery_voltage_v"):
        battery_sweep([37.0], robot=SimpleNamespace(battery_voltage_v=37.0), simulate=fake_simulate)
    with pytest.raises(AnalysisError, match=r"battery_voltage_v: must be in \(0, 100\] V, got -1"):
        battery_sweep([-1.0], robot=FakeRobot(), simulate=fake_simulate)
    with pytest.raises(AnalysisError, match="scenario: its battery_voltage_v"):
        battery_sweep([37.0], robot=FakeRobot(), simulate=fake_simulate,
                      scenario=SimpleNamespace(battery_voltage_v=38.0))


# ------------------------------------------------------------------------------------------ real model

@pytest.fixture(scope="module")
def calibrated_simulation():
    """The co-simulation, or a skip saying why it cannot answer this test."""
    try:
        sim = importlib.import_module("pawjump.simulation")
    except ImportError as exc:
        pytest.skip(f"needs the co-simulation: pawjump.simulation is not importable ({exc})")
    if not hasattr(sim, "simulate_many"):
        pytest.skip("needs the co-simulation: pawjump.simulation has no simulate_many")
    return sim


@pytest.mark.xfail(strict=True, reason="encodes the issue-2 calibrated model's sweep (optimized preset 144.4 mm); "
                                       "the physical PAW of issue 9 clears 0 mm there (docs/calibration.md); "
                                       "to be regenerated with docs/analysis.md (issue 9 item 10)")
def test_real_model_sweep_around_the_optimized_preset(calibrated_simulation):
    """What the calibrated model measurably does around Table 5.5 (docs/analysis.md, one-at-a-time).

    Measured (calibrated model, optimized preset 144.4 mm):
    - t_w: the height climbs steeply with t_w (0.70 s: 84 mm, 0.71 s: 110 mm) up to the optimized 0.717 s,
      stays high but lower just after it (0.719-0.73 s: 132-139 mm) and the jump fails (0 mm) by 0.74 s.
      The optimized t_w is the peak of the sweep, at the edge of a cliff.
    - t_r1: the optimized 0.613 s is the highest point, but only as an isolated spike: 0.612 s and
      0.614 s give ~134 mm, and the sweep is a plateau of 130-136 mm from 0.60 to 0.62 s, falling off to
      121 mm at 0.64 s. The spike comes from the height metric (the highest crossing of the front and
      rear wheel paths: near-tangent paths cross or not with sub-millimetre changes), not from a
      physical optimum, so this test checks the spike and the plateau separately rather than claiming a
      smooth peak at 0.613 s.
    """
    res = one_at_a_time({"t_w": [0.70, 0.73, 0.76], "t_r1": [0.60, 0.612, 0.62, 0.65]})
    base = res.base_height_m
    assert not res.base_failed and 0.135 < base < 0.155, base  # calibrated: 144.4 mm
    h = {(p.parameter, round(p.value, 3)): p for p in res.points}
    table = res.to_df()[["parameter", "value", "jump_height_m", "failure_mode"]].to_string()

    peaks = res.peaks().set_index("parameter")
    assert peaks.loc["t_w", "peak_at_base"], table
    assert h["t_w", 0.70].jump_height_m < base - 0.03, table           # steep rise before the optimum
    assert 0.12 < h["t_w", 0.73].jump_height_m < base, table          # still high just after it
    assert h["t_w", 0.76].failed and h["t_w", 0.76].failure_mode, table  # too late: fails, classified

    assert peaks.loc["t_r1", "peak_at_base"], table
    assert h["t_r1", 0.612].jump_height_m < base - 0.005, table       # the optimum is a 1 ms spike...
    plateau = [h["t_r1", v].jump_height_m for v in (0.60, 0.612, 0.62)]
    assert max(plateau) - min(plateau) < 0.01, table                  # ...on a plateau within 10 mm
    assert h["t_r1", 0.65].jump_height_m < min(plateau), table         # late rotation loses height
    assert all(p.failure_mode is None for p in res.points if not p.failed)
