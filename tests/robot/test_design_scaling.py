"""Design variables d, l, k, m: scaling of the robot, the PAW design point, bad designs refused by hand."""

import math

import numpy as np
import pytest

from pawjump.robot.design import (DESIGN_NAMES, DesignError, design_bounds, design_of, robot_for_design,
                            scaled_body_inertia)
from pawjump.plant.model import build_plant
from pawjump.parameters import PRESETS
from pawjump.robot.spec import default_robot, load_robot
from pawjump.runs.jump import Scenario, simulate

PAW = default_robot()
SHORT = Scenario(duration_s=0.8)


def _box_inertia(mass_kg, length_m, width_m, height_m):
    """[roll, pitch, yaw] of a uniform box (x length, y width, z height)."""
    return np.array([width_m ** 2 + height_m ** 2, length_m ** 2 + height_m ** 2, length_m ** 2 + width_m ** 2]) * mass_kg / 12


def test_design_of_paw_is_table_2_2():
    assert design_of(PAW) == {"d": 0.212, "l": 0.322, "k": 4200.0, "m": 15.7}
    bounds = design_bounds(PAW)
    assert list(bounds) == list(DESIGN_NAMES)
    assert all(lo < design_of(PAW)[n] < hi for n, (lo, hi) in bounds.items())


def test_mass_scales_every_inertia_axis_linearly():
    heavy = robot_for_design(PAW, m=2 * PAW.body_mass_kg)
    assert heavy.body_mass_kg == pytest.approx(31.4)
    assert heavy.body_inertia_kg_m2 == pytest.approx(tuple(2 * np.array(PAW.body_inertia_kg_m2)), rel=1e-12)
    assert heavy.total_mass_kg == pytest.approx(PAW.total_mass_kg + PAW.body_mass_kg)
    assert heavy.body_length_m == PAW.body_length_m and heavy.leg_mass_kg == PAW.leg_mass_kg


def test_length_scales_like_a_stretched_box():
    """Stretching along x: roll unchanged, pitch and yaw by the box formula's ratio (exact for a box)."""
    s = 1.5
    long = robot_for_design(PAW, l=s * PAW.hip_separation_m)
    assert long.hip_separation_m == pytest.approx(0.483)
    assert long.body_length_m == pytest.approx(s * PAW.body_length_m)
    w = 0.5 * (PAW.body_front_width_m + PAW.body_rear_width_m)
    ratio = (_box_inertia(1.0, s * PAW.body_length_m, w, PAW.body_height_m)
             / _box_inertia(1.0, PAW.body_length_m, w, PAW.body_height_m))
    assert np.array(long.body_inertia_kg_m2) == pytest.approx(np.array(PAW.body_inertia_kg_m2) * ratio, rel=1e-12)


def test_mass_and_length_together_and_back():
    scaled = scaled_body_inertia(PAW, length_scale=0.8, mass_kg=10.0)
    other = robot_for_design(PAW, l=0.8 * PAW.hip_separation_m, m=10.0)
    assert other.body_inertia_kg_m2 == pytest.approx(scaled, rel=1e-12)
    back = robot_for_design(other, l=PAW.hip_separation_m, m=PAW.body_mass_kg)
    assert back.body_inertia_kg_m2 == pytest.approx(PAW.body_inertia_kg_m2, rel=1e-9)
    assert back.body_length_m == pytest.approx(PAW.body_length_m, rel=1e-12)


def test_leg_length_and_stiffness_change_only_their_fields():
    robot = robot_for_design(PAW, d=0.30, k=6000.0)
    assert robot.leg_length_m == 0.30 and robot.leg_stiffness_n_m == 6000.0
    changed = {f for f in robot.__dataclass_fields__ if getattr(robot, f) != getattr(PAW, f)}
    assert changed == {"leg_length_m", "leg_stiffness_n_m"}
    plant = build_plant(robot)
    assert plant.model.body("body").pos[2] == pytest.approx(0.30)   # the body starts a leg length up


def test_paw_design_point_reproduces_the_unmodified_model_exactly():
    fresh = load_robot()   # a separate instance of the bundled PAW
    same = robot_for_design(fresh, d=0.212, l=0.322, k=4200.0, m=15.7)
    assert same == PAW
    base = simulate(PRESETS["optimized"], robot=PAW, scenario=SHORT)
    again = simulate(PRESETS["optimized"], robot=same, scenario=SHORT)
    assert np.array_equal(base.trace.data, again.trace.data)
    assert base.metrics == again.metrics
    rebuilt = build_plant(same)   # not the cached plant: the compiled models agree too
    assert np.array_equal(rebuilt.model.body_inertia, build_plant(PAW).model.body_inertia)


@pytest.mark.parametrize("change, message", [
    (dict(d=0.10), "d: leg length 0.1 m must exceed wheel_radius_m + leg_travel_m = 0.1203 m"),
    (dict(d=-0.2), "d: hip to ground distance must be positive, got -0.2 m"),
    (dict(m=0.0), "m: body mass must be positive, got 0 kg"),
    (dict(m=-3.0), "m: body mass must be positive"),
    (dict(k=500.0), "k: 500 N/m lets the springs bottom out at rest"),
    (dict(k=0.0), "k: leg spring stiffness must be positive"),
    (dict(l=0.09), "l: hip separation 0.09 m must exceed two wheel radii"),
    (dict(d=math.nan), "d: expected a finite number, got nan"),
    (dict(l="0.3"), "l: expected a finite number, got '0.3'"),
])
def test_unbuildable_designs_are_refused_by_hand(change, message):
    with pytest.raises(DesignError) as info:
        robot_for_design(PAW, **change)
    assert message in str(info.value)
    assert isinstance(info.value, ValueError)


def test_heavier_body_needs_a_stiffer_spring():
    robot_for_design(PAW, m=40.0)   # buildable with PAW's spring
    with pytest.raises(DesignError, match="k: 1000 N/m lets the springs bottom out"):
        robot_for_design(PAW, m=40.0, k=1000.0)


def test_the_spring_carries_the_body_and_all_four_legs():
    """Issue 24: the static sag is the weight on one spring, (body + 4 legs) g / 4, over k; PAW (15.7 kg
    body, 1.3 kg legs, 67.68 mm travel) bottoms out below k = 20.9 * 9.81 / 4 / 0.06768 = 757.3 N/m. A
    design between that and the figure for the body and one leg (17.0 kg: 616 N/m) is refused: at 700 N/m
    the springs sag 73.2 mm on 67.7 mm of travel. 5 % above the threshold is built."""
    k_min = (PAW.body_mass_kg + 4 * PAW.leg_mass_kg) * 9.81 / 4 / PAW.leg_travel_m
    assert k_min == pytest.approx(757.3, abs=0.05)
    with pytest.raises(DesignError, match=r"k: 700 N/m lets the springs bottom out .* needs k > 757\.3 N/m"):
        robot_for_design(PAW, k=700.0)
    with pytest.raises(DesignError, match="bottom out"):
        robot_for_design(PAW, k=0.999 * k_min)
    assert robot_for_design(PAW, k=1.05 * k_min).leg_stiffness_n_m == pytest.approx(1.05 * k_min)


def test_a_shorter_hip_separation_alone_shortens_the_body():
    """l below PAW's 0.322 m, m unchanged: the body shortens with it and its pitch and yaw inertia fall."""
    short = robot_for_design(PAW, l=0.25)
    assert short.hip_separation_m == 0.25 and short.body_mass_kg == PAW.body_mass_kg
    assert short.body_length_m == pytest.approx(PAW.body_length_m * 0.25 / 0.322)
    assert short.body_inertia_kg_m2[1] < PAW.body_inertia_kg_m2[1] and short.body_inertia_kg_m2[0] == PAW.body_inertia_kg_m2[0]
