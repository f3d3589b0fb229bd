"""Trends of the velocity pi group against each independent pi group (thesis section 4.5).

For each independent group and separately for upward and descending takeoffs: the pooled least-squares
slope and correlation over all runs, and the along-line slopes the thesis reads from its dashed lines:
the slope d(pi_v)/d(group) along lines where only one Table 4.7 variable changes (the other five fixed),
summarized by the median over lines and the share of lines with a positive slope.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from pawjump.simple.pi_groups import INDEPENDENT_GROUPS, PI_GROUP_LABELS

# Table 4.7 variables whose change moves each group ("d0" is swept as the compression d_e - d0).
GROUP_VARIABLES = {
    "pi_de": ("d_e", "l"),
    "pi_d0": ("d0", "l", "d_e"),
    "pi_k": ("k", "m", "l"),
    "pi_I": ("I", "m", "l"),
}
SWEEP_COLUMNS = {"d_e": "d_e", "d0": "compression_m", "l": "l", "m": "m", "I": "I", "k": "k"}
CATEGORIES = ("upward", "descending")


def category_mask(runs: pd.DataFrame, category: str) -> pd.Series:
    """Runs that took off with an upward (angle > 0) or descending (angle <= 0) CG velocity."""
    took_off = runs["took_off"].astype(bool)
    upward = runs["upward"].astype(bool)
    return took_off & (upward if category == "upward" else ~upward)


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    if len(x) < 2 or np.ptp(x) == 0.0:
        return math.nan
    return float(np.polyfit(x, y, 1)[0])


def along_line_slopes(runs: pd.DataFrame, group: str, variable: str) -> np.ndarray:
    """Slopes d(pi_v)/d(group) along every line where only ``variable`` changes (>= 2 runs per line)."""
    fixed = [col for name, col in SWEEP_COLUMNS.items() if name != variable]
    slopes = [_slope(line[group].to_numpy(), line["pi_v"].to_numpy()) for _, line in runs.groupby(fixed) if len(line) >= 2]
    slopes = np.array(slopes, dtype=float)
    return slopes[np.isfinite(slopes)]


def trends_table(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per (independent group, takeoff category) with pooled and along-line slopes."""
    rows = []
    for group in INDEPENDENT_GROUPS:
        for category in CATEGORIES:
            subset = runs[category_mask(runs, category)]
            x, y = subset[group].to_numpy(dtype=float), subset["pi_v"].to_numpy(dtype=float)
            slope = _slope(x, y)
            r = float(np.corrcoef(x, y)[0, 1]) if len(x) > 2 and np.ptp(x) > 0 and np.ptp(y) > 0 else math.nan
            row = {"group": group, "label": PI_GROUP_LABELS[group], "takeoff": category, "runs": len(subset),
                   "pooled_slope": slope, "pooled_r": r,
                   "sign": "+" if slope > 0 else "-" if slope < 0 else "n/a"}
            for variable in GROUP_VARIABLES[group]:
                slopes = along_line_slopes(subset, group, variable)
                row[f"along_{variable}_median_slope"] = float(np.median(slopes)) if len(slopes) else math.nan
                row[f"along_{variable}_positive_share"] = float(np.mean(slopes > 0)) if len(slopes) else math.nan
                row[f"along_{variable}_lines"] = len(slopes)
            rows.append(row)
    return pd.DataFrame(rows)


def _fmt(value: float, digits: int = 3) -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}g}"


def trends_markdown(table: pd.DataFrame) -> str:
    """The trends table as Markdown (one line per group and takeoff category)."""
    lines = [
        "| group | takeoff | runs | pooled slope | r | sign | along-line slopes: median (lines, share > 0) |",
        "|---|---|---:|---:|---:|:-:|---|",
    ]
    for _, row in table.iterrows():
        along = []
        for variable in GROUP_VARIABLES[row["group"]]:
            n = int(row[f"along_{variable}_lines"])
            if n:
                share = row[f"along_{variable}_positive_share"]
                along.append(f"{variable} varied: {_fmt(row[f'along_{variable}_median_slope'])} ({n}, {share:.0%})")
        lines.append(
            f"| {row['label']} | {row['takeoff']} | {row['runs']} | {_fmt(row['pooled_slope'])} | "
            f"{_fmt(row['pooled_r'], 2)} | {row['sign']} | {'; '.join(along) or 'n/a'} |"
        )
    return "\n".join(lines) + "\n"
