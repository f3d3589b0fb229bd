"""Tip-back detection and penalty; the second bundled robot loads and jumps."""

import math
import re
from importlib import resources

import numpy as np
import pytest

from pawjump.robot.design import robot_for_design
from pawjump.optimize.objectives import TipBackPenalty, apply_tipback_penalty
from pawjump.parameters import ACCELERATION_TIME_S, PRESETS
from pawjump.study.record import Evaluation
from pawjump.robot.spec import FIELD_NAMES, RobotSpecError, default_robot, load_robot
from pawjump.metrics.jump import CLEAR_OF_GROUND_M, TIPBACK_MIN_LIFT_S, tip_back_metrics
from pawjump.runs.jump import Scenario, simulate

PAW = default_robot()
RUN_UP = Scenario(duration_s=0.6)   # tip-back happens before the thrust at 0.5 s
DT = 0.0005


def _touch(lifted_s):
    """Wheel normal forces (n, 4) over 0.7 s: rear always loaded, front off inside the given intervals."""
    t = np.arange(int(0.7 / DT)) * DT
    touch = np.full((len(t), 4), 50.0)
    for start, stop in lifted_s:
        touch[(t >= start) & (t < stop), :2] = 0.0
    return t, touch


@pytest.mark.parametrize("lifted, expected", [
    ([], False),
    ([(0.1 + 0.02 * i, 0.104 + 0.02 * i) for i in range(15)], False),        # chatter: 4 ms lifts
    ([(0.30, 0.30 + TIPBACK_MIN_LIFT_S + 0.002)], True),                     # held up 52 ms before tau
    ([(0.46, 0.60)], False),                                                 # only 40 ms of it before tau
    ([(0.52, 0.65)], False),                                                 # after the thrust began
    ([(0.0, 0.045)], False),                                                 # start-up settling
])
def test_tip_back_on_constructed_contact_traces(lifted, expected):
    t, touch = _touch(lifted)
    clearance = np.zeros((len(t), 2))
    m = tip_back_metrics(t, touch, clearance)
    assert m["tipped_back"] is expected and m["front_wheels_lift_before_thrust"] is expected
    if expected:
        assert m["tip_back_time_s"] == pytest.approx(lifted[0][0])
    else:
        assert m["tip_back_time_s"] is None
    assert m["front_lift_longest_s"] <= ACCELERATION_TIME_S


def test_tip_back_of_a_long_legged_short_robot():
    """Legs 0.30 m, hips 0.20 m apart, CoM 0.30 m above the chassis centre, fast run-up: the front wheels
    rise before the thrust and stay up. The CoM is where the unset ipos put it for this design before issue
    9 round 2 (at the leg length); with PAW-light-drive's 0.212 m the front lifts only 1.1 mm for 55 ms,
    with the CoM at the box centre not at all (docs/calibration.md). The test is about the detector.

    On PAW-light-drive (the issue-2 corner, docs/calibration.md): the physical PAW's heavier carriage and
    higher hips change the run-up, and this test is about the detector, not about PAW's values.
    """
    light = load_robot("paw-light-drive")
    short = robot_for_design(light, d=0.30, l=0.20).replace(body_com_height_m=0.30)
    tipped = simulate(PRESETS["optimized"].replace(omega1=70.0), robot=short, scenario=RUN_UP).metrics
    assert tipped["tipped_back"] and 0.1 < tipped["tip_back_time_s"] < 0.3
    assert tipped["front_lift_longest_s"] > 0.1 and tipped["front_clearance_max_m"] > CLEAR_OF_GROUND_M
    paw = simulate(PRESETS["optimized"], robot=light, scenario=RUN_UP).metrics
    assert not paw["tipped_back"] and paw["front_lift_longest_s"] < 0.01 and paw["front_clearance_max_m"] < 0.001


def _record(height, tipped, failed=False):
    return Evaluation(0.0 if failed else height, failed, "x" if failed else None, {"tipped_back": tipped})


def test_tip_back_penalty_multiplies_the_height():
    zero, half = TipBackPenalty(), TipBackPenalty(0.5)
    assert apply_tipback_penalty(_record(0.2, True), zero).height_m == 0.0
    penalized = apply_tipback_penalty(_record(0.2, True), half)
    assert penalized.height_m == pytest.approx(0.1) and penalized.score == pytest.approx(0.1)
    assert penalized.metrics["unpenalized_jump_height_m"] == 0.2 and penalized.metrics["tipback_penalized"] is True
    assert "jump_height_m" not in penalized.metrics and not penalized.failed   # the height is height_m alone
    assert apply_tipback_penalty(_record(0.2, False), zero).height_m == 0.2
    assert apply_tipback_penalty(_record(0.2, True), None).height_m == 0.2
    assert apply_tipback_penalty(_record(0.0, True, failed=True), zero).failed
    with pytest.raises(ValueError, match=r"tipback factor: must be in \[0, 1\), got 1.5"):
        TipBackPenalty(1.5)


def test_second_robot_loads_and_jumps():
    wlq = load_robot("wlq-light")
    assert wlq.name == "WLQ-Light"
    assert wlq.battery_voltage_v == 25.2 and wlq.hip_gear_ratio != PAW.hip_gear_ratio
    assert wlq.total_mass_kg < PAW.total_mass_kg and wlq.leg_length_m > PAW.leg_length_m
    assert wlq.body_inertia_kg_m2 == pytest.approx((0.0696, 0.2496, 0.300), rel=1e-3)   # m/12 box formula
    result = simulate(PRESETS["manual"], robot=wlq)
    assert not result.failed, result.failure_reason
    numbers = [v for v in result.metrics.values() if isinstance(v, float)]
    assert numbers and all(math.isfinite(v) for v in numbers)
    assert result.metrics["takeoff_velocity_m_s"] > 1.0 and not result.metrics["tipped_back"]
    assert np.isfinite(result.trace.data).all()


def test_second_robot_has_a_source_note_on_every_value():
    text = resources.files("pawjump.robots").joinpath("wlq_light.toml").read_text()
    values = [line for line in text.splitlines() if re.match(r"^\w+\s*=", line) and not line.startswith(("name", "provenance"))]
    assert len(values) == len(FIELD_NAMES) - 2   # every field but name and provenance
    missing = [line for line in values if not re.search(r"#\s*(choice|phys|PAW)\b", line)]
    assert missing == []


def test_unknown_robot_name_is_refused(tmp_path):
    with pytest.raises(RobotSpecError, match=r"robot: 'nosuch' is neither a bundled robot \(paw, paw-light-drive, wlq-light\) nor a TOML file"):
        load_robot("nosuch")
