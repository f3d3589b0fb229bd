"""What a run optimizes: the objective (``crossing`` or ``clearance``) and, under ``--robust N``, a
statistic of it over N perturbed conditions.

- ``crossing``: ``jump_height_m``, the thesis's metric (the rear wheel's height where it crosses the
  step's edge line); discontinuous where a crossing turns near-tangent.
- ``clearance``: ``step_clearance_m``, the continuous clearance of the step.

Every record keeps both values whatever is optimized (``height_m`` is the crossing height, the metric
``step_clearance_m`` the clearance; the store writes both as user attrs); ``Evaluation.value`` holds the
optimized value when it is not the height.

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


def check_robust(n: int | None, stat: str) -> None:
    if n is not None and (isinstance(n, bool) or int(n) != n or not 1 <= n <= MAX_ROBUST_N):
        raise OptimizeError(f"robust: must be an integer number of conditions in [1, {MAX_ROBUST_N}], got {n!r}")
    if stat not in ROBUST_STATS:
        raise OptimizeError(f"robust-stat: unknown {stat!r}; allowed: {', '.join(ROBUST_STATS)}")


def metric_name(objective: str, robust_n: int | None = None, stat: str = "mean") -> str:
    """The study's objective name (optuna-dashboard): ``jump_height_m``, ``step_clearance_m`` or e.g.
    ``q10(step_clearance_m) over 8 conditions``."""
    key = OBJECTIVE_KEYS[check_objective(objective)]
    return key if robust_n is None else f"{stat}({key}) over {robust_n} conditions"


def record_value(record: Evaluation, objective: str) -> float:
    """The record's value of ``objective`` (m); 0.0 for a failed one or a missing/non-finite value."""
    if record.failed:
        return 0.0
    value = record.height_m if objective == "crossing" else record.metrics.get(OBJECTIVE_KEYS[objective])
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


@dataclass(frozen=True)
class Scored:
    """``inner``'s records with the value of ``objective`` as the optimized value (picklable)."""

    inner: Any
    objective: str = "crossing"

    def __post_init__(self) -> None:
        check_objective(self.objective)

    def check_names(self, names: Sequence[str]) -> None:
        check = getattr(self.inner, "check_names", None)
        if check is not None:
            check(names)

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        records = self.inner(param_sets)
        if self.objective == "crossing":
            return records
        return [r if r.failed else replace(r, value=record_value(r, self.objective)) for r in records]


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

    def __post_init__(self) -> None:
        check_objective(self.objective)
        check_robust(len(self.conditions), self.stat)

    @classmethod
    def for_robot(cls, robot: Any, n: int, *, seed: int, objective: str = "crossing", stat: str = "mean",
                  scenario: Any = None, rel: float = ROBUST_REL) -> "RobustObjective":
        """N conditions of ``robot`` drawn as ``pawjump robustness`` draws them (its uncertain fields)."""
        from pawjump.runs.perturb import perturbed_conditions, uncertain_fields

        check_robust(n, stat)
        conditions = perturbed_conditions(robot, int(n), rel, seed, fields=uncertain_fields(robot_value_sources(robot)))
        return cls(tuple(conditions), objective, stat, scenario)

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
        return robust_record(records, [v for _, v in self.conditions], self.objective, self.stat)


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


def robust_record(records: Sequence[Evaluation], voltages_v: Sequence[float], objective: str, stat: str) -> Evaluation:
    """One candidate's record from its conditions' records (see :class:`RobustObjective`)."""
    entries = [{"battery_voltage_v": float(v), "jump_height_m": record_value(r, "crossing"),
                "step_clearance_m": record_value(r, "clearance"), "failed": bool(r.failed)}
               for r, v in zip(records, voltages_v, strict=True)]
    if all(r.failed for r in records):
        failure = Evaluation.failure(f"every one of {len(records)} conditions failed: {records[0].failure_reason}")
        return replace(failure, metrics={"robust_conditions": entries})
    heights = [e["jump_height_m"] for e in entries]
    clearances = [e["step_clearance_m"] for e in entries]
    metrics = {"step_clearance_m": statistic(clearances, stat), "robust_stat": stat, "robust_n": len(entries),
               "robust_min_jump_height_m": float(min(heights)), "robust_failed": sum(e["failed"] for e in entries),
               "robust_conditions": entries}
    values = heights if objective == "crossing" else clearances
    return Evaluation(statistic(heights, stat), False, None, metrics, value=statistic(values, stat))
