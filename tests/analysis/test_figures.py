"""Every analysis figure (and the simple model's, the convergence and belt figures) as a reader sees it:
one caption line, each curve in a legend, a unit on every axis; the CLI names each file it writes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from pawjump.analysis import figures
from pawjump.analysis.response_surface import fit_response_surface
from pawjump.analysis.sensitivity import BatterySweepResult, OneAtATimeResult, SweepPoint
from pawjump.analysis.study import surrogate_sensitivity
from pawjump.cli import app
from pawjump.optimize.driver import GenerationSummary
from pawjump.optimize.report import convergence_figure
from pawjump.parameters import preset

from .conftest import NAMES, synthetic_quadratic


@pytest.fixture(scope="module")
def synthetic():
    X, y, _ = synthetic_quadratic(80, noise=0.01, seed=5)
    return X, y


def _point(name, value, height, failed=False):
    return SweepPoint(parameter=name, value=value, is_base=False, jump_height_m=height, failed=failed,
                      failure_reason=None, failure_mode=None, failure_detail=None, events=None)


def test_study_figures(synthetic, check_figure_rules):
    X, y = synthetic
    rsm = fit_response_surface(X, y, NAMES, folds=3)
    res = surrogate_sensitivity(X, y, NAMES, models=("quadratic",), folds=3, sobol_n=64)
    trials = {"number": np.arange(len(y)), "jump_height_m": y, "generation": np.arange(len(y)) // 10}
    for fig in (figures.actual_vs_predicted(rsm), figures.convergence(pd.DataFrame(trials)),
                figures.convergence(pd.DataFrame(trials).drop(columns="generation")),
                figures.parameter_scatter(X, y, NAMES), figures.sensitivity_bars(res.table),
                figures.surrogate_slices(res.comparison.predict, X[0], res.sobol.bounds, NAMES)):
        assert check_figure_rules(fig) > 0


def test_parameter_axes_carry_the_registry_units_in_mathtext(synthetic):
    X, y = synthetic
    labels = [ax.get_xlabel() for ax in figures.parameter_scatter(X, y, NAMES).axes if ax.get_visible()]
    assert r"$\omega_{2}$ (rad/s)" in labels and r"$t_{r1}$ (s)" in labels and r"$\delta_{r1}$ (rad)" in labels


def test_one_at_a_time_and_battery(check_figure_rules):
    base = preset("optimized")
    oat = OneAtATimeResult(base=base, base_height_m=0.15, base_failed=False, points=(
        _point("t_w", 0.68, 0.12), _point("t_w", base.t_w, 0.15), _point("t_w", 0.73, 0.0, failed=True),
        _point("omega2", 80.0, 0.13), _point("omega2", base.omega2, 0.15)))
    fig = figures.one_at_a_time(oat)
    check_figure_rules(fig)
    assert {ax.get_xlabel() for ax in fig.axes if ax.get_visible()} == {r"$t_{w}$ (s)", r"$\omega_{2}$ (rad/s)"}
    sweep = BatterySweepResult(params=base, voltages_v=(36.0, 37.0, 38.0), heights_m=(0.1, 0.12, 0.0),
                               failed=(False, False, True), failure_reasons=(None, None, "no flight"))
    check_figure_rules(figures.battery(sweep))


def test_convergence_figure_of_a_run(check_figure_rules):
    history = [GenerationSummary(generation=g, evaluations=10 * (g + 1), batch_size=10, replayed=0,
                                 best_height_m=0.1 + 0.01 * g, mean_height_m=0.05 + 0.01 * g, failed=0,
                                 wall_time_s=g) for g in range(4)]
    check_figure_rules(convergence_figure(history))


def test_analyze_plot_prints_the_file_and_its_caption(quadratic_study, tmp_path):
    url, name, *_ = quadratic_study
    r = CliRunner().invoke(app, ["analyze", "rsm", "--storage", url, "--study", name, "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert f"wrote {tmp_path / 'rsm_actual_vs_predicted.png'}: Quadratic response surface" in r.stdout
