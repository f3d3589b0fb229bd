"""``pawjump optimize`` run as a user runs it: --json, --plot, the table, bad input, and resume after a kill."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from pawjump.study import store
from pawjump.cli import app

SYNTH = ["optimize", "--objective", "synthetic", "--workers", "0", "--population", "10"]


def _invoke(*args):
    return CliRunner().invoke(app, [*SYNTH, *args])


def test_json_summary_and_plot(storage_url, tmp_path):
    result = _invoke("--generations", "4", "--storage", storage_url, "--json", "--plot", str(tmp_path / "fig"))
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert {"best_height_m", "best_params", "evaluations", "wall_time_s", "study", "storage"} <= set(summary)
    assert summary["evaluations"] == 10 + 3 * 5 and summary["study"] == "paw-ga-seed0"
    assert summary["storage"] == storage_url and 0 < summary["best_height_m"] <= 0.2
    assert (tmp_path / "fig" / "convergence.png").stat().st_size > 1000
    assert len((tmp_path / "fig" / "convergence.csv").read_text().splitlines()) == 5
    assert f"wrote {tmp_path / 'fig' / 'convergence.png'}: Convergence of the run" in result.stderr   # beside --json
    assert len(store.trials_dataframe(storage_url, "paw-ga-seed0")) == 25


def test_table_beside_table_5_5(storage_url):
    result = _invoke("--optimizer", "tpe", "--generations", "2", "--storage", storage_url)
    assert result.exit_code == 0, result.output
    assert "Table 5.5" in result.stdout and "omega2" in result.stdout and "97.2" in result.stdout
    assert "paw-tpe-seed0" in result.stdout


def test_existing_study_needs_resume(storage_url):
    assert _invoke("--generations", "1", "--storage", storage_url).exit_code == 0
    again = _invoke("--generations", "1", "--storage", storage_url)
    assert again.exit_code == 2 and "already exists (10 trials); pass --resume" in again.stderr
    more = _invoke("--generations", "3", "--storage", storage_url, "--resume", "--json")
    assert more.exit_code == 0 and json.loads(more.stdout)["resumed_evaluations"] == 10
    mismatch = _invoke("--generations", "3", "--storage", storage_url, "--resume", "--population", "12")
    assert mismatch.exit_code == 2 and "started with population=10; this run asks for population=12" in mismatch.stderr


@pytest.mark.parametrize("args, message", [
    (["--bound", "omega1=70:30"], "bound omega1: lower bound 70 must be below the upper bound 30"),
    (["--bound", "omega9=1:2"], "bound: unknown parameter 'omega9'; allowed: delta_r1, omega1"),
    (["--bound", "omega1"], "bound: expected NAME=LOWER:UPPER"),
    (["--optimizer", "sgd"], "optimizer: unknown 'sgd'; allowed: ga, cmaes, tpe, gp"),
    (["--population", "1"], "population: must be an integer of at least 2, got 1"),
    (["--k", "t_x=2"], "k: unknown parameter 't_x'"),
    (["--start", "best"], "start: unknown preset 'best'"),
    (["--evaluations", "0"], "evaluations: must be at least 1"),
    (["--storage", "sqlite:////no/such/dir/x.db"], "storage: cannot open 'sqlite:////no/such/dir/x.db': directory"),
    (["--dask", "tcp://127.0.0.1:9", "--dask-timeout", "1"], "dask: cannot reach a scheduler at 'tcp://127.0.0.1:9'"),
])
def test_bad_input_fails_before_any_work(tmp_path, args, message):
    url = f"sqlite:///{tmp_path / 'x.db'}"
    storage = [] if "--storage" in args else ["--storage", url]
    result = _invoke(*args, *storage)
    assert result.exit_code == 2, result.output
    assert message in " ".join(result.stderr.split())
    if (tmp_path / "x.db").exists():
        assert store.open_storage(url).get_all_studies() == []     # no study was started


def _trial_count(path):
    try:
        with sqlite3.connect(path, timeout=5) as conn:
            return conn.execute("select count(*) from trials").fetchone()[0]
    except sqlite3.OperationalError:   # tables not created yet
        return 0


def test_resume_after_kill_counts_trials(tmp_path):
    """Kill a real run (SIGKILL) mid-way, resume it, and count: every slot stored exactly once."""
    db = tmp_path / "kill.db"
    args = ["--objective", "synthetic:0.03", "--workers", "0", "--population", "10", "--generations", "10",
            "--seed", "4", "--storage", f"sqlite:///{db}", "--json"]
    proc = subprocess.Popen([sys.executable, "-m", "pawjump.cli", "optimize", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    deadline = time.monotonic() + 60
    while _trial_count(db) < 20 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    killed_at = _trial_count(db)
    total = 10 + 9 * 5
    assert 20 <= killed_at < total, proc.stderr.read().decode()

    resumed = CliRunner().invoke(app, ["optimize", *[a if a != "synthetic:0.03" else "synthetic" for a in args], "--resume"])
    assert resumed.exit_code == 0, resumed.output
    summary = json.loads(resumed.stdout)
    assert summary["evaluations"] == total
    assert summary["resumed_evaluations"] == killed_at and summary["new_evaluations"] == total - killed_at
    frame = store.trials_dataframe(f"sqlite:///{db}", "paw-ga-seed4")
    slots = list(zip(frame["generation"], frame["individual"]))
    assert len(frame) == total and len(set(slots)) == total

    fresh = _invoke("--generations", "10", "--seed", "4", "--storage", f"sqlite:///{tmp_path / 'fresh.db'}", "--json")
    assert json.loads(fresh.stdout)["best_params"] == summary["best_params"]   # as if never killed
