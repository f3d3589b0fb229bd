"""Calibrate the robot values that stay unknown (issue 9) against the thesis's simulated results.

Superseded by ``pawjump calibrate`` (issue 20, docs/calibration.md): every uncertain value, targets files,
CMA-ES in a resumable store, a calibrated robot file. Kept for the issue-9 numbers it produced.

Targets (thesis sections 5.1, 5.4): manual preset 93 mm, optimized preset 166 mm, rear wheels
saturating near 82 rad/s with the optimized preset. The physical values (rotor and gearbox inertia,
carriage mass, friction, hip height) are not searched. Random search (seeded) over the ranges below,
the loss averaged over small perturbations of each candidate; prints a table and the best candidate.

    .venv/bin/python scripts/calibrate.py --samples 300 --seed 1
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from pawjump.parameters import PRESETS
from pawjump.robot.spec import default_robot
from pawjump.runs.jump import simulate

# name: (low, high, log-uniform?) -- only the values that stay unknown once the physical ones are set
# (docs/robot.md); reasons for each range in docs/calibration.md
RANGES = {
    "wheel_radius_m": (0.030, 0.060, False),            # small rubber tyres (thesis: no size); the hips follow it
    "leg_damping_n_s_m": (3.0, 40.0, True),              # spring-guide friction, damping ratio 0.01-0.13
    "leg_travel_m": (0.04, 0.09, False),                 # telescoping spring stroke
    "contact_timeconst_s": (0.002, 0.010, True),         # tyre/floor normal compliance
    "contact_dampratio": (0.7, 2.0, False),
    "tyre_slip_velocity_m_s": (0.1, 0.5, True),          # peak-grip slip ratio 5-20 % at 2-3 m/s
    "hip_gearbox_friction_nm": (1.1, 3.0, False),        # must hold a horizontal leg (1.1 N m), Fig. 2.13
    # issue 9 round 2: the thesis gives neither the chassis CoM nor the hip axis height
    "body_com_height_m": (-0.084, 0.084, False),         # anywhere inside the 0.168 m box (battery, electronics)
    "body_com_forward_m": (-0.05, 0.05, False),          # within 10 % of the body length of the centroid
    "hip_above_min_m": (0.0, 0.05, False),               # hip axes above the lowest the stand-up allows (r - h/2)
}
# thesis value, accepted range (issue 9 targets), scale of the penalty outside the range
TARGETS = {"manual_m": (0.093, (0.084, 0.102), 0.01), "optimized_m": (0.166, (0.141, 0.190), 0.01),
           "wheel_rad_s": (82.0, (72.0, 92.0), 5.0)}
PERTURB = 0.01       # relative size of the perturbations the loss is averaged over (not a knife edge)
N_PERTURB = 3        # perturbed copies per candidate, plus the candidate itself


def calibration_loss(got: dict[str, float]) -> float:
    """Zero-slope inside each accepted range except a weak pull to the thesis value; quadratic outside."""
    loss = 0.0
    for key, (centre, (lo, hi), scale) in TARGETS.items():
        x = got[key]
        outside = max(lo - x, 0.0, x - hi)
        loss += (outside / scale) ** 2 + 0.1 * ((x - centre) / (hi - lo)) ** 2
    if got["optimized_m"] < 1.5 * got["manual_m"]:
        loss += ((1.5 * got["manual_m"] - got["optimized_m"]) / 0.01) ** 2
    return loss


def sample(rng: np.random.Generator) -> dict[str, float]:
    out = {}
    for name, (lo, hi, log) in RANGES.items():
        out[name] = float(np.exp(rng.uniform(np.log(lo), np.log(hi)))) if log else float(rng.uniform(lo, hi))
    return out


def robot_for(values: dict[str, float]):
    """The bundled PAW with these values; the hip axes sit ``hip_above_min_m`` above the lowest position the
    stand-up allows, one wheel radius above the belly (docs/robot.md)."""
    base = default_robot()
    values = dict(values)
    above = values.pop("hip_above_min_m", 0.0)
    values["hip_height_above_body_centre_m"] = values["wheel_radius_m"] - base.body_height_m / 2 + above
    return base.replace(**values)


def _measure(robot) -> dict[str, float]:
    manual = simulate(PRESETS["manual"], robot=robot, keep_trace=False)
    optimized = simulate(PRESETS["optimized"], robot=robot, keep_trace=False)
    # step_clearance_m: the continuous companion of the crossing height (a near-tangent crossing cannot flip it)
    return {"manual_m": manual.metrics["step_clearance_m"], "optimized_m": optimized.metrics["step_clearance_m"],
            "wheel_rad_s": optimized.metrics["max_rear_wheel_speed_rad_s"]}


def evaluate(values: dict[str, float], seed: int = 0) -> dict[str, float]:
    """Loss averaged over the candidate and N_PERTURB copies with every value scaled by U(1 +- PERTURB)."""
    rng = np.random.default_rng(seed)
    copies = [values] + [{k: v * rng.uniform(1 - PERTURB, 1 + PERTURB) for k, v in values.items()}
                         for _ in range(N_PERTURB)]
    got = [_measure(robot_for(c)) for c in copies]
    mean = {k: float(np.mean([g[k] for g in got])) for k in got[0]}
    spread = float(np.ptp([g["optimized_m"] for g in got]))
    return {**values, **mean, "optimized_spread_m": spread, "loss": float(np.mean([calibration_loss(g) for g in got]))}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/calibration_runs.csv")
    ap.add_argument("--refine-generations", type=int, default=0, help="CMA-ES generations after the random search")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    robot = default_robot()
    current = {n: getattr(robot, n) if hasattr(robot, n) else 0.0 for n in RANGES}
    candidates = [{n: min(max(v, RANGES[n][0]), RANGES[n][1]) for n, v in current.items()}]
    candidates += [sample(rng) for _ in range(args.samples)]
    t0 = time.time()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(evaluate, candidates, chunksize=4))
    import pandas as pd

    df = pd.DataFrame(rows).sort_values("loss")
    df.to_csv(args.out, index=False)
    print(f"{len(rows)} candidates in {time.time() - t0:.0f} s")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(df.head(10).to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    best = df.iloc[0].to_dict()
    if args.refine_generations:
        best = refine({n: best[n] for n in RANGES}, args.refine_generations, args.seed, args.workers)
    print("\nbest:", {k: round(best[k], 4) for k in ("manual_m", "optimized_m", "wheel_rad_s", "loss")})
    for name in RANGES:
        print(f"{name} = {best[name]:.4g}")



def refine(start: dict[str, float], generations: int, seed: int, workers: int) -> dict[str, float]:
    """CMA-ES refinement of the calibration loss in the unit box of RANGES (log scale where marked)."""
    import cma

    names = list(RANGES)

    def to_unit(values):
        out = []
        for n in names:
            lo, hi, log = RANGES[n]
            v = values[n]
            out.append((np.log(v / lo) / np.log(hi / lo)) if log else (v - lo) / (hi - lo))
        return np.clip(out, 0, 1)

    def from_unit(u):
        out = {}
        for n, x in zip(names, np.clip(u, 0, 1)):
            lo, hi, log = RANGES[n]
            out[n] = float(lo * (hi / lo) ** x) if log else float(lo + x * (hi - lo))
        return out

    es = cma.CMAEvolutionStrategy(to_unit(start), 0.15, {"popsize": 12, "seed": seed, "verbose": -9,
                                                         "bounds": [0.0, 1.0]})
    best = evaluate(start)
    with ProcessPoolExecutor(workers) as pool:
        for g in range(generations):
            xs = es.ask()
            rows = list(pool.map(evaluate, [from_unit(x) for x in xs]))
            es.tell(xs, [r["loss"] for r in rows])
            gen_best = min(rows, key=lambda r: r["loss"])
            if gen_best["loss"] < best["loss"]:
                best = gen_best
            print(f"gen {g:3d} best loss {best['loss']:.2f} manual {best['manual_m']:.3f} "
                  f"optimized {best['optimized_m']:.3f} wheel {best['wheel_rad_s']:.1f}", flush=True)
    return best


if __name__ == "__main__":
    main()
