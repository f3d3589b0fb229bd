"""What a new study records about its run, and that the robot comes back from it exactly."""

from __future__ import annotations

from pawjump import __version__

from pawjump.study import store
from pawjump.study.provenance import robot_of, robot_sha256, run_provenance
from pawjump.robot.spec import load_robot


def test_the_robot_round_trips_and_its_hash_tells_specs_apart():
    light = load_robot("paw-light-drive")
    record = run_provenance(light, timestep_s=5e-4)
    assert record["pawjump_version"] == __version__ and record["timestep_s"] == 5e-4
    assert robot_of(record) == light and record["robot_sha256"] == robot_sha256(light)
    assert robot_sha256(light.replace(body_mass_kg=light.body_mass_kg * 1.01)) != robot_sha256(light)
    assert robot_of(run_provenance(None, timestep_s=None)) is None


def test_a_new_study_stores_it_and_a_resume_keeps_it(tmp_path):
    url = f"sqlite:///{tmp_path / 'p.db'}"
    record = run_provenance(load_robot("paw"), timestep_s=5e-4)
    store.open_study(url, "s", config={"optimizer": "ga"}, resume=False, provenance=record)
    store.open_study(url, "s", config={"optimizer": "ga"}, resume=True, provenance=run_provenance(None, timestep_s=None))
    assert store.study_metadata(url, "s") == {"config": {"optimizer": "ga"}, "provenance": record}
