"""Recorded runs for looking at: the full MuJoCo state at a fixed frame rate (viewer, animation).

A replay is a run of the one runner (`pawjump.runs.runner`) with its recording option on
(``RunOptions.record_every_steps``): the same setup, engine call and measurement as
`pawjump.runs.jump.simulate`, `pawjump.runs.scene.simulate_run` or the stand-up, with qpos recorded every
few steps; nothing here changes the physics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pawjump.behaviours.profiles import StandUpParams
from pawjump.plant.model import Plant
from pawjump.parameters import JumpParams
from pawjump.robot.spec import RobotSpec
from pawjump.runs.manoeuvres import stand_up
from pawjump.runs.runner import RunOptions, RunResult
from pawjump.runs.scene import BehaviourRun, simulate_run
from pawjump.runs.jump import JumpResult, Scenario, run_jump
from pawjump.plant.trace import Trace


@dataclass(frozen=True, eq=False)
class Replay:
    """``qpos_frames`` (n_frames, nq) of ``plant.model``, one every ``frame_dt_s`` of simulated time."""

    plant: Plant
    qpos_frames: np.ndarray
    frame_dt_s: float
    trace: Trace = field(repr=False)
    energy_j: float = 0.0
    diverged: str | None = None

    @property
    def times_s(self) -> np.ndarray:
        return np.arange(len(self.qpos_frames)) * self.frame_dt_s


def steps_per_frame(fps: float, timestep_s: float) -> int:
    """Simulation steps between two recorded frames at ``fps`` frames per simulated second."""
    if not (1.0 <= fps <= 1000.0):
        raise ValueError(f"fps: must be in [1, 1000] frames per second, got {fps}")
    return max(1, int(round(1.0 / (fps * timestep_s))))


def replay_of(result: RunResult) -> Replay:
    """The `Replay` of a run that recorded its frames (`pawjump.runs.runner.Recording`), with its trace.

    Raises:
        ValueError: The run recorded nothing (it was not asked to, or MuJoCo aborted it).
    """
    rec = result.recording
    if rec is None:
        raise ValueError(f"this run recorded no frames ({result.failure_reason or 'no recording asked'})")
    return Replay(rec.plant, rec.qpos_frames, rec.frame_dt_s, result.trace, rec.energy_j, rec.diverged)


def jump_replay(params: JumpParams, robot: RobotSpec, *, scenario: Scenario | None = None,
                fps: float = 50.0) -> Replay:
    """The running jump as ``simulate`` runs it (the whole manoeuvre: until it settled or failed, at
    most the scenario's duration), recorded at ``fps``."""
    scenario = scenario or Scenario()
    every = steps_per_frame(fps, scenario.timestep_s)
    return replay_of(run_jump(params, robot, scenario, RunOptions(record_every_steps=every)))


def standup_replay(robot: RobotSpec, *, fps: float = 50.0) -> Replay:
    """The stand-up from lying on the belly (thesis section 2.6), recorded at ``fps``; its ``diverged``
    is the stand-up's failure reason (a divergence or not standing up) and its energy is not counted."""
    sp = StandUpParams()
    scenario = Scenario(duration_s=sp.total_s)
    every = steps_per_frame(fps, scenario.timestep_s)
    result = stand_up(robot=robot, params=sp, scenario=scenario, qpos_every=every)
    rec = result.recording
    return Replay(rec.plant, rec.qpos_frames, rec.frame_dt_s, result.trace, 0.0, result.failure_reason)


def behaviour_replay(run: BehaviourRun, *, fps: float = 50.0) -> tuple[Replay, JumpResult]:
    """A behaviour in its scene (`pawjump.runs.scene.behaviour_run`) as `simulate_run` runs it, recorded at
    ``fps``, and its measured result."""
    every = steps_per_frame(fps, run.scenario.timestep_s)
    result = simulate_run(run, options=RunOptions(record_every_steps=every))
    return replay_of(result), result
