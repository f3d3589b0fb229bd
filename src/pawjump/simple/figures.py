"""Figures 4.3-4.6: velocity pi group against each independent pi group (matplotlib, Agg backend).

Each figure, like the thesis's, is one test: the runs where only the figure's variables differ from the
base configuration, with lines joining the runs along which one variable changes (dashed for the first
family of the figure, dotted for the second, as the legend says). All other runs of the sweep are drawn as a
faint grey background. Filled circles: upward takeoffs; open triangles: descending. The pi groups are
dimensionless: their axes read ``(–)``; labels are matplotlib mathtext.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from pawjump.viz.captions import WrittenFile, new_figure, save_figure, set_caption, titled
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
LINE_STYLE_NAMES = {"--": "dashed", ":": "dotted"}
# the pi groups (Table 4.6) and the sweep variables as matplotlib mathtext
PI_GROUP_MATH = {
    "pi_v": r"$\pi_v = v\,t/l$",
    "pi_d0": r"$\pi_{d0} = d_0/l$",
    "pi_de": r"$\pi_{de} = d_e/l$",
    "pi_k": r"$\pi_k = k\,t^2/m$",
    "pi_I": r"$\pi_I = I/(m\,l^2)$",
    "pi_g": r"$\pi_g = g\,t^2/l$",
}
VARIABLE_MATH = {"d_e": "$d_e$", "d0": "$d_0$", "l": "$l$", "m": "$m$", "k": "$k$", "I": "$I$"}


def figure_slice(runs: pd.DataFrame, spec: FigureSpec) -> pd.DataFrame:
    """Runs whose variables outside ``spec.varies`` are at their base values."""
    keep = pd.Series(True, index=runs.index)
    for name, column in SWEEP_COLUMNS.items():
        if name not in spec.varies:
            keep &= runs[column].apply(lambda v, b=TABLE_4_7[name].base: math.isclose(v, b, rel_tol=1e-9))
    return runs[keep & runs["took_off"].astype(bool)]


def _line_label(spec: FigureSpec, along: str, style: str) -> str:
    """Legend text of a line family: its style, what changes along it, what it holds."""
    held = [VARIABLE_MATH[v] for v in spec.varies if v != along]
    return f"{LINE_STYLE_NAMES[style]}: {VARIABLE_MATH[along]} varies, {', '.join(held)} held per line"


def figure_of(runs: pd.DataFrame, spec: FigureSpec):
    """The captioned figure of ``spec``, or None when its slice has fewer than 2 takeoffs."""
    part = figure_slice(runs, spec)
    if len(part) < 2:
        return None
    fig, ax = new_figure(size=(6.4, 4.8))
    background = runs[runs["took_off"].astype(bool)]
    ax.scatter(background[spec.group], background["pi_v"], s=4, color="0.85", zorder=1, label="all runs of the sweep")
    for (along, _), style in zip(spec.lines, LINE_STYLES):
        fixed = [SWEEP_COLUMNS[v] for v in spec.varies if v != along]
        groups = part.groupby(fixed) if fixed else [(None, part)]
        drawn = False
        for _, line in groups:
            line = line.sort_values(SWEEP_COLUMNS[along])
            if len(line) >= 2:
                ax.plot(line[spec.group], line["pi_v"], style, color="0.3", lw=0.9, zorder=2,
                        label=None if drawn else _line_label(spec, along, style))
                drawn = True
    for category, marker in (("upward", "o"), ("descending", "^")):
        pts = part[category_mask(part, category)]
        face = "C0" if category == "upward" else "none"
        ax.scatter(pts[spec.group], pts["pi_v"], marker=marker, s=22, facecolors=face, edgecolors="C0",
                   zorder=3, label=f"{category} takeoff ({len(pts)} runs)")
    if spec.log_x:
        ax.set_xscale("log")
    ax.set_xlabel(f"{PI_GROUP_MATH[spec.group]} (–)")
    ax.set_ylabel(f"{PI_GROUP_MATH['pi_v']} (–)")
    ax.set_title(titled(f"Figure {spec.number}: varying {', '.join(VARIABLE_MATH[v] for v in spec.varies)}",
                        "simple 2-DOF model", "Table 4.7 sweep"))   # no robot file: the thesis's model and ranges
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    varied = " and ".join(spec.varies)
    return set_caption(fig, f"Figure {spec.number}: takeoff velocity group v t / l against {PI_GROUP_LABELS[spec.group]} for "
                            f"the runs where only {varied} leave the base (filled circles upward, open triangles "
                            "descending takeoffs; lines join runs along one variable; grey: the rest of the sweep).")


def plot_figure(runs: pd.DataFrame, spec: FigureSpec, path: Path) -> WrittenFile | None:
    """Write the figure of ``spec`` to ``path``; None (nothing written) when its slice has fewer than 2 takeoffs."""
    fig = figure_of(runs, spec)
    return None if fig is None else save_figure(fig, path, dpi=120)


def write_figures(runs: pd.DataFrame, out_dir: Path) -> list[WrittenFile]:
    """Write every figure whose slice is in ``runs``; returns the files written with their captions."""
    out_dir = Path(out_dir)
    written = [plot_figure(runs, spec, out_dir / spec.filename) for spec in FIGURES]
    return [w for w in written if w is not None]
