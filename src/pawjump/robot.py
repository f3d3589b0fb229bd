"""Robot description: one typed, validated spec of every physical and control parameter.

The bundled default is PAW (``robots/paw.toml``); users pass their own TOML file. Each field carries
its unit and its allowed range; the TOML comments and ``docs/robot.md`` carry each value's source.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

POSITIVE = (0.0, math.inf, False)   # (low, high, low inclusive)
NONNEG = (0.0, math.inf, True)
FRACTION = (0.0, 1.0, False)


class RobotSpecError(ValueError):
    """A robot description value is missing, unknown, of the wrong type or out of range."""


def _f(unit: str, allowed: tuple = POSITIVE) -> Any:
    return field(metadata={"unit": unit, "range": allowed})


@dataclass(frozen=True)
class RobotSpec:
    """A wheeled-leg quadruped with one hip motor and one driven wheel per springy leg (SI units)."""

    name: str = field(metadata={"unit": "", "range": None})
    provenance: str = field(metadata={"unit": "", "range": None})
    # body
    body_length_m: float = _f("m")
    body_front_width_m: float = _f("m")
    body_rear_width_m: float = _f("m")
    body_height_m: float = _f("m")
    hip_separation_m: float = _f("m")
    body_mass_kg: float = _f("kg")
    body_inertia_kg_m2: tuple[float, float, float] = _f("kg m^2")   # [roll, pitch, yaw] about x fwd, y left, z up
    hip_height_above_body_centre_m: float = _f("m", (-1.0, 1.0, True))
    leg_lateral_offset_m: float = _f("m", NONNEG)
    # leg
    leg_length_m: float = _f("m")
    leg_mass_kg: float = _f("kg")
    leg_upper_mass_fraction: float = _f("-", FRACTION)
    leg_stiffness_n_m: float = _f("N/m")
    leg_damping_n_s_m: float = _f("N s/m", NONNEG)
    leg_travel_m: float = _f("m")
    wheel_radius_m: float = _f("m")
    wheel_mass_kg: float = _f("kg")
    wheel_rotor_inertia_kg_m2: float = _f("kg m^2", NONNEG)
    # hip drive
    hip_gear_ratio: float = _f("-")
    hip_gear_efficiency: float = _f("-", (0.0, 1.0, True))
    hip_belt_ratio: float = _f("-")
    hip_belt_efficiency: float = _f("-", (0.0, 1.0, True))
    belt_stiffness_nm_rad: float = _f("N m/rad")
    belt_damping_nm_s_rad: float = _f("N m s/rad", NONNEG)
    hip_rotor_inertia_kg_m2: float = _f("kg m^2")
    hip_current_limit_a: float = _f("A")
    hip_amp_input_gain_a_v: float = _f("A/V")
    hip_amp_kp_v_a: float = _f("V/A", NONNEG)
    hip_amp_ki_v_a_s: float = _f("V/(A s)", NONNEG)
    hip_torque_constant_nm_a: float = _f("N m/A")
    hip_speed_constant_v_s_rad: float = _f("V s/rad")
    hip_resistance_ohm: float = _f("ohm")
    hip_inductance_h: float = _f("H")
    # wheel drive
    wheel_gear_ratio: float = _f("-")
    wheel_gear_efficiency: float = _f("-", (0.0, 1.0, True))
    wheel_bevel_ratio: float = _f("-")
    wheel_bevel_efficiency: float = _f("-", (0.0, 1.0, True))
    wheel_torque_constant_nm_a: float = _f("N m/A")
    wheel_speed_constant_v_s_rad: float = _f("V s/rad")
    wheel_amp_resistance_ohm: float = _f("ohm", NONNEG)
    wheel_resistance_ohm: float = _f("ohm")
    # battery
    battery_voltage_v: float = _f("V")
    battery_resistance_ohm: float = _f("ohm", NONNEG)
    # control (Table 2.1)
    hip_kp_nm_rad: float = _f("N m/rad", NONNEG)
    hip_kd_nm_s_rad: float = _f("N m s/rad", NONNEG)
    hip_ki_nm_rad_s: float = _f("N m/(rad s)", NONNEG)
    hip_integral_limit_rad_s: float = _f("rad s", NONNEG)
    wheel_kp_nm_rad: float = _f("N m/rad", NONNEG)
    wheel_kd_nm_s_rad: float = _f("N m s/rad", NONNEG)
    wheel_ki_nm_rad_s: float = _f("N m/(rad s)", NONNEG)
    wheel_integral_limit_rad_s: float = _f("rad s", NONNEG)
    # contact
    friction: float = _f("-")
    contact_timeconst_s: float = _f("s")
    contact_dampratio: float = _f("-")

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _check_field(f, getattr(self, f.name)))
        if self.wheel_radius_m >= self.leg_length_m - self.leg_travel_m:
            raise RobotSpecError(
                f"wheel_radius_m: must be below leg_length_m - leg_travel_m = "
                f"{self.leg_length_m - self.leg_travel_m:.4f} m, got {self.wheel_radius_m}")
        if self.hip_separation_m > self.body_length_m:
            raise RobotSpecError(f"hip_separation_m: must not exceed body_length_m = {self.body_length_m} m, got {self.hip_separation_m}")

    # Derived drivetrain constants (eqs. 2.8 and 2.11)
    @property
    def hip_alpha(self) -> float:
        """Cumulative hip transmission factor alpha_Hip = nG etaG nT etaT (eq. 2.8)."""
        return self.hip_gear_ratio * self.hip_gear_efficiency * self.hip_belt_ratio * self.hip_belt_efficiency

    @property
    def hip_reduction(self) -> float:
        """Motor turns per leg turn, nG nT."""
        return self.hip_gear_ratio * self.hip_belt_ratio

    @property
    def wheel_alpha(self) -> float:
        """Cumulative wheel transmission factor alpha_Wheel = nG etaG nT etaT (eq. 2.11)."""
        return self.wheel_gear_ratio * self.wheel_gear_efficiency * self.wheel_bevel_ratio * self.wheel_bevel_efficiency

    @property
    def wheel_reduction(self) -> float:
        """Motor turns per wheel turn."""
        return self.wheel_gear_ratio * self.wheel_bevel_ratio

    @property
    def total_mass_kg(self) -> float:
        return self.body_mass_kg + 4.0 * self.leg_mass_kg

    def replace(self, **changes: Any) -> "RobotSpec":
        unknown = sorted(set(changes) - set(FIELD_NAMES))
        if unknown:
            raise RobotSpecError(f"unknown robot field {unknown[0]!r}")
        return replace(self, **changes)


FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(RobotSpec))


def _range_text(allowed: tuple) -> str:
    low, high, inclusive = allowed
    left = "[" if inclusive else "("
    return f"{left}{low}, {high}{']' if math.isfinite(high) else ')'}"


def _check_number(name: str, value: Any, allowed: tuple) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotSpecError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
    value = float(value)
    low, high, inclusive = allowed
    ok = math.isfinite(value) and (value >= low if inclusive else value > low) and value <= high
    if not ok:
        raise RobotSpecError(f"{name}: {value} is outside the allowed range {_range_text(allowed)}")
    return value


def _check_field(f, value: Any) -> Any:
    allowed = f.metadata["range"]
    if allowed is None:
        if not isinstance(value, str):
            raise RobotSpecError(f"{f.name}: expected a string, got {type(value).__name__}")
        return value
    if f.name == "body_inertia_kg_m2":
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise RobotSpecError(f"{f.name}: expected three numbers [roll, pitch, yaw], got {value!r}")
        return tuple(_check_number(f"{f.name}[{i}]", v, allowed) for i, v in enumerate(value))
    return _check_number(f.name, value, allowed)


def robot_from_mapping(data: Mapping[str, Any]) -> RobotSpec:
    """Build a spec from a (possibly sectioned) mapping; sections are only for reading."""
    flat: dict[str, Any] = {}
    for key, value in data.items():
        items = value.items() if isinstance(value, Mapping) else [(key, value)]
        for k, v in items:
            if k not in FIELD_NAMES:
                raise RobotSpecError(f"unknown robot field {k!r}")
            flat[k] = v
    missing = [n for n in FIELD_NAMES if n not in flat]
    if missing:
        raise RobotSpecError(f"missing robot field(s): {', '.join(missing)}")
    return RobotSpec(**flat)


def load_robot(path: str | Path | None = None) -> RobotSpec:
    """Load a robot TOML file; ``None`` gives the bundled PAW."""
    if path is None:
        text = resources.files("pawjump.robots").joinpath("paw.toml").read_text()
        source = "bundled paw.toml"
    else:
        p = Path(path)
        if not p.is_file():
            raise RobotSpecError(f"robot file {str(p)!r} does not exist")
        text, source = p.read_text(), str(p)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RobotSpecError(f"{source}: not valid TOML: {exc}") from exc
    return robot_from_mapping(data)


def default_robot() -> RobotSpec:
    """The bundled PAW (``robots/paw.toml``), loaded once per process."""
    return _DEFAULT if _DEFAULT is not None else load_robot()


_DEFAULT: RobotSpec | None = None
_DEFAULT = load_robot()
