"""The jump figures as a reader sees them: captions, legends, units; all four legs of the currents."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.plant.legs import LEGS
from pawjump.parameters import preset
from pawjump.viz.plots import (JUMP_FILES, battery_currents_figure, desired_profile_figure, jump_figure_set,
                           rear_force_impulse_figure)
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import simulate

LIGHT = load_robot("paw-light-drive")   # the bundled PAW does not take off


@pytest.fixture(scope="module")
def jump():
    return simulate(preset("optimized"), robot=LIGHT, keep_trace=True)


def test_every_jump_figure_has_caption_legend_and_units(jump, check_figure_rules):
    figures = jump_figure_set(jump, LIGHT)
    assert tuple(figures) == JUMP_FILES
    for name, fig in figures.items():
        assert check_figure_rules(fig) > 0, name


def test_battery_currents_show_four_hips_and_four_wheels_each_distinguishable(jump):
    fig = battery_currents_figure(jump)
    _, hips, wheels = fig.axes
    for ax, prefix in ((hips, "hip"), (wheels, "wheel")):
        curves = [ln for ln in ax.get_lines() if ln.get_label().startswith(prefix)]
        assert len(curves) == len(LEGS) == 4
        styles = {(ln.get_color(), ln.get_linestyle(), ln.get_linewidth()) for ln in curves}
        assert len(styles) == 4     # coincident left/right curves still differ in colour, style and width
        assert len({ln.get_linestyle() for ln in curves if "right" in ln.get_label()}
                   | {ln.get_linestyle() for ln in curves if "left" in ln.get_label()}) >= 2
        assert {t.get_text() for t in ax.get_legend().get_texts()} >= {ln.get_label() for ln in curves}


def test_force_and_impulse_have_one_axis_each(jump, check_figure_rules):
    fig = rear_force_impulse_figure(jump)
    assert len(fig.axes) == 2   # two panels, no twin y-axis
    assert len({tuple(ax.get_position().bounds) for ax in fig.axes}) == 2
    assert [ax.get_ylabel() for ax in fig.axes] == ["vertical force (N)", "impulse (N s)"]
    check_figure_rules(fig)


def test_profile_figure(check_figure_rules):
    from pawjump.behaviours.profiles import running_jump_profile
    from pawjump.runs.jump import time_grid

    t = time_grid(1.2, 5e-4)
    check_figure_rules(desired_profile_figure(running_jump_profile(preset("manual"), t, 5e-4)))


def test_simulate_plot_prints_each_file_with_its_caption(tmp_path):
    r = CliRunner().invoke(app, ["simulate", "--robot", "paw-light-drive", "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("wrote ")]
    assert [Path(ln.split(": ")[0].removeprefix("wrote ")).name for ln in lines] == list(JUMP_FILES)
    assert all(len(ln.split(": ", 1)[1]) > 20 for ln in lines)   # each with its caption
    r = CliRunner().invoke(app, ["simulate", "--robot", "paw-light-drive", "--json", "--plot", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert len(json.loads(r.stdout)["figures"]) == len(JUMP_FILES)   # stdout stays one JSON object
    assert sum(ln.startswith("wrote ") for ln in r.stderr.splitlines()) == len(JUMP_FILES)
