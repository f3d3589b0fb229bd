import math
import warnings

import mujoco
import numpy as np
import pytest

from pawjump.behaviours.profiles import running_jump_profile
from pawjump.plant.control import Profile
from pawjump.plant.kernel import plant_for, run_profile
from pawjump.plant.legs import FRONT
from pawjump.runs.manoeuvres import stand_up, standing_jump
from pawjump.plant.model import build_plant, static_crouch_pose
from pawjump.parameters import PRESETS, JumpParams, ParameterError
from pawjump.robot.spec import default_robot
from pawjump.runs.jump import Scenario, simulate, simulate_many, time_grid
from pawjump.plant.trace import COL

ROBOT = default_robot()


@pytest.fixture(scope="module")
def optimized():
    return simulate(PRESETS["optimized"])


@pytest.fixture(scope="module")
def manual():
    return simulate(PRESETS["manual"])


def _hold_profile(hip_angles, n, dt):
    t = np.arange(n) * dt
    zeros = np.zeros((n, 4))
    return Profile(time_s=t, hip_angle_rad=np.tile(hip_angles, (n, 1)), hip_rate_rad_s=zeros,
                   wheel_angle_rad=zeros, wheel_speed_rad_s=zeros, wheel_enabled=np.ones((n, 4)),
                   wheel_reanchor=zeros)


def test_model_steps_without_mujoco_warnings():
    plant = plant_for(ROBOT, 5e-4)
    data = mujoco.MjData(plant.model)
    data.qpos[:] = static_crouch_pose(plant, np.zeros(4))
    for _ in range(2000):
        mujoco.mj_step(plant.model, data)
    assert all(w.number == 0 for w in data.warning)


def test_static_sag_of_each_leg_under_the_robot_weight():
    hips = np.zeros(4)
    plant = plant_for(ROBOT, 5e-4)
    out = run_profile(plant, _hold_profile(hips, 3000, 5e-4), static_crouch_pose(plant, hips))
    last = out.log[-400:]
    sag = last[:, COL["leg_compression_m_fl"]:COL["leg_compression_m_fl"] + 4].mean(axis=0)
    normal = last[:, COL["wheel_normal_force_n_fl"]:COL["wheel_normal_force_n_fl"] + 4].mean(axis=0)
    weight = ROBOT.total_mass_kg * 9.81
    assert normal.sum() == pytest.approx(weight, rel=0.01)
    lower_weight = (ROBOT.leg_mass_kg * (1 - ROBOT.leg_upper_mass_fraction)) * 9.81   # below the spring
    expected = (normal - lower_weight) / ROBOT.leg_stiffness_n_m
    assert sag == pytest.approx(expected, rel=0.05)
    assert sag == pytest.approx(weight / 4 / ROBOT.leg_stiffness_n_m, rel=0.15)


def test_robot_holds_its_crouch_without_drifting():
    p = PRESETS["manual"]
    hips = np.where(FRONT, -1.05, p.delta_r1)
    plant = plant_for(ROBOT, 5e-4)
    out = run_profile(plant, _hold_profile(hips, 3000, 5e-4), static_crouch_pose(plant, hips))
    x = out.log[:, COL["body_x_m"]]
    pitch = out.log[:, COL["body_pitch_rad"]]
    hip = out.log[:, COL["hip_angle_rad_fl"]:COL["hip_angle_rad_fl"] + 4]
    shaft = out.log[:, COL["shaft_angle_rad_fl"]:COL["shaft_angle_rad_fl"] + 4]
    after = slice(1000, None)    # after 0.5 s of settling
    assert np.ptp(x[after]) < 0.002
    assert np.ptp(pitch[after]) < 0.005
    assert np.ptp(hip[after], axis=0).max() < 0.02         # slow settling as the PID integral takes the load
    assert np.abs(shaft[-1] - hips).max() < 0.05          # encoder angle: proportional droop under load, Kp = 200
    assert np.abs(hip[-1] - hips).max() < 0.1             # the leg differs by the belt's static stretch


def test_same_parameters_give_an_identical_trace(optimized):
    again = simulate(PRESETS["optimized"])
    assert np.array_equal(again.trace.data, optimized.trace.data)
    assert again.metrics == optimized.metrics


def test_finer_step_gives_the_same_jump(optimized):
    """Halving the step keeps the outcome of the bundled PAW's optimized preset: no takeoff at either step
    (issue 9 round 2), within 2 mm, the same peak compression, wheel speed and body pitch."""
    fine = simulate(PRESETS["optimized"], scenario=Scenario(timestep_s=2.5e-4))
    assert fine.failed == optimized.failed is False
    assert fine.jump_height_m == pytest.approx(optimized.jump_height_m, abs=0.002)
    assert fine.metrics["step_clearance_m"] == pytest.approx(optimized.metrics["step_clearance_m"], abs=0.002)
    assert fine.metrics["max_rear_leg_compression_m"] == pytest.approx(optimized.metrics["max_rear_leg_compression_m"], abs=0.001)
    assert fine.metrics["max_rear_wheel_speed_rad_s"] == pytest.approx(optimized.metrics["max_rear_wheel_speed_rad_s"], rel=0.01)
    assert fine.metrics["max_body_pitch_rad"] == pytest.approx(optimized.metrics["max_body_pitch_rad"], abs=0.01)


# The bundled (physical) PAW does not take off (docs/calibration.md), so takeoff timing and crossing heights
# are checked on PAW-light-drive, the robot that jumps.
LIGHT = "paw-light-drive"


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="not converged on PAW-light-drive: optimized takeoff 0.9515 s at 0.5 ms, "
                   "0.9445 s at 0.25 ms, 0.94275 s at 0.125 ms (7.0 ms apart at the default step; its light "
                   "carriage on the stiff 0.05 m/s tyre grip is the step-sensitive part)")
def test_finer_step_gives_the_same_takeoff_time_within_one_step():
    coarse = simulate(PRESETS["optimized"], robot=LIGHT, keep_trace=False)
    fine = simulate(PRESETS["optimized"], robot=LIGHT, scenario=Scenario(timestep_s=2.5e-4), keep_trace=False)
    assert coarse.metrics["takeoff_time_s"] is not None
    assert fine.metrics["takeoff_time_s"] == pytest.approx(coarse.metrics["takeoff_time_s"], abs=5e-4)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="not converged on PAW-light-drive at 0.5 ms: manual preset 68.57 mm at "
                   "0.5 ms, 71.95 mm at 0.25 ms, 72.89 mm at 0.125 ms (step_clearance 83.13 / 83.18 / 82.66 mm: "
                   "the continuous metric is converged within 0.5 mm, the crossing height is not)")
def test_finer_step_gives_the_same_manual_jump_height():
    coarse = simulate(PRESETS["manual"], robot=LIGHT, keep_trace=False)
    fine = simulate(PRESETS["manual"], robot=LIGHT, scenario=Scenario(timestep_s=2.5e-4), keep_trace=False)
    assert coarse.jump_height_m > 0
    assert fine.jump_height_m == pytest.approx(coarse.jump_height_m, abs=0.002)


def test_metrics_are_complete_and_finite(manual):
    m = manual.metrics
    for key in ("jump_height_m", "takeoff_time_s", "takeoff_velocity_m_s", "takeoff_angle_rad",
                "max_rear_leg_compression_m", "max_rear_wheel_speed_rad_s", "min_battery_voltage_v",
                "peak_hip_torque_nm", "peak_hip_current_a", "energy_drawn_j", "failed", "failure_reason"):
        assert key in m
    assert m["peak_hip_current_a"] <= ROBOT.hip_current_limit_a + 1e-9
    assert m["peak_hip_torque_nm"] <= 52.7 + 0.01
    assert m["min_battery_voltage_v"] < ROBOT.battery_voltage_v     # the battery sags under load
    assert m["energy_drawn_j"] > 0
    df = manual.to_dataframe()
    assert len(df) == len(manual.trace.time_s) and "battery_voltage_v" in df


def test_batch_matches_single_runs(manual, optimized):
    batch = simulate_many([PRESETS["manual"], PRESETS["optimized"]], workers=2)
    assert [r.jump_height_m for r in batch] == [manual.jump_height_m, optimized.jump_height_m]
    assert batch[0].trace is None


@pytest.mark.parametrize("change,fragment", [
    ({"omega9": 1.0}, "unknown parameter 'omega9'"),
    ({"t_f": math.nan}, "t_f: must be finite"),
    ({"t_r2": 0.60}, "t_r2: rear rotation must end after it starts"),
    ({"t_f": 0.4}, "t_f"),
    ({"omega1": "fast"}, "omega1: expected a number"),
])
def test_bad_parameters_name_the_field(change, fragment):
    with pytest.raises(ParameterError, match=fragment):
        simulate({**PRESETS["manual"].as_dict(), **change})


def test_diverging_simulation_fails_cleanly_instead_of_crashing():
    stiff = ROBOT.replace(leg_stiffness_n_m=5e8, leg_damping_n_s_m=0.0, contact_timeconst_s=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = simulate(PRESETS["manual"], robot=stiff, scenario=Scenario(timestep_s=0.005))
    assert result.failed
    assert result.jump_height_m == 0.0
    assert result.failure_reason
    assert math.isfinite(result.jump_height_m)


def test_profile_reconstruction_follows_the_thesis_description():
    p = PRESETS["manual"]
    dt = 5e-4
    t = time_grid(1.2, dt)
    prof = running_jump_profile(p, t, dt)
    at = lambda time: int(round(time / dt))   # noqa: E731
    assert prof.hip_angle_rad[at(0.3), 0] == pytest.approx(-1.05)
    assert prof.hip_angle_rad[at(p.t_f) + 1, 0] == pytest.approx(0.0)
    assert prof.hip_angle_rad[at(0.6), 2] == pytest.approx(p.delta_r1)
    assert prof.hip_angle_rad[at(1.0), 2] == pytest.approx(0.087)
    assert prof.wheel_speed_rad_s[at(0.25), 2] == pytest.approx(p.omega1 / 2)
    assert prof.wheel_speed_rad_s[at(0.65), 2] == pytest.approx(p.omega2)
    assert prof.wheel_speed_rad_s[at(0.8), 2] == pytest.approx(p.omega3)
    assert prof.wheel_enabled[at(0.6), 0] == 0 and prof.wheel_enabled[at(0.75), 0] == 1
    assert prof.wheel_enabled[at(0.6), 2] == 1


def test_stand_up_reaches_standing_height():
    r = stand_up()
    assert not r.failed
    assert r.final_hip_height_m == pytest.approx(ROBOT.leg_length_m, abs=0.03)
    assert r.max_hip_tracking_error_rad < 0.3


def test_standing_jump_reports_takeoff_and_front_liftoff_state():
    r = standing_jump()
    assert r.front_liftoff_state is not None
    assert set(r.front_liftoff_state) == {"theta0", "thetadot0", "gamma0", "gammadot0", "d0", "d0dot"}
    assert 0.1 < r.front_liftoff_state["d0"] <= ROBOT.leg_length_m
    if not r.failed:
        assert r.takeoff_velocity_m_s > 0 and r.takeoff_time_s > r.front_liftoff_time_s
