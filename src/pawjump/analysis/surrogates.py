"""Smooth nonparametric surrogates of jump height, compared with the quadratic by k-fold CV R^2.

The thesis (chapter 7, future work) proposes COSSO, a smoothing-spline ANOVA model with component
selection. Here:

- ``gp``: Gaussian process regression (scikit-learn), Matérn 5/2 kernel with one length scale per
  parameter (automatic relevance) plus a white-noise term, inputs scaled to [0, 1] by the training range,
  heights standardized, hyperparameters by maximum likelihood in every fold (no restarts by default).
  Fitting is O(n^3): at most ``gp_max_points`` (400) training rows are used, a seeded random subset, so
  a 1500-trial GA study takes seconds per fold rather than minutes.
- ``additive_spline``: a first-order smoothing-spline ANOVA (a generalized additive model): one cubic
  B-spline basis per parameter, penalized by ridge with the penalty chosen by generalized
  cross-validation (RidgeCV). It has no interactions, which is exactly what its CV R^2 against the GP's
  tells you about.
- ``quadratic``: the response surface of section 6.1, for reference.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from pawjump.analysis.errors import AnalysisError, TooFewTrialsError
from pawjump.analysis.response_surface import QuadraticModel, n_quadratic_terms
from pawjump.analysis.validation import Regressor, cross_val_r2

MODEL_NAMES = ("quadratic", "gp", "additive_spline")
GP_MAX_POINTS = 400  # one GP fit on 400 rows of 8 parameters: ~2 s on one core of this machine


class GaussianProcessModel:
    """GP regression on inputs scaled to [0, 1]; ``max_points`` caps the training rows (seeded subset)."""

    def __init__(self, *, max_points: int = GP_MAX_POINTS, restarts: int = 0, seed: int = 0) -> None:
        self.max_points = max_points
        self.restarts = restarts
        self.seed = seed

    def fit(self, X: np.ndarray, y: np.ndarray) -> "GaussianProcessModel":
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        X, y = _subset(np.asarray(X, float), np.asarray(y, float), self.max_points, self.seed)
        self.lo_, span = X.min(axis=0), np.ptp(X, axis=0)
        self.span_ = np.where(span > 0, span, 1.0)
        d = X.shape[1]
        kernel = (ConstantKernel(1.0, (1e-3, 1e5))
                  * Matern(length_scale=np.full(d, 0.5), length_scale_bounds=(1e-2, 1e3), nu=2.5)
                  + WhiteKernel(1e-2, (1e-10, 1.0)))
        self.gp_ = GaussianProcessRegressor(kernel, normalize_y=True, n_restarts_optimizer=self.restarts,
                                            random_state=self.seed)
        with warnings.catch_warnings():
            # a hyperparameter at its bound (e.g. a parameter with no effect: very long length scale) is
            # an answer here, not a problem
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.gp_.fit(self._scale(X), y)
        return self

    def _scale(self, X: np.ndarray) -> np.ndarray:
        return (np.asarray(X, float) - self.lo_) / self.span_

    def predict(self, X: np.ndarray) -> np.ndarray:
        return self.gp_.predict(self._scale(X))


class AdditiveSplineModel:
    """Additive cubic-spline model (first-order SS-ANOVA) with a GCV-chosen ridge penalty."""

    def __init__(self, *, knots: int = 6) -> None:
        self.knots = knots

    def fit(self, X: np.ndarray, y: np.ndarray) -> "AdditiveSplineModel":
        from sklearn.linear_model import RidgeCV
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import MinMaxScaler, SplineTransformer

        self.model_ = make_pipeline(
            MinMaxScaler(),
            SplineTransformer(n_knots=self.knots, degree=3, extrapolation="linear"),
            RidgeCV(alphas=np.logspace(-6, 3, 28)),
        ).fit(np.asarray(X, float), np.asarray(y, float))
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        return self.model_.predict(np.asarray(X, float))


def _subset(X: np.ndarray, y: np.ndarray, max_points: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    if len(y) <= max_points:
        return X, y
    keep = np.sort(np.random.default_rng(seed).choice(len(y), max_points, replace=False))
    return X[keep], y[keep]


def model_factory(name: str, names: Sequence[str], *, seed: int = 0, gp_max_points: int = GP_MAX_POINTS
                  ) -> Callable[[], Regressor]:
    """A zero-argument constructor of the named model (``quadratic``, ``gp`` or ``additive_spline``)."""
    if name == "quadratic":
        return lambda: QuadraticModel(names)
    if name == "gp":
        return lambda: GaussianProcessModel(max_points=gp_max_points, seed=seed)
    if name == "additive_spline":
        return AdditiveSplineModel
    raise AnalysisError(f"model: unknown {name!r}; allowed: {', '.join(MODEL_NAMES)}")


@dataclass(frozen=True, eq=False)
class SurrogateComparison:
    """CV R^2 of each model on the same folds, and the best model refitted on all the data."""

    names: tuple[str, ...]
    r2_cv: dict[str, float]
    best_name: str
    best_model: Regressor = field(repr=False)
    folds: int
    n: int
    skipped: dict[str, str] = field(default_factory=dict)  # model -> why it was not fitted

    def to_df(self) -> pd.DataFrame:
        df = pd.DataFrame({"model": list(self.r2_cv), "r2_cv": list(self.r2_cv.values())})
        df["best"] = df["model"] == self.best_name
        return df.sort_values("r2_cv", ascending=False).reset_index(drop=True)

    def predict(self, X: np.ndarray) -> np.ndarray:
        return self.best_model.predict(X)


def compare_surrogates(
    X: np.ndarray, y: np.ndarray, names: Sequence[str], *, models: Sequence[str] = MODEL_NAMES,
    folds: int = 5, seed: int = 0, gp_max_points: int = GP_MAX_POINTS,
) -> SurrogateComparison:
    """k-fold CV R^2 of each model (same folds for all); the best is refitted on every trial.

    The quadratic is skipped (and said so in ``skipped``) when a training fold has too few trials for its
    terms; at least one model must remain.
    """
    X = np.asarray(X, float)
    y = np.asarray(y, float)
    names = tuple(names)
    if X.ndim != 2 or X.shape != (len(y), len(names)):
        raise AnalysisError(f"X: expected shape ({len(y)}, {len(names)}), got {X.shape}")
    if not models:
        raise AnalysisError(f"models: give at least one of {', '.join(MODEL_NAMES)}")
    need = 2 * folds
    if len(y) < need:
        raise TooFewTrialsError(f"successful trials: have {len(y)}, need at least {need} for {folds}-fold "
                                "cross-validation of the surrogates", have=len(y), need=need)
    scores: dict[str, float] = {}
    skipped: dict[str, str] = {}
    for name in models:
        factory = model_factory(name, names, seed=seed, gp_max_points=gp_max_points)
        reason = _skip_reason(name, len(y), len(names), folds)
        if reason:
            skipped[name] = reason
            continue
        scores[name] = cross_val_r2(factory, X, y, k=folds, seed=seed)
    if not scores:
        raise AnalysisError(f"models: none could be fitted ({'; '.join(skipped.values())})")
    best = max(scores, key=scores.get)
    fitted = model_factory(best, names, seed=seed, gp_max_points=gp_max_points)().fit(X, y)
    return SurrogateComparison(names=names, r2_cv=scores, best_name=best, best_model=fitted,
                               folds=folds, n=len(y), skipped=skipped)


def _skip_reason(name: str, n: int, p: int, folds: int) -> str | None:
    if name != "quadratic":
        return None
    train = n - -(-n // folds)
    need = n_quadratic_terms(p)
    if train < need:
        return f"quadratic: a {folds}-fold training set has {train} trials, fewer than its {need} terms"
    return None


def predictions_at(comparison: SurrogateComparison, X: np.ndarray, y: np.ndarray, point: np.ndarray, *,
                   seed: int = 0, gp_max_points: int = GP_MAX_POINTS) -> dict[str, float]:
    """Each compared model's prediction at ``point`` (m), every model fitted on all of ``X``, ``y`` (the best
    one is the comparison's own refit); the models ``comparison`` skipped are left out."""
    point = np.asarray(point, float).reshape(1, -1)
    out = {}
    for name in comparison.r2_cv:
        model = (comparison.best_model if name == comparison.best_name else
                 model_factory(name, comparison.names, seed=seed, gp_max_points=gp_max_points)().fit(X, y))
        out[name] = float(model.predict(point)[0])
    return out
