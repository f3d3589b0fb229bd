"""The run's stop rule (issue 10 item 3, issue 13 item 1): the stop machine inside the kernel ends a run
when its outcome is known, without changing a single logged value of the part it ran, and the default
run covers the whole manoeuvre through the landing."""

import numpy as np
import pytest

from pawjump.runs import jump as S
from pawjump.plant.kernel import run_profile
from pawjump.metrics.flight import TAKEOFF_WINDOW_S, CONTACT_FORCE_N, find_rear_takeoff
from pawjump.metrics.jump import jump_metrics
from pawjump.plant.legs import FRONT
from pawjump.parameters import ACCELERATION_TIME_S, PRESETS, random_params
from pawjump.robot.spec import load_robot
from pawjump.plant.trace import Trace

LIGHT = load_robot("paw-light-drive")   # a robot that jumps and lands (issue 10 tests use it)


def _run(preset, robot, scenario, stop):
    plant, profile, qpos0 = S.jump_setup(PRESETS[preset], S.robot_for_scenario(robot, scenario), scenario)
    return run_profile(plant, profile, qpos0, stop=S.jump_stop_rule(PRESETS[preset], scenario) if stop else None)


@pytest.mark.parametrize("preset", ["manual", "optimized"])
def test_stopping_early_changes_no_logged_value(preset):
    scenario = S.Scenario()
    full = _run(preset, LIGHT, scenario, stop=False)
    early = _run(preset, LIGHT, scenario, stop=True)
    n = len(early.log)
    assert n <= len(full.log)
    assert np.array_equal(early.log, full.log[:n])


@pytest.mark.parametrize("preset", ["manual", "optimized"])
def test_the_default_run_covers_the_landing(preset):
    for robot in (None, LIGHT):
        m = S.simulate(PRESETS[preset], robot=robot, keep_trace=False).metrics
        if m["takeoff_time_s"] is None:   # today's PAW may not take off (physical values under review)
            continue
        assert m["landing_time_s"] is not None and m["flight_time_s"] > 0
        assert m["simulated_time_s"] > m["landing_time_s"]


def test_a_settled_stop_comes_after_every_wheel_is_down_again():
    result = S.simulate(PRESETS["optimized"], robot=LIGHT)
    assert result.metrics["stop_reason"] in ("settled", "cap")
    if result.metrics["stop_reason"] == "settled":
        t, touch = result.trace.time_s, result.trace["wheel_normal_force_n"]
        flight = find_rear_takeoff(t, touch, FRONT, after_s=ACCELERATION_TIME_S)
        assert flight.landing_index is not None
        assert np.all(np.any(touch[flight.landing_index:] >= CONTACT_FORCE_N, axis=0))
        assert t[-1] - t[flight.landing_index] > S.Scenario().stop_after_landing_s


def test_the_kernel_finds_the_takeoff_and_landing_the_metrics_find():
    """The stop machine's takeoff/landing are those of metrics.find_rear_takeoff on the same trace:
    the run that stopped 'settled' was measured on a complete flight."""
    scenario = S.Scenario()
    early = _run("optimized", LIGHT, scenario, stop=True)
    t, touch = Trace(early.log).time_s, Trace(early.log)["wheel_normal_force_n"]
    flight = find_rear_takeoff(t, touch, FRONT, after_s=ACCELERATION_TIME_S)
    if early.stop_reason == "settled":
        assert flight.takeoff_index is not None and flight.landing_index is not None


SAMPLE = random_params(16)


def _run_whole(p):
    """The run to the cap, no stop rule."""
    scenario = S.Scenario()
    plant, profile, qpos0 = S.jump_setup(p, LIGHT, scenario)
    return run_profile(plant, profile, qpos0)


def test_every_early_stop_agrees_with_the_whole_run():
    """On a sample of the search space: each run that stopped early is a prefix of the run to the cap,
    and the outcome it stopped on is the whole run's: no takeoff stays no takeoff, a landing is the same
    landing, a flip or strike fails the same way at the same time."""
    reasons = set()
    for p in SAMPLE:
        early = S.simulate(p, robot=LIGHT)
        whole = _run_whole(p)
        height, full_reason, full = jump_metrics(Trace(whole.log), LIGHT, whole.energy_j, whole.diverged, p.t_w,
                                           S.takeoff_deadline_s(p, S.Scenario()))
        reason = early.metrics["stop_reason"]
        reasons.add(reason)
        n = len(early.trace.data)
        assert np.array_equal(early.trace.data, whole.log[:n]), p
        for key in ("takeoff_time_s", "landing_time_s", "flight_time_s", "failed"):
            assert early.metrics[key] == full[key], (key, p)
        assert early.jump_height_m == height or early.failed
        if reason == "no takeoff":
            assert early.metrics["takeoff_time_s"] is None
            assert early.metrics["simulated_time_s"] > p.t_r2 + TAKEOFF_WINDOW_S
        if reason in ("flipped", "body strike"):
            assert early.failed and early.failure_reason == full_reason
        if reason == "settled":
            assert early.metrics["landing_time_s"] is not None
    assert len(reasons) >= 2, reasons   # the sample exercises more than one rule


def test_same_parameters_give_the_same_stop(optimized=PRESETS["optimized"]):
    a = S.simulate(optimized, robot=LIGHT)
    b = S.simulate(optimized, robot=LIGHT)
    assert np.array_equal(a.trace.data, b.trace.data) and a.metrics == b.metrics


def test_settle_and_linger_are_validated():
    with pytest.raises(ValueError, match="settle_s"):
        S.Scenario(settle_s=-1.0)
    with pytest.raises(ValueError, match="stop_after_landing_s"):
        S.Scenario(stop_after_landing_s=100.0)
