"""Run planning: what a run searches and with what (its plan), and the one way to start a run.

:func:`plan_design` turns design options (searched design variables, held values, a tip-back penalty, a
base robot) into a space and a :class:`~pawjump.optimize.objectives.DesignObjective`; :func:`run_study`
builds the configuration a resume must match (design included), opens the study and runs the driver.
The CLI and the benchmarks (bench/*.py) start every run through :func:`run_study`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping

from pawjump.study import store
from pawjump.robot.design import ALL_NAMES, DESIGN_NAMES, DesignError, design_bounds, design_of, robot_for_design
from pawjump.optimize import driver
from pawjump.optimize.evaluators import Evaluator, Objective
from pawjump.optimize.objectives import DesignObjective, TipBackPenalty
from pawjump.optimize.registry import OptimizerSettings, make_optimizer
from pawjump.optimize.space import OptimizeError, SearchSpace
from pawjump.study.provenance import run_provenance
from pawjump.optimize.scoring import (DEFAULT_HEIGHT_REFERENCE, ROBUST_REL, RobustObjective, Scored,
                                     check_height_reference, check_objective, check_robust, metric_name)
from pawjump.robot.spec import RobotSpec, default_robot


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


@dataclass(frozen=True)
class RunPlan:
    """Everything a run is started from: optimizer settings, space, objective, budget and where it is stored."""

    settings: OptimizerSettings
    space: SearchSpace
    objective: Objective
    storage_url: str
    study_name: str
    budget: int | None = None          # stop once this many evaluations are stored (None: the stop rules)
    design: DesignPlan | None = None   # a design run (--design, held variables, --penalize-tipback, --robot)
    scoring: "Scoring | None" = None   # what is optimized (None: the crossing height, nominal conditions)
    robot: RobotSpec | None = None     # the robot simulated (recorded with the study; None: no robot, e.g. synthetic)
    timestep_s: float | None = None    # the simulation step (recorded with the study)

    def resume_config(self) -> dict[str, Any]:
        """The JSON-able settings stored with the study; a resumed run must give the same (design included)."""
        config = self.settings.resume_config(self.space)
        if self.design is not None:
            config["design"] = self.design.config()
        if self.scoring is not None and not self.scoring.is_default:
            config["scoring"] = self.scoring.config()
        return config

    @property
    def objective_name(self) -> str:
        return (self.scoring or Scoring()).metric_name

    def provenance(self) -> dict[str, Any]:
        """What the study records about this run (``pawjump.study.provenance.run_provenance``)."""
        return run_provenance(self.robot, timestep_s=self.timestep_s)


@dataclass(frozen=True)
class Scoring:
    """What a run optimizes: ``objective`` (crossing, clearance) in the ``height_reference`` convention
    (tyre, hub) and, with ``robust_n``, ``robust_stat`` of it over that many perturbed conditions drawn with
    ``robust_seed`` (``pawjump.optimize.scoring``). A hub reference is stored in the study's config
    (``scoring.height_reference``); a study without one was scored on the tyre paths."""

    objective: str = "crossing"
    robust_n: int | None = None
    robust_stat: str = "mean"
    robust_seed: int = 0
    height_reference: str = DEFAULT_HEIGHT_REFERENCE

    def __post_init__(self) -> None:
        check_objective(self.objective)
        check_robust(self.robust_n, self.robust_stat)
        check_height_reference(self.height_reference)

    @property
    def is_default(self) -> bool:
        return (self.objective == "crossing" and self.robust_n is None
                and self.height_reference == DEFAULT_HEIGHT_REFERENCE)

    @property
    def metric_name(self) -> str:
        return metric_name(self.objective, self.robust_n, self.robust_stat, self.height_reference)

    def config(self) -> dict[str, Any]:
        out: dict[str, Any] = {"objective": self.objective}
        if self.robust_n is not None:
            out.update(robust_n=int(self.robust_n), robust_stat=self.robust_stat, robust_seed=int(self.robust_seed),
                       robust_rel=ROBUST_REL)
        if self.height_reference != DEFAULT_HEIGHT_REFERENCE:
            out["height_reference"] = self.height_reference
        return out

    def wrap(self, objective: Any, *, robot: Any = None, scenario: Any = None) -> Any:
        """``objective`` scored by this: a robust objective of ``robot`` under ``robust_n``, else
        ``objective`` with the chosen value told (``Scored``)."""
        if self.robust_n is not None:
            return RobustObjective.for_robot(robot if robot is not None else default_robot(), self.robust_n,
                                             seed=self.robust_seed, objective=self.objective,
                                             stat=self.robust_stat, scenario=scenario,
                                             height_reference=self.height_reference)
        plain = self.objective == "crossing" and self.height_reference == DEFAULT_HEIGHT_REFERENCE
        return objective if plain else Scored(objective, self.objective, self.height_reference)


def run_study(plan: RunPlan, evaluator: Evaluator, *, resume: bool,
              on_generation: driver.GenerationCallback | None = None,
              on_evaluations: driver.EvaluationCallback | None = None,
              storage: Any = None) -> driver.RunResult:
    """Open the plan's study (``resume``: it must exist with the same configuration; otherwise it must not
    exist) and run the plan's optimizer on ``evaluator`` until it stops or the budget is stored.

    ``storage``: the plan's storage already opened (an ``optuna`` RDBStorage of ``plan.storage_url``), or
    None to open it here.

    Raises ``store.StoreError`` before any evaluation when the study cannot be opened as asked.
    """
    study = store.open_study(plan.storage_url if storage is None else storage, plan.study_name, config=plan.resume_config(), resume=resume,
                             objective_name=plan.objective_name, provenance=plan.provenance())
    return driver.run(make_optimizer(plan.settings, plan.space), evaluator, study, budget=plan.budget,
                      on_generation=on_generation, on_evaluations=on_evaluations)
