"""The second engine (issue 20 item 2): Drake runs the same robot, controller and drivetrain and agrees with
MuJoCo where it must (docs/validation.md): the stand-up's final hip height within 2 mm, the hip angles of
the manual preset over its first 0.5 s within 0.02 rad RMS. Skipped, with the reason, where the ``drake``
extra is not installed (scripts/test.sh installs it)."""

from __future__ import annotations

import numpy as np
import pytest

from pawjump.plant import drake_engine
from pawjump.plant.drake_engine import DRAKE_MISSING, EngineUnavailable, check_engine


@pytest.fixture(scope="module")
def pydrake():
    return pytest.importorskip("pydrake", reason="the drake extra is not installed: pip install pawjump[drake]")


def test_without_drake_the_engine_is_refused_in_one_line(monkeypatch):
    monkeypatch.setattr(drake_engine, "drake_available", lambda: False)
    with pytest.raises(EngineUnavailable, match=r"pip install pawjump\[drake\]") as caught:
        check_engine("drake")
    assert "\n" not in str(caught.value) and str(caught.value) == DRAKE_MISSING
    assert check_engine("mujoco") == "mujoco"
    with pytest.raises(EngineUnavailable, match="must be one of mujoco, drake"):
        check_engine("bullet")


@pytest.mark.parametrize("command", [["standup", "--engine", "drake"],
                                     ["simulate", "--preset", "manual", "--engine", "drake", "--json"]])
def test_the_command_line_refuses_drake_without_it_in_one_line(monkeypatch, command):
    from typer.testing import CliRunner

    from pawjump.cli import app

    monkeypatch.setattr(drake_engine, "drake_available", lambda: False)
    result = CliRunner().invoke(app, command)
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and "pip install pawjump[drake]" in lines[0]


def test_drake_parses_the_exported_mjcf(pydrake, tmp_path):
    """The file `pawjump export-mjcf` writes: 23 positions, 18 bodies; the engine's own MJCF is the same robot."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    from pawjump.robot.spec import load_robot
    from pawjump.viz.mjcf_export import export_mjcf

    folder = export_mjcf(tmp_path, load_robot("paw"), robot_toml_text="")
    counts = []
    for load in (lambda p: p.AddModels(str(folder.robot_xml)),
                 lambda p: p.AddModelsFromString(drake_engine.robot_mjcf(load_robot("paw"), 0.0005), "xml")):
        plant = MultibodyPlant(0.0005)
        load(Parser(plant))
        plant.Finalize()
        counts.append((plant.num_positions(), plant.num_bodies(), plant.CalcTotalMass(plant.CreateDefaultContext())))
    assert counts[0][:2] == counts[1][:2] == (23, 18)
    assert counts[0][2] == pytest.approx(counts[1][2]) == pytest.approx(load_robot("paw").total_mass_kg, rel=1e-3)


def test_drake_stand_up_ends_within_2_mm_of_mujoco(pydrake):
    from pawjump.runs.manoeuvres import stand_up

    mujoco_run = stand_up()
    drake_run = stand_up(engine="drake")
    assert not drake_run.failed, drake_run.failure_reason
    gap = abs(drake_run.final_hip_height_m - mujoco_run.final_hip_height_m)
    print(f"stand-up final hip height: mujoco {mujoco_run.final_hip_height_m * 1000:.2f} mm, "
          f"drake {drake_run.final_hip_height_m * 1000:.2f} mm, |dh| {gap * 1000:.2f} mm")
    assert gap <= 0.002
    assert drake_run.trace.data.shape[1] == mujoco_run.trace.data.shape[1]   # the same trace layout


def test_drake_manual_preset_hip_angles_agree_over_the_first_half_second(pydrake):
    """The manual preset's first 0.5 s (the acceleration phase) on both engines: hip angles within 0.02 rad
    RMS per leg. The run is capped at 0.55 s (the agreement window), so the test stays short."""
    from pawjump.parameters import PRESETS
    from pawjump.runs.jump import Scenario, simulate

    scenario = Scenario(duration_s=0.55)
    runs = {engine: simulate(PRESETS["manual"], scenario=scenario, engine=engine) for engine in ("mujoco", "drake")}
    first = runs["mujoco"].trace.time_s < 0.5
    assert np.array_equal(runs["mujoco"].trace.time_s[first], runs["drake"].trace.time_s[first])
    gap = runs["mujoco"].trace["hip_angle_rad"][first] - runs["drake"].trace["hip_angle_rad"][first]
    rms = np.sqrt(np.mean(gap ** 2, axis=0))
    print(f"manual preset, hip angle RMS over 0.5 s (fl fr rl rr): {np.round(rms, 4).tolist()} rad")
    assert np.all(rms <= 0.02)
    assert runs["drake"].metrics["engine"] == "drake" and "engine" not in runs["mujoco"].metrics
    assert "jump_height_m" in runs["drake"].metrics


def test_drake_refuses_what_it_does_not_model(pydrake):
    from pawjump.parameters import PRESETS
    from pawjump.plant.model import Obstacle
    from pawjump.runs.jump import Scenario, simulate

    with pytest.raises(EngineUnavailable, match="open ground only"):
        simulate(PRESETS["manual"], scenario=Scenario(obstacle=Obstacle(0.05, 2.0)), engine="drake")
