"""The genetic algorithm of the thesis (section 5.3), as written, behind the ask/tell interface.

One generation:

1. generation 0: ``population`` individuals drawn uniformly within the bounds (Table 5.4), except one seed
   individual (default: the manual preset, Table 5.3) taken as given;
2. evaluate (height = maximum obstacle height cleared);
3. rank by height and drop every individual of zero height; if more than half the population remains,
   keep the best half (``population // 2``);
4. refill to ``population`` by breeding: each child takes two distinct survivors drawn at random, and each
   chromosome i ~ Normal(mean of the parents, sigma = |parent - mean| / k_i); k_i is the parents' distance
   from the mean in standard deviations (larger k: children stay closer to between the parents).

Choices the thesis leaves open (docs/optimization.md explains them):

- **Fewer than two survivors.** Breeding needs two parents. The survivors (0 or 1) are kept and the rest
  of the population is drawn uniformly within the bounds again, as at generation 0.
- **Clipping.** By default children are *not* clipped: Table 5.4 gives the bounds of the initial random
  distribution only, and the thesis's own result lies outside them (Table 5.5: omega2 = 97.2 rad/s
  against 40-80; its seed has omega2 = 88). ``clip=True`` clips children to the bounds. Children that do
  not form a valid jump (e.g. t_r2 <= t_r1) are evaluated as failures (height 0) and so eliminated.
- **Survivors are not re-evaluated.** The simulation is deterministic, so a survivor keeps its height;
  ``ask`` returns only the new individuals. ``reevaluate_survivors=True`` asks for the whole population
  every generation (the thesis's 30 x 50 = 1500 evaluations).
- Ranking ties keep the earlier individual (survivors first, then children in order); parents are
  drawn with a seeded ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from pawjump.optimize.base import (BestTracker, StopRules, TrackedOptimizer, check_population, clean_heights,
                                  start_vector)
from pawjump.optimize.space import OptimizeError, SearchSpace


@dataclass(frozen=True)
class GAConfig:
    """Settings of the thesis GA. ``k`` is one number for every chromosome or a name -> k mapping
    (names not given get ``default_k``)."""

    population: int = 30
    k: Mapping[str, float] | float = 1.0
    default_k: float = 1.0
    clip: bool = False
    reevaluate_survivors: bool = False

    def k_vector(self, space: SearchSpace) -> np.ndarray:
        if isinstance(self.k, Mapping):
            unknown = sorted(set(self.k) - set(space.names))
            if unknown:
                raise OptimizeError(f"k: unknown parameter {unknown[0]!r}; allowed: {', '.join(space.names)}")
            values = np.array([float(self.k.get(n, self.default_k)) for n in space.names])
        else:
            values = np.full(len(space), float(self.k))
        bad = [n for n, v in zip(space.names, values) if not (np.isfinite(v) and v > 0)]
        if bad:
            raise OptimizeError(f"k {bad[0]}: must be a positive number of standard deviations")
        return values


# ------------------------------------------------------------------------------------- pure operators

def select_survivors(heights: Sequence[float], population: int) -> np.ndarray:
    """Indices of the survivors, best first: zero heights dropped, then at most ``population // 2`` kept."""
    heights = np.asarray(heights, dtype=float)
    order = np.argsort(-heights, kind="stable")
    alive = order[heights[order] > 0.0]
    return alive[: population // 2]


def breed(parent_a: np.ndarray, parent_b: np.ndarray, k: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One child: each chromosome ~ Normal((a + b) / 2, |a - (a + b) / 2| / k)."""
    mean = 0.5 * (parent_a + parent_b)
    sigma = np.abs(parent_a - mean) / k
    return rng.normal(mean, sigma)


def breed_children(parents: np.ndarray, n_children: int, k: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """``n_children`` children, each of two distinct parents drawn uniformly from ``parents`` (rows)."""
    children = np.empty((n_children, parents.shape[1]))
    for c in range(n_children):
        i, j = rng.choice(len(parents), size=2, replace=False)
        children[c] = breed(parents[i], parents[j], k, rng)
    return children


# -------------------------------------------------------------------------------------------- optimizer

class ThesisGA(TrackedOptimizer):
    """The thesis GA with ``ask``/``tell``/``stop``/``result``."""

    name = "ga"

    def __init__(
        self,
        space: SearchSpace,
        *,
        config: GAConfig = GAConfig(),
        seed: int = 0,
        start: Mapping[str, float] | None = None,
        stop_rules: StopRules = StopRules(),
    ) -> None:
        self.space = space
        self.config = config
        self.population = check_population(config.population)
        self._k = config.k_vector(space)
        self._start = start_vector(space, start, clip=False)
        self._rules = stop_rules
        self._rng = np.random.default_rng(seed)
        self._tracker = BestTracker()
        self._survivors = np.empty((0, len(space)))  # rows, best first
        self._survivor_heights = np.empty(0)
        self._asked: np.ndarray | None = None  # the whole population of the pending generation

    # -- ask/tell
    def ask(self) -> list[dict[str, float]]:
        self._check_can_ask()
        population = self._initial() if self.generation == 0 else self._next_population()
        self._asked = population
        new = population if self.config.reevaluate_survivors else population[len(self._survivors):]
        return [self.space.mapping(row) for row in new]

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None:
        self._check_can_tell()
        n_new = len(self._asked) if self.config.reevaluate_survivors else len(self._asked) - len(self._survivors)
        new_heights = clean_heights(heights, n_new)
        if self.config.reevaluate_survivors:
            all_heights = new_heights
        else:
            all_heights = np.concatenate([self._survivor_heights, new_heights])
        self._tracker.update(list(param_sets), new_heights)
        keep = select_survivors(all_heights, self.population)
        self._survivors = self._asked[keep]
        self._survivor_heights = all_heights[keep]
        self._population_heights = all_heights
        self._asked = None


    @property
    def population_heights(self) -> np.ndarray:
        """Heights of the whole last population (survivors and children)."""
        return np.array(getattr(self, "_population_heights", np.empty(0)))

    # -- generations
    def _uniform(self, n: int) -> np.ndarray:
        return self._rng.uniform(self.space.lower, self.space.upper, size=(n, len(self.space)))

    def _initial(self) -> np.ndarray:
        population = self._uniform(self.population)
        if self._start is not None:
            population[0] = self._start
        return population

    def _next_population(self) -> np.ndarray:
        n_new = self.population - len(self._survivors)
        if len(self._survivors) >= 2:
            new = breed_children(self._survivors, n_new, self._k, self._rng)
            if self.config.clip:
                new = self.space.clip(new)
        else:  # fewer than two survivors: refill uniformly, as at generation 0
            new = self._uniform(n_new)
        return np.vstack([self._survivors, new])
