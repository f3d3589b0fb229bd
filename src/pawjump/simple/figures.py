"""Figures 4.3-4.6: velocity pi group against each independent pi group (matplotlib, Agg backend).

Each figure, like the thesis's, is one test: the runs where only the figure's variables differ from the
base configuration, with dashed lines joining runs of constant l, d0, k or m. All other runs of the
sweep are drawn as a faint grey background. Filled markers: upward takeoffs; open: descending.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from pawjump.simple.pi_groups import PI_GROUP_LABELS
from pawjump.simple.sweep import TABLE_4_7
from pawjump.simple.trends import SWEEP_COLUMNS, category_mask


@dataclass(frozen=True)
class FigureSpec:
    """One thesis figure: group on x, the sweep variables it varies, and its line families.

    lines: (variable that changes along the line, legend label) pairs; runs on one line share the
    values of the figure's other variables.
    """

    number: str
    group: str
    varies: tuple[str, ...]
    lines: tuple[tuple[str, str], ...]
    filename: str
    log_x: bool = False


FIGURES = (
    FigureSpec("4.3", "pi_de", ("d_e", "l"), (("d_e", "constant l"),), "fig_4_3_extended_leg.png"),
    FigureSpec("4.4", "pi_d0", ("d0", "l"), (("d0", "constant l"), ("l", "constant d0")), "fig_4_4_initial_leg.png"),
    FigureSpec("4.5", "pi_k", ("k", "m"), (("k", "constant m"), ("m", "constant k")), "fig_4_5_spring.png"),
    FigureSpec("4.6", "pi_I", ("I", "m", "l"), (("l", "constant I, m"), ("m", "constant I, l")), "fig_4_6_inertia.png",
               log_x=True),  # I in multiples of 10: three separate clusters on a log axis
)
LINE_STYLES = ("--", ":")


def figure_slice(runs: pd.DataFrame, spec: FigureSpec) -> pd.DataFrame:
    """Runs whose variables outside ``spec.varies`` are at their base values."""
    keep = pd.Series(True, index=runs.index)
    for name, column in SWEEP_COLUMNS.items():
        if name not in spec.varies:
            keep &= runs[column].apply(lambda v, b=TABLE_4_7[name].base: math.isclose(v, b, rel_tol=1e-9))
    return runs[keep & runs["took_off"].astype(bool)]


def plot_figure(runs: pd.DataFrame, spec: FigureSpec, path: Path) -> bool:
    """Draw one figure to ``path``; False (nothing written) when its slice has fewer than 2 takeoffs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    part = figure_slice(runs, spec)
    if len(part) < 2:
        return False
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    background = runs[runs["took_off"].astype(bool)]
    ax.scatter(background[spec.group], background["pi_v"], s=4, color="0.85", zorder=1, label="all runs of the sweep")
    for (along, label), style in zip(spec.lines, LINE_STYLES):
        fixed = [SWEEP_COLUMNS[v] for v in spec.varies if v != along]
        groups = part.groupby(fixed) if fixed else [(None, part)]
        for i, (_, line) in enumerate(groups):
            line = line.sort_values(SWEEP_COLUMNS[along])
            if len(line) >= 2:
                ax.plot(line[spec.group], line["pi_v"], style, color="0.3", lw=0.9, zorder=2,
                        label=f"{label} ({along} varies)" if i == 0 else None)
    for category, marker in (("upward", "o"), ("descending", "^")):
        pts = part[category_mask(part, category)]
        face = "C0" if category == "upward" else "none"
        ax.scatter(pts[spec.group], pts["pi_v"], marker=marker, s=22, facecolors=face, edgecolors="C0",
                   zorder=3, label=f"{category} takeoff ({len(pts)})")
    if spec.log_x:
        ax.set_xscale("log")
    ax.set_xlabel(f"{PI_GROUP_LABELS[spec.group]}")
    ax.set_ylabel(f"{PI_GROUP_LABELS['pi_v']}")
    ax.set_title(f"Figure {spec.number}: varying {', '.join(spec.varies)}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def write_figures(runs: pd.DataFrame, out_dir: Path) -> list[Path]:
    """Write every figure whose slice is in ``runs``; returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [out_dir / spec.filename for spec in FIGURES if plot_figure(runs, spec, out_dir / spec.filename)]
