"""Property-based fuzzing (issue 14, item 11): every jump parameter set and every robot description gives
a result or a one-line error, never a traceback or a NaN.

Few examples each (a simulation costs ~50 ms), short runs where the property does not need the landing:
the acceleration phase ends at 0.5 s and the thrust segments by 0.8 s in the Table 5.4 ranges."""

import json
import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.parameters import JUMP_PARAMETERS, PARAMETER_NAMES, PRESETS, VALID_RANGE_BY_UNIT, ParameterError
from pawjump.robot.spec import FIELD_NAMES, RobotSpec, RobotSpecError, default_robot, load_robot, robot_from_mapping
from pawjump.runs.jump import Scenario, simulate

FUZZ = settings(max_examples=25, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
SCENARIOS = st.sampled_from([Scenario(duration_s=0.8), Scenario(duration_s=1.2)])


def _clean(result):
    assert math.isfinite(result.jump_height_m) and result.jump_height_m >= 0.0
    assert result.failed == (result.failure_reason is not None)
    nan = [k for k, v in result.metrics.items() if isinstance(v, float) and not math.isfinite(v)]
    assert not nan, f"non-finite metrics {nan}"


def _one_line(exc):
    text = str(exc)
    assert text and "\n" not in text, repr(text)


def _parameter(p):
    low, high = VALID_RANGE_BY_UNIT[p.unit]
    return st.one_of(
        st.floats(p.lower, p.upper),                                   # Table 5.4
        st.floats(low, high),                                          # anything valid
        st.floats(allow_nan=True, allow_infinity=True),                # anything at all
        st.sampled_from([low, high, p.manual, p.optimized]),
    )


@FUZZ
@given(values=st.fixed_dictionaries({p.name: _parameter(p) for p in JUMP_PARAMETERS}), scenario=SCENARIOS)
def test_jump_parameters_give_a_result_or_one_line(values, scenario):
    try:
        result = simulate(values, scenario=scenario, keep_trace=False)
    except ParameterError as exc:
        _one_line(exc)
        return
    _clean(result)


def _field_value(name):
    meta = RobotSpec.__dataclass_fields__[name].metadata
    if meta["range"] is None:   # a choice (motor_model): its values, other text, other types
        return st.one_of(st.sampled_from(meta["choices"]), st.text(max_size=6), st.integers(), st.none())
    low, high, _ = meta["range"]
    number = st.one_of(st.floats(low, high), st.floats(allow_nan=True, allow_infinity=True),
                       st.sampled_from([low, high]), st.integers(-10**6, 10**6))
    if name == "body_inertia_kg_m2":
        return st.one_of(st.tuples(number, number, number), st.lists(number, max_size=4), number)
    return st.one_of(number, number, st.booleans(), st.text(max_size=3), st.none())


NUMERIC = [n for n in FIELD_NAMES if n not in ("name", "provenance")]


@FUZZ
@given(changes=st.sets(st.sampled_from(NUMERIC), min_size=1, max_size=3).flatmap(
    lambda keys: st.fixed_dictionaries({k: _field_value(k) for k in keys})))
def test_robot_descriptions_give_a_result_or_one_line(changes):
    data = {n: getattr(default_robot(), n) for n in FIELD_NAMES}
    data.update(changes)
    try:
        robot = robot_from_mapping(data)
        result = simulate(PRESETS["optimized"], robot=robot, scenario=Scenario(duration_s=0.6), keep_trace=False)
    except RobotSpecError as exc:
        _one_line(exc)
        return
    _clean(result)


@settings(max_examples=40, deadline=None, database=None)
@given(text=st.one_of(st.text(max_size=200), st.text(alphabet="[]{}=\"'#\n abc.,1", max_size=300)))
def test_any_toml_text_is_a_robot_or_one_line(text, tmp_path_factory):
    path = tmp_path_factory.mktemp("toml") / "robot.toml"
    path.write_text(text, encoding="utf-8")
    try:
        load_robot(path)
    except RobotSpecError as exc:
        _one_line(exc)


@settings(max_examples=15, deadline=None, database=None)
@given(name=st.sampled_from(PARAMETER_NAMES + ("nope",)),
       value=st.one_of(st.text(max_size=8), st.floats(allow_nan=True, allow_infinity=True).map(repr)))
def test_cli_set_gives_json_without_nan_or_one_line(name, value):
    result = CliRunner().invoke(app, ["simulate", "--set", f"{name}={value}", "--json"])
    if result.exit_code == 0:
        def refuse(constant):
            raise AssertionError(f"{constant} in the JSON")
        json.loads(result.stdout, parse_constant=refuse)
        return
    assert result.exit_code == 2 and "Traceback" not in result.output, result.output
    assert result.output.startswith("error: ") and result.output.count("\n") == 1, result.output
