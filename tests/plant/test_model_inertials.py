"""Where the compiled model puts the masses that plant/model.py gives explicitly (body and gearbox shafts).

MjSpec leaves a body's ``ipos`` unset (NaN) unless told, and MuJoCo 4.0.1 then compiles the centre of mass
at the body's ``pos`` expressed in its own frame, i.e. offset by ``pos`` once more (the chassis CoM was
0.212 m above the chassis centre until issue 9 round 2). plant/model.py sets ``ipos = [0, 0, 0]`` on every body
built with an explicit mass; the bodies whose inertials come from their geoms must keep them there.
"""

import mujoco
import numpy as np

from pawjump.plant.model import build_plant, wheel_centre_depth_m
from pawjump.robot.spec import default_robot


def _body(m, name):
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)


def test_chassis_centre_of_mass_is_the_chassis_centre():
    m = build_plant(default_robot()).model
    np.testing.assert_allclose(m.body_ipos[_body(m, "body")], 0.0, atol=1e-9)


def test_gearbox_shaft_mass_sits_on_the_hip_axis():
    plant = build_plant(default_robot())
    m = plant.model
    for dof in plant.index.shaft_dof:
        np.testing.assert_allclose(m.body_ipos[m.dof_bodyid[dof]], 0.0, atol=1e-9)


def test_geom_inertials_sit_at_their_geoms_centres():
    robot = default_robot()
    m = build_plant(robot).model
    depth = wheel_centre_depth_m(robot)
    for leg in ("fl", "fr", "rl", "rr"):
        np.testing.assert_allclose(m.body_ipos[_body(m, f"leg_{leg}")], [0, 0, -0.3 * depth], atol=1e-9)
        np.testing.assert_allclose(m.body_ipos[_body(m, f"lower_{leg}")], [0, 0, 0.25 * depth], atol=1e-9)
        np.testing.assert_allclose(m.body_ipos[_body(m, f"wheel_{leg}")], 0.0, atol=1e-9)


def test_whole_robot_centre_of_mass_at_start():
    """Body at its centre, legs hanging below the hips: the subtree CoM is the mass-weighted mean."""
    robot = default_robot()
    plant = build_plant(robot)
    m, d = plant.model, mujoco.MjData(plant.model)
    mujoco.mj_forward(m, d)
    com = d.subtree_com[_body(m, "body")]
    legs = m.body_subtreemass[_body(m, "body")] - robot.body_mass_kg
    leg_com_z = np.mean([d.subtree_com[_body(m, f"shaft_{leg}")][2] for leg in ("fl", "fr", "rl", "rr")])
    expected = (robot.body_mass_kg * robot.leg_length_m + legs * leg_com_z) / (robot.body_mass_kg + legs)
    np.testing.assert_allclose(com[2], expected, atol=1e-9)
    assert com[2] < robot.leg_length_m   # below the chassis centre: the legs hang under it


def test_chassis_centre_of_mass_follows_the_robot_offsets():
    robot = default_robot().replace(body_com_forward_m=-0.03, body_com_height_m=0.05)
    m = build_plant(robot).model
    np.testing.assert_allclose(m.body_ipos[_body(m, "body")], [-0.03, 0.0, 0.05], atol=1e-9)
    from pawjump.robot.spec import load_robot
    light = build_plant(load_robot("paw-light-drive")).model   # the issue-2 corner keeps the old, high CoM
    np.testing.assert_allclose(light.body_ipos[_body(light, "body")], [0.0, 0.0, 0.212], atol=1e-9)
