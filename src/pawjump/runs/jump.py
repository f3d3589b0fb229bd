"""Simulation: the running jump as a pure function of (jump parameters, robot, scenario) to a JumpResult.

``simulate(params)`` runs the jump's setup (`jump_run_setup`: plant, profile, crouch, stop rule, brake start)
through the one runner (`pawjump.runs.runner.run`) and measures the trace with ``pawjump.metrics.jump``;
the optimizers, analyses and the CLI are built on it. One MjModel is built per (robot, timestep,
obstacle) and process; every run gets a fresh MjData.
"""

from __future__ import annotations

import math
import numbers
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from dataclasses import fields as dataclass_fields
from typing import Any, Mapping, Sequence

import mujoco
import numpy as np

from pawjump.metrics import flight as F
from pawjump.metrics import jump as M
from pawjump.behaviours.profiles import JumpTiming, running_jump
from pawjump.plant.control import Profile
from pawjump.runs.edge_timing import solve_rolling_s
from pawjump.plant.drake_engine import check_engine
from pawjump.plant.kernel import RunOutcome, plant_for, static_crouch
from pawjump.metrics.jump import crossing_and_obstacle_metrics, jump_metrics
from pawjump.plant.model import DEFAULT_TIMESTEP_S, Obstacle, Plant
from pawjump.parameters import ACCELERATION_TIME_S, JumpParams, ParameterError
from pawjump.robot.spec import MOTOR_MODELS, RobotSpec, load_robot
from pawjump.plant.stoprule import stop_constants
from pawjump.runs import runner
from pawjump.runs.runner import RunOptions, RunResult, RunSetup


@dataclass(frozen=True)
class Scenario:
    """What the robot jumps in: duration cap, time step, the battery's state, an optional obstacle, and the
    transitions around the jump (rolling before it, rolling away after it).

    A run ends when its outcome is known (``pawjump.plant.stoprule``): flipped or struck, landed and settled
    (every wheel down again, at least ``stop_after_landing_s`` after the landing, the body quiet for
    ``settle_s``), or certain not to take off; at the latest after ``duration_s`` (the hard cap, long
    enough for the whole manoeuvre).
    """

    duration_s: float = 2.5
    timestep_s: float = DEFAULT_TIMESTEP_S
    battery_voltage_v: float | None = None   # None: the robot spec's V_bf
    stop_after_landing_s: float = 0.05       # run at least this long after the landing, s
    obstacle: Obstacle | None = None
    timing: JumpTiming | None = None
    settle_s: float = 0.1                    # the body quiet this long after the landing: settled, s
    motor_model: str | None = None           # None: the robot spec's; "kernel" or "mujoco" (RobotSpec.motor_model)

    def __post_init__(self) -> None:
        for name in ("duration_s", "timestep_s", "battery_voltage_v", "stop_after_landing_s", "settle_s"):
            value = getattr(self, name)
            if value is None and name == "battery_voltage_v":
                continue
            if isinstance(value, bool) or not isinstance(value, numbers.Real):   # "0.7" or True is not a number here
                raise ParameterError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
        if not (0.1 <= self.duration_s <= 30.0):
            raise ParameterError(f"duration_s: must be in [0.1, 30] s, got {self.duration_s}")
        if not (1e-5 <= self.timestep_s <= 0.005):
            raise ParameterError(f"timestep_s: must be in [1e-5, 0.005] s, got {self.timestep_s}")
        if self.battery_voltage_v is not None and not (0 < self.battery_voltage_v <= 100):
            raise ParameterError(f"battery_voltage_v: must be in (0, 100] V, got {self.battery_voltage_v}")
        if not (0.0 <= self.stop_after_landing_s <= 30.0):
            raise ParameterError(f"stop_after_landing_s: must be in [0, 30] s, got {self.stop_after_landing_s}")
        if not (0.0 <= self.settle_s <= 30.0):
            raise ParameterError(f"settle_s: must be in [0, 30] s, got {self.settle_s}")
        if self.motor_model is not None and self.motor_model not in MOTOR_MODELS:
            raise ParameterError(f"motor_model: must be one of {', '.join(MOTOR_MODELS)}, got {self.motor_model!r}")


def jump_only(scenario: Scenario | None) -> Scenario:
    """``scenario`` (None: the default) ending once the jump's part of the run is over (every wheel down
    again after the landing, ``stop_after_landing_s`` later), without waiting for the body to settle:
    every metric but ``energy_drawn_j``, ``simulated_time_s`` and ``stop_reason`` is the whole run's
    (they are measured on the jump's part), at about 2/3 of the simulated time. The optimizers use it."""
    return replace(scenario or Scenario(), settle_s=0.0)


def robot_for_scenario(robot: RobotSpec | str | os.PathLike | None, scenario: Scenario) -> RobotSpec:
    """The robot ``load_robot`` gives for ``robot``, with the scenario's battery voltage and motor model
    when it sets them."""
    spec = load_robot(robot)
    if scenario.battery_voltage_v is not None:
        spec = spec.replace(battery_voltage_v=scenario.battery_voltage_v)
    if scenario.motor_model is not None:
        spec = spec.replace(motor_model=scenario.motor_model)
    return spec


@dataclass(frozen=True, kw_only=True)
class JumpResult(RunResult):
    """The outcome of one running jump, as `simulate` returns it: the runner's `RunResult` (``failed``,
    ``failure_reason``, ``metrics``, ``trace``, ``recording``) with the jump's parameters and height.

    Attributes:
        params: The eight jump parameters simulated.
        jump_height_m: The obstacle height the jump clears, in m (thesis section 5.2): the height of the
            crossing point of the front and rear wheel paths; 0.0 when the jump failed. The paths are
            the tyres' lowest points (the tyre convention); ``metrics["jump_height_hub_m"]`` is the same
            crossing on the wheel centres' paths (the hub convention, docs/calibration.md).
        failed: True when the jump failed (tipped over or back, diverged, never took off, ...).
        failure_reason: One line saying why, or None.
        metrics: Every measurement by name (``takeoff_time_s``, ``takeoff_velocity_m_s``,
            ``landing_time_s``, ``max_rear_wheel_speed_rad_s``, ``min_battery_voltage_v``, ...), SI units in
            the names; the JSON that ``pawjump simulate --json`` prints.
        trace: The time series of the run (`pawjump.plant.trace.Trace`), or None with ``keep_trace=False``.
        recording: The qpos frames of a replay (`pawjump.runs.runner.Recording`), None unless asked.
    """

    params: JumpParams | None
    jump_height_m: float


def takeoff_deadline_s(params: JumpParams, scenario: Scenario) -> float:
    """The latest start of this jump's takeoff: ``metrics.TAKEOFF_WINDOW_S`` after the rear legs stop."""
    rolling = scenario.timing.rolling_s if scenario.timing is not None else 0.0
    return params.t_r2 + rolling + F.TAKEOFF_WINDOW_S


def jump_stop_rule(params: JumpParams, scenario: Scenario) -> np.ndarray:
    """The stop machine's constants (``pawjump.plant.stoprule``) for this jump in this scenario: the metrics'
    thresholds and takeoff window."""
    return stop_constants(enabled=True, after_s=ACCELERATION_TIME_S, contact_force_n=F.CONTACT_FORCE_N,
                          min_flight_s=F.MIN_FLIGHT_S, no_lift_deadline_s=takeoff_deadline_s(params, scenario),
                          linger_s=scenario.stop_after_landing_s, settle_s=scenario.settle_s)


def _coerce_scenario(scenario: Scenario | Mapping[str, Any] | None) -> Scenario:
    """``scenario`` as a Scenario: None gives the default, a mapping of Scenario's fields builds one; any
    other shape is a ParameterError naming it (not an AttributeError deep in the run)."""
    if scenario is None:
        return Scenario()
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        names = [f.name for f in dataclass_fields(Scenario)]
        unknown = sorted(str(k) for k in scenario if k not in names)
        if unknown:
            raise ParameterError(f"scenario: unknown field {unknown[0]!r}; allowed: {', '.join(names)}")
        return Scenario(**scenario)
    raise ParameterError(f"scenario: expected a pawjump.Scenario or a mapping of its fields, got {type(scenario).__name__}")


def _coerce_params(params: JumpParams | Mapping[str, float]) -> JumpParams:
    if isinstance(params, JumpParams):
        return params
    if isinstance(params, Mapping):
        return JumpParams.from_mapping(params)
    raise ParameterError(f"params: expected JumpParams or a mapping of the eight parameters, got {type(params).__name__}")


def time_grid(duration_s: float, dt_s: float) -> np.ndarray:
    return np.arange(int(round(duration_s / dt_s))) * dt_s


def jump_run_setup(params: JumpParams, robot: RobotSpec, scenario: Scenario) -> RunSetup:
    """The `RunSetup` of a running jump: the plant, the desired profile, the initial crouch, the stop rule
    (`jump_stop_rule`) and the brake start, the profile's and the brake start from one call into
    `pawjump.behaviours.profiles.running_jump`."""
    plant = plant_for(robot, scenario.timestep_s, scenario.obstacle)
    rolling = scenario.timing.rolling_s if scenario.timing is not None else 0.0
    t = time_grid(scenario.duration_s + rolling, scenario.timestep_s)
    jump = running_jump(params, t, scenario.timestep_s, scenario.timing)
    return RunSetup(plant, jump.profile, static_crouch(plant, jump.initial_hip_angles_rad),
                    stop=jump_stop_rule(params, scenario), brake_start_s=jump.brake_start_s)


def jump_setup(params: JumpParams, robot: RobotSpec, scenario: Scenario) -> tuple[Plant, Profile, np.ndarray]:
    """The plant, desired profile and initial crouch of a running jump (`jump_run_setup`'s first three)."""
    setup = jump_run_setup(params, robot, scenario)
    return setup.plant, setup.profile, setup.qpos0


def measure_jump(outcome: RunOutcome, setup: RunSetup, params: JumpParams, robot: RobotSpec,
                 scenario: Scenario) -> JumpResult:
    """The `JumpResult` of a running jump stepped to ``outcome``: the thesis metrics
    (`pawjump.metrics.jump.jump_metrics`, the chatter window from ``setup.brake_start_s``), the wheel-path
    crossing and any obstacle, the stop reason; a non-finite height or metric fails the jump."""
    trace = outcome.trace
    height, reason, metrics = jump_metrics(trace, robot, outcome.energy_j, outcome.diverged, setup.brake_start_s,
                                           takeoff_deadline_s(params, scenario))
    if not math.isfinite(height):
        height, reason = 0.0, reason or "non-finite jump height"
    metrics.update(crossing_and_obstacle_metrics(trace, robot, scenario.obstacle, reason is not None,
                                                 metrics["jump_end_time_s"]))
    metrics["stop_reason"] = outcome.stop_reason
    return JumpResult(params=params, jump_height_m=height, failed=reason is not None, failure_reason=reason,
                      metrics=metrics, trace=trace)


def _with_run_facts(result: JumpResult, engine: str, scenario: Scenario) -> JumpResult:
    """``result`` with the engine (when not MuJoCo) and the rolling time in its metrics, every metric
    finite (a non-finite one fails the jump with a height of 0)."""
    metrics, height, reason = dict(result.metrics), result.jump_height_m, result.failure_reason
    if engine != "mujoco":
        metrics["engine"] = engine
    if scenario.timing is not None:
        metrics["rolling_s"] = scenario.timing.rolling_s
    metrics, not_finite = M.finite_metrics(metrics)
    if not_finite and reason is None:
        height, reason = 0.0, f"non-finite metric(s): {', '.join(not_finite)}"
        metrics.update(jump_height_m=0.0, jump_height_hub_m=0.0, failed=True, failure_reason=reason)
    return replace(result, jump_height_m=height, failed=reason is not None, failure_reason=reason, metrics=metrics)


def run_jump(params: JumpParams, robot: RobotSpec, scenario: Scenario, options: RunOptions = RunOptions()) -> JumpResult:
    """The running jump of ``params`` on ``robot`` (a spec, the scenario's battery and motor model applied)
    in ``scenario``, through the runner with ``options`` (engine, recording, keep_trace), measured."""
    setup = jump_run_setup(params, robot, scenario)
    try:
        result = runner.run(setup, lambda outcome: measure_jump(outcome, setup, params, robot, scenario), options)
    except mujoco.FatalError as exc:   # pragma: no cover - MuJoCo aborts only on corrupt models
        return JumpResult(params=params, jump_height_m=0.0, failed=True, failure_reason=f"simulation diverged: {exc}",
                          metrics={"failed": True, "failure_reason": str(exc)})
    return _with_run_facts(result, options.engine, scenario)


def simulate(params: JumpParams | Mapping[str, float], *, robot: RobotSpec | str | None = None,
             scenario: Scenario | None = None, keep_trace: bool = True, engine: str = "mujoco") -> JumpResult:
    """Simulate PAW's five-phase running jump (thesis section 5.1) and measure it.

    The robot accelerates from a crouch to wheel speed omega1 during the first 0.5 s (tau), then the front
    legs thrust, the rear wheels speed up to omega2 (pitching the body up), slow to omega3 (compressing
    the rear springs) and the rear legs rotate, throwing the robot into the air.

    Args:
        params: The eight jump parameters, as a `pawjump.parameters.JumpParams` or a mapping of
            name to value (SI units, radians). Their meaning, unit and Table 5.4 search bounds (the
            bounds are what the optimizers search; any value that forms a valid profile is simulated):

            | name | unit | Table 5.4 bounds | meaning |
            |---|---|---|---|
            | `delta_r1` | rad | 0.54 to 0.68 | initial rear leg angle relative to the body |
            | `omega1` | rad/s | 30 to 70 | wheel speed at the end of the acceleration phase |
            | `t_f` | s | 0.52 to 0.64 | end time of the front leg thrust segment |
            | `omega2` | rad/s | 40 to 80 | increased rear wheel speed, pitches the body up |
            | `t_r1` | s | 0.53 to 0.66 | start time of the rear leg rotation segment |
            | `omega3` | rad/s | -20 to 50 | slow rear wheel speed, compresses the rear springs |
            | `t_w` | s | 0.58 to 0.73 | time the rear wheel speed switches from omega2 to omega3 |
            | `t_r2` | s | 0.67 to 0.79 | end time of the rear leg rotation segment |

            Times are measured from the start of the run. ``pawjump.PRESETS`` holds the thesis's manual
            (Table 5.3) and optimized (Table 5.5) sets.
        robot: The robot: a `pawjump.robot.spec.RobotSpec`, the path of a robot TOML file, or None for
            the bundled PAW.
        scenario: Duration, time step, battery voltage, an optional obstacle and the rolling before and
            after the jump (`Scenario`); None gives the defaults.
        keep_trace: Keep the full time series in the result (set False in large batches to save memory).
        engine: "mujoco" (the numba kernel around MuJoCo) or "drake" (`pawjump.plant.drake_engine`: the same
            controller, drivetrain, profile, metrics and stop rules on Drake's MultibodyPlant, open ground
            only; needs the ``drake`` extra).

    Returns:
        The `JumpResult`. A failed or diverging jump is not an exception: it returns
        ``failed=True`` with a reason and a height of 0.

    Raises:
        ParameterError: A parameter is unknown, missing, non-finite or cannot form a profile.
        RobotSpecError: The robot description is invalid.
    """
    p = _coerce_params(params)
    scenario = _coerce_scenario(scenario)
    options = RunOptions(engine=check_engine(engine, obstacle=scenario.obstacle), keep_trace=keep_trace)
    return run_jump(p, robot_for_scenario(robot, scenario), scenario, options)


def plan_for_obstacle(params: JumpParams | Mapping[str, float], obstacle: Obstacle, *,
                      robot: RobotSpec | str | None = None, scenario: Scenario | None = None,
                      resume_rolling_s: float | None = 0.3) -> JumpTiming:
    """Time the jump from the distance to an obstacle: roll steadily at omega1 for as long as it takes
    to bring the wheel paths' crossing point onto the obstacle's near edge, the crossing point measured
    on open ground with that rolling (`pawjump.runs.edge_timing.solve_rolling_s`: the run-up's speed is not
    steady at tau, and the jump's reach depends on it).

    Raises ValueError (naming the distance) when the obstacle is closer than this jump can reach.
    """
    p = _coerce_params(params)
    base = scenario or Scenario()
    spec = robot_for_scenario(robot, base)

    def crossing_x_at(rolling_s: float) -> float | None:
        timing = JumpTiming(rolling_s=rolling_s, resume_rolling_s=resume_rolling_s)
        open_ground = Scenario(duration_s=base.duration_s, timestep_s=base.timestep_s,
                               battery_voltage_v=base.battery_voltage_v, timing=timing)
        free = simulate(p, robot=spec, scenario=open_ground, keep_trace=False)
        return free.metrics["crossing_x_m"] if free.metrics["takeoff_time_s"] is not None else None

    rolling = solve_rolling_s(crossing_x_at, obstacle.distance_m, speed_guess_m_s=spec.rolling_ground_speed_m_s(p.omega1))
    return JumpTiming(rolling_s=rolling, resume_rolling_s=resume_rolling_s)


def _simulate_one(args) -> JumpResult:
    params, robot, scenario, keep_trace = args
    return simulate(params, robot=robot, scenario=scenario, keep_trace=keep_trace)


def simulate_many(param_sets: Sequence[JumpParams | Mapping[str, float]], *, robot: RobotSpec | str | None = None,
                  scenario: Scenario | None = None, workers: int | None = None, keep_trace: bool = False,
                  executor=None) -> list[JumpResult]:
    """Simulate many parameter sets (same order as given) on ``workers`` threads (default: all cores).

    The time loop runs in numba with the GIL released, so threads use every core without process
    start-up. Any ``concurrent.futures`` executor may be passed instead (e.g. a process pool).
    """
    sets = [_coerce_params(p) for p in param_sets]   # validate everything before any work
    scenario = None if scenario is None else _coerce_scenario(scenario)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError(f"workers: must be a positive integer (None: every core), got {workers!r}")
    spec = load_robot(robot)
    jobs = [(p, spec, scenario, keep_trace) for p in sets]
    if executor is not None:
        return list(executor.map(_simulate_one, jobs, chunksize=max(1, len(jobs) // 8)))
    workers = os.cpu_count() or 1 if workers is None else workers
    if workers <= 1 or len(jobs) <= 1:
        return [_simulate_one(j) for j in jobs]
    plant_for(robot_for_scenario(spec, scenario or Scenario()),
              (scenario or Scenario()).timestep_s)   # build the shared model once, before the threads
    with ThreadPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
        return list(pool.map(_simulate_one, jobs))
