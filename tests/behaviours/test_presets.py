"""Each behaviour preset does what its claim (and docs/capability.md) says, asserted on the measured outcome."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.behaviours.presets import BEHAVIOUR_PRESETS, behaviour_preset, preset_scene
from pawjump.cli import app
from pawjump.metrics.outcome import UPRIGHT_MAX_TILT_RAD
from pawjump.parameters import ParameterError
from pawjump.parameters import PRESETS
from pawjump.plant.scene import box_scene
from pawjump.runs.scene import preset_run, simulate_run, timed_run

runner = CliRunner()
DOCS = Path(__file__).resolve().parents[2] / "docs" / "capability.md"


@pytest.fixture(scope="module", params=sorted(BEHAVIOUR_PRESETS))
def ran(request):
    preset = BEHAVIOUR_PRESETS[request.param]
    return preset, simulate_run(preset_run(preset))


def _upright_and_rolling_at_the_end(result, min_speed_m_s):
    """Upright (the metrics' 30 deg) through the last 0.3 s, every wheel touching the
    ground in the last 0.2 s (the springs may still bounce it), and rolling forward."""
    tr, t = result.trace, result.trace.time_s
    assert tr["body_up_z"][-1] > math.cos(UPRIGHT_MAX_TILT_RAD)
    assert np.abs(tr["body_pitch_rad"][t > t[-1] - 0.3]).max() < UPRIGHT_MAX_TILT_RAD
    assert (tr["wheel_normal_force_n"][t > t[-1] - 0.2] > 1.0).any(axis=0).all()
    assert result.metrics["final_speed_m_s"] > min_speed_m_s


def test_preset_does_what_it_claims(ran):
    preset, result = ran
    m = result.metrics
    assert not result.failed, result.failure_reason
    assert m["behaviour"] == preset.behaviour
    if preset.scene_kind == "drop":                    # off the edge, onto the floor below, rolling
        assert m["landed_on_step"] is True
        assert result.trace["cg_x_m"][-1] > preset.scene_args["distance_m"]
        _upright_and_rolling_at_the_end(result, 0.5)
    elif preset.scene_kind == "box":                   # onto the box's top, upright, rolling
        assert m["obstacle_cleared"] is True and m["landed_on_step"] is True
        assert m["rolling_s"] > 0 or m["approach_s"] > 0   # timed from the distance
        _upright_and_rolling_at_the_end(result, preset.rolls_on_m_s)
        if preset.clean_landing:                       # over the edge, not over the corner
            assert m["wheel_off_face_contact_s"] <= 0.01
    elif preset.scene_kind == "stairs":                # up the steps, the last climbed, rolling on it
        assert m["steps_climbed"] == preset.scene_args["steps"] and m["landed_on_step"] is True
        _upright_and_rolling_at_the_end(result, preset.rolls_on_m_s)
    else:                                              # open ground: a jump, landed upright, rolling on
        assert result.jump_height_m > 0.1
        _upright_and_rolling_at_the_end(result, preset.rolls_on_m_s)


@pytest.mark.parametrize("start_speed_m_s", [0.0, 0.5])
def test_rolling_preset_lands_from_any_start_speed_up_to_its_own(start_speed_m_s):
    """rolling120's claim: the same values get onto the 120 mm box and roll on from slower starts too."""
    result = simulate_run(preset_run(BEHAVIOUR_PRESETS["rolling120"], start_speed_m_s=start_speed_m_s))
    assert not result.failed and result.metrics["landed_on_step"] is True
    _upright_and_rolling_at_the_end(result, 1.0)


@pytest.mark.parametrize("distance_m", [1.5, 4.0])
def test_approach_preset_makes_the_same_jump_from_other_distances(distance_m):
    """approach150's claim: approached at its start speed, the jump starts from the same state whatever
    the distance, so it lands on the 150 mm box from 1.5 m and from 4 m as from its own 2.5 m."""
    preset = BEHAVIOUR_PRESETS["approach150"]
    own = simulate_run(preset_run(preset)).metrics
    result = simulate_run(preset_run(preset, scene_overrides={"obstacle_distance": distance_m}))
    m = result.metrics
    assert not result.failed and m["obstacle_cleared"] is True and m["landed_on_step"] is True
    # only the approach at (about: the rolling robot's own speed) its start speed took up the distance
    assert (m["approach_s"] - own["approach_s"]) * preset.start_speed_m_s == pytest.approx(distance_m - 2.5, rel=0.03)
    assert m["step_clearance_m"] > 0.15 and own["step_clearance_m"] > 0.15
    _upright_and_rolling_at_the_end(result, preset.rolls_on_m_s)




@pytest.mark.parametrize("name, start_speed_m_s", [("paw-rolling60", 0.0), ("paw-rolling60", 0.5),
                                                   ("paw-rolling70", 0.0)])
def test_paw_rolling_presets_land_from_slower_starts_too(name, start_speed_m_s):
    """paw-rolling60's and paw-rolling70's claims: the same values land cleanly on their box and roll on
    from slower starts (0 and 0.5 m/s) too."""
    preset = BEHAVIOUR_PRESETS[name]
    result = simulate_run(preset_run(preset, start_speed_m_s=start_speed_m_s))
    m = result.metrics
    assert not result.failed and m["landed_on_step"] is True and m["wheel_off_face_contact_s"] <= 0.01
    _upright_and_rolling_at_the_end(result, preset.rolls_on_m_s)


@pytest.mark.parametrize("name, distance_m", [("paw-step60", 1.5), ("paw-step60", 4.0), ("paw-step70", 1.5)])
def test_paw_step_presets_are_timed_from_other_distances(name, distance_m):
    """The claims of paw-step60 and paw-step70 (from 1.5 to 4 m): the same values, timed from the distance
    alone, land cleanly from the ends of that range too."""
    preset = BEHAVIOUR_PRESETS[name]
    run = timed_run(preset.behaviour, preset.values, box_scene(preset.scene_args["height_m"], distance_m),
                    jump=PRESETS[preset.jump], robot=preset.robot)
    result = simulate_run(run)
    m = result.metrics
    assert m["obstacle_cleared"] is True and m["landed_on_step"] is True and m["wheel_off_face_contact_s"] <= 0.01
    _upright_and_rolling_at_the_end(result, preset.rolls_on_m_s)


def test_paw_step70_lands_at_a_finer_time_step_too():
    """paw-step70's claim: converged in the time step (0.25 ms here; 0.5 ms in the fixture)."""
    from pawjump.runs.jump import Scenario
    result = simulate_run(preset_run(BEHAVIOUR_PRESETS["paw-step70"], scenario=Scenario(timestep_s=0.00025)))
    m = result.metrics
    assert m["obstacle_cleared"] is True and m["landed_on_step"] is True and m["wheel_off_face_contact_s"] <= 0.01
    _upright_and_rolling_at_the_end(result, 1.0)


def test_bundled_paw_presets_run_on_the_bundled_paw():
    out = runner.invoke(app, ["simulate", "--preset", "paw-step60", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["robot"] == "PAW" and data["behaviour"] == "flight-law-jump"
    assert data["landed_on_step"] is True and data["obstacle_cleared"] is True


def test_box_presets_roll_over_the_corner_not_up_the_face(ran):
    """The box presets' rear tyres touch the near face only briefly (rolling over the corner, as the
    claims say), not a climb of the face by friction (0.11 s and more in the first round's 150 mm search)."""
    preset, result = ran
    if preset.scene_kind == "box":
        assert result.metrics["wheel_off_face_contact_s"] < 0.1


def test_every_preset_is_documented_with_its_command():
    text = DOCS.read_text()
    for preset in BEHAVIOUR_PRESETS.values():
        assert preset.command in text, preset.name


def test_cli_runs_a_preset_on_its_robot():
    out = runner.invoke(app, ["simulate", "--preset", "stepdown150", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["robot"] == "PAW-light-drive" and data["behaviour"] == "step-down" and data["params"] is None
    assert data["landed_on_step"] is True


def test_cli_runs_a_preset_in_a_scene_given_beside_it():
    """Scene options beside a behaviour preset replace its scene's values: here a 100 mm box instead of
    80 mm, still 2 m ahead (the preset's distance), timed from that distance."""
    out = runner.invoke(app, ["simulate", "--preset", "step80", "--obstacle-height", "0.1", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["scene"] == "box" and data["behaviour"] == "landing-jump"
    assert data["step_clearance_m"] > 0.1   # cleared the higher box's edge, so it was there


def test_cli_refuses_a_behaviour_beside_a_preset():
    out = runner.invoke(app, ["simulate", "--preset", "step80", "--behaviour", "rolling-jump"])
    assert out.exit_code == 2
    assert "--preset step80: is a behaviour preset; drop --behaviour" in out.output


def test_preset_scene_keeps_what_the_options_do_not_give():
    step80 = behaviour_preset("step80")
    assert preset_scene(step80, {}) == ("box", {"height_m": 0.08, "distance_m": 2.0})
    assert preset_scene(step80, {"obstacle_distance": 3.0}) == ("box", {"height_m": 0.08, "distance_m": 3.0})
    assert preset_scene(step80, {"drop": 0.1}) == ("drop", {"height_m": 0.1, "distance_m": 2.0})
    assert preset_scene(step80, {"steps": 2}) == ("stairs", {"rise_m": 0.15, "tread_m": 0.5, "distance_m": 2.0, "steps": 2})
    assert preset_scene(behaviour_preset("landing139"), {"obstacle_height": 0.1, "obstacle_distance": 2.5}) == (
        "box", {"length_m": 3.0, "height_m": 0.1, "distance_m": 2.5})


@pytest.mark.parametrize("preset, options, message", [
    ("stepdown150", {"steps": 2, "drop": 0.1}, "two scenes"),
    ("landing139", {"obstacle_distance": 2.0}, "open ground"),
    ("landing139", {"obstacle_height": 0.1}, "needs distance_m"),
    ("step80", {"wheel": 1.0}, "unknown 'wheel'"),
])
def test_preset_scene_refuses_what_cannot_be_built(preset, options, message):
    with pytest.raises(ParameterError, match=message):
        preset_scene(behaviour_preset(preset), options)


def test_unknown_preset_names_the_presets():
    with pytest.raises(ParameterError, match="behaviour presets: .*stepdown150"):
        behaviour_preset("nope")


@pytest.mark.parametrize("name", ["approach150", "stairs150", "paw-stairs60"])
def test_approach_presets_hold_when_the_step_is_halved(name):
    """Numerically clean: at 0.25 ms the approach presets still end on their last top, upright (measured:
    at 0.125 ms too; step80 and land150 do not, see docs/capability.md)."""
    from pawjump.runs.jump import Scenario

    preset = BEHAVIOUR_PRESETS[name]
    result = simulate_run(preset_run(preset, scenario=Scenario(timestep_s=2.5e-4)))
    assert not result.failed and result.metrics["landed_on_step"] is True
    if preset.scene_kind == "stairs":
        assert result.metrics["steps_climbed"] == preset.scene_args["steps"]


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="a step artefact: step80 lands on its 80 mm box at 0.5 ms (143 mm clearance) but at "
                   "0.25 ms clears it (129 mm) without ending on the top; so under round 4's box contact too")
def test_step80_lands_when_the_step_is_halved():
    from pawjump.runs.jump import Scenario

    result = simulate_run(preset_run(BEHAVIOUR_PRESETS["step80"], scenario=Scenario(timestep_s=2.5e-4)))
    assert result.metrics["landed_on_step"] is True


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="a step artefact: land150 lands on its 150 mm box at 0.5 ms but at 0.25 ms clears "
                   "it (170 mm) without ending on the top; so under round 4's box contact too")
def test_land150_lands_when_the_step_is_halved():
    from pawjump.runs.jump import Scenario

    result = simulate_run(preset_run(BEHAVIOUR_PRESETS["land150"], scenario=Scenario(timestep_s=2.5e-4)))
    assert result.metrics["landed_on_step"] is True


# ------------------------------------------------------------------------------- the one preset namespace

def test_one_namespace_holds_every_preset_and_keeps_jump_presets_as_jump_params():
    import pawjump
    from pawjump.parameters import JumpParams

    assert list(pawjump.PRESETS) == [*PRESETS, *BEHAVIOUR_PRESETS]
    assert isinstance(pawjump.PRESETS["manual"], JumpParams) and pawjump.PRESETS["manual"] == PRESETS["manual"]
    assert pawjump.PRESETS["paw-step70"] is BEHAVIOUR_PRESETS["paw-step70"]
    assert pawjump.JUMP_PRESETS is PRESETS
    for name in pawjump.PRESETS:   # each carries its robot and scene
        entry = pawjump.PRESETS.entry(name)
        assert entry.robot in ("paw", "paw-light-drive") and entry.scene_kind in ("open", "box", "stairs", "drop")
        assert isinstance(entry.params, JumpParams) and entry.claim
    step70 = pawjump.PRESETS.entry("paw-step70")
    assert (step70.kind, step70.robot, step70.scene_kind) == ("behaviour", "paw", "box")
    assert step70.params.t_w == BEHAVIOUR_PRESETS["paw-step70"].values["t_w"]   # its own jump parameters
    with pytest.raises(KeyError, match="physical-wide.*paw-step70"):
        pawjump.PRESETS["nope"]
    with pytest.raises(ParameterError, match="jump presets: manual.*behaviour presets: .*paw-step70"):
        pawjump.PRESETS.entry("nope")
    with pytest.raises(ParameterError, match="'manual' is a jump-parameter preset"):
        behaviour_preset("manual")


def test_preset_run_takes_a_name():
    by_name = preset_run("landing139")   # open ground: nothing to time, so nothing simulated here
    by_preset = preset_run(BEHAVIOUR_PRESETS["landing139"])
    assert by_name.behaviour.name == by_preset.behaviour.name == "landing-jump"
    assert by_name.robot.name == by_preset.robot.name and by_name.scene.kind == "open"
    assert np.array_equal(by_name.profile.time_s, by_preset.profile.time_s)
    thesis = preset_run("manual")   # a jump-parameter preset: the thesis jump on its robot, in open ground
    assert thesis.behaviour.name == "jump" and thesis.setting.jump == PRESETS["manual"] and thesis.robot.name == "PAW"
    with pytest.raises(ParameterError, match="preset: unknown 'nope'"):
        preset_run("nope")


@pytest.mark.parametrize("command", [["simulate"], ["animate", "--out", "x.gif"], ["view"], ["robustness"],
                                     ["sensitivity", "--vary", "t_w=0.7"]])
def test_every_preset_option_lists_every_preset(command):
    result = runner.invoke(app, [*command, "--preset", "nope"])
    assert result.exit_code == 2
    assert "preset: unknown 'nope'" in result.stderr and "physical-wide" in result.stderr
    assert "paw-step70" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_optimize_start_takes_any_preset():
    """optimize --start seeds with any preset's eight jump parameters: a behaviour preset's are its own."""
    from pawjump.optimize.registry import start_preset
    from pawjump.optimize.space import OptimizeError, default_space

    space = default_space()
    assert start_preset("physical-wide", space) == PRESETS["physical-wide"].as_dict()
    seed = start_preset("paw-step70", space)
    assert seed["t_w"] == BEHAVIOUR_PRESETS["paw-step70"].values["t_w"] and set(seed) == set(space.names)
    with pytest.raises(OptimizeError, match="start: unknown preset 'nope'.*paw-step70"):
        start_preset("nope", space)
