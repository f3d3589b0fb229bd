"""Perturbed conditions (pawjump.runs.perturb) and `pawjump robustness`."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.runs.perturb import NUMERIC_FIELDS, perturbed_conditions, uncertain_fields
from pawjump.robot.spec import RobotSpecError, default_robot, max_upper_mass_fraction, robot_from_mapping
from pawjump.robot.sources import UNSPECIFIED, robot_sources

runner = CliRunner()
FIELDS = ("leg_upper_mass_fraction", "friction", "hip_rotor_inertia_kg_m2", "hip_gear_efficiency", "body_inertia_kg_m2")
META = {f.name: f.metadata for f in dataclasses.fields(default_robot())}


def _values(robot, name):
    value = getattr(robot, name)
    return list(value) if isinstance(value, tuple) else [value]


def test_deterministic_for_a_seed():
    robot = default_robot()
    a = perturbed_conditions(robot, 5, 0.02, 7, fields=FIELDS)
    assert a == perturbed_conditions(robot, 5, 0.02, 7, fields=FIELDS)
    assert a != perturbed_conditions(robot, 5, 0.02, 8, fields=FIELDS)


def test_only_the_chosen_fields_move_within_the_amount_and_battery_range():
    robot = default_robot()
    for spec, battery_v in perturbed_conditions(robot, 20, 0.01, 3, fields=FIELDS):
        assert 36.5 <= battery_v <= 38.5
        for name in NUMERIC_FIELDS:
            old, new = _values(robot, name), _values(spec, name)
            if name not in FIELDS:
                assert new == old, name
                continue
            for o, n in zip(old, new):
                assert abs(n - o) <= 0.01 * abs(o) * (1 + 1e-12), name
        assert spec.battery_voltage_v == robot.battery_voltage_v   # the battery is the scenario's, apart


def test_each_inertia_component_gets_its_own_factor():
    """Issue 24: a tuple-valued field is scaled component by component with independent factors
    1 + U(-rel, rel): the roll, pitch and yaw ratios differ in every sample, and over 400 samples each
    pair is uncorrelated (|r| < 0.2: the sample correlation of independent draws has a standard deviation of
    1 / sqrt(400) = 0.05) while each ratio spreads like U(-rel, rel) (standard deviation rel / sqrt(3))."""
    robot = default_robot()
    rel = 0.05   # within the rigid-body limit (yaw <= roll + pitch: 15 % margin on PAW)
    base = np.array(robot.body_inertia_kg_m2)
    ratios = np.array([np.array(spec.body_inertia_kg_m2) / base
                       for spec, _ in perturbed_conditions(robot, 400, rel, 5, fields=("body_inertia_kg_m2",))])
    assert np.all(np.abs(ratios - 1.0) <= rel * (1 + 1e-12))
    for i, j in ((0, 1), (0, 2), (1, 2)):
        assert np.all(ratios[:, i] != ratios[:, j])
        assert abs(np.corrcoef(ratios[:, i], ratios[:, j])[0, 1]) < 0.2
    np.testing.assert_allclose(ratios.std(axis=0), rel / math.sqrt(3), rtol=0.15)


def test_perturbed_robots_stay_inside_every_validated_range():
    # values at the edges of their ranges: the largest fraction the leg's mass leaves room for, an efficiency of 1
    base = default_robot()
    robot = base.replace(leg_upper_mass_fraction=max_upper_mass_fraction(base.leg_mass_kg, base.wheel_mass_kg),
                         hip_gear_efficiency=1.0)
    for spec, _ in perturbed_conditions(robot, 50, 0.05, 1, fields=FIELDS):
        robot_from_mapping({f.name: getattr(spec, f.name) for f in dataclasses.fields(spec)})   # re-validates
        for name in FIELDS:
            low, high, inclusive = META[name]["range"]
            for x in _values(spec, name):
                assert (x >= low if inclusive else x > low) and x <= high, (name, x)
        assert spec.leg_upper_mass_fraction <= 1.0 and spec.hip_gear_efficiency <= 1.0


def test_uncertain_fields_exclude_thesis_tables_and_the_battery():
    sources = {name: UNSPECIFIED for name in NUMERIC_FIELDS}
    sources.update(body_mass_kg="T2.2", hip_current_limit_a="T2.3 amplifier", friction="cal: floor",
                   wheel_mass_kg="phys: hub", battery_voltage_v="cal")
    chosen = uncertain_fields(sources)
    assert "body_mass_kg" not in chosen and "hip_current_limit_a" not in chosen
    assert {"friction", "wheel_mass_kg", "contact_dampratio"} <= set(chosen)
    assert "battery_voltage_v" not in chosen and "name" not in chosen
    bundled = uncertain_fields(robot_sources())
    assert all(not robot_sources()[n].startswith("T2.") for n in bundled)


@pytest.mark.parametrize("kwargs,fragment", [
    (dict(fields=("wheel_colour",)), "unknown robot field 'wheel_colour'"),
    (dict(fields=("name",)), "not a number"),
    (dict(fields=("battery_voltage_v",)), "battery"),
])
def test_bad_fields_are_refused(kwargs, fragment):
    with pytest.raises(RobotSpecError, match=fragment):
        perturbed_conditions(default_robot(), 2, 0.01, 0, **kwargs)


def test_bad_amount_is_refused():
    with pytest.raises(ValueError, match="perturb: must be in"):
        perturbed_conditions(default_robot(), 2, 0.9, 0, fields=FIELDS)


@pytest.mark.parametrize("kwargs, message", [
    (dict(n=0), "samples: must be an integer in"), (dict(n=100_001), "samples: must be an integer in"),
    (dict(rel=-0.01), "perturb: must be in"),
    (dict(battery_range_v=(0.0, 38.0)), "battery_range_v: must satisfy"),
    (dict(battery_range_v=(38.0, 37.0)), "battery_range_v: must satisfy"),
    (dict(battery_range_v=(36.0, 100.5)), "battery_range_v: must satisfy"),
])
def test_bad_sample_counts_amounts_and_battery_ranges_are_refused(kwargs, message):
    args = {"n": 2, "rel": 0.01, **kwargs}
    with pytest.raises(ValueError, match=message):
        perturbed_conditions(default_robot(), args.pop("n"), args.pop("rel"), 0, fields=FIELDS, **args)


def test_a_value_at_the_low_edge_of_its_range_moves_only_upwards():
    """friction at its lower bound 0.01: a factor below 1 is clamped to the bound (the value is never
    refused), a factor above 1 moves it up."""
    robot = default_robot().replace(friction=0.01)
    values = [spec.friction for spec, _ in perturbed_conditions(robot, 40, 0.05, 2, fields=("friction",))]
    assert min(values) == 0.01 and max(values) > 0.01
    assert all(0.01 <= v <= 0.0105 * (1 + 1e-12) for v in values)


def test_a_battery_range_up_to_100_v_is_accepted():
    draws = [v for _, v in perturbed_conditions(default_robot(), 20, 0.0, 0, fields=(), battery_range_v=(99.0, 100.0))]
    assert all(99.0 <= v <= 100.0 for v in draws)


def test_simulate_conditions_keeps_the_order_and_uses_threads_only_for_several_jobs(monkeypatch):
    """simulate_conditions with a stand-in for the simulation: results in the conditions' order for any
    worker count; workers <= 1 (or one job, or none) run in the calling thread, more use a pool."""
    import threading

    from pawjump.parameters import PRESETS
    from pawjump.runs import perturb

    seen = []

    def fake(params, *, robot, scenario, keep_trace):
        seen.append(threading.current_thread() is threading.main_thread())
        return (robot.friction, scenario.battery_voltage_v)

    monkeypatch.setattr(perturb, "simulate", fake)
    conditions = perturbed_conditions(default_robot(), 3, 0.05, 1, fields=("friction",))
    expected = [(robot.friction, v) for robot, v in conditions]
    for workers in (0, 1, 4):
        seen.clear()
        assert perturb.simulate_conditions(PRESETS["manual"], conditions, workers=workers) == expected
        assert all(seen) == any(seen) == (workers <= 1)
    for jobs in (0, 1):
        seen.clear()
        assert perturb.simulate_conditions(PRESETS["manual"], conditions[:jobs], workers=4) == expected[:jobs]
        assert all(seen)


def test_robustness_cli_json():
    args = ["robustness", "--preset", "manual", "--samples", "3", "--seed", "5", "--perturb", "0.01", "--json"]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["samples"] == 3 and data["seed"] == 5 and isinstance(data["failures"], int)
    assert data["perturbed_fields"] == list(uncertain_fields(robot_sources()))
    for metric in ("jump_height_m", "step_clearance_m"):
        s = data[metric]
        assert set(s) >= {"mean", "std", "min", "max"}
        if data["failures"] < 3:
            assert s["min"] <= s["mean"] <= s["max"] and s["std"] >= 0 and math.isfinite(s["mean"])
    assert all(36.5 <= p["battery_v"] <= 38.5 for p in data["per_sample"])


def test_robustness_cli_table_and_errors():
    r = runner.invoke(app, ["robustness", "--samples", "2", "--field", "friction"])
    assert r.exit_code == 0, r.output
    assert "step_clearance_m" in r.output and "perturbed: friction" in r.output
    r = runner.invoke(app, ["robustness", "--samples", "2", "--field", "wheel_colour"])
    assert r.exit_code == 2 and "wheel_colour" in r.output
    r = runner.invoke(app, ["robustness", "--set", "omega9=3"])
    assert r.exit_code == 2 and "omega9" in r.output


def test_robustness_reads_the_sources_of_the_robot_file(tmp_path):
    robot = default_robot()
    lines = []
    for f in dataclasses.fields(robot):
        value = getattr(robot, f.name)
        lines.append(f"{f.name} = {json.dumps(list(value) if isinstance(value, tuple) else value)}"
                     + ("   # T2.2" if f.name == "friction" else ""))
    path = tmp_path / "bare.toml"
    path.write_text("\n".join(lines) + "\n")
    r = runner.invoke(app, ["robustness", "--robot", str(path), "--samples", "1", "--json"])
    assert r.exit_code == 0, r.output
    chosen = json.loads(r.stdout)["perturbed_fields"]
    assert chosen == [n for n in NUMERIC_FIELDS if n not in ("battery_voltage_v", "friction")]
