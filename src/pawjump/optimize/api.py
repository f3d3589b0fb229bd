"""The public entry point of optimization: :func:`optimize_jump`, what ``pawjump optimize`` runs, as one call.

It builds the same plan as the command line (``pawjump.optimize.plan``: space, objective, settings,
provenance), opens the study (an in-memory store unless ``storage`` names one) and runs the driver.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from pawjump.optimize.space import OptimizeError

Bounds = Mapping[str, tuple[float, float]]


@dataclass(frozen=True)
class OptimizationResult:
    """What :func:`optimize_jump` found.

    Attributes:
        best_height_m: the best value of the optimized objective (m; the crossing height by default).
        best_params: the parameters of that best evaluation (name -> value, registry units), or None
            when no evaluation succeeded.
        best_jump_height_m: the best crossing height (``jump_height_m``, m) evaluated, whatever was optimized.
        evaluations: evaluations in the study at the end (resumed ones included).
        generations: generations (batches) told to the optimizer.
        stop_reasons: why the run stopped (``{"generations": 50}``, ``{"evaluations": 60}``, ...).
        optimizer: the optimizer's name (``ga``, ``cmaes``, ...).
        robot: the robot's name.
        study: the study's name in the store.
        storage: the store's URL (None: the in-memory store, gone when the process ends).
        warnings: sentences about the result (e.g. every evaluation scored the same).
        run: the driver's full record (``pawjump.optimize.driver.RunResult``: history per generation,
            timings).
    """

    best_height_m: float
    best_params: dict[str, float] | None
    best_jump_height_m: float
    evaluations: int
    generations: int
    stop_reasons: dict[str, Any]
    optimizer: str
    robot: str
    study: str
    storage: str | None
    warnings: tuple[str, ...]
    run: Any

    def to_dict(self) -> dict[str, Any]:
        """Every field but ``run``, JSON-able."""
        return {"best_height_m": self.best_height_m, "best_params": self.best_params,
                "best_jump_height_m": self.best_jump_height_m, "evaluations": self.evaluations,
                "generations": self.generations, "stop_reasons": dict(self.stop_reasons),
                "optimizer": self.optimizer, "robot": self.robot, "study": self.study, "storage": self.storage,
                "warnings": list(self.warnings)}


def optimize_jump(
    *,
    optimizer: str = "ga",
    evaluations: int | None = None,
    generations: int | None = None,
    population: int = 30,
    seed: int = 0,
    robot: Any = None,
    bounds: Bounds | str | None = None,
    start: str | None = "manual",
    objective: str = "crossing",
    storage: str | None = None,
    study: str | None = None,
    resume: bool = False,
    workers: int = 0,
) -> OptimizationResult:
    """Optimize the running jump of ``robot`` (thesis section 5.3), as ``pawjump optimize`` does.

    Args:
        optimizer: ``ga`` (the thesis GA), ``cmaes``, ``tpe``, ``gp``, ``optuna-gp``, ``cmaes-ipop``,
            ``lq-cmaes`` or ``auto`` (``pawjump.optimize.OPTIMIZER_NAMES``).
        evaluations: stop once this many evaluations are stored (at least 1).
        generations: stop after this many generations; default 50 when ``evaluations`` is not given.
        population: individuals per generation (the batch size of every optimizer).
        seed: random seed, a non-negative integer (runs are reproducible).
        robot: a bundled robot's name (``paw``, ``paw-light-drive``, ``wlq-light``), a TOML file or a
            ``RobotSpec``; None: the bundled PAW, whose thesis presets do not take off (docs/calibration.md).
        bounds: ``{name: (lower, upper)}`` replacing Table 5.4 bounds of the jump parameters, or ``"wide"``:
            each parameter's physical limits (``pawjump.parameters.WIDE_BOUNDS``).
        start: the preset whose eight jump parameters seed the search (``manual``, ``optimized``,
            ``physical-wide``, a behaviour preset) or None.
        objective: ``crossing`` (``jump_height_m``, the thesis metric) or ``clearance`` (``step_clearance_m``).
        storage: an SQLAlchemy URL or SQLite file to store every trial in (``pawjump analyze`` reads it);
            None: an in-memory store.
        study: the study's name; default ``paw-OPTIMIZER-seedSEED`` (``design-...`` with a robot).
        resume: continue ``study`` in ``storage`` (it must exist, started with the same settings).
        workers: local worker threads (0: in this process).

    Returns:
        The best jump found and how the run went (:class:`OptimizationResult`).

    Raises:
        pawjump.optimize.OptimizeError: a setting outside its allowed values, named with the allowed range.
        pawjump.study.store.StoreError: the study cannot be opened as asked (exists, or missing on resume).

    Example:
        >>> import pawjump.optimize
        >>> best = pawjump.optimize.optimize_jump(optimizer="cmaes", evaluations=20, population=10,
        ...                                       robot="paw-light-drive")  # doctest: +SKIP
        >>> best.best_height_m > 0  # doctest: +SKIP
        True
    """
    import optuna

    from pawjump.optimize import driver
    from pawjump.optimize.evaluators import make_evaluator
    from pawjump.optimize.registry import make_optimizer
    from pawjump.optimize.report import flat_scores_warnings
    from pawjump.study import store

    plan = _plan(optimizer=optimizer, evaluations=evaluations, generations=generations, population=population,
                 seed=seed, robot=robot, bounds=bounds, start=start, objective=objective, storage=storage, study=study)
    backend = optuna.storages.InMemoryStorage() if storage is None else plan.storage_url
    opened = store.open_study(backend, plan.study_name, config=plan.resume_config(), resume=resume,
                              objective_name=plan.objective_name, provenance=plan.provenance())
    evaluator = make_evaluator(plan.objective, workers=workers)
    try:
        result = driver.run(make_optimizer(plan.settings, plan.space), evaluator, opened, budget=plan.budget)
    finally:
        evaluator.close()
    return OptimizationResult(
        best_height_m=result.best_height_m, best_params=result.best_params,
        best_jump_height_m=result.best_jump_height_m, evaluations=result.evaluations,
        generations=result.generations, stop_reasons=dict(result.stop_reasons), optimizer=plan.settings.optimizer,
        robot=plan.robot.name, study=plan.study_name, storage=None if storage is None else plan.storage_url,
        warnings=tuple(flat_scores_warnings(result, hint="try bounds='wide', start='physical-wide', or "
                                                         "robot='paw-light-drive'")), run=result)


def _plan(*, optimizer, evaluations, generations, population, seed, robot, bounds, start, objective, storage, study):
    """The command line's plan (``pawjump.optimize.plan.RunPlan``) for these settings."""
    from pawjump.optimize.objectives import SimulationObjective
    from pawjump.optimize.plan import RunPlan, Scoring, plan_design
    from pawjump.optimize.registry import OptimizerSettings, make_optimizer
    from pawjump.optimize.base import StopRules
    from pawjump.optimize.space import default_space
    from pawjump.robot.spec import RobotSpec, default_robot, load_robot
    from pawjump.runs.jump import DEFAULT_TIMESTEP_S
    from pawjump.study.store import storage_url

    if evaluations is not None and (int(evaluations) != evaluations or evaluations < 1):
        raise OptimizeError(f"evaluations: must be a positive integer, got {evaluations}")
    if generations is None and evaluations is None:
        generations = 50
    overrides = _bounds(bounds)
    if robot is None:
        design, spec = None, default_robot()
        space = default_space().with_bounds(overrides)
    else:
        spec = robot if isinstance(robot, RobotSpec) else load_robot(robot)
        design = plan_design(default_space(), robot=spec, design_names=(), overrides=overrides, penalty=None)
        space = design.space
    settings = OptimizerSettings(optimizer=optimizer, population=population, seed=seed, start=start,
                                 stop_rules=StopRules(generations=generations),
                                 start_overrides=design.start_overrides if design is not None else None)
    make_optimizer(settings, space)   # checks the start preset and the settings before any work
    scoring = Scoring(objective)
    base = design.objective if design is not None else SimulationObjective()
    wrapped = scoring.wrap(base, robot=spec)
    wrapped.check_names(space.names)
    name = study or f"{'paw' if design is None else 'design'}-{settings.optimizer}-seed{settings.seed}"
    url = storage_url(storage) if storage is not None else "sqlite:///:memory:"
    return RunPlan(settings, space, wrapped, url, name, evaluations, design, scoring, robot=spec,
                   timestep_s=DEFAULT_TIMESTEP_S)


def _bounds(bounds: Bounds | str | None) -> dict[str, tuple[float, float]]:
    from pawjump.parameters import wide_bounds

    if bounds is None:
        return {}
    if isinstance(bounds, str):
        if bounds != "wide":
            raise OptimizeError(f"bounds: expected a mapping name -> (lower, upper) or 'wide', got {bounds!r}")
        return wide_bounds()
    out = {}
    for name, pair in bounds.items():
        try:
            lower, upper = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise OptimizeError(f"bounds: {name}: expected (lower, upper), got {pair!r}") from None
        out[name] = (lower, upper)
    return out
