import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pawjump.cli import app

runner = CliRunner()
PAWJUMP = [sys.executable, "-m", "pawjump.cli"]
REQUIRED = {"jump_height_m", "takeoff_time_s", "takeoff_velocity_m_s", "takeoff_angle_rad",
            "max_rear_leg_compression_m", "max_rear_wheel_speed_rad_s", "min_battery_voltage_v", "failed",
            "failure_reason"}


def test_simulate_json_as_a_user_runs_it():
    import importlib.resources as res

    with res.as_file(res.files("pawjump.robots").joinpath("paw_light_drive.toml")) as light:   # a robot that jumps
        out = subprocess.run([*PAWJUMP, "simulate", "--preset", "manual", "--robot", str(light), "--json"],
                             capture_output=True, text=True, check=True, timeout=300)
    data = json.loads(out.stdout)
    assert REQUIRED <= set(data)
    assert data["params"]["t_w"] == 0.70 and data["failed"] is False
    assert data["jump_height_m"] > 0 and data["robot"] == "PAW-light-drive"


def test_simulate_set_and_plot(tmp_path):
    result = runner.invoke(app, ["simulate", "--preset", "optimized", "--set", "t_w=0.72", "--json",
                                 "--plot", str(tmp_path)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["params"]["t_w"] == 0.72
    names = {Path(p).name for p in data["figures"]}
    assert {"hip_angles.png", "wheel_speeds.png", "leg_length.png", "rear_force_impulse.png",
            "wheel_paths.png", "battery_currents.png"} <= names
    assert all((tmp_path / n).stat().st_size > 1000 for n in names)


@pytest.mark.parametrize("args,fragment", [
    (["--set", "omega9=3"], "unknown parameter 'omega9'"),
    (["--set", "t_f=nan"], "t_f: must be finite"),
    (["--set", "t_r2=0.5"], "t_r2"),
    (["--set", "t_w"], "expected NAME=VALUE"),
    (["--preset", "fastest"], "preset: unknown 'fastest'"),
    (["--robot", "/no/such/robot.toml"], "does not exist"),
])
def test_simulate_bad_input_is_a_clear_error(args, fragment):
    result = runner.invoke(app, ["simulate", *args])
    assert result.exit_code == 2
    assert fragment in result.output


def test_bad_robot_file_names_the_field(tmp_path):
    import importlib.resources as res

    text = res.files("pawjump.robots").joinpath("paw.toml").read_text().replace("body_mass_kg = 15.7", "body_mass_kg = -2")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    result = runner.invoke(app, ["simulate", "--robot", str(bad)])
    assert result.exit_code == 2 and "body_mass_kg" in result.output and "allowed range" in result.output


def test_standup_and_standing_jump_json():
    standup = runner.invoke(app, ["standup", "--json"])
    assert standup.exit_code == 0, standup.output
    assert json.loads(standup.stdout)["failed"] is False
    jump = runner.invoke(app, ["standing-jump", "--json"])
    assert jump.exit_code == 0, jump.output
    data = json.loads(jump.stdout)
    assert data["takeoff_velocity_m_s"] > 0 and "takeoff_angle_rad" in data


def test_animate_writes_a_gif(tmp_path):
    out = tmp_path / "jump.gif"
    result = runner.invoke(app, ["animate", "--preset", "manual", "--out", str(out), "--fps", "10",
                                 "--renderer", "matplotlib"])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize("command", [["simulate", "--preset", "manual"], ["standup"], ["standing-jump"]])
def test_every_robot_option_takes_a_bundled_name(command):
    result = runner.invoke(app, [*command, "--robot", "wlq-light", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["failed"] is False
    if command[0] == "simulate":
        assert data["robot"] == "WLQ-Light"
