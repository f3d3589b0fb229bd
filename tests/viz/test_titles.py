"""Figures name what they show (issue 22 item 7): every title names its robot and preset (or study), a
caption speaks of a takeoff line only where one is drawn, generations are whole numbers on the axis, and
the animation draws its distance labels whole."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pawjump.analysis import figures as analysis_figures
from pawjump.analysis.sensitivity import BatterySweepResult, OneAtATimeResult, SweepPoint
from pawjump.optimize.driver import GenerationSummary
from pawjump.optimize.report import convergence_figure
from pawjump.parameters import preset
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import simulate
from pawjump.viz.animate import jump_title, label_anchor
from pawjump.viz.captions import OWN_PARAMETERS, caption_of, preset_label, titled
from pawjump.viz.plots import jump_figure_set, standup_figure

PAW = load_robot(None)


def _titles(fig) -> list[str]:
    return [t for t in [fig.get_suptitle(), *(ax.get_title() for ax in fig.axes)] if t]


@pytest.fixture(scope="module")
def jumped():
    return simulate(preset("physical-wide"), robot=PAW, keep_trace=True)   # takes off on PAW (66 mm)


@pytest.fixture(scope="module")
def stayed():
    return simulate(preset("manual"), robot=PAW, keep_trace=True)          # does not take off on PAW


def test_preset_label_names_the_equal_preset_or_says_own_parameters():
    assert preset_label(preset("physical-wide")) == "physical-wide"
    assert preset_label(preset("manual").replace(omega2=90.0)) == OWN_PARAMETERS
    assert titled("Hip angles", "PAW", "manual") == "Hip angles (PAW, manual)"
    assert titled("Hip angles", None, None) == "Hip angles"


def test_every_jump_figure_names_robot_and_preset(jumped):
    for name, fig in jump_figure_set(jumped, PAW).items():
        assert any("(PAW, physical-wide)" in t for t in _titles(fig)), (name, _titles(fig))
    named = jump_figure_set(jumped, PAW, preset="paw-step70")
    assert all(any("paw-step70" in t for t in _titles(fig)) for fig in named.values())


def test_captions_speak_of_the_takeoff_line_only_where_it_is_drawn(jumped, stayed):
    for result, took_off in ((jumped, True), (stayed, False)):
        assert (result.metrics["takeoff_time_s"] is not None) == took_off
        for name, fig in jump_figure_set(result, PAW).items():
            lines = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() == "takeoff"]
            caption = caption_of(fig)
            if name == "wheel_paths.png":   # no takeoff line; its dotted line is the height cleared
                cleared = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("cleared")]
                assert bool(cleared) == took_off and ("dotted: the height cleared" in caption) == took_off
                continue
            assert bool(lines) == took_off, name
            assert ("takeoff." in caption and "No takeoff" not in caption) == took_off, (name, caption)


def test_standup_figure_names_robot_and_manoeuvre():
    class _Trace(dict):
        time_s = np.linspace(0.0, 1.0, 5)

    trace = _Trace(hip_angle_rad=np.zeros((5, 4)), hip_desired_rad=np.zeros((5, 4)))
    fig = standup_figure(type("R", (), {"trace": trace})(), "hip_angle_rad", robot_name="PAW")
    assert _titles(fig) == ["Stand-up: hip angles (Figures 2.12/2.13) (PAW, stand-up)"]


def _history(n: int) -> list[GenerationSummary]:
    return [GenerationSummary(generation=g, evaluations=10 * (g + 1), batch_size=10, replayed=0,
                              best_height_m=0.01 * g, mean_height_m=0.005 * g, failed=0, wall_time_s=float(g))
            for g in range(n)]


@pytest.mark.parametrize("generations", [2, 3, 7])
def test_convergence_has_integer_generation_ticks_and_names_its_run(generations):
    fig = convergence_figure(_history(generations), robot="PAW", preset="ga from manual")
    ax = fig.axes[0]
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    assert ticks and all(float(t).is_integer() for t in ticks), ticks
    assert ax.get_title() == "Convergence (PAW, ga from manual)"


def test_study_convergence_has_integer_ticks_and_names_the_study():
    trials = pd.DataFrame({"generation": [0, 0, 1, 1], "jump_height_m": [0.01, 0.02, 0.03, 0.0], "number": range(4)})
    fig = analysis_figures.convergence(trials, robot="PAW", preset="study s")
    ax = fig.axes[0]
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    assert ticks and all(float(t).is_integer() for t in ticks), ticks
    assert ax.get_title() == "Convergence (PAW, study s)"


def _sweep(failed: bool) -> OneAtATimeResult:
    base = preset("physical-wide")
    points = tuple(SweepPoint("omega2", v, v == base.omega2, 0.0 if failed and v > 99 else 0.06, failed and v > 99,
                              None, None, None, None) for v in (base.omega2, 100.0))
    return OneAtATimeResult(base=base, base_height_m=0.066, base_failed=False, points=points)


@pytest.mark.parametrize("failed", [True, False])
def test_one_at_a_time_names_robot_and_base_and_marks_failures_only_when_drawn(failed):
    fig = analysis_figures.one_at_a_time(_sweep(failed), robot="PAW", preset="base physical-wide")
    assert fig.get_suptitle() == "One-at-a-time sensitivity (PAW, base physical-wide)"
    drawn = any(ln.get_label() == "failed" for ax in fig.axes for ln in ax.get_lines())
    assert drawn == failed and ("x: failed jumps" in caption_of(fig)) == failed


@pytest.mark.parametrize("failed", [True, False])
def test_battery_names_robot_and_preset_and_marks_failures_only_when_drawn(failed):
    res = BatterySweepResult(params=preset("optimized"), voltages_v=(36.0, 38.0), heights_m=(0.0, 0.05),
                             failed=(failed, False), failure_reasons=(None, None))
    fig = analysis_figures.battery(res, robot="PAW-light-drive", preset="optimized")
    assert fig.axes[0].get_title() == "Jump height vs battery voltage (PAW-light-drive, optimized)"
    assert ("x: failed jumps" in caption_of(fig)) == failed


def test_response_surface_figures_name_the_study():
    from pawjump.analysis.response_surface import fit_response_surface

    rng = np.random.default_rng(0)
    X = rng.uniform(size=(20, 2))
    y = 0.05 + 0.01 * X[:, 0] - 0.02 * X[:, 1] ** 2 + 0.001 * rng.normal(size=20)
    rsm = fit_response_surface(X, y, ["omega2", "t_w"])
    fig = analysis_figures.actual_vs_predicted(rsm, robot="PAW", preset="study s")
    assert fig.axes[0].get_title() == "Quadratic response surface (PAW, study s)"
    scatter = analysis_figures.parameter_scatter(X, y, ["omega2", "t_w"], robot="PAW", preset="study s")
    assert scatter.get_suptitle() == "Jump height against each parameter (PAW, study s)"


def test_animation_title_names_robot_preset_and_height():
    assert jump_title("PAW", "physical-wide", 0.0664) == "PAW, physical-wide: running jump, 66 mm cleared"
    assert jump_title("PAW", "manual", 0.0) == "PAW, manual: running jump, no height cleared"


@pytest.mark.parametrize("u_px", [0.0, 5.0, 20.0, 384.0, 750.0, 766.0])
def test_distance_labels_are_drawn_whole(u_px):
    """A "-0.5 m" label 30 px wide stays inside a 768 px frame wherever its mark falls, touching its mark."""
    width, text = 768, 30.0
    x, anchor = label_anchor(u_px, text, width)
    left = {"la": x, "ma": x - text / 2, "ra": x - text}[anchor]
    assert 0 <= left and left + text <= width
    assert left <= u_px + 2 and u_px - 2 <= left + text   # the label still touches its mark


def test_the_rendered_minus_half_metre_label_is_not_clipped(monkeypatch):
    """The overlay draws each label with the anchor label_anchor chose: none crosses the frame edge."""
    from PIL import ImageDraw, ImageFont

    from pawjump.viz import animate

    drawn = []
    real_text = ImageDraw.ImageDraw.text

    def spy(self, xy, text, *args, **kwargs):
        if text.endswith(" m"):
            font = kwargs.get("font") or ImageFont.load_default()
            box = self.textbbox(xy, text, font=font, anchor=kwargs.get("anchor"))
            drawn.append((text, box))
        return real_text(self, xy, text, *args, **kwargs)

    monkeypatch.setattr(ImageDraw.ImageDraw, "text", spy)
    image = np.zeros((432, 768, 3), dtype=np.uint8)
    animate._overlay(image, 0.0, [(1.0, 400.0, "-0.5 m"), (384.0, 400.0, "0 m"), (767.0, 400.0, "3.5 m")], "t")
    assert [t for t, _ in drawn] == ["-0.5 m", "0 m", "3.5 m"]
    for text, (left, _, right, _) in drawn:
        assert 0 <= left and right <= 768, (text, left, right)


def test_belt_figures_name_the_robot_and_the_test():
    from pawjump.analysis.belt_figures import ring_down_figure, stretch_figure
    from pawjump.analysis.belt_sim import identify_belt_in_simulation

    ident = identify_belt_in_simulation(PAW)
    for fig in (stretch_figure(ident, robot_name="PAW"), ring_down_figure(ident, robot_name="PAW")):
        assert fig.axes[0].get_title().endswith(f"(PAW, belt test: {ident.source})"), fig.axes[0].get_title()


def test_simple_model_figures_name_the_model_and_the_sweep():
    from pawjump.simple.figures import FIGURES, figure_of
    from pawjump.simple.sweep import build_grid, parse_vary, run_sweep

    runs = run_sweep(build_grid(parse_vary("d_e,d0,l"), "oat"), workers=1)
    figures = [fig for fig in (figure_of(runs, spec) for spec in FIGURES) if fig is not None]
    assert figures
    for fig in figures:
        assert fig.axes[0].get_title().endswith("(simple 2-DOF model, Table 4.7 sweep)")
