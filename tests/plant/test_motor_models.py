"""RobotSpec.motor_model: MuJoCo's own dcmotor against pawjump's kernel drivetrain (docs/robot.md)."""

import math

import mujoco
import numpy as np
import pytest

from pawjump.plant.drivetrain import (held_voltage_for_current, hip_amp_motor_step, motor_limits, mujoco_motor_constant,
                                wheel_motor_current)
from pawjump.plant.model import build_plant, set_hip_drive, set_wheel_drive
from pawjump.parameters import PRESETS, ParameterError
from pawjump.robot.spec import RobotSpecError, load_robot
from pawjump.runs.jump import Scenario, simulate

ROBOT = load_robot("paw-light-drive").replace(motor_model="mujoco")
DT = 5e-4


def _one_motor(drive, *, clamped: bool, load_inertia_kg_m2: float = 2e-3) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """One hinge driven by the robot's hip or wheel actuator; ``clamped``: the hinge cannot turn."""
    spec = mujoco.MjSpec()
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    body = spec.worldbody.add_body(name="rotor")
    body.add_joint(name="shaft", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0],
                   armature=1e12 if clamped else load_inertia_kg_m2)
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], mass=0.01)
    act = spec.add_actuator(name="motor", target="shaft", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    drive(act, ROBOT)
    model = spec.compile()
    return model, mujoco.MjData(model)


def _settle(model, data, volts: float, seconds: float) -> None:
    data.ctrl[0] = volts
    for _ in range(int(seconds / DT)):
        mujoco.mj_step(model, data)


def test_dcmotor_constants_are_table_2_3s():
    plant = build_plant(ROBOT)
    m, i = plant.model, plant.index
    for act, kt, kw, r, n in ((i.hip_actuator, ROBOT.hip_torque_constant_nm_a, ROBOT.hip_speed_constant_v_s_rad,
                               ROBOT.hip_resistance_ohm, ROBOT.hip_reduction),
                              (i.wheel_actuator, ROBOT.wheel_torque_constant_nm_a, ROBOT.wheel_speed_constant_v_s_rad,
                               ROBOT.wheel_resistance_ohm, ROBOT.wheel_reduction)):
        assert np.all(m.actuator_gaintype[act] == mujoco.mjtGain.mjGAIN_DCMOTOR)
        assert np.allclose(m.actuator_gainprm[act, 0], r) and np.allclose(m.actuator_gear[act, 0], n)
        assert np.allclose(m.actuator_gainprm[act, 1], math.sqrt(kt * kw))
    assert np.allclose(m.actuator_dynprm[i.hip_actuator, 0], ROBOT.hip_inductance_h / ROBOT.hip_resistance_ohm)
    assert np.all(m.actuator_actnum[i.hip_actuator] == 1) and np.all(m.actuator_actnum[i.wheel_actuator] == 0)
    assert m.na == 4 and np.all(i.hip_current_act >= 0)
    kernel = build_plant(ROBOT.replace(motor_model="kernel"))
    assert kernel.model.na == 0 and np.all(kernel.index.hip_current_act == -1)


@pytest.mark.parametrize("part", ["hip", "wheel"])
def test_stall_torque_and_no_load_speed_match_the_drivetrain_formulas(part):
    """MuJoCo's dcmotor has one K = sqrt(K_T K_w) and no efficiency: its stall torque is n K V / R and its
    no-load speed V / (n K); the kernel's loss term (qfrc_applied) turns n K i into the transmission's
    eta n K_T i, and the voltage it sets uses K for the back-emf, so the scaled figures must be
    `motor_limits`' (Table 2.3 and eqs. 2.12-2.27)."""
    v = ROBOT.battery_voltage_v
    limits = motor_limits(ROBOT)
    if part == "hip":   # the full supply across the winding, no current limit
        drive, kt, kw = set_hip_drive, ROBOT.hip_torque_constant_nm_a, ROBOT.hip_speed_constant_v_s_rad
        eta = ROBOT.hip_alpha / ROBOT.hip_reduction
        stall, no_load, volts = limits.hip_stall_torque_nm, limits.hip_no_load_speed_rad_s, v
    else:   # duty 1: the kernel sets the voltage that drives wheel_motor_current through R alone
        drive, kt, kw = set_wheel_drive, ROBOT.wheel_torque_constant_nm_a, ROBOT.wheel_speed_constant_v_s_rad
        eta = ROBOT.wheel_alpha / ROBOT.wheel_reduction
        i_stall = wheel_motor_current(1.0, 0.0, v, ROBOT.wheel_amp_resistance_ohm, ROBOT.wheel_resistance_ohm, kw)
        stall, no_load, volts = limits.wheel_stall_torque_nm, limits.wheel_no_load_speed_rad_s, \
            ROBOT.wheel_resistance_ohm * i_stall
    k = mujoco_motor_constant(kt, kw)
    model, data = _one_motor(drive, clamped=True)
    _settle(model, data, volts, 0.02)   # 70 hip electrical time constants
    assert data.qfrc_actuator[0] * eta * kt / k == pytest.approx(stall, rel=1e-6)
    model, data = _one_motor(drive, clamped=False)
    _settle(model, data, v, 3.0)
    assert data.qvel[0] * k / kw == pytest.approx(no_load, rel=1e-4)


def test_held_voltage_brings_mujocos_current_to_the_amplifiers():
    model, data = _one_motor(set_hip_drive, clamped=False)
    data.qvel[0] = 3.0
    mujoco.mj_forward(model, data)
    r = ROBOT
    k = mujoco_motor_constant(r.hip_torque_constant_nm_a, r.hip_speed_constant_v_s_rad)
    i_start, integral = 0.0, 0.0
    for step in range(40):
        speed = data.qvel[0] * r.hip_reduction
        i_end, _, integral, _ = hip_amp_motor_step(8.0, i_start, integral, speed, r.battery_voltage_v, r.hip_amp_kp_v_a,
                                                   r.hip_amp_ki_v_a_s, r.hip_resistance_ohm, r.hip_inductance_h,
                                                   r.hip_speed_constant_v_s_rad, r.hip_current_limit_a, DT)
        data.ctrl[0] = held_voltage_for_current(i_start, i_end, speed, r.hip_resistance_ohm, r.hip_inductance_h, k, DT)
        mujoco.mj_step(model, data)
        assert data.act[0] == pytest.approx(i_end, rel=1e-9, abs=1e-9), step
        i_start = float(data.act[0])


def _jump(preset: str, model: str, dt_s: float):
    return simulate(PRESETS[preset], robot="paw-light-drive",
                    scenario=Scenario(timestep_s=dt_s, motor_model=model), keep_trace=False)


@pytest.mark.parametrize("preset", ["manual", "optimized"])
def test_both_motor_models_give_the_same_jump(preset):
    # Both discretise one continuous drivetrain (they differ in when the back-emf and the current act
    # within a step), so their difference must shrink with the step: measured 0.4-0.7 mm at 0.125 ms and
    # 2.3-3.6 mm at 0.5 ms (docs/robot.md); asserted: under 1 mm and under 5 mm.
    fine = [_jump(preset, m, 1.25e-4) for m in ("kernel", "mujoco")]
    coarse = [_jump(preset, m, DT) for m in ("kernel", "mujoco")]
    for a, b in (fine, coarse):
        assert not a.failed and not b.failed
        assert a.jump_height_m > 0.04
    d_fine = abs(fine[0].jump_height_m - fine[1].jump_height_m)
    d_coarse = abs(coarse[0].jump_height_m - coarse[1].jump_height_m)
    assert d_fine < 1e-3 and d_fine < d_coarse
    assert abs(fine[0].metrics["step_clearance_m"] - fine[1].metrics["step_clearance_m"]) < 1e-3
    assert d_coarse < 5e-3
    for a, b in (fine, coarse):
        assert a.metrics["max_rear_wheel_speed_rad_s"] == pytest.approx(b.metrics["max_rear_wheel_speed_rad_s"], abs=0.5)


def test_kernel_is_the_default():
    assert load_robot("paw").motor_model == "kernel" and Scenario().motor_model is None


def test_bad_motor_model_values_name_the_field():
    with pytest.raises(ParameterError, match=r"^motor_model: must be one of kernel, mujoco, got 'numba'$"):
        Scenario(motor_model="numba")
    with pytest.raises(RobotSpecError, match=r"^motor_model: 'MuJoCo' is not one of 'kernel', 'mujoco'$"):
        ROBOT.replace(motor_model="MuJoCo")
    with pytest.raises(RobotSpecError, match=r"^motor_model: expected a string, got int$"):
        ROBOT.replace(motor_model=1)
