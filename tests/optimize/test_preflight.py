"""Check before work, report after (issue 14, item 9): output paths and a writable store before the first
evaluation, one-line store errors, worker processes that exit with their parent."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pawjump.cli import preflight

from pawjump.study import store
from pawjump.cli import app

SYNTH = ["optimize", "--objective", "synthetic", "--workers", "0", "--population", "10"]


def _invoke(*args):
    return CliRunner().invoke(app, [*SYNTH, *args])


def _trials(url, name="paw-ga-seed0"):
    return len(store.trials_dataframe(url, name))


def test_bad_plot_is_refused_before_any_work(tmp_path, storage_url):
    """The reproduction: a --plot that cannot be a folder used to end the finished run in a traceback."""
    not_a_folder = tmp_path / "taken"
    not_a_folder.write_text("x")
    result = _invoke("--generations", "3", "--storage", storage_url, "--json", "--plot", str(not_a_folder))
    assert result.exit_code == 2 and result.stdout == ""
    assert f"--plot: '{not_a_folder}' exists and is not a folder" in result.stderr
    assert not store.study_exists(storage_url, "paw-ga-seed0")


def test_a_plot_failing_after_the_run_keeps_the_result(tmp_path, storage_url, monkeypatch):
    from pawjump.optimize import report

    def broken(history, folder, **named):   # named: the figure title's robot and preset
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(report, "write_convergence", broken)
    result = _invoke("--generations", "3", "--storage", storage_url, "--json", "--plot", str(tmp_path / "fig"))
    assert result.exit_code == 1
    assert json.loads(result.stdout)["evaluations"] == 20 == _trials(storage_url)
    assert result.stderr.strip().splitlines() == [
        f"error: --plot: cannot write the convergence plot to '{tmp_path / 'fig'}': No space left on device"]


def test_read_only_store_is_found_before_the_first_evaluation(tmp_path):
    """The reproduction: a read-only store was found after 15 evaluations, which were lost."""
    db = tmp_path / "ro.db"
    assert _invoke("--generations", "2", "--storage", str(db), "--json").exit_code == 0
    read_only = f"sqlite:///file:{db}?mode=ro&uri=true"
    for extra in ([], ["--resume"]):
        result = _invoke("--generations", "2", "--storage", read_only, "--json", *extra)
        assert result.exit_code == 2 and result.stdout == ""
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "is not writable: OperationalError: attempt to write a readonly database" in lines[0]
    assert _trials(f"sqlite:///{db}") == 15


@pytest.mark.parametrize("url", ["sqlite://", "sqlite:///:memory:", "sqlite:///file:x?mode=memory&uri=true"])
def test_in_memory_store_is_refused(url):
    result = _invoke("--generations", "2", "--storage", url)
    assert result.exit_code == 2 and "is an in-memory database, so nothing would be kept" in result.stderr


def test_corrupt_store_is_one_line(tmp_path):
    db = tmp_path / "c.db"
    assert _invoke("--generations", "6", "--storage", str(db), "--json").exit_code == 0
    size = db.stat().st_size
    with db.open("r+b") as handle:   # keep the header page, wreck the rest
        handle.seek(4096)
        handle.write(os.urandom(size - 4096))
    result = _invoke("--generations", "6", "--storage", str(db), "--json", "--resume")
    assert result.exit_code in (1, 2) and result.stdout == "" and "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: storage: ") and "DatabaseError" in lines[0], lines


def test_output_checks_name_the_option(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(preflight.PreflightError, match=r"^--plot: cannot write '.*file/sub': Not a directory; give a folder you can write$"):
        preflight.output_dir(tmp_path / "file" / "sub", "--plot")
    with pytest.raises(preflight.PreflightError, match=r"^--out: '.*x.png' must end in .gif or .mp4$"):
        preflight.output_file(tmp_path / "x.png", "--out", suffixes=(".gif", ".mp4"))
    with pytest.raises(preflight.PreflightError, match=r"^--out: '.*' is a folder; give a file name$"):
        preflight.output_file(tmp_path, "--out")
    preflight.output_dir(tmp_path / "new" / "deeper", "--plot")   # creatable: fine, and nothing is created
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("command", [["simulate", "--json", "--plot"], ["standup", "--json", "--plot"],
                                     ["report", "--storage", "x.db", "--study", "s", "--out"]])
def test_other_commands_check_their_outputs_first(tmp_path, command):
    taken = tmp_path / "taken"
    taken.write_text("x")
    result = CliRunner().invoke(app, [*command, str(taken)])
    assert result.exit_code == 2 and "exists and is not a folder" in result.output
    assert "Traceback" not in result.output


def test_animate_checks_out_first(tmp_path):
    result = CliRunner().invoke(app, ["animate", "--out", str(tmp_path / "missing" / "x.txt")])
    assert result.exit_code == 2 and "--out:" in result.output and "must end in .gif or .mp4" in result.output


def _children(pid):
    found = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        found |= {int(c) for c in (task / "children").read_text().split()}
    return found


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc to find the workers")
def test_worker_processes_exit_with_their_parent(tmp_path):
    args = ["optimize", "--objective", "synthetic:0.2", "--workers", "2", "--local-workers", "processes",
            "--population", "10", "--generations", "30",
            "--storage", str(tmp_path / "w.db"), "--json"]
    parent = subprocess.Popen([sys.executable, "-m", "pawjump.cli", *args], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    workers = set()
    while len(workers) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
        workers = {c for c in _children(parent.pid) if "spawn_main" in Path(f"/proc/{c}/cmdline").read_text()}
    assert len(workers) == 2
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(Path(f"/proc/{w}").exists() and
                                              "Z" not in Path(f"/proc/{w}/stat").read_text().split()[2] for w in workers):
        time.sleep(0.1)
    alive = [w for w in workers if Path(f"/proc/{w}").exists() and "Z" not in Path(f"/proc/{w}/stat").read_text().split()[2]]
    for w in alive:   # do not leave them behind if the test fails
        os.kill(w, signal.SIGKILL)
    assert not alive


def test_corrupt_store_in_an_analysis_is_one_line(tmp_path):
    db = tmp_path / "c.db"
    assert _invoke("--generations", "6", "--storage", str(db), "--json").exit_code == 0
    size = db.stat().st_size
    with db.open("r+b") as handle:
        handle.seek(4096)
        handle.write(os.urandom(size - 4096))
    result = CliRunner().invoke(app, ["analyze", "rsm", "--storage", str(db), "--study", "paw-ga-seed0"])
    assert result.exit_code == 2 and result.output.count("\n") == 1 and result.output.startswith("error: storage:")


def test_locked_store_is_one_line(tmp_path):
    import sqlite3

    import optuna

    db = tmp_path / "l.db"
    url = f"sqlite:///{db}"
    store.open_storage(url)
    impatient = optuna.storages.RDBStorage(url, engine_kwargs={"connect_args": {"timeout": 0.1}})
    holder = sqlite3.connect(db)
    holder.execute("BEGIN EXCLUSIVE")   # another process holds the write lock
    try:
        with pytest.raises(store.StoreError, match=r"^storage: '.*l.db' is not writable: OperationalError: database is locked$"):
            preflight.writable_store(impatient)
    finally:
        holder.rollback()
        holder.close()
