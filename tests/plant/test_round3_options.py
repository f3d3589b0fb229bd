"""Issue 9 round 3: the optional mechanisms (leg-spring preload, tyre slip curve, travel-stop stiffness) that
docs/calibration.md ("Round 3 hypotheses") measures. Off by default: the bundled robots are unchanged."""

import math

import mujoco
import numpy as np
import pytest

from pawjump.plant.model import build_plant, static_crouch_pose
from pawjump.robot.spec import RobotSpecError, default_robot
from pawjump.plant.tyre import slip_friction, tyre_constants, TYRE_CONSTANT_NAMES

ROBOT = default_robot()


def test_defaults_leave_the_model_as_it_was():
    assert ROBOT.leg_spring_preload_n == 0.0 and ROBOT.tyre_sliding_friction_ratio == 1.0
    assert ROBOT.leg_stop_timeconst_s == 0.02   # MuJoCo's own default solreflimit
    model = build_plant(ROBOT).model
    spring = build_plant(ROBOT).index.spring_qpos
    assert np.all(model.qpos_spring[spring] == 0.0)
    tc = dict(zip(TYRE_CONSTANT_NAMES, tyre_constants(ROBOT, 5e-4, 3e-4)))
    assert tc["sliding_ratio"] == 1.0


def test_preload_pushes_the_carriage_against_its_extension_stop():
    robot = ROBOT.replace(leg_spring_preload_n=100.0)
    plant = build_plant(robot)
    data = mujoco.MjData(plant.model)
    data.qpos[:] = plant.model.qpos0
    mujoco.mj_forward(plant.model, data)
    # spring force at full extension (q = 0, compression positive): -F0, i.e. towards the stop
    assert np.allclose(data.qfrc_passive[plant.index.spring_dof], -100.0)
    data.qpos[plant.index.spring_qpos] = 0.01   # 10 mm in: F0 + k x
    mujoco.mj_forward(plant.model, data)
    assert np.allclose(data.qfrc_passive[plant.index.spring_dof], -(100.0 + robot.leg_stiffness_n_m * 0.01))


def test_preload_above_the_static_load_keeps_the_crouch_extended():
    hips = np.array([-1.05, -1.05, 0.6, 0.6])
    plain = static_crouch_pose(build_plant(ROBOT), hips)
    plant = build_plant(ROBOT.replace(leg_spring_preload_n=150.0))   # above the ~35-70 N static load per leg
    loaded = static_crouch_pose(plant, hips)
    assert np.all(plain[build_plant(ROBOT).index.spring_qpos] > 0.0)
    assert np.all(loaded[plant.index.spring_qpos] == 0.0)


def test_slip_curve_falls_from_peak_to_sliding_friction():
    mu, v_reg = 1.1, 0.3
    assert slip_friction(0.1, mu, v_reg, 0.7, 1.0) == mu            # creep / grip: the peak
    assert slip_friction(v_reg, mu, v_reg, 0.7, 1.0) == mu
    speeds = np.linspace(0.3, 10.0, 50)
    values = [slip_friction(v, mu, v_reg, 0.7, 1.0) for v in speeds]
    assert all(a >= b for a, b in zip(values, values[1:]))          # monotone decreasing beyond the peak
    assert math.isclose(values[-1], 0.7 * mu, rel_tol=1e-4)         # sliding: ratio x peak
    assert slip_friction(5.0, mu, v_reg, 1.0, 1.0) == mu            # ratio 1: today's constant law


@pytest.mark.parametrize("field, value", [("leg_spring_preload_n", -1.0), ("tyre_sliding_friction_ratio", 1.5),
                                          ("tyre_sliding_speed_m_s", 0.0), ("leg_stop_timeconst_s", 0.5)])
def test_out_of_range_values_are_refused_by_name(field, value):
    with pytest.raises(RobotSpecError, match=field):
        ROBOT.replace(**{field: value})
