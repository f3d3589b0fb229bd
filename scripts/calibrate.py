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
    "friction": (0.8, 1.3, False),
    "leg_travel_m": (0.04, 0.09, False),
    "leg_upper_mass_fraction": (0.3, 0.8, False),
    "hip_height_above_body_centre_m": (-0.07, 0.03, False),
    "wheel_rotor_inertia_kg_m2": (2e-7, 3e-6, True),
}
TARGETS = {"manual_m": (0.093, 0.015), "optimized_m": (0.166, 0.02), "wheel_rad_s": (82.0, 5.0)}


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
    loss = sum(((got[k] - mu) / sd) ** 2 for k, (mu, sd) in TARGETS.items())
    return {**values, **got, "loss": loss}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="docs/calibration_runs.csv")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    candidates = [dict(zip(RANGES, [getattr(default_robot(), n) for n in RANGES]))]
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
    print("\nbest:")
    for name in RANGES:
        print(f"{name} = {df.iloc[0][name]:.4g}")


if __name__ == "__main__":
    main()
