"""Drivetrain (thesis section 2.4): battery, hip amplifier + RL motor, wheel PWM amplifier + motor.

Scalar numba kernels, called once per motor per step by the simulation's controller kernel, and
usable on their own (the tests drive them directly). All currents in A, voltages in V, speeds are
motor-shaft speeds in rad/s unless the name says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pawjump.plant.jit import njit

from pawjump.plant.model import wheel_axle_inertia_kg_m2
from pawjump.robot.spec import RobotSpec


@njit(cache=True)
def battery_voltage(ideal_v: float, resistance_ohm: float, current_a: float) -> float:
    """Terminal voltage v_b = V_bf - i_b R_b (eq. 2.13)."""
    return ideal_v - current_a * resistance_ohm


@njit(cache=True)
def _clip(x: float, limit: float) -> float:
    return min(max(x, -limit), limit)


@njit(cache=True)
def hip_amp_motor_step(desired_a: float, current_a: float, amp_integral_as: float, motor_speed_rad_s: float,
                       battery_v: float, kp_v_a: float, ki_v_as: float, resistance_ohm: float,
                       inductance_h: float, speed_const: float, current_limit_a: float, dt_s: float):
    """Advance the hip amplifier's PI current loop (eqs. 2.14-2.17) and the RL motor (2.18-2.20) by dt.

    The motor current is solved exactly over the step with the amplifier voltage held (zero-order hold
    on the PI loop): unsaturated, the closed loop is L di/dt = (K_P + R)(i_d - i) + K_I E; saturated, the
    winding sees +-v_b. Returns (current at end, mean current over the step, amp integral, motor voltage).
    """
    i_d = _clip(desired_a, current_limit_a)
    v_set = resistance_ohm * i_d + speed_const * motor_speed_rad_s
    v_m = kp_v_a * (i_d - current_a) + ki_v_as * amp_integral_as + v_set
    if abs(v_m) <= battery_v:
        gain = kp_v_a + resistance_ohm
        i_inf = i_d + ki_v_as * amp_integral_as / gain
    else:
        v_m = math.copysign(battery_v, v_m)
        gain = resistance_ohm
        i_inf = (v_m - speed_const * motor_speed_rad_s) / resistance_ohm
    x = dt_s * gain / inductance_h
    decay = math.exp(-x)
    i_end = i_inf + (current_a - i_inf) * decay
    i_mean = i_inf + (current_a - i_inf) * (1.0 - decay) / x
    i_end = _clip(i_end, current_limit_a)
    i_mean = _clip(i_mean, current_limit_a)
    if abs(v_m) < battery_v:   # anti-windup: integrate only while the amplifier is not saturated
        amp_integral_as += (i_d - i_mean) * dt_s
    return i_end, i_mean, amp_integral_as, v_m


@njit(cache=True)
def wheel_duty_factor(desired_a: float, motor_speed_rad_s: float, battery_v: float, amp_resistance_ohm: float,
                      resistance_ohm: float, speed_const: float) -> float:
    """Duty factor lambda giving the desired wheel motor current (eq. 2.12), clipped to [-1, 1].

    Solves R_amp i_d lambda^2 - v_b lambda + (K_w w + i_d R) = 0 for its smaller root, written as
    2c / (v_b + sqrt(D)) so that i_d -> 0 is exact; an unreachable current gives full duty.
    """
    a = desired_a * amp_resistance_ohm
    c = speed_const * motor_speed_rad_s + desired_a * resistance_ohm
    disc = battery_v * battery_v - 4.0 * a * c
    if disc < 0.0:
        lam = 1.0 if desired_a > 0.0 else -1.0
    else:
        lam = 2.0 * c / (battery_v + math.sqrt(disc))
    return min(max(lam, -1.0), 1.0)


@njit(cache=True)
def wheel_motor_current(duty: float, motor_speed_rad_s: float, battery_v: float, amp_resistance_ohm: float,
                        resistance_ohm: float, speed_const: float) -> float:
    """Wheel motor current (eq. 2.27), winding inductance neglected as in the thesis."""
    return (duty * battery_v - speed_const * motor_speed_rad_s) / (resistance_ohm + duty * duty * amp_resistance_ohm)


TRANSMISSION_STABILITY = 1.2   # w_reg >= this x dt (1 - eta) |n tau_m| / I: one step never reverses the speed


@njit(cache=True, nogil=True)
def transmission_regularisation_rad_s(stage_torque_nm: float, efficiency: float, inertia_kg_m2: float,
                                      dt_s: float) -> float:
    """Output speed w_reg below which `transmitted_torque` ramps its loss in (rad/s at the output).

    Near w = 0 the loss acts on the output like a viscous term of (1 - eta) |n tau_m| / w_reg N m s/rad;
    applied explicitly over a step on the output's own inertia I (the reflected rotor, plus the tyre at
    the wheel), it is stable without overshoot while w_reg >= 1.2 dt (1 - eta) |n tau_m| / I (the same
    rule as the tyre law's regularisation). A tiny floor keeps the ratio finite at zero torque.
    """
    return max(1e-6, TRANSMISSION_STABILITY * dt_s * (1.0 - efficiency) * abs(stage_torque_nm) / inertia_kg_m2)


@njit(cache=True, nogil=True)
def transmitted_torque(motor_torque_nm: float, output_speed_rad_s: float, ratio: float, efficiency: float,
                       output_inertia_kg_m2: float, dt_s: float) -> float:
    """Output torque of a lossy transmission (ratio n, efficiency eta) by the direction of power flow.

    Motor driving the load (n tau_m w_out >= 0): tau_out = eta n tau_m, the load gets eta of the motor's
    power. Load driving the motor (n tau_m w_out < 0): tau_out = n tau_m / eta, the motor gets eta of the
    load's power. The efficiency is a ratio of powers in the direction they flow (the standard lossy gear:
    MapleSim Driveline Basic Gear, Modelica Rotational LossyGear), with the thesis's one eta (the
    product of the stages' efficiencies) for both directions. The loss fraction
    (1 - eta) ramps in as tanh(|w_out| / w_reg) (a regularised Coulomb law; Simscape smooths the same
    switch with a tanh of a power threshold; w_reg from
    `transmission_regularisation_rad_s`), so the torque is continuous through w_out = 0 and the
    transmission never returns more power than it takes in.
    """
    stage = ratio * motor_torque_nm
    flow = stage * output_speed_rad_s
    w_reg = transmission_regularisation_rad_s(stage, efficiency, output_inertia_kg_m2, dt_s)
    loss = (1.0 - efficiency) * math.tanh(abs(output_speed_rad_s) / w_reg)
    if flow >= 0.0:
        return stage * (1.0 - loss)
    return stage / (1.0 - loss)


# ----------------------------------------------------------------------------------------------------
# Python-level helpers on a RobotSpec (tests, docs, plots)

@dataclass(frozen=True)
class MotorLimits:
    """Torques at the leg or wheel (N m) and no-load speeds at the leg or wheel (rad/s) from the motor
    model alone; see `motor_limits`."""

    hip_current_limited_torque_nm: float
    hip_stall_torque_nm: float
    wheel_stall_torque_nm: float
    hip_no_load_speed_rad_s: float
    wheel_no_load_speed_rad_s: float


def motor_limits(robot: RobotSpec, *, supply_v: float | None = None) -> MotorLimits:
    """Torques and speeds at the leg/wheel from the motor model alone (no dynamics).

    Stall: zero speed, full supply voltage across the winding (hip, no amplifier current limit) or duty 1
    through the wheel amplifier's resistance.
    """
    v = robot.battery_voltage_v if supply_v is None else supply_v
    hip_k = robot.hip_alpha * robot.hip_torque_constant_nm_a
    wheel_k = robot.wheel_alpha * robot.wheel_torque_constant_nm_a
    wheel_stall_a = wheel_motor_current(1.0, 0.0, v, robot.wheel_amp_resistance_ohm, robot.wheel_resistance_ohm,
                                        robot.wheel_speed_constant_v_s_rad)
    return MotorLimits(
        hip_current_limited_torque_nm=hip_k * robot.hip_current_limit_a,
        hip_stall_torque_nm=hip_k * v / robot.hip_resistance_ohm,
        wheel_stall_torque_nm=wheel_k * wheel_stall_a,
        hip_no_load_speed_rad_s=v / robot.hip_speed_constant_v_s_rad / robot.hip_reduction,
        wheel_no_load_speed_rad_s=v / robot.wheel_speed_constant_v_s_rad / robot.wheel_reduction,
    )


def mujoco_motor_constant(torque_constant_nm_a: float, speed_constant_v_s_rad: float) -> float:
    """The one motor constant K a MuJoCo dcmotor uses for both torque and back-emf: sqrt(K_T K_e)."""
    return math.sqrt(torque_constant_nm_a * speed_constant_v_s_rad)


@njit(cache=True, nogil=True)
def held_voltage_for_current(current_a: float, end_current_a: float, motor_speed_rad_s: float,
                             resistance_ohm: float, inductance_h: float, motor_constant: float, dt_s: float) -> float:
    """Terminal voltage, held over dt, that takes an RL motor (speed held) from current_a to end_current_a.

    MuJoCo integrates a dcmotor's current exactly over the step with its voltage and speed held:
    i(dt) = i_inf + (i0 - i_inf) exp(-dt R / L), i_inf = (V - K w) / R; this inverts it, so MuJoCo's
    current reproduces the kernel's amplifier + RL solution (`hip_amp_motor_step`) at each step's end.
    """
    decay = math.exp(-dt_s * resistance_ohm / inductance_h)
    i_inf = (end_current_a - current_a * decay) / (1.0 - decay)
    return resistance_ohm * i_inf + motor_constant * motor_speed_rad_s


def drivetrain_constants(robot: RobotSpec, dt_s: float) -> np.ndarray:
    """Pack the constants the controller kernel reads, in the order of CONSTANT_NAMES."""
    values = {
        "dt": dt_s,
        "v_bf": robot.battery_voltage_v, "r_b": robot.battery_resistance_ohm,
        "hip_kp": robot.hip_kp_nm_rad, "hip_kd": robot.hip_kd_nm_s_rad, "hip_ki": robot.hip_ki_nm_rad_s,
        "hip_ilim": robot.hip_integral_limit_rad_s,
        "wheel_kp": robot.wheel_kp_nm_rad, "wheel_kd": robot.wheel_kd_nm_s_rad, "wheel_ki": robot.wheel_ki_nm_rad_s,
        "wheel_ilim": robot.wheel_integral_limit_rad_s,
        "hip_alpha_kt": robot.hip_alpha * robot.hip_torque_constant_nm_a,
        "hip_reduction": robot.hip_reduction,
        "hip_amp_gain": robot.hip_amp_input_gain_a_v,
        "hip_amp_kp": robot.hip_amp_kp_v_a, "hip_amp_ki": robot.hip_amp_ki_v_a_s,
        "hip_r": robot.hip_resistance_ohm, "hip_l": robot.hip_inductance_h,
        "hip_kw": robot.hip_speed_constant_v_s_rad, "hip_ilimit": robot.hip_current_limit_a,
        "wheel_alpha_kt": robot.wheel_alpha * robot.wheel_torque_constant_nm_a,
        "wheel_reduction": robot.wheel_reduction,
        "wheel_r_amp": robot.wheel_amp_resistance_ohm, "wheel_r": robot.wheel_resistance_ohm,
        "wheel_kw": robot.wheel_speed_constant_v_s_rad,
        "hip_kt": robot.hip_torque_constant_nm_a, "hip_eta": robot.hip_alpha / robot.hip_reduction,
        "hip_inertia": robot.hip_rotor_inertia_kg_m2 * robot.hip_reduction ** 2,
        "wheel_kt": robot.wheel_torque_constant_nm_a, "wheel_eta": robot.wheel_alpha / robot.wheel_reduction,
        "wheel_inertia": wheel_axle_inertia_kg_m2(robot),
        "mujoco_motor": 1.0 if robot.motor_model == "mujoco" else 0.0,
        "hip_k_mujoco": mujoco_motor_constant(robot.hip_torque_constant_nm_a, robot.hip_speed_constant_v_s_rad),
        "wheel_k_mujoco": mujoco_motor_constant(robot.wheel_torque_constant_nm_a, robot.wheel_speed_constant_v_s_rad),
    }
    return np.array([values[n] for n in CONSTANT_NAMES], dtype=np.float64)


CONSTANT_NAMES: tuple[str, ...] = (
    "dt", "v_bf", "r_b", "hip_kp", "hip_kd", "hip_ki", "hip_ilim", "wheel_kp", "wheel_kd", "wheel_ki",
    "wheel_ilim", "hip_alpha_kt", "hip_reduction", "hip_amp_gain", "hip_amp_kp", "hip_amp_ki", "hip_r", "hip_l",
    "hip_kw", "hip_ilimit", "wheel_alpha_kt", "wheel_reduction", "wheel_r_amp", "wheel_r", "wheel_kw",
    "hip_kt", "hip_eta", "hip_inertia", "wheel_kt", "wheel_eta", "wheel_inertia",
    "mujoco_motor", "hip_k_mujoco", "wheel_k_mujoco",
)
