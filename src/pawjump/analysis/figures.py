"""Matplotlib figures of the analyses (heights drawn in mm as in the thesis), each with its caption.

Every function returns a ``matplotlib.figure.Figure`` (no pyplot state) whose caption
(``pawjump.viz.captions.caption_of``) is one line; write one with ``pawjump.viz.captions.save_figure``.
Axis labels end with their unit in parentheses, ``(–)`` for dimensionless quantities.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Sequence

import numpy as np
import pandas as pd

from pawjump.viz.captions import set_caption, titled
from pawjump.robot.design import DESIGN_VARIABLES
from pawjump.parameters import PARAMETERS_BY_NAME

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from pawjump.analysis.response_surface import ResponseSurfaceResult
    from pawjump.analysis.sensitivity import BatterySweepResult, OneAtATimeResult

MM = 1000.0
DIMENSIONLESS = "–"
_GREEK = {"omega": r"\omega", "delta": r"\delta"}
_DESIGN_UNITS = {v.name: v.unit for v in DESIGN_VARIABLES}


def _figure(nrows: int = 1, ncols: int = 1, size: tuple[float, float] = (5.0, 4.0)):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] * ncols, size[1] * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes.ravel()


def math_symbol(name: str) -> str:
    """A parameter name as matplotlib mathtext: ``omega2`` -> ``$\\omega_{2}$``, ``t_r1`` -> ``$t_{r1}$``."""
    stem, _, sub = name.partition("_")
    if not sub:
        match = re.fullmatch(r"([a-zA-Z]+)(\d+)", name)
        stem, sub = match.groups() if match else (name, "")
    if not re.fullmatch(r"[a-zA-Z]+", stem) or not re.fullmatch(r"[a-zA-Z0-9]*", sub):
        return name
    stem = _GREEK.get(stem, stem)
    return f"${stem}_{{{sub}}}$" if sub else f"${stem}$"


def parameter_label(name: str) -> str:
    """``"$\\omega_{2}$ (rad/s)"``: the parameter's symbol and unit (jump parameters and design variables)."""
    if name in PARAMETERS_BY_NAME:
        return f"{math_symbol(name)} ({PARAMETERS_BY_NAME[name].unit})"
    if name in _DESIGN_UNITS:
        return f"{math_symbol(name)} ({_DESIGN_UNITS[name]})"
    return f"{name} (unit unknown)"


def _named(fig, title: str, robot: str | None, preset: str | None) -> None:
    """A multi-panel figure's title, naming the robot and preset (or study) it shows."""
    fig.suptitle(titled(title, robot, preset), fontsize=10)


def actual_vs_predicted(rsm: "ResponseSurfaceResult", *, robot: str | None = None,
                        preset: str | None = None) -> "Figure":
    """Figure 6.1: actual against predicted height, in-sample and out-of-fold, with the ideal line; titled
    with ``robot`` and ``preset`` (for a study: its name)."""
    fig, (ax,) = _figure()
    ax.scatter(rsm.fitted * MM, rsm.y * MM, s=8, alpha=0.6, label=f"fit (R² = {rsm.r2:.2f})")
    ax.scatter(rsm.cv_predicted * MM, rsm.y * MM, s=8, alpha=0.4, marker="x",
               label=f"{rsm.cv_method} CV (R² = {rsm.r2_cv:.2f})")
    lo, hi = np.nanmin(rsm.y) * MM, np.nanmax(rsm.y) * MM
    ax.plot([lo, hi], [lo, hi], "k-", lw=1, label="predicted = actual")
    ax.set(xlabel="predicted jump height (mm)", ylabel="actual jump height (mm)",
           title=titled("Quadratic response surface", robot, preset))
    ax.legend(loc="upper left", fontsize=8)
    return set_caption(fig, f"Quadratic response surface (Figure 6.1): each successful trial's height against the "
                            f"surface's prediction, fitted on all {rsm.n} trials (dots) and out of fold (crosses).")


def convergence(trials: pd.DataFrame, *, robot: str | None = None, preset: str | None = None) -> "Figure":
    """Best and mean height per generation (failed trials count as 0); per trial when no generation.
    Integer ticks on the generation or trial axis; titled with ``robot`` and ``preset`` (or the study)."""
    from matplotlib.ticker import MaxNLocator

    fig, (ax,) = _figure(size=(6.0, 4.0))
    df = trials.copy()
    df["h"] = pd.to_numeric(df.get("jump_height_m"), errors="coerce").fillna(0.0) * MM
    gen = pd.to_numeric(df["generation"], errors="coerce") if "generation" in df.columns else None
    if gen is not None and gen.notna().any():
        g = df.assign(generation=gen).dropna(subset=["generation"]).groupby("generation")["h"]
        ax.plot(g.max().index, g.max().cummax().to_numpy(), "o-", ms=3, label="best so far")
        ax.plot(g.mean().index, g.mean().to_numpy(), "s--", ms=3, label="generation mean")
        ax.set_xlabel(f"generation ({DIMENSIONLESS})")
        per = "generation"
    else:
        order = df.sort_values("number") if "number" in df.columns else df
        ax.plot(np.arange(len(order)), order["h"].cummax().to_numpy(), "-", label="best so far")
        ax.plot(np.arange(len(order)), order["h"].to_numpy(), ".", ms=3, alpha=0.5, label="trial")
        ax.set_xlabel(f"trial number ({DIMENSIONLESS})")
        per = "trial"
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))   # generations and trials are whole numbers
    ax.set(ylabel="jump height (mm)", title=titled("Convergence", robot, preset))
    ax.legend(fontsize=8)
    return set_caption(fig, f"Convergence: the best jump height so far and the height per {per} (failed trials "
                            "count as 0 mm).")


_GRID_COLUMNS = 4


def _parameter_grid(n: int):
    """A figure with one small panel per parameter, four to a row; the unused panels hidden."""
    nrows = -(-n // _GRID_COLUMNS)
    fig, axes = _figure(nrows, _GRID_COLUMNS, size=(3.0, 2.5))
    for ax in list(axes)[n:]:
        ax.set_visible(False)
    return fig, list(axes)[:n]


def parameter_scatter(X: np.ndarray, y: np.ndarray, names: Sequence[str], *, robot: str | None = None,
                      preset: str | None = None) -> "Figure":
    """Height against each parameter over the successful trials."""
    fig, axes = _parameter_grid(len(names))
    _named(fig, "Jump height against each parameter", robot, preset)
    for j, ax in enumerate(axes):
        ax.scatter(X[:, j], y * MM, s=4, alpha=0.5, label="successful trial")
        ax.set(xlabel=parameter_label(names[j]), ylabel="height (mm)")
        ax.legend(fontsize=6, loc="lower right")
    return set_caption(fig, f"Jump height against each parameter over the {len(y)} successful trials (one dot per "
                            "trial; the other parameters vary too).")


def sensitivity_bars(table: pd.DataFrame, *, robot: str | None = None, preset: str | None = None) -> "Figure":
    """Sobol S1 and ST per parameter beside the response surface's max |t|."""
    fig, (ax1, ax2) = _figure(1, 2, size=(5.0, 3.5))
    _named(fig, "Global sensitivity", robot, preset)
    x = np.arange(len(table))
    ax1.bar(x - 0.2, table["S1"], 0.4, yerr=table["S1_conf"], label="first order S1")
    ax1.bar(x + 0.2, table["ST"], 0.4, yerr=table["ST_conf"], label="total ST")
    ax1.set_xticks(x, [math_symbol(p) for p in table["parameter"]], rotation=45)
    ax1.set(xlabel="jump parameter", ylabel=f"Sobol index ({DIMENSIONLESS})", title="Sobol indices (best surrogate)")
    ax1.legend(fontsize=8)
    ax2.bar(x, table["max_abs_t"].fillna(0.0), label="max |t| over the parameter's terms")
    ax2.axhline(2.0, color="k", lw=0.8, ls="--", label="|t| = 2")
    ax2.set_xticks(x, [math_symbol(p) for p in table["parameter"]], rotation=45)
    ax2.set(xlabel="jump parameter", ylabel=f"max |t| over its terms ({DIMENSIONLESS})",
            title="Response-surface t ratios")
    ax2.legend(fontsize=8)
    return set_caption(fig, "Global sensitivity: Sobol indices of the best surrogate with 95 % intervals (left) beside "
                            "the largest |t| ratio of each parameter's response-surface terms (right).")


def surrogate_slices(predict, center: np.ndarray, bounds: np.ndarray, names: Sequence[str],
                     points: int = 41, model: str = "best surrogate", robot: str | None = None,
                     preset: str | None = None) -> "Figure":
    """Predicted height along each parameter through ``center`` (others held there)."""
    fig, axes = _parameter_grid(len(names))
    _named(fig, f"The {model} through the best trial", robot, preset)
    for j, ax in enumerate(axes):
        grid = np.linspace(bounds[j, 0], bounds[j, 1], points)
        Xs = np.tile(center, (points, 1))
        Xs[:, j] = grid
        ax.plot(grid, predict(Xs) * MM, label=model)
        ax.axvline(center[j], color="k", lw=0.8, ls=":", label="best trial")
        ax.set(xlabel=parameter_label(names[j]), ylabel="predicted (mm)")
        ax.legend(fontsize=6)
    return set_caption(fig, f"The {model}'s predicted height along each parameter through the best trial (dotted), "
                            "the other parameters held at the best trial's values.")


def one_at_a_time(result: "OneAtATimeResult", *, robot: str | None = None, preset: str | None = None) -> "Figure":
    """Height against value for each varied parameter (Table 6.2 as plots); failures marked x; titled with
    ``robot`` and ``preset`` (the base)."""
    names = list(dict.fromkeys(p.parameter for p in result.points))
    ncols = min(3, len(names))
    nrows = -(-len(names) // ncols)
    fig, axes = _figure(nrows, ncols, size=(3.5, 2.8))
    _named(fig, "One-at-a-time sensitivity", robot, preset)
    any_failed = False
    for ax, name in zip(axes, names):
        pts = result.sweep(name)
        v = np.array([p.value for p in pts])
        h = np.array([p.jump_height_m for p in pts]) * MM
        bad = np.array([p.failed for p in pts])
        ax.plot(v, h, "-o", ms=4, label="jump height")
        if bad.any():
            any_failed = True
            ax.plot(v[bad], h[bad], "rx", ms=8, label="failed")
        ax.axvline(getattr(result.base, name), color="k", lw=0.8, ls=":", label="base value")
        ax.set(xlabel=parameter_label(name), ylabel="jump height (mm)")
        ax.legend(fontsize=6)
    for ax in axes[len(names):]:
        ax.set_visible(False)
    return set_caption(fig, f"One-at-a-time sensitivity (Table 6.2): jump height as each parameter varies, the others "
                            f"at the base ({result.base_height_m * MM:.0f} mm, dotted)"
                            + ("; x: failed jumps." if any_failed else "; no jump failed."))


def battery(result: "BatterySweepResult", *, robot: str | None = None, preset: str | None = None) -> "Figure":
    """Height of one parameter set at each battery voltage; failed jumps marked x."""
    fig, (ax,) = _figure()
    ax.plot(result.voltages_v, np.array(result.heights_m) * MM, "-o", label="jump height")
    bad = np.array(result.failed, dtype=bool)
    if bad.any():
        ax.plot(np.array(result.voltages_v)[bad], np.array(result.heights_m)[bad] * MM, "rx", ms=8, label="failed")
    ax.set(xlabel="battery voltage (V)", ylabel="jump height (mm)",
           title=titled("Jump height vs battery voltage", robot, preset))
    ax.legend(fontsize=8)
    return set_caption(fig, "Jump height of the same parameters at each battery voltage (the 36-39 V the physical "
                            "trials drifted through)" + ("; x: failed jumps." if bad.any() else "."))
