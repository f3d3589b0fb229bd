"""Does omega2 above the wheels' reachable speed stop mattering? (thesis section 5.4; docs/optimization.md)

Usage:
    python scripts/omega2_saturation.py [--storage sqlite:///out/ga.db] [--study paw-ga]
                                        [--out docs/figures/optimization] [--robot paw]

Reads every trial of a GA study (``pawjump.study.store.trials_dataframe``) and plots omega2 against the jump
height and against the measured peak rear wheel speed (``max_rear_wheel_speed_rad_s``); then sweeps omega2
over 70-120 rad/s with the other seven parameters at the study's best individual and at the optimized
preset (Table 5.5). Writes ``omega2_saturation.png`` and ``omega2_sweep.csv`` to OUT and prints the sweep.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from pawjump.parameters import JumpParams, preset  # noqa: E402
from pawjump.runs.jump import simulate_many  # noqa: E402
from pawjump.study.store import trials_dataframe  # noqa: E402

SWEEP = (70.0, 75.0, 80.0, 82.0, 84.0, 86.0, 88.0, 90.0, 95.0, 97.2, 100.0, 105.0, 110.0, 120.0)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--storage", default="sqlite:///out/ga.db")
    parser.add_argument("--study", default="paw-ga")
    parser.add_argument("--out", type=Path, default=Path("docs/figures/optimization"))
    parser.add_argument("--robot", default="paw", help="robot of the omega2 sweeps (the study's own robot)")
    args = parser.parse_args(argv)

    df = trials_dataframe(args.storage, args.study)
    df = df[df["state"] == "COMPLETE"]
    best = df.loc[df["jump_height_m"].idxmax()]
    names = list(JumpParams.from_mapping(preset("optimized").as_dict()).as_dict())
    bases = {"GA best": JumpParams.from_mapping({n: float(best[n]) for n in names}),
             "optimized preset": preset("optimized")}
    rows = []
    for label, base in bases.items():
        results = simulate_many([base.replace(omega2=w) for w in SWEEP], robot=args.robot, workers=1)
        rows += [{"base": label, "omega2": w, "jump_height_m": r.jump_height_m,
                  "max_rear_wheel_speed_rad_s": r.metrics["max_rear_wheel_speed_rad_s"], "failed": r.failed}
                 for w, r in zip(SWEEP, results)]
    sweep = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    sweep.to_csv(args.out / "omega2_sweep.csv", index=False)
    print(sweep.to_string(index=False))

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    ok = df["jump_height_m"] > 0
    sc = axes[0].scatter(df["omega2"], 1e3 * df["jump_height_m"], c=df["max_rear_wheel_speed_rad_s"], s=10, cmap="viridis")
    fig.colorbar(sc, ax=axes[0], label="peak rear wheel speed (rad/s)")
    axes[0].set(xlabel="omega2 (rad/s)", ylabel="height (mm)", title=f"{args.study}: omega2 vs height")
    axes[1].scatter(df.loc[ok, "omega2"], df.loc[ok, "max_rear_wheel_speed_rad_s"], s=10, label="height > 0")
    axes[1].scatter(df.loc[~ok, "omega2"], df.loc[~ok, "max_rear_wheel_speed_rad_s"], s=10, c="r", label="height 0")
    lim = [df["omega2"].min(), df["omega2"].max()]
    axes[1].plot(lim, lim, "k:", lw=1, label="speed = omega2")
    axes[1].set(xlabel="omega2 (rad/s)", ylabel="peak rear wheel speed (rad/s)", title="omega2 vs reached speed")
    axes[1].legend()
    for label, g in sweep.groupby("base", sort=False):
        axes[2].plot(g["omega2"], 1e3 * g["jump_height_m"], "o-", label=f"height, {label}")
    ax2 = axes[2].twinx()
    for label, g in sweep.groupby("base", sort=False):
        ax2.plot(g["omega2"], g["max_rear_wheel_speed_rad_s"], "x--", label=f"wheel speed, {label}")
    axes[2].set(xlabel="omega2 (rad/s)", ylabel="height (mm)", title="omega2 swept, others fixed")
    ax2.set_ylabel("peak rear wheel speed (rad/s)")
    axes[2].legend(loc="lower left", fontsize=8)
    ax2.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "omega2_saturation.png", dpi=110)
    print(f"wrote {args.out / 'omega2_saturation.png'}")
    corr = np.corrcoef(df.loc[ok, "omega2"], df.loc[ok, "max_rear_wheel_speed_rad_s"])[0, 1]
    print(f"trials: {len(df)}; omega2 {df['omega2'].min():.1f}-{df['omega2'].max():.1f} rad/s; "
          f"peak rear wheel speed {df['max_rear_wheel_speed_rad_s'].min():.1f}-{df['max_rear_wheel_speed_rad_s'].max():.1f} rad/s; "
          f"corr(omega2, speed | height > 0) = {corr:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
