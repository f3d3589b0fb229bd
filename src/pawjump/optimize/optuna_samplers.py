"""Optuna samplers (TPE, and Optuna's GP sampler as ``optuna-gp``) behind the ask/tell interface.

The sampler runs on an in-memory Optuna study of its own, asked a whole batch at a time (constant liar
for the pending trials); the evaluation store is a separate study written by the driver, so resume works
the same way for every optimizer (replay, see driver.py). The first trial is the seed individual clipped
into the bounds; the first batch is otherwise random (``n_startup_trials = population``).
"""

from __future__ import annotations

import contextlib
import logging
import warnings
from typing import Iterator, Mapping, Sequence


from pawjump.optimize.base import (BestTracker, StopRules, TrackedOptimizer, check_population, clean_heights,
                                  start_vector)
from pawjump.optimize.space import OptimizeError, SearchSpace


@contextlib.contextmanager
def quiet_optuna() -> Iterator[None]:
    """Silence Optuna's per-trial INFO log and experimental warnings for the duration of a call."""
    logger = logging.getLogger("optuna")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        logger.setLevel(level)


def make_sampler(name: str, *, seed: int, n_startup_trials: int):
    import optuna

    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=n_startup_trials, multivariate=True, constant_liar=True)
    if name == "gp":
        try:
            import torch  # noqa: F401 - Optuna's GPSampler needs it
        except ImportError as exc:
            raise OptimizeError("optimizer optuna-gp needs PyTorch: pip install 'pawjump[gp]' "
                                "(torch==2.13.0, the CPU build)") from exc
        # the co-simulation is deterministic: no observation noise to learn
        return optuna.samplers.GPSampler(seed=seed, n_startup_trials=n_startup_trials, deterministic_objective=True)
    raise OptimizeError(f"optuna sampler: unknown {name!r}; allowed: tpe, gp")


class OptunaSamplerOptimizer(TrackedOptimizer):
    def __init__(
        self,
        space: SearchSpace,
        *,
        sampler: str = "tpe",
        population: int = 30,
        seed: int = 0,
        start: Mapping[str, float] | None = None,
        stop_rules: StopRules = StopRules(),
    ) -> None:
        import optuna
        from optuna.distributions import FloatDistribution

        self.name = sampler
        self.space = space
        self.population = check_population(population)
        self._rules = stop_rules
        self._tracker = BestTracker()
        self._distributions = {v.name: FloatDistribution(v.lower, v.upper) for v in space.variables}
        with quiet_optuna():
            self._study = optuna.create_study(
                direction="maximize",
                sampler=make_sampler(sampler, seed=seed, n_startup_trials=self.population),
                storage=optuna.storages.InMemoryStorage(),
            )
            x0 = start_vector(space, start, clip=True)
            if x0 is not None:
                self._study.enqueue_trial(space.mapping(x0))
        self._asked: list | None = None

    def ask(self) -> list[dict[str, float]]:
        self._check_can_ask()
        with quiet_optuna():
            self._asked = [self._study.ask(self._distributions) for _ in range(self.population)]
        return [{n: float(t.params[n]) for n in self.space.names} for t in self._asked]

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None:
        self._check_can_tell()
        values = clean_heights(heights, len(self._asked))
        with quiet_optuna():
            for trial, value in zip(self._asked, values):
                self._study.tell(trial, float(value))
        self._tracker.update(list(param_sets), values)
        self._asked = None

