"""Robot values inside the documented ranges never crash (issue 14, item 7), and hostile files are refused
up front."""

import math
from dataclasses import fields

import pytest

from pawjump.robot import tomlfile
from pawjump.parameters import PRESETS
from pawjump.robot.spec import RobotSpec, RobotSpecError, default_robot, load_robot
from pawjump.runs.jump import Scenario, simulate

SHORT = Scenario(duration_s=0.6)   # through the acceleration phase: the model is built and stepped


@pytest.mark.parametrize("field, value", [("body_mass_kg", 1e-30), ("hip_gear_efficiency", 0.0),
                                          ("wheel_bevel_efficiency", 0.0), ("leg_mass_kg", 1e-30),
                                          ("wheel_radius_m", 1e-6)])
def test_values_that_crashed_are_now_outside_the_range(field, value):
    """The reproductions: a MuJoCo ValueError (1e-30 kg) and a ZeroDivisionError (efficiency 0)."""
    with pytest.raises(RobotSpecError, match=rf"^{field}: .* is outside the allowed range \["):
        default_robot().replace(**{field: value})


def _edges():
    for f in fields(RobotSpec):
        allowed = f.metadata["range"]
        if allowed is None:
            continue
        low, high, _ = allowed
        for value in (low, high):
            yield f.name, value


@pytest.mark.parametrize("field, value", list(_edges()))
def test_every_range_edge_simulates_or_is_a_spec_error(field, value):
    """Each field at each end of its range (others PAW's): a result without NaN, or one RobotSpecError
    line (a combination PAW's other values cannot take, e.g. a wheel too big for the leg)."""
    value = (value,) * 3 if field == "body_inertia_kg_m2" else value
    try:
        robot = default_robot().replace(**{field: value})
        result = simulate(PRESETS["optimized"], robot=robot, scenario=SHORT, keep_trace=False)
    except RobotSpecError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    assert math.isfinite(result.jump_height_m)
    assert all(math.isfinite(v) for v in result.metrics.values() if isinstance(v, float))


def test_compile_failure_is_a_spec_error():
    with pytest.raises(RobotSpecError, match="^body_inertia_kg_m2: no rigid body has these principal moments"):
        default_robot().replace(body_inertia_kg_m2=(1e-3, 1e-3, 100.0))


def _paw_text():
    from importlib import resources
    return resources.files("pawjump.robots").joinpath("paw.toml").read_text()


def test_deeply_nested_toml_is_refused_up_front(tmp_path):
    """The reproduction: a RecursionError from tomllib."""
    path = tmp_path / "deep.toml"
    path.write_text(_paw_text() + "\nx = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(RobotSpecError, match=r"deep.toml: arrays or inline tables nested 5000 deep; at most 32"):
        load_robot(path)


def test_huge_file_is_refused_without_reading_it(tmp_path):
    path = tmp_path / "huge.toml"
    with path.open("wb") as handle:   # sparse: 200 MB on paper, nothing on disk
        handle.seek(200_000_000)
        handle.write(b"\n")
    with pytest.raises(RobotSpecError, match=r"huge.toml: 200000001 bytes is larger than the 1048576 bytes"):
        load_robot(path)


def test_brackets_in_strings_and_comments_do_not_count():
    text = 'a = "[[[[" # [[[[[[\nb = \'{{{{\'\nc = """ ]]]] \\""" [[[ """\nd = [[1], [2]]\n[t]\ne = 1\n'
    assert tomlfile.nesting_depth(text) == 2
    assert tomlfile.loads(text, max_depth=2)["d"] == [[1], [2]]
    assert load_robot().name == "PAW"


def test_not_utf8_is_one_line(tmp_path):
    path = tmp_path / "bin.toml"
    path.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(RobotSpecError, match="bin.toml: not UTF-8 text"):
        load_robot(path)
