"""`pawjump robot`: sources parsed from the robot file's comments, derived values from the compiled model."""

from __future__ import annotations

import dataclasses
import json
import math

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.plant.drivetrain import motor_limits
from pawjump.plant.model import build_plant
from pawjump.robot.spec import BUNDLED_ROBOTS, FIELD_NAMES, default_robot
from pawjump.plant.derived import derived_values, unsprung_mass_per_leg_kg
from pawjump.robot.sources import UNSPECIFIED, is_thesis_value, robot_sources, source_tag, sources_from_text

runner = CliRunner()


def _toml(robot, comments: dict[str, str] | None = None) -> str:
    """A flat robot file; ``comments`` adds a trailing comment to the named fields."""
    lines = []
    for f in dataclasses.fields(robot):
        value = getattr(robot, f.name)
        text = json.dumps(list(value)) if isinstance(value, tuple) else json.dumps(value)
        comment = (comments or {}).get(f.name)
        lines.append(f"{f.name} = {text}" + (f"   # {comment}" if comment else ""))
    return "\n".join(lines) + "\n"


def test_sources_parser_reads_trailing_comments_only():
    text = "\n".join([
        'name = "PAW # not a comment"   # T2.2 thesis',
        "# a comment line: body_mass_kg = 3   # cal",
        "[body]",
        "body_inertia_kg_m2 = [",
        "   0.1, 0.2,   # phys: a multi-line array",
        "   0.3]",
        "provenance = '''two",
        "# still inside the string",
        "lines'''   # datasheet: Maxon",
        "body.friction = 0.9 #cal:tyre",
        "leg_mass_kg = 1.3",
    ])
    src = sources_from_text(text)
    assert src["name"] == "T2.2 thesis"
    assert src["body_inertia_kg_m2"] == "phys: a multi-line array"
    assert src["provenance"] == "datasheet: Maxon"
    assert src["friction"] == "cal:tyre" and source_tag(src["friction"]) == "cal"
    assert src["body_mass_kg"] == UNSPECIFIED and src["leg_mass_kg"] == UNSPECIFIED
    assert set(src) == set(FIELD_NAMES)


@pytest.mark.parametrize("source,tag,thesis", [
    ("T2.2 K_belt", "T2.2", True), ("T2.3", "T2.3", True), ("cal: hips low", "cal", False),
    ("phys: 30 mm", "phys", False), ("datasheet Maxon EC", "datasheet", False), (UNSPECIFIED, UNSPECIFIED, False),
])
def test_source_tags(source, tag, thesis):
    assert source_tag(source) == tag and is_thesis_value(source) is thesis


def test_bundled_sources_cover_every_field():
    src = robot_sources()
    assert set(src) == set(FIELD_NAMES)
    assert all(isinstance(v, str) and v for v in src.values())


def _inside(value: float, low: float, high: float | None, low_inclusive: bool) -> bool:
    high = math.inf if high is None else high
    return (value >= low if low_inclusive else value > low) and value <= high


def _robot_json(*args):
    r = runner.invoke(app, ["robot", "--json", *args])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


@pytest.mark.parametrize("override", [{}, {"hip_rotor_inertia_kg_m2": 7.7e-6, "leg_upper_mass_fraction": 0.5,
                                           "friction": 0.9, "battery_voltage_v": 38.5}])
def test_robot_json_every_value_inside_its_documented_range(tmp_path, override):
    robot = default_robot().replace(**override)
    path = tmp_path / "robot.toml"
    path.write_text(_toml(robot))
    data = _robot_json("--robot", str(path)) if override else _robot_json()
    assert set(data["values"]) == set(FIELD_NAMES)
    for name, v in data["values"].items():
        assert v["unit"] is not None and v["source"]
        if v["range"] is None:
            assert isinstance(v["value"], str), name
            continue
        low, high = v["range"]
        for x in (v["value"] if isinstance(v["value"], list) else [v["value"]]):
            assert _inside(x, low, high, v["low_inclusive"]), (name, x, v["range"])
    required = {"reflected_hip_inertia_kg_m2", "unsprung_mass_per_leg_kg", "friction", "hip_no_load_speed_rad_s",
                "hip_stall_torque_nm", "hip_current_limited_torque_nm", "belt_zeta"}
    assert required <= set(data["derived"]) and set(data["derived"]) == set(data["derived_info"])
    for name, value in data["derived"].items():
        info = data["derived_info"][name]
        low, high = info["range"]
        assert info["unit"] is not None and info["description"]
        assert _inside(value, low, high, False), (name, value, info)
    if override:
        assert data["values"]["friction"]["source"] == UNSPECIFIED   # a file without comments
        assert data["derived"]["friction"] == pytest.approx(0.9)


def test_robot_table_output():
    r = runner.invoke(app, ["robot"])
    assert r.exit_code == 0, r.output
    assert "belt_zeta" in r.output and "body_mass_kg" in r.output


def test_robot_bad_file_is_one_line_error(tmp_path):
    r = runner.invoke(app, ["robot", "--robot", str(tmp_path / "none.toml")])
    assert r.exit_code == 2 and "does not exist" in r.output


def test_derived_values_use_the_drivetrain_and_the_compiled_model():
    base = default_robot()
    robot = base.replace(hip_rotor_inertia_kg_m2=7.7e-6, battery_voltage_v=36.0)
    d = {k: v.value for k, v in derived_values(robot).items()}
    limits = motor_limits(robot)
    assert d["hip_no_load_speed_rad_s"] == limits.hip_no_load_speed_rad_s          # at the robot's battery
    assert d["hip_stall_torque_nm"] == limits.hip_stall_torque_nm
    assert d["hip_current_limited_torque_nm"] == limits.hip_current_limited_torque_nm
    assert d["belt_zeta"] == pytest.approx(robot.belt_damping_nm_s_rad
                                           / (2 * math.sqrt(robot.belt_stiffness_nm_rad * d["belt_inertia_kg_m2"])))
    # the convention: the hinge's armature is the rotor (and gearbox) inertia times (nG nT)^2
    lighter = {k: v.value for k, v in derived_values(robot.replace(hip_rotor_inertia_kg_m2=3.0e-6)).items()}
    assert d["reflected_hip_inertia_kg_m2"] - lighter["reflected_hip_inertia_kg_m2"] == pytest.approx(
        4.7e-6 * robot.hip_reduction ** 2, rel=1e-9)


def test_unsprung_mass_is_the_subtree_below_the_spring_joint():
    for fraction in (0.4, 0.6, 0.8):
        robot = default_robot().replace(leg_upper_mass_fraction=fraction)
        plant = build_plant(robot)
        m = plant.model
        below = []
        for dof in plant.index.spring_dof:
            root = m.dof_bodyid[dof]
            inside = [b for b in range(m.nbody) if _descends(m, b, root)]
            below.append(sum(m.body_mass[b] for b in inside))
        assert unsprung_mass_per_leg_kg(plant) == pytest.approx(np.mean(below))
        assert 0.0 < unsprung_mass_per_leg_kg(plant) < robot.leg_mass_kg
    heavier = unsprung_mass_per_leg_kg(build_plant(default_robot().replace(leg_upper_mass_fraction=0.4)))
    lighter = unsprung_mass_per_leg_kg(build_plant(default_robot().replace(leg_upper_mass_fraction=0.8)))
    assert heavier > lighter


def _descends(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = model.body_parentid[body]
    return False


def test_robot_report_accepts_every_bundled_robot_name():
    """`pawjump robot --robot NAME` takes the same bundled names as every other --robot option."""
    for name in BUNDLED_ROBOTS:
        result = CliRunner().invoke(app, ["robot", "--robot", name, "--json"])
        assert result.exit_code == 0, (name, result.output)
        assert json.loads(result.output)["values"]
