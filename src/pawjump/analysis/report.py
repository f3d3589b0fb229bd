"""One HTML page with every table and figure of a study (figures embedded as base64 PNG; tables also CSV).

Sections: summary, convergence, parameters (best trial beside Tables 5.4/5.5), response surface
(Table 6.1, Figure 6.1), surrogates and global sensitivity (CV R^2, Sobol beside t ratios, slices of the
best surrogate through the best trial) and, when ``vary`` is given, one-at-a-time sensitivity on the
co-simulation.
"""

from __future__ import annotations

import html
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from pawjump.analysis import figures
from pawjump.analysis.data import StudyData, successful, trials_dataframe
from pawjump.analysis.errors import AnalysisError, TooFewTrialsError
from pawjump.analysis.response_surface import fit_response_surface
from pawjump.analysis.sensitivity import Evaluate, one_at_a_time, simulate_with_traces
from pawjump.analysis.study import surrogate_sensitivity
from pawjump.analysis.surrogates import GP_MAX_POINTS
from pawjump.parameters import PARAMETERS_BY_NAME

_CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:13px;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f0f0f0}img{max-width:100%}.note{color:#a33}h2{border-bottom:1px solid #999}"""


@dataclass(frozen=True)
class Report:
    path: Path
    sections: tuple[str, ...]
    notes: tuple[str, ...]  # sections that could not be built, and why


def build_report(
    storage: str, study: str, out_dir: Path, *, names: Sequence[str] | None = None, folds: int = 5,
    seed: int = 0, sobol_n: int = 1024, gp_max_points: int = GP_MAX_POINTS,
    vary: Mapping[str, Sequence[float]] | None = None, evaluate: Evaluate = simulate_with_traces,
) -> Report:
    """Write ``out_dir/index.html`` (and the tables as CSV) for ``study`` in ``storage``."""
    out_dir = Path(out_dir)
    trials = trials_dataframe(storage, study)
    data = successful(trials, names)
    out_dir.mkdir(parents=True, exist_ok=True)
    page = _Page(out_dir)
    page.h1(f"pawjump report: study {study}")
    page.p(f"storage: {storage}")
    _summary(page, trials, data)
    _convergence(page, trials)
    _parameters(page, data)
    _response_surface(page, data, folds, seed)
    _surrogates(page, data, folds, seed, sobol_n, gp_max_points)
    if vary:
        _one_at_a_time(page, vary, evaluate)
    path = out_dir / "index.html"
    path.write_text(page.render(), encoding="utf-8")
    return Report(path=path, sections=tuple(page.sections), notes=tuple(page.notes))


class _Page:
    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.parts: list[str] = []
        self.sections: list[str] = []
        self.notes: list[str] = []

    def h1(self, text: str) -> None:
        self.parts.append(f"<h1>{html.escape(text)}</h1>")

    def h2(self, text: str) -> None:
        self.sections.append(text)
        self.parts.append(f"<h2>{html.escape(text)}</h2>")

    def p(self, text: str) -> None:
        self.parts.append(f"<p>{html.escape(text)}</p>")

    def note(self, section: str, text: str) -> None:
        self.notes.append(f"{section}: {text}")
        self.parts.append(f'<p class="note">{html.escape(text)}</p>')

    def table(self, df: pd.DataFrame, csv_name: str | None = None, fmt: str = "{:.4g}") -> None:
        if csv_name:
            df.to_csv(self.out_dir / csv_name, index=False)
        self.parts.append(df.to_html(index=False, float_format=fmt.format, na_rep="", border=0))

    def figure(self, fig, alt: str) -> None:
        self.parts.append(f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{figures.to_base64_png(fig)}">')

    def render(self) -> str:
        body = "\n".join(self.parts)
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>pawjump report</title>"
                f"<style>{_CSS}</style></head><body>\n{body}\n</body></html>\n")


def _summary(page: _Page, trials: pd.DataFrame, data: StudyData) -> None:
    page.h2("Summary")
    states = trials["state"].astype(str).value_counts() if "state" in trials.columns else pd.Series(dtype=int)
    rows = [("trials", len(trials)), ("successful (fitted)", len(data.y))]
    rows += [(f"state {k}", int(v)) for k, v in states.items()]
    if len(data.y):
        rows += [("best jump height (mm)", f"{data.y.max() * 1000:.1f}"),
                 ("mean jump height (mm)", f"{data.y.mean() * 1000:.1f}")]
    page.table(pd.DataFrame(rows, columns=["quantity", "value"]))
    if "failure_reason" in trials.columns:
        reasons = trials["failure_reason"].dropna().astype(str).value_counts()
        if len(reasons):
            page.p("failure reasons of the failed trials:")
            page.table(reasons.rename_axis("failure_reason").reset_index(name="trials"), "failure_reasons.csv")


def _convergence(page: _Page, trials: pd.DataFrame) -> None:
    page.h2("Convergence")
    page.figure(figures.convergence(trials), "convergence")


def _parameters(page: _Page, data: StudyData) -> None:
    page.h2("Parameters")
    if not len(data.y):
        page.note("Parameters", "no successful trials")
        return
    best = data.X[int(np.argmax(data.y))]
    rows = []
    for name, value in zip(data.names, best):
        spec = PARAMETERS_BY_NAME.get(name)
        rows.append({"parameter": name, "unit": spec.unit if spec else "", "best trial": value,
                     "Table 5.5 optimized": spec.optimized if spec else np.nan,
                     "lower (5.4)": spec.lower if spec else np.nan, "upper (5.4)": spec.upper if spec else np.nan,
                     "trials min": data.X[:, data.names.index(name)].min(),
                     "trials max": data.X[:, data.names.index(name)].max()})
    page.table(pd.DataFrame(rows), "parameters.csv")
    page.figure(figures.parameter_scatter(data.X, data.y, data.names), "height against each parameter")


def _response_surface(page: _Page, data: StudyData, folds: int, seed: int) -> None:
    page.h2("Response surface (section 6.1)")
    try:
        rsm = fit_response_surface(data.X, data.y, data.names, folds=folds, seed=seed)
    except (TooFewTrialsError, AnalysisError) as exc:
        page.note("Response surface", str(exc))
        return
    page.table(pd.DataFrame([{"n": rsm.n, "R²": rsm.r2, "adjusted R²": rsm.r2_adj,
                              f"CV R² ({rsm.cv_method})": rsm.r2_cv}]))
    page.p("terms with |t| > 2, sorted by |t| (Table 6.1 layout; heights in m):")
    page.table(rsm.significant(), "rsm_significant.csv")
    rsm.to_df().to_csv(page.out_dir / "rsm_terms.csv", index=False)
    page.figure(figures.actual_vs_predicted(rsm), "actual vs predicted")


def _surrogates(page: _Page, data: StudyData, folds: int, seed: int, sobol_n: int, gp_max_points: int) -> None:
    page.h2("Surrogates and global sensitivity")
    try:
        res = surrogate_sensitivity(data.X, data.y, data.names, folds=folds, seed=seed, sobol_n=sobol_n,
                                    gp_max_points=gp_max_points)
    except AnalysisError as exc:
        page.note("Surrogates", str(exc))
        return
    page.p(f"{folds}-fold cross-validated R² on the same folds; best: {res.comparison.best_name}")
    page.table(res.comparison.to_df(), "surrogates.csv")
    for why in res.comparison.skipped.values():
        page.note("Surrogates", why)
    page.p(f"Sobol indices of the best surrogate (N = {res.sobol.n}, inputs uniform over the trials' range) "
           "beside the response-surface t ratios:")
    page.table(res.table, "sensitivity.csv")
    page.figure(figures.sensitivity_bars(res.table), "Sobol indices and t ratios")
    best = data.X[int(np.argmax(data.y))]
    page.p("best surrogate along each parameter through the best trial:")
    page.figure(figures.surrogate_slices(res.comparison.predict, best, res.sobol.bounds, data.names), "slices")


def _one_at_a_time(page: _Page, vary: Mapping[str, Sequence[float]], evaluate: Evaluate) -> None:
    page.h2("One-at-a-time sensitivity (section 6.2.2)")
    try:
        oat = one_at_a_time(vary, evaluate=evaluate)
    except (AnalysisError, ValueError) as exc:
        page.note("One-at-a-time", str(exc))
        return
    page.p(f"base: optimized preset, height {oat.base_height_m * 1000:.1f} mm")
    page.table(oat.to_df(), "one_at_a_time.csv")
    page.table(oat.peaks(), "one_at_a_time_peaks.csv")
    page.figure(figures.one_at_a_time(oat), "one at a time")
