"""Animation: MP4 (imageio-ffmpeg) and GIF with the expected frame count; rendering never touches physics."""

import imageio_ffmpeg
import mujoco
import numpy as np
import pytest
from PIL import Image

from pawjump.viz.animate import Framing, animate_replay, frame_the_run, rendering_model
from pawjump.plant.model import Obstacle, build_plant
from pawjump.parameters import preset
from pawjump.runs.replay import jump_replay
from pawjump.robot.spec import default_robot
from pawjump.runs.jump import Scenario

FPS = 20
DURATION_S = 0.3   # 6 frames at 20 fps


@pytest.fixture(scope="module")
def replay():
    return jump_replay(preset("manual"), default_robot(), scenario=Scenario(duration_s=DURATION_S), fps=FPS)


def _gl_works() -> bool:
    try:
        model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1' type='sphere'/></worldbody></mujoco>")
        with mujoco.Renderer(model, 32, 32) as renderer:
            renderer.render()
        return True
    except Exception:   # no EGL/OSMesa/GLFW context on this machine
        return False


RENDERERS = ["matplotlib", pytest.param("mujoco", marks=pytest.mark.skipif(not _gl_works(), reason="no GL context"))]


@pytest.mark.parametrize("renderer", RENDERERS)
def test_animation_writes_mp4_and_gif_with_the_expected_frame_count(tmp_path, replay, renderer):
    expected = int(round(DURATION_S * FPS))
    assert len(replay.qpos_frames) == expected
    mp4, gif = tmp_path / "jump.mp4", tmp_path / "jump.gif"
    used, written = animate_replay(replay, default_robot(), mp4, renderer=renderer, width_px=320, height_px=180,
                                   progress=False)
    assert (used, written) == (renderer, expected)
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(mp4))
    assert frames == expected and seconds == pytest.approx(DURATION_S, abs=1.0 / FPS)
    used, written = animate_replay(replay, default_robot(), gif, renderer=renderer, width_px=320, height_px=180,
                                   progress=False)
    with Image.open(gif) as image:
        assert image.n_frames == expected and image.size == (320, 180)
        first = np.asarray(image.convert("RGB"))
        image.seek(expected - 1)
        last = np.asarray(image.convert("RGB"))
    assert np.abs(first.astype(int) - last.astype(int)).mean() > 1.0   # the robot moved between them


def test_rendering_model_has_the_simulated_physics(replay):
    robot = default_robot()
    obstacle = Obstacle(height_m=0.1, distance_m=1.5)
    physics = build_plant(robot, obstacle=obstacle).model
    framing = frame_the_run(replay, robot, obstacle, 320, 180)
    drawn = rendering_model(robot, obstacle, framing, physics.opt.timestep)
    assert drawn.nq == physics.nq and drawn.nv == physics.nv and drawn.nbody == physics.nbody
    for name in ("body_mass", "body_inertia", "body_ipos", "dof_armature", "jnt_stiffness"):
        np.testing.assert_array_equal(getattr(drawn, name), getattr(physics, name), err_msg=name)
    names = lambda m: {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) for i in range(m.ngeom)}   # noqa: E731
    added = sorted(names(drawn) - names(physics))
    assert added and all(drawn.geom(n).contype == 0 and drawn.geom(n).conaffinity == 0 for n in added)
    assert any(n.startswith("spoke_") for n in added) and any(n.startswith("mark_") for n in added)


def test_framing_holds_the_whole_run_at_the_frame_aspect(replay):
    framing = frame_the_run(replay, default_robot(), None, 400, 200)
    assert isinstance(framing, Framing)
    x = replay.qpos_frames[:, 0]
    assert framing.x_min < x.min() and framing.x_max > x.max()
    assert (framing.x_max - framing.x_min) / (framing.z_max - framing.z_min) == pytest.approx(2.0)
    assert framing.z_min < 0.0 < replay.qpos_frames[:, 2].max() < framing.z_max


def test_bad_output_suffix_is_a_clear_error(tmp_path, replay):
    with pytest.raises(ValueError, match="must end in .mp4 or .gif"):
        animate_replay(replay, default_robot(), tmp_path / "jump.avi", progress=False)


def _scene_frame(replay, scene, renderer):
    from pawjump.viz.animate import matplotlib_frames, mujoco_frames

    framing = frame_the_run(replay, default_robot(), scene, 320, 180)
    frames = matplotlib_frames if renderer == "matplotlib" else mujoco_frames
    return np.asarray(next(iter(frames(replay, default_robot(), scene, framing, ""))), dtype=int)


@pytest.mark.parametrize("renderer", RENDERERS)
@pytest.mark.parametrize("kind", ["box", "stairs", "drop"])
def test_the_scene_is_drawn(replay, renderer, kind):
    """Each scene's boxes appear in the side view: a frame with the scene differs from one without it,
    and more where the stairs' second step stands (both within the framing: first edge 0.6 m ahead)."""
    from pawjump.plant.scene import Scene, box_scene, drop_scene, stairs_scene

    scene = {"box": box_scene(0.15, 0.6, 0.5), "stairs": stairs_scene(2, 0.1, 0.2, 0.5),
             "drop": drop_scene(0.15, 0.6)}[kind]
    plain, drawn = _scene_frame(replay, Scene(), renderer), _scene_frame(replay, scene, renderer)
    changed = np.abs(plain - drawn).sum(axis=2) > 30
    assert changed.mean() > 0.01


def test_rendering_model_narrows_every_box_of_a_scene():
    from pawjump.viz.animate import _FLOOR_HALF_WIDTH_M
    from pawjump.plant.scene import stairs_scene

    framing = Framing(-0.5, 2.0, -0.2, 0.6, 320, 180)
    model = rendering_model(default_robot(), stairs_scene(2, 0.15, 0.5, 1.0), framing, 5e-4)
    for name in ("box_0", "box_1"):
        size = model.geom_size[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)]
        assert size[1] == pytest.approx(_FLOOR_HALF_WIDTH_M)
