"""``pawjump optimize --design ...`` run as a user runs it, with a tiny budget."""

import json

import pytest
from typer.testing import CliRunner

from pawjump.study import store
from pawjump.cli import app
from pawjump.robot.design import DESIGN_NAMES
from pawjump.parameters import PARAMETER_NAMES


def _invoke(*args):
    return CliRunner().invoke(app, ["optimize", "--workers", "0", *args])


@pytest.fixture
def url(tmp_path):
    return f"sqlite:///{tmp_path / 'design.db'}"


def test_design_run_on_the_simulation_json(url):
    result = _invoke("--design", "d,l,k,m", "--optimizer", "cmaes", "--population", "4", "--evaluations", "4",
                     "--penalize-tipback", "--bounds", "m=15.7:15.7", "--bounds", "d=0.2:0.3", "--storage", url, "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert list(summary["best_params"]) == [*PARAMETER_NAMES, *DESIGN_NAMES]
    assert summary["best_params"]["m"] == 15.7 and 0.2 <= summary["best_params"]["d"] <= 0.3
    assert summary["best_design"] == {n: summary["best_params"][n] for n in DESIGN_NAMES}
    assert summary["fixed"] == {"m": 15.7} and summary["tipback_penalty"] == 0.0 and summary["base_robot"] == "PAW"
    assert summary["study"] == "design-cmaes-seed0" and summary["evaluations"] == 4
    frame = store.trials_dataframe(url, "design-cmaes-seed0")
    assert len(frame) == 4 and {"d", "l", "k"} <= set(frame.columns) and "m" not in frame.columns
    done = frame[frame["state"] == "COMPLETE"]
    assert "tipped_back" in frame.columns and (done["unpenalized_jump_height_m"] >= done["jump_height_m"]).all()


def test_table_shows_the_best_design_beside_the_base_robot(url):
    result = _invoke("--objective", "synthetic", "--design", "d,l", "--robot", "wlq-light", "--population", "6",
                     "--generations", "2", "--storage", url)
    assert result.exit_code == 0, result.output
    text = result.stdout
    assert "best design beside WLQ-Light (thesis Table 6.3)" in text
    assert "0.26" in text and "0.5" in text and "base" in text    # WLQ-Light's d and l; k, m not searched
    assert "Table 5.5" in text


def test_resume_must_match_the_design(url):
    common = ["--objective", "synthetic", "--population", "4", "--storage", url]
    assert _invoke(*common, "--design", "d", "--generations", "1").exit_code == 0
    more = _invoke(*common, "--design", "d", "--generations", "2", "--resume", "--json")
    assert more.exit_code == 0 and json.loads(more.stdout)["resumed_evaluations"] == 4
    other = _invoke(*common, "--design", "d", "--generations", "2", "--resume", "--penalize-tipback")
    assert other.exit_code == 2 and "tipback_penalty" in other.stderr


@pytest.mark.parametrize("args, message", [
    (["--design", "d,x"], "design: unknown variable 'x'; allowed: d, l, k, m"),
    (["--design", "d,d"], "design: a variable appears twice"),
    (["--bounds", "d=0.2:0.3"], "bound d: d is not searched; add it to --design"),
    (["--design", "d", "--bounds", "d=0.3:0.2"], "bound d: lower bound 0.3 must be below the upper bound 0.2"),
    (["--design", "l", "--bounds", "m=-1:-1"], "m: body mass must be positive"),
    (["--design", "d", "--bounds", "d=0.1:0.1"], "d: leg length 0.1 m must exceed"),
    (["--tipback-factor", "0.5"], "tipback factor: only used with --penalize-tipback"),
    (["--penalize-tipback", "--tipback-factor", "2"], "tipback factor: must be in [0, 1), got 2.0"),
    (["--robot", "nosuch"], "robot: 'nosuch' is neither a bundled robot"),
])
def test_bad_design_input_fails_before_any_work(url, args, message):
    result = _invoke("--objective", "synthetic", "--population", "4", "--generations", "1", "--storage", url, *args)
    assert result.exit_code == 2, result.output
    assert message in " ".join(result.stderr.split())
