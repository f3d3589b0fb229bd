"""Design variables of a wheeled-leg quadruped (thesis section 6.3, Table 6.3) and design optimization.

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

Evaluation (:class:`DesignObjective`): an individual is the searched variables (up to the eight jump
parameters plus d, l, k, m); the rest are held fixed. A design that cannot be built is a failed
evaluation whose reason starts ``unbuildable design:``; with a tip-back penalty a tipped-back jump's
height is multiplied by the penalty factor (0 by default) and the raw height kept as
``unpenalized_jump_height_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from pawjump.robot import RobotSpec, RobotSpecError, default_robot, load_robot
from pawjump.parameters import PARAMETER_NAMES

GRAVITY_M_S2 = 9.81


class DesignError(RobotSpecError):
    """A design cannot be built; the message names the design variable and the limit it breaks."""


@dataclass(frozen=True)
class DesignVariable:
    """One Table 6.3 variable (``description`` is its quantity there): the robot field it sets and default
    bounds relative to the base robot's value."""

    name: str
    unit: str
    description: str
    field: str
    lower_factor: float
    upper_factor: float


# Table 6.3 gives no bounds. The defaults span PAW-like robots: legs 0.7-1.6x (0.15-0.34 m on PAW; the
# thesis's best jumps favoured longer legs), hip separation 0.6-1.5x (0.19-0.48 m), springs 0.5-2.4x
# (2100-10100 N/m; the soft end still leaves half the travel at rest) and body mass 0.5-1.6x (7.9-25 kg).
DESIGN_VARIABLES: tuple[DesignVariable, ...] = (
    DesignVariable("d", "m", "hip to ground distance", "leg_length_m", 0.7, 1.6),
    DesignVariable("l", "m", "hip to hip distance", "hip_separation_m", 0.6, 1.5),
    DesignVariable("k", "N/m", "leg spring stiffness", "leg_stiffness_n_m", 0.5, 2.4),
    DesignVariable("m", "kg", "body mass", "body_mass_kg", 0.5, 1.6),
)
DESIGN_NAMES: tuple[str, ...] = tuple(v.name for v in DESIGN_VARIABLES)
DESIGN_BY_NAME: dict[str, DesignVariable] = {v.name: v for v in DESIGN_VARIABLES}


# ------------------------------------------------------------------------------------------- robots

BUNDLED_ROBOTS: dict[str, str] = {"paw": "paw.toml", "paw-light-drive": "paw_light_drive.toml", "wlq-light": "wlq_light.toml"}


def bundled_robot(name: str) -> RobotSpec:
    """A robot shipped in ``pawjump/robots`` by its short name (``paw``, ``wlq-light``)."""
    if name not in BUNDLED_ROBOTS:
        raise RobotSpecError(f"robot: unknown bundled robot {name!r}; allowed: {', '.join(BUNDLED_ROBOTS)} or a TOML path")
    if name == "paw":
        return default_robot()
    with resources.as_file(resources.files("pawjump.robots").joinpath(BUNDLED_ROBOTS[name])) as path:
        return load_robot(path)


def resolve_robot(name_or_path: str | Path | RobotSpec | None) -> RobotSpec:
    """``None`` -> PAW; a bundled name; else a TOML file path."""
    if name_or_path is None:
        return default_robot()
    if isinstance(name_or_path, RobotSpec):
        return name_or_path
    text = str(name_or_path)
    if text in BUNDLED_ROBOTS:
        return bundled_robot(text)
    if not Path(text).is_file():
        raise RobotSpecError(f"robot: {text!r} is neither a bundled robot ({', '.join(BUNDLED_ROBOTS)}) nor a TOML file")
    return load_robot(text)


# ------------------------------------------------------------------------------------------- scaling

def design_of(robot: RobotSpec) -> dict[str, float]:
    """The robot's own d, l, k, m."""
    return {v.name: float(getattr(robot, v.field)) for v in DESIGN_VARIABLES}


def design_bounds(robot: RobotSpec) -> dict[str, tuple[float, float]]:
    """Default search bounds of d, l, k, m around ``robot`` (its values times the factors above)."""
    base = design_of(robot)
    return {v.name: (v.lower_factor * base[v.name], v.upper_factor * base[v.name]) for v in DESIGN_VARIABLES}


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


# ------------------------------------------------------------------------------------------ objective

@dataclass(frozen=True)
class TipBackPenalty:
    """The thesis's proposed penalty: a tipped-back jump's height is multiplied by ``factor`` (0: no credit)."""

    factor: float = 0.0

    def __post_init__(self) -> None:
        if not (0.0 <= self.factor < 1.0) or isinstance(self.factor, bool):
            raise DesignError(f"tipback factor: must be in [0, 1), got {self.factor!r}")


@dataclass(frozen=True)
class DesignObjective:
    """The co-simulation of individuals made of searched variables plus ``fixed`` ones (jump and design).

    Picklable, so it runs in any evaluator (process pool, Dask). ``design_names``: the design variables
    searched; the others keep the base robot's values unless ``fixed`` gives them.
    """

    base_robot: RobotSpec = field(default_factory=default_robot)
    design_names: tuple[str, ...] = ()
    fixed: Mapping[str, float] = field(default_factory=dict)
    penalty: TipBackPenalty | None = None
    scenario: Any = None

    def __post_init__(self) -> None:
        unknown = sorted(set(self.design_names) - set(DESIGN_NAMES))
        if unknown:
            raise DesignError(f"design: unknown variable {unknown[0]!r}; allowed: {', '.join(DESIGN_NAMES)}")
        unknown = sorted(set(self.fixed) - set(ALL_NAMES))
        if unknown:
            raise DesignError(f"fixed: unknown variable {unknown[0]!r}; allowed: {', '.join(ALL_NAMES)}")

    def check_names(self, names: Sequence[str]) -> None:
        """The searched names and the fixed ones must give the eight jump parameters exactly once."""
        from pawjump.optimize.space import OptimizeError

        allowed = set(PARAMETER_NAMES) | set(self.design_names)
        extra = [n for n in names if n not in allowed]
        if extra:
            raise OptimizeError(f"parameters: {', '.join(extra)} cannot be searched here; allowed: "
                                f"{', '.join([*PARAMETER_NAMES, *self.design_names])}")
        both = sorted(set(names) & set(self.fixed))
        if both:
            raise OptimizeError(f"parameters: {both[0]!r} is both searched and fixed")
        missing = [n for n in PARAMETER_NAMES if n not in names and n not in self.fixed]
        if missing:
            raise OptimizeError(f"parameters: {', '.join(missing)} neither searched nor fixed")

    def individual(self, values: Mapping[str, float]) -> dict[str, float]:
        """All twelve variables of an individual: searched, then fixed, then the base robot's design."""
        merged = {**design_of(self.base_robot), **self.fixed, **values}
        return {n: merged[n] for n in ALL_NAMES if n in merged}

    def robot(self, values: Mapping[str, float]) -> RobotSpec:
        full = self.individual(values)
        return robot_for_design(self.base_robot, **{n: full[n] for n in DESIGN_NAMES})

    def config(self) -> dict[str, Any]:
        """JSON-able description (stored with the study; a resume must match it)."""
        return {"base_robot": self.base_robot.name, "design_names": list(self.design_names),
                "fixed": {n: float(v) for n, v in sorted(self.fixed.items())},
                "tipback_penalty": None if self.penalty is None else self.penalty.factor}

    def __call__(self, param_sets: list[dict[str, float]]) -> list:
        return [self._evaluate(values) for values in param_sets]

    def _evaluate(self, values: Mapping[str, float]):
        from pawjump.optimize.evaluators import EvaluationRecord, record_from_result
        from pawjump.parameters import JumpParams, ParameterError
        from pawjump.simulation import simulate

        full = self.individual(values)
        try:
            params = JumpParams.from_mapping({n: full[n] for n in PARAMETER_NAMES})
        except ParameterError as exc:
            return EvaluationRecord.failure(f"invalid parameters: {exc}")
        try:
            robot = robot_for_design(self.base_robot, **{n: full[n] for n in DESIGN_NAMES})
        except RobotSpecError as exc:
            return EvaluationRecord.failure(f"unbuildable design: {exc}")
        record = record_from_result(simulate(params, robot=robot, scenario=self.scenario, keep_trace=False))
        return apply_tipback_penalty(record, self.penalty)


ALL_NAMES: tuple[str, ...] = (*PARAMETER_NAMES, *DESIGN_NAMES)


def apply_tipback_penalty(record, penalty: TipBackPenalty | None):
    """The record with its height multiplied by ``penalty.factor`` if the jump tipped back."""
    from dataclasses import replace

    if penalty is None or record.failed:
        return record
    tipped = bool(record.metrics.get("tipped_back"))
    height = record.height_m * penalty.factor if tipped else record.height_m
    metrics = {**record.metrics, "unpenalized_jump_height_m": record.height_m, "tipback_penalized": tipped,
               "jump_height_m": height}
    return replace(record, height_m=height, metrics=metrics)


# ------------------------------------------------------------------------------------------ CLI plan

@dataclass(frozen=True)
class DesignPlan:
    """What ``pawjump optimize --design ...`` runs: the search space, the objective and the start point."""

    space: Any
    objective: DesignObjective
    start_overrides: dict[str, float]
    bounds: dict[str, tuple[float, float]]   # of every design variable searched

    def config(self) -> dict[str, Any]:
        return self.objective.config()


def parse_design_names(text: str | None) -> tuple[str, ...]:
    """``"d,l,k,m"`` -> ("d", "l", "k", "m"); any subset, each at most once."""
    if not text:
        return ()
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    unknown = [n for n in names if n not in DESIGN_NAMES]
    if unknown or not names:
        raise DesignError(f"design: unknown variable {(unknown or [text])[0]!r}; allowed: {', '.join(DESIGN_NAMES)} "
                          "(comma separated)")
    if len(set(names)) != len(names):
        raise DesignError(f"design: a variable appears twice in {text!r}")
    return tuple(n for n in DESIGN_NAMES if n in names)


def split_bounds(overrides: Mapping[str, tuple[float, float]]) -> tuple[dict[str, tuple[float, float]], dict[str, float]]:
    """``--bounds`` entries into ranges and held values (LOWER == UPPER holds the variable fixed)."""
    ranges = {n: b for n, b in overrides.items() if b[0] != b[1]}
    fixed = {n: float(b[0]) for n, b in overrides.items() if b[0] == b[1]}
    return ranges, fixed


def plan_design(base_space, *, robot: RobotSpec, design_names: Iterable[str], overrides: Mapping[str, tuple[float, float]],
                penalty: TipBackPenalty | None, scenario: Any = None) -> DesignPlan:
    """The space (jump parameters + searched design variables, minus held ones) and its objective."""
    from pawjump.optimize.space import OptimizeError

    names = tuple(design_names)
    ranges, fixed = split_bounds(overrides)
    unsearched = sorted(n for n in ranges if n in DESIGN_NAMES and n not in names)
    if unsearched:
        raise OptimizeError(f"bound {unsearched[0]}: {unsearched[0]} is not searched; add it to --design "
                            f"or hold it with {unsearched[0]}=VALUE:VALUE")
    defaults = design_bounds(robot)
    space = (base_space.extended([(n, *defaults[n]) for n in names]) if names else base_space).with_bounds(ranges)
    unknown = sorted(n for n in fixed if n not in space.names and n not in DESIGN_NAMES)
    if unknown:
        raise OptimizeError(f"bound: unknown parameter {unknown[0]!r}; allowed: {', '.join(ALL_NAMES)}")
    kept = [v for v in space.variables if v.name not in fixed]
    if not kept:
        raise OptimizeError("bound: every variable is held fixed; nothing left to optimize")
    space = type(space)(tuple(kept))
    objective = DesignObjective(robot, tuple(n for n in names if n not in fixed), fixed, penalty, scenario)
    objective.check_names(space.names)
    _check_fixed_design(objective)
    base_design = design_of(robot)
    start = {n: base_design[n] for n in objective.design_names
             if space.bounds[n][0] <= base_design[n] <= space.bounds[n][1]}
    return DesignPlan(space, objective, start, {n: space.bounds[n] for n in objective.design_names})


def _check_fixed_design(objective: DesignObjective) -> None:
    """A held design that cannot be built is a setting error, refused before any work."""
    held = {n: v for n, v in objective.fixed.items() if n in DESIGN_NAMES}
    if held:
        robot_for_design(objective.base_robot, **held)


# ------------------------------------------------------------------------------------------ report

def best_design(best_params: Mapping[str, float] | None, objective: DesignObjective) -> dict[str, float] | None:
    """d, l, k, m of the best individual (searched, held or the base robot's)."""
    if best_params is None:
        return None
    full = objective.individual(best_params)
    return {n: full[n] for n in DESIGN_NAMES}


def design_rows(best_params: Mapping[str, float] | None, objective: DesignObjective,
                bounds: Mapping[str, tuple[float, float]]) -> list[dict[str, Any]]:
    """One row per design variable: name, unit, best, base robot's value, and bounds or 'held'/'base'."""
    best = best_design(best_params, objective)
    base = design_of(objective.base_robot)
    rows = []
    for v in DESIGN_VARIABLES:
        if v.name in bounds:
            how = f"{bounds[v.name][0]:.4g} .. {bounds[v.name][1]:.4g}"
        else:
            how = "held" if v.name in objective.fixed else "base"
        rows.append({"name": v.name, "unit": v.unit, "best": None if best is None else best[v.name],
                     "base": base[v.name], "bounds": how})
    return rows
