"""A small search for a behaviour that lands on a step: CMA-ES (`pawjump.optimize.cmaes`) over the eight
jump parameters (Table 5.4 bounds; ``--bounds wide``: `parameters.WIDE_BOUNDS`, from ``--jump PRESET``)
and the behaviour's own registry, each candidate timed to the step from its distance
(`pawjump.runs.scene.timed_run`) and run in the scene, from standstill or (``--start-speed``) rolling.

Score (maximized): min(step clearance, H) / H + 1 if obstacle_cleared + 1 if landed_on_step (0 to 3); a
failed run or one that cannot be timed scores 0. With ``max_face_contact_s`` (default 0.01 s) the two
bonuses count only when no wheel touched a face or edge of the box for longer than that
(``wheel_off_face_contact_s``): a rear wheel climbing the near face by friction is not a jump onto it;
with ``min_final_speed_m_s`` they also need the run to end rolling at least that fast (rolling on).

    pawjump step-search --robot paw-light-drive --height 0.15 --distance 2.5 \
        --behaviour landing-jump --population 8 --generations 6 --seed 1

prints one JSON line per generation and the best set as JSON at the end (the `pawjump simulate` line
that re-runs it included); `run_step_search` is the same search from Python.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Callable, Mapping

from pawjump.optimize.cmaes import CMAES
from pawjump.optimize.space import SearchSpace
from pawjump.parameters import JUMP_PARAMETERS, PRESETS, ParameterError, wide_bounds
from pawjump.behaviours.registry import behaviour
from pawjump.plant.scene import box_scene, stairs_scene
from pawjump.runs.scene import simulate_run, timed_run
from pawjump.runs.jump import Scenario


def search_space(name: str, frozen: tuple[str, ...] = (), *, wide: bool = False) -> SearchSpace:
    """The eight jump parameters (Table 5.4 bounds; ``wide``: `pawjump.parameters.WIDE_BOUNDS`) where the
    behaviour takes them, and its own registry, less the ``frozen`` names (held at their nominal values;
    ParameterError for a name it does not have)."""
    b = behaviour(name)
    limits = wide_bounds() if wide else {p.name: (p.lower, p.upper) for p in JUMP_PARAMETERS}
    triples = [(p.name, *limits[p.name]) for p in JUMP_PARAMETERS] if b.uses_jump else []
    triples += [(p.name, p.lower, p.upper) for p in b.registry.parameters]
    unknown = [n for n in frozen if n not in {t[0] for t in triples}]
    if unknown:
        raise ParameterError(f"freeze: {unknown[0]!r} is not a parameter of behaviour {name!r}")
    return SearchSpace.from_triples([t for t in triples if t[0] not in frozen])


def step_score(name: str, values: Mapping[str, float], height_m: float, distance_m: float, robot, *,
               max_face_contact_s: float | None = 0.01, start_speed_m_s: float = 0.0,
               min_final_speed_m_s: float | None = None, duration_s: float | None = None,
               jump: str = "optimized", graded_face: bool = False,
               timestep_s: float | None = None, timing_mode: str = "run-up") -> tuple[float, dict]:
    """(score, metrics) of one candidate on a box ``height_m`` high, ``distance_m`` ahead, from a rolling
    start at ``start_speed_m_s`` (m/s; behaviours that may start rolling) (module docstring); jump
    parameters not in ``values`` are the ``jump`` preset's; ``graded_face``: the bonuses are weighted by
    min(1, max_face_contact_s / wheel_off_face_contact_s) instead of counting only within the limit (a
    search then sees a landing with less face contact as better; 3 still only within the limit);
    ``timestep_s``: the simulation step (None: the default, `pawjump.runs.jump.Scenario`)."""
    try:
        scenario = Scenario() if timestep_s is None else Scenario(timestep_s=timestep_s)
        run = timed_run(name, values, box_scene(height_m, distance_m), jump=PRESETS[jump], robot=robot,
                        scenario=scenario, start_speed_m_s=start_speed_m_s, duration_s=duration_s,
                        timing_mode=timing_mode)
        result = simulate_run(run, keep_trace=False)
    except (ParameterError, ValueError) as exc:
        return 0.0, {"failure_reason": str(exc)}
    m = result.metrics
    share = 0.0 if result.failed else min(m["step_clearance_m"] or 0.0, height_m) / height_m
    clean = face_weight(m["wheel_off_face_contact_s"], max_face_contact_s, graded_face)
    if min_final_speed_m_s is not None:   # rolling on: the landing bonus needs this speed at the end
        clean *= float((m["final_speed_m_s"] or 0.0) >= min_final_speed_m_s)
    score = share + clean * (float(bool(m.get("obstacle_cleared"))) + float(bool(m.get("landed_on_step"))))
    return score, m


def distances_score(name: str, values: Mapping[str, float], height_m: float, distances_m, robot,
                    **options) -> tuple[float, dict]:
    """(mean score, metrics of the worst distance plus ``scores_by_distance``) of one candidate timed to the
    same box from each of ``distances_m`` (m): a jump meant for any start distance (issue 12)."""
    scored = [step_score(name, values, height_m, d, robot, **options) for d in distances_m]
    worst = min(range(len(scored)), key=lambda i: scored[i][0])
    metrics = {**scored[worst][1], "worst_distance_m": distances_m[worst],
               "scores_by_distance": {f"{d:g}": round(s, 4) for d, (s, _) in zip(distances_m, scored)}}
    return sum(s for s, _ in scored) / len(scored), metrics


def parse_distances(text: str) -> list[float]:
    """``--distance`` as a list: one distance or comma-separated ones, m (ParameterError for anything else)."""
    try:
        values = [float(t) for t in str(text).split(",") if t.strip()]
    except ValueError:
        raise ParameterError(f"distance: a distance or comma-separated distances in m, got {text!r}") from None
    if not values:
        raise ParameterError(f"distance: a distance or comma-separated distances in m, got {text!r}")
    return values


def face_weight(contact_s: float, max_contact_s: float | None, graded: bool) -> float:
    """The weight (0 to 1) of the landing bonuses for ``contact_s`` of wheel contact with a face or edge:
    1 within ``max_contact_s`` (None: any), else 0, or (``graded``) max_contact_s / contact_s."""
    if max_contact_s is None or contact_s <= max_contact_s:
        return 1.0
    return max_contact_s / contact_s if graded else 0.0


def start_values(path: str, names) -> dict[str, float]:
    """The start values in a JSON file: its ``values`` (as a search prints them) or its top level, only the
    searched names; ParameterError (one line) for a name not searched."""
    with open(path) as fh:
        data = json.load(fh)
    values = data.get("values", data)
    unknown = [k for k in values if k not in names]
    if unknown:
        raise ParameterError(f"start: {unknown[0]!r} is not a searched parameter; searched: {', '.join(names)}")
    return {k: float(v) for k, v in values.items()}


def stairs_score(name: str, values: Mapping[str, float], steps: int, rise_m: float, tread_m: float,
                 distance_m: float, robot, *, max_face_contact_s: float | None = 0.01,
                 duration_s: float | None = None) -> tuple[float, dict]:
    """(score, metrics) of one candidate on ``steps`` stairs (rise, tread, first face distance, m):
    steps_climbed + 1 if it ends on the last top (landed_on_step) with the face contact within the limit."""
    try:
        run = timed_run(name, values, stairs_scene(steps, rise_m, tread_m, distance_m), robot=robot,
                        duration_s=duration_s)
        result = simulate_run(run, keep_trace=False)
    except (ParameterError, ValueError) as exc:
        return 0.0, {"failure_reason": str(exc)}
    m = result.metrics
    clean = max_face_contact_s is None or m["wheel_off_face_contact_s"] <= max_face_contact_s
    return float(m["steps_climbed"] or 0) + float(bool(m.get("landed_on_step")) and clean), m


@dataclass(frozen=True)
class StepSearch:
    """The settings of one step search (`pawjump step-search`): the robot, the behaviour, the scene (a box
    ``height_m`` high at each of ``distances_m``, or ``steps`` stairs of that rise and ``tread_m``), the
    CMA-ES budget and the scoring options of `step_score` / `stairs_score`."""

    robot: str = "paw-light-drive"
    behaviour: str = "landing-jump"
    height_m: float = 0.15
    distances_m: tuple[float, ...] = (2.5,)
    population: int = 8
    generations: int = 6
    seed: int = 1
    start_speed_m_s: float = 0.0
    sigma0: float = 0.2
    max_face_contact_s: float | None = 0.01
    graded_face: bool = False
    timestep_s: float | None = None
    min_final_speed_m_s: float | None = None
    steps: int = 0
    duration_s: float | None = None
    tread_m: float = 1.0
    frozen: tuple[str, ...] = ()
    timing: str = "run-up"
    jump: str = "optimized"
    wide: bool = False
    start: str | None = None   # a JSON file (`start_values`) the search starts from


def start_point(search: StepSearch, space: SearchSpace) -> dict[str, float]:
    """Where the search starts: the ``jump`` preset (where the behaviour takes the jump parameters) and the
    behaviour's nominal values, then the ``start`` file's values, only the searched names."""
    b = behaviour(search.behaviour)
    start = {**(PRESETS[search.jump].as_dict() if b.uses_jump else {}), **b.registry.nominal()}
    if search.start is not None:
        start.update(start_values(search.start, search_space(search.behaviour, wide=search.wide).names))
    return {k: v for k, v in start.items() if k in space.names}


def score_candidate(search: StepSearch, values: Mapping[str, float]) -> tuple[float, dict]:
    """(score, metrics) of one candidate: on the stairs, at several distances (their mean) or at one."""
    distances = list(search.distances_m)
    face = search.max_face_contact_s
    if search.steps:
        return stairs_score(search.behaviour, values, search.steps, search.height_m, search.tread_m, distances[0],
                            search.robot, max_face_contact_s=face, duration_s=search.duration_s)
    options = dict(max_face_contact_s=face, start_speed_m_s=search.start_speed_m_s,
                   min_final_speed_m_s=search.min_final_speed_m_s, duration_s=search.duration_s, jump=search.jump,
                   graded_face=search.graded_face, timestep_s=search.timestep_s, timing_mode=search.timing)
    if len(distances) > 1:
        return distances_score(search.behaviour, values, search.height_m, distances, search.robot, **options)
    return step_score(search.behaviour, values, search.height_m, distances[0], search.robot, **options)


def rerun_command(search: StepSearch, values: Mapping[str, float]) -> str:
    """The `pawjump simulate` line that re-runs ``values`` in the search's scene (full precision: runs can be
    that sensitive)."""
    sets = " ".join(f"--set {k}={v!r}" for k, v in values.items())
    scene = (f"--steps {search.steps} --step-rise {search.height_m} --step-tread {search.tread_m}" if search.steps
             else f"--obstacle-height {search.height_m}")
    preset = f"--preset {search.jump} " if search.jump != "optimized" else ""
    return (f"pawjump simulate --robot {search.robot} {preset}--behaviour {search.behaviour} {scene} "
            f"--obstacle-distance {search.distances_m[0]:g} --start-speed {search.start_speed_m_s:g} {sets}"
            + (f" --duration {search.duration_s:g}" if search.duration_s else "")
            + (f" --timing {search.timing}" if search.timing != "run-up" else "") + " --json")


REPORTED = ("step_clearance_m", "obstacle_cleared", "landed_on_step", "steps_climbed", "final_speed_m_s",
            "max_landing_impact_n", "wheel_off_face_contact_s", "failure_reason", "scores_by_distance")


def run_step_search(search: StepSearch, on_generation: Callable[[dict], None] | None = None) -> dict:
    """CMA-ES over `search_space` from `start_point`, ``generations`` of ``population`` candidates each scored
    by `score_candidate`; ``on_generation`` gets {generation, best_score, scores} after each. Returns the best:
    its score, values, the `rerun_command` and its `REPORTED` metrics."""
    space = search_space(search.behaviour, search.frozen, wide=search.wide)
    opt = CMAES(space, population=search.population, seed=search.seed, start=start_point(search, space),
                sigma0=search.sigma0)
    best = (-math.inf, None, None)
    for g in range(search.generations):
        asked = opt.ask()
        scored = [score_candidate(search, x) for x in asked]
        opt.tell(asked, [s for s, _ in scored])
        for x, (s, m) in zip(asked, scored):
            if s > best[0]:
                best = (s, dict(x), m)
        if on_generation is not None:
            on_generation({"generation": g, "best_score": best[0], "scores": [round(s, 3) for s, _ in scored]})
    score, values, m = best
    return {"score": score, "values": values, "command": rerun_command(search, values),
            **{k: m.get(k) for k in REPORTED}}
