"""Optimizer names and settings: the one place that turns CLI/benchmark settings into an optimizer."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from pawjump.optimize.base import Optimizer, StopRules, check_population
from pawjump.optimize.space import OptimizeError, SearchSpace
from pawjump.behaviours.presets import PRESETS

OPTIMIZER_NAMES: tuple[str, ...] = ("ga", "cmaes", "tpe", "gp", "optuna-gp", "cmaes-ipop", "auto", "lq-cmaes")


def check_optimizer_name(name: str) -> str:
    if name not in OPTIMIZER_NAMES:
        raise OptimizeError(f"optimizer: unknown {name!r}; allowed: {', '.join(OPTIMIZER_NAMES)}")
    return name


def start_preset(name: str | None, space: SearchSpace,
                 overrides: Mapping[str, float] | None = None) -> dict[str, float] | None:
    """The seed individual: any preset's eight jump parameters ('manual', Table 5.3, the default; a behaviour
    preset's are its jump preset with its own overrides) or None ('none').

    Extra (design) variables of the space, absent from the presets, take ``overrides`` (e.g. the base
    robot's d, l, k, m) or else start at the middle of their bounds.
    """
    if name is None or name == "none":
        return None
    if name not in PRESETS:
        raise OptimizeError(f"start: unknown preset {name!r}; allowed: none, jump presets: "
                            f"{', '.join(PRESETS.jump)}; behaviour presets (their eight jump parameters): "
                            f"{', '.join(PRESETS.behaviours)}")
    values = PRESETS.jump_params(name).as_dict()   # a behaviour preset: its jump preset with its own overrides
    start = {n: values[n] for n in space.names if n in values}
    for v in space.variables:
        if v.name not in values:
            start[v.name] = 0.5 * (v.lower + v.upper)
    start.update({n: float(x) for n, x in (overrides or {}).items() if n in start})
    return start


@dataclass(frozen=True)
class OptimizerSettings:
    """Everything that shapes an optimizer's trajectory (so a resume must match it), plus stop rules."""

    optimizer: str = "ga"
    population: int = 30
    seed: int = 0
    start: str | None = "manual"
    ga_k: Mapping[str, float] | float = 1.0
    ga_clip: bool = False
    reevaluate_survivors: bool = False
    stop_rules: StopRules = field(default_factory=StopRules)
    start_overrides: Mapping[str, float] | None = None   # seed values of extra (design) variables

    def __post_init__(self) -> None:
        check_optimizer_name(self.optimizer)
        check_population(self.population)
        if int(self.seed) != self.seed or self.seed < 0:
            raise OptimizeError(f"seed: must be a non-negative integer, got {self.seed}")

    def resume_config(self, space: SearchSpace) -> dict[str, Any]:
        """The JSON-able settings stored with the study; a resumed run must give the same."""
        config: dict[str, Any] = {
            "optimizer": self.optimizer,
            "population": self.population,
            "seed": int(self.seed),
            "start": self.start,
            "space": space.as_triples(),
        }
        if self.start_overrides:
            config["start_overrides"] = {n: float(v) for n, v in sorted(self.start_overrides.items())}
        if self.optimizer == "auto":
            from pawjump.optimize.auto import auto_plan

            config["auto_plan"] = auto_plan(self.seed, len(space)).as_dict()
        if self.optimizer == "ga":
            config.update(
                ga_k=dict(self.ga_k) if isinstance(self.ga_k, Mapping) else float(self.ga_k),
                ga_clip=self.ga_clip,
                reevaluate_survivors=self.reevaluate_survivors,
            )
        return config


def make_optimizer(settings: OptimizerSettings, space: SearchSpace) -> Optimizer:
    """The ask/tell optimizer ``settings.optimizer`` names, over ``space``, seeded by ``settings.start``.

    Raises ``OptimizeError`` naming the setting (an unknown optimizer, a start preset outside the space, a
    GA spread for a variable not searched) before any evaluation.
    """
    start = start_preset(settings.start, space, settings.start_overrides)
    common = dict(seed=settings.seed, start=start, stop_rules=settings.stop_rules)
    if settings.optimizer == "ga":
        from pawjump.optimize.ga import GAConfig, ThesisGA

        config = GAConfig(population=settings.population, k=settings.ga_k, clip=settings.ga_clip,
                          reevaluate_survivors=settings.reevaluate_survivors)
        return ThesisGA(space, config=config, **common)
    if settings.optimizer in ("cmaes", "cmaes-ipop"):
        from pawjump.optimize.cmaes import CMAES

        restarts = 9 if settings.optimizer == "cmaes-ipop" else 0
        optimizer = CMAES(space, population=settings.population, restarts=restarts, **common)
        optimizer.name = settings.optimizer
        return optimizer
    if settings.optimizer == "auto":
        from pawjump.optimize.auto import AutoOptimizer

        return AutoOptimizer(space, **common)
    if settings.optimizer == "lq-cmaes":
        from pawjump.optimize.lqcmaes import LQCMAES

        # lq-CMA-ES asks one evaluation at a time: its stop rules count evaluations, so a generation of
        # the settings is ``population`` of them (the same budget as the batch optimizers)
        rules = settings.stop_rules
        per = settings.population
        common["stop_rules"] = StopRules(
            generations=None if rules.generations is None else rules.generations * per,
            goal_height_m=rules.goal_height_m,
            patience=None if rules.patience is None else rules.patience * per)
        return LQCMAES(space, **common)
    if settings.optimizer == "tpe":
        from pawjump.optimize.optuna_samplers import OptunaSamplerOptimizer

        return OptunaSamplerOptimizer(space, sampler="tpe", population=settings.population, **common)
    if settings.optimizer == "optuna-gp":
        from pawjump.optimize.optuna_samplers import OptunaSamplerOptimizer

        return OptunaSamplerOptimizer(space, sampler="gp", population=settings.population, **common)
    from pawjump.optimize.gp import GaussianProcessOptimizer

    return GaussianProcessOptimizer(space, population=settings.population, **common)
