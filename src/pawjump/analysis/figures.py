"""Matplotlib figures of the analyses (Agg backend; heights drawn in mm as in the thesis)."""

from __future__ import annotations

import base64
import io
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np
import pandas as pd

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from pawjump.analysis.response_surface import ResponseSurfaceResult
    from pawjump.analysis.sensitivity import BatterySweepResult, OneAtATimeResult

MM = 1000.0


def _figure(nrows: int = 1, ncols: int = 1, size: tuple[float, float] = (5.0, 4.0)):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size[0] * ncols, size[1] * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes.ravel()


def save(fig: "Figure", path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def to_base64_png(fig: "Figure") -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def actual_vs_predicted(rsm: "ResponseSurfaceResult") -> "Figure":
    """Figure 6.1: actual against predicted height, in-sample and out-of-fold, with the ideal line."""
    fig, (ax,) = _figure()
    ax.scatter(rsm.fitted * MM, rsm.y * MM, s=8, alpha=0.6, label=f"fit (R² = {rsm.r2:.2f})")
    ax.scatter(rsm.cv_predicted * MM, rsm.y * MM, s=8, alpha=0.4, marker="x",
               label=f"{rsm.cv_method} CV (R² = {rsm.r2_cv:.2f})")
    lo, hi = np.nanmin(rsm.y) * MM, np.nanmax(rsm.y) * MM
    ax.plot([lo, hi], [lo, hi], "k-", lw=1)
    ax.set(xlabel="predicted jump height (mm)", ylabel="actual jump height (mm)",
           title="Quadratic response surface")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def convergence(trials: pd.DataFrame) -> "Figure":
    """Best and mean height per generation (failed trials count as 0); per trial when no generation."""
    fig, (ax,) = _figure(size=(6.0, 4.0))
    df = trials.copy()
    df["h"] = pd.to_numeric(df.get("jump_height_m"), errors="coerce").fillna(0.0) * MM
    gen = pd.to_numeric(df["generation"], errors="coerce") if "generation" in df.columns else None
    if gen is not None and gen.notna().any():
        g = df.assign(generation=gen).dropna(subset=["generation"]).groupby("generation")["h"]
        ax.plot(g.max().index, g.max().cummax().to_numpy(), "o-", ms=3, label="best so far")
        ax.plot(g.mean().index, g.mean().to_numpy(), "s--", ms=3, label="generation mean")
        ax.set_xlabel("generation")
    else:
        order = df.sort_values("number") if "number" in df.columns else df
        ax.plot(np.arange(len(order)), order["h"].cummax().to_numpy(), "-", label="best so far")
        ax.plot(np.arange(len(order)), order["h"].to_numpy(), ".", ms=3, alpha=0.5, label="trial")
        ax.set_xlabel("trial")
    ax.set(ylabel="jump height (mm)", title="Convergence")
    ax.legend(fontsize=8)
    return fig


_GRID_COLUMNS = 4


def _parameter_grid(n: int):
    """A figure with one small panel per parameter, four to a row; the unused panels hidden."""
    nrows = -(-n // _GRID_COLUMNS)
    fig, axes = _figure(nrows, _GRID_COLUMNS, size=(3.0, 2.5))
    for ax in list(axes)[n:]:
        ax.set_visible(False)
    return fig, list(axes)[:n]


def parameter_scatter(X: np.ndarray, y: np.ndarray, names: Sequence[str]) -> "Figure":
    """Height against each parameter over the successful trials."""
    fig, axes = _parameter_grid(len(names))
    for j, ax in enumerate(axes):
        ax.scatter(X[:, j], y * MM, s=4, alpha=0.5)
        ax.set(xlabel=names[j], ylabel="height (mm)" if j % _GRID_COLUMNS == 0 else "")
    return fig


def sensitivity_bars(table: pd.DataFrame) -> "Figure":
    """Sobol S1 and ST per parameter beside the response surface's max |t|."""
    fig, (ax1, ax2) = _figure(1, 2, size=(5.0, 3.5))
    x = np.arange(len(table))
    ax1.bar(x - 0.2, table["S1"], 0.4, yerr=table["S1_conf"], label="S1")
    ax1.bar(x + 0.2, table["ST"], 0.4, yerr=table["ST_conf"], label="ST")
    ax1.set_xticks(x, table["parameter"], rotation=45)
    ax1.set(ylabel="Sobol index", title="Sobol indices (best surrogate)")
    ax1.legend(fontsize=8)
    ax2.bar(x, table["max_abs_t"].fillna(0.0))
    ax2.axhline(2.0, color="k", lw=0.8, ls="--")
    ax2.set_xticks(x, table["parameter"], rotation=45)
    ax2.set(ylabel="max |t| over its terms", title="Response-surface t ratios")
    return fig


def surrogate_slices(predict, center: np.ndarray, bounds: np.ndarray, names: Sequence[str],
                     points: int = 41) -> "Figure":
    """Predicted height along each parameter through ``center`` (others held there)."""
    fig, axes = _parameter_grid(len(names))
    for j, ax in enumerate(axes):
        grid = np.linspace(bounds[j, 0], bounds[j, 1], points)
        Xs = np.tile(center, (points, 1))
        Xs[:, j] = grid
        ax.plot(grid, predict(Xs) * MM)
        ax.axvline(center[j], color="k", lw=0.8, ls=":")
        ax.set(xlabel=names[j], ylabel="predicted (mm)" if j % _GRID_COLUMNS == 0 else "")
    return fig


def one_at_a_time(result: "OneAtATimeResult") -> "Figure":
    """Height against value for each varied parameter (Table 6.2 as plots); failures marked x."""
    names = list(dict.fromkeys(p.parameter for p in result.points))
    ncols = min(3, len(names))
    nrows = -(-len(names) // ncols)
    fig, axes = _figure(nrows, ncols, size=(3.5, 2.8))
    for ax, name in zip(axes, names):
        pts = result.sweep(name)
        v = np.array([p.value for p in pts])
        h = np.array([p.jump_height_m for p in pts]) * MM
        bad = np.array([p.failed for p in pts])
        ax.plot(v, h, "-o", ms=4)
        ax.plot(v[bad], h[bad], "rx", ms=8, label="failed")
        ax.axvline(getattr(result.base, name), color="k", lw=0.8, ls=":")
        ax.set(xlabel=name, ylabel="jump height (mm)")
    for ax in axes[len(names):]:
        ax.set_visible(False)
    return fig


def battery(result: "BatterySweepResult") -> "Figure":
    fig, (ax,) = _figure()
    ax.plot(result.voltages_v, np.array(result.heights_m) * MM, "-o")
    ax.set(xlabel="battery voltage (V)", ylabel="jump height (mm)", title="Optimized jump vs battery voltage")
    return fig
