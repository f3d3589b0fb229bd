"""The analysis commands run as a user runs them, on a small synthetic Optuna SQLite study."""

from __future__ import annotations

import json
from types import SimpleNamespace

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
