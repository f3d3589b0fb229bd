"""k-fold cross-validated R^2 (prediction quality on trials a model was not fitted to)."""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from pawjump.analysis.errors import AnalysisError


class Regressor(Protocol):
    def fit(self, X: np.ndarray, y: np.ndarray) -> "Regressor": ...

    def predict(self, X: np.ndarray) -> np.ndarray: ...


def r2_score(y: np.ndarray, y_pred: np.ndarray) -> float:
    """1 - SS_res / SS_tot (can be negative for a model worse than the mean)."""
    y = np.asarray(y, dtype=float)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    if ss_tot == 0.0:
        raise AnalysisError("jump_height_m: all heights are equal, R^2 is undefined")
    return 1.0 - float(np.sum((y - np.asarray(y_pred, dtype=float)) ** 2)) / ss_tot


def fold_indices(n: int, k: int, seed: int) -> list[np.ndarray]:
    """Shuffled, near-equal folds of ``range(n)``."""
    if k < 2:
        raise AnalysisError(f"folds: need at least 2 folds, got {k}")
    if k > n:
        raise AnalysisError(f"folds: {k} folds need at least {k} trials, got {n}")
    order = np.random.default_rng(seed).permutation(n)
    return [np.sort(f) for f in np.array_split(order, k)]


def out_of_fold_predictions(
    make_model: Callable[[], Regressor], X: np.ndarray, y: np.ndarray, *, k: int = 5, seed: int = 0
) -> np.ndarray:
    """Prediction of each trial by a model fitted on the other folds; shape (n,)."""
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    pred = np.empty_like(y)
    for test in fold_indices(len(y), k, seed):
        train = np.setdiff1d(np.arange(len(y)), test)
        pred[test] = make_model().fit(X[train], y[train]).predict(X[test])
    return pred


def cross_val_r2(
    make_model: Callable[[], Regressor], X: np.ndarray, y: np.ndarray, *, k: int = 5, seed: int = 0
) -> float:
    """Pooled out-of-fold R^2: ``r2_score(y, out_of_fold_predictions(...))``.

    Pooling (one R^2 over all out-of-fold predictions) is steadier than averaging per-fold R^2 values,
    whose denominators vary with each small fold.
    """
    return r2_score(y, out_of_fold_predictions(make_model, X, y, k=k, seed=seed))
