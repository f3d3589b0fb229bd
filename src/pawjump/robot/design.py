"""Design variables of a wheeled-leg quadruped (thesis section 6.3, Table 6.3) and the scaled RobotSpec they give.

The four design variables change a base robot (PAW by default, any ``RobotSpec``):

==== ===================== ===== =================================================================
name Table 6.3 quantity    unit  what :func:`robot_for_design` changes
==== ===================== ===== =================================================================
d    hip to ground dist.   m     ``leg_length_m`` (leg fully extended); travel, wheel, leg mass kept
l    hip to hip distance   m     ``hip_separation_m`` and ``body_length_m`` by the same factor l/l0
k    leg spring stiffness  N/m   ``leg_stiffness_n_m``
m    body mass             kg    ``body_mass_kg`` and the body inertia (below); legs unchanged
==== ===================== ===== =================================================================

Inertia: the body keeps its mass distribution, so every axis scales with the mass, and the share of
an axis's inertia that comes from the body's extent along its length scales with the length squared.
With s = l / l0 (the chassis stretched along x, width w and height h kept) and the box split of
PAW's measured values (f = L0^2 / (L0^2 + c^2), c the other dimension across that axis)::

    I_roll  = (m / m0) I_roll0                          (y, z extents unchanged)
    I_pitch = (m / m0) I_pitch0 (1 + f_p (s^2 - 1)),  f_p = L0^2 / (L0^2 + h^2)
    I_yaw   = (m / m0) I_yaw0   (1 + f_y (s^2 - 1)),  f_y = L0^2 / (L0^2 + w^2)

At the base design (s = 1, m = m0) this is the base inertia bit for bit, and the robot itself is
returned, so the model and its trace are identical.

The objective that searches them (jump parameters plus design) is
:class:`pawjump.optimize.objectives.DesignObjective`; the run's plan is in ``pawjump.optimize.plan``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from pawjump.parameters import PARAMETER_NAMES, Parameter
from pawjump.robot.spec import RobotSpec, RobotSpecError

GRAVITY_M_S2 = 9.81


class DesignError(RobotSpecError):
    """A design cannot be built; the message names the design variable and the limit it breaks."""


DesignVariable = Parameter   # a design variable is the one parameter type (name kept for the API)
_DESIGN_SOURCE = "Table 6.3 (the quantity); bounds: factors of the base robot's value spanning PAW-like robots"


def _design(name: str, unit: str, description: str, robot_field: str, lower_factor: float,
            upper_factor: float) -> Parameter:
    """One Table 6.3 variable (``description`` is its quantity there): the robot field it sets and its
    default bounds as factors of the base robot's value (the default: the base value, factor 1)."""
    return Parameter(name, unit, lower_factor, upper_factor, 1.0, description, _DESIGN_SOURCE,
                     relative_to=robot_field)


# Table 6.3 gives no bounds. The defaults span PAW-like robots: legs 0.7-1.6x (0.15-0.34 m on PAW; the
# thesis's best jumps favoured longer legs), hip separation 0.6-1.5x (0.19-0.48 m), springs 0.5-2.4x
# (2100-10100 N/m; the soft end still leaves half the travel at rest) and body mass 0.5-1.6x (7.9-25 kg).
DESIGN_VARIABLES: tuple[Parameter, ...] = (
    _design("d", "m", "hip to ground distance", "leg_length_m", 0.7, 1.6),
    _design("l", "m", "hip to hip distance", "hip_separation_m", 0.6, 1.5),
    _design("k", "N/m", "leg spring stiffness", "leg_stiffness_n_m", 0.5, 2.4),
    _design("m", "kg", "body mass", "body_mass_kg", 0.5, 1.6),
)
DESIGN_NAMES: tuple[str, ...] = tuple(v.name for v in DESIGN_VARIABLES)
DESIGN_BY_NAME: dict[str, Parameter] = {v.name: v for v in DESIGN_VARIABLES}
ALL_NAMES: tuple[str, ...] = (*PARAMETER_NAMES, *DESIGN_NAMES)   # the twelve variables of a design individual


def design_of(robot: RobotSpec) -> dict[str, float]:
    """The robot's own d, l, k, m."""
    return {v.name: float(getattr(robot, v.relative_to)) for v in DESIGN_VARIABLES}


def design_bounds(robot: RobotSpec) -> dict[str, tuple[float, float]]:
    """Default search bounds of d, l, k, m around ``robot`` (its values times the factors above)."""
    base = design_of(robot)
    return {v.name: (v.lower * base[v.name], v.upper * base[v.name]) for v in DESIGN_VARIABLES}


def _length_share(length_m: float, across_m: float) -> float:
    """Share of a box's inertia about an axis that comes from its length (box formula)."""
    return length_m ** 2 / (length_m ** 2 + across_m ** 2)


def scaled_body_inertia(base: RobotSpec, *, length_scale: float, mass_kg: float) -> tuple[float, float, float]:
    """[roll, pitch, yaw] inertia of ``base``'s body stretched by ``length_scale`` along x with ``mass_kg``."""
    roll0, pitch0, yaw0 = base.body_inertia_kg_m2
    mass_ratio = mass_kg / base.body_mass_kg
    grow = length_scale ** 2 - 1.0
    width_m = 0.5 * (base.body_front_width_m + base.body_rear_width_m)
    f_pitch = _length_share(base.body_length_m, base.body_height_m)
    f_yaw = _length_share(base.body_length_m, width_m)
    return (mass_ratio * roll0, mass_ratio * pitch0 * (1.0 + f_pitch * grow), mass_ratio * yaw0 * (1.0 + f_yaw * grow))


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise DesignError(f"{name}: expected a finite number, got {value!r}")
    if value <= 0:
        raise DesignError(f"{name}: {DESIGN_BY_NAME[name].description} must be positive, got {value:g} "
                          f"{DESIGN_BY_NAME[name].unit}")
    return float(value)


def _check_leg(robot: RobotSpec, d_m: float) -> None:
    shortest = robot.wheel_radius_m + robot.leg_travel_m
    if d_m <= shortest:
        raise DesignError(f"d: leg length {d_m:.4g} m must exceed wheel_radius_m + leg_travel_m = {shortest:.4g} m "
                          f"(the wheel would reach the hip at full compression)")


def _check_separation(robot: RobotSpec, l_m: float) -> None:
    if l_m <= 2.0 * robot.wheel_radius_m:
        raise DesignError(f"l: hip separation {l_m:.4g} m must exceed two wheel radii = {2 * robot.wheel_radius_m:.4g} m "
                          f"(front and rear wheels would overlap)")


def _check_spring(robot: RobotSpec, k_n_m: float, body_mass_kg: float) -> None:
    weight_per_leg_n = (body_mass_kg + 4.0 * robot.leg_mass_kg) * GRAVITY_M_S2 / 4.0
    sag_m = weight_per_leg_n / k_n_m
    if sag_m >= robot.leg_travel_m:
        raise DesignError(f"k: {k_n_m:.4g} N/m lets the springs bottom out at rest (static sag {sag_m:.4g} m >= "
                          f"leg_travel_m {robot.leg_travel_m:.4g} m); needs k > {weight_per_leg_n / robot.leg_travel_m:.4g} N/m")


def robot_for_design(base: RobotSpec, *, d: float | None = None, l: float | None = None, k: float | None = None,
                     m: float | None = None) -> RobotSpec:
    """``base`` with the given design variables (None keeps the base value); DesignError if unbuildable.

    The base design itself returns ``base`` unchanged (same model, identical trace).
    """
    now = design_of(base)
    given = {name: _number(name, value) for name, value in (("d", d), ("l", l), ("k", k), ("m", m)) if value is not None}
    target = {**now, **given}
    _check_leg(base, target["d"])
    _check_separation(base, target["l"])
    _check_spring(base, target["k"], target["m"])
    changes: dict[str, Any] = {}
    if target["d"] != now["d"]:
        changes["leg_length_m"] = target["d"]
    if target["k"] != now["k"]:
        changes["leg_stiffness_n_m"] = target["k"]
    if target["l"] != now["l"] or target["m"] != now["m"]:
        scale = target["l"] / now["l"]
        changes.update(hip_separation_m=target["l"], body_length_m=base.body_length_m * scale, body_mass_kg=target["m"],
                       body_inertia_kg_m2=scaled_body_inertia(base, length_scale=scale, mass_kg=target["m"]))
    if not changes:
        return base
    try:
        return base.replace(**changes)
    except RobotSpecError as exc:
        raise DesignError(f"design {_describe(target)}: {exc}") from exc


def _describe(design: Mapping[str, float]) -> str:
    return ", ".join(f"{n}={design[n]:.4g}" for n in DESIGN_NAMES if n in design)
