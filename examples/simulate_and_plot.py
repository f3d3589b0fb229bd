"""Simulate the thesis's two presets and plot the body's path and the rear wheel speeds.

    python examples/simulate_and_plot.py --out out/examples
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import pawjump


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the figure")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    fig, (path_ax, wheel_ax) = plt.subplots(2, 1, figsize=(7, 6))
    for name in ("manual", "optimized"):
        result = pawjump.simulate(pawjump.PRESETS[name])
        print(f"{name:9s} clears {result.jump_height_m * 1000:5.1f} mm, takeoff at {result.metrics['takeoff_time_s']} s")
        df = result.to_dataframe()
        path_ax.plot(df["cg_x_m"], df["cg_z_m"], label=f"{name}: CG path")
        wheel_ax.plot(df["time_s"], df["wheel_speed_rad_s_rl"], label=f"{name}: rear-left wheel")
    path_ax.set(xlabel="CG x (m)", ylabel="CG z (m)", title="Running jump, bundled PAW")
    wheel_ax.set(xlabel="time (s)", ylabel="wheel speed (rad/s)")
    for ax in (path_ax, wheel_ax):
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    figure = args.out / "presets.png"
    fig.savefig(figure, dpi=110)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main()
