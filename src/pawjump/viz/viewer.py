"""Replay a recorded run in MuJoCo's passive viewer, in real time, until the window is closed."""

from __future__ import annotations

import os
import sys
import time

import mujoco

from pawjump.runs.replay import Replay


class NoDisplayError(RuntimeError):
    """No window system to open a viewer on."""


def display_available() -> bool:
    """True where a window can open: macOS and Windows always; elsewhere an X11 or Wayland display."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def check_display() -> None:
    """Raise NoDisplayError (one line) where no viewer can open."""
    if not display_available():
        raise NoDisplayError("no display: the MuJoCo viewer needs a window system (DISPLAY or WAYLAND_DISPLAY "
                             "is unset); write a video with `pawjump animate` instead")


def play(replay: Replay, *, loop: bool = True) -> None:
    """Show the replay in real time (repeating while ``loop``) until the viewer window is closed."""
    import mujoco.viewer   # lazy: pulls in glfw, which needs a display

    check_display()
    model = replay.plant.model
    data = mujoco.MjData(model)
    try:
        handle = mujoco.viewer.launch_passive(model, data, show_left_ui=False, show_right_ui=False)
    except Exception as exc:   # glfw/GL failures arrive as assorted exception types
        raise NoDisplayError(f"cannot open the MuJoCo viewer: {type(exc).__name__}: {exc}".splitlines()[0]) from exc
    with handle as viewer:
        while viewer.is_running():
            start = time.perf_counter()
            for i, qpos in enumerate(replay.qpos_frames):
                if not viewer.is_running():
                    return
                data.qpos[:] = qpos
                mujoco.mj_forward(model, data)
                viewer.sync()
                delay = start + (i + 1) * replay.frame_dt_s - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            if not loop:
                return
            time.sleep(0.5)
