"""Synthetic data with known answers for the analysis tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pawjump.analysis.response_surface import design_matrix, n_quadratic_terms
from pawjump.parameters import PARAMETER_NAMES, bounds_array

NAMES = PARAMETER_NAMES


def quadratic_truth(p: int, seed: int = 1) -> np.ndarray:
    """Known centred-quadratic coefficients, most terms clearly non-zero, a few exactly zero."""
    rng = np.random.default_rng(seed)
    beta = rng.normal(0.0, 1.0, n_quadratic_terms(p))
    beta[[3, 12, 20]] = 0.0
    return beta


def synthetic_quadratic(n: int, *, noise: float = 0.01, seed: int = 0, centers: np.ndarray | None = None):
    """X uniform in the Table 5.4 bounds, y = known centred quadratic (coefficients scaled per column so
    every term contributes ~0.1 m) plus Gaussian noise. Returns X, y, beta (the true coefficients for the
    design centred at ``centers``, default the sample means)."""
    rng = np.random.default_rng(seed)
    b = bounds_array()
    X = b[:, 0] + rng.uniform(size=(n, len(NAMES))) * (b[:, 1] - b[:, 0])
    centers = X.mean(axis=0) if centers is None else centers
    D = design_matrix(X, NAMES, centers)
    scale = 0.1 / np.maximum(D.std(axis=0), 1e-12)
    scale[0] = 0.1
    beta = quadratic_truth(len(NAMES)) * scale
    y = D @ beta + rng.normal(0.0, noise, n)
    return X, y, beta


def make_study(path: Path, name: str, X: np.ndarray, y: np.ndarray, *, failed: int = 0,
               generations: int = 1) -> str:
    """An Optuna SQLite study written by the evaluation store (one transaction): COMPLETE trials with
    value = y, then ``failed`` FAIL trials (reason "flipped") at the first rows of X."""
    from pawjump.study.record import Evaluation
    from pawjump.study.store import add_trials, open_study

    url = f"sqlite:///{path}"
    b = bounds_array()
    bounds = {n: (float(lo), float(hi)) for n, (lo, hi) in zip(NAMES, b)}
    per_gen = max(1, -(-len(y) // generations))

    def record(i: int, height: float, fail: bool) -> Evaluation:
        return Evaluation(height_m=height, failed=fail, failure_reason="flipped" if fail else None,
                          params=dict(zip(NAMES, map(float, X[i]))), generation=i // per_gen, individual=i,
                          optimizer="synthetic")

    records = [record(i, float(v), False) for i, v in enumerate(y)]
    records += [record(i, 0.0, True) for i in range(failed)]
    add_trials(open_study(url, name, config={"optimizer": "synthetic"}, resume=False), records, bounds)
    return url


@pytest.fixture(scope="session")
def quadratic_study(tmp_path_factory) -> tuple[str, str, np.ndarray, np.ndarray]:
    """(storage URL, study name, X, y): 80 successful trials of a synthetic quadratic + 5 failures."""
    X, y, _ = synthetic_quadratic(80, noise=0.01, seed=3)
    path = tmp_path_factory.mktemp("study") / "synthetic.db"
    url = make_study(path, "synthetic", X, y, failed=5, generations=6)
    return url, "synthetic", X, y
