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
