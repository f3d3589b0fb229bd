"""Any registered behaviour (`pawjump.behaviours.registry`) in any scene (`pawjump.plant.scene`), measured with the outcome
metrics: ``run_behaviour`` is the scene-aware sibling of `pawjump.runs.jump.simulate`.

The robot starts on the ground under x = 0 (a drop's platform lifts it), at rest or rolling at the start
speed: the body and every part on it moving forward at V, the wheels turning at V / r (rolling without
slip), and the behaviour's wheel profile starting at that speed. The run lasts the behaviour's default
duration (long enough to land and roll on) unless one is given, and ends early only if the body flips.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from pawjump.metrics import flight as F
from pawjump.metrics import jump as M
from pawjump.metrics import outcome as O
from pawjump.behaviours.presets import BehaviourPreset, preset_entry, preset_scene
from pawjump.behaviours.profiles import JumpTiming, brake_start_s, concat_profiles, slow_down_profile, with_approach
from pawjump.runs.edge_timing import MAX_ROLLING_S, solve_rolling_s
from pawjump.plant.control import Profile
from pawjump.plant.flight_law import REARM, tracking_stop_constants
from pawjump.plant.kernel import RunOutcome, plant_for, static_crouch
from pawjump.plant.model import Plant
from pawjump.parameters import PRESETS, JumpParams, ParameterError
from pawjump.robot.spec import RobotSpec
from pawjump.behaviours.registry import (BEHAVIOURS, Behaviour, SecondJumpStart, Setting, behaviour, check_start_speed, second_jump_times_s,
                              split_values)
from pawjump.plant.scene import Scene, box_scene, drop_scene, stairs_scene
from pawjump.runs.jump import JumpResult, Scenario, robot_for_scenario, time_grid
from pawjump.runs import runner
from pawjump.runs.runner import RunOptions, RunSetup
from pawjump.plant.trace import C_PITCH, C_UP


SCENES = {"open": Scene, "box": box_scene, "stairs": stairs_scene, "drop": drop_scene}   # scene kind -> constructor


def flip_stop(log: np.ndarray, k: int) -> bool:
    """should_stop rule: end the run once the body is upside down or pitched past 90 degrees."""
    return bool(log[k, C_UP] < 0.0 or abs(log[k, C_PITCH]) > math.pi / 2)


def rolling_qvel(plant, start_speed_m_s: float) -> np.ndarray | None:
    """qvel of the robot rolling forward at ``start_speed_m_s`` (m/s) without slip: the free joint's linear
    x velocity V (every body rides on it) and each wheel joint at V / r (positive: rolling forward);
    None at standstill."""
    if start_speed_m_s == 0.0:
        return None
    qvel = np.zeros(plant.model.nv)
    qvel[0] = start_speed_m_s
    qvel[plant.index.wheel_dof] = plant.robot.rolling_wheel_speed_rad_s(start_speed_m_s)
    return qvel


def _setting(name, values, jump, spec, scene, scenario, start_speed_m_s, timing, duration_s, second=None):
    b = behaviour(name)
    jump_values, own = split_values(b, values)
    params = (jump or PRESETS["optimized"]).replace(**jump_values) if b.uses_jump else None
    own = b.registry.validate(own, b.name)
    v0 = check_start_speed(b, start_speed_m_s)
    probe = Setting(own, params, np.zeros(1), scenario.timestep_s, spec, scene, v0, timing, second)
    duration = b.default_duration_s(probe) if duration_s is None else float(duration_s)
    if not (0.1 <= duration <= 30.0):
        raise ParameterError(f"duration_s: must be in [0.1, 30] s, got {duration:g}")
    rolling = timing.rolling_s if timing is not None else 0.0
    t = time_grid(duration + rolling, scenario.timestep_s)
    return b, Setting(own, params, t, scenario.timestep_s, spec, scene, v0, timing, second)


def run_behaviour(name: str = "jump", values: Mapping[str, float] | None = None, *, jump: JumpParams | None = None,
                  robot: RobotSpec | str | None = None, scene: Scene | None = None,
                  scenario: Scenario | None = None, start_speed_m_s: float = 0.0,
                  allow_body_contact: str = "none", timing: JumpTiming | None = None,
                  duration_s: float | None = None, keep_trace: bool = True) -> JumpResult:
    """Simulate behaviour ``name`` in ``scene`` and measure it (jump metrics + outcome metrics).

    Args:
        name: A key of `pawjump.behaviours.registry.BEHAVIOURS`.
        values: NAME=VALUE overrides: the behaviour's own parameters and, for behaviours built on the
            five-phase jump, any of the eight jump parameters.
        jump: The eight jump parameters the overrides apply to (default: the "optimized" preset).
        robot: As `pawjump.runs.jump.simulate`.
        scenario: The time step and battery voltage (its duration is replaced by ``duration_s``).
        scene: The ground (default: open floor).
        start_speed_m_s: Rolling start speed, m/s (behaviours with ``rolling_start``).
        allow_body_contact: "none" (any body contact before the landing fails the run) or "rear" (the
            rear half of the chassis may touch: thesis Figure 6.9).
        timing: Steady rolling at omega1 inserted before the jump (`JumpTiming`; see `plan_rolling_s`).
        duration_s: Simulated time after any inserted rolling, s; None: the behaviour's default.

    Raises:
        ParameterError: unknown behaviour or parameter, a value outside its bounds, a bad start speed.
    """
    scenario = scenario or Scenario()
    run = behaviour_run(name, values, jump=jump, robot=robot, scene=scene, scenario=scenario,
                        start_speed_m_s=start_speed_m_s, allow_body_contact=allow_body_contact, timing=timing,
                        duration_s=duration_s)
    return simulate_run(run, keep_trace=keep_trace)


def simulate_run(run: "BehaviourRun", *, keep_trace: bool = True, options: RunOptions | None = None) -> JumpResult:
    """Simulate a `BehaviourRun` (ended early only if the body flips) through the runner and measure it;
    ``options`` (`pawjump.runs.runner.RunOptions`: recording, keep_trace) replace ``keep_trace`` when given."""
    options = options or RunOptions(keep_trace=keep_trace)
    return runner.run(run.setup, lambda outcome: measure_behaviour(run, outcome), options)


def run_stop(run: "BehaviourRun") -> np.ndarray | None:
    """The stop machine's constants for a run: following the takeoff and landing (never stopping) where
    its profile has the flight law on (`pawjump.plant.flight_law`), else None (off)."""
    return tracking_stop_constants() if run.profile.uses_flight_law else None


@dataclass(frozen=True, eq=False)
class BehaviourRun:
    """Everything one run of a behaviour in a scene is simulated and measured from: the behaviour, its
    setting, the robot, scene and scenario, the body-contact rule, the plant, the desired profile and the
    start (qpos0, qvel0: None at rest)."""

    behaviour: Behaviour
    setting: Setting
    robot: RobotSpec
    scene: Scene
    scenario: Scenario
    allow_body_contact: str
    plant: Plant
    profile: Profile
    qpos0: np.ndarray
    qvel0: np.ndarray | None
    approach_s: float = 0.0   # steady rolling at the start speed before the behaviour (`with_approach`), s
    brake_start_s: float | None = None   # the jump's brake start (t_w + rolling + approach), s; None: no jump

    @property
    def setup(self) -> RunSetup:
        """What the runner steps: the plant, profile and start, the flip stop (`flip_stop`), the stop
        machine's constants (`run_stop`) and the brake start."""
        return RunSetup(self.plant, self.profile, self.qpos0, self.qvel0, stop=run_stop(self), should_stop=flip_stop,
                        brake_start_s=self.brake_start_s)


def behaviour_run(name: str = "jump", values: Mapping[str, float] | None = None, *, jump: JumpParams | None = None,
                  robot: RobotSpec | str | None = None, scene: Scene | None = None,
                  scenario: Scenario | None = None, start_speed_m_s: float = 0.0,
                  allow_body_contact: str = "none", timing: JumpTiming | None = None,
                  duration_s: float | None = None, second: SecondJumpStart | None = None,
                  approach_s: float = 0.0) -> BehaviourRun:
    """The `BehaviourRun` of `run_behaviour`'s arguments, checked (ParameterError as there), not yet run;
    ``second``: where a second jump starts (the stairs jump; `second_jump_run` finds it); ``approach_s``:
    steady rolling at the start speed before the behaviour begins (`check_approach`)."""
    scenario = scenario or Scenario()
    scene = scene or Scene()
    spec = robot_for_scenario(robot, scenario)
    b, setting = _setting(name, values or {}, jump, spec, scene, scenario, start_speed_m_s, timing, duration_s, second)
    if allow_body_contact not in O.BODY_CONTACT_RULES:
        raise ParameterError(f"allow_body_contact: must be one of {', '.join(O.BODY_CONTACT_RULES)}, "
                             f"got {allow_body_contact!r}")
    plant = plant_for(spec, scenario.timestep_s, scene if scene.boxes else None)
    qpos0 = np.array(static_crouch(plant, tuple(float(a) for a in b.initial_hips(setting))))
    qpos0[2] += scene.start_height_m
    check_approach(b, setting.start_speed_m_s, approach_s, second)
    steps = int(round(approach_s / scenario.timestep_s))
    profile = with_approach(b.profile(setting), steps, spec.rolling_wheel_speed_rad_s(setting.start_speed_m_s),
                            scenario.timestep_s)
    approach = round(steps * scenario.timestep_s, 9)
    rolling = setting.timing.rolling_s if setting.timing is not None else 0.0
    brake = brake_start_s(setting.jump, rolling, approach) if setting.jump is not None else None
    return BehaviourRun(b, setting, spec, scene, scenario, allow_body_contact, plant, profile, qpos0,
                        rolling_qvel(plant, setting.start_speed_m_s), approach, brake)


def check_approach(b, start_speed_m_s: float, approach_s: float, second=None) -> None:
    """An approach (steady rolling before the behaviour) needs a behaviour that starts rolling, a start
    speed and no second jump; ParameterError naming what is missing."""
    if not (0.0 <= approach_s <= MAX_ROLLING_S):
        raise ParameterError(f"approach_s: must be in [0, {MAX_ROLLING_S:g}] s, got {approach_s:g}")
    if approach_s == 0.0:
        return
    check_rolls_to_approach(b, start_speed_m_s)
    if second is not None:
        raise ParameterError("approach: not with a second jump")


def check_rolls_to_approach(b, start_speed_m_s: float) -> None:
    """ParameterError unless behaviour ``b`` starts rolling and ``start_speed_m_s`` is above 0 (what an
    approach rolls at)."""
    if not b.rolling_start or start_speed_m_s <= 0.0:
        starts = ", ".join(n for n, x in BEHAVIOURS.items() if x.rolling_start)
        raise ParameterError(f"approach: needs a start speed above 0 and a behaviour that starts rolling ({starts}); "
                             f"got {b.name!r} at {start_speed_m_s:g} m/s")


def measure_behaviour(run: BehaviourRun, outcome: RunOutcome) -> JumpResult:
    """The JumpResult of a `BehaviourRun` simulated to ``outcome``: jump metrics (the chatter window from
    the run's brake start) + outcome metrics, with the trace (the runner drops it without ``keep_trace``)."""
    b, setting, spec, scene = run.behaviour, run.setting, run.robot, run.scene
    trace = outcome.trace
    allowed = O.body_contact_allowed(trace, spec, run.allow_body_contact, scene)
    rolling = setting.timing.rolling_s if setting.timing is not None else 0.0
    height, reason, metrics = M.jump_metrics(trace, spec, outcome.energy_j, outcome.diverged, run.brake_start_s,
                                             allowed_body_contact=allowed)
    if not math.isfinite(height):
        height, reason = 0.0, reason or "non-finite jump height"
    metrics.update(M.crossing_and_obstacle_metrics(trace, spec, None, reason is not None))
    t = trace.time_s
    airborne = (int(np.searchsorted(t, metrics["takeoff_time_s"])) if metrics["takeoff_time_s"] is not None
                else F.first_flight_index(t, trace["wheel_normal_force_n"], after_s=0.05))
    metrics.update(O.outcome_metrics(trace, spec, scene, reason is not None, airborne))
    metrics.update(behaviour=b.name, behaviour_params=dict(setting.values), start_speed_m_s=setting.start_speed_m_s,
                   allow_body_contact=run.allow_body_contact, rolling_s=rolling, approach_s=run.approach_s,
                   body_contact_s=float((trace["body_normal_force_n"] > F.CONTACT_FORCE_N).sum()
                                        * run.scenario.timestep_s))
    metrics, not_finite = M.finite_metrics(metrics)
    if not_finite and reason is None:
        height, reason = 0.0, f"non-finite metric(s): {', '.join(not_finite)}"
    metrics.update(jump_height_m=height, failed=reason is not None, failure_reason=reason)
    if height == 0.0:   # a height zeroed here (non-finite) is zero in the hub convention too
        metrics["jump_height_hub_m"] = 0.0
    return JumpResult(params=setting.jump, jump_height_m=height, failed=reason is not None, failure_reason=reason,
                      metrics=metrics, trace=trace)


def plan_rolling_s(name: str, values: Mapping[str, float] | None, edge_x_m: float, *, jump: JumpParams | None = None,
                   robot: RobotSpec | str | None = None, scenario: Scenario | None = None,
                   start_speed_m_s: float = 0.0, allow_body_contact: str = "none",
                   resume_rolling_s: float | None = None) -> float:
    """Steady rolling (s) at omega1 to insert before the jump so that the wheel paths' crossing point meets
    an edge ``edge_x_m`` ahead: the jump timed from the distance alone. The crossing point is measured on
    open ground with each candidate rolling time (`pawjump.runs.edge_timing.solve_rolling_s`).

    Raises ValueError (naming the distance) when the edge is closer than the jump can reach.
    """
    b = behaviour(name)
    params = jump or PRESETS["optimized"]
    if b.uses_jump:
        params = params.replace(**split_values(b, values or {})[0])

    def crossing_x_at(rolling_s: float) -> float | None:
        timing = JumpTiming(rolling_s=rolling_s, resume_rolling_s=resume_rolling_s)
        free = run_behaviour(name, values, jump=jump, robot=robot, scenario=scenario, start_speed_m_s=start_speed_m_s,
                             allow_body_contact=allow_body_contact, timing=timing, keep_trace=False)
        return free.metrics["crossing_x_m"] if free.metrics["takeoff_time_s"] is not None else None

    spec = robot_for_scenario(robot, scenario or Scenario())
    return solve_rolling_s(crossing_x_at, edge_x_m, speed_guess_m_s=spec.rolling_ground_speed_m_s(params.omega1))


def plan_approach_s(name: str, values: Mapping[str, float] | None, edge_x_m: float, *, start_speed_m_s: float,
                    jump: JumpParams | None = None, robot: RobotSpec | str | None = None,
                    scenario: Scenario | None = None, allow_body_contact: str = "none") -> float:
    """Steady rolling (s) at the start speed before a rolling-start behaviour so that its crossing point
    meets an edge ``edge_x_m`` ahead (measured on open ground, `pawjump.runs.edge_timing.solve_rolling_s`): the
    jump then starts from the same state at every distance, and only the approach changes with it."""
    check_rolls_to_approach(behaviour(name), start_speed_m_s)

    def crossing_x_at(approach_s: float) -> float | None:
        run = behaviour_run(name, values, jump=jump, robot=robot, scenario=scenario, start_speed_m_s=start_speed_m_s,
                            allow_body_contact=allow_body_contact, approach_s=approach_s)
        free = simulate_run(run, keep_trace=False)
        return free.metrics["crossing_x_m"] if free.metrics["takeoff_time_s"] is not None else None

    return solve_rolling_s(crossing_x_at, edge_x_m, speed_guess_m_s=start_speed_m_s)


def rearmed(profile: Profile) -> Profile:
    """``profile`` with its flight law (if any) armed on the rear wheels' own airborne time
    (`flight_law.REARM`): a later jump of a run, whose takeoff the stop machine (following a run's first
    takeoff only) does not see."""
    if profile.law_on is None:
        return profile
    return replace(profile, law_on=np.where(profile.law_on > 0.5, REARM, 0.0))


TIMINGS = ("run-up", "approach")   # how a jump is timed to a step: rolling at omega1 after tau, or at the start speed before


# Stairs by the approach: between two jumps the robot slows back to the approach speed and settles, so
# each step is climbed by the same jump from the same steady state (docs/capability.md, round 5)
STAIRS_JUMP_S = 1.8    # each jump but the last runs this long after its approach (it has landed by then), s
STAIRS_SLOW_S = 1.0    # from the landing routine's roll-on speed back to the approach speed, s
STAIRS_SETTLE_S = 0.5  # steady rolling at the approach speed before the next approach, s


def approach_stairs_run(name: str, values: Mapping[str, float] | None, scene: Scene, *, start_speed_m_s: float,
                        jump: JumpParams | None = None, robot: RobotSpec | str | None = None,
                        scenario: Scenario | None = None, allow_body_contact: str = "none",
                        duration_s: float | None = None) -> BehaviourRun:
    """The rolling-start behaviour ``name`` once per step of ``scene`` (stairs), each jump timed by its
    approach: the first as `plan_approach_s`; after each landing the robot slows to the start speed in the
    rolling pose (`behaviours.slow_down_profile`: STAIRS_SLOW_S, then STAIRS_SETTLE_S of steady rolling), and
    the next approach is as long as puts the same jump's crossing point (its reach from a steady start,
    measured on open ground) on the next face; a flight law in the later jumps arms on their own takeoff
    (`rearmed`). The part before each new approach is simulated to find
    where the robot is (the simulation is deterministic, so the final run repeats it step for step);
    ``duration_s``: the last jump's time after its approach. ParameterError when a tread is too short."""
    common = dict(jump=jump, robot=robot, scenario=scenario, start_speed_m_s=start_speed_m_s,
                  allow_body_contact=allow_body_contact)
    faces = [b.x_min_m for b in scene.boxes_ahead]
    first = behaviour_run(name, values, scene=scene, duration_s=STAIRS_JUMP_S,
                          approach_s=plan_approach_s(name, values, faces[0], **common), **common)
    dt, wheel = first.scenario.timestep_s, first.robot.rolling_wheel_speed_rad_s(start_speed_m_s)
    free = simulate_run(behaviour_run(name, values, **common), keep_trace=True)
    if free.metrics["crossing_x_m"] is None:
        raise ParameterError(f"stairs: behaviour {name!r} makes no crossing point on open ground; it cannot be timed")
    reach_m = free.metrics["crossing_x_m"] - free.trace["cg_x_m"][0]
    pose = np.asarray(first.behaviour.initial_hips(first.setting), dtype=float)
    last = rearmed(behaviour_run(name, values, duration_s=duration_s, **common).profile)
    middle = rearmed(behaviour_run(name, values, duration_s=STAIRS_JUMP_S, **common).profile)
    profile = first.profile
    for i, face in enumerate(faces[1:], start=1):
        profile = concat_profiles(profile, slow_down_profile(profile, pose, wheel, STAIRS_SLOW_S, STAIRS_SETTLE_S, dt), dt)
        probe = runner.execute(replace(first, profile=profile).setup)
        x_now = float(probe.trace["cg_x_m"][-1])
        approach_s = (face - x_now - reach_m) / start_speed_m_s
        if approach_s < 0.0:
            raise ParameterError(f"stairs: step {i + 1}'s face at {face:g} m is too near: after landing on step {i} "
                                 f"and slowing to {start_speed_m_s:g} m/s the robot is at {x_now:.2f} m and its jump "
                                 f"reaches {reach_m:.2f} m (a longer tread is needed)")
        if probe.diverged or probe.stop_reason == "callback":
            raise ParameterError(f"stairs: the robot does not reach step {i + 1}'s approach upright "
                                 f"({probe.stop_reason})")
        jump_rows = last if i == len(faces) - 1 else middle
        profile = concat_profiles(profile, with_approach(jump_rows, int(round(approach_s / dt)), wheel, dt), dt)
    return replace(first, profile=profile)


def timed_run(name: str, values: Mapping[str, float] | None, scene: Scene, *, jump: JumpParams | None = None,
              robot: RobotSpec | str | None = None, scenario: Scenario | None = None, start_speed_m_s: float = 0.0,
              allow_body_contact: str = "none", duration_s: float | None = None,
              time_to_obstacle: bool = True, timing_mode: str = "run-up") -> BehaviourRun:
    """`behaviour_run` in ``scene``, a jump towards a step or stairs timed from the distance to the first
    face (``time_to_obstacle=False``: not timed): ``timing_mode`` "run-up" rolls at omega1 between the
    acceleration phase and the jump (`plan_rolling_s`), "approach" rolls at the start speed before the
    behaviour begins (`plan_approach_s`: a rolling-start behaviour, the same jump from every distance);
    the thesis jump rolls on 0.3 s after t_r2 (the other jumps have their landing routine)."""
    if timing_mode not in TIMINGS:
        raise ParameterError(f"timing: must be one of {', '.join(TIMINGS)}, got {timing_mode!r}")
    common = dict(jump=jump, robot=robot, scenario=scenario, start_speed_m_s=start_speed_m_s,
                  allow_body_contact=allow_body_contact)
    timing = None
    if timing_mode == "approach" and scene.kind == "stairs" and len(scene.boxes_ahead) > 1 and time_to_obstacle:
        return approach_stairs_run(name, values, scene, duration_s=duration_s, **common)
    if timing_mode == "approach" and scene.kind in ("box", "stairs"):
        approach = plan_approach_s(name, values, scene.first_edge_m, **common) if time_to_obstacle else 0.0
        return behaviour_run(name, values, scene=scene, duration_s=duration_s, approach_s=approach, **common)
    if behaviour(name).uses_jump and scene.kind in ("box", "stairs"):
        resume = 0.3 if name == "jump" else None
        rolling = (plan_rolling_s(name, values, scene.first_edge_m, resume_rolling_s=resume, **common)
                   if time_to_obstacle else 0.0)
        timing = JumpTiming(rolling_s=rolling, resume_rolling_s=resume)
    run = behaviour_run(name, values, scene=scene, timing=timing, duration_s=duration_s, **common)
    return second_jump_run(run, duration_s) if name == "stairs-jump" else run


def second_jump_run(run: BehaviourRun, duration_s: float | None = None) -> BehaviourRun:
    """The stairs jump with its second jump placed: ``run`` (without one) is simulated to find its first
    landing (the rear wheels' touchdown after the takeoff) and the law's commands when the crouch for the
    second jump begins; the returned run is the same behaviour with the second jump from there (identical
    to ``run`` up to the crouch: the simulation is deterministic). Without a landing (a failed first jump)
    ``run`` itself is returned."""
    first = simulate_run(run)
    landing = first.metrics.get("landing_time_s")
    if landing is None or first.failed:
        return run
    t_crouch, _ = second_jump_times_s(run.setting, landing)
    tr = first.trace
    k = min(int(np.searchsorted(tr.time_s, t_crouch)), len(tr.time_s) - 1)
    second = SecondJumpStart(landing, tr["hip_desired_rad"][k].copy(), tr["wheel_desired_rad_s"][k].copy())
    s = run.setting
    return behaviour_run(run.behaviour.name, dict(s.values), jump=s.jump, robot=run.robot, scene=run.scene,
                         scenario=run.scenario, start_speed_m_s=s.start_speed_m_s,
                         allow_body_contact=run.allow_body_contact, timing=s.timing, duration_s=duration_s,
                         second=second)


def preset_run(preset: BehaviourPreset | str, *, values: Mapping[str, float] | None = None,
               robot: RobotSpec | str | None = None, scenario: Scenario | None = None,
               duration_s: float | None = None, start_speed_m_s: float | None = None,
               scene_overrides: Mapping[str, float] | None = None, timing_mode: str | None = None) -> BehaviourRun:
    """The `BehaviourRun` of a behaviour preset (`pawjump.behaviours.presets`), timed to its scene;
    ``values`` override the preset's, ``robot`` (default: the preset's), ``start_speed_m_s`` (m/s),
    ``duration_s`` and ``timing_mode`` (default: the preset's) replace its own, and ``scene_overrides``
    (`behaviour_presets.preset_scene`) its scene's values: the preset's behaviour run elsewhere (its
    claim is about its own scene). ``preset`` is a `BehaviourPreset` or the name of any preset
    (`pawjump.PRESETS`): a jump-parameter preset's name runs the thesis jump ("jump") with it, on
    the bundled PAW in open ground unless ``robot`` and ``scene_overrides`` say otherwise."""
    if isinstance(preset, str):
        entry = preset_entry(preset)
        preset = entry.behaviour or BehaviourPreset(entry.name, "jump", entry.robot, entry.scene_kind,
                                                    entry.scene_args, entry.claim, jump=entry.name)
    kind, args = preset_scene(preset, scene_overrides or {})
    scene = SCENES[kind](**args)
    return timed_run(preset.behaviour, {**preset.values, **(values or {})}, scene, jump=PRESETS[preset.jump],
                     robot=robot or preset.robot, scenario=scenario,
                     start_speed_m_s=preset.start_speed_m_s if start_speed_m_s is None else start_speed_m_s,
                     duration_s=preset.duration_s if duration_s is None else duration_s,
                     timing_mode=timing_mode or preset.timing)


def outcome_for(result: JumpResult, robot: RobotSpec, scene: Scene) -> dict:
    """The outcome metrics (`pawjump.metrics.outcome.outcome_metrics`) of a result that kept its trace, in ``scene``;
    the landing impact counted from its takeoff. The scene's ``obstacle_cleared`` replaces none already
    measured."""
    trace = result.trace
    takeoff = result.metrics.get("takeoff_time_s")
    airborne = int(np.searchsorted(trace.time_s, takeoff)) if takeoff is not None else None
    out = O.outcome_metrics(trace, robot, scene, result.failed, airborne)
    if "obstacle_cleared" in result.metrics:
        out.pop("obstacle_cleared")
    return out
