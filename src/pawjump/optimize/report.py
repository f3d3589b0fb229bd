"""What a finished run reports: the JSON summary, the comparison with Tables 5.3/5.5, the convergence figure."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Mapping, Sequence

from pawjump.viz.captions import WrittenFile, new_figure, save_figure, set_caption, titled
from pawjump.robot.design import DESIGN_VARIABLES, DESIGN_NAMES, design_of
from pawjump.optimize.driver import GenerationSummary, RunResult
from pawjump.optimize.objectives import DesignObjective
from pawjump.parameters import PARAMETERS_BY_NAME
from pawjump.study.urls import mask_url
from pawjump.files import atomic_path

THESIS_BEST_HEIGHT_M = 0.166   # section 5.4, simulated
THESIS_MANUAL_HEIGHT_M = 0.093  # section 5.1, simulated


ACTIVE_FRACTION = 0.01   # a bound is active when the best value is within 1 % of the range of it


def active_bounds(params: Mapping[str, float] | None, bounds: Mapping[str, tuple[float, float]],
                  fraction: float = ACTIVE_FRACTION) -> dict[str, str]:
    """{name: "lower" | "upper"} of every variable whose value is within ``fraction`` of its range of a
    bound (or beyond it: the unclipped GA may leave the box)."""
    if params is None:
        return {}
    out = {}
    for name, (lower, upper) in bounds.items():
        if name not in params:
            continue
        margin = fraction * (upper - lower)
        if params[name] <= lower + margin:
            out[name] = "lower"
        elif params[name] >= upper - margin:
            out[name] = "upper"
    return out


def summary_json(result: RunResult, *, optimizer: str, study: str, storage: str,
                 bounds: Mapping[str, tuple[float, float]] | None = None, objective: str = "jump_height_m") -> dict[str, Any]:
    """``best_height_m``: the best optimized value (``objective`` names it; the crossing height by
    default); ``best_jump_height_m``: the best crossing height evaluated, whatever was optimized;
    ``active_bounds``: {name: lower|upper} of the best parameters (within 1 % of the range of a bound)."""
    return {
        "objective": objective,
        "best_height_m": result.best_height_m,
        "best_params": result.best_params,
        "best_jump_height_m": result.best_jump_height_m,
        "best_jump_params": result.best_jump_params,
        "active_bounds": active_bounds(result.best_params, bounds or {}),
        "evaluations": result.evaluations,
        "new_evaluations": result.new_evaluations,
        "resumed_evaluations": result.replayed_evaluations,
        "generations": result.generations,
        "wall_time_s": result.timings.total_s,
        "stop_reasons": result.stop_reasons,
        "optimizer": optimizer,
        "study": study,
        "storage": mask_url(storage),
    }


def comparison_rows(best_params: dict[str, float] | None, bounds: dict[str, tuple[float, float]]) -> list[dict[str, Any]]:
    """One row per searched variable: name, unit, best, Table 5.5 (optimized), Table 5.3 (manual), bounds,
    active (lower/upper: the best value within 1 % of the range of that bound; "" otherwise)."""
    rows = []
    active = active_bounds(best_params, bounds)
    for name, (lower, upper) in bounds.items():
        p = PARAMETERS_BY_NAME.get(name)
        rows.append({
            "name": name,
            "unit": p.unit if p else "",
            "best": None if best_params is None else best_params.get(name),
            "table_5_5": p.optimized if p else None,
            "table_5_3": p.manual if p else None,
            "lower": lower,
            "upper": upper,
            "active": active.get(name, ""),
        })
    return rows


def flat_scores_warnings(result: RunResult, *, hint: str) -> list[str]:
    """A warning when every evaluation of the run scored the same (each generation's mean is the best so
    far, and the best never moved): the search saw a flat landscape and its "best" is only the first.
    ``hint`` says what to try instead."""
    history = result.history
    if not history or result.evaluations < 2:
        return []
    best = history[0].best_height_m
    if all(h.best_height_m == best and h.mean_height_m == best for h in history):
        return [f"all {result.evaluations} evaluations scored the same ({1e3 * best:.1f} mm): the search "
                f"had no slope to follow, so its best is just the first point tried; {hint}"]
    return []


def convergence_figure(history: Sequence[GenerationSummary], *, robot: str | None = None,
                       preset: str | None = None):
    """Best and mean height per generation beside the thesis GA's best (a captioned Figure), titled with
    the robot's name and ``preset`` (what the run started from, e.g. "start manual"); integer generation ticks."""
    from matplotlib.ticker import MaxNLocator

    fig, ax = new_figure(size=(6.4, 4.0))
    gens = [s.generation for s in history]
    ax.plot(gens, [1e3 * s.best_height_m for s in history], label="best so far")
    ax.plot(gens, [1e3 * s.mean_height_m for s in history], "--", label="mean of generation")
    ax.axhline(1e3 * THESIS_BEST_HEIGHT_M, color="grey", ls=":", lw=0.8,
               label=f"thesis GA ({1e3 * THESIS_BEST_HEIGHT_M:.0f} mm)")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))   # generations are whole numbers
    ax.set_xlabel("generation (–)")
    ax.set_ylabel("jump height (mm)")
    ax.set_title(titled("Convergence", robot, preset))
    ax.legend(loc="lower right")
    return set_caption(fig, "Convergence of the run: the best jump height so far and the mean of each generation "
                            "(failed jumps count as 0 mm), beside the thesis GA's simulated best (dotted grey).")


def write_convergence(history: Sequence[GenerationSummary], directory: Path, *, robot: str | None = None,
                      preset: str | None = None) -> list[WrittenFile]:
    """``convergence.png`` (best and mean height per generation) and ``convergence.csv`` in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    csv_path = directory / "convergence.csv"
    with atomic_path(csv_path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["generation", "evaluations", "best_height_m", "mean_height_m", "failed"])
        for s in history:
            writer.writerow([s.generation, s.evaluations, s.best_height_m, s.mean_height_m, s.failed])
    figure = save_figure(convergence_figure(history, robot=robot, preset=preset), directory / "convergence.png", dpi=120)
    return [figure, WrittenFile(csv_path, "the convergence figure's numbers, one row per generation")]


def best_design(best_params: Mapping[str, float] | None, objective: DesignObjective) -> dict[str, float] | None:
    """d, l, k, m of the best individual (searched, held or the base robot's)."""
    if best_params is None:
        return None
    full = objective.individual(best_params)
    return {n: full[n] for n in DESIGN_NAMES}


def design_rows(best_params: Mapping[str, float] | None, objective: DesignObjective,
                bounds: Mapping[str, tuple[float, float]]) -> list[dict[str, Any]]:
    """One row per design variable: name, unit, best, base robot's value, and bounds or 'held'/'base'."""
    best = best_design(best_params, objective)
    base = design_of(objective.base_robot)
    rows = []
    for v in DESIGN_VARIABLES:
        if v.name in bounds:
            how = f"{bounds[v.name][0]:.4g} .. {bounds[v.name][1]:.4g}"
        else:
            how = "held" if v.name in objective.fixed else "base"
        rows.append({"name": v.name, "unit": v.unit, "best": None if best is None else best[v.name],
                     "base": base[v.name], "bounds": how})
    return rows
