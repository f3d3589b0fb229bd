"""The `simple` and `pi-sweep` commands, run as a user would (typer CliRunner on pawjump.cli.app)."""

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from pawjump.cli import app

runner = CliRunner()
JSON_KEYS = {"takeoff_time_s", "takeoff_velocity_m_s", "takeoff_angle_rad", "takeoff_event", "min_normal_force_n"}


def test_simple_json_defaults():
    result = runner.invoke(app, ["simple", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert JSON_KEYS <= set(data)
    assert data["takeoff_event"] == "leg_extended"
    assert data["takeoff_velocity_m_s"] == pytest.approx(1.509474, rel=1e-4)
    assert data["takeoff_angle_rad"] == pytest.approx(-0.777848, abs=1e-4)
    assert data["pi_groups"]["pi_de"] == pytest.approx(0.212 / 0.322)


def test_simple_set_overrides():
    result = runner.invoke(app, ["simple", "--json", "--set", "d0=0.189", "--set", "I=0.0372"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["initial"]["d0"] == 0.189 and data["params"]["I"] == 0.0372


def test_simple_table_output():
    result = runner.invoke(app, ["simple"])
    assert result.exit_code == 0
    assert "takeoff velocity [m/s]" in result.stdout and "leg_extended" in result.stdout


@pytest.mark.parametrize("args,message", [
    (["--set", "m=0"], "m: must be > 0"),
    (["--set", "d0=0.3"], "d0: must be in (0, d_e"),
    (["--set", "k=nan"], "k: must be finite"),
    (["--set", "mass=3"], "unknown input 'mass'"),
    (["--set", "k"], "expected NAME=VALUE"),
    (["--rtol", "0"], "rtol: must be a finite number > 0"),
])
def test_simple_bad_input(args, message):
    result = runner.invoke(app, ["simple", *args])
    assert result.exit_code == 2
    assert message in " ".join(result.output.split())


def test_simple_without_takeoff_says_so():
    result = runner.invoke(app, ["simple", "--json", "--set", "thetadot0=0", "--set", "gammadot0=-2"])
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["takeoff_event"] == "front_strike" and data["took_off"] is False
    assert data["takeoff_velocity_m_s"] is None
    result = runner.invoke(app, ["simple", "--t-max", "0.05"])
    assert result.exit_code == 1 and "no takeoff: the stance ended by time_limit" in result.output


def test_pi_sweep_writes_runs_trends_and_figures(tmp_path):
    out = tmp_path / "sweep"
    result = runner.invoke(app, ["pi-sweep", "--vary", "d0,k", "--grid", "oat", "--out", str(out), "--workers", "1"])
    assert result.exit_code == 0, result.output
    runs = pd.read_csv(out / "runs.csv")
    assert len(runs) == 9
    assert {"pi_v", "pi_k", "takeoff_event", "upward"} <= set(runs.columns)
    assert (out / "trends.md").read_text().startswith("| group |")
    assert (out / "fig_4_4_initial_leg.png").exists() and (out / "fig_4_5_spring.png").exists()
    assert f"wrote {out / 'fig_4_4_initial_leg.png'}: Figure 4.4:" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 9 and sum(summary["events"].values()) == 9


def test_pi_sweep_bad_input(tmp_path):
    result = runner.invoke(app, ["pi-sweep", "--vary", "d_e,mass", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "unknown variable 'mass'" in result.output
    result = runner.invoke(app, ["pi-sweep", "--grid", "random", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "grid: must be one of full, oat" in result.output
