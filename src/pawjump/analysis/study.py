"""The analyses of section 6.1 and its future work, run on a study's successful trials."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from pawjump.analysis.data import StudyData, load_study
from pawjump.analysis.errors import TooFewTrialsError, check_sizes
from pawjump.analysis.global_sensitivity import SobolResult, data_bounds, sensitivity_table, sobol_indices
from pawjump.analysis.response_surface import ResponseSurfaceResult, fit_response_surface
from pawjump.analysis.surrogates import GP_MAX_POINTS, MODEL_NAMES, SurrogateComparison, compare_surrogates


@dataclass(frozen=True, eq=False)
class SurrogateSensitivityResult:
    """Surrogates compared by CV R^2; Sobol indices of the best; t-ratio ranking beside them."""

    comparison: SurrogateComparison
    sobol: SobolResult
    rsm: ResponseSurfaceResult | None  # None when too few trials for the quadratic's t ratios
    table: pd.DataFrame

    def to_df(self) -> pd.DataFrame:
        return self.table

    def to_json_dict(self) -> dict:
        models = [{"name": r.model, "r2_cv": float(r.r2_cv)} for r in self.comparison.to_df().itertuples()]
        return {
            "n": self.comparison.n, "folds": self.comparison.folds, "models": models,
            "best": self.comparison.best_name, "skipped": self.comparison.skipped,
            "sobol": self.sobol.to_json_dict(),
            "sobol_n": self.sobol.n,
            "sobol_bounds": {n: [float(lo), float(hi)] for n, (lo, hi) in zip(self.sobol.names, self.sobol.bounds)},
            "ranking": _records(self.table),
        }


def surrogate_sensitivity(
    X: np.ndarray, y: np.ndarray, names: Sequence[str], *, models: Sequence[str] = MODEL_NAMES,
    folds: int = 5, seed: int = 0, sobol_n: int = 1024, bounds: np.ndarray | None = None,
    gp_max_points: int = GP_MAX_POINTS,
) -> SurrogateSensitivityResult:
    """Compare surrogates, run Sobol on the best over ``bounds`` (default: the trials' min/max box)."""
    check_sizes(folds=folds, sobol_n=sobol_n, gp_max_points=gp_max_points)
    names = tuple(names)
    comparison = compare_surrogates(X, y, names, models=models, folds=folds, seed=seed, gp_max_points=gp_max_points)
    box = data_bounds(X) if bounds is None else np.asarray(bounds, float)
    sobol = sobol_indices(comparison.predict, names, box, n=sobol_n, seed=seed)
    try:
        rsm = fit_response_surface(X, y, names, folds=folds, seed=seed)
        ranking = rsm.parameter_t_ranking()
    except TooFewTrialsError:
        rsm, ranking = None, pd.DataFrame()
    return SurrogateSensitivityResult(comparison=comparison, sobol=sobol, rsm=rsm,
                                      table=sensitivity_table(ranking, sobol))


def study_response_surface(storage: str, study: str, names: Sequence[str] | None = None, *, folds: int = 5,
                           response: str = "jump_height_m",
                           seed: int = 0) -> tuple[StudyData, ResponseSurfaceResult]:
    """Fit the full quadratic response surface (thesis section 6.1) to a stored study's successful trials.

    Args:
        storage: the study's store: an SQLAlchemy URL or SQLite file (what ``pawjump optimize --storage``
            or ``pawjump.optimize.optimize_jump(storage=...)`` wrote).
        study: the study's name.
        names: the parameters fitted (default: every parameter the study varied).
        folds: cross-validation folds for ``r2_cv`` (at least 2).
        response: the trial column fitted (``jump_height_m``, m; or ``step_clearance_m``).
        seed: the folds' shuffle seed.

    Returns:
        ``(data, result)``: the trials fitted (:class:`~pawjump.analysis.data.StudyData`) and the fit
        (:class:`~pawjump.analysis.response_surface.ResponseSurfaceResult`: coefficients with t ratios,
        ``r2``, ``r2_cv``; ``fit_warnings(result)`` says when its cross-validated R^2 is too low to read).

    Raises:
        pawjump.analysis.AnalysisError: no such study, an unknown parameter, too few successful trials
            for the quadratic's terms, or heights that are all the same.
    """
    check_sizes(folds=folds)
    data = load_study(storage, study, names, response)
    return data, fit_response_surface(data.X, data.y, data.names, folds=folds, seed=seed)


def _records(df: pd.DataFrame) -> list[dict]:
    return [{k: _jsonable(v) for k, v in row.items()} for row in df.to_dict(orient="records")]


def _jsonable(v):
    if isinstance(v, (np.floating, float)):
        return None if not np.isfinite(v) else float(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v
