"""Behaviours beyond the five phases (pawjump.behaviours.registry) and runs in scenes (pawjump.runs.scene)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.behaviours.profiles import running_jump_profile
from pawjump.cli import app
from pawjump.parameters import PRESETS, ParameterError
from pawjump.robot.spec import load_robot
from pawjump.behaviours.registry import BEHAVIOURS, Setting, behaviour, check_start_speed, split_values, time_to_cover_s
from pawjump.plant.scene import Scene, drop_scene
from pawjump.runs.scene import run_behaviour
from pawjump.runs.jump import time_grid

ROBOT = load_robot("paw-light-drive")
P = PRESETS["optimized"]
DT = 5e-4


@pytest.mark.parametrize("name", [n for n, b in BEHAVIOURS.items() if b.registry.parameters])
def test_registries_validate_bounds(name):
    reg = behaviour(name).registry
    assert reg.validate({}, name) == reg.nominal()
    for p in reg.parameters:
        assert reg.validate({p.name: p.upper}, name)[p.name] == p.upper
        for bad in (p.upper + 0.01 * (p.upper - p.lower) + 1e-6, p.lower - 0.01 * (p.upper - p.lower) - 1e-6):
            with pytest.raises(ParameterError, match=rf"^{p.name}: .* outside the allowed range \[") as exc:
                reg.validate({p.name: bad}, name)
            assert "\n" not in str(exc.value)
    with pytest.raises(ParameterError, match=f"unknown parameter 'nope' for behaviour '{name}'"):
        reg.validate({"nope": 1.0}, name)
    assert reg.bounds_array().shape == (len(reg.parameters), 2)


def test_jump_parameters_belong_only_to_behaviours_built_on_the_jump():
    assert split_values(behaviour("landing-jump"), {"t_w": 0.7, "swing_s": 0.1}) == ({"t_w": 0.7}, {"swing_s": 0.1})
    with pytest.raises(ParameterError, match="unknown parameter 't_w' for behaviour 'step-down'"):
        split_values(behaviour("step-down"), {"t_w": 0.7})
    with pytest.raises(ParameterError, match="behaviour: unknown 'hop'; allowed: jump, "):
        behaviour("hop")


def test_start_speed_rules():
    assert check_start_speed(behaviour("rolling-jump"), 0.8) == 0.8
    with pytest.raises(ParameterError, match=r"start_speed_m_s: must be in \[0, 3\] m/s"):
        check_start_speed(behaviour("rolling-jump"), -0.1)
    with pytest.raises(ParameterError, match="behaviour 'jump' starts from standstill"):
        check_start_speed(behaviour("jump"), 0.5)


def test_landing_jump_is_the_thesis_jump_until_its_landing_routine_starts():
    t = time_grid(2.0, DT)
    b = behaviour("landing-jump")
    values = b.registry.validate({}, b.name)
    landing = b.profile(Setting(values, P, t, DT, ROBOT, Scene()))
    thesis = running_jump_profile(P, t, DT)
    start = int(np.searchsorted(t, P.t_r2 + values["land_delay_s"]))
    np.testing.assert_array_equal(landing.hip_angle_rad[:start], thesis.hip_angle_rad[:start])
    np.testing.assert_array_equal(landing.wheel_speed_rad_s[:start], thesis.wheel_speed_rad_s[:start])
    end = start + int(values["spin_s"] / DT) + 2
    np.testing.assert_allclose(landing.wheel_speed_rad_s[end:], values["land_speed_ratio"] * P.omega1)
    assert landing.wheel_enabled[start:].all()


def test_time_to_cover():
    assert time_to_cover_s(2.0, 1.0, 1.0, 0.5) == pytest.approx(2.0)
    assert time_to_cover_s(0.25, 0.0, 1.0, 1.0) == pytest.approx(np.sqrt(0.5))   # x = t^2 / 2
    assert time_to_cover_s(1.5, 0.0, 1.0, 1.0) == pytest.approx(2.0)             # 0.5 m ramping, 1 m steady


def _cg_speed(trace, t0, t1):
    t, x = trace.time_s, trace["cg_x_m"]
    i, j = np.searchsorted(t, [t0, t1])
    return (x[j] - x[i]) / (t[j] - t[i])


def test_rolling_start_rolls_at_its_speed_from_the_start_and_reaches_omega1_before_the_jump():
    v0 = 0.8
    rolling = run_behaviour("rolling-jump", robot=ROBOT, start_speed_m_s=v0, duration_s=0.6)
    standing = run_behaviour("rolling-jump", robot=ROBOT, start_speed_m_s=0.0, duration_s=0.6)
    tr = rolling.trace
    assert _cg_speed(tr, 0.0, 0.05) == pytest.approx(v0, rel=0.15)                  # rolling from t = 0
    assert _cg_speed(standing.trace, 0.0, 0.05) < 0.3 * v0                          # a standing start is not
    # rolling on at the start speed (omega1 = v0 / r, legs held in the crouch): it keeps that speed, no skid
    steady = {"roll_front_rad": -1.05, "roll_rear_rad": P.delta_r1, "omega1": v0 / ROBOT.wheel_radius_m}
    still_legs = run_behaviour("rolling-jump", steady, robot=ROBOT, start_speed_m_s=v0, duration_s=0.6).trace
    assert _cg_speed(still_legs, 0.3, 0.5) == pytest.approx(v0, rel=0.05)
    k = int(0.5 / DT)
    rolled_m = ROBOT.wheel_radius_m * np.trapezoid(still_legs["wheel_speed_rad_s"][:k], still_legs.time_s[:k], axis=0)
    moved_m = still_legs["cg_x_m"][k - 1] - still_legs["cg_x_m"][0]
    np.testing.assert_allclose(rolled_m, moved_m, rtol=0.05)          # the wheels roll the distance moved: no skid
    run_speed = P.omega1 * ROBOT.wheel_radius_m
    assert _cg_speed(tr, 0.45, 0.5) == pytest.approx(run_speed, rel=0.15)           # at speed before the thrust (tau)


def test_step_down_needs_a_drop_and_lands_below_it():
    with pytest.raises(ParameterError, match="step-down: needs a drop scene"):
        run_behaviour("step-down", robot=ROBOT)
    result = run_behaviour("step-down", robot=ROBOT, scene=drop_scene(0.15, 1.5), keep_trace=False)
    assert {"landed_on_step", "obstacle_cleared", "final_speed_m_s", "max_landing_impact_n"} <= set(result.metrics)
    assert result.metrics["scene"] == "drop" and result.metrics["behaviour"] == "step-down"


def test_simulate_cli_runs_a_behaviour_in_a_scene_and_prints_the_outcome():
    runner = CliRunner()
    out = runner.invoke(app, ["simulate", "--robot", "paw-light-drive", "--behaviour", "step-down", "--drop", "0.15",
                              "--obstacle-distance", "1.5", "--set", "roll_speed_rad_s=15", "--json"])
    assert out.exit_code == 0, out.output
    payload = json.loads(out.stdout)
    assert payload["behaviour_params"]["roll_speed_rad_s"] == 15.0
    for key in ("obstacle_cleared", "landed_on_step", "final_speed_m_s", "max_landing_impact_n"):
        assert key in payload
    bad = runner.invoke(app, ["simulate", "--steps", "2", "--drop", "0.1"])
    assert bad.exit_code == 2 and "choose one scene" in bad.output


def test_step_search_space_is_the_jump_bounds_and_the_behaviour_registry():
    from pawjump.optimize.step_search import search_space
    from pawjump.parameters import JUMP_PARAMETERS

    space = search_space("landing-jump")
    reg = behaviour("landing-jump").registry
    assert space.names == tuple(p.name for p in JUMP_PARAMETERS) + reg.names
    np.testing.assert_array_equal(space.upper[8:], reg.bounds_array()[:, 1])
    assert search_space("step-down").names == behaviour("step-down").registry.names


def test_step_search_scores_several_distances_by_their_mean_and_reports_the_worst(monkeypatch):
    from pawjump.optimize import step_search

    by_distance = {1.5: 3.0, 2.5: 1.0, 3.5: 2.0}
    monkeypatch.setattr(step_search, "step_score",
                        lambda name, values, h, d, robot, **kw: (by_distance[d], {"landed_on_step": by_distance[d] == 3.0}))
    score, metrics = step_search.distances_score("landing-jump", {}, 0.15, [1.5, 2.5, 3.5], "paw-light-drive")
    assert score == pytest.approx(2.0)
    assert metrics["worst_distance_m"] == 2.5 and metrics["landed_on_step"] is False
    assert metrics["scores_by_distance"] == {"1.5": 3.0, "2.5": 1.0, "3.5": 2.0}


@pytest.mark.parametrize("text, expected", [("2.5", [2.5]), ("1.5,2.5, 3.5", [1.5, 2.5, 3.5])])
def test_step_search_distance_list(text, expected):
    from pawjump.optimize.step_search import parse_distances

    assert parse_distances(text) == expected


@pytest.mark.parametrize("text", ["", "far", "1.5,,x"])
def test_step_search_refuses_a_bad_distance_list(text):
    from pawjump.optimize.step_search import parse_distances

    with pytest.raises(ParameterError, match="distance: a distance or comma-separated distances in m"):
        parse_distances(text)


def test_an_approach_delays_the_behaviour_behind_steady_rolling():
    from pawjump.behaviours.profiles import with_approach
    from pawjump.runs.scene import behaviour_run

    run = behaviour_run("rolling-jump", robot=ROBOT, start_speed_m_s=0.5)
    p, m, w = run.profile, 400, 0.5 / ROBOT.wheel_radius_m
    late = with_approach(p, m, w, DT)
    assert len(late.time_s) == len(p.time_s) + m and late.time_s[m] == pytest.approx(m * DT)
    np.testing.assert_array_equal(late.hip_angle_rad[:m], np.broadcast_to(p.hip_angle_rad[0], (m, 4)))
    np.testing.assert_array_equal(late.hip_angle_rad[m:], p.hip_angle_rad)
    np.testing.assert_array_equal(late.wheel_speed_rad_s[:m], w)
    np.testing.assert_allclose(late.wheel_angle_rad[m:], p.wheel_angle_rad + w * m * DT)
    assert np.all(np.diff(late.wheel_angle_rad[: m + 1], axis=0) == pytest.approx(w * DT))
    assert with_approach(p, 0, w, DT) is p


def test_an_approach_moves_the_rolling_jump_on_by_its_speed_times_its_length():
    """From a rolling start the robot is in steady rolling, so an approach of T s at v moves the whole
    jump v T further on and changes nothing else of it (the basis of `--timing approach`)."""
    from pawjump.runs.scene import behaviour_run, simulate_run

    runs = [simulate_run(behaviour_run("rolling-jump", robot=ROBOT, start_speed_m_s=0.5, approach_s=t), keep_trace=False)
            for t in (0.0, 1.0)]
    m0, m1 = runs[0].metrics, runs[1].metrics
    assert m1["approach_s"] == 1.0 and m0["approach_s"] == 0.0
    assert m1["crossing_x_m"] - m0["crossing_x_m"] == pytest.approx(0.5, abs=0.02)
    assert m1["takeoff_time_s"] - m0["takeoff_time_s"] == pytest.approx(1.0, abs=0.01)
    assert runs[1].jump_height_m == pytest.approx(runs[0].jump_height_m, abs=0.002)


@pytest.mark.parametrize("name, speed, message", [
    ("jump", 0.0, "needs a start speed above 0 and a behaviour that starts rolling"),
    ("rolling-jump", 0.0, "needs a start speed above 0"),
])
def test_an_approach_needs_a_rolling_start(name, speed, message):
    from pawjump.runs.scene import behaviour_run

    with pytest.raises(ParameterError, match=message):
        behaviour_run(name, robot=ROBOT, start_speed_m_s=speed, approach_s=1.0)


def test_timing_mode_is_checked():
    from pawjump.plant.scene import box_scene
    from pawjump.runs.scene import timed_run

    with pytest.raises(ParameterError, match="timing: must be one of run-up, approach"):
        timed_run("rolling-jump", None, box_scene(0.1, 2.5), robot=ROBOT, start_speed_m_s=0.5, timing_mode="early")


def test_simulate_cli_refuses_an_approach_without_a_rolling_start():
    out = CliRunner().invoke(app, ["simulate", "--timing", "approach", "--obstacle-height", "0.1"])
    assert out.exit_code == 2
    assert "approach: needs a start speed above 0 and a behaviour that starts rolling" in out.output


def test_simulate_cli_times_a_rolling_start_by_its_approach():
    out = CliRunner().invoke(app, ["simulate", "--preset", "approach150", "--obstacle-distance", "3.0", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["rolling_s"] == 0.0 and data["approach_s"] > 1.0   # its own 2.5 m takes 0.82 s at 1 m/s; 0.5 m more


def test_later_jumps_of_the_approach_stairs_arm_their_flight_law_on_their_own_takeoff():
    from pawjump.plant.flight_law import REARM
    from pawjump.runs.scene import behaviour_run, rearmed

    law = behaviour_run("rolling-flight-law-jump", robot=ROBOT, start_speed_m_s=0.5).profile
    again = rearmed(law)
    on = law.law_on > 0.5
    assert on.any() and np.all(again.law_on[on] == REARM) and np.all(again.law_on[~on] == 0.0)
    plain = behaviour_run("rolling-jump", robot=ROBOT, start_speed_m_s=0.5).profile
    assert rearmed(plain) is plain


def test_step_search_wide_bounds_and_graded_face():
    """--bounds wide searches the jump parameters within parameters.WIDE_BOUNDS (physical-wide lies inside, not
    inside Table 5.4's); --graded-face weights the landing bonuses by the face-contact limit over the contact."""
    from pawjump.optimize.step_search import face_weight, search_space
    from pawjump.parameters import wide_bounds

    wide = search_space("flight-law-jump", wide=True)
    assert wide.bounds["omega3"] == wide_bounds()["omega3"]
    assert wide.names == search_space("flight-law-jump").names
    pw = PRESETS["physical-wide"].as_dict()
    assert all(wide.bounds[k][0] <= v <= wide.bounds[k][1] for k, v in pw.items())
    table = search_space("flight-law-jump")
    assert not all(table.bounds[k][0] <= v <= table.bounds[k][1] for k, v in pw.items())
    assert face_weight(0.005, 0.01, graded=False) == face_weight(0.005, 0.01, graded=True) == 1.0
    assert face_weight(0.04, 0.01, graded=False) == 0.0
    assert face_weight(0.04, 0.01, graded=True) == pytest.approx(0.25)
    assert face_weight(0.04, None, graded=False) == 1.0


def test_rolling_flight_law_jump_is_the_flight_law_jump_after_its_rolling_start():
    """The rolling start changes only the acceleration phase (wheels from v0 / r, hips from the rolling
    pose); from tau on the profile, the flight law's columns included, is the flight-law jump's."""
    t = time_grid(2.0, DT)
    rolling, plain = behaviour("rolling-flight-law-jump"), behaviour("flight-law-jump")
    assert rolling.rolling_start and not plain.rolling_start
    v_roll = rolling.registry.validate({}, rolling.name)
    v_plain = plain.registry.validate({}, plain.name)
    a = rolling.profile(Setting(v_roll, P, t, DT, ROBOT, Scene(), 0.8))
    b = plain.profile(Setting(v_plain, P, t, DT, ROBOT, Scene()))
    tau = int(np.searchsorted(t, 0.5))
    np.testing.assert_array_equal(a.hip_angle_rad[tau:], b.hip_angle_rad[tau:])
    np.testing.assert_array_equal(a.wheel_speed_rad_s[tau:], b.wheel_speed_rad_s[tau:])
    np.testing.assert_array_equal(a.law_on, b.law_on)
    assert a.wheel_speed_rad_s[0, 0] == pytest.approx(0.8 / ROBOT.wheel_radius_m)
    np.testing.assert_allclose(a.hip_angle_rad[0], rolling.initial_hips(Setting(v_roll, P, t, DT, ROBOT, Scene())))


def test_the_behaviour_option_names_every_behaviour():
    from pawjump.cli.sim import BEHAVIOUR_HELP

    assert all(name in BEHAVIOUR_HELP.split(": ", 1)[1] for name in BEHAVIOURS)
