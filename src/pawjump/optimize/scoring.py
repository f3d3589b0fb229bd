"""What a run optimizes: the objective (``crossing`` or ``clearance``) and, under ``--robust N``, a
statistic of it over N perturbed conditions.

- ``crossing``: ``jump_height_m``, the thesis's metric (the rear wheel's height where it crosses the
  step's edge line); discontinuous where a crossing turns near-tangent.
- ``clearance``: ``step_clearance_m``, the continuous clearance of the step.

Every record keeps both values whatever is optimized (``height_m`` is the crossing height, the metric
``step_clearance_m`` the clearance; the store writes both as user attrs); ``Evaluation.value`` holds the
optimized value when it is not the height.

``height_reference`` (``pawjump.metrics.conventions``) picks the convention of either value: ``tyre``
(the default: ``jump_height_m``, ``step_clearance_m``) or ``hub`` (``jump_height_hub_m``,
``step_clearance_hub_m``, the wheel centres' paths). The record's ``height_m`` stays the tyre crossing;
under ``hub`` the told value is the hub one and each record's metrics say ``height_reference: hub``.

:class:`Scored` wraps any objective and sets the told value; :class:`RobustObjective` evaluates each
candidate under the same N conditions (``pawjump.runs.perturb.perturbed_conditions``, the sampler of
``pawjump robustness``: battery U(36.5, 38.5) V, the robot's uncertain values x U(0.99, 1.01)) and
stores each condition's evaluation in the record's ``robust_conditions`` metric (a list of N entries).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

import numpy as np

from pawjump.metrics.conventions import (DEFAULT_HEIGHT_REFERENCE, HEIGHT_KEYS, HeightReferenceError,
                                         check_height_reference as _check_reference)
from pawjump.optimize.space import OptimizeError
from pawjump.study.record import Evaluation

OBJECTIVE_KEYS: dict[str, str] = {"crossing": "jump_height_m", "clearance": "step_clearance_m"}
OBJECTIVES: tuple[str, ...] = tuple(OBJECTIVE_KEYS)
ROBUST_STATS: tuple[str, ...] = ("mean", "q10")
ROBUST_REL = 0.01              # the robot's uncertain values within +-1 %
MAX_ROBUST_N = 1000


def check_objective(name: str) -> str:
    if name not in OBJECTIVE_KEYS:
        raise OptimizeError(f"objective: unknown {name!r}; allowed: {', '.join(OBJECTIVES)}")
    return name


def check_height_reference(name: str) -> str:
    """``name`` if it is a height convention (tyre, hub), else OptimizeError naming the allowed ones."""
    try:
        return _check_reference(name)
    except HeightReferenceError as exc:
        raise OptimizeError(str(exc)) from None


def objective_key(objective: str, reference: str = DEFAULT_HEIGHT_REFERENCE) -> str:
    """The metrics key of ``objective`` in convention ``reference``: jump_height_m, step_clearance_m,
    jump_height_hub_m or step_clearance_hub_m."""
    crossing, clearance = HEIGHT_KEYS[check_height_reference(reference)]
    return crossing if check_objective(objective) == "crossing" else clearance


def check_robust(n: int | None, stat: str) -> None:
    if n is not None and (isinstance(n, bool) or int(n) != n or not 1 <= n <= MAX_ROBUST_N):
        raise OptimizeError(f"robust: must be an integer number of conditions in [1, {MAX_ROBUST_N}], got {n!r}")
    if stat not in ROBUST_STATS:
        raise OptimizeError(f"robust-stat: unknown {stat!r}; allowed: {', '.join(ROBUST_STATS)}")


def metric_name(objective: str, robust_n: int | None = None, stat: str = "mean",
                reference: str = DEFAULT_HEIGHT_REFERENCE) -> str:
    """The study's objective name (optuna-dashboard): ``jump_height_m``, ``step_clearance_m`` (their
    ``_hub_`` names under the hub reference) or e.g. ``q10(step_clearance_m) over 8 conditions``."""
    key = objective_key(objective, reference)
    return key if robust_n is None else f"{stat}({key}) over {robust_n} conditions"


def record_value(record: Evaluation, objective: str, reference: str = DEFAULT_HEIGHT_REFERENCE) -> float:
    """The record's value of ``objective`` in convention ``reference`` (m); 0.0 for a failed one or a
    missing/non-finite value."""
    if record.failed:
        return 0.0
    tyre_crossing = objective == "crossing" and reference == DEFAULT_HEIGHT_REFERENCE
    value = record.height_m if tyre_crossing else record.metrics.get(objective_key(objective, reference))
    try:
        value = float(value)
    except (TypeError, ValueError):
        return 0.0
    return value if math.isfinite(value) else 0.0


def statistic(values: Sequence[float], stat: str) -> float:
    """mean, or q10 (the 10 % quantile, linear interpolation) of ``values``."""
    data = np.asarray(values, dtype=float)
    if stat == "mean":
        return float(np.mean(data))
    if stat == "q10":
        return float(np.quantile(data, 0.10))
    raise OptimizeError(f"robust-stat: unknown {stat!r}; allowed: {', '.join(ROBUST_STATS)}")


def with_reference(record: Evaluation, reference: str) -> Evaluation:
    """``record`` with ``height_reference`` in its metrics (a user attr of its stored trial) when it is
    not the default convention (a study without it was scored on the tyre paths)."""
    if reference == DEFAULT_HEIGHT_REFERENCE:
        return record
    return replace(record, metrics={**record.metrics, "height_reference": reference})


@dataclass(frozen=True)
class Scored:
    """``inner``'s records with the value of ``objective`` in convention ``height_reference`` as the
    optimized value (picklable)."""

    inner: Any
    objective: str = "crossing"
    height_reference: str = DEFAULT_HEIGHT_REFERENCE

    def __post_init__(self) -> None:
        check_objective(self.objective)
        check_height_reference(self.height_reference)

    def check_names(self, names: Sequence[str]) -> None:
        check = getattr(self.inner, "check_names", None)
        if check is not None:
            check(names)

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        records = self.inner(param_sets)
        if self.objective == "crossing" and self.height_reference == DEFAULT_HEIGHT_REFERENCE:
            return records
        return [with_reference(r if r.failed else replace(r, value=record_value(r, self.objective, self.height_reference)),
                               self.height_reference) for r in records]


@dataclass(frozen=True)
class RobustObjective:
    """Each candidate under ``conditions`` ((robot, battery V) pairs, the same for every candidate).

    The record: ``height_m`` is ``stat`` of the conditions' crossing heights, metric ``step_clearance_m``
    ``stat`` of their clearances, ``value`` ``stat`` of the optimized objective; ``robust_conditions``
    lists each condition's battery_voltage_v, jump_height_m, step_clearance_m and failed. A failed
    condition counts as 0 m; the candidate fails only if every condition fails. Invalid parameters fail.
    """

    conditions: tuple[tuple[Any, float], ...]
    objective: str = "crossing"
    stat: str = "mean"
    scenario: Any = None
    height_reference: str = DEFAULT_HEIGHT_REFERENCE

    def __post_init__(self) -> None:
        check_objective(self.objective)
        check_robust(len(self.conditions), self.stat)
        check_height_reference(self.height_reference)

    @classmethod
    def for_robot(cls, robot: Any, n: int, *, seed: int, objective: str = "crossing", stat: str = "mean",
                  scenario: Any = None, rel: float = ROBUST_REL,
                  height_reference: str = DEFAULT_HEIGHT_REFERENCE) -> "RobustObjective":
        """N conditions of ``robot`` drawn as ``pawjump robustness`` draws them (its uncertain fields)."""
        from pawjump.runs.perturb import perturbed_conditions, uncertain_fields

        check_robust(n, stat)
        conditions = perturbed_conditions(robot, int(n), rel, seed, fields=uncertain_fields(robot_value_sources(robot)))
        return cls(tuple(conditions), objective, stat, scenario, height_reference)

    def check_names(self, names: Sequence[str]) -> None:
        from pawjump.optimize.objectives import SimulationObjective

        SimulationObjective().check_names(names)

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        return [self._evaluate(values) for values in param_sets]

    def _evaluate(self, values: Mapping[str, float]) -> Evaluation:
        from pawjump.optimize.objectives import record_from_result
        from pawjump.parameters import JumpParams, ParameterError
        from pawjump.runs.perturb import simulate_conditions

        try:
            params = JumpParams.from_mapping(values)
        except ParameterError as exc:
            return Evaluation.failure(f"invalid parameters: {exc}")
        results = simulate_conditions(params, self.conditions, scenario=self.scenario, workers=1)
        records = [record_from_result(r) for r in results]
        return robust_record(records, [v for _, v in self.conditions], self.objective, self.stat, self.height_reference)


def robot_value_sources(robot: Any) -> dict[str, str]:
    """The sources of a robot's values (which are uncertain): its bundled file's, by the robot's name;
    for any other robot the bundled PAW's (the same fields are measured or calibrated there)."""
    from importlib import resources

    from pawjump.robot.spec import BUNDLED_ROBOTS
    from pawjump.robot.sources import robot_sources, sources_from_text

    file = BUNDLED_ROBOTS.get(getattr(robot, "name", ""))
    if file is None:
        return robot_sources(None)
    return sources_from_text(resources.files("pawjump.robots").joinpath(file).read_text())


def robust_record(records: Sequence[Evaluation], voltages_v: Sequence[float], objective: str, stat: str,
                  reference: str = DEFAULT_HEIGHT_REFERENCE) -> Evaluation:
    """One candidate's record from its conditions' records (see :class:`RobustObjective`); under the hub
    ``reference`` each condition also lists its hub values, the metrics hold their statistics, and the
    value is ``stat`` of the hub objective."""
    entries = [_condition_entry(r, v, reference) for r, v in zip(records, voltages_v, strict=True)]
    if all(r.failed for r in records):
        failure = Evaluation.failure(f"every one of {len(records)} conditions failed: {records[0].failure_reason}")
        return with_reference(replace(failure, metrics={"robust_conditions": entries}), reference)
    heights = [e["jump_height_m"] for e in entries]
    clearances = [e["step_clearance_m"] for e in entries]
    metrics = {"step_clearance_m": statistic(clearances, stat), "robust_stat": stat, "robust_n": len(entries),
               "robust_min_jump_height_m": float(min(heights)), "robust_failed": sum(e["failed"] for e in entries),
               "robust_conditions": entries}
    if reference != DEFAULT_HEIGHT_REFERENCE:
        metrics.update({key: statistic([e[key] for e in entries], stat) for key in HEIGHT_KEYS[reference]})
    values = [e[objective_key(objective, reference)] for e in entries]
    return with_reference(Evaluation(statistic(heights, stat), False, None, metrics, value=statistic(values, stat)),
                          reference)


def _condition_entry(record: Evaluation, voltage_v: float, reference: str) -> dict[str, Any]:
    """One condition of a robust record: its battery voltage, tyre values, failed flag (and hub values)."""
    entry = {"battery_voltage_v": float(voltage_v), "jump_height_m": record_value(record, "crossing"),
             "step_clearance_m": record_value(record, "clearance"), "failed": bool(record.failed)}
    if reference != DEFAULT_HEIGHT_REFERENCE:
        entry.update({key: record_value(record, objective, reference)
                      for objective, key in zip(("crossing", "clearance"), HEIGHT_KEYS[reference])})
    return entry
