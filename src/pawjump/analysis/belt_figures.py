"""Figures 2.7 (belt stretch: torque against shaft angle, with the fitted line of eq. 2.31) and 2.8 (the
ring-down after the motor switches off, with A1, A2 and T of eq. 2.32 marked), each with its caption."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pawjump.analysis.belt import STRETCH_WINDOW, BeltIdentification, switch_off_indices
from pawjump.viz.captions import WrittenFile, new_figure, save_figure, set_caption, titled

STRETCH_FILE = "belt_stretch_fig2_7.png"
RING_DOWN_FILE = "belt_ring_down_fig2_8.png"


def _finish(fig, ax, caption: str, *, legend_size: int):
    """Grid, legend and caption of a one-panel figure; returns ``fig``."""
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend_size)
    return set_caption(fig, caption)


def stretch_figure(ident: BeltIdentification, *, robot_name: str | None = None):
    """Figure 2.7: motor torque against shaft angle up to the switch-off, and the fitted line, per hip;
    titled with ``robot_name`` and the test's source (the simulated belt test or a measured trace)."""
    fig, ax = new_figure(size=(6.5, 4.5))
    for j, (hip, fit) in enumerate(zip(ident.hips, ident.fits)):
        torque, angle = ident.torque_nm[:, j], ident.shaft_angle_rad[:, j]
        k_peak, _ = switch_off_indices(torque)
        x, y = angle[: k_peak + 1], torque[: k_peak + 1]
        line = ax.plot(x, y, ".", ms=2, label=f"hip {hip}")[0]
        use = np.abs(y) >= STRETCH_WINDOW[0] * np.abs(y).max()
        xs = np.array([x[use].min(), x[use].max()])
        ax.plot(xs, fit.stretch_slope_nm_rad * xs + fit.stretch_intercept_nm, "-", color=line.get_color(), lw=1,
                label=f"fit: K = {fit.k_belt_nm_rad:.1f} N m/rad")
    ax.set(xlabel="gearbox shaft angle (rad, at the leg)", ylabel="motor torque at the leg (N m)",
           title=titled("Hip belt stretch (thesis Figure 2.7, eq. 2.31)", robot_name, f"belt test: {ident.source}"))
    return _finish(fig, ax, "Belt stretch: motor torque against gearbox shaft angle while the torque rises (dots) "
                            "and the straight line fitted over its upper part, whose slope is K_belt (eq. 2.31).",
                   legend_size=7)


def ring_down_figure(ident: BeltIdentification, hip: int = 0, *, robot_name: str | None = None):
    """Figure 2.8: the shaft's ring-down after the switch-off, with A1, A2 and T of eq. 2.32 marked."""
    fit = ident.fits[hip]
    t, angle = ident.time_s, ident.shaft_angle_rad[:, hip]
    side = np.sign(angle[np.argmax(np.abs(ident.torque_nm[:, hip]))] - fit.rest_angle_rad)
    z = side * (angle - fit.rest_angle_rad)
    window = (t >= fit.switch_off_s - 0.2 * fit.period_s) & (t <= fit.t2_s + 2.0 * fit.period_s)
    fig, ax = new_figure(size=(6.5, 4.5))
    ax.plot(t[window], z[window], lw=1.2, label=f"hip {ident.hips[hip]}")
    ax.axhline(0.0, color="k", lw=0.6)
    for tp, a, name in ((fit.t1_s, fit.a1_rad, "A1"), (fit.t2_s, fit.a2_rad, "A2")):
        ax.annotate("", xy=(tp, a), xytext=(tp, 0.0), arrowprops={"arrowstyle": "<->", "color": "C3"})
        ax.text(tp, a, f" {name} = {a * 1e3:.2f} mrad", color="C3", va="bottom", fontsize=8)
    y_t = -0.15 * fit.a1_rad
    ax.annotate("", xy=(fit.t1_s, y_t), xytext=(fit.t2_s, y_t), arrowprops={"arrowstyle": "<->", "color": "C2"})
    ax.text(0.5 * (fit.t1_s + fit.t2_s), y_t, f"T = {fit.period_s * 1e3:.1f} ms", color="C2", ha="center",
            va="top", fontsize=8)
    ax.set(xlabel="time (s)", ylabel="shaft angle from rest (rad, stretch side positive)",
           title=titled(rf"Belt ring-down (thesis Figure 2.8): $\zeta$ = {fit.zeta:.3f}, "
                        rf"$C$ = {fit.c_belt_nm_s_rad:.3g} N m s/rad", robot_name, f"belt test: {ident.source}"))
    return _finish(fig, ax, "Belt ring-down after the motor switches off: shaft angle from rest (stretch side "
                            "positive); the first two peaks A1, A2 and the period T give the damping ratio (eq. 2.32).",
                   legend_size=8)


def belt_figures(ident: BeltIdentification, out_dir: Path, *, robot_name: str | None = None) -> list[WrittenFile]:
    """Write Figures 2.7 and 2.8 into ``out_dir``, titled with ``robot_name``; returns each file with its caption."""
    out_dir = Path(out_dir)
    return [save_figure(stretch_figure(ident, robot_name=robot_name), out_dir / STRETCH_FILE),
            save_figure(ring_down_figure(ident, robot_name=robot_name), out_dir / RING_DOWN_FILE)]
