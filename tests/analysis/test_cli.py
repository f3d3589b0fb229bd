"""The analysis commands run as a user runs them, on a small synthetic Optuna SQLite study."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.cli import app

from .conftest import make_study, synthetic_quadratic
from .test_sensitivity import fake_evaluate

runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_analyze_rsm_json(quadratic_study, tmp_path):
    url, name, X, y = quadratic_study
    r = run("analyze", "rsm", "--storage", url, "--study", name, "--json", "--plot", tmp_path)
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert set(js) >= {"r2", "r2_adj", "r2_cv", "n", "terms"}
    assert js["n"] == 80 and js["r2"] > 0.95 and js["r2_cv"] > 0.8
    assert len(js["terms"]) == 45
    assert set(js["terms"][0]) == {"term", "coef", "std_err", "t", "p"}
    assert (tmp_path / "rsm_actual_vs_predicted.png").stat().st_size > 1000


def test_analyze_rsm_table_and_plain_file_path(quadratic_study):
    url, name, *_ = quadratic_study
    r = run("analyze", "rsm", "--storage", url.removeprefix("sqlite:///"), "--study", name)
    assert r.exit_code == 0, r.output
    assert "R² =" in r.stdout and "|t| > 2" in r.stdout


def test_analyze_surrogate_json(quadratic_study, tmp_path):
    url, name, *_ = quadratic_study
    r = run("analyze", "surrogate", "--storage", url, "--study", name, "--json", "--sobol-n", 64,
            "--folds", 3, "--plot", tmp_path)
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert {m["name"] for m in js["models"]} == {"quadratic", "gp", "additive_spline"}
    assert all(set(m) == {"name", "r2_cv"} for m in js["models"])
    assert set(js["sobol"]) == set(X_NAMES)
    assert all(set(v) == {"S1", "ST"} for v in js["sobol"].values())
    assert (tmp_path / "sensitivity.png").exists()


X_NAMES = ("delta_r1", "omega1", "t_f", "omega2", "t_r1", "omega3", "t_w", "t_r2")


def fake_simulate_many(param_sets, *, robot, scenario=None, keep_trace):
    """Stands in for the co-simulation behind the commands' default evaluator (traces kept)."""
    assert keep_trace
    return fake_evaluate(param_sets, robot=robot, scenario=scenario)


def test_sensitivity_json_with_the_simulation_replaced(monkeypatch, tmp_path):
    from pawjump.analysis import sensitivity

    monkeypatch.setattr(sensitivity, "simulate_many", fake_simulate_many)
    r = run("sensitivity", "--vary", "t_w=0.68,0.70", "--vary", "t_r1=0.60,0.65", "--json", "--plot", tmp_path)
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert set(js["base"]) == set(X_NAMES) and set(js["sweeps"]) == {"t_w", "t_r1"}
    point = js["sweeps"]["t_r1"][-1]
    assert {"value", "jump_height_m", "failed", "failure_mode"} <= set(point)
    assert point["failed"] and point["failure_mode"] == "late_rotation"
    assert (tmp_path / "one_at_a_time.png").exists()
    r = run("sensitivity", "--vary", "t_w=0.68,0.70")
    assert r.exit_code == 0 and "one at a time" in r.stdout


def test_battery_json_with_the_simulation_replaced(monkeypatch):
    from pawjump.analysis import sensitivity

    monkeypatch.setattr(sensitivity, "simulate_many", fake_simulate_many)
    r = run("analyze", "battery", "--voltages", "36,39", "--json")
    assert r.exit_code == 0, r.output
    pts = json.loads(r.stdout)["points"]
    assert [p["battery_voltage_v"] for p in pts] == [36.0, 39.0]
    assert pts[1]["jump_height_m"] > pts[0]["jump_height_m"]


def test_report_writes_one_html_page(quadratic_study, tmp_path, monkeypatch):
    from pawjump.analysis import sensitivity

    monkeypatch.setattr(sensitivity, "simulate_many", fake_simulate_many)
    url, name, *_ = quadratic_study
    out = tmp_path / "report"
    r = run("report", "--storage", url, "--study", name, "--out", out, "--sobol-n", 64, "--folds", 3,
            "--vary", "t_w=0.70")
    assert r.exit_code == 0, r.output
    page = (out / "index.html").read_text()
    for section in ("Summary", "Convergence", "Parameters", "Response surface", "Surrogates",
                    "One-at-a-time"):
        assert section in page
    assert page.count("data:image/png;base64,") >= 6
    assert "flipped" in page  # failure reasons of the FAIL trials
    assert (out / "rsm_terms.csv").exists() and (out / "sensitivity.csv").exists()


# --------------------------------------------------------------------------------------------- bad input

def test_unknown_study_lists_the_studies_there(quadratic_study):
    url, *_ = quadratic_study
    r = run("analyze", "rsm", "--storage", url, "--study", "nope")
    assert r.exit_code == 2
    assert "no study 'nope'" in r.stderr and "'synthetic'" in r.stderr


def test_missing_storage_file_is_not_created(tmp_path):
    db = tmp_path / "missing.db"
    r = run("analyze", "surrogate", "--storage", f"sqlite:///{db}", "--study", "x")
    assert r.exit_code == 2 and "no SQLite file" in r.stderr
    assert not db.exists()


def test_unknown_parameter(quadratic_study):
    url, name, *_ = quadratic_study
    r = run("analyze", "rsm", "--storage", url, "--study", name, "--params", "t_w,omega9")
    assert r.exit_code == 2 and "unknown 'omega9'" in r.stderr and "t_w" in r.stderr
    r = run("sensitivity", "--vary", "omega9=1,2")
    assert r.exit_code == 2 and "omega9" in r.stderr
    r = run("sensitivity", "--vary", "t_w")
    assert r.exit_code == 2 and "NAME=v1,v2" in r.stderr


def test_too_few_trials_says_how_many(tmp_path):
    X, y, _ = synthetic_quadratic(30, seed=1)
    url = make_study(tmp_path / "small.db", "small", X, y, failed=4)
    r = run("analyze", "rsm", "--storage", url, "--study", "small")
    assert r.exit_code == 2
    assert "have 30, need at least 46" in r.stderr
    r = run("report", "--storage", url, "--study", "small", "--out", tmp_path / "rep", "--sobol-n", 64)
    assert r.exit_code == 0, r.output
    assert "have 30, need at least 46" in (tmp_path / "rep" / "index.html").read_text()


def test_study_without_successful_trials(tmp_path):
    X, y, _ = synthetic_quadratic(6, seed=1)
    url = make_study(tmp_path / "bad.db", "bad", X, y[:0], failed=6)  # six FAIL trials, no COMPLETE
    r = run("analyze", "surrogate", "--storage", url, "--study", "bad")
    assert r.exit_code == 2 and "have 0, need at least 10" in r.stderr
    r = run("report", "--storage", url, "--study", "bad", "--out", tmp_path / "rep")
    assert r.exit_code == 0, r.output
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "have 0, need at least 46" in page and "flipped" in page


def test_rsm_of_noise_prints_its_table_under_a_warning(tmp_path):
    """A surface fitted to noise predicts nothing (CV R^2 < 0.3): the table comes under a warning line and
    --json carries it in ``warnings``; a good fit has none."""
    X, _, _ = synthetic_quadratic(80, seed=2)
    y = np.random.default_rng(3).normal(0.05, 0.01, len(X))
    url = make_study(tmp_path / "noise.db", "noise", X, y)
    r = run("analyze", "rsm", "--storage", url, "--study", "noise", "--json")
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert js["r2_cv"] < 0.3 and len(js["warnings"]) == 1 and "under 0.3" in js["warnings"][0]
    r = run("analyze", "rsm", "--storage", url, "--study", "noise")
    lines = r.stdout.splitlines()
    warning = next(i for i, line in enumerate(lines) if line.startswith("warning: the cross-validated R^2"))
    table = next(i for i, line in enumerate(lines) if "(Table 6.1)" in line)
    assert warning < table


def test_rsm_of_a_good_fit_has_no_warning(quadratic_study):
    url, name, *_ = quadratic_study
    r = run("analyze", "rsm", "--storage", url, "--study", name, "--json")
    assert json.loads(r.stdout)["warnings"] == []


def test_sensitivity_takes_any_preset_and_a_robot(monkeypatch):
    """--preset takes the one namespace (a behaviour preset runs through its own evaluator, in its scene
    on its robot), --base is its older name, --robot picks the robot, and an unknown name lists them all."""
    from pawjump.analysis import sensitivity

    monkeypatch.setattr(sensitivity, "simulate_many", fake_simulate_many)
    seen = {}

    def fake_preset_evaluator(preset, base=None, **_):
        seen["preset"], seen["base"] = preset.name, base

        def evaluate(param_sets, *, robot, scenario=None):
            seen["robot"] = robot.name
            return fake_evaluate(param_sets, robot=robot, scenario=scenario)
        return evaluate

    monkeypatch.setattr(sensitivity, "preset_evaluator", fake_preset_evaluator)
    r = run("sensitivity", "--preset", "paw-step70", "--vary", "t_w=0.79,0.80", "--json")
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert js["preset"] == "paw-step70" and js["robot"] == "PAW" and seen["preset"] == "paw-step70"
    assert js["base"]["t_w"] == pytest.approx(0.798666)   # the preset's own jump parameters
    r = run("sensitivity", "--preset", "step80", "--robot", "paw", "--vary", "t_w=0.72", "--json")
    assert r.exit_code == 0 and seen["robot"] == "PAW" and json.loads(r.stdout)["robot"] == "PAW"
    r = run("sensitivity", "--base", "manual", "--robot", "paw-light-drive", "--vary", "t_w=0.68,0.70", "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["preset"] == "manual" and json.loads(r.stdout)["robot"] == "PAW-light-drive"
    r = run("sensitivity", "--preset", "nope", "--vary", "t_w=0.7")
    assert r.exit_code == 2 and "physical-wide" in r.stderr and "paw-step70" in r.stderr


def test_a_search_whose_evaluations_all_scored_the_same_says_so():
    from pawjump.cli.optimize import flat_scores_warnings

    def gen(best, mean):
        return SimpleNamespace(best_height_m=best, mean_height_m=mean)

    flat = SimpleNamespace(evaluations=60, history=(gen(0.0, 0.0), gen(0.0, 0.0)))
    (warning,) = flat_scores_warnings(flat)
    assert "all 60 evaluations scored the same (0.0 mm)" in warning and "--bounds wide" in warning
    moving = SimpleNamespace(evaluations=60, history=(gen(0.0, 0.0), gen(0.01, 0.002)))
    assert flat_scores_warnings(moving) == []
