"""Closed-form dynamics of the simple PAW model (thesis eqs. 4.2-4.10) and a Newton-Euler reference.

Toe pinned at the origin, x forward, y up. gamma: body angle (nose up positive). theta: hip angle from
the body's forward axis to the leg, prescribed as theta = theta0 + thetadot0 t. The leg points from the
hip to the toe at psi = gamma - theta; the hip is the body's rear end and the CG lies l/2 ahead of it:

    x = (l/2) cos(gamma) - d cos(theta - gamma),   y = (l/2) sin(gamma) + d sin(theta - gamma).

Lagrange's equations in q = (gamma, d), divided by m, read M(q, t) q'' = f(q, q', t) with

    M = [[d^2 - l d cos(theta) + l^2/4 + I/m, (l/2) sin(theta)],
         [(l/2) sin(theta),                   1               ]]

and f from the sympy derivation in :mod:`pawjump.simple.derivation` (written out in
docs/simple_model.md). Every function here is a closed-form expression; ``xp`` is the math namespace
(``math`` for the scalar solver hot path, ``numpy`` for arrays over a trajectory).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from pawjump.simple.params import SimpleParams


class StanceTerms(NamedTuple):
    """Accelerations and forces at one instant (or arrays of instants) of the stance.

    gamma_ddot [rad/s^2], d_ddot [m/s^2], x_ddot / y_ddot: CG acceleration [m/s^2], normal_force_n and
    friction_force_n: ground force on the toe (y and x) [N], hip_torque_nm: motor torque on the leg in
    the sense of increasing theta [N m], spring_force_n: leg compression force [N].
    """

    gamma_ddot: object
    d_ddot: object
    x_ddot: object
    y_ddot: object
    normal_force_n: object
    friction_force_n: object
    hip_torque_nm: object
    spring_force_n: object


def spring_force_n(d: object, params: SimpleParams) -> object:
    """Leg spring compression force k (d_e - d) while d < d_e, zero beyond [N]."""
    return params.k * (params.d_e - d) * (d < params.d_e)


def stance_terms(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params: SimpleParams, xp=math) -> StanceTerms:
    """Solve M q'' = f in closed form and derive the CG acceleration, ground force and hip torque.

    Scalars with ``xp=math``; equal-shaped arrays with ``xp=numpy``. t [s], angles [rad], d [m].
    """
    l, m, I, g = params.l, params.m, params.I, params.g
    theta = theta0 + thetadot0 * t
    w = gamma_dot - thetadot0  # leg direction rate psi' [rad/s]
    c_th, s_th = xp.cos(theta), xp.sin(theta)
    c_psi, s_psi = xp.cos(gamma - theta), xp.sin(gamma - theta)
    c_g, s_g = xp.cos(gamma), xp.sin(gamma)
    spring = spring_force_n(d, params)

    a11 = d * d - l * d * c_th + 0.25 * l * l + I / m
    a12 = 0.5 * l * s_th
    f1 = (
        0.5 * l * d * thetadot0 * thetadot0 * s_th
        + g * d * c_psi
        - 0.5 * g * l * c_g
        + d_dot * thetadot0 * (2.0 * d - l * c_th)
        + gamma_dot * (l * d_dot * c_th - 2.0 * d * d_dot - l * d * thetadot0 * s_th)
    )
    f2 = (
        d * thetadot0 * thetadot0
        - 2.0 * d * gamma_dot * thetadot0
        + gamma_dot * gamma_dot * (d - 0.5 * l * c_th)
        + spring / m
        + g * s_psi
    )
    det = a11 - a12 * a12  # = (d - l cos(theta)/2)^2 + I/m > 0
    gamma_ddot = (f1 - a12 * f2) / det
    d_ddot = (a11 * f2 - a12 * f1) / det

    x_ddot = (
        d * w * w * c_psi + 2.0 * d_dot * w * s_psi - d_ddot * c_psi
        - 0.5 * l * gamma_dot * gamma_dot * c_g + gamma_ddot * (d * s_psi - 0.5 * l * s_g)
    )
    y_ddot = (
        d * w * w * s_psi - 2.0 * d_dot * w * c_psi - d_ddot * s_psi
        - 0.5 * l * gamma_dot * gamma_dot * s_g + gamma_ddot * (0.5 * l * c_g - d * c_psi)
    )
    hip_torque = m * d * (
        g * c_psi - 2.0 * d_dot * w - 0.5 * l * gamma_dot * gamma_dot * s_th + gamma_ddot * (0.5 * l * c_th - d)
    )
    return StanceTerms(gamma_ddot, d_ddot, x_ddot, y_ddot, m * (y_ddot + g), m * x_ddot, hip_torque, spring)


def cg_position_m(t, gamma, d, theta0, thetadot0, params: SimpleParams, xp=np):
    """CG position (x, y) relative to the toe [m] (eq. 4.2)."""
    theta = theta0 + thetadot0 * t
    return (0.5 * params.l * xp.cos(gamma) - d * xp.cos(theta - gamma), 0.5 * params.l * xp.sin(gamma) + d * xp.sin(theta - gamma))


def cg_velocity_m_s(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params: SimpleParams, xp=np):
    """CG velocity (vx, vy) [m/s] (eq. 4.3)."""
    theta = theta0 + thetadot0 * t
    phi, phi_dot = theta - gamma, thetadot0 - gamma_dot
    half_l = 0.5 * params.l
    vx = -half_l * gamma_dot * xp.sin(gamma) - d_dot * xp.cos(phi) + d * phi_dot * xp.sin(phi)
    vy = half_l * gamma_dot * xp.cos(gamma) + d_dot * xp.sin(phi) + d * phi_dot * xp.cos(phi)
    return vx, vy


def body_heights_m(t, gamma, d, theta0, thetadot0, params: SimpleParams, xp=np):
    """Heights above the ground of the hip (rear end) and of the body's front end [m]."""
    hip = d * xp.sin(theta0 + thetadot0 * t - gamma)
    return hip, hip + params.l * xp.sin(gamma)


def energies_j(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params: SimpleParams, xp=np):
    """Kinetic, gravitational and spring energy (T, V_g, V_s) [J] (eq. 4.4; spring only while d < d_e)."""
    vx, vy = cg_velocity_m_s(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params, xp)
    _, y = cg_position_m(t, gamma, d, theta0, thetadot0, params, xp)
    kinetic = 0.5 * params.m * (vx * vx + vy * vy) + 0.5 * params.I * gamma_dot * gamma_dot
    compression = (params.d_e - d) * (d < params.d_e)
    return kinetic, params.m * params.g * y, 0.5 * params.k * compression * compression


def newton_euler_terms(t, gamma, gamma_dot, d, d_dot, theta0, thetadot0, params: SimpleParams) -> StanceTerms:
    """Reference: Newton-Euler for the body and the massless leg, solved as one 5x5 linear system.

    Unknowns: gamma'', d'', ground force (Fx, N) and hip torque tau. Kinematics in polar form about the
    toe; equations: m a_cg = F - m g e_y; I gamma'' = (r_hip - r_cg) x F + tau; the leg carries the
    spring force axially, F . (-e_leg) = k (d_e - d); moments on the leg about the hip, tau = d e_leg x F.
    Scalars only; slow but independent of the Lagrangian closed form.
    """
    l, m, I, g = params.l, params.m, params.I, params.g
    psi = gamma - (theta0 + thetadot0 * t)
    psi_dot = gamma_dot - thetadot0
    e_leg = np.array([math.cos(psi), math.sin(psi)])  # hip -> toe
    e_leg_perp = np.array([-math.sin(psi), math.cos(psi)])
    e_body = np.array([math.cos(gamma), math.sin(gamma)])
    e_body_perp = np.array([-math.sin(gamma), math.cos(gamma)])
    # r_hip = -d e_leg  =>  a_hip = -(d'' - d psi'^2) e_leg - (2 d' psi' + d psi'') e_leg_perp, psi'' = gamma''
    # r_cg = r_hip + (l/2) e_body  =>  a_cg = a_hip + (l/2)(gamma'' e_body_perp - gamma'^2 e_body)
    a_cg_gdd = -d * e_leg_perp + 0.5 * l * e_body_perp
    a_cg_ddd = -e_leg
    a_cg_rest = d * psi_dot**2 * e_leg - 2.0 * d_dot * psi_dot * e_leg_perp - 0.5 * l * gamma_dot**2 * e_body
    r_x, r_y = -0.5 * l * e_body  # hip relative to the CG

    # rows: x and y momentum, body moment about the CG, leg axial force, leg moment; columns: gamma'', d'', Fx, N, tau
    A = np.zeros((5, 5))
    b = np.zeros(5)
    A[0, :2] = m * a_cg_gdd[0], m * a_cg_ddd[0]
    A[0, 2] = -1.0
    b[0] = -m * a_cg_rest[0]
    A[1, :2] = m * a_cg_gdd[1], m * a_cg_ddd[1]
    A[1, 3] = -1.0
    b[1] = -m * a_cg_rest[1] - m * g
    A[2, 0] = I  # I gamma'' - (r_x N - r_y Fx) - tau = 0
    A[2, 2], A[2, 3], A[2, 4] = r_y, -r_x, -1.0
    A[3, 2], A[3, 3] = -e_leg[0], -e_leg[1]
    b[3] = float(spring_force_n(d, params))
    A[4, 2], A[4, 3], A[4, 4] = d * e_leg[1], -d * e_leg[0], 1.0  # tau - d (e_x N - e_y Fx) = 0
    gdd, ddd, fx, n, tau = np.linalg.solve(A, b)
    a_cg = a_cg_gdd * gdd + a_cg_ddd * ddd + a_cg_rest
    return StanceTerms(gdd, ddd, a_cg[0], a_cg[1], n, fx, tau, b[3])
