"""`pawjump step-search` run as a user runs it, with the simulation replaced by a known score (no MuJoCo
time loop): one JSON line per generation, the best set with the line that re-runs it, one-line errors."""

import json

import pytest
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.optimize import step_search


def _fake_score(scored: list):
    """A stand-in `step_score`: the candidate's t_w (higher is better), recorded in ``scored``."""
    def score(name, values, height_m, distance_m, robot, **options):
        scored.append((name, height_m, distance_m, robot, options))
        return float(values["t_w"]), {"step_clearance_m": height_m, "obstacle_cleared": True,
                                      "landed_on_step": False, "failure_reason": None}
    return score


def _lines(output: str) -> list[dict]:
    return [json.loads(line) for line in output.splitlines() if line.strip()]


def test_step_search_prints_each_generation_then_the_best_with_its_rerun_line(monkeypatch):
    scored = []
    monkeypatch.setattr(step_search, "step_score", _fake_score(scored))
    out = CliRunner().invoke(app, ["step-search", "--population", "4", "--generations", "2", "--height", "0.12"])
    assert out.exit_code == 0, out.output
    generations, (best,) = _lines(out.stderr), _lines(out.stdout)
    assert [g["generation"] for g in generations] == [0, 1]
    assert all(len(g["scores"]) == 4 for g in generations)
    assert best["score"] == generations[-1]["best_score"] == best["values"]["t_w"]
    assert best["score"] == pytest.approx(max(s for g in generations for s in g["scores"]), abs=5e-4)
    assert best["command"].startswith("pawjump simulate --robot paw-light-drive --behaviour landing-jump "
                                      "--obstacle-height 0.12 --obstacle-distance 2.5 --start-speed 0 --set ")
    assert f"--set t_w={best['values']['t_w']!r}" in best["command"]
    assert len(scored) == 8 and {(s[0], s[1], s[2], s[3]) for s in scored} == {("landing-jump", 0.12, 2.5, "paw-light-drive")}


def test_step_search_options_reach_the_score(monkeypatch):
    scored = []
    monkeypatch.setattr(step_search, "step_score", _fake_score(scored))
    out = CliRunner().invoke(app, ["step-search", "--population", "4", "--generations", "1", "--max-face-contact", "-1",
                                   "--graded-face", "--timing", "approach", "--jump", "manual", "--start-speed", "0.5",
                                   "--behaviour", "rolling-jump"])
    assert out.exit_code == 0, out.output
    options = scored[0][4]
    assert options["max_face_contact_s"] is None and options["graded_face"] is True
    assert options["timing_mode"] == "approach" and options["jump"] == "manual" and options["start_speed_m_s"] == 0.5
    assert "--preset manual " in _lines(out.stdout)[-1]["command"]


def test_several_distances_score_their_mean(monkeypatch):
    scored = []
    monkeypatch.setattr(step_search, "step_score", _fake_score(scored))
    out = CliRunner().invoke(app, ["step-search", "--population", "4", "--generations", "1", "--distance", "1.5,2.5"])
    assert out.exit_code == 0, out.output
    assert sorted({s[2] for s in scored}) == [1.5, 2.5]
    assert _lines(out.stdout)[-1]["scores_by_distance"].keys() == {"1.5", "2.5"}


def test_stairs_are_scored_by_the_stairs_score(monkeypatch):
    calls = []

    def stairs(name, values, steps, rise_m, tread_m, distance_m, robot, **options):
        calls.append((name, steps, rise_m, tread_m, distance_m))
        return 1.0, {"steps_climbed": 1}

    monkeypatch.setattr(step_search, "stairs_score", stairs)
    search = step_search.StepSearch(behaviour="stairs-jump", steps=2, height_m=0.06, tread_m=0.5, population=4,
                                    generations=1)
    best = step_search.run_step_search(search)
    assert calls and set(calls) == {("stairs-jump", 2, 0.06, 0.5, 2.5)}
    assert best["steps_climbed"] == 1
    assert "--steps 2 --step-rise 0.06 --step-tread 0.5" in best["command"]


@pytest.mark.parametrize("args, message", [
    (["--timing", "sideways"], "error: --timing: must be one of run-up, approach, got 'sideways'"),
    (["--bounds", "huge"], "error: --bounds: must be one of table, wide, got 'huge'"),
    (["--distance", "far"], "error: distance: a distance or comma-separated distances in m, got 'far'"),
    (["--freeze", "nope"], "error: freeze: 'nope' is not a parameter of behaviour 'landing-jump'"),
])
def test_step_search_refuses_bad_input_in_one_line(args, message):
    out = CliRunner().invoke(app, ["step-search", *args])
    assert out.exit_code == 2
    assert out.stderr.strip() == message
    assert out.stdout == ""
