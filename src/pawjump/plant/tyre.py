"""Tyre-floor friction: a regularised Coulomb law applied by pawjump, not by MuJoCo's contact solver.

Why: MuJoCo's convex soft contact, when a tyre skids fast (the braked rear wheels slide at 3-6 m/s
after t_w), produces a normal force that grows with the slip speed and lifts the light spring carriage
off the floor (the relaxation's "normal separation" during sliding, of order mu * slip speed). The
carriage lands, is lifted again, and the rear tyres chatter between 0 and ~180 N every few steps, with
a cycle that scales with the time step (docs/calibration.md). With the tyre-floor contacts frictionless
in MuJoCo (condim 1: only the normal force, solved implicitly as before) and the friction applied here,
the normal force is the contact's alone and a skid is a Coulomb skid.

The law, per wheel on the floor (the floor's normal is +z): F_t = -mu N v_s / max(|v_s|, v_reg), with
N the tyre's normal force of the previous step (the touch sensor), v_s the horizontal slip velocity of
the contact point (the tyre's lowest point) and v_reg the regularisation speed. Below v_reg the tyre
grips like a stiff viscous contact (creep v_s = F v_reg / (mu N), as a real tyre's slip stiffness); at
and above it the force is mu N against the slip. The law is explicit, so v_reg has a floor that keeps it
stable: v_reg >= 1.2 dt mu N / m_t, with m_t = I_wheel / r^2 the tyre's tangential inertia (a step never
reverses the slip). Optionally (``tyre_sliding_friction_ratio`` < 1) mu follows a slip curve: the peak
``friction`` up to v_reg, falling exponentially over ``tyre_sliding_speed_m_s`` towards ratio x peak when
the tyre slides fast (`slip_friction`); ratio 1, the default, is the constant law. The slip velocity is taken from the current velocities (mj_comVel after the
step), so the law has no delay; N is the previous step's. The law acts on the box tops of a scene too
(`pawjump.plant.scene`: their contacts are frictionless in MuJoCo, condim 1, like the floor's): the surface
under a wheel is the highest top spanning its centre's x, else the floor. A tyre on a box's corner or
against its face (its lowest point more than FLOOR_BAND_M below the top it is over, or a floor tyre
against a face) gets no friction: only the contact's normal force acts there.
"""

from __future__ import annotations

import math

import numpy as np
from pawjump.plant.jit import njit

from pawjump.robot.spec import RobotSpec


FLOOR_BAND_M = 0.004   # the explicit law acts while the tyre's lowest point is within this of the floor
STABILITY_FACTOR = 1.2  # v_reg >= this x dt mu N r^2 / I: one step removes at most 1/1.2 of the slip
TYRE_CONSTANT_NAMES: tuple[str, ...] = ("dt", "friction", "radius", "wheel_inertia", "v_reg_min", "sliding_ratio",
                                        "sliding_speed")
N_TYRE_CONSTANTS = len(TYRE_CONSTANT_NAMES)


def tyre_constants(robot: RobotSpec, dt_s: float, wheel_axle_inertia_kg_m2: float,
                   tops: np.ndarray | None = None) -> np.ndarray:
    """Constants for ``apply_tyre_friction``: TYRE_CONSTANT_NAMES in order, then the number of box tops the
    law also acts on and each top's (x_min, x_max, height) in m (``tops``, (k, 3); none: the floor only)."""
    values = {"dt": dt_s, "friction": robot.friction, "radius": robot.wheel_radius_m,
              "wheel_inertia": wheel_axle_inertia_kg_m2, "v_reg_min": robot.tyre_slip_velocity_m_s,
              "sliding_ratio": robot.tyre_sliding_friction_ratio, "sliding_speed": robot.tyre_sliding_speed_m_s}
    tops = np.zeros((0, 3)) if tops is None else np.asarray(tops, dtype=np.float64).reshape(-1, 3)
    return np.concatenate([[values[n] for n in TYRE_CONSTANT_NAMES], [len(tops)], tops.ravel()]).astype(np.float64)


@njit(cache=True, nogil=True)
def ground_under_m(x_m: float, tc) -> float:
    """Height (m) of the surface the law acts on under ``x_m``: the highest box top of ``tc`` spanning it,
    else the floor (0)."""
    n = int(tc[N_TYRE_CONSTANTS])
    height = 0.0
    for i in range(n):
        base = N_TYRE_CONSTANTS + 1 + 3 * i
        if tc[base] <= x_m <= tc[base + 1] and tc[base + 2] > height:
            height = tc[base + 2]
    return height


@njit(cache=True, nogil=True)
def regularised_coulomb(slip_x: float, slip_y: float, normal_n: float, mu: float, v_reg: float):
    """Friction force (fx, fy) against a horizontal slip velocity: -mu N v / max(|v|, v_reg)."""
    speed = math.sqrt(slip_x * slip_x + slip_y * slip_y)
    scale = -mu * normal_n / max(speed, v_reg)
    return scale * slip_x, scale * slip_y


@njit(cache=True, nogil=True)
def slip_friction(speed_m_s: float, mu_peak: float, v_reg: float, sliding_ratio: float, sliding_speed_m_s: float) -> float:
    """Friction coefficient of a tyre slipping at ``speed_m_s``: the peak ``mu_peak`` up to the grip speed
    v_reg, falling exponentially over ``sliding_speed_m_s`` towards ``sliding_ratio`` x mu_peak beyond it
    (a rubber tyre's slip curve: peak grip near 10-20 % slip, lower when sliding). Ratio 1 returns mu_peak."""
    excess = max(speed_m_s - v_reg, 0.0)
    return mu_peak * (sliding_ratio + (1.0 - sliding_ratio) * math.exp(-excess / sliding_speed_m_s))


@njit(cache=True, nogil=True)
def stable_regularisation_m_s(normal_n: float, mu: float, dt_s: float, radius_m: float, inertia_kg_m2: float,
                              floor_m_s: float) -> float:
    """v_reg for a normal force: at least dt mu N r^2 / I (an explicit step cannot reverse the slip)."""
    return max(floor_m_s, STABILITY_FACTOR * dt_s * mu * normal_n * radius_m * radius_m / inertia_kg_m2)


@njit(cache=True, nogil=True)
def apply_tyre_friction(xpos, cvel, subtree_com, sensordata, xfrc, wheel_body, touch_adr, root_body, tc):
    """Set xfrc_applied of the four wheel bodies to the tyre-floor friction (force at the contact point,
    expressed at the wheel centre: the wheel body's origin and centre of mass).

    cvel rows are [angular (3), linear (3)] in the world frame, the linear part at subtree_com[root].
    """
    dt, mu, r, inertia, v_min, ratio, v_slide = tc[0], tc[1], tc[2], tc[3], tc[4], tc[5], tc[6]
    cx, cy, cz = subtree_com[root_body, 0], subtree_com[root_body, 1], subtree_com[root_body, 2]
    for j in range(4):
        b = wheel_body[j]
        for a in range(6):
            xfrc[b, a] = 0.0
        normal = sensordata[touch_adr[j]]
        if normal <= 0.0:
            continue   # in the air: no surface to look up
        ground = ground_under_m(xpos[b, 0], tc)
        above = xpos[b, 2] - r - ground   # the tyre's lowest point above the surface under its centre
        if above > FLOOR_BAND_M or (ground > 0.0 and above < -FLOOR_BAND_M):
            continue   # off the ground, or on a box's corner or face (MuJoCo's contact there)
        # contact point p = wheel centre - r z (on the floor or a box top); its velocity v = v_c + w x (p - c)
        px, py, pz = xpos[b, 0] - cx, xpos[b, 1] - cy, xpos[b, 2] - r - cz
        wx, wy, wz = cvel[b, 0], cvel[b, 1], cvel[b, 2]
        vx = cvel[b, 3] + wy * pz - wz * py
        vy = cvel[b, 4] + wz * px - wx * pz
        v_reg = stable_regularisation_m_s(normal, mu, dt, r, inertia, v_min)
        mu_slip = mu if ratio == 1.0 else slip_friction(math.sqrt(vx * vx + vy * vy), mu, v_reg, ratio, v_slide)
        fx, fy = regularised_coulomb(vx, vy, normal, mu_slip, v_reg)
        xfrc[b, 0] = fx
        xfrc[b, 1] = fy
        # torque about the wheel centre of a force at (0, 0, -r) from it: (-r z) x (fx, fy, 0)
        xfrc[b, 3] = r * fy
        xfrc[b, 4] = -r * fx
