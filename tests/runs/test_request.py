"""A run request from options (pawjump.runs.request): which run and scene the simulate options describe,
decided without the command line and without a simulation."""

import pytest

from pawjump.parameters import PRESETS, ParameterError
from pawjump.plant.scene import Scene, box_scene, drop_scene, stairs_scene
from pawjump.runs.request import check_behaviour_preset, scenario_from_options, scene_from_options, uses_scene_run

THESIS_JUMP = dict(behaviour_name="jump", obstacle_length=None, steps=None, step_rise=0.15, step_tread=0.5, drop=None,
                   start_speed=0.0, allow_body_contact="none", duration=None)


def test_the_thesis_jump_at_one_step_needs_no_scene_run():
    assert uses_scene_run(**THESIS_JUMP) is False


@pytest.mark.parametrize("change", [dict(behaviour_name="landing-jump"), dict(obstacle_length=1.0), dict(steps=2),
                                    dict(drop=0.1), dict(start_speed=0.5), dict(allow_body_contact="rear"),
                                    dict(duration=1.0), dict(timing="approach")])
def test_every_option_beyond_the_thesis_jump_needs_a_scene_run(change):
    assert uses_scene_run(**{**THESIS_JUMP, **change}) is True


def test_the_scene_is_the_one_option_given():
    assert scene_from_options(None, 2.5, None, None, 0.15, 0.5, None) == Scene()
    assert scene_from_options(0.1, 2.0, None, None, 0.15, 0.5, None) == box_scene(0.1, 2.0, 3.0)
    assert scene_from_options(0.1, 2.0, 1.0, None, 0.15, 0.5, None) == box_scene(0.1, 2.0, 1.0)
    assert scene_from_options(None, 2.0, None, 3, 0.12, 0.4, None) == stairs_scene(3, 0.12, 0.4, 2.0)
    assert scene_from_options(None, 2.0, None, None, 0.15, 0.5, 0.2) == drop_scene(0.2, 2.0)


def test_two_scenes_or_a_length_without_a_step_are_refused():
    with pytest.raises(ValueError, match="--obstacle-height and --drop: choose one scene"):
        scene_from_options(0.1, 2.0, None, None, 0.15, 0.5, 0.2)
    with pytest.raises(ValueError, match="--obstacle-length: needs --obstacle-height"):
        scene_from_options(None, 2.0, 1.0, None, 0.15, 0.5, None)


def test_open_ground_is_the_default_scenario_with_the_battery_given():
    scenario = scenario_from_options(PRESETS["manual"], None, 37.0, None, 2.5, True)
    assert scenario.obstacle is None and scenario.battery_voltage_v == 37.0 and scenario.duration_s == 2.5


def test_an_untimed_obstacle_rolls_on_after_the_landing():
    scenario = scenario_from_options(PRESETS["manual"], None, None, 0.05, 2.0, False)
    assert (scenario.obstacle.height_m, scenario.obstacle.distance_m) == (0.05, 2.0)
    assert scenario.timing.resume_rolling_s == 0.3 and scenario.duration_s == 1.6
    assert scenario.stop_after_landing_s == 0.3


def test_a_behaviour_preset_refuses_a_behaviour_beside_it():
    check_behaviour_preset("paw-step70", behaviour_given=False)
    with pytest.raises(ParameterError, match="--preset paw-step70: is a behaviour preset; drop --behaviour"):
        check_behaviour_preset("paw-step70", behaviour_given=True)
