"""Surrogates compared by cross-validated R^2 on data whose best model is known."""

from __future__ import annotations

import numpy as np
import pytest

from pawjump.analysis import (AdditiveSplineModel, AnalysisError, GaussianProcessModel, compare_surrogates,
                              cross_val_r2, surrogate_sensitivity)

NAMES3 = ("a", "b", "c")


def smooth_nonpolynomial(n: int, seed: int = 0, noise: float = 0.01):
    """sin(2 pi a) + b * cos(pi c), c's effect only through the interaction: GP > quadratic."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(size=(n, 3))
    y = np.sin(2 * np.pi * X[:, 0]) + X[:, 1] * np.cos(np.pi * X[:, 2]) + rng.normal(0, noise, n)
    return X, y


def additive(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(size=(n, 3))
    return X, np.sin(2 * np.pi * X[:, 0]) + np.exp(X[:, 1]) + 0.0 * X[:, 2]


def test_gp_beats_quadratic_on_a_smooth_nonpolynomial_function():
    X, y = smooth_nonpolynomial(90)
    cmp = compare_surrogates(X, y, NAMES3, folds=5, seed=0)
    assert set(cmp.r2_cv) == {"quadratic", "gp", "additive_spline"}
    assert cmp.r2_cv["gp"] > 0.97
    assert cmp.r2_cv["gp"] > cmp.r2_cv["quadratic"] + 0.05
    assert cmp.best_name == "gp"
    df = cmp.to_df()
    assert df.loc[0, "model"] == "gp" and bool(df.loc[0, "best"])
    Xt, yt = smooth_nonpolynomial(50, seed=1, noise=0.0)
    assert np.sqrt(np.mean((cmp.predict(Xt) - yt) ** 2)) < 0.1


def test_additive_spline_fits_an_additive_function():
    X, y = additive(80)
    assert cross_val_r2(AdditiveSplineModel, X, y, k=5) > 0.99


def test_gp_subsamples_when_over_max_points():
    X, y = smooth_nonpolynomial(60)
    gp = GaussianProcessModel(max_points=30, restarts=0).fit(X, y)
    assert gp.gp_.X_train_.shape == (30, 3)


def test_quadratic_is_skipped_with_a_reason_when_folds_are_too_small():
    X, y = smooth_nonpolynomial(12)
    cmp = compare_surrogates(X, y, NAMES3, models=("quadratic", "additive_spline"), folds=3)
    assert "quadratic" in cmp.skipped and "10 terms" in cmp.skipped["quadratic"]
    assert list(cmp.r2_cv) == ["additive_spline"]


def test_unknown_model_is_refused():
    X, y = smooth_nonpolynomial(20)
    with pytest.raises(AnalysisError, match="model: unknown 'cosso'"):
        compare_surrogates(X, y, NAMES3, models=("cosso",))


def test_sobol_on_best_surrogate_ranks_the_inert_parameter_last():
    X, y = additive(60)
    res = surrogate_sensitivity(X, y, NAMES3, models=("additive_spline", "quadratic"), sobol_n=256)
    st = dict(zip(res.sobol.names, res.sobol.ST))
    assert st["c"] < 0.02 and st["a"] > st["b"] > st["c"]
    assert list(res.table["parameter"])[-1] == "c"
    js = res.to_json_dict()
    assert {m["name"] for m in js["models"]} == {"additive_spline", "quadratic"}
    assert set(js["sobol"]["a"]) == {"S1", "ST"}
