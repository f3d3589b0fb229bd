"""Robot description: one typed, validated spec of every physical and control parameter.

The bundled default is PAW (``robots/paw.toml``); users pass their own TOML file. Each field carries
its unit and its allowed range; the TOML comments and ``docs/robot.md`` carry each value's source.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields, replace
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from pawjump.robot import tomlfile
POSITIVE = (0.0, math.inf, False)   # (low, high, low inclusive)
# Physically defensible ranges a MuJoCo model of a wheeled-leg quadruped can simulate (issue 14, item 7):
# from a toy (0.1 kg body, 5 mm wheels) to a large machine (1 t, 5 m); below the lower bounds the
# compiler refuses masses/inertias (mjMINVAL) or the drivetrain divides by zero (efficiency 0).
RATIO = (0.01, 1e4, True)             # a gear, belt or bevel stage, motor turns per output turn
EFFICIENCY = (0.05, 1.0, True)        # a transmission stage's efficiency
MOTOR_CONSTANT = (1e-4, 10.0, True)   # torque constant N m/A, speed constant V s/rad
CONTROL_GAIN = (0.0, 1e6, True)       # PID gains and integral limits
MOTOR_MODELS = ("kernel", "mujoco")   # RobotSpec.motor_model's allowed values


class RobotSpecError(ValueError):
    """A robot description value is missing, unknown, of the wrong type or out of range."""


def _f(unit: str, allowed: tuple = POSITIVE, **default: Any) -> Any:
    return field(metadata={"unit": unit, "range": allowed}, **default)


@dataclass(frozen=True)
class RobotSpec:
    """A wheeled-leg quadruped with one hip motor and one driven wheel per springy leg (SI units)."""

    name: str = field(metadata={"unit": "", "range": None})
    provenance: str = field(metadata={"unit": "", "range": None})
    # body
    body_length_m: float = _f("m", (0.02, 5.0, True))
    body_front_width_m: float = _f("m", (0.02, 5.0, True))
    body_rear_width_m: float = _f("m", (0.02, 5.0, True))
    body_height_m: float = _f("m", (0.01, 5.0, True))
    hip_separation_m: float = _f("m", (0.01, 5.0, True))
    body_mass_kg: float = _f("kg", (0.1, 1000.0, True))
    body_inertia_kg_m2: tuple[float, float, float] = _f("kg m^2", (1e-6, 1000.0, True))   # [roll, pitch, yaw] about x fwd, y left, z up
    hip_height_above_body_centre_m: float = _f("m", (-1.0, 1.0, True))
    leg_lateral_offset_m: float = _f("m", (0.0, 1.0, True))
    # leg
    leg_length_m: float = _f("m", (0.02, 3.0, True))
    leg_mass_kg: float = _f("kg", (0.01, 100.0, True))
    leg_upper_mass_fraction: float = _f("-", (0.01, 1.0, True))
    leg_stiffness_n_m: float = _f("N/m", (1.0, 1e9, True))
    leg_damping_n_s_m: float = _f("N s/m", (0.0, 1e5, True))
    leg_travel_m: float = _f("m", (0.001, 1.0, True))
    wheel_radius_m: float = _f("m", (0.005, 1.0, True))
    wheel_mass_kg: float = _f("kg", (0.005, 100.0, True))
    wheel_rotor_inertia_kg_m2: float = _f("kg m^2", (0.0, 0.1, True))
    # hip drive
    hip_gear_ratio: float = _f("-", RATIO)
    hip_gear_efficiency: float = _f("-", EFFICIENCY)
    hip_belt_ratio: float = _f("-", RATIO)
    hip_belt_efficiency: float = _f("-", EFFICIENCY)
    belt_stiffness_nm_rad: float = _f("N m/rad", (0.1, 1e7, True))
    belt_damping_nm_s_rad: float = _f("N m s/rad", (0.0, 1e5, True))
    hip_rotor_inertia_kg_m2: float = _f("kg m^2", (1e-10, 0.1, True))
    hip_current_limit_a: float = _f("A", (0.01, 1000.0, True))
    hip_amp_input_gain_a_v: float = _f("A/V", (1e-3, 1e3, True))
    hip_amp_kp_v_a: float = _f("V/A", (0.0, 1e4, True))
    hip_amp_ki_v_a_s: float = _f("V/(A s)", (0.0, 1e4, True))
    hip_torque_constant_nm_a: float = _f("N m/A", MOTOR_CONSTANT)
    hip_speed_constant_v_s_rad: float = _f("V s/rad", MOTOR_CONSTANT)
    hip_resistance_ohm: float = _f("ohm", (1e-3, 1e3, True))
    hip_inductance_h: float = _f("H", (1e-7, 1.0, True))
    # wheel drive
    wheel_gear_ratio: float = _f("-", RATIO)
    wheel_gear_efficiency: float = _f("-", EFFICIENCY)
    wheel_bevel_ratio: float = _f("-", RATIO)
    wheel_bevel_efficiency: float = _f("-", EFFICIENCY)
    wheel_torque_constant_nm_a: float = _f("N m/A", MOTOR_CONSTANT)
    wheel_speed_constant_v_s_rad: float = _f("V s/rad", MOTOR_CONSTANT)
    wheel_amp_resistance_ohm: float = _f("ohm", (0.0, 1e3, True))
    wheel_resistance_ohm: float = _f("ohm", (1e-3, 1e3, True))
    # battery
    battery_voltage_v: float = _f("V", (1.0, 1000.0, True))
    battery_resistance_ohm: float = _f("ohm", (0.0, 100.0, True))
    # control (Table 2.1)
    hip_kp_nm_rad: float = _f("N m/rad", CONTROL_GAIN)
    hip_kd_nm_s_rad: float = _f("N m s/rad", CONTROL_GAIN)
    hip_ki_nm_rad_s: float = _f("N m/(rad s)", CONTROL_GAIN)
    hip_integral_limit_rad_s: float = _f("rad s", CONTROL_GAIN)
    wheel_kp_nm_rad: float = _f("N m/rad", CONTROL_GAIN)
    wheel_kd_nm_s_rad: float = _f("N m s/rad", CONTROL_GAIN)
    wheel_ki_nm_rad_s: float = _f("N m/(rad s)", CONTROL_GAIN)
    wheel_integral_limit_rad_s: float = _f("rad s", CONTROL_GAIN)
    # contact
    friction: float = _f("-", (0.01, 10.0, True))
    contact_timeconst_s: float = _f("s", (1e-4, 1.0, True))
    contact_dampratio: float = _f("-", (0.01, 10.0, True))
    # fields added after the first robot files: a file without them gets these defaults (docs/robot.md)
    tyre_slip_velocity_m_s: float = _f("m/s", (0.01, 2.0, True), default=0.05)   # floor of the tyre law's regularisation speed
    hip_gearbox_friction_nm: float = _f("N m", (0.0, 20.0, True), default=0.0)   # Coulomb loss at the gearbox shaft (leg side)
    hip_gearbox_damping_nm_s_rad: float = _f("N m s/rad", (0.0, 5.0, True), default=0.0)   # viscous loss there
    # the chassis's centre of mass relative to the chassis box centre (battery, electronics): 0 = the centroid
    body_com_forward_m: float = _f("m", (-1.0, 1.0, True), default=0.0)
    body_com_height_m: float = _f("m", (-1.0, 1.0, True), default=0.0)
    # issue 9 round 3 (docs/calibration.md "Round 3 hypotheses"): optional mechanisms, off by default
    leg_spring_preload_n: float = _f("N", (0.0, 1e4, True), default=0.0)   # spring force at full extension (against the stop)
    tyre_sliding_friction_ratio: float = _f("-", (0.1, 1.0, True), default=1.0)   # mu_sliding / mu_peak (friction = peak)
    tyre_sliding_speed_m_s: float = _f("m/s", (0.01, 20.0, True), default=1.0)   # slip speed over which mu falls from peak to sliding
    leg_stop_timeconst_s: float = _f("s", (1e-3, 0.2, True), default=0.02)   # the travel stops' solref time constant (MuJoCo's default 0.02)
    # who turns motor voltage into torque (docs/robot.md, "MuJoCo's own motor model"): "kernel" = pawjump's
    # numba drivetrain applies joint torques; "mujoco" = MuJoCo dcmotor actuators (back-emf implicit)
    motor_model: str = field(default="kernel", metadata={"unit": "", "range": None, "choices": MOTOR_MODELS})

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _check_field(f, getattr(self, f.name)))
        if self.wheel_radius_m >= self.leg_length_m - self.leg_travel_m:
            raise RobotSpecError(
                f"wheel_radius_m: must be below leg_length_m - leg_travel_m = "
                f"{self.leg_length_m - self.leg_travel_m:.4f} m, got {self.wheel_radius_m}")
        inertia = sorted(self.body_inertia_kg_m2)
        if inertia[2] > inertia[0] + inertia[1]:   # principal moments of any rigid body (MuJoCo checks it too)
            raise RobotSpecError(f"body_inertia_kg_m2: no rigid body has these principal moments {list(self.body_inertia_kg_m2)} "
                                 "(the largest must not exceed the sum of the other two)")
        if self.hip_separation_m > self.body_length_m:
            raise RobotSpecError(f"hip_separation_m: must not exceed body_length_m = {self.body_length_m} m, got {self.hip_separation_m}")
        lower = lower_leg_mass_kg(self.leg_mass_kg, self.wheel_mass_kg, self.leg_upper_mass_fraction)
        if lower < MIN_PART_MASS_KG - 1e-12:   # the plant would clamp the part: the robot would not weigh what the file says
            top_fraction = max_upper_mass_fraction(self.leg_mass_kg, self.wheel_mass_kg)
            top_wheel = self.leg_mass_kg * (1.0 - self.leg_upper_mass_fraction) - MIN_PART_MASS_KG
            ways = [f"leg_upper_mass_fraction at most {top_fraction:.4g}" if top_fraction > 0.01 else "",
                    f"wheel_mass_kg at most {top_wheel:.4g} kg" if top_wheel > 0.005 else "",
                    "a larger leg_mass_kg (it includes the wheel)"]
            raise RobotSpecError(
                f"wheel_mass_kg, leg_upper_mass_fraction: the leg's parts outweigh leg_mass_kg = {self.leg_mass_kg} kg "
                f"(lower leg = leg_mass_kg - wheel_mass_kg - leg_upper_mass_fraction * leg_mass_kg = {lower:.4g} kg, "
                f"must be at least {MIN_PART_MASS_KG} kg); give " + " or ".join(w for w in ways if w))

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

    # The speed conversion of rolling without slip (V = omega r), the one place it is written
    def rolling_wheel_speed_rad_s(self, ground_speed_m_s):
        """Wheel speed (rad/s) that rolls at ``ground_speed_m_s`` (m/s, a float or an array): V / r. Per
        unit of body speed (a ratio) it gives the wheel speed per m/s of body speed, rad/m."""
        return ground_speed_m_s / self.wheel_radius_m

    def rolling_ground_speed_m_s(self, wheel_speed_rad_s):
        """Ground speed (m/s) of a wheel rolling at ``wheel_speed_rad_s`` (rad/s, a float or an array): omega r."""
        return wheel_speed_rad_s * self.wheel_radius_m

    def replace(self, **changes: Any) -> "RobotSpec":
        unknown = sorted(set(changes) - set(FIELD_NAMES))
        if unknown:
            raise RobotSpecError(f"unknown robot field {unknown[0]!r}")
        return replace(self, **changes)


FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(RobotSpec))
# The lightest part the plant builds: a lower leg (spring carriage less its wheel) lighter than this is
# refused here, so that the plant's own floor on it (plant/model._add_leg) never changes the robot's mass.
MIN_PART_MASS_KG = 1e-3


def lower_leg_mass_kg(leg_mass_kg: float, wheel_mass_kg: float, upper_fraction: float) -> float:
    """The leg's mass below the spring less the wheel: leg - wheel - fraction * leg (plant/model._add_leg)."""
    return (leg_mass_kg - wheel_mass_kg) - upper_fraction * leg_mass_kg


def max_upper_mass_fraction(leg_mass_kg: float, wheel_mass_kg: float) -> float:
    """The largest ``leg_upper_mass_fraction`` that leaves the lower leg :data:`MIN_PART_MASS_KG`."""
    return (leg_mass_kg - wheel_mass_kg - MIN_PART_MASS_KG) / leg_mass_kg


OPTIONAL_FIELDS: frozenset[str] = frozenset(f.name for f in fields(RobotSpec) if f.default is not MISSING)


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
        choices = f.metadata.get("choices")
        if choices is not None and value not in choices:
            raise RobotSpecError(f"{f.name}: {value!r} is not one of {', '.join(map(repr, choices))}")
        return value
    if f.name == "body_inertia_kg_m2":
        if not isinstance(value, (list, tuple)) or len(value) != 3:
            raise RobotSpecError(f"{f.name}: expected three numbers [roll, pitch, yaw], got {value!r}")
        return tuple(_check_number(f"{f.name}[{i}]", v, allowed) for i, v in enumerate(value))
    return _check_number(f.name, value, allowed)


@lru_cache(maxsize=None)
def field_sections() -> dict[str, frozenset[str]]:
    """{field: the sections it sits under in the bundled robot files}: where a file may put it."""
    out: dict[str, set[str]] = {}
    for file in BUNDLED_ROBOTS.values():
        data = tomlfile.loads(resources.files("pawjump.robots").joinpath(file).read_text(), source=f"bundled {file}")
        for section, table in data.items():
            if isinstance(table, Mapping):
                for name in table:
                    out.setdefault(name, set()).add(section)
    return {name: frozenset(sections) for name, sections in out.items()}


def _where(section: str | None) -> str:
    return "at the top level" if section is None else f"under [{section}]"


def robot_from_mapping(data: Mapping[str, Any]) -> RobotSpec:
    """Build a spec from a (possibly sectioned) mapping; sections are only for reading. A field given twice
    (``body_mass_kg`` under [body] and [leg]) or under another field's section (a bundled robot's section
    that does not hold it) is refused; a flat mapping (a stored spec) and sections of the file's own are fine."""
    flat: dict[str, Any] = {}
    placed: dict[str, str | None] = {}
    sections = field_sections()
    known = frozenset().union(*sections.values())
    for key, value in data.items():
        section = str(key) if isinstance(value, Mapping) else None
        items = value.items() if isinstance(value, Mapping) else [(key, value)]
        for k, v in items:
            if k not in FIELD_NAMES:
                raise RobotSpecError(f"unknown robot field {k!r} {_where(section)}{_did_you_mean(k)}")
            if k in flat:
                raise RobotSpecError(f"{k}: given twice ({_where(placed[k])} and {_where(section)}); keep one")
            home = sections.get(k)
            if section is not None and home and section in known and section not in home:
                raise RobotSpecError(f"{k}: belongs under [{'] or ['.join(sorted(home))}], found under [{section}]; "
                                     "move it there")
            flat[k] = v
            placed[k] = section
    missing = [n for n in FIELD_NAMES if n not in flat and n not in OPTIONAL_FIELDS]
    if missing:
        raise RobotSpecError(f"missing robot field(s): {', '.join(missing)}")
    return RobotSpec(**flat)


def _did_you_mean(name: str) -> str:
    import difflib

    close = difflib.get_close_matches(str(name), FIELD_NAMES, n=1)
    return f"; did you mean {close[0]!r}?" if close else "; the fields are listed by `pawjump robot`"


BUNDLED_ROBOTS: dict[str, str] = {"paw": "paw.toml", "paw-light-drive": "paw_light_drive.toml", "wlq-light": "wlq_light.toml"}   # short name -> file in robots/


def load_robot(robot: str | Path | RobotSpec | None = None) -> RobotSpec:
    """The robot a ``--robot`` option or a ``robot=`` argument names: ``None`` gives the bundled PAW, a
    RobotSpec is returned as it is, a bundled robot's short name (``paw``, ``wlq-light``) loads that
    robot, anything else is the path of a TOML file. Raises RobotSpecError naming what is wrong."""
    if isinstance(robot, RobotSpec):
        return robot
    name = "paw" if robot is None else str(robot)
    if name in BUNDLED_ROBOTS:
        return _bundled_robot(name)
    path = Path(name)
    if not path.is_file():
        why = "does not exist" if not path.exists() else "is not a file"
        raise RobotSpecError(f"robot: {name!r} is neither a bundled robot ({', '.join(BUNDLED_ROBOTS)}) "
                             f"nor a TOML file ({name!r} {why})")
    try:   # size and nesting limits: pawjump.robot.tomlfile
        data = tomlfile.read_toml(name)
    except tomlfile.TomlFileError as exc:
        raise RobotSpecError(str(exc)) from None
    return robot_from_mapping(data)


@lru_cache(maxsize=None)
def _bundled_robot(name: str) -> RobotSpec:
    """A bundled robot (an immutable spec from a file inside the package), parsed once per process:
    ``simulate_many`` names one per batch."""
    text = resources.files("pawjump.robots").joinpath(BUNDLED_ROBOTS[name]).read_text()
    try:   # size and nesting limits: pawjump.robot.tomlfile
        data = tomlfile.loads(text, source=f"bundled {BUNDLED_ROBOTS[name]}")
    except tomlfile.TomlFileError as exc:
        raise RobotSpecError(str(exc)) from None
    return robot_from_mapping(data)


def default_robot() -> RobotSpec:
    """The bundled PAW (``robots/paw.toml``), loaded once per process."""
    return _DEFAULT if _DEFAULT is not None else load_robot()


_DEFAULT: RobotSpec | None = None
_DEFAULT = load_robot()
