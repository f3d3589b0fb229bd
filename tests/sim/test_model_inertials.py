"""Where the compiled model puts the masses that model.py gives explicitly (body and gearbox shafts).

MjSpec leaves a body's ``ipos`` unset (NaN) unless told, and MuJoCo 4.0.1 then compiles the centre of mass
at the body's ``pos`` expressed in its own frame, i.e. offset by ``pos`` once more. Found while reading the
shaft inertia for the belt test (issue 9); the fix belongs in model.py (``ipos=[0, 0, 0]`` on the bodies
built with an explicit mass), which another change owns, so these record the fault strictly.
"""

import mujoco
import numpy as np
import pytest

from pawjump.model import build_plant
from pawjump.robot import default_robot


@pytest.mark.xfail(strict=True, reason="model.py: the chassis mass compiles 0.212 m (pos) above the chassis centre")
def test_chassis_centre_of_mass_is_the_chassis_centre():
    m = build_plant(default_robot()).model
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "body")
    np.testing.assert_allclose(m.body_ipos[body], 0.0, atol=1e-9)


@pytest.mark.xfail(strict=True, reason="model.py: each 1 g shaft's mass compiles at twice the hip offset")
def test_gearbox_shaft_mass_sits_on_the_hip_axis():
    plant = build_plant(default_robot())
    m = plant.model
    for dof in plant.index.shaft_dof:
        np.testing.assert_allclose(m.body_ipos[m.dof_bodyid[dof]], 0.0, atol=1e-9)
