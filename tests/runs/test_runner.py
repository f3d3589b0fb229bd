"""The one run path (`pawjump.runs.runner`, issue 21 item 1): every run is a RunSetup stepped by
`execute` and measured into one result shape; the runner adds nothing to the physics."""

import warnings

import numpy as np
import pytest

from pawjump.behaviours.profiles import JumpTiming, brake_start_s, running_jump, running_jump_profile
from pawjump.parameters import PRESETS
from pawjump.plant.drake_engine import EngineUnavailable, drake_available
from pawjump.plant.kernel import run_profile
from pawjump.robot.spec import default_robot
from pawjump.runs import runner
from pawjump.runs.jump import JumpResult, Scenario, jump_run_setup, run_jump, simulate
from pawjump.runs.manoeuvres import StandingJumpResult, StandUpResult, stand_up, standing_jump
from pawjump.runs.replay import replay_of
from pawjump.runs.scene import behaviour_run, simulate_run

ROBOT = default_robot()
SHORT = Scenario(duration_s=0.6)   # the acceleration phase and the start of the jump: enough to compare runs
PARAMS = PRESETS["manual"]


@pytest.fixture(scope="module")
def setup():
    return jump_run_setup(PARAMS, ROBOT, SHORT)


@pytest.fixture(scope="module")
def up():
    return stand_up(robot=ROBOT)


def test_execute_steps_exactly_what_the_kernel_steps(setup):
    direct = run_profile(setup.plant, setup.profile, setup.qpos0, stop=setup.stop)
    through = runner.execute(setup)
    assert np.array_equal(through.log, direct.log)
    assert (through.energy_j, through.diverged, through.stop_reason) == (direct.energy_j, direct.diverged,
                                                                         direct.stop_reason)


def test_recording_holds_the_kernels_qpos_frames_at_the_asked_rate(setup):
    every = 20
    direct = run_profile(setup.plant, setup.profile, setup.qpos0, stop=setup.stop, qpos_every=every)
    result = run_jump(PARAMS, ROBOT, SHORT, runner.RunOptions(record_every_steps=every))
    assert np.array_equal(result.recording.qpos_frames, direct.qpos_frames)
    assert result.recording.frame_dt_s == pytest.approx(every * SHORT.timestep_s)
    assert result.recording.plant is setup.plant
    replay = replay_of(result)
    assert np.array_equal(replay.qpos_frames, direct.qpos_frames) and replay.energy_j == direct.energy_j


def test_a_run_without_recording_has_none_and_cannot_be_replayed():
    result = run_jump(PARAMS, ROBOT, SHORT)
    assert result.recording is None and result.qpos_frames is None
    with pytest.raises(ValueError, match="recorded no frames"):
        replay_of(result)


def test_keep_trace_false_drops_only_the_trace():
    kept = simulate(PARAMS, scenario=SHORT)
    dropped = simulate(PARAMS, scenario=SHORT, keep_trace=False)
    assert kept.trace is not None and dropped.trace is None
    assert dropped.metrics == kept.metrics and dropped.jump_height_m == kept.jump_height_m


def test_every_run_returns_the_one_result_shape(up):
    results = [simulate(PARAMS, scenario=SHORT), up, standing_jump(robot=ROBOT),
               simulate_run(behaviour_run("jump", jump=PARAMS, robot=ROBOT, duration_s=0.6))]
    assert [type(r) for r in results] == [JumpResult, StandUpResult, StandingJumpResult, JumpResult]
    for r in results:
        assert isinstance(r, runner.RunResult) and isinstance(r.metrics, dict)
        assert r.metrics["failed"] == r.failed and r.metrics["failure_reason"] == r.failure_reason
        assert r.trace is not None and len(r.trace.time_s) > 100


def test_manoeuvre_attributes_read_their_metrics(up):
    assert up.final_hip_height_m == up.metrics["final_hip_height_m"] > 0.1
    assert up.max_hip_torque_nm == up.metrics["max_hip_torque_nm"] > 0.0
    jump = standing_jump(robot=ROBOT)
    assert jump.front_liftoff_state == jump.metrics["front_liftoff_state"] is not None
    assert jump.takeoff_time_s == jump.metrics["takeoff_time_s"]


def test_calling_metrics_is_deprecated_and_returns_a_copy(up):
    with pytest.warns(DeprecationWarning, match="metrics is a dict now"):
        called = up.metrics()
    assert called == up.metrics and called is not up.metrics


def test_the_jump_setup_carries_the_profiles_own_brake_start():
    timing = JumpTiming(rolling_s=0.3)
    scenario = Scenario(duration_s=0.6, timing=timing)
    setup = jump_run_setup(PARAMS, ROBOT, scenario)
    assert setup.brake_start_s == brake_start_s(PARAMS, 0.3) == PARAMS.t_w + 0.3
    t = np.arange(int(round(1.3 / SHORT.timestep_s))) * SHORT.timestep_s   # past the brake at t_w + 0.3 s
    planned = running_jump(PARAMS, t, SHORT.timestep_s, timing)
    alone = running_jump_profile(PARAMS, t, SHORT.timestep_s, timing)
    assert np.array_equal(planned.profile.wheel_speed_rad_s, alone.wheel_speed_rad_s)
    assert np.array_equal(planned.profile.hip_angle_rad, alone.hip_angle_rad)
    rear = planned.profile.wheel_speed_rad_s[:, 2]
    switch = t[np.flatnonzero(np.diff(rear) != 0.0)]   # the rear wheels' steps: tau + rolling, then the brake
    assert switch[-1] == pytest.approx(planned.brake_start_s, abs=SHORT.timestep_s)


def test_a_behaviour_run_carries_its_brake_start_with_the_approach():
    run = behaviour_run("rolling-jump", robot=ROBOT, start_speed_m_s=0.5, approach_s=0.4)
    assert run.brake_start_s == pytest.approx(run.setting.jump.t_w + run.approach_s)
    assert run.setup.brake_start_s == run.brake_start_s
    assert behaviour_run("jump", robot=ROBOT).brake_start_s == PRESETS["optimized"].t_w   # the default jump


def test_run_options_refuse_an_unknown_engine_and_a_negative_rate():
    with pytest.raises(EngineUnavailable, match="engine: must be one of"):
        runner.RunOptions(engine="bullet")
    with pytest.raises(ValueError, match="record_every_steps"):
        runner.RunOptions(record_every_steps=-1)


@pytest.mark.skipif(not drake_available(), reason="needs the drake extra")
def test_drake_refuses_a_python_stop_callback(setup):
    from dataclasses import replace

    with_callback = replace(setup, should_stop=lambda log, k: False)
    with pytest.raises(EngineUnavailable, match="no Python stop callback"):
        runner.execute(with_callback, runner.RunOptions(engine="drake"))


def test_no_warning_on_the_dict_spelling(up):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        assert dict(up.metrics)["failed"] is up.failed


def test_drake_friction_is_an_option_of_the_drake_engine_only():
    with pytest.raises(ValueError, match="drake_friction: must be one of"):
        runner.RunOptions(drake_friction="ice")
    with pytest.raises(ValueError, match="is Drake's"):
        runner.RunOptions(engine="mujoco", drake_friction="tyre-law")
