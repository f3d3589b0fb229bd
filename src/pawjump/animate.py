"""Side-view animation of a jump: MuJoCo offscreen rendering where GL works, a matplotlib side view otherwise."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pawjump.parameters import JumpParams
from pawjump.robot import RobotSpec


def _mujoco_frames(plant, qpos_frames: np.ndarray, width: int = 640, height: int = 360) -> list[np.ndarray]:
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    data = mujoco.MjData(plant.model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.azimuth, camera.elevation, camera.distance = 90.0, -5.0, 1.6
    frames = []
    with mujoco.Renderer(plant.model, height, width) as renderer:
        for q in qpos_frames:
            data.qpos[:] = q
            mujoco.mj_forward(plant.model, data)
            camera.lookat[:] = [data.qpos[0], 0.0, 0.2]
            renderer.update_scene(data, camera)
            frames.append(renderer.render().copy())
    return frames


def _write_frames(frames: list[np.ndarray], out: Path, fps: int) -> None:
    from PIL import Image

    if out.suffix.lower() == ".gif":
        images = [Image.fromarray(f) for f in frames]
        images[0].save(out, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.animation as animation
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(frames[0].shape[1] / 100, frames[0].shape[0] / 100), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1]); ax.axis("off")
    image = ax.imshow(frames[0])
    anim = animation.FuncAnimation(fig, lambda i: image.set_data(frames[i]), frames=len(frames))
    anim.save(out, writer=animation.FFMpegWriter(fps=fps))
    plt.close(fig)


def _matplotlib_animation(trace, robot: RobotSpec, out: Path, fps: int, jump_height_m: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.animation as animation
    import matplotlib.pyplot as plt

    from pawjump.plots import side_view_frames

    times = np.arange(0.0, trace.time_s[-1], 1.0 / fps)
    frames = side_view_frames(trace, robot, times)
    xs = np.concatenate([f[:, 0] for f in frames])
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.set(xlim=(xs.min() - 0.1, xs.max() + 0.1), ylim=(-0.02, 0.6), aspect="equal", xlabel="x (m)", ylabel="z (m)")
    ax.axhline(0, color="k", lw=1)
    if jump_height_m > 0:
        ax.axhline(jump_height_m, color="C3", ls="--", lw=1, label=f"cleared {jump_height_m * 1000:.0f} mm")
        ax.legend(loc="upper left", fontsize=8)
    line, = ax.plot([], [], "-o", lw=3)
    label = ax.text(0.99, 0.95, "", transform=ax.transAxes, ha="right", va="top")

    def draw(i):
        line.set_data(frames[i][:, 0], frames[i][:, 1])
        label.set_text(f"t = {times[i]:.2f} s")
        return line, label

    anim = animation.FuncAnimation(fig, draw, frames=len(frames), blit=True)
    writer = animation.PillowWriter(fps=fps) if out.suffix.lower() == ".gif" else animation.FFMpegWriter(fps=fps)
    anim.save(out, writer=writer)
    plt.close(fig)


def animate_jump(params: JumpParams, robot: RobotSpec, out: str | Path, *, fps: int = 50,
                 renderer: str = "auto", scenario=None) -> str:
    """Simulate the jump and write an animation; returns the renderer used ("mujoco" or "matplotlib")."""
    from pawjump.kernel import run_profile   # lazy imports (start-up cost of MuJoCo and numba)
    from pawjump.metrics import jump_metrics
    from pawjump.simulation import Scenario, jump_setup

    out = Path(out)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"--out: the file must end in .gif or .mp4, got {out.name!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    scenario = scenario or Scenario()
    plant, profile, qpos0 = jump_setup(params, robot, scenario)
    every = max(1, int(round(1.0 / (fps * scenario.timestep_s))))
    outcome = run_profile(plant, profile, qpos0, qpos_every=every)
    if renderer in ("auto", "mujoco"):
        try:
            _write_frames(_mujoco_frames(plant, outcome.qpos_frames), out, fps)
            return "mujoco"
        except Exception:
            if renderer == "mujoco":
                raise
    trace = outcome.trace
    height, _, _ = jump_metrics(trace, robot, outcome.energy_j, outcome.diverged)
    _matplotlib_animation(trace, robot, out, fps, height)
    return "matplotlib"
