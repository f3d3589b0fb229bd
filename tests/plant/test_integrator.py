"""The integrator (issue 25 item 3): Euler for the kernel's torque motors gives the implicitfast run bit
for bit (joint damping is the only velocity-dependent force MuJoCo sees, and both treat it implicitly);
MuJoCo's dcmotors keep implicitfast (their back-emf is an actuator damping only it integrates)."""

import mujoco
import numpy as np
import pytest

from pawjump.parameters import PRESETS
from pawjump.plant.kernel import run_profile
from pawjump.plant.model import integrator_for
from pawjump.robot.spec import default_robot, load_robot
from pawjump.runs.jump import Scenario, jump_setup, jump_stop_rule, robot_for_scenario


def test_each_motor_model_gets_its_integrator():
    robot = default_robot()
    assert integrator_for(robot) == mujoco.mjtIntegrator.mjINT_EULER
    assert integrator_for(robot.replace(motor_model="mujoco")) == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


@pytest.mark.parametrize("robot_name, preset", [("paw", "manual"), ("paw-light-drive", "optimized")])
def test_euler_and_implicitfast_give_the_same_run_bit_for_bit(robot_name, preset):
    scenario = Scenario()
    params = PRESETS[preset]
    plant, profile, qpos0 = jump_setup(params, robot_for_scenario(load_robot(robot_name), scenario), scenario)
    stop = jump_stop_rule(params, scenario)
    assert plant.model.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER
    euler = run_profile(plant, profile, qpos0, stop=stop).log.copy()
    plant.model.opt.integrator = int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
    try:
        implicit = run_profile(plant, profile, qpos0, stop=stop).log.copy()
    finally:
        plant.model.opt.integrator = int(mujoco.mjtIntegrator.mjINT_EULER)
    assert euler.shape == implicit.shape and len(euler) > 2000
    assert np.array_equal(euler, implicit)
