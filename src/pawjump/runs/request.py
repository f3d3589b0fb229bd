"""A run request from options: which run the options of `pawjump simulate` / `animate` / `view` describe.

The command line parses its options and calls these; what they mean (a thesis jump at a timed step, or a
behaviour in a scene; which scene; what a behaviour preset replaces) is decided here, so a script asks
for the same run with the same words.
"""

from __future__ import annotations

from dataclasses import replace

from pawjump.parameters import ParameterError


def scenario_from_options(params, spec, battery_v, obstacle_height, obstacle_distance, time_to_obstacle):
    """The Scenario the simulate/animate options describe (an obstacle run lasts 1.6 s plus the rolling)."""
    from pawjump.behaviours.profiles import JumpTiming
    from pawjump.plant.model import Obstacle
    from pawjump.runs.jump import Scenario, plan_for_obstacle

    scenario = Scenario(battery_voltage_v=battery_v)
    if obstacle_height is None:
        return scenario
    obstacle = Obstacle(height_m=obstacle_height, distance_m=obstacle_distance)
    timing = (plan_for_obstacle(params, obstacle, robot=spec, scenario=scenario) if time_to_obstacle
              else JumpTiming(resume_rolling_s=0.3))
    return Scenario(battery_voltage_v=battery_v, obstacle=obstacle, timing=timing, duration_s=1.6,
                    stop_after_landing_s=0.3)


def uses_scene_run(*, behaviour_name, obstacle_length, steps, step_rise, step_tread, drop, start_speed,
                   allow_body_contact, duration, timing="run-up") -> bool:
    """Whether the options need `pawjump.runs.scene` (a behaviour or scene beyond the thesis jump at one step)."""
    return (behaviour_name != "jump" or obstacle_length is not None or steps is not None or drop is not None
            or start_speed != 0.0 or allow_body_contact != "none" or duration is not None or timing != "run-up")


def scene_from_options(obstacle_height, obstacle_distance, obstacle_length, steps, step_rise, step_tread, drop):
    """The Scene the options describe (one of --obstacle-height, --steps, --drop, or open ground)."""
    from pawjump.plant.scene import Scene, box_scene, drop_scene, stairs_scene

    chosen = [name for name, v in (("--obstacle-height", obstacle_height), ("--steps", steps), ("--drop", drop))
              if v is not None]
    if len(chosen) > 1:
        raise ValueError(f"{' and '.join(chosen)}: choose one scene (a step, stairs or a drop)")
    if obstacle_length is not None and obstacle_height is None:
        raise ValueError("--obstacle-length: needs --obstacle-height")
    if obstacle_height is not None:
        return box_scene(obstacle_height, obstacle_distance, 3.0 if obstacle_length is None else obstacle_length)
    if steps is not None:
        return stairs_scene(steps, step_rise, step_tread, obstacle_distance)
    if drop is not None:
        return drop_scene(drop, obstacle_distance)
    return Scene()


def scene_run_from_options(params, values, spec, battery_v, obstacle_height, obstacle_distance, time_to_obstacle, *,
                           keep_trace, behaviour_name, obstacle_length, steps, step_rise, step_tread, drop,
                           start_speed, allow_body_contact, duration, timing="run-up"):
    """`pawjump.runs.scene.run_behaviour` for the simulate options; a jump towards a step or stairs is timed
    from the distance to the first face (steady rolling at omega1), and the thesis jump rolls on after."""
    from pawjump.runs.jump import Scenario
    from pawjump.runs.scene import simulate_run, timed_run

    scene = scene_from_options(obstacle_height, obstacle_distance, obstacle_length, steps, step_rise, step_tread, drop)
    run = timed_run(behaviour_name, values, scene, jump=params, robot=spec, scenario=Scenario(battery_voltage_v=battery_v),
                    start_speed_m_s=start_speed, allow_body_contact=allow_body_contact, duration_s=duration,
                    time_to_obstacle=time_to_obstacle, timing_mode=timing)
    return simulate_run(run, keep_trace=keep_trace)


def check_behaviour_preset(preset_name: str, *, behaviour_given: bool) -> None:
    """A behaviour preset is its behaviour: --behaviour beside it is refused."""
    if behaviour_given:
        raise ParameterError(f"--preset {preset_name}: is a behaviour preset; drop --behaviour")


def behaviour_preset_run(preset_name, values, robot, battery_v, duration, *, scene_overrides=None, start_speed=None,
                         timing=None):
    """The `BehaviourRun` of behaviour preset ``preset_name`` (`pawjump.behaviours.presets`) with the
    parameter ``values`` (NAME: value, the --set overrides) and ``robot``; ``scene_overrides`` (the scene
    options given on the command line) and ``start_speed`` (m/s) replace its scene's values."""
    from pawjump.behaviours.presets import behaviour_preset
    from pawjump.runs.jump import Scenario
    from pawjump.runs.scene import preset_run

    return preset_run(behaviour_preset(preset_name), values=values, robot=robot,
                      scenario=Scenario(battery_voltage_v=battery_v), duration_s=duration,
                      start_speed_m_s=start_speed, scene_overrides=scene_overrides, timing_mode=timing)


def with_outcome(result, spec, obstacle_height, obstacle_distance):
    """``result`` (a thesis jump from `simulate`, with its trace) with the outcome metrics of its scene added."""
    from pawjump.plant.scene import Scene, box_scene
    from pawjump.runs.scene import outcome_for

    scene = Scene() if obstacle_height is None else box_scene(obstacle_height, obstacle_distance)
    return replace(result, metrics={**result.metrics, **outcome_for(result, spec, scene)})
