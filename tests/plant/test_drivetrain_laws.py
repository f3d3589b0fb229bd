"""The drivetrain kernels against the circuit laws they implement, integrated independently here."""

import math

import numpy as np
import pytest

from pawjump.plant.drivetrain import (CONSTANT_NAMES, drivetrain_constants, hip_amp_motor_step, motor_limits,
                                transmission_regularisation_rad_s, transmitted_torque, wheel_duty_factor,
                                wheel_motor_current)
from pawjump.robot.spec import default_robot

R = default_robot()
KP, KI, RES, L, KW, LIMIT, DT = (R.hip_amp_kp_v_a, R.hip_amp_ki_v_a_s, R.hip_resistance_ohm, R.hip_inductance_h,
                                 R.hip_speed_constant_v_s_rad, R.hip_current_limit_a, 5e-4)


def _winding(i0, v_of_i, speed, n=20000):
    """Explicit fine integration of L di/dt = v(i) - R i - K_w w over one step: (end, mean) current."""
    h = DT / n
    i, total = i0, 0.0
    for _ in range(n):
        total += i * h
        i += h * (v_of_i(i) - RES * i - KW * speed) / L
    return i, total / DT


@pytest.mark.parametrize("desired, i0, integral, speed", [(10.0, 0.0, 0.0, 0.0), (-6.0, 3.0, 0.2, 150.0),
                                                           (2.0, 2.5, -0.1, -300.0)])
def test_unsaturated_step_is_the_pi_loop_on_the_rl_winding(desired, i0, integral, speed):
    vb = 37.2
    i_end, i_mean, new_integral, v_start = hip_amp_motor_step(desired, i0, integral, speed, vb, KP, KI, RES, L, KW,
                                                              LIMIT, DT)
    # the PI amplifier with feed-forward: v = K_P (i_d - i) + K_I E + R i_d + K_w w, continuously in the step
    end, mean = _winding(i0, lambda i: KP * (desired - i) + KI * integral + RES * desired + KW * speed, speed)
    assert abs(v_start) < vb
    assert v_start == pytest.approx(KP * (desired - i0) + KI * integral + RES * desired + KW * speed, rel=1e-12)
    assert i_end == pytest.approx(end, rel=1e-3, abs=1e-4)
    assert i_mean == pytest.approx(mean, rel=1e-3, abs=1e-4)
    assert new_integral == pytest.approx(integral + (desired - i_mean) * DT, rel=1e-12)


def test_saturated_step_puts_the_battery_across_the_winding_and_holds_the_integral():
    vb, speed = 24.0, 100.0
    i_end, i_mean, integral, v = hip_amp_motor_step(19.0, 0.0, 0.5, speed, vb, KP, KI, RES, L, KW, LIMIT, DT)
    end, mean = _winding(0.0, lambda i: vb, speed)
    assert v == vb and integral == 0.5                       # anti-windup: no integration while saturated
    assert i_end == pytest.approx(end, rel=1e-3) and i_mean == pytest.approx(mean, rel=1e-3)
    i_end, _, _, v = hip_amp_motor_step(-19.0, 0.0, 0.0, -speed, vb, KP, KI, RES, L, KW, LIMIT, DT)
    assert v == -vb and i_end < 0


def test_current_is_clipped_to_the_amplifier_limit():
    # the demand is clipped first; a wound-up integral (K_I E = 5 V) would still push the current past it
    i_end, i_mean, _, _ = hip_amp_motor_step(50.0, 19.9, 500.0, 0.0, 37.2, KP, KI, RES, L, KW, LIMIT, DT)
    assert i_end == LIMIT and i_mean == LIMIT
    i_end, i_mean, _, _ = hip_amp_motor_step(-50.0, -19.9, -500.0, 0.0, 37.2, KP, KI, RES, L, KW, LIMIT, DT)
    assert i_end == -LIMIT and i_mean == -LIMIT
    i_end, _, _, _ = hip_amp_motor_step(50.0, 0.0, 0.0, 0.0, 37.2, KP, KI, RES, L, KW, LIMIT, DT)
    assert 18.0 < i_end < LIMIT                               # demand clipped to 20 A: approached, not passed


@pytest.mark.parametrize("duty, speed", [(0.6, 300.0), (-0.4, -100.0), (0.2, 800.0), (1.0, 0.0)])
def test_wheel_current_obeys_the_pwm_circuit(duty, speed):
    """Averaged PWM bridge: lambda v_b = i (R + lambda^2 R_amp) + K_w w (eq. 2.27)."""
    vb = 36.0
    i = wheel_motor_current(duty, speed, vb, R.wheel_amp_resistance_ohm, R.wheel_resistance_ohm,
                            R.wheel_speed_constant_v_s_rad)
    lhs = duty * vb
    rhs = i * (R.wheel_resistance_ohm + duty ** 2 * R.wheel_amp_resistance_ohm) + R.wheel_speed_constant_v_s_rad * speed
    assert lhs == pytest.approx(rhs, rel=1e-12, abs=1e-12)


def test_duty_factor_is_the_smaller_root_and_full_duty_when_unreachable():
    args = (36.0, R.wheel_amp_resistance_ohm, R.wheel_resistance_ohm, R.wheel_speed_constant_v_s_rad)
    lam = wheel_duty_factor(8.0, 100.0, *args)
    a, c = 8.0 * args[1], args[3] * 100.0 + 8.0 * args[2]
    roots = np.roots([a, -args[0], c])
    assert lam == pytest.approx(min(roots.real), rel=1e-12)
    assert wheel_duty_factor(60.0, 0.0, *args) == 1.0        # discriminant < 0: full duty
    assert wheel_duty_factor(-60.0, 0.0, *args) == -1.0
    assert wheel_duty_factor(0.0, 0.0, *args) == 0.0


def test_no_load_speeds_are_where_back_emf_equals_the_supply():
    limits = motor_limits(R)
    v = R.battery_voltage_v
    # hip: at the no-load speed the saturated winding carries no current
    w_motor = limits.hip_no_load_speed_rad_s * R.hip_reduction
    i_end, i_mean, _, _ = hip_amp_motor_step(20.0, 0.0, 0.0, w_motor, v, KP, KI, RES, L, KW, LIMIT, DT)
    assert i_end == pytest.approx(0.0, abs=1e-9) and i_mean == pytest.approx(0.0, abs=1e-9)
    # wheel: full duty at the no-load speed gives zero current
    w_wheel = limits.wheel_no_load_speed_rad_s * R.wheel_reduction
    assert wheel_motor_current(1.0, w_wheel, v, R.wheel_amp_resistance_ohm, R.wheel_resistance_ohm,
                               R.wheel_speed_constant_v_s_rad) == pytest.approx(0.0, abs=1e-9)
    assert motor_limits(R, supply_v=v / 2).hip_no_load_speed_rad_s == pytest.approx(limits.hip_no_load_speed_rad_s / 2)


def test_constants_are_packed_in_the_order_the_kernel_reads():
    c = dict(zip(CONSTANT_NAMES, drivetrain_constants(R, 2.5e-4)))
    assert c["dt"] == 2.5e-4 and c["v_bf"] == R.battery_voltage_v and c["r_b"] == R.battery_resistance_ohm
    assert c["hip_alpha_kt"] == pytest.approx(R.hip_gear_ratio * R.hip_gear_efficiency * R.hip_belt_ratio
                                              * R.hip_belt_efficiency * R.hip_torque_constant_nm_a)
    assert c["hip_reduction"] == pytest.approx(R.hip_gear_ratio * R.hip_belt_ratio)
    assert c["wheel_alpha_kt"] == pytest.approx(R.wheel_gear_ratio * R.wheel_gear_efficiency * R.wheel_bevel_ratio
                                                * R.wheel_bevel_efficiency * R.wheel_torque_constant_nm_a)
    assert c["wheel_reduction"] == pytest.approx(R.wheel_gear_ratio * R.wheel_bevel_ratio)
    for name, field in [("hip_kp", "hip_kp_nm_rad"), ("hip_kd", "hip_kd_nm_s_rad"), ("hip_ki", "hip_ki_nm_rad_s"),
                        ("hip_ilim", "hip_integral_limit_rad_s"), ("wheel_kp", "wheel_kp_nm_rad"),
                        ("wheel_kd", "wheel_kd_nm_s_rad"), ("wheel_ki", "wheel_ki_nm_rad_s"),
                        ("wheel_ilim", "wheel_integral_limit_rad_s"), ("hip_amp_gain", "hip_amp_input_gain_a_v"),
                        ("hip_amp_kp", "hip_amp_kp_v_a"), ("hip_amp_ki", "hip_amp_ki_v_a_s"), ("hip_r", "hip_resistance_ohm"),
                        ("hip_l", "hip_inductance_h"), ("hip_kw", "hip_speed_constant_v_s_rad"),
                        ("hip_ilimit", "hip_current_limit_a"), ("wheel_r_amp", "wheel_amp_resistance_ohm"),
                        ("wheel_r", "wheel_resistance_ohm"), ("wheel_kw", "wheel_speed_constant_v_s_rad"),
                        ("hip_kt", "hip_torque_constant_nm_a"), ("wheel_kt", "wheel_torque_constant_nm_a")]:
        assert c[name] == getattr(R, field), name
    assert c["hip_eta"] == pytest.approx(R.hip_gear_efficiency * R.hip_belt_efficiency)
    assert c["wheel_eta"] == pytest.approx(R.wheel_gear_efficiency * R.wheel_bevel_efficiency)
    assert c["hip_inertia"] == pytest.approx(R.hip_rotor_inertia_kg_m2 * c["hip_reduction"] ** 2)
    assert c["wheel_inertia"] > R.wheel_rotor_inertia_kg_m2 * c["wheel_reduction"] ** 2   # + the tyre
    assert c["mujoco_motor"] == (R.motor_model == "mujoco")
    assert c["hip_k_mujoco"] == pytest.approx(math.sqrt(R.hip_torque_constant_nm_a * R.hip_speed_constant_v_s_rad))
    assert c["wheel_k_mujoco"] == pytest.approx(math.sqrt(R.wheel_torque_constant_nm_a * R.wheel_speed_constant_v_s_rad))
    assert len(set(CONSTANT_NAMES)) == len(CONSTANT_NAMES) == 34
    assert math.isfinite(sum(c.values()))


def test_integral_term_enters_the_target_current_through_the_loop_gain():
    """A wound-up integral (K_I E = 0.5 V) shifts the unsaturated target by K_I E / (K_P + R)."""
    desired, integral = 5.0, 50.0
    i_end, _, _, _ = hip_amp_motor_step(desired, desired, integral, 0.0, 37.2, KP, KI, RES, L, KW, LIMIT, DT)
    end, _ = _winding(desired, lambda i: KP * (desired - i) + KI * integral + RES * desired, 0.0)
    assert i_end == pytest.approx(end, rel=1e-4)
    target = desired + KI * integral / (KP + RES)
    assert i_end == pytest.approx(target + (desired - target) * math.exp(-DT * (KP + RES) / L), rel=1e-12)


def test_duty_factor_at_the_edge_of_reachability_and_above_full_duty():
    vb, r_amp, r_w, kw = 36.0, R.wheel_amp_resistance_ohm, R.wheel_resistance_ohm, R.wheel_speed_constant_v_s_rad
    args = (vb, r_amp, r_w, kw)
    desired = 50.0                                           # reachable only just: discriminant 0.25 V^2
    a = desired * r_amp
    c = (vb * vb - 0.25) / (4 * a)
    speed = (c - desired * r_w) / kw
    lam = wheel_duty_factor(desired, speed, *args)
    assert lam == pytest.approx(2 * c / (vb + 0.5), rel=1e-12) and lam < 1.0
    assert wheel_motor_current(lam, speed, *args) == pytest.approx(desired, rel=1e-9)
    # a root above 1 (back-emf above the supply) is clipped to full duty
    assert 2 * (kw * 2500.0 + 1.0 * r_w) / (vb + math.sqrt(vb * vb - 4 * r_amp * (kw * 2500.0 + r_w))) > 1.0
    assert wheel_duty_factor(1.0, 2500.0, *args) == 1.0
    assert wheel_duty_factor(-1.0, -2500.0, *args) == -1.0
    # unreachable small currents (discriminant < 0 at an absurd speed) still give full duty of their sign
    for desired, speed in ((0.5, 2e5), (-0.5, -2e5)):
        assert vb * vb - 4 * desired * r_amp * (kw * speed + desired * r_w) < 0
        assert wheel_duty_factor(desired, speed, *args) == math.copysign(1.0, desired)


def test_motor_limits_are_a_frozen_record():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        motor_limits(R).hip_stall_torque_nm = 0.0


# transmission efficiency by the direction of power flow (drivetrain.transmitted_torque)
N_T, ETA, I_OUT = 97.98, 0.69, 1e-3   # hip-like ratio and efficiency, a light output inertia (kg m^2)


@pytest.mark.parametrize("motor_torque", [0.4, -0.4])
def test_transmission_gives_eta_forward_and_one_over_eta_backdriven(motor_torque):
    """Well above the regularisation speed: motor driving, tau_out = eta n tau_m; load driving,
    tau_out = n tau_m / eta (the motor receives eta of the load's power)."""
    w_reg = transmission_regularisation_rad_s(N_T * motor_torque, ETA, I_OUT, DT)
    fast = 50 * w_reg
    forward = transmitted_torque(motor_torque, math.copysign(fast, motor_torque), N_T, ETA, I_OUT, DT)
    backdriven = transmitted_torque(motor_torque, -math.copysign(fast, motor_torque), N_T, ETA, I_OUT, DT)
    assert forward == pytest.approx(ETA * N_T * motor_torque, rel=1e-12)
    assert backdriven == pytest.approx(N_T * motor_torque / ETA, rel=1e-12)


def test_transmission_never_returns_more_power_than_it_takes():
    """Rotor power tau_m (n w_out) minus output power tau_out w_out >= 0 at any torque and speed, in
    both directions, and the output torque has the motor torque's sign."""
    rng = np.random.default_rng(7)
    for tau_m, w_out in zip(rng.normal(0, 0.5, 4000), rng.normal(0, 5, 4000) * rng.choice([1e-3, 1, 10], 4000)):
        out = transmitted_torque(tau_m, w_out, N_T, ETA, I_OUT, DT)
        rotor_power, output_power = tau_m * N_T * w_out, out * w_out
        assert rotor_power - output_power >= -1e-12 * (1 + abs(rotor_power))
        assert out * tau_m >= 0


def test_transmission_torque_is_continuous_through_zero_speed():
    w_reg = transmission_regularisation_rad_s(N_T * 0.3, ETA, I_OUT, DT)
    at_zero = transmitted_torque(0.3, 0.0, N_T, ETA, I_OUT, DT)
    assert at_zero == pytest.approx(N_T * 0.3)
    for w in (1e-6 * w_reg, 1e-3 * w_reg):
        assert transmitted_torque(0.3, w, N_T, ETA, I_OUT, DT) == pytest.approx(at_zero, rel=2e-3)
        assert transmitted_torque(0.3, -w, N_T, ETA, I_OUT, DT) == pytest.approx(at_zero, rel=2e-3)


@pytest.mark.parametrize("motor_torque", [0.05, 0.4])
def test_transmission_loss_applied_explicitly_never_reverses_the_output_speed(motor_torque):
    """The loss's speed-dependent part alone, stepped explicitly on the output inertia from a speed
    inside the regularisation band: the speed decays towards 0 without changing sign (the rule of
    transmission_regularisation_rad_s)."""
    w_reg = transmission_regularisation_rad_s(N_T * motor_torque, ETA, I_OUT, DT)
    held = transmitted_torque(motor_torque, 0.0, N_T, ETA, I_OUT, DT)
    for w0 in (0.5 * w_reg, -0.5 * w_reg):
        w = w0
        for _ in range(200):
            w += DT * (transmitted_torque(motor_torque, w, N_T, ETA, I_OUT, DT) - held) / I_OUT
            assert w * math.copysign(1.0, w0) >= -1e-9 * abs(w0)   # rounding near 0 only
        assert abs(w) < abs(w0)
