"""The CLI as a hostile user meets it (issue 23 item 9): a table of bad inputs, one per class of the
hardening report, each asserting the exit status, exactly one ``error:`` line on stderr naming what is
wrong, no traceback, nothing on stdout, and no file created or changed in the working folder. Every
case fails before any simulation, so the table runs in well under two minutes."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from pawjump.cli import app, preflight

runner = CliRunner()
PASSWORD = "secretpw"
PG = f"postgresql+psycopg://u:{PASSWORD}@127.0.0.1:1/db"
LONG = "a" * 300

# (arguments, a fragment of the one error line); every case exits with status 2
CASES = [
    # output paths: tried before the work (ENOENT on /proc, ENAMETOOLONG, ENOTDIR, a file for a folder, suffixes)
    (["simulate", "--trace", "/proc/pawjump-x.csv", "--json"], "--trace: cannot write '/proc/pawjump-x.csv'"),
    (["simulate", "--trace", f"{LONG}.csv"], "File name too long"),
    (["simulate", "--trace", "afile/x.csv"], "Not a directory"),
    (["simulate", "--trace", "run.xlsx"], "--trace: the file must end in .csv or .parquet"),
    (["simulate", "--plot", "/proc/x"], "--plot: cannot write '/proc/x'"),
    (["simulate", "--plot", "afile"], "exists and is not a folder"),
    (["standup", "--plot", "/proc/x"], "--plot: cannot write"),
    (["animate", "--out", "x.avi"], "must end in .gif or .mp4"),
    (["animate", "--out", "/proc/x.gif"], "--out: cannot write '/proc/x.gif'"),
    (["animate", "--out", f"{LONG}.gif"], "File name too long"),
    (["export-mjcf", "--out", ""], "--out: an empty name"),
    (["export-mjcf", "--out", "full"], "is not empty"),
    (["export-trials", "--storage", "missing.db", "--study", "s", "--out", "t.txt"], "must end in .csv or .parquet"),
    (["analyze", "rsm", "--storage", "missing.db", "--study", "s", "--plot", "/proc/x"], "--plot: cannot write"),
    (["report", "--storage", "missing.db", "--study", "s", "--out", "/proc/x"], "--out: cannot write"),
    (["pi-sweep", "--out", "/proc/x"], "--out: cannot write"),
    (["identify-belt", "--plot", "/proc/x"], "--plot: cannot write"),
    (["identify-belt", "--save-trace", "/proc/x.csv"], "--save-trace: cannot write"),
    (["sensitivity", "--plot", "/proc/x"], "--plot: cannot write"),
    (["optimize", "--plot", "/proc/x", "--storage", "o.db"], "--plot: cannot write"),
    # robots: markup in a path, parts heavier than the leg, a key given twice
    (["simulate", "--robot", "[/x].toml"], "'[/x].toml' is neither a bundled robot"),
    (["robot", "--robot", "[/x].toml"], "'[/x].toml' is neither a bundled robot"),
    (["robustness", "--robot", "[/x].toml"], "'[/x].toml' is neither a bundled robot"),
    (["simulate", "--robot", "heavy.toml"], "the leg's parts outweigh leg_mass_kg"),
    (["export-mjcf", "--out", "m", "--robot", "heavy.toml"], "the leg's parts outweigh leg_mass_kg"),
    (["robot", "--robot", "misplaced.toml"], "body_mass_kg: given twice"),
    # parameters and sizes
    (["simulate", "--set", "omega9=3"], "unknown parameter 'omega9'"),
    (["simulate", "--set", "t_w=abc"], "t_w: expected a number"),
    (["simulate", "--set", "t_w=nan"], "t_w: must be finite"),
    (["simulate", "--set", "t_w=1e308"], "t_w: 1e+308 s is outside the allowed range"),
    (["simulate", "--preset", "nosuch"], "preset: unknown 'nosuch'"),
    (["view", "--preset", "nosuch"], "preset: unknown 'nosuch'"),
    (["simple", "--set", "l=1e308"], "--set l: 1e+308 m is outside the allowed range [0.001, 10] m"),
    (["simple", "--set", "thetadot0=1e200"], "thetadot0: 1e+200 rad/s is outside the allowed range"),
    (["simple", "--set", "k"], "--set: expected NAME=VALUE"),
    (["simple", "--set", "m=0"], "m: must be > 0"),
    (["pi-sweep", "--format", "xlsx"], "--format: must be csv or parquet"),
    (["pi-sweep", "--vary", "nosuch"], "vary: unknown variable 'nosuch'"),
    (["identify-belt", "--trace", "binary.csv"], "cannot read 'binary.csv' as a CSV text file"),
    (["identify-belt", "--inertia", "-1"], "--inertia: must be a positive number"),
    (["robustness", "--samples", "0"], "--samples: must be in [1, 100000]"),
    (["robustness", "--perturb", "5"], "perturb: must be in [0, 0.5]"),
    (["sensitivity", "--vary", "nosuch=1"], "vary: unknown parameter 'nosuch'"),
    (["optimize", "--population", "100000000000000000000", "--storage", "o.db"], "population: at most 100000"),
    (["optimize", "--workers", "100000", "--storage", "o.db"], "workers: at most 1024"),
    (["optimize", "--dask", "not an address", "--storage", "o.db"], "is not a scheduler address"),
    (["optimize", "--optimizer", "nosuch", "--storage", "o.db"], "optimizer: unknown 'nosuch'"),
    (["analyze", "rsm", "--storage", "missing.db", "--study", "s", "--folds", "1"], "--folds: must be an integer in [2, 100]"),
    (["analyze", "surrogate", "--storage", "missing.db", "--study", "s", "--sobol-n", "1073741824"], "--sobol-n: must be a power of two"),
    (["report", "--storage", "missing.db", "--study", "s", "--out", "r", "--folds", "1"], "--folds: must be an integer"),
    # stores: missing, damaged, empty names, in memory, a name too long, a password URL
    (["export-trials", "--storage", "missing.db", "--study", "s", "--out", "t.csv"], "no SQLite file at"),
    (["export-trials", "--storage", "broken.db", "--study", "s", "--out", "t.csv"], "file is not a database"),
    (["export-trials", "--storage", PG, "--study", "s", "--out", "t.csv"], "u:***@127.0.0.1:1/db"),
    (["analyze", "rsm", "--storage", "missing.db", "--study", "s"], "no SQLite file at"),
    (["analyze", "rsm", "--storage", "broken.db", "--study", "s"], "file is not a database"),
    (["analyze", "rsm", "--storage", "damaged.db", "--study", "s"], "database disk image is malformed"),
    (["analyze", "surrogate", "--storage", "damaged.db", "--study", "s"], "database disk image is malformed"),
    (["report", "--storage", "damaged.db", "--study", "s", "--out", "r"], "database disk image is malformed"),
    (["export-trials", "--storage", "damaged.db", "--study", "s", "--out", "t.csv"], "database disk image is malformed"),
    (["optimize", "--study", "", "--storage", "o.db"], "--study: an empty name"),
    (["optimize", "--study", "s" * 513, "--storage", "o.db"], "--study: 513 characters"),
    (["optimize", "--bound", "t_w=0:100", "--storage", "o.db"], "bound t_w: 0:100 s is outside t_w's allowed range"),
    (["optimize", "--storage", ""], "storage: an empty URL"),
    (["optimize", "--storage", "sqlite://"], "is an in-memory database"),
    (["optimize", "--storage", f"{LONG}/{LONG}.db"], "File name too long"),
    (["optimize", "--storage", "broken.db", "--resume"], "file is not a database"),
    (["optimize", "--storage", PG, "--json"], "u:***@127.0.0.1:1/db"),
]


@pytest.fixture(scope="module")
def damaged_store(tmp_path_factory) -> bytes:
    """An SQLite store of 200 trials with pages in its middle overwritten (what a bad disk or a torn copy
    leaves): it opens, and reading the trials fails deep in Optuna."""
    import sqlite3

    from pawjump.parameters import PARAMETER_NAMES, PRESETS
    from pawjump.study import store
    from pawjump.study.record import Evaluation

    db = tmp_path_factory.mktemp("damaged") / "s.db"
    study = store.open_study(f"sqlite:///{db}", "s", config={"optimizer": "ga"}, resume=False)
    manual = PRESETS["manual"].as_dict()
    store.add_trials(study, [Evaluation(height_m=0.01 * (i % 7 + 1), failed=False, failure_reason=None, metrics={},
                                        wall_time_s=0.01, params={k: v + 0.001 * i for k, v in manual.items()},
                                        generation=i // 10, individual=i % 10, optimizer="ga") for i in range(200)],
                     {n: (-100.0, 1000.0) for n in PARAMETER_NAMES})
    del study
    with sqlite3.connect(db) as conn:
        conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    data = bytearray(db.read_bytes())
    middle = len(data) // 2
    data[middle:middle + 16384] = os.urandom(16384)
    return bytes(data)


@pytest.fixture
def workdir(tmp_path, monkeypatch, damaged_store):
    """A working folder holding the files the cases name, and a snapshot of it."""
    text = (Path(__import__("pawjump").__file__).parent / "robots" / "paw.toml").read_text()
    (tmp_path / "afile").write_text("x")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "README.md").write_text("keep")
    (tmp_path / "heavy.toml").write_text("\n".join("wheel_mass_kg = 50.0" if line.startswith("wheel_mass_kg") else line
                                                   for line in text.splitlines()))
    (tmp_path / "misplaced.toml").write_text(text.replace("[leg]\n", "[leg]\nbody_mass_kg = 3.0\n", 1))
    (tmp_path / "binary.csv").write_bytes(os.urandom(2000))
    (tmp_path / "broken.db").write_bytes(b"SQLite format 3\0" + os.urandom(8000))
    (tmp_path / "damaged.db").write_bytes(damaged_store)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _snapshot(folder: Path) -> dict[str, tuple[int, int] | None]:
    """Every path under ``folder``: a file with its mtime and size, a folder by name (a probe file created
    and removed inside it moves the folder's own mtime, nothing else)."""
    return {str(p.relative_to(folder)): None if p.is_dir() else (p.stat().st_mtime_ns, p.stat().st_size)
            for p in folder.rglob("*") if not p.name.endswith((".db-wal", ".db-shm"))}   # SQLite's own side files


@pytest.mark.parametrize("args,fragment", CASES, ids=[" ".join(a[:3])[:40] + f"-{i}" for i, (a, _) in enumerate(CASES)])
def test_a_bad_input_is_one_line_and_touches_nothing(args, fragment, workdir):
    before = _snapshot(workdir)
    result = runner.invoke(app, args)
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.exit_code == 2, (result.exit_code, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert fragment in lines[0]
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert PASSWORD not in result.stderr
    assert _snapshot(workdir) == before   # nothing created, changed or removed


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.text(alphabet=st.sampled_from("ab/.[]:~-_ \\x01é*?$"), min_size=1, max_size=40),
       suffix=st.sampled_from(["", ".csv", ".png", ".gif"]), folder=st.booleans())
def test_preflight_of_any_name_is_a_yes_or_one_line_and_leaves_nothing(name, suffix, folder, tmp_path):
    workdir = tmp_path / "w"
    workdir.mkdir(exist_ok=True)
    target = workdir / (name + suffix)
    before = _snapshot(tmp_path)
    try:
        (preflight.output_dir if folder else preflight.output_file)(target, "--out")
    except preflight.PreflightError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("--out: ")
    assert _snapshot(tmp_path) == before
