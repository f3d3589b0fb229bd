"""pawjump view: replay frames, and the one-line refusal without a display."""

import os
import subprocess
import sys

import numpy as np
import pytest

from pawjump.parameters import preset
from pawjump.runs.replay import jump_replay, standup_replay, steps_per_frame
from pawjump.robot.spec import default_robot
from pawjump.runs.jump import Scenario


def test_view_without_a_display_says_so_in_one_line_and_fails():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    out = subprocess.run([sys.executable, "-m", "pawjump.cli", "view", "--preset", "manual"], capture_output=True,
                         text=True, env=env, timeout=120)
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: no display"), out.stderr
    assert out.stdout == ""


def test_jump_replay_records_the_whole_run_at_the_frame_rate():
    scenario = Scenario(duration_s=0.6)
    replay = jump_replay(preset("manual"), default_robot(), scenario=scenario, fps=50)
    assert replay.frame_dt_s == pytest.approx(0.02)
    assert len(replay.qpos_frames) == 30   # 0.6 s at 50 frames a second
    assert replay.qpos_frames.shape[1] == replay.plant.model.nq
    # the recorded body x follows the trace's body x at the frame times (the trace's positions are the
    # kinematics of the step before: one 0.5 ms step at ~2.5 m/s is 1.3 mm)
    k = np.searchsorted(replay.trace.time_s, replay.times_s[-1])
    assert replay.trace["body_x_m"][k] > 0.3
    assert replay.qpos_frames[-1, 0] == pytest.approx(replay.trace["body_x_m"][k], abs=3e-3)


def test_standup_replay_ends_standing():
    replay = standup_replay(default_robot(), fps=25)
    assert replay.diverged is None
    assert replay.qpos_frames[-1, 2] > replay.qpos_frames[0, 2] + 0.1   # the body rose off the floor


def test_frame_rate_is_checked():
    assert steps_per_frame(50, 0.0005) == 40
    with pytest.raises(ValueError, match="fps"):
        steps_per_frame(0, 0.0005)
