import dataclasses
import math

import pytest

from pawjump.robot.spec import FIELD_NAMES, RobotSpecError, default_robot, load_robot, robot_from_mapping


def _as_mapping(robot):
    return {f.name: getattr(robot, f.name) for f in dataclasses.fields(robot)}


def test_bundled_paw_has_thesis_values():
    r = default_robot()
    assert r.body_mass_kg == 15.7 and r.leg_mass_kg == 1.3 and r.leg_stiffness_n_m == 4200.0
    assert r.hip_separation_m == 0.322 and r.leg_length_m == 0.212
    assert r.body_inertia_kg_m2 == (0.170, 0.372, 0.470)   # roll, pitch, yaw
    assert r.hip_alpha == pytest.approx(73.5 * 0.72 * 1.333 * 0.96)
    assert r.wheel_alpha == pytest.approx(4.3 * 0.8 * 3 * 0.9)


def test_every_field_is_in_the_data_file():
    data = _as_mapping(load_robot())
    assert set(data) == set(FIELD_NAMES)


@pytest.mark.parametrize("field,value,fragment", [
    ("body_mass_kg", -1.0, "body_mass_kg"),
    ("body_mass_kg", 0.0, "body_mass_kg"),
    ("wheel_radius_m", 0.0, "wheel_radius_m"),
    ("leg_stiffness_n_m", math.nan, "leg_stiffness_n_m"),
    ("hip_gear_efficiency", 1.5, "hip_gear_efficiency"),
    ("body_mass_kg", "heavy", "expected a number"),
    ("body_inertia_kg_m2", [1.0, 2.0], "body_inertia_kg_m2"),
])
def test_invalid_values_are_refused_with_the_field_named(field, value, fragment):
    data = _as_mapping(default_robot())
    data[field] = value
    with pytest.raises(RobotSpecError, match=fragment):
        robot_from_mapping(data)


def test_out_of_range_error_states_the_allowed_range():
    data = _as_mapping(default_robot())
    data["body_mass_kg"] = -3
    with pytest.raises(RobotSpecError, match=r"allowed range \[0.1, 1000.0\]"):
        robot_from_mapping(data)


def test_unknown_and_missing_keys_are_refused():
    data = _as_mapping(default_robot())
    with pytest.raises(RobotSpecError, match="unknown robot field 'wheel_colour'"):
        robot_from_mapping({**data, "wheel_colour": 3})
    del data["leg_mass_kg"]
    with pytest.raises(RobotSpecError, match="missing robot field.*leg_mass_kg"):
        robot_from_mapping(data)


def test_wheel_must_fit_under_the_compressed_leg():
    with pytest.raises(RobotSpecError, match="wheel_radius_m"):
        default_robot().replace(wheel_radius_m=0.2)


def test_user_robot_file_round_trip(tmp_path):
    text = load_robot().__class__  # noqa: F841 - just to make sure the class is importable
    path = tmp_path / "bot.toml"
    src = (default_robot().__module__,)
    assert src
    import importlib.resources as res

    body = res.files("pawjump.robots").joinpath("paw.toml").read_text().replace("body_mass_kg = 15.7", "body_mass_kg = 12.0")
    path.write_text(body)
    assert load_robot(path).body_mass_kg == 12.0
    with pytest.raises(RobotSpecError, match="does not exist"):
        load_robot(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    with pytest.raises(RobotSpecError, match="not valid TOML"):
        load_robot(bad)
