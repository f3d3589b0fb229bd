"""The one parameter type (`Parameter`) and the registry of the eight jump parameters (thesis Tables
5.1, 5.3, 5.4 and 5.5).

`Parameter` (name, unit, bounds, default, source) is the one type of every parameter registry: the jump
parameters here, the behaviours' parameters (`pawjump.behaviours.registry`), the design variables
(`pawjump.robot.design`), the optimizer's search space (`pawjump.optimize.space`) and the calibrated
robot fields (`pawjump.optimize.calibrate`); `Parameter.check` is the one path that validates a value. Every consumer (behaviour profiles, optimizers, sweeps,
response surface, CLI, store) reads the jump parameters from here. SI units throughout; angles in
radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Iterable, Mapping

import numpy as np


class ParameterError(ValueError):
    """A parameter is unknown, non-finite, outside its allowed range or cannot form a profile."""


def _bound(name: str, attr: str, value: object) -> float:
    """``value`` as a finite float; ParameterError naming the parameter's ``attr`` (a bound) otherwise."""
    try:
        value = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"bound {name}: {attr} must be a number, got {value!r}") from exc
    if not math.isfinite(value):
        raise ParameterError(f"bound {name}: {attr} must be finite, got {value}")
    return value


@dataclass(frozen=True)
class Parameter:
    """One named, bounded quantity, the toolkit's one parameter type: a jump parameter (below), a
    behaviour parameter (`pawjump.behaviours.registry`), a design variable (`pawjump.robot.design`), a
    searched variable of the optimizer's space (`pawjump.optimize.space`) or a calibrated robot field
    (`pawjump.optimize.calibrate`).

    ``lower``/``upper`` are its bounds in ``unit`` (what is searched; a behaviour also accepts only
    these), ``default`` the value used when none is set (None: none, as in a search space),
    ``description`` its meaning and ``source`` where the numbers come from. ``allowed`` is the range a
    value may take at all when it is wider than the bounds (the jump parameters: the unclipped GA may
    leave Table 5.4); None means the bounds. ``relative_to`` names the robot field whose value
    ``lower``, ``upper`` and ``default`` multiply (the design variables: bounds around the base robot).
    ``symbol`` is the display symbol (default: the name); ``optimized`` a published optimum, where one
    exists (the jump parameters: Table 5.5); ``log``: searched on a log10 scale (a calibrated robot value
    whose positive range spans a decade, `pawjump.optimize.calibrate`).
    """

    name: str
    unit: str
    lower: float
    upper: float
    default: float | None = None
    description: str = ""
    source: str = ""
    symbol: str = ""
    allowed: tuple[float, float] | None = None
    relative_to: str = ""
    optimized: float | None = None
    log: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"parameter: a name must be a non-empty string, got {self.name!r}")
        for attr in ("lower", "upper"):
            object.__setattr__(self, attr, _bound(self.name, attr, getattr(self, attr)))
        if not self.lower < self.upper:
            raise ParameterError(
                f"bound {self.name}: lower bound {self.lower:g} must be below the upper bound {self.upper:g}")
        if self.log and not self.lower > 0.0:
            raise ParameterError(f"bound {self.name}: a log-scaled parameter needs a lower bound above 0, "
                                 f"got {self.lower:g}")
        if self.allowed is not None:
            low, high = (_bound(self.name, "allowed", x) for x in self.allowed)
            if not (low <= self.lower and self.upper <= high):
                raise ParameterError(f"bound {self.name}: bounds [{self.lower:g}, {self.upper:g}] {self.unit} must lie "
                                     f"inside the allowed range [{low:g}, {high:g}] {self.unit}")
            object.__setattr__(self, "allowed", (low, high))
        for attr in ("default", "optimized"):
            if getattr(self, attr) is not None:
                object.__setattr__(self, attr, self._within(attr, getattr(self, attr)))
        object.__setattr__(self, "symbol", self.symbol or self.name)

    def _within(self, attr: str, value: object) -> float:
        """``value`` (the field ``attr``) inside the allowed range; ParameterError naming both otherwise."""
        value = _bound(self.name, attr, value)
        low, high = self.allowed_range
        if not low <= value <= high:
            raise ParameterError(f"{self.name}: {attr} {value:g} {self.unit} is outside its allowed range "
                                 f"[{low:g}, {high:g}] {self.unit}")
        return value

    @property
    def allowed_range(self) -> tuple[float, float]:
        """(lowest, highest) value accepted at all, in ``unit``: ``allowed``, else the bounds."""
        return self.allowed if self.allowed is not None else (self.lower, self.upper)

    @property
    def manual(self) -> float | None:
        """The default under the jump parameters' name for it: Table 5.3's manual value."""
        return self.default

    def check(self, value: object) -> float:
        """``value`` as a float inside the allowed range: the one validation path of every parameter.

        ParameterError (one line, naming the parameter and, for a value out of range, the range) for a
        non-number (a string or a boolean included: float("0.7") and float(True) would pass), a
        non-finite value or one outside ``allowed_range``.
        """
        if isinstance(value, (bool, str, bytes)):
            raise ParameterError(f"{self.name}: expected a number, got {type(value).__name__} {value!r}")
        try:
            value = float(value)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{self.name}: expected a number, got {value!r}") from exc
        if not math.isfinite(value):
            raise ParameterError(f"{self.name}: must be finite, got {value}")
        low, high = self.allowed_range
        if not low <= value <= high:
            raise ParameterError(f"{self.name}: {value:g} {self.unit} is outside the allowed range "
                                 f"[{low:g}, {high:g}] {self.unit}")
        return value

    def to_search(self, value: float) -> float:
        """``value`` (in ``unit``) in the search scale: its log10 where ``log``, else itself."""
        return math.log10(value) if self.log else float(value)

    def from_search(self, u: float) -> float:
        """A value in the search scale back in ``unit`` (10 ** u where ``log``)."""
        return float(10.0 ** u) if self.log else float(u)

    @property
    def search_bounds(self) -> tuple[float, float]:
        """The bounds in the search scale."""
        return self.to_search(self.lower), self.to_search(self.upper)

    def fraction(self, value: float) -> float:
        """Where ``value`` sits between the bounds, 0 at the lower and 1 at the upper (in the search scale)."""
        lo, hi = self.search_bounds
        return (self.to_search(value) - lo) / (hi - lo)


# What a jump parameter may be at all (wider than the Table 5.4 search bounds, which the unclipped GA
# may leave): a leg angle within half a turn, a wheel speed within 1000 rad/s (PAW's wheel motors reach
# ~170 rad/s at the wheel; 1e308 overflowed the profile into NaN), a time within the 5 s profile.
VALID_RANGE_BY_UNIT: dict[str, tuple[float, float]] = {"rad": (-math.pi, math.pi), "rad/s": (-1000.0, 1000.0),
                                                      "s": (0.0, 5.0)}
_JUMP_SOURCE = "Table 5.1 (meaning), 5.4 (bounds), 5.3 (default: the manual set), 5.5 (optimized)"


def _jump(name: str, symbol: str, unit: str, description: str, lower: float, upper: float, manual: float,
          optimized: float) -> Parameter:
    """One row of the thesis's jump parameter tables, allowed the range of its unit."""
    return Parameter(name, unit, lower, upper, manual, description, _JUMP_SOURCE, symbol,
                     VALID_RANGE_BY_UNIT[unit], optimized=optimized)


# Table 5.1 (meaning), 5.4 (bounds), 5.3 (manual) and 5.5 (optimized), in chronological order.
# delta_r1 optimized: Table 5.5 prints "53.6 deg"; against the 0.54-0.68 rad bounds and the manual
# 0.60 rad this is read as 0.536 rad (see docs/calibration.md for both simulated).
JUMP_PARAMETERS: tuple[Parameter, ...] = (
    _jump("delta_r1", "δr1", "rad", "initial rear leg angle relative to body", 0.54, 0.68, 0.60, 0.536),
    _jump("omega1", "ω1", "rad/s", "wheel speed at the end of the acceleration phase", 30.0, 70.0, 41.0, 36.2),
    _jump("t_f", "t_f", "s", "end time of the front leg thrust segment", 0.52, 0.64, 0.59, 0.588),
    _jump("omega2", "ω2", "rad/s", "increased rear wheel speed, pitches the body up", 40.0, 80.0, 88.0, 97.2),
    _jump("t_r1", "t_r1", "s", "start time of the rear leg rotation segment", 0.53, 0.66, 0.61, 0.613),
    _jump("omega3", "ω3", "rad/s", "slow rear wheel speed, compresses the rear springs", -20.0, 50.0, -13.0, -19.8),
    _jump("t_w", "t_w", "s", "time the rear wheel speed switches from ω2 to ω3", 0.58, 0.73, 0.70, 0.717),
    _jump("t_r2", "t_r2", "s", "end time of the rear leg rotation segment", 0.67, 0.79, 0.74, 0.747),
)

PARAMETER_NAMES: tuple[str, ...] = tuple(p.name for p in JUMP_PARAMETERS)
PARAMETERS_BY_NAME: dict[str, Parameter] = {p.name: p for p in JUMP_PARAMETERS}

# Table 5.2 fixed parameters
FRONT_ANGLE_INITIAL_RAD = -1.05   # δf1
FRONT_ANGLE_FINAL_RAD = 0.0       # δf2
REAR_ANGLE_FINAL_RAD = 0.087      # δr2
ACCELERATION_TIME_S = 0.5         # τ
FRONT_WHEEL_FREE_END_S = 0.7      # front wheels spin freely from τ to here (section 5.1)


@dataclass(frozen=True)
class JumpParams:
    """The eight free parameters of the five-phase running jump (SI units, radians)."""

    delta_r1: float
    omega1: float
    t_f: float
    omega2: float
    t_r1: float
    omega3: float
    t_w: float
    t_r2: float

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, PARAMETERS_BY_NAME[f.name].check(getattr(self, f.name)))
        self._check_timing()

    def _check_timing(self) -> None:
        tau = ACCELERATION_TIME_S
        if self.t_f <= tau:
            raise ParameterError(f"t_f: front thrust must end after the acceleration phase (t_f > {tau} s), got {self.t_f}")
        if self.t_w <= tau:
            raise ParameterError(f"t_w: the wheel switch must come after the acceleration phase (t_w > {tau} s), got {self.t_w}")
        if self.t_r1 <= 0.0:
            raise ParameterError(f"t_r1: must be positive, got {self.t_r1}")
        if self.t_r2 <= self.t_r1:
            raise ParameterError(f"t_r2: rear rotation must end after it starts (t_r2 > t_r1 = {self.t_r1} s), got {self.t_r2}")
        if self.t_r2 > 5.0:
            raise ParameterError(f"t_r2: must be at most 5 s, got {self.t_r2}")

    @classmethod
    def from_mapping(cls, values: Mapping[str, float], *, base: "JumpParams | None" = None) -> "JumpParams":
        """Build from a name->value mapping; missing names come from ``base`` (required if any are missing)."""
        unknown = sorted(set(values) - set(PARAMETER_NAMES))
        if unknown:
            raise ParameterError(f"unknown parameter {unknown[0]!r}; allowed: {', '.join(PARAMETER_NAMES)}")
        merged = base.as_dict() if base is not None else {}
        merged.update(values)
        missing = [n for n in PARAMETER_NAMES if n not in merged]
        if missing:
            raise ParameterError(f"missing parameter(s): {', '.join(missing)}")
        return cls(**{n: merged[n] for n in PARAMETER_NAMES})

    @classmethod
    def from_vector(cls, vector: Iterable[float]) -> "JumpParams":
        values = list(vector)
        if len(values) != len(PARAMETER_NAMES):
            raise ParameterError(f"expected {len(PARAMETER_NAMES)} values ({', '.join(PARAMETER_NAMES)}), got {len(values)}")
        return cls(*values)

    def as_dict(self) -> dict[str, float]:
        return {n: getattr(self, n) for n in PARAMETER_NAMES}

    def as_vector(self) -> np.ndarray:
        return np.array([getattr(self, n) for n in PARAMETER_NAMES], dtype=float)

    def replace(self, **changes: float) -> "JumpParams":
        return JumpParams.from_mapping(changes, base=self)


PRESETS: dict[str, JumpParams] = {
    "manual": JumpParams(**{p.name: p.manual for p in JUMP_PARAMETERS}),
    "optimized": JumpParams(**{p.name: p.optimized for p in JUMP_PARAMETERS}),
    # Table 5.5 read literally: delta_r1 = 53.6 deg = 0.9355 rad (outside the Table 5.4 bounds).
    "optimized-deg": JumpParams(**{**{p.name: p.optimized for p in JUMP_PARAMETERS}, "delta_r1": math.radians(53.6)}),
    # Not a thesis set: the best of `pawjump optimize --optimizer auto --bounds wide --objective clearance
    # --evaluations 600 --seed 2` on the physical PAW (issue 9 round 3, docs/calibration.md), rounded. Its
    # rear rotation starts with the front thrust (t_r1 at tau, outside Table 5.4's 0.53-0.66 s).
    "physical-wide": JumpParams(delta_r1=0.4375, omega1=32.44, t_f=0.6004, omega2=97.84, t_r1=0.5002,
                                omega3=-116.06, t_w=0.7825, t_r2=0.5685),
}


def preset(name: str) -> JumpParams:
    """The preset ``name`` (manual: Table 5.3; optimized: Table 5.5; optimized-deg: Table 5.5 with
    delta_r1 read as 53.6 degrees; physical-wide: the physical PAW's best found outside Table 5.4's
    bounds); ParameterError listing the presets for any other name."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ParameterError(f"preset: unknown {name!r}; allowed: {', '.join(PRESETS)}") from None


def bounds_array() -> np.ndarray:
    """Table 5.4 bounds as an (8, 2) array [lower, upper] in registry order."""
    return np.array([[p.lower, p.upper] for p in JUMP_PARAMETERS], dtype=float)


def random_params(n: int, seed: int = 0) -> list[JumpParams]:
    """``n`` parameter sets drawn uniformly inside Table 5.4's bounds, keeping only those that form a
    valid profile (a draw whose times are out of order is skipped); the same list for the same seed."""
    rng, bounds, sets = np.random.default_rng(seed), bounds_array(), []
    while len(sets) < n:
        try:
            sets.append(JumpParams.from_vector(rng.uniform(bounds[:, 0], bounds[:, 1])))
        except ValueError:   # ParameterError (times out of order) or any other refused draw
            pass
    return sets


# ``--bounds wide``: each parameter's physical limits (beside Table 5.4's bounds above), so a search can
# find an optimum inside the box instead of at a Table 5.4 edge (issue 11: t_w ends at 0.73 s). SI units.
# Wheel speeds: the wheel motor's no-load speed at the battery's full 38.5 V through the 12.9:1 wheel
# drive, 38.5 V / (0.0169 V s/rad * 12.9) = 177 rad/s (Table 2.3, robots/paw.toml), rounded down to 170.
# Times: after the acceleration phase tau = 0.5 s (JumpParams refuses t_f, t_w <= tau) and at most 0.95 s
# (the jump is launched by then: takeoff is at ~0.75 s, and a segment that ends after the flight acts on
# nothing). delta_r1: the rear leg angle the stand-up can set before the run (legs between vertical-ish
# 0.35 rad and 0.95 rad, where the rear hip axis reaches the floor line of Table 2.2's geometry).
WIDE_BOUNDS: dict[str, tuple[float, float, str]] = {
    "delta_r1": (0.35, 0.95, "rear leg angles the stand-up can set (hip axis above the floor, Table 2.2)"),
    "omega1": (0.0, 170.0, "forward run up to the wheel no-load speed at 38.5 V (Table 2.3)"),
    "t_f": (0.50, 0.95, "after the acceleration phase (tau = 0.5 s), before the jump is over"),
    "omega2": (0.0, 170.0, "forward, up to the wheel no-load speed at 38.5 V (Table 2.3)"),
    "t_r1": (0.50, 0.95, "after the acceleration phase (tau = 0.5 s), before the jump is over"),
    "omega3": (-170.0, 170.0, "either direction, up to the wheel no-load speed at 38.5 V (Table 2.3)"),
    "t_w": (0.50, 0.95, "after the acceleration phase (tau = 0.5 s), before the jump is over"),
    "t_r2": (0.55, 0.95, "after t_r1 can start, before the jump is over"),
}


def wide_bounds() -> dict[str, tuple[float, float]]:
    """``WIDE_BOUNDS`` without the reasons: name -> (lower, upper)."""
    return {n: (lo, hi) for n, (lo, hi, _) in WIDE_BOUNDS.items()}
