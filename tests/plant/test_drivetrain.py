import numpy as np
import pytest

from pawjump.plant.control import pid_torque, piecewise_linear
from pawjump.plant.drivetrain import (battery_voltage, hip_amp_motor_step, motor_limits, wheel_duty_factor,
                                wheel_motor_current)
from pawjump.robot.spec import default_robot

R = default_robot()


def _hip_steady_current(desired_a, speed=0.0, vb=None, limit=None, steps=4000, dt=5e-4):
    vb = R.battery_voltage_v if vb is None else vb
    limit = R.hip_current_limit_a if limit is None else limit
    i, e = 0.0, 0.0
    for _ in range(steps):
        i, i_mean, e, v = hip_amp_motor_step(desired_a, i, e, speed, vb, R.hip_amp_kp_v_a, R.hip_amp_ki_v_a_s,
                                             R.hip_resistance_ohm, R.hip_inductance_h,
                                             R.hip_speed_constant_v_s_rad, limit, dt)
    return i_mean, v


def test_current_limited_hip_torque_is_table_2_3():
    i, _ = _hip_steady_current(1000.0)
    torque = R.hip_alpha * R.hip_torque_constant_nm_a * i
    assert i == pytest.approx(20.0)
    assert torque == pytest.approx(52.7, abs=0.05)          # Table 2.3: 52.7 N m
    assert motor_limits(R).hip_current_limited_torque_nm == pytest.approx(torque)


def test_hip_stall_torque_from_the_motor_model():
    # Without the amplifier's 20 A limit the stalled motor settles at v_b / R.
    i, v = _hip_steady_current(1000.0, limit=1e9)
    assert v == pytest.approx(R.battery_voltage_v)
    assert i == pytest.approx(R.battery_voltage_v / R.hip_resistance_ohm, rel=1e-3)
    stall = R.hip_alpha * R.hip_torque_constant_nm_a * i
    assert stall == pytest.approx(motor_limits(R).hip_stall_torque_nm, rel=1e-3)
    # Table 2.3 lists 64 N m; the Table 2.2/2.3 constants give 79.7 N m through the whole transmission and
    # 62.3 N m at the gearbox output (no belt stage). docs/robot.md records the discrepancy.
    assert stall == pytest.approx(79.7, abs=0.1)
    gearbox_only = R.hip_gear_ratio * R.hip_gear_efficiency * R.hip_torque_constant_nm_a * i
    assert gearbox_only == pytest.approx(64.0, rel=0.03)


def test_hip_current_loop_tracks_with_feed_forward_and_is_stable_at_the_step():
    i, _ = _hip_steady_current(7.5, speed=300.0)
    assert i == pytest.approx(7.5, abs=1e-3)
    # one step from zero: exact exponential, never overshoots the target
    i1, i_mean, _, _ = hip_amp_motor_step(10.0, 0.0, 0.0, 0.0, 37.2, 0.5, 0.01, 1.23, 3.4e-4, 0.0388, 20.0, 5e-4)
    assert 0.0 < i_mean < i1 <= 10.0


def test_hip_back_emf_limits_current_at_speed():
    no_load = R.battery_voltage_v / R.hip_speed_constant_v_s_rad
    i, v = _hip_steady_current(20.0, speed=0.9 * no_load)
    assert v == pytest.approx(R.battery_voltage_v)
    assert i == pytest.approx(0.1 * R.battery_voltage_v / R.hip_resistance_ohm, rel=1e-3)


def test_wheel_stall_torque_from_the_motor_model():
    i = wheel_motor_current(1.0, 0.0, R.battery_voltage_v, R.wheel_amp_resistance_ohm, R.wheel_resistance_ohm,
                            R.wheel_speed_constant_v_s_rad)
    assert i == pytest.approx(R.battery_voltage_v / (R.wheel_resistance_ohm + R.wheel_amp_resistance_ohm))
    torque = R.wheel_alpha * R.wheel_torque_constant_nm_a * i
    assert torque == pytest.approx(motor_limits(R).wheel_stall_torque_nm)
    # Table 2.3 lists 4.6 N m; eqs. 2.27-2.29 with the table's constants give 3.16 N m (see docs/robot.md).
    assert torque == pytest.approx(3.16, abs=0.01)


def test_duty_factor_gives_the_desired_current_and_clips():
    args = (R.battery_voltage_v, R.wheel_amp_resistance_ohm, R.wheel_resistance_ohm, R.wheel_speed_constant_v_s_rad)
    for desired, speed in ((3.0, 200.0), (-4.0, 500.0), (0.5, -800.0)):
        lam = wheel_duty_factor(desired, speed, *args)
        assert -1.0 <= lam <= 1.0
        assert wheel_motor_current(lam, speed, *args) == pytest.approx(desired, rel=1e-9)
    assert wheel_duty_factor(1e4, 0.0, *args) == 1.0
    assert wheel_duty_factor(-1e4, 0.0, *args) == -1.0
    # zero desired current: the duty just balances the back-emf
    speed = 400.0
    assert wheel_duty_factor(0.0, speed, *args) == pytest.approx(R.wheel_speed_constant_v_s_rad * speed / R.battery_voltage_v)


def test_battery_sags_linearly_with_current():
    assert battery_voltage(37.2, 0.13, 0.0) == 37.2
    assert battery_voltage(37.2, 0.13, 40.0) == pytest.approx(37.2 - 5.2)


def test_pid_integral_is_clamped():
    integral = 0.0
    for _ in range(10000):
        torque, integral = pid_torque(0.0, 0.0, 1.0, 0.0, integral, 200.0, 2.0, 0.2, 4.0, 0.01)
    assert integral == pytest.approx(4.0)
    assert torque == pytest.approx(200.0 * 1.0 + 0.2 * 4.0)
    for _ in range(10000):
        _, integral = pid_torque(0.0, 0.0, -1.0, 0.0, integral, 200.0, 2.0, 0.2, 4.0, 0.01)
    assert integral == pytest.approx(-4.0)


def test_piecewise_linear_profile_values_and_slopes():
    t = np.array([0.0, 0.25, 0.5, 0.55, 0.6, 1.0])
    v, s = piecewise_linear(t, [0, 0.5, 0.6, 2.0], [-1.0, -1.0, 0.0, 0.0])
    assert v == pytest.approx([-1.0, -1.0, -1.0, -0.5, 0.0, 0.0])
    assert s == pytest.approx([0.0, 0.0, 10.0, 10.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-decreasing"):
        piecewise_linear(t, [0, 0.5, 0.4], [0, 1, 2])
