"""CLI basics: --version, plain help text, errors on stderr, trace and trials tables through pandas."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import pawjump
from pawjump.study import store
from pawjump.study.record import Evaluation
from pawjump.cli import app
from pawjump.parameters import PARAMETER_NAMES, bounds_array, preset
from pawjump.study.tables import read_table
from pawjump.plant.trace import LOG_COLUMNS

runner = CliRunner()


def test_version():
    out = subprocess.run([sys.executable, "-m", "pawjump.cli", "--version"], capture_output=True, text=True,
                         timeout=120, check=True)
    assert out.stdout.strip() == f"pawjump {pawjump.__version__}"


def test_help_keeps_bracketed_units_and_defaults():
    simple = runner.invoke(app, ["simple", "--help"])
    assert "Stance time limit [s]." in simple.stdout
    optimize = runner.invoke(app, ["optimize", "--help"])
    assert "sqlite:///pawjump.db" in " ".join(optimize.stdout.split())


@pytest.mark.parametrize("args,fragment", [
    (["simulate", "--set", "omega9=3"], "unknown parameter 'omega9'"),
    (["simulate", "--robot", "/no/such/robot.toml"], "does not exist"),
    (["simulate", "--trace", "run.xlsx"], "--trace: the file must end in .csv or .parquet"),
    (["standup", "--robot", "/no/such/robot.toml"], "does not exist"),
    (["animate", "--out", "jump.avi"], "must end in .gif or .mp4"),
    (["export-trials", "--storage", "/no/such/dir/x.db", "--study", "s", "--out", "t.csv"], "does not exist"),
])
def test_command_errors_go_to_stderr_with_exit_2(args, fragment):
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert fragment in " ".join(result.stderr.split())
    assert result.stdout == ""


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_simulate_trace_round_trips_through_pandas(tmp_path, suffix):
    path = tmp_path / f"trace{suffix}"
    result = runner.invoke(app, ["simulate", "--preset", "manual", "--json", "--trace", str(path)])
    assert result.exit_code == 0, result.output
    frame = pd.read_csv(path, comment="#") if suffix == ".csv" else pd.read_parquet(path)   # "#": the provenance line
    assert list(frame.columns) == list(LOG_COLUMNS)
    from pawjump.runs.jump import simulate

    expected = simulate(preset("manual")).to_dataframe()
    assert len(frame) == len(expected) > 1000
    np.testing.assert_allclose(frame.to_numpy(), expected.to_numpy(), rtol=1e-12, atol=1e-12)


def _study_with_a_failure(url):
    study = store.open_study(url, "s", config={"optimizer": "test"}, resume=False)
    bounds = {n: (float(lo), float(hi)) for n, (lo, hi) in zip(PARAMETER_NAMES, bounds_array())}
    base = preset("manual").as_dict()
    records = [
        Evaluation(0.12, False, None, metrics={"takeoff_time_s": 0.71, "state": {"theta0": 1.2}},
                   wall_time_s=0.03, params=base, generation=0, individual=0, optimizer="test"),
        Evaluation(0.0, True, "tipped back", metrics={"takeoff_time_s": None}, wall_time_s=0.02,
                   params={**base, "omega2": 79.0}, generation=0, individual=1, optimizer="test"),
    ]
    store.add_trials(study, records, bounds)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_export_trials_round_trips_through_pandas(tmp_path, suffix):
    url = f"sqlite:///{tmp_path / 'study.db'}"
    _study_with_a_failure(url)
    out = tmp_path / f"trials{suffix}"
    result = runner.invoke(app, ["export-trials", "--storage", url, "--study", "s", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "2 trials" in result.stdout
    frame = read_table(out)
    expected = store.trials_dataframe(url, "s")
    assert list(frame.columns) == list(expected.columns)
    assert frame["state"].tolist() == ["COMPLETE", "FAIL"]
    assert frame["jump_height_m"].tolist() == [0.12, 0.0]
    assert frame["failure_reason"].iloc[1] == "tipped back"
    np.testing.assert_allclose(frame[list(PARAMETER_NAMES)].to_numpy(float),
                               expected[list(PARAMETER_NAMES)].to_numpy(float))


def test_export_trials_unknown_study(tmp_path):
    url = f"sqlite:///{tmp_path / 'study.db'}"
    _study_with_a_failure(url)
    result = runner.invoke(app, ["export-trials", "--storage", url, "--study", "nope", "--out", str(tmp_path / "t.csv")])
    assert result.exit_code == 2 and "no study named 'nope'" in result.stderr


_LOADED = """
import sys
from pawjump.cli import main
sys.argv = ["pawjump", *sys.argv[1:]]
try:
    main()
except SystemExit:
    pass
print("LOADED", *sorted(m for m in ("pandas", "optuna", "sqlalchemy") if m in sys.modules), file=sys.stderr)
"""


def _heavy_modules_loaded(tmp_path, *args: str) -> set[str]:
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _LOADED, *args], capture_output=True, text=True, cwd=tmp_path, check=True)
    line = [ln for ln in out.stderr.splitlines() if ln.startswith("LOADED")][-1]
    return set(line.split()[1:])


def test_simulate_starts_without_the_store_stack(tmp_path):
    """`pawjump simulate` needs neither pandas nor the experiment store (start-up time, issue 10 item 6)."""
    assert _heavy_modules_loaded(tmp_path, "simulate", "--preset", "manual", "--json") == set()


def test_optimize_starts_without_pandas(tmp_path):
    """`pawjump optimize` opens its store through Optuna and SQLAlchemy but loads pandas only for tables."""
    loaded = _heavy_modules_loaded(tmp_path, "optimize", "--population", "2", "--generations", "1", "--workers", "0",
                                   "--storage", f"sqlite:///{tmp_path / 's.db'}", "--json")
    assert loaded == {"optuna", "sqlalchemy"}
