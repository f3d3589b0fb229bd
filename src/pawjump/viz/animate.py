"""Side-view animation of a jump, for papers and talks: MP4 (imageio-ffmpeg's own ffmpeg) or GIF.

MuJoCo renders offscreen where GL works (``MUJOCO_GL=egl`` on a headless machine): a rendering-only
variant of the simulated model adds a checker floor, distance marks every 0.5 m and spoked wheel discs
(massless, collision-free geoms; the physics ran on the unchanged model and only its qpos is replayed
here). A fixed orthographic camera frames the whole run, so each frame's pixels map linearly to metres
and the distance labels and the time stamp drawn on top line up with the scene. Where GL is missing, a
matplotlib side view draws the same run to scale: wheels as circles of the tyre radius on the ground,
with a spoke that turns with the wheel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterator, Sequence

import mujoco
import numpy as np
from PIL import Image, ImageDraw, ImageFont
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from pawjump.files import atomic_path
from pawjump.viz.captions import preset_label
from pawjump.metrics.jump import jump_metrics
from pawjump.plant.legs import LEGS
from pawjump.plant.model import Obstacle, build_spec
from pawjump.parameters import JumpParams
from pawjump.runs.replay import Replay, behaviour_replay, jump_replay
from pawjump.robot.spec import RobotSpec
from pawjump.plant.scene import Scene, as_scene, box_names
from pawjump.runs.scene import BehaviourRun
from pawjump.runs.jump import JumpResult

FORMATS = (".mp4", ".gif")
MARK_SPACING_M = 0.5
_CAMERA = "side"
_CAMERA_PITCH_RAD = math.radians(12.0)   # looks down a little, so the checker floor shows
_SPOKES = 3
_VISUAL_GROUP = 1
_FLOOR_HALF_WIDTH_M = 0.6   # the drawn floor strip: in an orthographic view a wide floor fills the frame


@dataclass(frozen=True)
class Framing:
    """An orthographic side view: world x in [x_min, x_max] and z in [z_min, z_max] fill the frame."""

    x_min: float
    x_max: float
    z_min: float
    z_max: float
    width_px: int
    height_px: int

    @property
    def metres_per_px(self) -> float:
        return max((self.x_max - self.x_min) / self.width_px, (self.z_max - self.z_min) / self.height_px)

    @property
    def centre(self) -> tuple[float, float]:
        return 0.5 * (self.x_min + self.x_max), 0.5 * (self.z_min + self.z_max)


def frame_the_run(replay: Replay, robot: RobotSpec, obstacle: Obstacle | Scene | None, width_px: int,
                  height_px: int) -> Framing:
    """A view holding every frame of the body and its wheels (and the scene's first edge), 10% margin."""
    scene = as_scene(obstacle)
    x = replay.qpos_frames[:, 0]
    z = replay.qpos_frames[:, 2]
    reach = 0.5 * robot.body_length_m + robot.wheel_radius_m + 0.1
    x_lo, x_hi = float(x.min()) - reach, float(x.max()) + reach
    if scene.first_edge_m is not None:
        x_hi = max(x_hi, scene.first_edge_m + 0.3)
    z_lo = -_FLOOR_HALF_WIDTH_M * math.sin(_CAMERA_PITCH_RAD) - 0.06   # the floor strip's near edge and its labels
    z_hi = float(z.max()) + 0.5 * robot.body_height_m + 0.15
    pad_x, pad_z = 0.05 * (x_hi - x_lo), 0.05 * (z_hi - z_lo)
    x_lo, x_hi, z_lo, z_hi = x_lo - pad_x, x_hi + pad_x, z_lo - pad_z, z_hi + pad_z
    scale = max((x_hi - x_lo) / width_px, (z_hi - z_lo) / height_px)   # metres per pixel, both axes
    grow_x, grow_z = scale * width_px - (x_hi - x_lo), scale * height_px - (z_hi - z_lo)
    return Framing(x_lo - grow_x / 2, x_hi + grow_x / 2, z_lo, z_hi + grow_z, width_px, height_px)


# ------------------------------------------------------------------------------------- rendering model

def _visual(geom) -> None:
    """Make a geom drawn only: no mass, no contacts."""
    geom.mass = 0.0
    geom.contype = 0
    geom.conaffinity = 0
    geom.group = _VISUAL_GROUP


def _checker_floor(spec: mujoco.MjSpec, scene: Scene) -> None:
    tex = spec.add_texture(name="checker", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                           rgb1=[0.82, 0.82, 0.78], rgb2=[0.62, 0.64, 0.66], width=256, height=256,
                           mark=mujoco.mjtMark.mjMARK_EDGE, markrgb=[0.45, 0.45, 0.45])
    mat = spec.add_material(name="checker", texuniform=True, texrepeat=[1.0 / (2 * 0.25), 1.0 / (2 * 0.25)])
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    floor = next(g for g in spec.worldbody.geoms if g.name == "floor")
    floor.material = "checker"
    floor.rgba = [1, 1, 1, 1]
    floor.size = [floor.size[0], _FLOOR_HALF_WIDTH_M, floor.size[2]]   # drawn size only: a plane collides everywhere
    boxes = set(box_names(scene))
    for geom in spec.worldbody.geoms:
        if geom.name in boxes:   # this model is never stepped: narrowing a box only changes the drawing
            geom.size = [geom.size[0], _FLOOR_HALF_WIDTH_M, geom.size[2]]
            geom.rgba = [0.55, 0.58, 0.65, 1]
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.85, 0.9, 0.97], rgb2=[0.55, 0.65, 0.8], width=256, height=1536)


def _distance_marks(spec: mujoco.MjSpec, x_min: float, x_max: float) -> None:
    start = math.ceil(x_min / MARK_SPACING_M) * MARK_SPACING_M
    for i, x in enumerate(np.arange(start, x_max, MARK_SPACING_M)):
        geom = spec.worldbody.add_geom(name=f"mark_{i}", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.006, _FLOOR_HALF_WIDTH_M, 0.0005],
                                       pos=[float(x), 0.0, 0.0005], rgba=[0.1, 0.1, 0.1, 1])
        _visual(geom)


def _spoked_wheels(spec: mujoco.MjSpec, robot: RobotSpec) -> None:
    """Hide each sphere tyre and draw a disc of the same radius with spokes on both faces."""
    r = robot.wheel_radius_m
    half_width = 0.35 * r
    for leg in LEGS:
        wheel = spec.body(f"wheel_{leg}")
        tyre = next(g for g in wheel.geoms if g.name == f"tyre_{leg}")
        tyre.rgba = [0, 0, 0, 0]
        disc = wheel.add_geom(name=f"disc_{leg}", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, half_width, 0],
                              quat=[math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0], rgba=[0.12, 0.12, 0.12, 1])
        _visual(disc)
        for side in (-1.0, 1.0):
            for k in range(_SPOKES):
                a = math.pi * k / _SPOKES
                spoke = wheel.add_geom(name=f"spoke_{leg}_{int(side > 0)}_{k}", type=mujoco.mjtGeom.mjGEOM_BOX,
                                       size=[0.85 * r, 0.001, 0.09 * r], pos=[0, side * (half_width + 0.001), 0],
                                       quat=[math.cos(a / 2), 0, math.sin(a / 2), 0], rgba=[0.95, 0.75, 0.1, 1])
                _visual(spoke)


def _side_camera(spec: mujoco.MjSpec, framing: Framing) -> None:
    cx, cz = framing.centre
    distance = 5.0
    p = _CAMERA_PITCH_RAD
    spec.worldbody.add_camera(name=_CAMERA, pos=[cx, -distance * math.cos(p), cz + distance * math.sin(p)],
                              xyaxes=[1, 0, 0, 0, math.sin(p), math.cos(p)], proj=mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC,
                              fovy=framing.metres_per_px * framing.height_px)


def rendering_model(robot: RobotSpec, obstacle: Obstacle | Scene | None, framing: Framing,
                    timestep_s: float) -> mujoco.MjModel:
    """The simulated model plus drawn-only geoms and the side camera (same bodies, joints, masses, qpos)."""
    scene = as_scene(obstacle)
    spec = build_spec(robot, timestep_s=timestep_s, obstacle=scene if scene.boxes else None)
    _checker_floor(spec, scene)
    _distance_marks(spec, framing.x_min - 1.0, framing.x_max + 1.0)
    _spoked_wheels(spec, robot)
    _side_camera(spec, framing)
    spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.visual.global_.offwidth = max(framing.width_px, 640)
    spec.visual.global_.offheight = max(framing.height_px, 480)
    return spec.compile()


# ------------------------------------------------------------------------------------------- overlays

@lru_cache(maxsize=8)
def _font(size: int):
    return ImageFont.load_default(size=size)


def _world_to_px(model: mujoco.MjModel, data: mujoco.MjData, framing: Framing, point: Sequence[float]) -> tuple[float, float]:
    """Pixel of a world point under the orthographic side camera."""
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, _CAMERA)
    rel = np.asarray(point) - data.cam_xpos[cam]
    axes = data.cam_xmat[cam].reshape(3, 3)
    scale = framing.height_px / model.cam_fovy[cam]
    return framing.width_px / 2 + rel @ axes[:, 0] * scale, framing.height_px / 2 - rel @ axes[:, 1] * scale


LABEL_MARGIN_PX = 2


def label_anchor(u_px: float, text_width_px: float, image_width_px: int) -> tuple[float, str]:
    """Where a distance mark's label goes so that it is drawn whole: centred under its mark, or, where a
    centred label would cross the frame's edge, starting (left edge) or ending (right edge) at the mark.
    Returns (x in px, PIL anchor)."""
    half = 0.5 * text_width_px
    if u_px - half < LABEL_MARGIN_PX:
        return max(u_px, LABEL_MARGIN_PX), "la"
    if u_px + half > image_width_px - LABEL_MARGIN_PX:
        return min(u_px, image_width_px - LABEL_MARGIN_PX), "ra"
    return u_px, "ma"


def _overlay(image: np.ndarray, time_s: float, marks: list[tuple[float, float, str]], title: str) -> np.ndarray:
    picture = Image.fromarray(image)
    draw = ImageDraw.Draw(picture)
    size = max(12, image.shape[0] // 24)
    label_font = _font(size * 3 // 4)
    for u, v, text in marks:
        x, anchor = label_anchor(u, draw.textlength(text, font=label_font), image.shape[1])
        draw.text((x, v + 4), text, fill=(20, 20, 20), font=label_font, anchor=anchor)
    draw.text((10, 8), f"t = {time_s:5.2f} s", fill=(255, 255, 255), font=_font(size), stroke_width=2,
              stroke_fill=(0, 0, 0))
    draw.text((image.shape[1] - 10, 8), title, fill=(255, 255, 255), font=_font(size * 3 // 4), anchor="ra",
              stroke_width=2, stroke_fill=(0, 0, 0))
    return np.asarray(picture)


def mujoco_frames(replay: Replay, robot: RobotSpec, obstacle: Obstacle | Scene | None, framing: Framing,
                  title: str) -> Iterator[np.ndarray]:
    """Rendered frames (height, width, 3) uint8 with the time stamp and distance labels drawn on."""
    model = rendering_model(robot, obstacle, framing, replay.plant.model.opt.timestep)
    data = mujoco.MjData(model)
    option = mujoco.MjvOption()
    option.geomgroup[_VISUAL_GROUP] = 1
    with mujoco.Renderer(model, framing.height_px, framing.width_px) as renderer:
        mujoco.mj_forward(model, data)
        start = math.ceil(framing.x_min / MARK_SPACING_M) * MARK_SPACING_M
        marks = [(*_world_to_px(model, data, framing, [x, -_FLOOR_HALF_WIDTH_M, 0.0]), f"{x:g} m")
                 for x in np.arange(start, framing.x_max, MARK_SPACING_M)]
        for time_s, qpos in zip(replay.times_s, replay.qpos_frames):
            data.qpos[:] = qpos
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=_CAMERA, scene_option=option)
            yield _overlay(renderer.render(), float(time_s), marks, title)


# ----------------------------------------------------------------------------------- matplotlib fallback

def _wheel_angles_rad(replay: Replay) -> np.ndarray:
    """(n_frames, 4) wheel rotation angles at the frame times, integrated from the traced wheel speeds."""
    t = replay.trace.time_s
    speed = replay.trace["wheel_speed_rad_s"]
    angle = np.concatenate([np.zeros((1, 4)), np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)[:, None], axis=0)])
    return np.stack([np.interp(replay.times_s, t, angle[:, j]) for j in range(4)], axis=1)


def matplotlib_frames(replay: Replay, robot: RobotSpec, obstacle: Obstacle | Scene | None, framing: Framing,
                      title: str) -> Iterator[np.ndarray]:
    """Side view to scale: the scene's boxes (a step, stairs, a drop's platform), body, legs, tyres as
    circles of the wheel radius with a turning spoke."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle

    tr = replay.trace
    r = robot.wheel_radius_m
    dpi = 100
    fig = plt.figure(figsize=(framing.width_px / dpi, framing.height_px / dpi), dpi=dpi)
    ax = fig.add_axes([0.07, 0.14, 0.91, 0.78])
    ax.set(xlim=(framing.x_min, framing.x_max), ylim=(framing.z_min, framing.z_max), xlabel="x (m)", ylabel="z (m)")
    ax.set_aspect("equal", adjustable="box")
    ax.axhspan(framing.z_min - 1.0, 0.0, color="0.85", zorder=0)
    ax.axhline(0.0, color="k", lw=1)
    ax.set_xticks(np.arange(math.ceil(framing.x_min / MARK_SPACING_M) * MARK_SPACING_M, framing.x_max, MARK_SPACING_M))
    ax.grid(alpha=0.3)
    for box in as_scene(obstacle).boxes:
        ax.add_patch(Rectangle((box.x_min_m, 0.0), box.length_m, box.top_m, color="0.55"))
    ax.set_title(title, fontsize=9)
    stamp = ax.text(0.01, 0.97, "", transform=ax.transAxes, ha="left", va="top")
    body = Polygon(np.zeros((4, 2)), closed=True, color="C3", alpha=0.85)
    ax.add_patch(body)
    legs = [ax.plot([], [], "-", color="0.3", lw=3)[0] for _ in LEGS]
    tyres = [ax.add_patch(Circle((0, 0), r, color="0.1")) for _ in LEGS]
    spokes = [ax.plot([], [], "-", color="gold", lw=2)[0] for _ in LEGS]
    angles = _wheel_angles_rad(replay)
    half_l, half_h = robot.body_length_m / 2, robot.body_height_m / 2
    hip_x, hip_z = robot.hip_separation_m / 2, robot.hip_height_above_body_centre_m
    try:
        for i, time_s in enumerate(replay.times_s):
            k = min(int(np.searchsorted(tr.time_s, time_s)), len(tr.time_s) - 1)
            bx, bz, p = tr["body_x_m"][k], tr["body_z_m"][k], tr["body_pitch_rad"][k]
            rot = np.array([[math.cos(p), -math.sin(p)], [math.sin(p), math.cos(p)]])
            corners = np.array([[half_l, half_h], [-half_l, half_h], [-half_l, -half_h], [half_l, -half_h]])
            body.set_xy(corners @ rot.T + [bx, bz])
            for j, leg in enumerate(LEGS):
                hip = np.array([hip_x if leg.startswith("f") else -hip_x, hip_z]) @ rot.T + [bx, bz]
                centre = np.array([tr[f"wheel_x_m_{leg}"][k], tr[f"wheel_z_m_{leg}"][k]])
                legs[j].set_data([hip[0], centre[0]], [hip[1], centre[1]])
                tyres[j].center = tuple(centre)
                a = angles[i, j]
                spokes[j].set_data([centre[0] - r * math.cos(a), centre[0] + r * math.cos(a)],
                                   [centre[1] + r * math.sin(a), centre[1] - r * math.sin(a)])
            stamp.set_text(f"t = {time_s:5.2f} s")
            fig.canvas.draw()
            yield np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    finally:
        plt.close(fig)


# --------------------------------------------------------------------------------------------- writers

def check_output(out: Path) -> None:
    if out.suffix.lower() not in FORMATS:
        raise ValueError(f"--out: the file must end in .mp4 or .gif, got {out.name!r}")


def write_video(frames: Iterator[np.ndarray], out: Path, fps: float, n_frames: int,
                on_frame: Callable[[], None] = lambda: None) -> int:
    """Write frames to ``out`` (.mp4: H.264 through imageio-ffmpeg; .gif: Pillow); returns the frame count.

    The video is written to a temporary file beside ``out`` and renamed into place, so a full disk, a
    failed encoder or a kill leaves the old file or none, never a truncated one. ffmpeg gets the file as
    a ``file:`` URL of its absolute path: a name such as ``-evil.mp4`` or ``http:x.mp4`` stays a file name,
    never an option or another protocol."""
    check_output(out)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        return _write_frames(frames, tmp, fps, on_frame)


def _write_frames(frames: Iterator[np.ndarray], out: Path, fps: float, on_frame: Callable[[], None]) -> int:
    if out.suffix.lower() == ".gif":
        images = []
        for frame in frames:
            images.append(Image.fromarray(frame))
            on_frame()
        images[0].save(out, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
        return len(images)
    import imageio_ffmpeg

    writer = None
    count = 0
    try:
        for frame in frames:
            if writer is None:
                writer = imageio_ffmpeg.write_frames(f"file:{out.resolve()}", (frame.shape[1], frame.shape[0]), fps=fps,
                                                     codec="libx264", pix_fmt_out="yuv420p", macro_block_size=2,
                                                     quality=8)
                writer.send(None)
            writer.send(np.ascontiguousarray(frame))
            count += 1
            on_frame()
    finally:
        if writer is not None:
            writer.close()
    return count


def _even(n: int) -> int:
    return n + (n % 2)


def animate_replay(replay: Replay, robot: RobotSpec, out: str | Path, *, obstacle: Obstacle | Scene | None = None,
                   renderer: str = "auto", width_px: int = 768, height_px: int = 432, title: str = "",
                   console: Console | None = None, progress: bool = True) -> tuple[str, int]:
    """Write the replay as a video; returns (renderer used, frames written).

    ``renderer``: "mujoco" (offscreen GL, raises if GL is unavailable), "matplotlib", or "auto" (MuJoCo,
    falling back to matplotlib when no GL context can be made).
    """
    out = Path(out)
    check_output(out)
    if renderer not in ("auto", "mujoco", "matplotlib"):
        raise ValueError(f"renderer: must be auto, mujoco or matplotlib, got {renderer!r}")
    framing = frame_the_run(replay, robot, obstacle, _even(width_px), _even(height_px))
    fps = 1.0 / replay.frame_dt_s
    n = len(replay.qpos_frames)
    columns = (TextColumn("rendering {task.fields[name]}", markup=False), BarColumn(), MofNCompleteColumn(),
               TimeRemainingColumn())   # markup=False: a file name shows as written
    with Progress(*columns, console=console or Console(stderr=True), disable=not progress, transient=True) as bar:
        task = bar.add_task("frames", total=n, name=out.name)
        tick = lambda: bar.advance(task)   # noqa: E731 - tiny local helper
        if renderer in ("auto", "mujoco"):
            try:
                return "mujoco", write_video(mujoco_frames(replay, robot, obstacle, framing, title), out, fps, n, tick)
            except (mujoco.FatalError, RuntimeError, OSError, ImportError):   # no GL context on this machine
                if renderer == "mujoco":
                    raise
                bar.reset(task)
        return "matplotlib", write_video(matplotlib_frames(replay, robot, obstacle, framing, title), out, fps, n, tick)


def jump_title(robot_name: str, preset: str, height_m: float) -> str:
    """The animation's title: robot, preset and what the jump cleared (``"PAW, physical-wide: running jump,
    66 mm cleared"``; ``"no height cleared"`` for 0)."""
    cleared = f"{height_m * 1000:.0f} mm cleared" if height_m > 0 else "no height cleared"
    return f"{robot_name}, {preset}: running jump, {cleared}"


def animate_jump(params: JumpParams, robot: RobotSpec, out: str | Path, *, fps: int = 50, renderer: str = "auto",
                 scenario=None, width_px: int = 768, height_px: int = 432, progress: bool = True,
                 preset: str | None = None) -> str:
    """Simulate the jump and write its animation, titled with the robot, ``preset`` (default: the preset
    equal to ``params``, else "own parameters") and the height cleared; returns the renderer used
    ("mujoco" or "matplotlib")."""
    check_output(Path(out))
    replay = jump_replay(params, robot, scenario=scenario, fps=fps)
    height, _, _ = jump_metrics(replay.trace, robot, replay.energy_j, replay.diverged)
    obstacle = scenario.obstacle if scenario is not None else None
    title = jump_title(robot.name, preset if preset is not None else preset_label(params), height)
    used, _ = animate_replay(replay, robot, out, obstacle=obstacle, renderer=renderer, width_px=width_px,
                             height_px=height_px, title=title, progress=progress)
    return used


def animate_behaviour(run: BehaviourRun, out: str | Path, *, fps: int = 50, renderer: str = "auto",
                      width_px: int = 768, height_px: int = 432, progress: bool = True,
                      preset: str | None = None) -> tuple[str, JumpResult]:
    """Simulate a behaviour in its scene (`pawjump.runs.scene.behaviour_run`) and write its side-view
    animation, the scene's boxes drawn, titled with the robot, ``preset`` (default: the behaviour's
    name) and the outcome; returns (renderer used, the measured result)."""
    check_output(Path(out))
    replay, result = behaviour_replay(run, fps=fps)
    m = result.metrics
    outcome = "landed on the target" if m.get("landed_on_step") else (
        "failed" if result.failed else ("cleared" if m.get("obstacle_cleared") else "not on the target"))
    title = f"{run.robot.name}, {preset or run.behaviour.name}: {run.behaviour.name}, {run.scene.kind}: {outcome}"
    used, _ = animate_replay(replay, run.robot, out, obstacle=run.scene, renderer=renderer, width_px=width_px,
                             height_px=height_px, title=title, progress=progress)
    return used, result


def snapshot_strip(run: BehaviourRun, out: str | Path, times_s: Sequence[float], *, renderer: str = "auto",
                   width_px: int = 640, height_px: int = 360, preset: str | None = None) -> tuple[str, JumpResult]:
    """A still for the docs: the side-view frames at ``times_s`` (s of simulated time, each clipped to the
    run) stacked top to bottom into one PNG, the scene drawn, titled with the robot and ``preset`` (default:
    the behaviour's name); returns (renderer used, the measured result)."""
    if Path(out).suffix.lower() != ".png":
        raise ValueError(f"out: the still must be a .png file, got {Path(out).name!r}")
    replay, result = behaviour_replay(run, fps=50)
    framing = frame_the_run(replay, run.robot, run.scene, _even(width_px), _even(height_px))
    wanted = [min(int(round(t / replay.frame_dt_s)), len(replay.qpos_frames) - 1) for t in times_s]
    title = f"{run.robot.name}, {preset or run.behaviour.name}: {run.behaviour.name}"
    used = "mujoco" if renderer in ("auto", "mujoco") else "matplotlib"
    try:
        frames = _frames_at(mujoco_frames(replay, run.robot, run.scene, framing, title), wanted) if used == "mujoco" else None
    except (mujoco.FatalError, RuntimeError, OSError, ImportError):
        if renderer == "mujoco":
            raise
        frames, used = None, "matplotlib"
    if frames is None:
        frames = _frames_at(matplotlib_frames(replay, run.robot, run.scene, framing, title), wanted)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        Image.fromarray(np.concatenate(frames, axis=0)).save(tmp, format="PNG")
    return used, result


def _frames_at(frames: Iterator[np.ndarray], wanted: Sequence[int]) -> list[np.ndarray]:
    """The frames of ``frames`` whose index is in ``wanted``, in ``wanted``'s order."""
    picked = {}
    for i, frame in enumerate(frames):
        if i in wanted:
            picked[i] = frame
        if len(picked) == len(set(wanted)):
            break
    return [picked[i] for i in wanted]
