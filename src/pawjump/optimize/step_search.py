"""A small search for a behaviour that lands on a step: CMA-ES (`pawjump.optimize.cmaes`) over the eight
jump parameters (Table 5.4 bounds; ``--bounds wide``: `parameters.WIDE_BOUNDS`, from ``--jump PRESET``)
and the behaviour's own registry, each candidate timed to the step from its distance
(`pawjump.runs.scene.timed_run`) and run in the scene, from standstill or (``--start-speed``) rolling.

Score (maximized): min(step clearance, H) / H + 1 if obstacle_cleared + 1 if landed_on_step (0 to 3); a
failed run or one that cannot be timed scores 0. With ``max_face_contact_s`` (default 0.01 s) the two
bonuses count only when no wheel touched a face or edge of the box for longer than that
(``wheel_off_face_contact_s``): a rear wheel climbing the near face by friction is not a jump onto it;
with ``min_final_speed_m_s`` they also need the run to end rolling at least that fast (rolling on).

    python -m pawjump.optimize.step_search --robot paw-light-drive --height 0.15 --distance 2.5 \
        --behaviour landing-jump --population 8 --generations 6 --seed 1

prints one JSON line per generation and the best set as JSON at the end (the `pawjump simulate` line
that re-runs it included).
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Mapping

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


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(prog="python -m pawjump.optimize.step_search", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="paw-light-drive")
    ap.add_argument("--behaviour", default="landing-jump")
    ap.add_argument("--height", type=float, default=0.15, help="box height, m")
    ap.add_argument("--distance", default="2.5",
                    help="box near face, m ahead; comma-separated distances score the mean over them (one box, "
                         "the jump timed from each)")
    ap.add_argument("--population", type=int, default=8)
    ap.add_argument("--generations", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--start-speed", type=float, default=0.0, help="rolling start, m/s (rolling-jump)")
    ap.add_argument("--sigma0", type=float, default=0.2)
    ap.add_argument("--max-face-contact", type=float, default=0.01,
                    help="s of wheel contact with the box's faces or edges a landing may have (negative: any)")
    ap.add_argument("--graded-face", action="store_true",
                    help="weight the bonuses by max-face-contact / face contact beyond the limit (step_score)")
    ap.add_argument("--timestep", type=float, default=None,
                    help="simulation step, s (default: the simulator's; box searches only)")
    ap.add_argument("--min-final-speed", type=float, default=None,
                    help="m/s the run must end rolling at for the two bonuses (default: any)")
    ap.add_argument("--steps", type=int, default=0,
                    help="stairs of this many steps (--height each, --tread deep) instead of one box; score "
                         "steps_climbed + 1 for ending on the last top (stairs_score)")
    ap.add_argument("--duration", type=float, default=None,
                    help="s simulated after any rolling (default: the behaviour's, t_r2 + 1.2 s for the jumps)")
    ap.add_argument("--tread", type=float, default=1.0, help="stair tread, m (with --steps)")
    ap.add_argument("--freeze", default="",
                    help="comma-separated parameters held at their nominal values, not searched (e.g. to rerun a "
                         "search made before a registry grew)")
    ap.add_argument("--timing", default="run-up", choices=("run-up", "approach"),
                    help="how each candidate is timed to the box: run-up (rolling at omega1 after tau) or approach "
                         "(rolling at --start-speed before a rolling-start behaviour)")
    ap.add_argument("--jump", default="optimized", choices=sorted(PRESETS),
                    help="jump preset the eight jump parameters start from (and are held at where frozen)")
    ap.add_argument("--bounds", default="table", choices=("table", "wide"),
                    help="the jump parameters' bounds: Table 5.4 or parameters.WIDE_BOUNDS")
    ap.add_argument("--start", default=None,
                    help="JSON file whose 'values' (a search's printed result) or top level start the search")
    args = ap.parse_args(argv)
    face = None if args.max_face_contact < 0 else args.max_face_contact
    distances = parse_distances(args.distance)
    b = behaviour(args.behaviour)
    frozen = tuple(n for n in args.freeze.split(",") if n)
    wide = args.bounds == "wide"
    space = search_space(args.behaviour, frozen, wide=wide)
    start = {**(PRESETS[args.jump].as_dict() if b.uses_jump else {}), **b.registry.nominal()}
    if args.start is not None:
        start.update(start_values(args.start, search_space(args.behaviour, wide=wide).names))
    start = {k: v for k, v in start.items() if k in space.names}
    opt = CMAES(space, population=args.population, seed=args.seed, start=start, sigma0=args.sigma0)
    best = (-math.inf, None, None)
    for g in range(args.generations):
        asked = opt.ask()
        if args.steps:
            scored = [stairs_score(args.behaviour, x, args.steps, args.height, args.tread, distances[0], args.robot,
                                   max_face_contact_s=face, duration_s=args.duration) for x in asked]
        elif len(distances) > 1:
            scored = [distances_score(args.behaviour, x, args.height, distances, args.robot, max_face_contact_s=face,
                                      start_speed_m_s=args.start_speed, min_final_speed_m_s=args.min_final_speed,
                                      duration_s=args.duration, jump=args.jump, graded_face=args.graded_face,
                                      timestep_s=args.timestep, timing_mode=args.timing)
                      for x in asked]
        else:
            scored = [step_score(args.behaviour, x, args.height, distances[0], args.robot, max_face_contact_s=face,
                                 start_speed_m_s=args.start_speed, min_final_speed_m_s=args.min_final_speed,
                                 duration_s=args.duration, jump=args.jump,
                                 graded_face=args.graded_face, timestep_s=args.timestep, timing_mode=args.timing)
                      for x in asked]
        opt.tell(asked, [s for s, _ in scored])
        for x, (s, m) in zip(asked, scored):
            if s > best[0]:
                best = (s, dict(x), m)
        print(json.dumps({"generation": g, "best_score": best[0], "scores": [round(s, 3) for s, _ in scored]}), flush=True)
    score, values, m = best
    sets = " ".join(f"--set {k}={v!r}" for k, v in values.items())   # full precision: runs can be that sensitive
    scene = (f"--steps {args.steps} --step-rise {args.height} --step-tread {args.tread}" if args.steps
             else f"--obstacle-height {args.height}")
    preset = f"--preset {args.jump} " if args.jump != "optimized" else ""
    line = (f"pawjump simulate --robot {args.robot} {preset}--behaviour {args.behaviour} {scene} "
            f"--obstacle-distance {distances[0]:g} --start-speed {args.start_speed:g} {sets}"
            + (f" --duration {args.duration:g}" if args.duration else "")
            + (f" --timing {args.timing}" if args.timing != "run-up" else "") + " --json")
    out = {"score": score, "values": values, "command": line,
           **{k: m.get(k) for k in ("step_clearance_m", "obstacle_cleared", "landed_on_step", "steps_climbed",
                                    "final_speed_m_s", "max_landing_impact_n", "wheel_off_face_contact_s",
                                    "failure_reason", "scores_by_distance")}}
    print(json.dumps(out, default=str))
    return out


if __name__ == "__main__":
    main()
