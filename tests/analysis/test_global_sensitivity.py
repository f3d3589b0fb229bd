"""Sobol indices of the Ishigami function against their analytic values; the joined ranking table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pawjump.analysis import AnalysisError, sensitivity_table, sobol_indices

A, B = 7.0, 0.1


def ishigami(X: np.ndarray) -> np.ndarray:
    return np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])


def ishigami_analytic() -> tuple[np.ndarray, np.ndarray]:
    """Closed-form S1 and ST of the Ishigami function on [-pi, pi]^3."""
    v1 = 0.5 * (1 + B * np.pi ** 4 / 5) ** 2
    v2 = A ** 2 / 8
    v13 = B ** 2 * np.pi ** 8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


BOUNDS = np.array([[-np.pi, np.pi]] * 3)


def test_ishigami_indices_match_analytic_values():
    s1, st = ishigami_analytic()
    np.testing.assert_allclose(s1, [0.3139, 0.4424, 0.0], atol=1e-4)
    np.testing.assert_allclose(st, [0.5576, 0.4424, 0.2437], atol=1e-4)
    res = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=4096, seed=1)
    np.testing.assert_allclose(res.S1, s1, atol=0.03)
    np.testing.assert_allclose(res.ST, st, atol=0.03)
    df = res.to_df()
    assert list(df["parameter"]) == ["x1", "x2", "x3"]
    assert set(res.to_json_dict()["x2"]) == {"S1", "ST"}


def test_sobol_bad_input():
    with pytest.raises(AnalysisError, match="power of two"):
        sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=1000)
    with pytest.raises(AnalysisError, match="bounds: x2 needs finite lower < upper"):
        sobol_indices(ishigami, ("x1", "x2", "x3"), np.array([[0, 1], [1, 1], [0, 1]]), n=64)
    with pytest.raises(AnalysisError, match="constant"):
        sobol_indices(lambda X: np.ones(len(X)), ("x1",), np.array([[0.0, 1.0]]), n=64)


def test_sensitivity_table_sets_sobol_beside_t_ranking():
    sob = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=512, seed=0)
    ranking = pd.DataFrame({"parameter": ["x1", "x2", "x3"], "t_linear": [5.0, 0.1, -0.3],
                            "max_abs_t": [9.0, 20.0, 1.0], "max_t_term": ["x1", "x2^2", "x1*x3"],
                            "t_rank": [2, 1, 3]})
    table = sensitivity_table(ranking, sob)
    assert list(table["parameter"]) == ["x1", "x2", "x3"]  # sorted by ST: 0.56, 0.44, 0.24
    assert list(table["ST_rank"]) == [1, 2, 3]
    assert list(table["t_rank"]) == [2, 1, 3]
    empty = sensitivity_table(pd.DataFrame(), sob)
    assert empty["max_abs_t"].isna().all()


def test_confidence_columns_are_reproducible_for_seed_zero():
    """Issue 24: SALib 1.6 seeds its bootstrap only ``if seed:``; pawjump hands it seed + 1, so two runs
    with the default seed 0 give identical ``*_conf`` columns (they were 0.073, 0.080, 0.077 on three
    runs), and another seed gives other ones."""
    from pawjump.analysis.global_sensitivity import bootstrap_seed

    first = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=256, seed=0).to_df()
    second = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=256, seed=0).to_df()
    pd.testing.assert_frame_equal(first, second, check_exact=True)
    other = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=256, seed=1).to_df()
    assert not np.array_equal(first["S1_conf"], other["S1_conf"])
    assert [bootstrap_seed(s) for s in (0, 1, 41)] == [1, 2, 42]
    with pytest.raises(AnalysisError, match="seed: must be a non-negative integer"):
        sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=64, seed=-1)


def test_confidence_half_widths_match_a_bootstrap_of_the_saltelli_estimators():
    """The ``*_conf`` columns are 1.96 standard deviations of each index's estimator over bootstrap
    resamples of the N base rows, rebuilt here from the estimators of Saltelli et al. (2010):
    S1 = mean(B (AB_j - A)) / V, ST = mean((A - AB_j)^2) / (2 V), on the output standardized by SALib,
    with 4000 resamples. SALib uses 100, so its half-widths scatter by 1 / sqrt(2 * 99) = 7 % (one standard
    deviation) about these: 25 % is more than 3 of them. x3 separates the two columns (S1 = 0, ST = 0.24:
    half-widths 0.086 and 0.039)."""
    from SALib.sample import sobol as sobol_sample

    names = ("x1", "x2", "x3")
    res = sobol_indices(ishigami, names, BOUNDS, n=512, seed=0)
    problem = {"num_vars": 3, "names": list(names), "bounds": BOUNDS.tolist()}
    y = ishigami(sobol_sample.sample(problem, 512, calc_second_order=False, seed=0))
    y = (y - y.mean()) / y.std()
    step = len(names) + 2                      # rows A, AB_1 .. AB_p, B per base point
    a, b = y[0::step], y[step - 1::step]
    rows = np.random.default_rng(123).integers(len(a), size=(len(a), 4000))
    ar, br = a[rows], b[rows]
    var = np.var(np.r_[ar, br], axis=0)
    for j in range(len(names)):
        abr = y[j + 1::step][rows]
        s1 = np.mean(br * (abr - ar), axis=0) / var
        st = 0.5 * np.mean((ar - abr) ** 2, axis=0) / var
        assert res.S1_conf[j] == pytest.approx(1.959964 * s1.std(ddof=1), rel=0.25), names[j]
        assert res.ST_conf[j] == pytest.approx(1.959964 * st.std(ddof=1), rel=0.25), names[j]


def test_the_default_base_sample_is_1024():
    res = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, seed=2)
    assert res.n == 1024
    np.testing.assert_allclose(res.ST, ishigami_analytic()[1], atol=0.05)


def test_bootstrap_seed_refuses_a_fractional_seed_and_results_are_frozen():
    import dataclasses

    from pawjump.analysis.global_sensitivity import bootstrap_seed

    for bad in (1.5, -0.5, True):
        with pytest.raises(AnalysisError, match="seed: must be a non-negative integer"):
            bootstrap_seed(bad)
    res = sobol_indices(ishigami, ("x1", "x2", "x3"), BOUNDS, n=64, seed=0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.n = 1


def test_data_bounds_are_each_columns_min_and_max():
    from pawjump.analysis.global_sensitivity import data_bounds

    X = np.array([[0.0, 5.0, -1.0], [2.0, 3.0, -4.0], [1.0, 9.0, -2.0], [0.5, 4.0, -3.0]])
    np.testing.assert_array_equal(data_bounds(X), [[0.0, 2.0], [3.0, 9.0], [-4.0, -1.0]])
