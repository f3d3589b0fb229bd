"""The flight and landing feedback law (pawjump.plant.flight_law): its output on constructed states, its arming
by the stop machine's takeoff state, and that profiles without it run exactly as before."""

import math
from dataclasses import replace

import numpy as np
import pytest

from pawjump.plant.control import FLIGHT_LAW_BLOCKS, PROFILE_BLOCKS, flight_hip_angle
from pawjump.plant.flight_law import APPLIED, FP, REARM, apply_flight_law, law_armed, tracking_stop_constants
from pawjump.plant.kernel import P
from pawjump.parameters import ParameterError
from pawjump.behaviours.registry import BEHAVIOURS, FLIGHT_LAW
from pawjump.runs.scene import behaviour_run, run_behaviour, simulate_run
from pawjump.plant.stoprule import RUNNING, SC, SS, initial_stop_state, stop_update, tracking_constants

DT = 0.001
LAND150_ROLLING_S = 0.7837   # land150 planned rolling (docs/capability.md)


def test_law_is_offset_plus_pd_on_pitch_clipped():
    assert flight_hip_angle(0.1, 2.0, 0.2, 1.5, 0.05, -1.0, 1.0) == pytest.approx(0.2 + 0.15 + 0.1)
    assert flight_hip_angle(-0.3, 0.0, 0.0, -2.0, 0.0, -1.0, 1.0) == pytest.approx(0.6)
    assert flight_hip_angle(1.0, 10.0, 0.5, 3.0, 0.3, -0.6, 1.2) == 1.2        # clipped above
    assert flight_hip_angle(1.0, 10.0, 0.5, -3.0, -0.3, -0.6, 1.2) == -0.6     # and below


def test_profile_index_matches_the_kernel():
    assert tuple(FP) == tuple(P)
    assert PROFILE_BLOCKS[-len(FLIGHT_LAW_BLOCKS):] == FLIGHT_LAW_BLOCKS


def _pitched_state(pitch_rad: float, pitch_rate_rad_s: float, forward_m_s: float):
    """qvel and xmat (root body 0) of a body pitched nose up by ``pitch_rad`` at that rate."""
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    xmat = np.zeros((1, 9))
    xmat[0] = [c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c]   # body x axis (c, 0, s) in the world: nose up
    qvel = np.zeros(6)
    qvel[0] = forward_m_s
    qvel[4] = -pitch_rate_rad_s                         # body y rate: positive is nose down
    return qvel, xmat


def _law_profile(n: int, *, on=(1, 1, 1, 1), delay_s=0.03, wheel_per_m=10.0) -> np.ndarray:
    prof = np.zeros((n, 4 * len(PROFILE_BLOCKS)))
    prof[:, FP.hip_angle_rad:FP.hip_angle_rad + 4] = 0.4
    prof[:, FP.wheel_speed_rad_s:FP.wheel_speed_rad_s + 4] = 5.0
    prof[:, FP.law_on:FP.law_on + 4] = on
    prof[:, FP.law_delay_s:FP.law_delay_s + 4] = delay_s
    prof[:, FP.law_angle_rad:FP.law_angle_rad + 4] = [0.1, 0.1, -0.2, -0.2]
    prof[:, FP.law_kp:FP.law_kp + 4] = [1.0, 1.0, -1.0, -1.0]
    prof[:, FP.law_kd_s:FP.law_kd_s + 4] = [0.1, 0.1, 0.0, 0.0]
    prof[:, FP.law_min_rad:FP.law_min_rad + 4] = -1.0
    prof[:, FP.law_max_rad:FP.law_max_rad + 4] = 1.0
    prof[:, FP.law_wheel_per_m:FP.law_wheel_per_m + 4] = wheel_per_m
    prof[:, FP.law_roll_rad_s:FP.law_roll_rad_s + 4] = 20.0
    prof[:, FP.law_roll_accel_rad_s2:FP.law_roll_accel_rad_s2 + 4] = 1000.0    # 1 rad/s per step
    return prof


def test_law_waits_for_the_takeoff_and_its_delay_then_commands_hips_and_wheels():
    sc = tracking_constants(0.5, 0.5, 0.02)
    ss = initial_stop_state()
    prof = _law_profile(200, on=(1, 1, 1, 0))
    qvel, xmat = _pitched_state(0.2, 1.0, 1.5)
    apply_flight_law(50, prof, qvel, xmat, 0, sc, ss, DT)          # no takeoff yet: untouched
    assert prof[50, FP.hip_angle_rad] == 0.4 and prof[50, FP.law_on] == 1.0
    ss[SS.rear_start] = 40                                          # rear airborne since row 40
    assert not law_armed(60, sc, ss, 0.03, DT) and law_armed(70, sc, ss, 0.03, DT)
    apply_flight_law(60, prof, qvel, xmat, 0, sc, ss, DT)          # 0.02 s < delay: untouched
    assert prof[60, FP.hip_angle_rad] == 0.4
    apply_flight_law(70, prof, qvel, xmat, 0, sc, ss, DT)
    front, rear = 0.1 + 1.0 * 0.2 + 0.1 * 1.0, -0.2 - 1.0 * 0.2
    np.testing.assert_allclose(prof[70, FP.hip_angle_rad:FP.hip_angle_rad + 4], [front, front, rear, 0.4])
    np.testing.assert_allclose(prof[70, FP.hip_rate_rad_s:FP.hip_rate_rad_s + 3], 0.0)
    np.testing.assert_allclose(prof[70, FP.wheel_speed_rad_s:FP.wheel_speed_rad_s + 4], [15, 15, 15, 5])
    np.testing.assert_allclose(prof[70, FP.wheel_reanchor:FP.wheel_reanchor + 4], [1, 1, 1, 0])
    assert list(prof[70, FP.law_on:FP.law_on + 4]) == [APPLIED] * 3 + [0.0]
    # once on it stays on (a short bounce resetting the rear state does not switch it off), the desired
    # wheel angle integrating the matched speed
    ss[SS.rear_start] = -1
    qvel2, xmat2 = _pitched_state(-0.1, 0.0, 1.0)
    apply_flight_law(71, prof, qvel2, xmat2, 0, sc, ss, DT)
    assert prof[71, FP.hip_angle_rad] == pytest.approx(0.1 - 0.1)
    assert prof[71, FP.wheel_angle_rad] == pytest.approx(0.5 * (10.0 + 15.0) * DT)
    assert prof[71, FP.wheel_reanchor] == 0.0
    # after the landing the body's speed is no longer followed: the wheel ramps to the roll-on speed
    ss[SS.takeoff], ss[SS.landing] = 40, 71
    qvel3, _ = _pitched_state(0.0, 0.0, 3.0)
    for k in range(72, 85):
        apply_flight_law(k, prof, qvel3, xmat2, 0, sc, ss, DT)
    np.testing.assert_allclose(prof[72:85, FP.wheel_speed_rad_s], [11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 20, 20, 20])


def test_tracking_stop_machine_never_stops_but_follows_the_takeoff():
    sc = tracking_constants(0.0, 0.5, 0.02)
    ss = initial_stop_state()
    from pawjump.plant.trace import C_PITCH, C_UP, C_W_TOUCH, LOG_COLUMNS
    log = np.zeros((300, len(LOG_COLUMNS)))
    log[:, 0] = np.arange(300) * DT
    log[:, C_UP] = 1.0
    touch = np.full((300, 4), 10.0)
    touch[20:150, :2] = 0.0      # front wheels up
    touch[50:120, 2:] = 0.0      # rear wheels up for 70 ms
    log[:, C_W_TOUCH:C_W_TOUCH + 4] = touch
    log[200:, C_PITCH] = 2.0     # flipped: still no stop
    codes = [stop_update(k, log, np.zeros(6), sc, ss) for k in range(300)]
    assert set(codes) == {RUNNING}
    assert ss[SS.takeoff] == 50 and ss[SS.landing] == 120
    assert tracking_stop_constants()[SC.track] == 1.0 and tracking_stop_constants()[SC.enabled] == 0.0


def test_no_other_behaviour_switches_the_law_on():
    for name in ("jump", "landing-jump", "rolling-jump"):
        assert not behaviour_run(name, robot="paw-light-drive").profile.uses_flight_law
    assert behaviour_run("flight-law-jump", robot="paw-light-drive").profile.uses_flight_law


def test_zero_law_columns_run_exactly_as_none():
    """A profile with the law's columns given but off runs bit-identically to one without them."""
    run = behaviour_run("landing-jump", robot="paw-light-drive", duration_s=1.0)
    n = len(run.profile.time_s)
    zeros = {name: np.zeros((n, 4)) for name in FLIGHT_LAW_BLOCKS}
    off = replace(run, profile=replace(run.profile, **zeros))
    assert np.array_equal(simulate_run(run).trace.data, simulate_run(off).trace.data)


def test_in_the_simulation_the_hips_follow_the_law_from_the_takeoff():
    """paw-light-drive: before the takeoff the hips follow the five-phase jump; from the takeoff plus the
    delay their desired angle is a + kp pitch of the logged pitch (kd 0), clipped to the legs' range."""
    values = {"front_kp": 1.0, "rear_kp": -0.5, "front_kd_s": 0.0, "rear_kd_s": 0.0, "law_delay_s": 0.05}
    law = run_behaviour("flight-law-jump", values, robot="paw-light-drive", duration_s=1.6)
    plain = run_behaviour("jump", robot="paw-light-drive", duration_s=1.6)
    takeoff = law.metrics["takeoff_time_s"]
    assert takeoff is not None and takeoff == plain.metrics["takeoff_time_s"]
    t = law.trace.time_s
    before = int(np.searchsorted(t, takeoff))
    np.testing.assert_array_equal(law.trace["hip_desired_rad"][:before], plain.trace["hip_desired_rad"][:before])
    after = t >= takeoff + 0.05 + 2 * (t[1] - t[0])
    pitch = law.trace["body_pitch_rad"][after]
    expected = np.stack([np.clip(0.0 + pitch, -1.2, 0.6)] * 2 + [np.clip(0.087 - 0.5 * pitch, -0.6, 1.2)] * 2, axis=1)
    # the law reads the pose of the step it commands; the log's pitch is the same pose
    np.testing.assert_allclose(law.trace["hip_desired_rad"][after], expected, atol=1e-9)


def test_flight_law_registry_bounds_are_enforced():
    assert BEHAVIOURS["flight-law-jump"].registry is FLIGHT_LAW
    with pytest.raises(ParameterError, match="front_kp"):
        run_behaviour("flight-law-jump", {"front_kp": 9.0}, robot="paw-light-drive")


def test_rearmed_law_arms_on_the_rear_wheels_own_airborne_time():
    """REARM rows (a second jump) arm once both rear wheels have not touched for the delay, whatever the
    stop machine's first takeoff says."""
    sc = tracking_constants(0.5, 0.5, 0.02)
    ss = initial_stop_state()
    ss[SS.takeoff], ss[SS.landing] = 10, 60                     # the first jump, long over
    prof = _law_profile(400, delay_s=0.03)
    prof[:, FP.law_on:FP.law_on + 4] = REARM
    qvel, xmat = _pitched_state(0.1, 0.0, 1.0)
    for j in range(4):
        ss[SS.last_touch_0 + j] = 299                           # every wheel touched at row 299
    apply_flight_law(300, prof, qvel, xmat, 0, sc, ss, DT)
    assert prof[300, FP.law_on] == REARM and prof[300, FP.hip_angle_rad] == 0.4
    ss[SS.last_touch_0 + 2] = ss[SS.last_touch_0 + 3] = 300    # rear wheels last touched at row 300
    ss[SS.last_touch_0] = ss[SS.last_touch_0 + 1] = 340        # (the front ones later: they do not count)
    apply_flight_law(320, prof, qvel, xmat, 0, sc, ss, DT)      # 0.019 s airborne: not yet
    assert prof[320, FP.law_on] == REARM
    apply_flight_law(331, prof, qvel, xmat, 0, sc, ss, DT)      # 0.030 s: armed
    assert prof[331, FP.law_on] == APPLIED
    assert prof[331, FP.hip_angle_rad] == pytest.approx(0.1 + 1.0 * 0.1)


def test_stairs_jump_places_its_second_jump_after_the_first_landing():
    """The stairs jump: without a known landing it is the flight-law jump; timed on stairs, its second run
    is the first one (step for step) up to the crouch for the second jump, which starts jump2_roll_s -
    crouch2_s after the first landing, and its second flight's law rows are re-armed (REARM)."""
    from pawjump.behaviours.registry import second_jump_times_s
    from pawjump.plant.scene import stairs_scene
    from pawjump.runs.scene import second_jump_run

    alone = behaviour_run("stairs-jump", robot="paw-light-drive")
    as_flight_law = BEHAVIOURS["flight-law-jump"].profile(alone.setting)
    for name in PROFILE_BLOCKS:
        assert np.array_equal(getattr(alone.profile, name), getattr(as_flight_law, name)), name
    from pawjump.behaviours.presets import BEHAVIOUR_PRESETS
    from pawjump.behaviours.profiles import JumpTiming
    values = {**BEHAVIOUR_PRESETS["land150"].values, "jump2_roll_s": 0.5}    # a first jump that lands
    first = behaviour_run("stairs-jump", values, robot="paw-light-drive", scene=stairs_scene(2, 0.15, 1.5, 2.5),
                          timing=JumpTiming(rolling_s=LAND150_ROLLING_S))
    plain = simulate_run(first)
    landing = plain.metrics["landing_time_s"]
    assert landing is not None
    run = second_jump_run(first)
    assert run.setting.second is not None and run.setting.second.landing_s == landing
    t_crouch, t2 = second_jump_times_s(run.setting, landing)
    assert t2 - t_crouch == pytest.approx(run.setting.values["crouch2_s"])
    t = run.profile.time_s
    k = int(np.searchsorted(t, t_crouch))
    law_on = run.profile.law_on
    assert (law_on[k:int(np.searchsorted(t, t2))] == 0).all()
    assert (law_on[-1] == REARM).all()
    second = simulate_run(run)
    n = min(k, len(plain.trace.time_s))
    assert np.array_equal(second.trace.data[:n], plain.trace.data[:n])


def test_step_search_starts_from_a_printed_result(tmp_path):
    """--start reads a search's printed JSON (its values) or a plain mapping; a name not searched is a
    one-line error naming it."""
    import json

    from pawjump.optimize.step_search import search_space, start_values
    names = search_space("flight-law-jump").names
    printed = tmp_path / "best.json"
    printed.write_text(json.dumps({"score": 3.0, "values": {"t_w": 0.7, "front_kp": 0.5}}))
    assert start_values(str(printed), names) == {"t_w": 0.7, "front_kp": 0.5}
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps({"swing_s": 0.1}))
    with pytest.raises(ParameterError, match="start: 'swing_s' is not a searched parameter"):
        start_values(str(plain), names)


def test_after_the_landing_the_law_blends_to_its_ground_gains():
    sc = tracking_constants(0.5, 0.5, 0.02)
    ss = initial_stop_state()
    prof = _law_profile(100, delay_s=0.0)
    prof[:, FP.law_ground_blend:FP.law_ground_blend + 4] = 0.5
    prof[:, FP.law_ground_angle_rad:FP.law_ground_angle_rad + 4] = 0.3
    prof[:, FP.law_ground_kp:FP.law_ground_kp + 4] = 2.0
    prof[:, FP.law_ground_kd_s:FP.law_ground_kd_s + 4] = 0.0
    qvel, xmat = _pitched_state(0.1, 1.0, 1.0)
    ss[SS.rear_start] = 10
    apply_flight_law(40, prof, qvel, xmat, 0, sc, ss, DT)          # in flight: the flight gains
    assert prof[40, FP.hip_angle_rad] == pytest.approx(0.1 + 0.1 + 0.1)
    ss[SS.takeoff], ss[SS.landing] = 10, 41
    apply_flight_law(41, prof, qvel, xmat, 0, sc, ss, DT)          # landed: half way to the ground gains
    assert prof[41, FP.hip_angle_rad] == pytest.approx(0.2 + 1.5 * 0.1 + 0.05 * 1.0)


def test_a_second_in_flight_row_keeps_the_flight_gains():
    """Issue 24: the ground blend follows the landing (``down``), not the law having been applied on the
    previous row (``was``): the second row in flight is still the flight law, 0.1 + 1 * 0.1 + 0.1 * 1 =
    0.30 rad (blended half way it would be 0.2 + 1.5 * 0.1 + 0.05 * 1 = 0.40 rad)."""
    sc = tracking_constants(0.5, 0.5, 0.02)
    ss = initial_stop_state()
    prof = _law_profile(100, delay_s=0.0)
    prof[:, FP.law_ground_blend:FP.law_ground_blend + 4] = 0.5
    prof[:, FP.law_ground_angle_rad:FP.law_ground_angle_rad + 4] = 0.3
    prof[:, FP.law_ground_kp:FP.law_ground_kp + 4] = 2.0
    prof[:, FP.law_ground_kd_s:FP.law_ground_kd_s + 4] = 0.0
    qvel, xmat = _pitched_state(0.1, 1.0, 1.0)
    ss[SS.rear_start] = 10
    for k in (40, 41, 42):                                          # no landing yet
        apply_flight_law(k, prof, qvel, xmat, 0, sc, ss, DT)
        assert prof[k, FP.law_on] == APPLIED
        assert prof[k, FP.hip_angle_rad] == pytest.approx(0.1 + 0.1 + 0.1), k
    # and the wheels still follow the body's speed (1 m/s * 10 /m), not the roll-on ramp
    np.testing.assert_allclose(prof[41:43, FP.wheel_speed_rad_s], 10.0)
