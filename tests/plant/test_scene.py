"""Scenes (pawjump.plant.scene): the geometry asked for is where the compiled MjModel has it."""

import mujoco
import numpy as np
import pytest

from pawjump.plant.model import Obstacle, build_plant
from pawjump.robot.spec import load_robot
from pawjump.plant.scene import Box, Scene, box_scene, drop_scene, stairs_scene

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


def test_box_tops_are_where_the_tyre_law_acts():
    """With the default top contact the boxes are frictionless in MuJoCo (condim 1, as the floor) and
    their tops are handed to the tyre law; with "mujoco" they keep MuJoCo's friction and the law none."""
    from dataclasses import replace

    from pawjump.plant.scene import tyre_tops

    scene = stairs_scene(2, 0.15, 1.0, 2.0)
    model = build_plant(ROBOT, obstacle=scene).model
    np.testing.assert_allclose(tyre_tops(model), [(2.0, 3.0, 0.15), (3.0, 6.0, 0.30)], atol=1e-9)
    assert {int(model.geom_condim[g]) for g in range(model.ngeom) if model.geom_bodyid[g] == 0} == {1}
    mujoco_model = build_plant(ROBOT, obstacle=replace(scene, top_contact="mujoco")).model
    assert tyre_tops(mujoco_model).shape == (0, 3)
    assert tyre_tops(build_plant(ROBOT).model).shape == (0, 3)


def test_ground_under_a_wheel_is_the_highest_top_spanning_it():
    from pawjump.plant.tyre import ground_under_m, tyre_constants

    tc = tyre_constants(ROBOT, 5e-4, 1e-3, np.array([(2.0, 3.0, 0.15), (3.0, 6.0, 0.30)]))
    assert [ground_under_m(x, tc) for x in (0.0, 2.5, 3.0, 4.0, 7.0)] == [0.0, 0.15, 0.30, 0.30, 0.0]
    assert ground_under_m(2.5, tyre_constants(ROBOT, 5e-4, 1e-3)) == 0.0


def test_unknown_top_contact_is_refused():
    with pytest.raises(ValueError, match="scene top_contact: must be one of tyre-law, mujoco"):
        Scene(top_contact="ice")


def test_a_jump_on_a_platform_top_is_the_jump_on_the_floor():
    """The tyres obey the same law on a box top as on the floor: the rolling jump run on a 150 mm
    platform moves as on open ground (measured: within 0.2 mm and 0.04 deg); with MuJoCo's friction on the
    platform (the old box contact) the same jump chatters and flips (658 mm and 96 deg apart)."""
    from dataclasses import replace

    from pawjump.behaviours.presets import behaviour_preset
    from pawjump.runs.scene import behaviour_run, simulate_run

    values = dict(behaviour_preset("rolling120").values)

    def run(scene):
        return simulate_run(behaviour_run("rolling-jump", values, robot=ROBOT, scene=scene, start_speed_m_s=0.5,
                                          duration_s=2.0)).trace

    floor, top = run(Scene()), run(drop_scene(0.15, 30.0))
    n = min(len(floor.time_s), len(top.time_s))
    assert np.abs(floor["cg_x_m"][:n] - top["cg_x_m"][:n]).max() < 0.002
    assert np.abs(floor["cg_z_m"][:n] - (top["cg_z_m"][:n] - 0.15)).max() < 0.002
    assert np.abs(floor["body_pitch_rad"][:n] - top["body_pitch_rad"][:n]).max() < np.radians(0.5)
    old = run(replace(drop_scene(0.15, 30.0), top_contact="mujoco"))
    m = min(n, len(old.time_s))
    assert np.abs(floor["body_pitch_rad"][:m] - old["body_pitch_rad"][:m]).max() > np.radians(10)
