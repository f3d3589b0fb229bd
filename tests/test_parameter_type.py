"""The one parameter registry type (issue 21, item 2): every registry holds `pawjump.parameters.Parameter`,
one validation path (`Parameter.check`), and the one brake start and speed conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pawjump.behaviours.profiles import brake_start_s, running_jump_profile
from pawjump.behaviours.registry import BEHAVIOURS
from pawjump.optimize.space import OptimizeError, Variable, default_space
from pawjump.parameters import (JUMP_PARAMETERS, PARAMETERS_BY_NAME, PRESETS, VALID_RANGE_BY_UNIT, Parameter,
                                ParameterError)
from pawjump.robot.design import DESIGN_VARIABLES, design_bounds, design_of
from pawjump.robot.spec import default_robot


def _registries() -> dict[str, tuple]:
    behaviours = {f"behaviour {b.name}": b.registry.parameters for b in BEHAVIOURS.values()}
    return {"jump": JUMP_PARAMETERS, "design": DESIGN_VARIABLES, "space": default_space().variables, **behaviours}


@pytest.mark.parametrize("registry", sorted(_registries()))
def test_every_registry_holds_the_one_type(registry):
    entries = _registries()[registry]
    assert all(type(p) is Parameter for p in entries)
    assert all(p.lower < p.upper and p.name for p in entries)


def test_defaults_and_sources():
    assert all(p.default == p.manual and p.source and p.optimized is not None for p in JUMP_PARAMETERS)
    assert all(p.allowed_range == VALID_RANGE_BY_UNIT[p.unit] for p in JUMP_PARAMETERS)
    for b in BEHAVIOURS.values():
        assert all(p.lower <= p.default <= p.upper and p.source for p in b.registry.parameters)
    assert all(p.default is None and p.allowed_range == (p.lower, p.upper) for p in default_space().variables)
    assert [p.unit for p in default_space().variables] == [p.unit for p in JUMP_PARAMETERS]


def test_design_bounds_are_factors_of_the_base_robot():
    robot = default_robot()
    base, bounds = design_of(robot), design_bounds(robot)
    for v in DESIGN_VARIABLES:
        assert base[v.name] == getattr(robot, v.relative_to)
        assert bounds[v.name] == (v.lower * base[v.name], v.upper * base[v.name])
        assert v.default == 1.0


@pytest.mark.parametrize("kwargs, message", [
    (dict(lower=2.0, upper=1.0), "bound x: lower bound 2 must be below the upper bound 1"),
    (dict(lower=1.0, upper=1.0), "bound x: lower bound 1 must be below the upper bound 1"),
    (dict(lower=math.nan, upper=1.0), "bound x: lower must be finite, got nan"),
    (dict(lower="low", upper=1.0), "bound x: lower must be a number, got 'low'"),
    (dict(lower=0.0, upper=1.0, default=2.0), "x: default 2 s is outside its allowed range [0, 1] s"),
    (dict(lower=0.0, upper=1.0, default=7.0, allowed=(0.0, 5.0)), "x: default 7 s is outside its allowed range [0, 5] s"),
    (dict(lower=0.0, upper=6.0, allowed=(0.0, 5.0)), "bound x: bounds [0, 6] s must lie inside the allowed range [0, 5] s"),
])
def test_a_bad_definition_names_the_field_and_the_range(kwargs, message):
    with pytest.raises(ParameterError) as exc:
        Parameter("x", "s", **kwargs)
    assert str(exc.value) == message


@pytest.mark.parametrize("value, message", [
    (1.5, "x: 1.5 s is outside the allowed range [0, 1] s"),
    (-0.1, "x: -0.1 s is outside the allowed range [0, 1] s"),
    (math.inf, "x: must be finite, got inf"),
    ("0.5", "x: expected a number, got str '0.5'"),
    (True, "x: expected a number, got bool True"),
    (None, "x: expected a number, got None"),
])
def test_check_refuses_with_one_line_naming_the_range(value, message):
    with pytest.raises(ParameterError) as exc:
        Parameter("x", "s", 0.0, 1.0, 0.5).check(value)
    assert str(exc.value) == message


def test_check_accepts_the_allowed_range_not_only_the_bounds():
    t_w = PARAMETERS_BY_NAME["t_w"]
    assert t_w.check(np.float64(0.9)) == 0.9 and type(t_w.check(np.float64(0.9))) is float
    assert t_w.check(5.0) == 5.0 and t_w.check(0.0) == 0.0
    with pytest.raises(ParameterError, match=r"^t_w: 5.1 s is outside the allowed range \[0, 5\] s$"):
        t_w.check(5.1)


def test_a_search_variable_raises_the_optimizers_error():
    assert Variable("d", 0.1, 0.2) == Parameter("d", "", 0.1, 0.2)
    with pytest.raises(OptimizeError, match="^bound omega1: lower bound 70 must be below the upper bound 30$"):
        Variable("omega1", 70.0, 30.0)


def test_brake_start_is_t_w_shifted_by_the_rolling_and_the_approach():
    p = PRESETS["physical-wide"]
    assert brake_start_s(p) == p.t_w
    assert brake_start_s(p, 0.3) == p.t_w + 0.3
    assert brake_start_s(p, 0.3, 0.45) == p.t_w + 0.3 + 0.45


def test_the_rear_wheels_switch_to_omega3_at_the_brake_start():
    p, dt = PRESETS["manual"], 1e-3
    t = np.arange(0.0, 1.2, dt)
    rear = running_jump_profile(p, t, dt).wheel_speed_rad_s[:, 2]
    after = t > brake_start_s(p) + dt
    assert np.all(rear[after] == p.omega3)
    assert rear[np.searchsorted(t, brake_start_s(p)) - 2] == p.omega2


def test_the_speed_conversion_is_rolling_without_slip():
    robot = default_robot()
    v = np.array([0.0, 0.5, 1.25])
    assert np.array_equal(robot.rolling_wheel_speed_rad_s(v), v / robot.wheel_radius_m)
    assert robot.rolling_ground_speed_m_s(40.0) == 40.0 * robot.wheel_radius_m
    assert robot.rolling_ground_speed_m_s(robot.rolling_wheel_speed_rad_s(0.5)) == pytest.approx(0.5, rel=1e-15)


def test_a_calibrated_field_is_the_one_type_searched_on_a_log_scale():
    from pawjump.optimize import calibrate as C
    from pawjump.robot.sources import robot_sources

    ranges = {"hip_rotor_inertia_kg_m2": (1e-6, 1e-5), "friction": (0.5, 1.1)}
    dims, held = C.search_dimensions(default_robot(), robot_sources("paw"), ranges=ranges, free=list(ranges))
    assert held == {} and all(type(d) is Parameter for d in dims)
    by_name = {d.name: d for d in dims}
    inertia, friction = by_name["hip_rotor_inertia_kg_m2"], by_name["friction"]
    assert inertia.log and not friction.log and inertia.unit == "kg m^2"
    assert inertia.search_bounds == (math.log10(inertia.lower), math.log10(inertia.upper))
    assert inertia.from_search(inertia.to_search(3e-6)) == pytest.approx(3e-6, rel=1e-12)
    assert friction.fraction(friction.lower) == 0.0 and friction.fraction(friction.upper) == 1.0


def test_a_log_scale_needs_a_positive_lower_bound():
    with pytest.raises(ParameterError, match="^bound x: a log-scaled parameter needs a lower bound above 0, got 0$"):
        Parameter("x", "kg", 0.0, 1.0, log=True)
