"""One HTML page with every table and figure of a study (figures embedded as base64 PNG; tables also CSV).

Sections: provenance (pawjump version, dates, robot and the hash of its spec, optimizer, seed,
evaluations, step, storage), summary, convergence, parameters (best trial beside Tables 5.4/5.5), the best
jump (re-simulated: side view of the wheel and CG paths, hip angles, wheel speeds and an embedded GIF
animation), response surface (Table 6.1, Figure 6.1), surrogates and global sensitivity (CV R^2, each
surrogate's prediction at the best trial beside its measured height, Sobol beside t ratios, slices of the
best surrogate through the best trial) and, when ``vary`` is given, one-at-a-time sensitivity on the
co-simulation. Every figure and table has a numbered caption; lengths and heights are in mm throughout.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from pawjump.analysis import figures
from pawjump.analysis.data import StudyData, reader_url, successful, trials_dataframe
from pawjump.analysis.errors import AnalysisError, TooFewTrialsError, check_sizes
from pawjump.analysis.response_surface import fit_response_surface
from pawjump.analysis.sensitivity import Evaluate, one_at_a_time, simulate_with_traces
from pawjump.analysis.study import surrogate_sensitivity
from pawjump.analysis.surrogates import GP_MAX_POINTS, predictions_at
from pawjump.viz.captions import WrittenFile, caption_of, png_base64
from pawjump.robot.design import DESIGN_NAMES, DESIGN_VARIABLES, robot_for_design
from pawjump.parameters import PARAMETER_NAMES, PARAMETERS_BY_NAME, JumpParams, ParameterError
from pawjump.viz.plots import hip_angles_figure, wheel_paths_figure, wheel_speeds_figure
from pawjump.study.provenance import robot_of, robot_sha256
from pawjump.robot.spec import RobotSpec, RobotSpecError, default_robot
from pawjump.study.store import study_metadata
from pawjump.study.urls import mask_url
from pawjump.files import atomic_path, write_text

MM = 1000.0
ANIMATION_FILE = "best_jump.gif"
ANIMATION_FPS = 10             # frames per simulated second: a small GIF
ANIMATION_SIZE_PX = (384, 216)
NOT_RECORDED = "not recorded (a study written before pawjump recorded it)"
SURROGATE_TITLES = {"quadratic": "The quadratic response surface", "gp": "The GP",
                    "additive_spline": "The additive spline"}

_CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:13px;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f0f0f0}img{max-width:100%}.note{color:#a33}h2{border-bottom:1px solid #999}
figure{margin:1em 0}figcaption,.caption{font-size:13px;color:#444;margin:0.3em 0}"""


@dataclass(frozen=True)
class Report:
    path: Path
    sections: tuple[str, ...]
    notes: tuple[str, ...]  # sections that could not be built, and why
    files: tuple[WrittenFile, ...] = ()   # index.html and the files beside it (CSV tables, the animation)


Simulate = Callable[..., Any]


def _simulate(params: JumpParams, *, robot: RobotSpec, timestep_s: float | None):
    from pawjump.runs.jump import Scenario, simulate   # lazy: MuJoCo and numba only when the best jump is run

    scenario = Scenario() if timestep_s is None else Scenario(timestep_s=timestep_s)
    return simulate(params, robot=robot, scenario=scenario, keep_trace=True)


def build_report(
    storage: str, study: str, out_dir: Path, *, names: Sequence[str] | None = None, folds: int = 5,
    seed: int = 0, sobol_n: int = 1024, gp_max_points: int = GP_MAX_POINTS,
    vary: Mapping[str, Sequence[float]] | None = None, evaluate: Evaluate = simulate_with_traces,
    robot: RobotSpec | None = None, best_jump: bool = True, animation: bool = True, renderer: str = "auto",
    simulate_best: Simulate = _simulate,
) -> Report:
    """Write ``out_dir/index.html`` (and the tables as CSV, the best jump's GIF) for ``study`` in ``storage``.

    ``robot``: the robot the best jump is re-simulated on when the study did not record one (else the
    recorded one is used and a different ``robot`` is noted); ``best_jump``/``animation``: re-simulate the best
    trial and embed its figures / its animation (``renderer`` as in ``pawjump.viz.animate``).
    """
    check_sizes(folds=folds, sobol_n=sobol_n, gp_max_points=gp_max_points)
    out_dir = Path(out_dir)
    trials = trials_dataframe(storage, study)
    meta = study_metadata(reader_url(storage), study)
    data = successful(trials, names)
    out_dir.mkdir(parents=True, exist_ok=True)
    page = _Page(out_dir)
    # every figure's title names the robot (as the study recorded it) and the study it shows
    page.robot, page.preset = (meta.get("provenance") or {}).get("robot_name"), f"study {study}"
    page.h1(f"pawjump report: study {study}")
    _provenance(page, storage, study, trials, data, meta)
    _summary(page, trials, data)
    _convergence(page, trials)
    _parameters(page, data)
    if best_jump:
        _best_jump(page, trials, data, meta["provenance"], robot, simulate_best, animation, renderer)
    _response_surface(page, data, folds, seed)
    _surrogates(page, data, folds, seed, sobol_n, gp_max_points)
    if vary:
        _one_at_a_time(page, vary, evaluate)
    path = write_text(out_dir / "index.html", page.render())   # through a temporary file and a rename
    index = WrittenFile(path, f"the report of study {study}: {page.n_figures} figures and {page.n_tables} tables")
    return Report(path=path, sections=tuple(page.sections), notes=tuple(page.notes), files=(index, *page.files))


class _Page:
    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.parts: list[str] = []
        self.sections: list[str] = []
        self.notes: list[str] = []
        self.files: list[WrittenFile] = []
        self.n_figures = 0
        self.n_tables = 0
        self.robot: str | None = None    # what the figures' titles name
        self.preset: str | None = None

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

    def table(self, df: pd.DataFrame, caption: str, csv_name: str | None = None, fmt: str = "{:.4g}") -> None:
        """A numbered caption, then the table (lengths in mm: see :func:`in_mm`); also ``csv_name``."""
        df = in_mm(df)
        self.n_tables += 1
        if csv_name:
            with atomic_path(self.out_dir / csv_name) as tmp:
                df.to_csv(tmp, index=False)
            self.files.append(WrittenFile(self.out_dir / csv_name, f"Table {self.n_tables}: {caption}"))
        self.parts.append(f'<p class="caption"><b>Table {self.n_tables}.</b> {html.escape(caption)}</p>')
        self.parts.append(df.to_html(index=False, float_format=fmt.format, na_rep="", border=0))

    def figure(self, fig, alt: str) -> None:
        """The figure (its caption left out of the picture) with its numbered caption under it."""
        self.n_figures += 1
        self.parts.append(f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{png_base64(fig)}">'
                          f"<figcaption><b>Figure {self.n_figures}.</b> {html.escape(caption_of(fig))}</figcaption>"
                          "</figure>")

    def animation(self, path: Path, caption: str) -> None:
        self.n_figures += 1
        self.files.append(WrittenFile(path, f"Figure {self.n_figures}: {caption}"))
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        self.parts.append(f'<figure><img alt="animation of the best jump" src="data:image/gif;base64,{data}">'
                          f"<figcaption><b>Figure {self.n_figures}.</b> {html.escape(caption)}</figcaption></figure>")

    def render(self) -> str:
        body = "\n".join(self.parts)
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>pawjump report</title>"
                f"<style>{_CSS}</style></head><body>\n{body}\n</body></html>\n")


def in_mm(df: pd.DataFrame) -> pd.DataFrame:
    """Every length column (name ending ``_m``) times 1000 and renamed ``_mm``; other columns as they are."""
    out = df.copy()
    renames = {}
    for column in out.columns:
        if isinstance(column, str) and column.endswith("_m") and pd.api.types.is_numeric_dtype(out[column]):
            out[column] = out[column] * MM
            renames[column] = column[:-2] + "_mm"
    return out.rename(columns=renames)


def _provenance(page: _Page, storage: str, study: str, trials: pd.DataFrame, data: StudyData,
                meta: Mapping[str, Mapping[str, Any]]) -> None:
    from pawjump import __version__   # lazy: pawjump/__init__ is the package root

    page.h2("Provenance")
    prov, config = meta["provenance"], meta["config"]
    step = prov.get("timestep_s")
    rows = [
        ("pawjump version (report)", __version__),
        ("pawjump version (study)", prov.get("pawjump_version", NOT_RECORDED)),
        ("report written (UTC)", _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")),
        ("study created (UTC)", prov.get("created_utc", NOT_RECORDED)),
        ("robot", prov.get("robot_name", NOT_RECORDED)),
        ("robot spec SHA-256 (first 16 hex digits)", prov.get("robot_sha256", NOT_RECORDED)),
        ("optimizer", config.get("optimizer", NOT_RECORDED)),
        ("seed", config.get("seed", NOT_RECORDED)),
        ("population (batch per generation)", config.get("population", NOT_RECORDED)),
        ("evaluations (trials stored)", len(trials)),
        ("successful evaluations", len(data.y)),
        ("simulation step (ms)", f"{step * 1000:g}" if step is not None else NOT_RECORDED),
        ("study", study),
        ("study storage", mask_url(storage)),
    ]
    page.table(pd.DataFrame(rows, columns=["quantity", "value"]).astype(str),
               "Where these numbers come from: the software, the robot (a hash of its whole spec), the optimizer "
               "and the study.")


def _summary(page: _Page, trials: pd.DataFrame, data: StudyData) -> None:
    page.h2("Summary")
    states = trials["state"].astype(str).value_counts() if "state" in trials.columns else pd.Series(dtype=int)
    rows = [("trials", len(trials)), ("successful (fitted)", len(data.y))]
    rows += [(f"state {k}", int(v)) for k, v in states.items()]
    if len(data.y):
        rows += [("best jump height (mm)", f"{data.y.max() * MM:.1f}"),
                 ("mean jump height (mm)", f"{data.y.mean() * MM:.1f}")]
    page.table(pd.DataFrame(rows, columns=["quantity", "value"]).astype(str),
               "Trials by state and the heights of the successful ones.")
    if "failure_reason" in trials.columns:
        reasons = trials["failure_reason"].dropna().astype(str).value_counts()
        if len(reasons):
            page.table(reasons.rename_axis("failure_reason").reset_index(name="trials"),
                       "Failure reasons of the failed trials.", "failure_reasons.csv")


def _convergence(page: _Page, trials: pd.DataFrame) -> None:
    page.h2("Convergence")
    page.figure(figures.convergence(trials, robot=page.robot, preset=page.preset), "convergence")


def _parameters(page: _Page, data: StudyData) -> None:
    page.h2("Parameters")
    if not len(data.y):
        page.note("Parameters", "no successful trials")
        return
    best = data.X[int(np.argmax(data.y))]
    rows = []
    for name, value in zip(data.names, best):
        spec = PARAMETERS_BY_NAME.get(name)
        column = data.X[:, data.names.index(name)]
        scale, unit = (MM, "mm") if _unit(name) == "m" else (1.0, _unit(name))
        rows.append({"parameter": name, "unit": unit, "best trial": value * scale,
                     "Table 5.5 optimized": spec.optimized if spec else np.nan,
                     "lower (5.4)": spec.lower if spec else np.nan, "upper (5.4)": spec.upper if spec else np.nan,
                     "trials min": column.min() * scale, "trials max": column.max() * scale})
    page.table(pd.DataFrame(rows), "The best trial's parameters beside Table 5.5's optimum, Table 5.4's bounds and "
                                   "the range the trials covered.", "parameters.csv")
    page.figure(figures.parameter_scatter(data.X, data.y, data.names, robot=page.robot, preset=page.preset),
                "height against each parameter")


def _unit(name: str) -> str:
    if name in PARAMETERS_BY_NAME:
        return PARAMETERS_BY_NAME[name].unit
    return next((v.unit for v in DESIGN_VARIABLES if v.name == name), "")


def _best_row(trials: pd.DataFrame, data: StudyData) -> pd.Series | None:
    """The stored trial of the best successful height (all its parameters, not only the analysed ones)."""
    if not len(data.y) or "jump_height_m" not in trials.columns:
        return None
    ok = trials[trials["state"].astype(str).str.contains("COMPLETE")] if "state" in trials.columns else trials
    heights = pd.to_numeric(ok[data.response], errors="coerce")
    return None if heights.dropna().empty else ok.loc[heights.idxmax()]


def _best_robot(row: pd.Series, provenance: Mapping[str, Any], robot: RobotSpec | None,
                page: _Page) -> RobotSpec:
    recorded = robot_of(provenance)
    if recorded is not None and robot is not None and robot_sha256(robot) != robot_sha256(recorded):
        page.note("Best jump", f"the study recorded robot {recorded.name} (spec {robot_sha256(recorded)}); "
                               f"simulated on it, not on the robot given ({robot.name}, spec {robot_sha256(robot)})")
    base = recorded or robot
    if base is None:
        base = default_robot()
        page.note("Best jump", f"the study did not record its robot; simulated on {base.name} (pass --robot)")
    design = {n: float(row[n]) for n in DESIGN_NAMES if n in row.index and pd.notna(row[n])}
    return robot_for_design(base, **design) if design else base


def _best_jump(page: _Page, trials: pd.DataFrame, data: StudyData, provenance: Mapping[str, Any],
               robot: RobotSpec | None, simulate_best: Simulate, animation: bool, renderer: str) -> None:
    page.h2("The best jump")
    row = _best_row(trials, data)
    if row is None:
        page.note("Best jump", "no successful trials")
        return
    try:
        params = JumpParams.from_mapping({n: float(row[n]) for n in PARAMETER_NAMES})
        spec = _best_robot(row, provenance, robot, page)
    except (KeyError, ParameterError, RobotSpecError) as exc:
        page.note("Best jump", f"cannot rebuild the best trial: {exc}")
        return
    step = provenance.get("timestep_s")
    result = simulate_best(params, robot=spec, timestep_s=step)
    stored = float(row[data.response])
    page.p(f"trial {row.get('number', '?')} on {spec.name}: stored {stored * MM:.1f} mm, re-simulated "
           f"{result.jump_height_m * MM:.1f} mm"
           + (f" ({result.failure_reason})" if result.failed else ""))
    label = f"best trial {row.get('number', '?')}"   # the best trial's parameters: a preset only by chance
    page.figure(wheel_paths_figure(result, spec, preset=label), "best jump: wheel and CG paths")
    page.figure(hip_angles_figure(result, robot_name=spec.name, preset=label), "best jump: hip angles")
    page.figure(wheel_speeds_figure(result, robot_name=spec.name, preset=label), "best jump: wheel speeds")
    if animation:
        _animation(page, params, spec, step, renderer)


def _animation(page: _Page, params: JumpParams, robot: RobotSpec, step: float | None, renderer: str) -> None:
    from pawjump.viz.animate import animate_jump   # lazy: the renderer only when an animation is asked for
    from pawjump.runs.jump import Scenario

    path = page.out_dir / ANIMATION_FILE
    scenario = Scenario() if step is None else Scenario(timestep_s=step)
    try:
        used = animate_jump(params, robot, path, fps=ANIMATION_FPS, renderer=renderer, scenario=scenario,
                            width_px=ANIMATION_SIZE_PX[0], height_px=ANIMATION_SIZE_PX[1], progress=False)
    except (OSError, RuntimeError, ValueError) as exc:
        page.note("Best jump", f"animation not written: {exc}")
        return
    page.animation(path, f"Animation of the best jump ({used} renderer, {ANIMATION_FPS} frames per simulated "
                         f"second, side view; also {ANIMATION_FILE}).")


def _response_surface(page: _Page, data: StudyData, folds: int, seed: int) -> None:
    page.h2("Response surface (section 6.1)")
    try:
        rsm = fit_response_surface(data.X, data.y, data.names, folds=folds, seed=seed)
    except (TooFewTrialsError, AnalysisError) as exc:
        page.note("Response surface", str(exc))
        return
    page.table(pd.DataFrame([{"n": rsm.n, "R²": rsm.r2, "adjusted R²": rsm.r2_adj,
                              f"CV R² ({rsm.cv_method})": rsm.r2_cv}]),
               "Fit of the full quadratic response surface: in sample, adjusted, and cross-validated.")
    page.table(_terms_mm(rsm.significant()), "Terms with |t| > 2, sorted by |t| (Table 6.1 layout); coefficients "
                                             "and standard errors in mm of height.", "rsm_significant.csv")
    _terms_mm(rsm.to_df()).to_csv(page.out_dir / "rsm_terms.csv", index=False)
    page.files.append(WrittenFile(page.out_dir / "rsm_terms.csv", "every response-surface term (coefficients in mm)"))
    page.figure(figures.actual_vs_predicted(rsm, robot=page.robot, preset=page.preset), "actual vs predicted")


def _terms_mm(df: pd.DataFrame) -> pd.DataFrame:
    return df.assign(coef=df["coef"] * MM, std_err=df["std_err"] * MM).rename(
        columns={"coef": "coef_mm", "std_err": "std_err_mm"})


def _surrogates(page: _Page, data: StudyData, folds: int, seed: int, sobol_n: int, gp_max_points: int) -> None:
    page.h2("Surrogates and global sensitivity")
    try:
        res = surrogate_sensitivity(data.X, data.y, data.names, folds=folds, seed=seed, sobol_n=sobol_n,
                                    gp_max_points=gp_max_points)
    except AnalysisError as exc:
        page.note("Surrogates", str(exc))
        return
    page.table(res.comparison.to_df(), f"{folds}-fold cross-validated R² of each surrogate on the same folds; "
                                       f"best: {res.comparison.best_name}.", "surrogates.csv")
    for why in res.comparison.skipped.values():
        page.note("Surrogates", why)
    i_best = int(np.argmax(data.y))
    best, measured = data.X[i_best], float(data.y[i_best])
    _predictions(page, res.comparison, data, best, measured, seed, gp_max_points)
    page.table(res.table, f"Sobol indices of the best surrogate (N = {res.sobol.n}, inputs uniform over the trials' "
                          "range) beside the response-surface t ratios.", "sensitivity.csv")
    page.figure(figures.sensitivity_bars(res.table, robot=page.robot, preset=page.preset), "Sobol indices and t ratios")
    page.figure(figures.surrogate_slices(res.comparison.predict, best, res.sobol.bounds, data.names,
                                         model=f"best surrogate ({res.comparison.best_name})", robot=page.robot,
                                         preset=page.preset), "slices")


def _predictions(page: _Page, comparison, data: StudyData, best: np.ndarray, measured: float, seed: int,
                 gp_max_points: int) -> None:
    """Each surrogate's prediction at the best trial beside the height the trial measured."""
    predicted = predictions_at(comparison, data.X, data.y, best, seed=seed, gp_max_points=gp_max_points)
    for name, value in predicted.items():
        page.p(f"{SURROGATE_TITLES.get(name, name)} predicts {value * MM:.0f} mm where the best trial jumped "
               f"{measured * MM:.0f} mm.")
    rows = [{"model": name, "predicted_at_best_m": value, "measured_best_m": measured,
             "predicted_minus_measured_m": value - measured, "r2_cv": comparison.r2_cv[name]}
            for name, value in predicted.items()]
    page.table(pd.DataFrame(rows), "Each surrogate (fitted on every successful trial) at the best trial's "
                                   "parameters, beside the height that trial jumped.", "surrogate_at_best.csv")


def _one_at_a_time(page: _Page, vary: Mapping[str, Sequence[float]], evaluate: Evaluate) -> None:
    page.h2("One-at-a-time sensitivity (section 6.2.2)")
    try:
        oat = one_at_a_time(vary, evaluate=evaluate)
    except (AnalysisError, ValueError) as exc:
        page.note("One-at-a-time", str(exc))
        return
    page.p(f"base: optimized preset, height {oat.base_height_m * MM:.1f} mm")
    page.table(oat.to_df(), "Each variation's height, failure and failure mode (Table 6.2).", "one_at_a_time.csv")
    page.table(oat.peaks(), "Per parameter: the value of the highest jump beside the base value.",
               "one_at_a_time_peaks.csv")
    page.figure(figures.one_at_a_time(oat, robot=default_robot().name, preset="base optimized"), "one at a time")
