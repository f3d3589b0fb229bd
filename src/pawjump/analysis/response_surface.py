"""Full quadratic response surface with t ratios (thesis section 6.1, eq. 6.1, Table 6.1).

Terms follow JMP's "centred polynomials": the linear terms use the raw parameter, the two-way
interactions and squares use parameters centred at the data means, e.g. ``(t_w - 0.66)(omega3 - 0.10)``.
Centring changes neither the fitted surface nor R^2 (the terms span the same space); it makes each linear
coefficient the slope at the data mean and keeps the columns far less collinear.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from pawjump.analysis.errors import AnalysisError, DegenerateResponseError, TooFewTrialsError
from pawjump.analysis.validation import fold_indices, out_of_fold_predictions, r2_score
from pawjump.parameters import PARAMETERS_BY_NAME

INTERCEPT = "intercept"


def _centred(symbol: str, centre: float) -> str:
    """``(ω3 + 10.7)`` for a negative centre rather than ``(ω3 − -10.7)``."""
    return f"({symbol} − {centre:.3g})" if centre >= 0 else f"({symbol} + {-centre:.3g})"


@dataclass(frozen=True)
class Term:
    """One column of the design: ``factors`` is () for the intercept, (a,) linear, (a, b) or (a, a) quadratic."""

    name: str
    factors: tuple[str, ...]


def quadratic_terms(names: Sequence[str]) -> tuple[Term, ...]:
    """Intercept, linear, two-way interactions (i < j), squares: 1 + 2p + p(p-1)/2 terms, eq. 6.1 order."""
    names = tuple(names)
    terms = [Term(INTERCEPT, ())]
    terms += [Term(a, (a,)) for a in names]
    terms += [Term(f"{a}*{b}", (a, b)) for i, a in enumerate(names) for b in names[i + 1:]]
    terms += [Term(f"{a}^2", (a, a)) for a in names]
    return tuple(terms)


def n_quadratic_terms(p: int) -> int:
    return 1 + 2 * p + p * (p - 1) // 2


def design_matrix(X: np.ndarray, names: Sequence[str], centers: np.ndarray) -> np.ndarray:
    """(n, n_terms) design: raw linear columns, centred products; ``centers`` (p,) are the data means."""
    X = np.asarray(X, dtype=float)
    index = {n: j for j, n in enumerate(names)}
    Z = X - np.asarray(centers, dtype=float)
    columns = []
    for term in quadratic_terms(names):
        if not term.factors:
            columns.append(np.ones(len(X)))
        elif len(term.factors) == 1:
            columns.append(X[:, index[term.factors[0]]])
        else:
            columns.append(Z[:, index[term.factors[0]]] * Z[:, index[term.factors[1]]])
    return np.column_stack(columns)


class QuadraticModel:
    """Least-squares full quadratic as a fit/predict regressor (used by cross-validation and comparisons)."""

    def __init__(self, names: Sequence[str]) -> None:
        self.names = tuple(names)

    def fit(self, X: np.ndarray, y: np.ndarray) -> "QuadraticModel":
        X = np.asarray(X, dtype=float)
        self.centers_ = X.mean(axis=0)
        D = design_matrix(X, self.names, self.centers_)
        self.coef_, *_ = np.linalg.lstsq(D, np.asarray(y, dtype=float), rcond=None)
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        return design_matrix(X, self.names, self.centers_) @ self.coef_


@dataclass(frozen=True, eq=False)
class ResponseSurfaceResult:
    """Coefficient table and fit quality of the quadratic response surface (heights in metres)."""

    names: tuple[str, ...]
    terms: tuple[Term, ...]
    centers: np.ndarray      # (p,) data means used for centring
    coef: np.ndarray         # (n_terms,)
    std_err: np.ndarray
    t: np.ndarray
    p: np.ndarray
    r2: float
    r2_adj: float
    r2_cv: float
    cv_method: str           # "5-fold" or "leave-one-out"
    n: int
    residual_dof: int
    y: np.ndarray            # (n,) actual heights
    fitted: np.ndarray       # (n,) in-sample predictions (Figure 6.1)
    cv_predicted: np.ndarray  # (n,) out-of-fold predictions

    def label(self, term: Term) -> str:
        """JMP-style label, e.g. ``(t_w − 0.66)(ω3 − 0.1)``; uses the registry symbols."""
        if not term.factors:
            return "intercept"
        if len(term.factors) == 1:
            return _symbol(term.factors[0])
        parts = [_centred(_symbol(f), self.centers[self.names.index(f)]) for f in term.factors]
        return parts[0] + "²" if term.factors[0] == term.factors[1] else "".join(parts)

    def to_df(self) -> pd.DataFrame:
        return pd.DataFrame({
            "term": [t.name for t in self.terms],
            "label": [self.label(t) for t in self.terms],
            "coef": self.coef, "std_err": self.std_err, "t": self.t, "p": self.p,
        })

    def significant(self, threshold: float = 2.0) -> pd.DataFrame:
        """Terms with |t| > ``threshold`` sorted by |t| descending (the layout of Table 6.1)."""
        df = self.to_df()
        df = df[df["t"].abs() > threshold]
        return df.reindex(df["t"].abs().sort_values(ascending=False).index).reset_index(drop=True)

    def predict(self, X: np.ndarray) -> np.ndarray:
        return design_matrix(X, self.names, self.centers) @ self.coef

    def parameter_t_ranking(self) -> pd.DataFrame:
        """Per parameter: t of its linear term, and the largest |t| over every term that contains it."""
        rows = []
        for name in self.names:
            involved = [i for i, term in enumerate(self.terms) if name in term.factors]
            linear = next(i for i in involved if len(self.terms[i].factors) == 1)
            best = max(involved, key=lambda i: abs(self.t[i]))
            rows.append({"parameter": name, "t_linear": self.t[linear], "max_abs_t": abs(self.t[best]),
                         "max_t_term": self.terms[best].name})
        df = pd.DataFrame(rows)
        df["t_rank"] = df["max_abs_t"].rank(ascending=False, method="min").astype(int)
        return df

    def to_json_dict(self) -> dict:
        return {
            "r2": self.r2, "r2_adj": self.r2_adj, "r2_cv": self.r2_cv, "cv_method": self.cv_method,
            "n": self.n, "residual_dof": self.residual_dof,
            "centers": dict(zip(self.names, map(float, self.centers))),
            "terms": [
                {"term": t.name, "coef": float(c), "std_err": float(s), "t": float(tv), "p": float(pv)}
                for t, c, s, tv, pv in zip(self.terms, self.coef, self.std_err, self.t, self.p)
            ],
        }


def _symbol(name: str) -> str:
    return PARAMETERS_BY_NAME[name].symbol if name in PARAMETERS_BY_NAME else name


def required_trials(p: int) -> int:
    """Successful trials the full quadratic in ``p`` parameters needs: one more than its terms."""
    return n_quadratic_terms(p) + 1


def fit_response_surface(
    X: np.ndarray, y: np.ndarray, names: Sequence[str], *, folds: int = 5, seed: int = 0
) -> ResponseSurfaceResult:
    """Least-squares full quadratic (statsmodels OLS) with t ratios, R^2, adjusted R^2 and CV R^2.

    ``X`` (n, p) in ``names`` order, ``y`` (n,) heights. Needs n >= n_terms + 1 (46 for 8 parameters)
    and heights that vary (DegenerateResponseError otherwise).
    Cross-validation is ``folds``-fold; when a training fold would have fewer rows than terms + 1 it is
    leave-one-out instead (exact, from the hat matrix), and ``cv_method`` says which.
    """
    import statsmodels.api as sm

    X, y, names = _check_xy(X, y, names)
    n_terms = n_quadratic_terms(len(names))
    need = n_terms + 1
    if len(y) < need:
        raise TooFewTrialsError(
            f"successful trials: have {len(y)}, need at least {need} for the full quadratic in {len(names)} "
            f"parameters ({n_terms} terms plus one residual degree of freedom)", have=len(y), need=need)
    if np.ptp(y) == 0.0:
        raise DegenerateResponseError(
            f"jump_height_m: all {len(y)} successful trials have the same height ({y[0]:.4g} m); a response "
            "surface needs heights that vary (did any jump take off?)")
    centers = X.mean(axis=0)
    D = design_matrix(X, names, centers)
    rank = np.linalg.matrix_rank(D)
    if rank < n_terms:
        raise AnalysisError(
            f"trials: the design has rank {rank} < {n_terms} terms; the successful trials do not span the "
            "quadratic (parameters collinear or taking too few distinct values)")
    fit = sm.OLS(y, D).fit()
    cv_pred, cv_method = _cv_predictions(X, y, names, D, fit, folds, seed)
    return ResponseSurfaceResult(
        names=names, terms=quadratic_terms(names), centers=centers,
        coef=np.asarray(fit.params), std_err=np.asarray(fit.bse), t=np.asarray(fit.tvalues),
        p=np.asarray(fit.pvalues), r2=float(fit.rsquared), r2_adj=float(fit.rsquared_adj),
        r2_cv=r2_score(y, cv_pred), cv_method=cv_method, n=len(y), residual_dof=int(round(fit.df_resid)),
        y=y, fitted=np.asarray(fit.fittedvalues), cv_predicted=cv_pred,
    )


def _cv_predictions(X, y, names, D, fit, folds, seed) -> tuple[np.ndarray, str]:
    smallest_train = len(y) - max(len(f) for f in fold_indices(len(y), folds, seed))
    if smallest_train >= D.shape[1] + 1:
        return out_of_fold_predictions(lambda: QuadraticModel(names), X, y, k=folds, seed=seed), f"{folds}-fold"
    leverage = fit.get_influence().hat_matrix_diag
    return y - fit.resid / (1.0 - leverage), "leave-one-out"


def _check_xy(X, y, names) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    names = tuple(names)
    if X.ndim != 2 or X.shape[1] != len(names):
        raise AnalysisError(f"X: expected shape (n, {len(names)}) for parameters {', '.join(names)}, got {X.shape}")
    if y.shape != (X.shape[0],):
        raise AnalysisError(f"y: expected shape ({X.shape[0]},), got {y.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(y))):
        raise AnalysisError("X, y: must be finite (drop failed trials first)")
    return X, y, names


MIN_CV_R2 = 0.3   # under this cross-validated R^2 the surface predicts too little for its t ratios to mean much


def fit_warnings(res: ResponseSurfaceResult) -> list[str]:
    """Warnings to print above a response surface's coefficient table: its cross-validated R^2 under
    MIN_CV_R2 (or not finite), where the |t| > 2 terms describe noise as readily as the response."""
    if not math.isfinite(res.r2_cv) or res.r2_cv < MIN_CV_R2:
        return [f"the cross-validated R^2 is {res.r2_cv:.3f} ({res.cv_method}, n = {res.n}), under {MIN_CV_R2}: the "
                "quadratic surface predicts new trials poorly, so its t ratios and |t| > 2 terms are not "
                "evidence of what matters; run more trials (or a narrower space), or compare `analyze surrogate`"]
    return []
