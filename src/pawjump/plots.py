"""Thesis-style figures of a simulated jump (Figures 5.1-5.7 style) and of the desired profiles."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pawjump.legs import LEGS  # noqa: E402

_FRONT_I, _REAR_I = 0, 2   # left-side legs stand for each pair in the side-view figures


def _save(fig, out: Path, name: str) -> Path:
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _mark_takeoff(ax, metrics: dict) -> None:
    if metrics.get("takeoff_time_s") is not None:
        ax.axvline(metrics["takeoff_time_s"], color="0.5", ls=":", lw=1, label="takeoff")


def _actual_vs_desired(t, actual, desired, metrics: dict, ylabel: str, title: str):
    """Front and rear channel, actual solid and desired dashed, takeoff marked."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, label in ((_FRONT_I, "front"), (_REAR_I, "rear")):
        line, = ax.plot(t, actual[:, i], label=f"{label} actual")
        ax.plot(t, desired[:, i], "--", color=line.get_color(), label=f"{label} desired")
    _mark_takeoff(ax, metrics)
    ax.set(xlabel="time (s)", ylabel=ylabel, title=title)
    ax.legend(fontsize=8); ax.grid(alpha=0.3)
    return fig


def jump_figures(result, out_dir: str | Path, robot) -> list[Path]:
    """Write the jump figures as PNGs; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tr, m = result.trace, result.metrics
    if tr is None:
        raise ValueError("jump_figures needs a result with its trace (keep_trace=True)")
    t = tr.time_s
    paths = []

    paths.append(_save(_actual_vs_desired(t, tr["hip_angle_rad"], tr["hip_desired_rad"], m,
                                          "hip angle (rad, + swept back)", "Hip angles"), out, "hip_angles.png"))
    paths.append(_save(_actual_vs_desired(t, tr["wheel_speed_rad_s"], tr["wheel_desired_rad_s"], m,
                                          "wheel speed (rad/s)", "Wheel speeds"), out, "wheel_speeds.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, robot.leg_length_m - tr["leg_compression_m"][:, _REAR_I], label="rear leg")
    ax.plot(t, robot.leg_length_m - tr["leg_compression_m"][:, _FRONT_I], label="front leg", alpha=0.6)
    _mark_takeoff(ax, m)
    ax.set(xlabel="time (s)", ylabel="leg length, hip to ground (m)", title="Leg lengths")
    ax.legend(fontsize=8); ax.grid(alpha=0.3)
    paths.append(_save(fig, out, "leg_length.png"))

    force = tr["wheel_normal_force_n"][:, _REAR_I]
    impulse = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(t))])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, force, label="vertical force")
    ax.set(xlabel="time (s)", ylabel="rear leg vertical force (N)", title="Vertical force and impulse, rear leg")
    ax2 = ax.twinx()
    ax2.plot(t, impulse, "C1", label="impulse")
    ax2.set_ylabel("impulse (N s)")
    _mark_takeoff(ax, m)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out, "rear_force_impulse.png"))

    r = robot.wheel_radius_m
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for i, label in ((_FRONT_I, "front wheel"), (_REAR_I, "rear wheel")):
        z = tr[f"wheel_z_m_{LEGS[i]}"] - r
        ax.plot(tr[f"wheel_x_m_{LEGS[i]}"], (z - z[0]) * 1000, label=label)
    h = result.jump_height_m
    if h > 0:
        ax.axhline(h * 1000, color="k", ls="--", lw=1, label=f"cleared {h * 1000:.0f} mm")
    ax.set(xlabel="x (m)", ylabel="lowest point height (mm)", title="Wheel paths (side view)")
    ax.legend(fontsize=8); ax.grid(alpha=0.3)
    paths.append(_save(fig, out, "wheel_paths.png"))

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    axes[0].plot(t, tr["battery_voltage_v"])
    axes[0].set(ylabel="battery voltage (V)", title="Battery and motor currents")
    for i, leg in enumerate(LEGS):
        axes[1].plot(t, tr["hip_current_a"][:, i], label=f"hip {leg}")
    axes[1].plot(t, tr["wheel_current_a"][:, _REAR_I], "k--", label="wheel rl")
    axes[1].set(xlabel="time (s)", ylabel="current (A)")
    axes[1].legend(fontsize=7, ncol=3)
    for a in axes:
        a.grid(alpha=0.3)
    paths.append(_save(fig, out, "battery_currents.png"))
    return paths


def profile_figure(profile, path: str | Path, title: str = "Desired profiles") -> Path:
    """Desired hip angles and wheel speeds of a behaviour (Figures 5.1/5.2, 5.4/5.5 reconstructed)."""
    path = Path(path)
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    t = profile.time_s
    axes[0].plot(t, profile.hip_angle_rad[:, 0], label="front hips")
    axes[0].plot(t, profile.hip_angle_rad[:, 2], label="rear hips")
    axes[0].set(ylabel="desired hip angle (rad)", title=title)
    speed = profile.wheel_speed_rad_s.copy()
    speed[profile.wheel_enabled < 0.5] = np.nan
    axes[1].plot(t, speed[:, 0], label="front wheels (gap: spinning freely)")
    axes[1].plot(t, speed[:, 2], label="rear wheels")
    axes[1].set(xlabel="time (s)", ylabel="desired wheel speed (rad/s)")
    for a in axes:
        a.legend(fontsize=8); a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

