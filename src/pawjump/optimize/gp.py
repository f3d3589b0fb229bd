"""Gaussian-process Bayesian optimization (batch Thompson sampling) behind the ask/tell interface.

Optuna's ``GPSampler`` needs PyTorch, which this project does not install (a CUDA-sized dependency for
one sampler), so ``gp`` is this small GP optimizer on scikit-learn instead:

- work in the unit cube; the first batch is the seed individual (clipped into the bounds) and uniform
  random points;
- then, each batch: fit a GP (constant x Matern 5/2 with one length scale per variable, plus white
  noise; normalized heights) to at most ``max_points`` evaluations (the best half of them and a seeded
  random draw of the rest), score ``n_candidates`` points (half uniform, half Gaussian steps around the
  five best evaluations) and pick the batch by Thompson sampling: one joint posterior draw over the
  candidates per batch member, each taking the best not-yet-chosen candidate of its draw.

Everything random comes from one seeded ``numpy.random.Generator``.
"""

from __future__ import annotations

import warnings
from typing import Mapping, Sequence

import numpy as np

from pawjump.optimize.base import (BestTracker, StopRules, TrackedOptimizer, check_population, clean_heights,
                                  start_vector)
from pawjump.optimize.space import OptimizeError, SearchSpace


class GaussianProcessOptimizer(TrackedOptimizer):
    name = "gp"

    def __init__(
        self,
        space: SearchSpace,
        *,
        population: int = 30,
        seed: int = 0,
        start: Mapping[str, float] | None = None,
        stop_rules: StopRules = StopRules(),
        n_candidates: int = 1024,
        max_points: int = 400,
        local_step: float = 0.1,
    ) -> None:
        self.space = space
        self.population = check_population(population)
        if n_candidates < self.population:
            raise OptimizeError(f"n_candidates: must be at least the population ({self.population}), got {n_candidates}")
        self._rules = stop_rules
        self._rng = np.random.default_rng(seed)
        self._tracker = BestTracker()
        self._n_candidates = n_candidates
        self._max_points = max_points
        self._local_step = local_step
        x0 = start_vector(space, start, clip=True)
        self._start = None if x0 is None else space.to_unit(x0)
        self._X = np.empty((0, len(space)))
        self._y = np.empty(0)
        self._asked: np.ndarray | None = None

    def ask(self) -> list[dict[str, float]]:
        self._check_can_ask()
        if len(self._y) < 2:
            self._asked = self._first_batch()
        else:
            from threadpoolctl import threadpool_limits

            with threadpool_limits(1):  # small matrices: BLAS threads only contend (3x slower on 2 cores)
                self._asked = self._thompson_batch()
        return [self.space.mapping(self.space.from_unit(u)) for u in self._asked]

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None:
        self._check_can_tell()
        values = clean_heights(heights, len(self._asked))
        self._X = np.vstack([self._X, self._asked])
        self._y = np.concatenate([self._y, values])
        self._tracker.update(list(param_sets), values)
        self._asked = None


    # -- batches
    def _first_batch(self) -> np.ndarray:
        batch = self._rng.uniform(size=(self.population, len(self.space)))
        if self._start is not None and len(self._y) == 0:
            batch[0] = self._start
        return batch

    def _training_set(self) -> tuple[np.ndarray, np.ndarray]:
        n = len(self._y)
        if n <= self._max_points:
            return self._X, self._y
        order = np.argsort(-self._y, kind="stable")
        best = order[: self._max_points // 2]
        rest = self._rng.choice(order[self._max_points // 2:], size=self._max_points - len(best), replace=False)
        keep = np.sort(np.concatenate([best, rest]))
        return self._X[keep], self._y[keep]

    def _candidates(self) -> np.ndarray:
        n_uniform = self._n_candidates // 2
        uniform = self._rng.uniform(size=(n_uniform, len(self.space)))
        top = self._X[np.argsort(-self._y, kind="stable")[:5]]
        centres = top[self._rng.integers(len(top), size=self._n_candidates - n_uniform)]
        local = np.clip(centres + self._rng.normal(0.0, self._local_step, size=centres.shape), 0.0, 1.0)
        return np.vstack([uniform, local])

    def _fit(self, X: np.ndarray, y: np.ndarray):
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        kernel = ConstantKernel(1.0, (1e-3, 1e3)) * Matern(
            length_scale=np.full(X.shape[1], 0.3), length_scale_bounds=(1e-2, 1e1), nu=2.5
        ) + WhiteKernel(1e-3, (1e-8, 1e-1))
        gp = GaussianProcessRegressor(kernel=kernel, normalize_y=True, n_restarts_optimizer=0,
                                      random_state=int(self._rng.integers(2**31 - 1)))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gp.fit(X, y)
        return gp

    def _thompson_batch(self) -> np.ndarray:
        X, y = self._training_set()
        gp = self._fit(X, y)
        candidates = self._candidates()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mean, cov = gp.predict(candidates, return_cov=True)
        factor = _psd_factor(cov)
        draws = mean[:, None] + factor @ self._rng.standard_normal((len(candidates), self.population))
        chosen: list[int] = []
        for column in draws.T:
            for index in np.argsort(-column, kind="stable"):
                if index not in chosen:
                    chosen.append(int(index))
                    break
        return candidates[chosen]


def _psd_factor(cov: np.ndarray) -> np.ndarray:
    """A matrix F with F F^T ~= cov: Cholesky with a small jitter, else eigen-decomposition with negative
    round-off eigenvalues set to zero."""
    cov = 0.5 * (cov + cov.T)
    jitter = 1e-10 * max(float(np.mean(np.diag(cov))), 1e-300)
    try:
        return np.linalg.cholesky(cov + jitter * np.eye(len(cov)))
    except np.linalg.LinAlgError:
        pass
    values, vectors = np.linalg.eigh(cov)
    return vectors * np.sqrt(np.clip(values, 0.0, None))

