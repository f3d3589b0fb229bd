"""CMA-ES (pycma) behind the ask/tell interface, maximizing jump height.

pycma works on the unit cube (each variable scaled by its bounds) with pycma's own bound handling, so
every asked set lies within the bounds. The start is the seed individual clipped into the bounds (the
cube's centre without one), with step size ``sigma0`` in unit-cube coordinates. pycma draws from NumPy's
global random state; this wrapper keeps that state of its own and restores the caller's after every call,
so nothing outside sees or disturbs it. pycma's stops on flat or unchanging heights are switched off
(a generation of failed jumps is all zeros); its other stops (e.g. ``tolx``) are reported as ``cma_*``.

``restarts`` > 0 gives IPOP-CMA-ES (Auger & Hansen 2005, as pycma's ``fmin2(restarts=..., incpopsize=2)``
does it, here in the ask/tell loop the driver needs): when pycma stops, a new pycma strategy starts from
a uniformly random point of the cube (drawn from this wrapper's own random state) with ``incpopsize``
times the population, until the restarts are used up; the best so far is kept across restarts.
"""

from __future__ import annotations

import contextlib
import io
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from pawjump.optimize.base import (BestTracker, StopRules, TrackedOptimizer, check_population, clean_heights,
                                  start_vector)
from pawjump.optimize.space import OptimizeError, SearchSpace


class CMAES(TrackedOptimizer):
    name = "cmaes"

    def __init__(
        self,
        space: SearchSpace,
        *,
        population: int = 30,
        seed: int = 0,
        start: Mapping[str, float] | None = None,
        sigma0: float = 0.25,
        stop_rules: StopRules = StopRules(),
        restarts: int = 0,
        incpopsize: float = 2.0,
    ) -> None:
        if not (0 < sigma0 <= 1):
            raise OptimizeError(f"sigma0: must be in (0, 1] (unit-cube step size), got {sigma0}")
        if int(restarts) != restarts or restarts < 0:
            raise OptimizeError(f"restarts: must be a non-negative integer, got {restarts}")
        if not incpopsize >= 1:
            raise OptimizeError(f"incpopsize: must be at least 1, got {incpopsize}")
        self.space = space
        self.population = check_population(population)
        self._rules = stop_rules
        self._tracker = BestTracker()
        self._sigma0, self._restarts_left, self._incpopsize = float(sigma0), int(restarts), float(incpopsize)
        self.restarts_done = 0
        x0 = start_vector(space, start, clip=True)
        x0_unit = np.full(len(space), 0.5) if x0 is None else space.to_unit(x0)
        # pycma treats seed 0 as "from the clock": shift so every integer seed is reproducible
        self._seed = int(seed) % (2**31 - 2) + 1
        self._random_state = np.random.RandomState(self._seed).get_state()
        self._es = self._strategy(x0_unit, self.population, self._seed)
        self._asked: list[np.ndarray] | None = None

    def _strategy(self, x0_unit: np.ndarray, popsize: int, seed: int):
        import cma

        options = {"popsize": popsize, "seed": seed, "bounds": [0.0, 1.0],
                   "verbose": -9, "verb_disp": 0, "verb_log": 0,
                   # whole generations of failed (zero-height) jumps happen: don't stop on flat fitness
                   "tolfun": 0.0, "tolfunhist": 0.0, "tolflatfitness": 10**9}
        with self._own_random_state(), contextlib.redirect_stdout(io.StringIO()):
            return cma.CMAEvolutionStrategy(x0_unit, self._sigma0, options)

    def _maybe_restart(self) -> None:
        """IPOP: a fresh strategy with a larger population from a random point once pycma stops."""
        if self._restarts_left <= 0 or not dict(self._es.stop()):
            return
        self._restarts_left -= 1
        self.restarts_done += 1
        self.population = int(round(self.population * self._incpopsize))
        with self._own_random_state():
            x0_unit = np.random.uniform(0.0, 1.0, len(self.space))
        self._es = self._strategy(x0_unit, self.population, self._seed + self.restarts_done)

    @contextlib.contextmanager
    def _own_random_state(self) -> Iterator[None]:
        caller = np.random.get_state()
        np.random.set_state(self._random_state)
        try:
            yield
        finally:
            self._random_state = np.random.get_state()
            np.random.set_state(caller)

    def ask(self) -> list[dict[str, float]]:
        self._check_can_ask()
        with self._own_random_state():
            self._asked = [np.asarray(x, dtype=float) for x in self._es.ask()]
        return [self.space.mapping(self.space.from_unit(np.clip(x, 0.0, 1.0))) for x in self._asked]

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None:
        self._check_can_tell()
        values = clean_heights(heights, len(self._asked))
        with self._own_random_state():
            self._es.tell(self._asked, list(-values))
        self._tracker.update(list(param_sets), values)
        self._asked = None
        self._maybe_restart()

    def stop(self) -> dict[str, Any]:
        reasons = self._rules.reasons(self._tracker.history)
        for key, value in dict(self._es.stop()).items():
            reasons[f"cma_{key}"] = value.item() if isinstance(value, np.generic) else value
        return reasons

