"""Sobol first-order and total indices (SALib, Saltelli/Jansen estimators) of any vectorized function."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from pawjump.analysis.errors import AnalysisError


@dataclass(frozen=True, eq=False)
class SobolResult:
    """Per parameter: S1 and ST with their 95 % bootstrap half-widths; ``n`` is SALib's base sample N."""

    names: tuple[str, ...]
    bounds: np.ndarray  # (p, 2)
    S1: np.ndarray
    S1_conf: np.ndarray
    ST: np.ndarray
    ST_conf: np.ndarray
    n: int

    def to_df(self) -> pd.DataFrame:
        return pd.DataFrame({
            "parameter": list(self.names), "lower": self.bounds[:, 0], "upper": self.bounds[:, 1],
            "S1": self.S1, "S1_conf": self.S1_conf, "ST": self.ST, "ST_conf": self.ST_conf,
        })

    def to_json_dict(self) -> dict[str, dict[str, float]]:
        return {n: {"S1": float(s1), "ST": float(st)} for n, s1, st in zip(self.names, self.S1, self.ST)}


def sobol_indices(
    func: Callable[[np.ndarray], np.ndarray], names: Sequence[str], bounds: np.ndarray, *,
    n: int = 1024, seed: int = 0,
) -> SobolResult:
    """Sobol indices of ``func`` (maps (m, p) -> (m,)) with inputs uniform on ``bounds`` (p, 2).

    Evaluates ``func`` on n * (p + 2) points; ``n`` should be a power of two (Sobol sequence balance).
    ``seed`` seeds the Sobol sample and, as `bootstrap_seed` (seed + 1), the bootstrap of the ``*_conf``
    half-widths, so the same seed gives the same result, confidence columns included, for seed 0 too.
    """
    from SALib.analyze import sobol as sobol_analyze
    from SALib.sample import sobol as sobol_sample

    names = tuple(names)
    bounds = _check_bounds(bounds, names)
    boot_seed = bootstrap_seed(seed)
    if n < 16 or n & (n - 1):
        raise AnalysisError(f"n: Sobol base sample must be a power of two >= 16, got {n}")
    problem = {"num_vars": len(names), "names": list(names), "bounds": bounds.tolist()}
    X = sobol_sample.sample(problem, n, calc_second_order=False, seed=seed)
    Y = np.asarray(func(X), dtype=float).reshape(-1)
    if Y.shape != (len(X),) or not np.all(np.isfinite(Y)):
        raise AnalysisError(f"func: must return {len(X)} finite values, got shape {Y.shape}")
    if np.ptp(Y) == 0.0:
        raise AnalysisError("func: constant over the bounds, Sobol indices are undefined")
    res = sobol_analyze.analyze(problem, Y, calc_second_order=False, seed=boot_seed)
    return SobolResult(names=names, bounds=bounds, S1=np.asarray(res["S1"]), S1_conf=np.asarray(res["S1_conf"]),
                       ST=np.asarray(res["ST"]), ST_conf=np.asarray(res["ST_conf"]), n=n)


def bootstrap_seed(seed: int) -> int:
    """The seed handed to SALib's analysis for its confidence bootstrap: ``seed + 1``, never zero for a
    valid (non-negative) seed. SALib 1.6 seeds its bootstrap only ``if seed:``, so a seed of 0 would
    leave the ``*_conf`` columns to an unseeded generator (0.073, 0.080, 0.077 on three runs, issue 24)."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise AnalysisError(f"seed: must be a non-negative integer, got {seed!r}")
    return int(seed) + 1


def data_bounds(X: np.ndarray) -> np.ndarray:
    """(p, 2) min/max of each column: the box the surrogate was trained on."""
    X = np.asarray(X, float)
    return np.column_stack([X.min(axis=0), X.max(axis=0)])


def _check_bounds(bounds: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    bounds = np.asarray(bounds, dtype=float)
    if bounds.shape != (len(names), 2):
        raise AnalysisError(f"bounds: expected shape ({len(names)}, 2), got {bounds.shape}")
    for name, (lo, hi) in zip(names, bounds):
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise AnalysisError(f"bounds: {name} needs finite lower < upper, got [{lo}, {hi}]")
    return bounds


def sensitivity_table(t_ranking: pd.DataFrame, sobol: SobolResult) -> pd.DataFrame:
    """The t-ratio ranking of the response surface beside the Sobol indices, one row per parameter.

    ``t_ranking`` is :meth:`ResponseSurfaceResult.parameter_t_ranking` (may be empty when the quadratic
    could not be fitted: the t columns are then NaN). Sorted by ST, descending.
    """
    df = sobol.to_df()[["parameter", "S1", "S1_conf", "ST", "ST_conf"]]
    if len(t_ranking):
        df = df.merge(t_ranking, on="parameter", how="left")
    else:
        df = df.assign(t_linear=np.nan, max_abs_t=np.nan, max_t_term=None, t_rank=np.nan)
    df["ST_rank"] = df["ST"].rank(ascending=False, method="min").astype(int)
    return df.sort_values("ST", ascending=False).reset_index(drop=True)
