"""The one run path: every simulation of pawjump starts here.

A run is a `RunSetup` (the plant, the behaviour's desired profile, the start state, the stop rule and,
for a jump, the brake start the metrics read) stepped by one engine (`RunOptions.engine`: the numba
kernel of `pawjump.plant.kernel.run_profile` around MuJoCo, or Drake's `run_profile_drake`) and measured
into one result type, `RunResult`: ``failed``, ``failure_reason``, ``metrics`` (a dict, SI units in the
names), ``trace`` and, when asked, a `Recording` of the full state for the viewer and the animation.

`execute` is the engine call (the only place the engine is chosen); `run` is `execute` followed by a
measurement, the trace kept or dropped and the recording attached. The thesis jump (`runs.jump`), scene
runs (`runs.scene`), the manoeuvres (`runs.manoeuvres`), the belt rig (`runs.belt_rig`) and replays
(`runs.replay`: a run with ``record_every_steps``) all go through them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from pawjump.plant.control import Profile
from pawjump.plant.drake_engine import FRICTION_MODELS, EngineUnavailable, check_engine, run_profile_drake
from pawjump.plant.kernel import RunOutcome, run_profile
from pawjump.plant.model import Plant
from pawjump.plant.trace import Trace

DEFAULT_CHECK_EVERY_STEPS = 40   # steps between two calls of a Python stop callback (as run_profile's default)


@dataclass(frozen=True, eq=False)
class RunSetup:
    """What one run steps: ``plant`` along ``profile`` from ``qpos0`` (at rest, or moving with ``qvel0``).

    ``stop``: the stop machine's constants (`pawjump.plant.stoprule.stop_constants`; None: run the whole
    profile). ``should_stop(log, k)``: a Python callback that may also end the run, checked every
    ``check_every_steps`` steps (the MuJoCo engine only). ``brake_start_s``: when the rear wheels start
    braking (s; a jump's t_w plus any rolling and approach, `pawjump.behaviours.profiles.brake_start_s`),
    computed once with the profile and carried here to the metrics; None where the run has no brake.
    """

    plant: Plant
    profile: Profile
    qpos0: np.ndarray
    qvel0: np.ndarray | None = None
    stop: np.ndarray | None = None
    should_stop: Callable[[np.ndarray, int], bool] | None = None
    check_every_steps: int = DEFAULT_CHECK_EVERY_STEPS
    brake_start_s: float | None = None

    @property
    def timestep_s(self) -> float:
        return float(self.plant.model.opt.timestep)


@dataclass(frozen=True)
class RunOptions:
    """How a run is stepped and what it keeps: the ``engine`` ("mujoco" or "drake", `pawjump.plant.drake_engine`),
    the full qpos recorded every ``record_every_steps`` steps (0: none; for replay and rendering),
    whether the result keeps its trace (``keep_trace=False`` in large batches, to save memory), and on
    Drake its tyre friction (``drake_friction``: SAP's "coulomb", or the MuJoCo plant's "tyre-law", a
    diagnostic, docs/validation.md)."""

    engine: str = "mujoco"
    record_every_steps: int = 0
    keep_trace: bool = True
    drake_friction: str = "coulomb"

    def __post_init__(self) -> None:
        check_engine(self.engine)
        if self.drake_friction not in FRICTION_MODELS:
            raise ValueError(f"drake_friction: must be one of {', '.join(FRICTION_MODELS)}, got {self.drake_friction!r}")
        if self.drake_friction != "coulomb" and self.engine != "drake":
            raise ValueError(f"drake_friction: {self.drake_friction!r} is Drake's; the {self.engine} engine has its own")
        if isinstance(self.record_every_steps, bool) or not isinstance(self.record_every_steps, int) \
                or self.record_every_steps < 0:
            raise ValueError(f"record_every_steps: must be a whole number of steps >= 0, got {self.record_every_steps!r}")


@dataclass(frozen=True, eq=False)
class Recording:
    """The full MuJoCo state a run recorded for looking at: ``qpos_frames`` (n_frames, nq) of
    ``plant.model``, one every ``frame_dt_s`` of simulated time, with the engine's own account of the run
    (``energy_j`` drawn from the battery, ``diverged``: why it diverged, or None)."""

    plant: Plant
    qpos_frames: np.ndarray
    frame_dt_s: float
    energy_j: float
    diverged: str | None


@dataclass(frozen=True)
class RunResult:
    """The one shape of every run's result.

    Attributes:
        failed: True when the run failed (tipped, diverged, did not stand up, never took off, ...).
        failure_reason: One line saying why, or None.
        metrics: Every measurement by name, SI units in the names (``failed`` and ``failure_reason``
            among them); the JSON that the command line prints.
        trace: The time series of the run (`pawjump.plant.trace.Trace`), or None without ``keep_trace``.
        recording: The qpos frames, when the run was asked to record them (`RunOptions.record_every_steps`).
    """

    failed: bool
    failure_reason: str | None
    metrics: dict[str, Any]
    trace: Trace | None = field(default=None, repr=False)
    recording: Recording | None = field(default=None, repr=False, compare=False)

    @property
    def qpos_frames(self) -> np.ndarray | None:
        """The recorded qpos frames (`Recording.qpos_frames`), or None when the run recorded none."""
        return None if self.recording is None else self.recording.qpos_frames

    def to_dataframe(self):
        """The trace as a pandas DataFrame, one row per time step and one column per logged signal.

        Raises:
            ValueError: The result was computed with ``keep_trace=False``.
        """
        if self.trace is None:
            raise ValueError("this result was computed without its trace (keep_trace=False)")
        return self.trace.to_dataframe()


Measure = Callable[[RunOutcome], RunResult]   # a run's outcome -> its measured result (with its trace)


def execute(setup: RunSetup, options: RunOptions = RunOptions()) -> RunOutcome:
    """Step ``setup`` on ``options.engine`` and return the engine's `RunOutcome` (log, energy, divergence,
    stop reason, qpos frames if asked). The one place an engine is chosen and called.

    Raises:
        EngineUnavailable: Drake was asked for a run with a Python stop callback (it has none).
    """
    if options.engine == "mujoco":
        return run_profile(setup.plant, setup.profile, setup.qpos0, qvel0=setup.qvel0, stop=setup.stop,
                           should_stop=setup.should_stop, check_every=setup.check_every_steps,
                           qpos_every=options.record_every_steps)
    if setup.should_stop is not None:
        raise EngineUnavailable(f"engine {options.engine}: no Python stop callback; run this on mujoco")
    return run_profile_drake(setup.plant, setup.profile, setup.qpos0, qvel0=setup.qvel0, stop=setup.stop,
                             qpos_every=options.record_every_steps, friction=options.drake_friction)


def recording_of(setup: RunSetup, outcome: RunOutcome, options: RunOptions) -> Recording | None:
    """The `Recording` of ``outcome`` when ``options`` asked for one, else None."""
    if not options.record_every_steps:
        return None
    return Recording(setup.plant, outcome.qpos_frames, options.record_every_steps * setup.timestep_s,
                     outcome.energy_j, outcome.diverged)


def finished(result: RunResult, recording: Recording | None, options: RunOptions) -> RunResult:
    """``result`` with its trace dropped unless ``options.keep_trace`` and with ``recording`` attached."""
    if options.keep_trace and recording is None:
        return result
    return replace(result, trace=result.trace if options.keep_trace else None, recording=recording)


def run(setup: RunSetup, measure: Measure, options: RunOptions = RunOptions()) -> RunResult:
    """Step ``setup`` (`execute`), measure its outcome with ``measure`` and return the `RunResult`, its
    trace kept or dropped and its recording attached as ``options`` say."""
    outcome = execute(setup, options)
    return finished(measure(outcome), recording_of(setup, outcome, options), options)
