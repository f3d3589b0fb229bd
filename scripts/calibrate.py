"""Calibrate the robot values the thesis does not give against its own simulated results.

Targets (thesis sections 5.1, 5.4): manual preset 93 mm, optimized preset 166 mm, rear wheels
saturating near 82 rad/s with the optimized preset. Random search (seeded) over physically
plausible ranges of the unlisted values; prints a table and the best candidate as TOML lines.

    .venv/bin/python scripts/calibrate.py --samples 300 --seed 1
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from pawjump.parameters import PRESETS
from pawjump.robot import default_robot
from pawjump.simulation import simulate

# name: (low, high, log-uniform?) -- plausible ranges, reasons in docs/calibration.md
RANGES = {
    "wheel_radius_m": (0.030, 0.060, False),
    "leg_damping_n_s_m": (3.0, 40.0, True),
    "hip_rotor_inertia_kg_m2": (1e-7, 1.5e-5, True),
    "contact_timeconst_s": (0.002, 0.010, True),
    "friction": (0.6, 1.3, False),
    "leg_travel_m": (0.04, 0.09, False),
    "leg_upper_mass_fraction": (0.3, 0.9, False),
    "hip_height_above_body_centre_m": (-0.084, 0.03, False),
    "wheel_rotor_inertia_kg_m2": (2e-7, 3e-6, True),
}
# thesis value, accepted range (issue 2 targets), scale of the penalty outside the range
TARGETS = {"manual_m": (0.093, (0.080, 0.110), 0.01), "optimized_m": (0.166, (0.145, 0.190), 0.01),
           "wheel_rad_s": (82.0, (72.0, 92.0), 5.0)}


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


def evaluate(values: dict[str, float]) -> dict[str, float]:
    robot = default_robot().replace(**values)
    manual = simulate(PRESETS["manual"], robot=robot, keep_trace=False)
    optimized = simulate(PRESETS["optimized"], robot=robot, keep_trace=False)
    got = {"manual_m": manual.jump_height_m, "optimized_m": optimized.jump_height_m,
           "wheel_rad_s": optimized.metrics["max_rear_wheel_speed_rad_s"]}
    return {**values, **got, "loss": calibration_loss(got)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/calibration_runs.csv")
    ap.add_argument("--refine-generations", type=int, default=0, help="CMA-ES generations after the random search")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    candidates = [dict(zip(RANGES, [min(max(getattr(default_robot(), n), RANGES[n][0]), RANGES[n][1]) for n in RANGES]))]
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
