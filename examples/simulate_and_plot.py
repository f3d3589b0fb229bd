"""Simulate jumps that take off and plot the body's path and the rear wheel speeds.

    python examples/simulate_and_plot.py --out out/examples

The bundled PAW does not take off with the thesis's presets (manual, Table 5.3; optimized, Table 5.5:
docs/calibration.md); it does with ``physical-wide``, the thesis GA's best over the physical limits. The
thesis's two presets are shown on the comparison robot ``paw-light-drive``, which jumps with both.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import pawjump

RUNS = [("paw", "physical-wide"), ("paw-light-drive", "manual"), ("paw-light-drive", "optimized")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the figure")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    fig, (path_ax, wheel_ax) = plt.subplots(2, 1, figsize=(7, 6))
    for robot, preset in RUNS:
        result = pawjump.simulate(pawjump.PRESETS[preset], robot=robot)
        takeoff_s = result.metrics["takeoff_time_s"]
        label = f"{pawjump.load_robot(robot).name}, {preset}"
        if takeoff_s is None:
            print(f"{label}: no takeoff ({result.metrics['zero_height_reason']})")
        else:
            print(f"{label}: clears {result.jump_height_m * 1000:.1f} mm, takeoff at {takeoff_s:.3f} s")
        df = result.to_dataframe()
        line, = path_ax.plot(df["cg_x_m"], df["cg_z_m"], label=f"{label}: CG path")
        wheel_ax.plot(df["time_s"], df["wheel_speed_rad_s_rl"], color=line.get_color(), label=f"{label}: rear-left wheel")
        if takeoff_s is not None:
            wheel_ax.axvline(takeoff_s, color=line.get_color(), linestyle=":", linewidth=1)
    path_ax.set(xlabel="CG x (m)", ylabel="CG z (m)",
                title="Running jump: PAW (physical-wide), PAW-light-drive (manual, optimized)")
    wheel_ax.set(xlabel="time (s)", ylabel="wheel speed (rad/s)", title="dotted: each run's takeoff")
    for ax in (path_ax, wheel_ax):
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    figure = args.out / "presets.png"
    fig.savefig(figure, dpi=110)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main()
