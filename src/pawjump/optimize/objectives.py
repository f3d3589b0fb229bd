"""Objectives: picklable callables ``objective(param_sets) -> list[Evaluation]`` (same order).

- :class:`SimulationObjective`: the co-simulation of the eight jump parameters (the default);
- :class:`DesignObjective`: jump parameters plus design variables (thesis section 6.3, Table 6.3), with
  an optional :class:`TipBackPenalty`. A design that cannot be built is a failed evaluation whose reason
  starts ``unbuildable design:``; with a tip-back penalty a tipped-back jump's height is multiplied by
  the penalty factor (0 by default) and the raw height kept as ``unpenalized_jump_height_m`` (the hub
  convention's ``jump_height_hub_m`` alike, raw as ``unpenalized_jump_height_hub_m``).

The synthetic objectives with known maxima are in ``pawjump.optimize.synthetic``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence

from pawjump.robot.design import ALL_NAMES, DESIGN_NAMES, DesignError, design_of, robot_for_design
from pawjump.study.record import Evaluation, measures
from pawjump.optimize.space import OptimizeError
from pawjump.parameters import PARAMETER_NAMES, JumpParams, ParameterError
from pawjump.robot.spec import RobotSpec, RobotSpecError, default_robot
from pawjump.runs.jump import jump_only, simulate, simulate_many


@dataclass(frozen=True)
class SimulationObjective:
    """The co-simulation (``pawjump.runs.jump.simulate_many``).

    Parameter sets that do not form a valid jump (``ParameterError``) are failed evaluations with the
    message as reason; each chunk is simulated serially in its worker (``workers=1``).
    """

    robot: Any = None
    scenario: Any = None

    def check_names(self, names: Sequence[str]) -> None:
        extra = [n for n in names if n not in PARAMETER_NAMES]
        if extra:
            raise OptimizeError(
                f"parameters: the co-simulation objective takes only the jump parameters "
                f"({', '.join(PARAMETER_NAMES)}); got {', '.join(extra)}"
            )

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        records: list[Evaluation | None] = [None] * len(param_sets)
        valid: list[tuple[int, JumpParams]] = []
        for i, values in enumerate(param_sets):
            try:
                valid.append((i, JumpParams.from_mapping(values)))
            except ParameterError as exc:
                records[i] = Evaluation.failure(f"invalid parameters: {exc}")
        if valid:
            results = simulate_many([p for _, p in valid], robot=self.robot, scenario=jump_only(self.scenario), workers=1)
            for (i, _), result in zip(valid, results, strict=True):
                records[i] = record_from_result(result)
        return records  # type: ignore[return-value]


def record_from_result(result: Any) -> Evaluation:
    """A ``JumpResult`` as an Evaluation (metrics: its JSON-able scalar metrics but height, failed and reason,
    which the Evaluation holds in its own fields)."""
    metrics = {str(k): _scalar(v) for k, v in measures(result.metrics).items() if _is_scalar(v)}
    failed = bool(result.failed)
    return Evaluation(
        height_m=0.0 if failed else float(result.jump_height_m),
        failed=failed,
        failure_reason=(result.failure_reason or "failed") if failed else None,
        metrics=metrics,
    )


def _is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, (bool, int, float, str)) or hasattr(value, "item") and getattr(value, "ndim", 0) == 0


def _scalar(value: Any) -> Any:
    return value.item() if hasattr(value, "item") and not isinstance(value, (bool, int, float, str)) else value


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

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        return [self._evaluate(values) for values in param_sets]

    def _evaluate(self, values: Mapping[str, float]) -> Evaluation:
        full = self.individual(values)
        try:
            params = JumpParams.from_mapping({n: full[n] for n in PARAMETER_NAMES})
        except ParameterError as exc:
            return Evaluation.failure(f"invalid parameters: {exc}")
        try:
            robot = robot_for_design(self.base_robot, **{n: full[n] for n in DESIGN_NAMES})
        except RobotSpecError as exc:
            return Evaluation.failure(f"unbuildable design: {exc}")
        record = record_from_result(simulate(params, robot=robot, scenario=jump_only(self.scenario), keep_trace=False))
        return apply_tipback_penalty(record, self.penalty)


def apply_tipback_penalty(record: Evaluation, penalty: TipBackPenalty | None) -> Evaluation:
    """The record with its height multiplied by ``penalty.factor`` if the jump tipped back."""
    if penalty is None or record.failed:
        return record
    tipped = bool(record.metrics.get("tipped_back"))
    height = record.height_m * penalty.factor if tipped else record.height_m
    metrics = {**record.metrics, "unpenalized_jump_height_m": record.height_m, "tipback_penalized": tipped}
    hub = record.metrics.get("jump_height_hub_m")
    if tipped and isinstance(hub, float):   # the hub convention's height is penalized alike
        metrics.update(jump_height_hub_m=hub * penalty.factor, unpenalized_jump_height_hub_m=hub)
    return replace(record, height_m=height, metrics=metrics)
