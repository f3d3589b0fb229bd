"""``--optimizer auto``: a cheap global phase, then local IPOP-CMA-ES from its best point.

Phase 1 asks ``global_n`` points of a scrambled Sobol sequence (scipy.stats.qmc) over the box, the seed
individual (the manual preset by default) first (recipe ``sobol-cma``), or of Optuna's TPE (``tpe-cma``);
phase 2 runs pycma's CMA-ES (``cmaes.CMAES``) from the
best point so far, with step size ``sigma0`` (unit-cube coordinates), pycma's default population for
the dimension and IPOP restarts. Every component is picked deterministically from the run's seed
(:func:`auto_plan`): the Sobol scramble seed and the CMA-ES seed are drawn from
``numpy.random.default_rng(seed)``; the recipe (sizes, sigma0) is the one the benchmark chose
(docs/optimization.md, bench/optimizers.py). The plan is stored in the study's configuration.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from pawjump.optimize.base import BestTracker, StopRules, TrackedOptimizer, clean_heights, start_vector
from pawjump.optimize.cmaes import CMAES
from pawjump.optimize.space import OptimizeError, SearchSpace

# The recipes the benchmark compared (docs/optimization.md); RECIPE is the one ``auto`` uses.
# global sampler, evaluations in phase 1, its batch, phase-2 CMA-ES step size (unit cube), IPOP restarts
RECIPES: dict[str, dict[str, Any]] = {
    "sobol-cma": dict(global_sampler="sobol", global_n=32, global_batch=16, sigma0=0.15, restarts=4),
    "tpe-cma": dict(global_sampler="tpe", global_n=120, global_batch=10, sigma0=0.10, restarts=4),
}
RECIPE = "sobol-cma"


@dataclass(frozen=True)
class AutoPlan:
    """The components of one ``auto`` run (all JSON-able)."""

    global_sampler: str
    global_n: int
    global_batch: int
    global_seed: int
    local: str
    local_seed: int
    local_population: int
    sigma0: float
    restarts: int

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def default_cma_population(dimension: int) -> int:
    """pycma's default population, 4 + floor(3 ln n)."""
    return 4 + int(3 * math.log(dimension))


def auto_plan(seed: int, dimension: int) -> AutoPlan:
    """The components ``auto`` uses for ``seed`` in a space of ``dimension`` variables (deterministic)."""
    if int(seed) != seed or seed < 0:
        raise OptimizeError(f"seed: must be a non-negative integer, got {seed}")
    if dimension < 1:
        raise OptimizeError(f"space: needs at least one variable, got {dimension}")
    rng = np.random.default_rng(int(seed))
    global_seed, local_seed = (int(v) for v in rng.integers(0, 2**31 - 2, size=2))
    return AutoPlan(**RECIPES[RECIPE], global_seed=global_seed, local="cmaes-ipop", local_seed=local_seed,
                    local_population=default_cma_population(dimension))


class AutoOptimizer(TrackedOptimizer):
    name = "auto"

    def __init__(self, space: SearchSpace, *, seed: int = 0, start: Mapping[str, float] | None = None,
                 stop_rules: StopRules = StopRules(), plan: AutoPlan | None = None) -> None:
        self.space = space
        self.plan = plan or auto_plan(seed, len(space))
        self._rules = stop_rules
        self._tracker = BestTracker()
        self._global_n = self.plan.global_n
        self._sobol: list[dict[str, float]] = []
        self._sampler = None
        if self.plan.global_sampler == "sobol":
            from scipy.stats import qmc

            unit = qmc.Sobol(d=len(space), scramble=True, seed=self.plan.global_seed).random(self.plan.global_n)
            x0 = start_vector(space, start, clip=True)
            if x0 is not None:
                unit[0] = space.to_unit(x0)
            self._sobol = [space.mapping(space.from_unit(u)) for u in unit]
        elif self.plan.global_sampler == "tpe":
            from pawjump.optimize.optuna_samplers import OptunaSamplerOptimizer

            self._sampler = OptunaSamplerOptimizer(space, sampler="tpe", population=self.plan.global_batch,
                                                   seed=self.plan.global_seed, start=start,
                                                   stop_rules=StopRules(generations=None))
        else:
            raise OptimizeError(f"auto: unknown global sampler {self.plan.global_sampler!r}; allowed: sobol, tpe")
        self._local: CMAES | None = None
        self._asked: list[dict[str, float]] | None = None

    @property
    def phase(self) -> str:
        return "global" if self._local is None and self._tracker.evaluations < self._global_n else "local"

    @property
    def population(self) -> int:
        return self.plan.global_batch if self.phase == "global" else self._local_optimizer().population

    def _local_optimizer(self) -> CMAES:
        if self._local is None:
            p = self.plan
            self._local = CMAES(self.space, population=p.local_population, seed=p.local_seed,
                                start=self._tracker.best_params, sigma0=p.sigma0, restarts=p.restarts,
                                stop_rules=StopRules(generations=None))
        return self._local

    def ask(self) -> list[dict[str, float]]:
        self._check_can_ask()
        if self.phase == "global" and self._sampler is not None:
            self._asked = self._sampler.ask()
        elif self.phase == "global":
            done = self._tracker.evaluations
            self._asked = [dict(p) for p in self._sobol[done:done + self.plan.global_batch]]
        else:
            self._asked = self._local_optimizer().ask()
        return [dict(p) for p in self._asked]

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None:
        self._check_can_tell()
        values = clean_heights(heights, len(self._asked))
        if self._local is not None:
            self._local.tell(param_sets, values)
        elif self._sampler is not None:
            self._sampler.tell(param_sets, values)
        self._tracker.update(list(param_sets), values)
        self._asked = None
