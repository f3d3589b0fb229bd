"""Thesis-style figures of a simulated jump (Figures 5.1-5.7 style), of the desired profiles and of the stand-up.

Each ``*_figure`` function returns a captioned ``matplotlib.figure.Figure`` (no pyplot state); the
writers (:func:`jump_figures`, :func:`profile_figure`, :func:`standup_figures`) save them and return
:class:`pawjump.viz.captions.WrittenFile` (path and caption). Lengths and heights are drawn in mm.

Left and right legs follow the same profile, so their curves often coincide: where the four legs are
drawn, each leg has its own colour and line style (:data:`LEG_STYLES`), so a right-leg curve lying on its
left leg's still shows as a thin dashed or dotted line inside a wide pale band.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pawjump.viz.captions import WrittenFile, new_figure, preset_label, save_figure, set_caption, titled
from pawjump.plant.legs import LEGS

if TYPE_CHECKING:
    from matplotlib.figure import Figure

MM = 1000.0
_FRONT_I, _REAR_I = 0, 2   # left-side legs stand for each pair in the side-view figures
LEG_NAMES = {"fl": "front left", "fr": "front right", "rl": "rear left", "rr": "rear right"}
# (colour, line style, width, alpha) per leg: left legs wide pale solid bands, right legs thin dashed/dotted lines
# drawn over them, so a right leg's curve lying on its left leg's shows as a line inside a band
LEG_STYLES = {"fl": ("C0", "-", 3.0, 0.45), "fr": ("C1", "--", 1.1, 1.0),
              "rl": ("C2", "-", 3.0, 0.45), "rr": ("C3", ":", 1.4, 1.0)}
PAIR_NOTE = "left legs drawn; the right legs follow the same profile"

JUMP_FILES = ("hip_angles.png", "wheel_speeds.png", "leg_length.png", "rear_force_impulse.png", "wheel_paths.png",
              "battery_currents.png")


def _mark_takeoff(ax, metrics: dict) -> bool:
    """A dotted line at the takeoff, when there was one; returns whether it was drawn."""
    if metrics.get("takeoff_time_s") is None:
        return False
    ax.axvline(metrics["takeoff_time_s"], color="0.5", ls=":", lw=1, label="takeoff")
    return True


def _takeoff_note(drawn: bool, what: str = "dotted") -> str:
    """The caption's words for the takeoff line: only when it is drawn."""
    return f" {what}: takeoff." if drawn else " No takeoff (no takeoff line)."


def _title(title: str, result, robot_name: str | None, preset: str | None) -> str:
    """``title`` naming the robot and the preset (default: the preset equal to the result's parameters)."""
    return titled(title, robot_name, preset if preset is not None else preset_label(result.params))


def _finish(ax, *, legend_size: int = 8, ncol: int = 1) -> None:
    ax.legend(fontsize=legend_size, ncol=ncol)
    ax.grid(alpha=0.3)


def _four_legs(ax, t: np.ndarray, values: np.ndarray, prefix: str) -> None:
    """One curve per leg, each in its own colour and line style."""
    for i, leg in enumerate(LEGS):
        colour, style, width, alpha = LEG_STYLES[leg]
        ax.plot(t, values[:, i], style, color=colour, lw=width, alpha=alpha, label=f"{prefix} {LEG_NAMES[leg]}")


def _actual_vs_desired(t, actual, desired, metrics: dict, ylabel: str, title: str, caption: str):
    """Front and rear channel, actual solid and desired dashed, takeoff marked."""
    fig, ax = new_figure()
    for i, label in ((_FRONT_I, "front"), (_REAR_I, "rear")):
        line, = ax.plot(t, actual[:, i], label=f"{label} actual")
        ax.plot(t, desired[:, i], "--", color=line.get_color(), label=f"{label} desired")
    drawn = _mark_takeoff(ax, metrics)
    ax.set(xlabel="time (s)", ylabel=ylabel, title=title)
    _finish(ax)
    return set_caption(fig, caption + _takeoff_note(drawn))


def _trace_of(result):
    if result.trace is None:
        raise ValueError("jump figures need a result with its trace (keep_trace=True)")
    return result.trace


def hip_angles_figure(result, *, robot_name: str | None = None, preset: str | None = None) -> "Figure":
    """Hip angles, actual and desired, titled with ``robot_name`` and ``preset`` (default: the result's preset)."""
    tr = _trace_of(result)
    return _actual_vs_desired(tr.time_s, tr["hip_angle_rad"], tr["hip_desired_rad"], result.metrics,
                              "hip angle (rad, + swept back)", _title("Hip angles", result, robot_name, preset),
                              f"Hip angles, actual (solid) and desired (dashed), front and rear ({PAIR_NOTE}).")


def wheel_speeds_figure(result, *, robot_name: str | None = None, preset: str | None = None) -> "Figure":
    """Wheel speeds, actual and desired, titled with ``robot_name`` and ``preset``."""
    tr = _trace_of(result)
    return _actual_vs_desired(tr.time_s, tr["wheel_speed_rad_s"], tr["wheel_desired_rad_s"], result.metrics,
                              "wheel speed (rad/s)", _title("Wheel speeds", result, robot_name, preset),
                              f"Wheel speeds, actual (solid) and desired (dashed), front and rear ({PAIR_NOTE}); "
                              "a desired curve is absent where the wheel spins freely.")


def leg_length_figure(result, robot, *, preset: str | None = None) -> "Figure":
    """Rear and front leg lengths (free length minus spring compression)."""
    tr = _trace_of(result)
    t = tr.time_s
    fig, ax = new_figure()
    ax.plot(t, (robot.leg_length_m - tr["leg_compression_m"][:, _REAR_I]) * MM, label="rear leg")
    ax.plot(t, (robot.leg_length_m - tr["leg_compression_m"][:, _FRONT_I]) * MM, "--", label="front leg")
    drawn = _mark_takeoff(ax, result.metrics)
    ax.set(xlabel="time (s)", ylabel="leg length, hip to wheel centre (mm)",
           title=_title("Leg lengths", result, robot.name, preset))
    _finish(ax)
    return set_caption(fig, f"Leg length (free length minus spring compression), rear and front ({PAIR_NOTE})."
                            + _takeoff_note(drawn))


def rear_force_impulse_figure(result, *, robot_name: str | None = None, preset: str | None = None) -> "Figure":
    """The rear wheel's vertical force and its running impulse, one panel each (no second y-axis)."""
    tr = _trace_of(result)
    t = tr.time_s
    force = tr["wheel_normal_force_n"][:, _REAR_I]
    impulse = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(t))])
    fig, (ax_f, ax_i) = new_figure(2, 1, size=(7.0, 5.5), sharex=True)
    ax_f.plot(t, force, label="vertical force, rear left wheel")
    ax_f.set(ylabel="vertical force (N)",
             title=_title("Vertical force and impulse, rear leg", result, robot_name, preset))
    ax_i.plot(t, impulse, "C1", label="impulse (running integral of the force)")
    ax_i.set(xlabel="time (s)", ylabel="impulse (N s)")
    drawn = False
    for ax in (ax_f, ax_i):
        drawn = _mark_takeoff(ax, result.metrics)
        _finish(ax)
    return set_caption(fig, "Ground's vertical force on the rear-left wheel (top) and its time integral (bottom; "
                            "the right wheel's is the same)." + _takeoff_note(drawn))


def wheel_paths_figure(result, robot, *, preset: str | None = None) -> "Figure":
    """Side view: the lowest point of the front and rear wheels and the centre of gravity, in mm."""
    tr = _trace_of(result)
    r = robot.wheel_radius_m
    fig, ax = new_figure(size=(8.0, 3.8))
    for i, label, style in ((_FRONT_I, "front wheel, lowest point", "-"), (_REAR_I, "rear wheel, lowest point", "--")):
        z = tr[f"wheel_z_m_{LEGS[i]}"] - r
        ax.plot(tr[f"wheel_x_m_{LEGS[i]}"] * MM, (z - z[0]) * MM, style, label=label)
    cg_z = tr["cg_z_m"]
    ax.plot(tr["cg_x_m"] * MM, (cg_z - cg_z[0]) * MM, "-.", color="C2", label="centre of gravity (rise)")
    h = result.jump_height_m
    if h > 0:
        ax.axhline(h * MM, color="k", ls=":", lw=1, label=f"cleared {h * MM:.0f} mm")
    ax.set(xlabel="forward position x (mm)", ylabel="height above start (mm)",
           title=_title("Wheel and CG paths (side view)", result, robot.name, preset))
    _finish(ax)
    cleared = "dotted: the height cleared." if h > 0 else "No height cleared (no crossing line)."
    return set_caption(fig, f"Side view of the jump: the lowest points of the front and rear wheels ({PAIR_NOTE}) and "
                            f"the CG's rise, each from its height at the start; {cleared}")


def battery_currents_figure(result, *, robot_name: str | None = None, preset: str | None = None) -> "Figure":
    """Battery voltage, the four hip currents and the four wheel currents, one panel each."""
    tr = _trace_of(result)
    t = tr.time_s
    fig, (ax_v, ax_h, ax_w) = new_figure(3, 1, size=(7.0, 8.0), sharex=True)
    ax_v.plot(t, tr["battery_voltage_v"], "k", label="battery voltage")
    ax_v.set(ylabel="battery voltage (V)", title=_title("Battery and motor currents", result, robot_name, preset))
    _four_legs(ax_h, t, tr["hip_current_a"], "hip")
    ax_h.set(ylabel="hip motor current (A)")
    _four_legs(ax_w, t, tr["wheel_current_a"], "wheel")
    ax_w.set(xlabel="time (s)", ylabel="wheel motor current (A)")
    drawn = False
    for ax in (ax_v, ax_h, ax_w):
        drawn = _mark_takeoff(ax, result.metrics)
        _finish(ax, legend_size=7, ncol=2)
    return set_caption(fig, "Battery voltage (top), hip (middle) and wheel (bottom) motor currents of all four legs; "
                            "left legs wide pale bands, right legs thin dashed/dotted lines (a line inside its band: equal currents)."
                            + _takeoff_note(drawn, "dotted grey"))


def jump_figure_set(result, robot, *, preset: str | None = None) -> dict[str, "Figure"]:
    """Every jump figure by file name (:data:`JUMP_FILES`), each titled with the robot's name and ``preset``
    (default: the jump-parameter preset equal to the result's parameters, else "own parameters")."""
    _trace_of(result)
    named = {"robot_name": robot.name, "preset": preset}
    return {"hip_angles.png": hip_angles_figure(result, **named), "wheel_speeds.png": wheel_speeds_figure(result, **named),
            "leg_length.png": leg_length_figure(result, robot, preset=preset),
            "rear_force_impulse.png": rear_force_impulse_figure(result, **named),
            "wheel_paths.png": wheel_paths_figure(result, robot, preset=preset),
            "battery_currents.png": battery_currents_figure(result, **named)}


def jump_figures(result, out_dir: str | Path, robot, *, preset: str | None = None) -> list[WrittenFile]:
    """Write the jump figures as PNGs into ``out_dir``; returns each file with its caption."""
    out = Path(out_dir)
    return [save_figure(fig, out / name) for name, fig in jump_figure_set(result, robot, preset=preset).items()]


def desired_profile_figure(profile, title: str = "Desired profiles") -> "Figure":
    """Desired hip angles and wheel speeds of a behaviour (Figures 5.1/5.2, 5.4/5.5 reconstructed)."""
    fig, (ax_h, ax_w) = new_figure(2, 1, size=(7.0, 6.0), sharex=True)
    t = profile.time_s
    ax_h.plot(t, profile.hip_angle_rad[:, 0], label="front hips")
    ax_h.plot(t, profile.hip_angle_rad[:, 2], "--", label="rear hips")
    ax_h.set(ylabel="desired hip angle (rad)", title=title)
    speed = profile.wheel_speed_rad_s.copy()
    speed[profile.wheel_enabled < 0.5] = np.nan
    ax_w.plot(t, speed[:, 0], label="front wheels (gap: spinning freely)")
    ax_w.plot(t, speed[:, 2], "--", label="rear wheels")
    ax_w.set(xlabel="time (s)", ylabel="desired wheel speed (rad/s)")
    for ax in (ax_h, ax_w):
        _finish(ax)
    return set_caption(fig, "Desired hip angles (top) and wheel speeds (bottom) of the profile, front solid and rear "
                            "dashed (left and right legs alike); a gap: the wheel's drive is off and it spins freely.")


def profile_figure(profile, path: str | Path, title: str = "Desired profiles") -> WrittenFile:
    """Write :func:`desired_profile_figure` to ``path``."""
    return save_figure(desired_profile_figure(profile, title), path)


_STANDUP = (("hip_angle_rad", "hip angle (rad)", "standup_hip_angles.png", "Hip angles"),
            ("hip_torque_nm", "hip torque (N m)", "standup_hip_torques.png", "Hip torques"))


def standup_figure(result, column: str, *, robot_name: str | None = None) -> "Figure":
    """Stand-up (thesis Figures 2.12/2.13): ``column`` (hip_angle_rad or hip_torque_nm) of front and rear,
    titled with ``robot_name``."""
    ylabel, title = {c: (y, ti) for c, y, _, ti in _STANDUP}[column]
    tr = result.trace
    fig, ax = new_figure()
    ax.plot(tr.time_s, tr[column][:, 0], label="front actual")
    ax.plot(tr.time_s, tr[column][:, 2], label="rear actual")
    desired = column == "hip_angle_rad"
    if desired:
        ax.plot(tr.time_s, tr["hip_desired_rad"][:, 0], "--", color="C0", label="front desired")
        ax.plot(tr.time_s, tr["hip_desired_rad"][:, 2], "--", color="C1", label="rear desired")
    ax.set(xlabel="time (s)", ylabel=ylabel,
           title=titled(f"Stand-up: {title.lower()} (Figures 2.12/2.13)", robot_name, "stand-up"))
    _finish(ax)
    what = "actual (solid) and desired (dashed)" if desired else "actual"
    return set_caption(fig, f"Stand-up from lying on the belly: {title.lower()}, {what}, front and rear ({PAIR_NOTE}).")


def standup_figures(result, out_dir: str | Path, *, robot_name: str | None = None) -> list[WrittenFile]:
    """Write the stand-up's hip angle and torque figures into ``out_dir``."""
    out = Path(out_dir)
    return [save_figure(standup_figure(result, column, robot_name=robot_name), out / name)
            for column, _, name, _ in _STANDUP]

