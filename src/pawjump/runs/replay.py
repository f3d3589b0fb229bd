"""Recorded runs for looking at: the full MuJoCo state at a fixed frame rate (viewer, animation).

A replay is simulated exactly as `pawjump.runs.jump.simulate` would run it (same plant, profile
and start), with qpos recorded every few steps; nothing here changes the physics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pawjump.behaviours.profiles import StandUpParams
from pawjump.plant.model import Plant
from pawjump.parameters import JumpParams
from pawjump.robot.spec import RobotSpec
from pawjump.plant.kernel import plant_for, run_profile
from pawjump.runs.manoeuvres import stand_up
from pawjump.runs.scene import BehaviourRun, flip_stop, measure_behaviour, run_stop
from pawjump.runs.jump import JumpResult, Scenario, jump_setup, jump_stop_rule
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


def jump_replay(params: JumpParams, robot: RobotSpec, *, scenario: Scenario | None = None,
                fps: float = 50.0) -> Replay:
    """The running jump as ``simulate`` runs it (the whole manoeuvre: until it settled or failed, at
    most the scenario's duration), recorded at ``fps``."""
    scenario = scenario or Scenario()
    plant, profile, qpos0 = jump_setup(params, robot, scenario)
    every = steps_per_frame(fps, scenario.timestep_s)
    outcome = run_profile(plant, profile, qpos0, qpos_every=every, stop=jump_stop_rule(params, scenario))
    return Replay(plant, outcome.qpos_frames, every * scenario.timestep_s, outcome.trace, outcome.energy_j,
                  outcome.diverged)


def standup_replay(robot: RobotSpec, *, fps: float = 50.0) -> Replay:
    """The stand-up from lying on the belly (thesis section 2.6), recorded at ``fps``."""
    sp = StandUpParams()
    scenario = Scenario(duration_s=sp.total_s)
    every = steps_per_frame(fps, scenario.timestep_s)
    result = stand_up(robot=robot, params=sp, scenario=scenario, qpos_every=every)
    return Replay(plant_for(robot, scenario.timestep_s), result.qpos_frames, every * scenario.timestep_s,
                  result.trace, 0.0, result.failure_reason)


def behaviour_replay(run: BehaviourRun, *, fps: float = 50.0) -> tuple[Replay, JumpResult]:
    """A behaviour in its scene (`pawjump.runs.scene.behaviour_run`) as `run_behaviour` runs it, recorded at
    ``fps``, and its measured result."""
    every = steps_per_frame(fps, run.scenario.timestep_s)
    outcome = run_profile(run.plant, run.profile, run.qpos0, qvel0=run.qvel0, should_stop=flip_stop,
                          qpos_every=every, stop=run_stop(run))
    replay = Replay(run.plant, outcome.qpos_frames, every * run.scenario.timestep_s, outcome.trace,
                    outcome.energy_j, outcome.diverged)
    return replay, measure_behaviour(run, outcome)
