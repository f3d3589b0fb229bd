"""The quadratic response surface recovers known coefficients and matches the closed-form OLS statistics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from pawjump.analysis import (
    AnalysisError,
    DegenerateResponseError,
    TooFewTrialsError,
    fit_response_surface,
    quadratic_terms,
    required_trials,
)
from pawjump.analysis.response_surface import design_matrix

from .conftest import NAMES, synthetic_quadratic


def test_term_count_and_order():
    terms = quadratic_terms(NAMES)
    assert len(terms) == 45 and required_trials(8) == 46
    assert [t.name for t in terms[:3]] == ["intercept", "delta_r1", "omega1"]
    assert terms[9].name == "delta_r1*omega1" and terms[-1].name == "t_r2^2"


def test_noise_free_quadratic_is_recovered_exactly():
    X, y, beta = synthetic_quadratic(80, noise=0.0, seed=2)
    res = fit_response_surface(X, y, NAMES)
    np.testing.assert_allclose(res.coef, beta, rtol=1e-7, atol=1e-9 * np.abs(beta).max())
    assert res.r2 == pytest.approx(1.0, abs=1e-10)
    assert res.r2_cv == pytest.approx(1.0, abs=1e-8)


def test_noisy_quadratic_coefficients_t_ratios_and_r2_match_closed_form():
    X, y, beta = synthetic_quadratic(200, noise=0.02, seed=5)
    res = fit_response_surface(X, y, NAMES, folds=5, seed=0)
    D = design_matrix(X, NAMES, X.mean(axis=0))
    n, p = D.shape
    coef = np.linalg.solve(D.T @ D, D.T @ y)
    resid = y - D @ coef
    s2 = resid @ resid / (n - p)
    se = np.sqrt(s2 * np.diag(np.linalg.inv(D.T @ D)))
    t = coef / se
    np.testing.assert_allclose(res.coef, coef, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(res.std_err, se, rtol=1e-8)
    np.testing.assert_allclose(res.t, t, rtol=1e-7)
    np.testing.assert_allclose(res.p, 2 * stats.t.sf(np.abs(t), n - p), rtol=1e-6, atol=1e-300)
    r2 = 1 - resid @ resid / np.sum((y - y.mean()) ** 2)
    assert res.r2 == pytest.approx(r2, rel=1e-10)
    assert res.r2_adj == pytest.approx(1 - (1 - r2) * (n - 1) / (n - p), rel=1e-10)
    # recovered within 4 standard errors of the known truth; zero terms are not significant
    assert np.all(np.abs(res.coef - beta) < 4 * res.std_err)
    assert np.all(np.abs(res.t[[3, 12, 20]]) < 4)
    assert res.residual_dof == n - p and res.n == n and res.cv_method == "5-fold"


def test_cross_validated_r2_is_pooled_out_of_fold():
    X, y, _ = synthetic_quadratic(120, noise=0.05, seed=7)
    res = fit_response_surface(X, y, NAMES, folds=4, seed=3)
    from pawjump.analysis.validation import fold_indices

    pred = np.empty_like(y)
    for test in fold_indices(len(y), 4, 3):
        train = np.setdiff1d(np.arange(len(y)), test)
        Dt = design_matrix(X[train], NAMES, X[train].mean(axis=0))
        c = np.linalg.lstsq(Dt, y[train], rcond=None)[0]
        pred[test] = design_matrix(X[test], NAMES, X[train].mean(axis=0)) @ c
    expected = 1 - np.sum((y - pred) ** 2) / np.sum((y - y.mean()) ** 2)
    assert res.r2_cv == pytest.approx(expected, rel=1e-9)
    assert res.r2_cv < res.r2


def test_leave_one_out_fallback_equals_brute_force():
    X, y, _ = synthetic_quadratic(50, noise=0.05, seed=8)  # 5-fold training folds (40) < 46
    res = fit_response_surface(X, y, NAMES)
    assert res.cv_method == "leave-one-out"
    pred = np.empty_like(y)
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        D = design_matrix(X[keep], NAMES, X[keep].mean(axis=0))
        c = np.linalg.lstsq(D, y[keep], rcond=None)[0]
        pred[i] = (design_matrix(X[i:i + 1], NAMES, X[keep].mean(axis=0)) @ c)[0]
    np.testing.assert_allclose(res.cv_predicted, pred, rtol=1e-6, atol=1e-9)


def test_significant_terms_sorted_by_abs_t_like_table_6_1():
    X, y, _ = synthetic_quadratic(150, noise=0.05, seed=9)
    sig = fit_response_surface(X, y, NAMES).significant()
    assert len(sig) > 5
    assert (sig["t"].abs() > 2).all()
    assert list(sig["t"].abs()) == sorted(sig["t"].abs(), reverse=True)
    assert set(sig.columns) >= {"term", "label", "coef", "std_err", "t", "p"}


def test_labels_centre_quadratic_terms_at_the_means():
    X, y, _ = synthetic_quadratic(100, noise=0.01, seed=1)
    res = fit_response_surface(X, y, NAMES)
    df = res.to_df().set_index("term")
    assert df.loc["t_w", "label"] == "t_w"
    c_tw, c_o3 = res.centers[NAMES.index("t_w")], res.centers[NAMES.index("omega3")]
    assert df.loc["omega3*t_w", "label"] == f"(ω3 − {c_o3:.3g})(t_w − {c_tw:.3g})"
    assert df.loc["t_w^2", "label"] == f"(t_w − {c_tw:.3g})²"


def test_labels_of_negative_centres_read_as_a_sum():
    X, y, _ = synthetic_quadratic(100, noise=0.01, seed=1)
    X[:, NAMES.index("omega3")] -= 100.0  # centre near -85 rad/s
    res = fit_response_surface(X, y, NAMES)
    c_o3 = res.centers[NAMES.index("omega3")]
    label = res.to_df().set_index("term").loc["omega3^2", "label"]
    assert c_o3 < 0 and label == f"(ω3 + {-c_o3:.3g})²"


def test_too_few_trials_says_how_many_it_has_and_needs():
    X, y, _ = synthetic_quadratic(45, seed=2)
    with pytest.raises(TooFewTrialsError, match=r"have 45, need at least 46") as info:
        fit_response_surface(X, y, NAMES)
    assert (info.value.have, info.value.need) == (45, 46)


def test_equal_heights_are_a_one_line_degenerate_fit_error():
    """No jump took off (every height 0): zero variance in y, nothing to fit; a clear error, not a traceback
    from inside statsmodels or the R^2."""
    X, _, _ = synthetic_quadratic(60, seed=2)
    with pytest.raises(DegenerateResponseError, match=r"jump_height_m: all 60 successful trials have the same "
                                                      r"height \(0 m\)") as info:
        fit_response_surface(X, np.zeros(60), NAMES)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, AnalysisError)


def test_bad_shapes_and_rank_deficiency():
    X, y, _ = synthetic_quadratic(60, seed=2)
    with pytest.raises(AnalysisError, match="X: expected shape"):
        fit_response_surface(X[:, :7], y, NAMES)
    X2 = X.copy()
    X2[:, 1] = 2 * X2[:, 0]  # omega1 collinear with delta_r1
    with pytest.raises(AnalysisError, match="rank"):
        fit_response_surface(X2, y, NAMES)
    with pytest.raises(AnalysisError, match="finite"):
        fit_response_surface(X, np.where(np.arange(60) == 0, np.nan, y), NAMES)


def test_linear_coefficients_are_slopes_at_the_data_mean_as_in_jmp():
    rng = np.random.default_rng(4)
    X = rng.uniform([0.5, 30.0, 0.5], [0.7, 70.0, 0.7], size=(60, 3))
    a, b, c = X.T
    y = 1.0 + 2.0 * a - 0.01 * b + 3.0 * a * c - 0.001 * b ** 2 + 5.0 * c ** 2
    res = fit_response_surface(X, y, ("a", "b", "c"))
    ma, mb, mc = X.mean(axis=0)
    slopes = [2.0 + 3.0 * mc, -0.01 - 0.002 * mb, 3.0 * ma + 10.0 * mc]
    np.testing.assert_allclose(res.coef[1:4], slopes, rtol=1e-8)
    df = res.to_df().set_index("term")
    assert df.loc["a*c", "coef"] == pytest.approx(3.0) and df.loc["b^2", "coef"] == pytest.approx(-0.001)


def test_parameter_t_ranking_takes_the_largest_absolute_t_of_the_terms_with_the_parameter():
    """Issue 24: y = 0.5 a - 8 b^2 (+ noise) on [-1, 1]^8: b acts mostly through its square, whose t is
    large and negative (the linear term, the slope at the sample mean, is smaller), so b's largest |t| is
    its square's (hundreds); ranked by signed t it would be an interaction's (~1). a has its linear term.
    Every row is checked against the fit's own t column."""
    rng = np.random.default_rng(4)
    X = rng.uniform(-1.0, 1.0, size=(120, len(NAMES)))
    y = 0.5 * X[:, 0] - 8.0 * X[:, 1] ** 2 + rng.normal(0.0, 0.05, len(X))
    res = fit_response_surface(X, y, NAMES)
    ranking = res.parameter_t_ranking().set_index("parameter")
    a, b = NAMES[0], NAMES[1]
    df = res.to_df()
    assert ranking.loc[b, "max_t_term"] == f"{b}^2"
    assert ranking.loc[b, "max_abs_t"] == pytest.approx(-float(df.loc[df["term"] == f"{b}^2", "t"].iloc[0]))
    assert ranking.loc[b, "max_abs_t"] > 100 and abs(ranking.loc[b, "t_linear"]) < ranking.loc[b, "max_abs_t"]
    assert ranking.loc[a, "max_t_term"] == a and ranking.loc[a, "max_abs_t"] > 20
    assert list(ranking["t_rank"].loc[[b, a]]) == [1, 2]
    for name in NAMES:
        involved = [i for i, term in enumerate(res.terms) if name in term.factors]
        assert ranking.loc[name, "max_abs_t"] == pytest.approx(np.abs(res.t[involved]).max())
        assert ranking.loc[name, "t_linear"] == pytest.approx(res.t[res.terms.index(next(
            t for t in res.terms if t.factors == (name,)))])


@pytest.mark.parametrize("n, method", [(57, "leave-one-out"), (58, "5-fold")])
def test_k_fold_only_when_its_largest_test_fold_leaves_enough_training_rows(n, method):
    """Issue 24: 5 folds of 57 rows are 12, 12, 11, 11, 11, so the training set beside a 12-row fold has
    45 rows for 45 terms, one short of terms + 1: leave-one-out. At 58 (12, 12, 12, 11, 11) every training
    set has 46 rows: 5-fold. The choice reads the largest fold, not the smallest."""
    X, y, _ = synthetic_quadratic(n, noise=0.05, seed=8)
    res = fit_response_surface(X, y, NAMES)            # the default is 5 folds
    assert res.cv_method == method


def test_the_fit_warning_starts_below_the_minimum_cross_validated_r2():
    """fit_warnings: a warning when the CV R^2 is under MIN_CV_R2 (0.3) or not finite, none at it."""
    from dataclasses import replace

    from pawjump.analysis.response_surface import MIN_CV_R2, fit_warnings

    X, y, _ = synthetic_quadratic(80, noise=0.01, seed=2)
    res = fit_response_surface(X, y, NAMES)
    assert fit_warnings(res) == [] and fit_warnings(replace(res, r2_cv=MIN_CV_R2)) == []
    assert len(fit_warnings(replace(res, r2_cv=0.299))) == 1
    assert "under 0.3" in fit_warnings(replace(res, r2_cv=float("nan")))[0]


def test_only_a_square_is_labelled_as_one():
    """Every interaction is labelled as a product of its two centred factors, every square with "²",
    whatever the factors' order (t_f * omega2: its first name sorts after the second)."""
    X, y, _ = synthetic_quadratic(80, noise=0.01, seed=2)
    res = fit_response_surface(X, y, NAMES)
    for term in res.terms:
        if len(term.factors) == 2:
            assert res.label(term).endswith("²") == (term.factors[0] == term.factors[1]), term.name
    assert any(t.factors[0] > t.factors[1] for t in res.terms if len(t.factors) == 2)
