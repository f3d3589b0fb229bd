"""One-at-a-time sweeps and the battery sweep with an injected simulate; the real-model sweep."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pawjump.analysis import AnalysisError, battery_sweep, one_at_a_time
from pawjump.parameters import ParameterError, preset
from pawjump.robot.spec import RobotSpecError, default_robot

from .test_failure_modes import trace

OPT = preset("optimized")
PAW = default_robot()


def fake_result(params, robot):
    """Height peaks at the optimized t_w and t_r1 (2 m per s of error); far off t_r1 late fails."""
    err = abs(params.t_w - OPT.t_w) + abs(params.t_r1 - OPT.t_r1)
    late = params.t_r1 > OPT.t_r1 + 0.03
    height = 0.0 if late else max(0.166 - 2.0 * err, 0.0) * robot.battery_voltage_v / PAW.battery_voltage_v
    tr = trace(t_rot=0.76) if late else trace()
    return SimpleNamespace(params=params, jump_height_m=height, failed=height == 0.0,
                           failure_reason="no flight" if height == 0.0 else None, metrics={}, trace=tr)


def fake_evaluate(param_sets, *, robot, scenario=None):
    """A stand-in evaluator with the signature of ``simulate_with_traces``."""
    return [fake_result(p, robot) for p in param_sets]


def test_sweep_adds_the_base_and_peaks_there():
    calls = []

    def evaluate(param_sets, **kw):
        calls.extend(param_sets)
        return fake_evaluate(param_sets, **kw)

    res = one_at_a_time({"t_w": [0.68, 0.70, 0.73], "t_r1": [0.58, 0.60, 0.613, 0.65]}, evaluate=evaluate)
    assert len(calls) == 1 + 3 + 3  # the base once, then t_w and t_r1 without their base values
    assert [p.value for p in res.sweep("t_w")] == [0.68, 0.70, OPT.t_w, 0.73]
    peaks = res.peaks().set_index("parameter")
    assert peaks.loc["t_w", "peak_at_base"] and peaks.loc["t_r1", "peak_at_base"]
    late = res.sweep("t_r1")[-1]
    assert late.failed and late.failure_mode == "late_rotation"
    assert all(p.failure_mode is None for p in res.points if not p.failed)


def test_sweep_json_layout_matches_the_cli_contract():
    js = one_at_a_time({"omega3": [-20.0, -10.0]}, evaluate=fake_evaluate).to_json_dict()
    assert set(js) >= {"base", "sweeps"} and js["base"] == OPT.as_dict()
    assert set(js["sweeps"]) == {"omega3"}
    assert set(js["sweeps"]["omega3"][0]) >= {"value", "jump_height_m", "failed", "failure_mode"}


def test_every_set_is_validated_before_anything_is_simulated():
    def never(*a, **k):
        raise AssertionError("simulated before validating")

    with pytest.raises(ParameterError, match="t_r2"):
        one_at_a_time({"t_w": [0.7], "t_r1": [0.80]}, evaluate=never)  # t_r1 after t_r2 = 0.747
    with pytest.raises(ParameterError, match="unknown parameter 'omega9'"):
        one_at_a_time({"omega9": [1.0]}, evaluate=never)
    with pytest.raises(AnalysisError, match="vary"):
        one_at_a_time({}, evaluate=never)
    with pytest.raises(ParameterError, match="preset: unknown 'best'"):
        one_at_a_time({"t_w": [0.7]}, base="best", evaluate=never)


def test_battery_sweep_replaces_the_robot_voltage():
    res = battery_sweep([36.0, 37.2, 39.0], robot=PAW, evaluate=fake_evaluate)
    np.testing.assert_allclose(res.heights_m, [0.166 * 36 / 37.2, 0.166, 0.166 * 39 / 37.2])
    assert list(res.to_df().columns) == ["battery_voltage_v", "jump_height_m", "failed", "failure_reason"]


def test_battery_sweep_guards():
    with pytest.raises(RobotSpecError, match="is neither a bundled robot"):
        battery_sweep([37.0], robot="no-such-robot", evaluate=fake_evaluate)
    with pytest.raises(AnalysisError, match=r"battery_voltage_v: must be in \(0, 100\] V, got -1"):
        battery_sweep([-1.0], evaluate=fake_evaluate)
    with pytest.raises(AnalysisError, match="scenario: its battery_voltage_v"):
        battery_sweep([37.0], evaluate=fake_evaluate,
                      scenario=SimpleNamespace(battery_voltage_v=38.0))
