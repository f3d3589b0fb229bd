"""Inputs of the simple PAW model: mechanical parameters (Table 4.2) and initial conditions (Table 4.3).

SI units and radians throughout. Both records validate on construction and raise
:class:`SimpleModelError` (a ``ValueError``) naming the field and the allowed range.

These inputs are deliberately not entries of the one parameter type (`pawjump.parameters.Parameter`,
issue 21): the simple model is chapter 4's self-contained 2-DOF model, whose study varies the
dimensionless pi groups of `pawjump.simple.pi_groups` instead of searching bounded parameters, so an
input needs only an allowed range (``INPUT_RANGES``); its own error type lets the model be used and
tested alone.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Mapping

STANDARD_GRAVITY_M_S2 = 9.81


class SimpleModelError(ValueError):
    """An input of the simple model is unknown, non-finite or outside its allowed range."""


def _as_finite_float(name: str, value: object) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SimpleModelError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise SimpleModelError(f"{name}: must be finite, got {number}")
    return number


def _coerce_fields(record: object) -> None:
    for f in fields(record):  # type: ignore[arg-type]
        object.__setattr__(record, f.name, _as_finite_float(f.name, getattr(record, f.name)))


# Allowed range of every input [SI], generous around the thesis robot (Tables 4.2, 4.3, 4.7 and their
# dimensional scalings) but closed: outside them the stance is not a model of a legged robot, and
# values such as l = 1e308 or thetadot0 = 1e200 overflow the dynamics and stall the integrator.
INPUT_RANGES: dict[str, tuple[float, float, str]] = {
    "l": (1e-3, 10.0, "m"), "m": (1e-2, 1e4, "kg"), "k": (1.0, 1e7, "N/m"), "I": (1e-6, 1e4, "kg m^2"),
    "d_e": (1e-3, 10.0, "m"), "g": (0.1, 100.0, "m/s^2"),
    "theta0": (-2.0 * math.pi, 2.0 * math.pi, "rad"), "thetadot0": (-1e3, 1e3, "rad/s"),
    "gamma0": (-math.pi, math.pi, "rad"), "gammadot0": (-1e3, 1e3, "rad/s"),
    "d0": (0.0, 10.0, "m"), "d0dot": (-100.0, 100.0, "m/s"),
}


def _check_ranges(record: object) -> None:
    for f in fields(record):  # type: ignore[arg-type]
        low, high, unit = INPUT_RANGES[f.name]
        value = getattr(record, f.name)
        if not low <= value <= high:
            raise SimpleModelError(f"{f.name}: {value:g} {unit} is outside the allowed range [{low:g}, {high:g}] {unit}")


@dataclass(frozen=True)
class SimpleParams:
    """Mechanical parameters of the simple model (thesis Table 4.2).

    l: body length, hip to front end, CG at l/2 [m]; m: body mass [kg]; k: leg spring constant (both
    rear legs together) [N/m]; I: body moment of inertia about the CG [kg m^2]; d_e: extended (free)
    leg length [m]; g: gravity [m/s^2].
    """

    l: float = 0.322
    m: float = 15.7
    k: float = 8400.0
    I: float = 0.372
    d_e: float = 0.212
    g: float = STANDARD_GRAVITY_M_S2

    def __post_init__(self) -> None:
        _coerce_fields(self)
        for name in ("l", "m", "k", "I", "d_e", "g"):
            value = getattr(self, name)
            if value <= 0.0:
                raise SimpleModelError(f"{name}: must be > 0, got {value}")
        _check_ranges(self)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def replace(self, **changes: float) -> "SimpleParams":
        return SimpleParams(**{**self.as_dict(), **changes})


@dataclass(frozen=True)
class InitialConditions:
    """State of the simple model at t = 0 (thesis Table 4.3).

    theta0: hip angle from the body's forward axis to the leg [rad]; thetadot0: constant hip angular
    velocity [rad/s] (theta = theta0 + thetadot0 t); gamma0: body angle, nose up positive [rad];
    gammadot0 [rad/s]; d0: leg length, hip to toe [m]; d0dot [m/s].
    """

    theta0: float = 1.22
    thetadot0: float = 5.0
    gamma0: float = 0.087
    gammadot0: float = 0.5
    d0: float = 0.199
    d0dot: float = 0.0

    def __post_init__(self) -> None:
        _coerce_fields(self)
        if self.d0 <= 0.0:
            raise SimpleModelError(f"d0: must be > 0, got {self.d0}")
        _check_ranges(self)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def replace(self, **changes: float) -> "InitialConditions":
        return InitialConditions(**{**self.as_dict(), **changes})

    @classmethod
    def from_mapping(cls, values: Mapping[str, float]) -> "InitialConditions":
        """Build from a mapping holding exactly the six initial-condition names."""
        unknown = sorted(set(values) - set(INITIAL_CONDITION_NAMES))
        missing = [n for n in INITIAL_CONDITION_NAMES if n not in values]
        if unknown:
            raise SimpleModelError(f"unknown initial condition {unknown[0]!r}; allowed: {', '.join(INITIAL_CONDITION_NAMES)}")
        if missing:
            raise SimpleModelError(f"missing initial condition(s): {', '.join(missing)}")
        return cls(**{n: values[n] for n in INITIAL_CONDITION_NAMES})


PARAMETER_NAMES: tuple[str, ...] = tuple(f.name for f in fields(SimpleParams))
INITIAL_CONDITION_NAMES: tuple[str, ...] = tuple(f.name for f in fields(InitialConditions))
INPUT_NAMES: tuple[str, ...] = PARAMETER_NAMES + INITIAL_CONDITION_NAMES

TABLE_4_2 = SimpleParams()
TABLE_4_3 = InitialConditions()


def check_leg_length(params: SimpleParams, initial: InitialConditions) -> None:
    """The leg cannot start longer than its extended length: 0 < d0 <= d_e."""
    if initial.d0 > params.d_e:
        raise SimpleModelError(f"d0: must be in (0, d_e = {params.d_e}] m, got {initial.d0}")


def split_inputs(
    values: Mapping[str, float],
    *,
    params: SimpleParams = TABLE_4_2,
    initial: InitialConditions = TABLE_4_3,
) -> tuple[SimpleParams, InitialConditions]:
    """Apply name -> value overrides (any of :data:`INPUT_NAMES`) to ``params`` and ``initial``."""
    unknown = sorted(set(values) - set(INPUT_NAMES))
    if unknown:
        raise SimpleModelError(f"unknown input {unknown[0]!r}; allowed: {', '.join(INPUT_NAMES)}")
    new_params = params.replace(**{n: v for n, v in values.items() if n in PARAMETER_NAMES})
    new_initial = initial.replace(**{n: v for n, v in values.items() if n in INITIAL_CONDITION_NAMES})
    check_leg_length(new_params, new_initial)
    return new_params, new_initial
