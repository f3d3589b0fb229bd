"""Outcome metrics of a run in a scene (`pawjump.plant.scene`): steps climbed, obstacles cleared, the
landing on the target face, the landing impact, the final speed and body contact. Pure functions of the
trace, the robot's geometry and the scene.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from pawjump.metrics.flight import touchdown_index
from pawjump.plant.stoprule import CONTACT_FORCE_N
from pawjump.plant.trace import C_W_POS, Trace
from pawjump.robot.spec import RobotSpec

if TYPE_CHECKING:   # only a type: the metrics need no MuJoCo
    from pawjump.plant.scene import Scene

BODY_CONTACT_RULES = ("none", "rear")   # --allow-body-contact: none (any body contact is a strike) or rear
BODY_CONTACT_BAND_M = 0.005   # the chassis touches where its underside is this close to its lowest point
ON_FACE_BAND_M = 0.005        # a wheel stands on a face when its lowest point is this close to the face
UPRIGHT_MAX_TILT_RAD = math.radians(30.0)   # upright: the body's z axis within this of vertical
FINAL_SPEED_WINDOW_S = 0.1    # final speed: mean forward CG speed over the run's last 0.1 s
LANDED_WINDOW_S = 0.1         # landed_on_step: the wheels rest on the face through the run's last 0.1 s
CHASSIS_SAMPLES = 41          # points along the chassis underside tested for contact


def chassis_underside_m(trace: Trace, robot: RobotSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, x, z): points along the chassis's bottom edge in the side view, ``s`` (m, CHASSIS_SAMPLES,) from
    the body centre along the body (negative: rear), ``x`` and ``z`` (n, CHASSIS_SAMPLES) in the world;
    from the logged body centre and pitch and the robot's body length and height."""
    s = np.linspace(-robot.body_length_m / 2, robot.body_length_m / 2, CHASSIS_SAMPLES)
    pitch = trace["body_pitch_rad"][:, None]
    half_h = robot.body_height_m / 2
    x = trace["body_x_m"][:, None] + s * np.cos(pitch) + half_h * np.sin(pitch)
    z = trace["body_z_m"][:, None] + s * np.sin(pitch) - half_h * np.cos(pitch)
    return s, x, z


def body_contact_allowed(trace: Trace, robot: RobotSpec, rule: str, scene: "Scene | None" = None) -> np.ndarray:
    """(n,) True where the body's contact is allowed under ``rule``.

    "none": never (the thesis's rule: any body contact is a strike). "rear": the thesis's Figure 6.9
    behaviour, resting on the rear of the body while the front kicks: allowed where the part of the
    underside touching the ground (within BODY_CONTACT_BAND_M of its lowest clearance above the ground
    under it, the scene's boxes included) lies wholly in the rear half of the chassis.
    """
    if rule not in BODY_CONTACT_RULES:
        raise ValueError(f"allow_body_contact: must be one of {', '.join(BODY_CONTACT_RULES)}, got {rule!r}")
    n = len(trace.time_s)
    if rule == "none":
        return np.zeros(n, dtype=bool)
    s, x, z = chassis_underside_m(trace, robot)
    ground = scene.ground_height_m(x) if scene is not None else np.zeros_like(x)
    clearance = z - ground
    touching = clearance <= clearance.min(axis=1, keepdims=True) + BODY_CONTACT_BAND_M
    return ~np.any(touching & (s >= 0.0), axis=1)


def _wheel_low_points(trace: Trace, robot: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) of each wheel's centre x and lowest point z, (n, 4) in LEGS order, world frame (m)."""
    wx, wz = trace.data[:, C_W_POS::3][:, :4], trace.data[:, C_W_POS + 2::3][:, :4]
    return wx, wz - robot.wheel_radius_m


def on_face(wheel_x: np.ndarray, wheel_low: np.ndarray, x_min_m: float, x_max_m: float, top_m: float) -> np.ndarray:
    """Where each wheel stands on a horizontal face from x_min_m to x_max_m at height top_m (m): its centre
    above the face and its lowest point within ON_FACE_BAND_M of it."""
    return (wheel_x >= x_min_m) & (wheel_x <= x_max_m) & (np.abs(wheel_low - top_m) <= ON_FACE_BAND_M)


def upright(trace: Trace, index: int = -1) -> bool:
    """The body's z axis within UPRIGHT_MAX_TILT_RAD of vertical at sample ``index``."""
    return bool(trace["body_up_z"][index] >= math.cos(UPRIGHT_MAX_TILT_RAD))


def target_face(scene: "Scene") -> tuple[float, float, float] | None:
    """(x_min, x_max, top) of the face a run in ``scene`` is meant to end on: the top of the box or of the
    last stair, or the floor past a drop's platform; None on open ground."""
    if scene.kind in ("box", "stairs"):
        top = max(scene.boxes_ahead, key=lambda b: b.top_m)
        return top.x_min_m, top.x_max_m, top.top_m
    if scene.kind == "drop":
        return scene.boxes[0].x_max_m, math.inf, 0.0
    return None


def landed_on_step(trace: Trace, robot: RobotSpec, scene: "Scene") -> bool | None:
    """All four wheels on the scene's target face (`target_face`) and the body upright at the end of the
    run; None on open ground.

    On the face: through the run's last LANDED_WINDOW_S every wheel's centre is over the face and its
    lowest point never below the face (less ON_FACE_BAND_M), and each wheel touches the face (lowest point
    within ON_FACE_BAND_M of it) at some sample of that window (a tyre bouncing on the top is on it).
    """
    face = target_face(scene)
    if face is None:
        return None
    x_min, x_max, top = face
    wx, low = _wheel_low_points(trace, robot)
    t = trace.time_s
    k = min(int(np.searchsorted(t, t[-1] - LANDED_WINDOW_S)), len(t) - 1)
    wx, low = wx[k:], low[k:]
    over = np.all((wx >= x_min) & (wx <= x_max) & (low >= top - ON_FACE_BAND_M), axis=0)
    touched = np.any(on_face(wx, low, x_min, x_max, top), axis=0)
    return bool(over.all() and touched.all() and upright(trace))


def obstacle_cleared(trace: Trace, robot: RobotSpec, scene: "Scene", failed: bool) -> bool | None:
    """The run got past the scene's first edge without failing: at the end every wheel is beyond the first
    step's near face and at or above its top (less 1 cm), or, for a drop, beyond the platform's edge;
    None on open ground."""
    edge = scene.first_edge_m
    if edge is None:
        return None
    wx, low = _wheel_low_points(trace, robot)
    past = wx[-1] > edge
    if scene.kind != "drop":
        past &= low[-1] > scene.boxes_ahead[0].top_m - 0.01
    return bool(past.all() and not failed)


def steps_climbed(trace: Trace, robot: RobotSpec, scene: "Scene") -> int:
    """How many of the scene's steps ahead all four wheels stood on (or above) at once at some sample: the
    count of steps k for which, at some sample, every wheel is on a face at least as high as step k."""
    wx, low = _wheel_low_points(trace, robot)
    ground = scene.ground_height_m(wx)
    standing = np.abs(low - ground) <= ON_FACE_BAND_M
    count = 0
    for step in scene.boxes_ahead:
        on_or_above = standing & (wx >= step.x_min_m) & (ground >= step.top_m - 1e-9)
        if not np.any(on_or_above.all(axis=1)):
            break
        count += 1
    return count


def wheel_off_face_contact_s(trace: Trace, robot: RobotSpec, scene: "Scene") -> float:
    """Time (s) some wheel touches the ground (normal force at least CONTACT_FORCE_N) with its lowest point
    off every horizontal face under it (more than ON_FACE_BAND_M from the ground height at its centre's x):
    a tyre against a box's vertical face or on its edge (e.g. climbing the face by friction), not over it."""
    wx, low = _wheel_low_points(trace, robot)
    touching = trace["wheel_normal_force_n"] >= CONTACT_FORCE_N
    off_face = np.abs(low - scene.ground_height_m(wx)) > ON_FACE_BAND_M
    dt = float(np.median(np.diff(trace.time_s))) if len(trace.time_s) > 1 else 0.0
    return float(np.any(touching & off_face, axis=1).sum() * dt)


def final_speed_m_s(trace: Trace) -> float:
    """Mean forward (x) CG speed over the run's last FINAL_SPEED_WINDOW_S (m/s)."""
    t, x = trace.time_s, trace["cg_x_m"]
    k = int(np.searchsorted(t, t[-1] - FINAL_SPEED_WINDOW_S))
    k = min(k, len(t) - 2)
    return float((x[-1] - x[k]) / (t[-1] - t[k]))


def max_landing_impact_n(wheel_touch_n: np.ndarray, airborne_index: int | None) -> float | None:
    """Peak normal wheel force (N, any wheel; vertical on the horizontal faces of a scene) from the
    touchdown after ``airborne_index`` (e.g. the takeoff) to the end; None without a touchdown."""
    if airborne_index is None:
        return None
    k = touchdown_index(wheel_touch_n, airborne_index)
    return None if k is None else float(wheel_touch_n[k:].max())


def outcome_metrics(trace: Trace, robot: RobotSpec, scene: "Scene", failed: bool,
                    airborne_index: int | None) -> dict[str, Any]:
    """The outcome of a run in a scene: obstacle_cleared, landed_on_step, steps_climbed (box and stairs),
    final_speed_m_s and max_landing_impact_n (after the touchdown that follows ``airborne_index``)."""
    out: dict[str, Any] = {
        "scene": scene.kind,
        "obstacle_cleared": obstacle_cleared(trace, robot, scene, failed),
        "landed_on_step": landed_on_step(trace, robot, scene),
        "final_speed_m_s": final_speed_m_s(trace),
        "max_landing_impact_n": max_landing_impact_n(trace["wheel_normal_force_n"], airborne_index),
        "upright_at_end": upright(trace),
        "wheel_off_face_contact_s": wheel_off_face_contact_s(trace, robot, scene),
    }
    if scene.kind in ("box", "stairs"):
        out["steps_climbed"] = steps_climbed(trace, robot, scene)
    return out
