"""Scenes (pawjump.scene): the geometry asked for is where the compiled MjModel has it."""

import mujoco
import numpy as np
import pytest

from pawjump.model import Obstacle, build_plant
from pawjump.robot import load_robot
from pawjump.scene import Box, Scene, box_scene, drop_scene, stairs_scene

ROBOT = load_robot("paw-light-drive")


def _boxes(model: mujoco.MjModel) -> list[tuple[float, float, float, float]]:
    """(x_min, x_max, z_min, z_max) of every box geom of the world, read from the compiled model."""
    out = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == 0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            (cx, _, cz), (hx, _, hz) = model.geom_pos[g], model.geom_size[g]
            out.append((cx - hx, cx + hx, cz - hz, cz + hz))
    return sorted(out)


def test_box_is_where_asked():
    model = build_plant(ROBOT, obstacle=box_scene(0.15, 2.0, 0.6)).model
    np.testing.assert_allclose(_boxes(model), [(2.0, 2.6, 0.0, 0.15)], atol=1e-9)
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "obstacle") >= 0


def test_obstacle_builds_the_same_box_as_before():
    model = build_plant(ROBOT, obstacle=Obstacle(height_m=0.12, distance_m=2.5)).model
    np.testing.assert_allclose(_boxes(model), [(2.5, 5.5, 0.0, 0.12)], atol=1e-9)


def test_stairs_are_where_asked():
    scene = stairs_scene(3, 0.15, 0.5, 2.0)
    model = build_plant(ROBOT, obstacle=scene).model
    np.testing.assert_allclose(_boxes(model), [(2.0, 2.5, 0.0, 0.15), (2.5, 3.0, 0.0, 0.30), (3.0, 6.0, 0.0, 0.45)],
                               atol=1e-9)
    np.testing.assert_allclose(scene.ground_height_m([1.0, 2.2, 2.7, 4.0, 7.0]), [0, 0.15, 0.30, 0.45, 0])


def test_drop_platform_carries_the_start_and_ends_where_asked():
    scene = drop_scene(0.15, 1.2)
    (x0, x1, z0, z1), = _boxes(build_plant(ROBOT, obstacle=scene).model)
    assert x0 < -0.5 and x1 == pytest.approx(1.2) and (z0, z1) == pytest.approx((0.0, 0.15))
    assert scene.start_height_m == pytest.approx(0.15)
    assert scene.first_edge_m == pytest.approx(1.2)


@pytest.mark.parametrize("make, fragment", [
    (lambda: box_scene(0.0, 2.0), "obstacle height_m: must be in (0, 1] m"),
    (lambda: box_scene(0.1, 0.1), "obstacle distance_m: must be in [0.3, 50] m"),
    (lambda: box_scene(0.1, 2.0, 0.01), "obstacle length_m"),
    (lambda: stairs_scene(0, 0.1, 0.5, 2.0), "steps: must be an integer in [1, 10]"),
    (lambda: stairs_scene(2, 0.6, 0.5, 2.0), "step rise_m"),
    (lambda: stairs_scene(2, 0.1, 0.05, 2.0), "step tread_m"),
    (lambda: drop_scene(1.5, 2.0), "drop height_m"),
    (lambda: Box(1.0, 0.5, 0.1), "box x_max_m"),
    (lambda: Scene(kind="hill"), "scene kind"),
])
def test_bad_scene_is_a_one_line_error(make, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace("[", r"\[").replace("]", r"\]")) as exc:
        make()
    assert "\n" not in str(exc.value)
