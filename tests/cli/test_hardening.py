"""Issue 23 (hardening): no password in any output, output paths tried before the work, escaped and
atomic files, robots that weigh what their file says, a simple model that cannot hang, messages that
show user input as written."""

from __future__ import annotations

import errno
import json
import os
import time
from pathlib import Path
from types import SimpleNamespace

import mujoco
import pytest
from typer.testing import CliRunner

from pawjump.cli import app, preflight
from pawjump.cli.output import error_message
from pawjump.study.urls import mask_url, password_of

runner = CliRunner()
PASSWORD = "secretpw"
PG_URL = f"postgresql+psycopg://u:{PASSWORD}@127.0.0.1:1/db"   # nothing listens on port 1: refused at once


# ------------------------------------------------------------------------------------------ 1. secrets

@pytest.mark.parametrize("text,shown", [
    (PG_URL, "postgresql+psycopg://u:***@127.0.0.1:1/db"),
    ("postgresql://user:p%40ss:w0rd@db.example:5432/x", "postgresql://user:***@db.example:5432/x"),
    ("mysql+pymysql://root:@localhost/x", "mysql+pymysql://root:***@localhost/x"),
    (f"storage: cannot open '{PG_URL}': OperationalError: refused", "storage: cannot open 'postgresql+psycopg://u:***@127.0.0.1:1/db': OperationalError: refused"),
    ("sqlite:////tmp/a.db", "sqlite:////tmp/a.db"),
    ("postgresql://host/db", "postgresql://host/db"),
    ("a://u:one@h/x and b://v:two@k/y", "a://u:***@h/x and b://v:***@k/y"),
])
def test_mask_url_hides_every_password(text, shown):
    assert mask_url(text) == shown


def test_password_of():
    assert password_of(PG_URL) == PASSWORD and password_of("sqlite:///x.db") is None


@pytest.mark.parametrize("command", [
    ["optimize", "--optimizer", "ga", "--population", "4", "--generations", "1", "--storage", PG_URL, "--study", "s", "--json"],
    ["optimize", "--optimizer", "ga", "--population", "4", "--generations", "1", "--storage", PG_URL, "--study", "s"],
    ["optimize", "--optimizer", "ga", "--population", "4", "--generations", "1", "--storage", PG_URL, "--study", "s", "--resume"],
    ["export-trials", "--storage", PG_URL, "--study", "s", "--out", "t.csv"],
    ["analyze", "rsm", "--storage", PG_URL, "--study", "s"],
    ["analyze", "surrogate", "--storage", PG_URL, "--study", "s", "--json"],
    ["report", "--storage", PG_URL, "--study", "s", "--out", "rep"],
])
def test_no_output_of_a_password_url_holds_the_password(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, command)
    everything = result.stdout + result.stderr + "".join(p.read_text(errors="replace") for p in tmp_path.rglob("*") if p.is_file())
    assert PASSWORD not in everything
    assert result.exit_code != 0 and "Traceback" not in everything
    assert "u:***@" in result.stderr or "storage" in result.stderr


def test_summary_json_masks_the_storage():
    from pawjump.optimize.report import summary_json

    result = SimpleNamespace(best_height_m=0.1, best_params={}, best_jump_height_m=0.1, best_jump_params={},
                             evaluations=1, new_evaluations=1, replayed_evaluations=0, generations=1,
                             timings=SimpleNamespace(total_s=1.0), stop_reasons={})
    summary = summary_json(result, optimizer="ga", study="s", storage=PG_URL)
    assert PASSWORD not in json.dumps(summary) and summary["storage"] == mask_url(PG_URL)


def test_error_lines_are_one_line_and_masked():
    assert error_message(f"first {PG_URL}\n  second\n") == f"first {mask_url(PG_URL)} second"


# --------------------------------------------------------------------------------- 3. preflight by trying

@pytest.mark.parametrize("path,reason", [
    ("/proc/pawjump-x.csv", None),
    ("/tmp/" + "a" * 300 + ".csv", "File name too long"),
    ("{tmp}/file/x.csv", "Not a directory"),
])
def test_trace_is_refused_in_one_line_before_any_work(path, reason, tmp_path):
    (tmp_path / "file").write_text("x")
    path = path.format(tmp=tmp_path)
    started = time.perf_counter()
    result = runner.invoke(app, ["simulate", "--preset", "manual", "--trace", path, "--json"])
    assert time.perf_counter() - started < 5.0   # no simulation ran
    assert result.exit_code == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --trace: cannot write ") and "Traceback" not in result.stderr
    assert path[:60] in lines[0]
    if reason:
        assert reason in lines[0]


def _raising(code: int):
    def fail(*args, **kwargs):
        raise OSError(code, os.strerror(code))
    return fail


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS, errno.EACCES, errno.ENAMETOOLONG])
@pytest.mark.parametrize("what", ["file", "new folder", "folder"])
def test_each_os_error_is_one_line_naming_the_path(code, what, tmp_path, monkeypatch):
    target = tmp_path / ("out.csv" if what == "file" else "out" if what == "new folder" else "")
    if code == errno.ENOSPC:
        monkeypatch.setattr(os, "write", _raising(code))   # the probe's bytes do not fit
    else:
        monkeypatch.setattr(os, "open", _raising(code))
        monkeypatch.setattr(os, "mkdir", _raising(code))
        import tempfile
        monkeypatch.setattr(tempfile, "mkstemp", _raising(code))
    check = preflight.output_file if what == "file" else preflight.output_dir
    with pytest.raises(preflight.PreflightError) as info:
        check(target, "--plot")
    message = str(info.value)
    monkeypatch.undo()
    assert "\n" not in message and message.startswith(f"--plot: cannot write {str(target)!r}: {os.strerror(code)}")
    assert sorted(p.name for p in tmp_path.iterdir()) == []   # no probe left behind


def test_folder_preflight_creates_nothing(tmp_path):
    preflight.output_dir(tmp_path / "a" / "b", "--plot")
    preflight.output_file(tmp_path / "c" / "d.csv", "--trace")
    preflight.output_file(tmp_path / "e.csv", "--trace")
    assert list(tmp_path.iterdir()) == []


def test_an_existing_file_is_tried_but_not_changed(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("keep")
    before = target.stat().st_mtime_ns
    preflight.output_file(target, "--trace")
    assert target.read_text() == "keep" and target.stat().st_mtime_ns == before
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


def test_an_empty_name_is_refused():
    for check in (preflight.output_dir, preflight.output_file, preflight.output_folder):
        with pytest.raises(preflight.PreflightError, match="^--out: an empty name"):
            check("", "--out")


# ------------------------------------------------------------------------------- 2. escaped, atomic files

EVIL_NAME = 'x"><include file="evil.xml"/></mujoco><mujoco model="'


def test_the_scene_escapes_the_robot_name(tmp_path):
    from pawjump.robot.spec import default_robot
    from pawjump.viz.mjcf_export import export_mjcf, robot_source_text

    robot = default_robot().replace(name=EVIL_NAME)
    folder = export_mjcf(tmp_path / "mj", robot, robot_toml_text=robot_source_text(None))
    (tmp_path / "mj" / "evil.xml").write_text('<mujoco><worldbody><geom name="injected_geom" size="1"/></worldbody></mujoco>')
    model = mujoco.MjModel.from_xml_path(str(folder.scene_xml))
    plain = mujoco.MjModel.from_xml_path(str(export_mjcf(tmp_path / "plain", default_robot(),
                                                         robot_toml_text=robot_source_text(None)).scene_xml))
    assert "injected_geom" not in [model.geom(i).name for i in range(model.ngeom)]
    assert (model.nbody, model.ngeom, model.njnt) == (plain.nbody, plain.ngeom, plain.njnt)
    assert mujoco.mj_getTotalmass(model) == pytest.approx(mujoco.mj_getTotalmass(plain))
    assert not [p for p in (tmp_path / "mj").iterdir() if p.name.endswith(".tmp")]   # no temporary file left


def test_export_refuses_an_empty_out_and_touches_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "README.md").write_text("keep")
    result = runner.invoke(app, ["export-mjcf", "--out", ""])
    assert result.exit_code == 2 and "--out: an empty name" in result.stderr and "Traceback" not in result.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["README.md"] and (tmp_path / "README.md").read_text() == "keep"


def test_export_refuses_a_folder_that_is_not_empty_unless_forced(tmp_path):
    out = tmp_path / "mj"
    out.mkdir()
    (out / "README.md").write_text("keep")
    refused = runner.invoke(app, ["export-mjcf", "--out", str(out)])
    assert refused.exit_code == 2 and "is not empty" in refused.stderr and "--force" in refused.stderr
    assert (out / "README.md").read_text() == "keep"
    forced = runner.invoke(app, ["export-mjcf", "--out", str(out), "--force"])
    assert forced.exit_code == 0, forced.output
    assert sorted(p.name for p in out.iterdir()) == ["README.md", "paw.xml", "scene.xml"]


def test_a_table_write_that_fails_leaves_the_old_file(tmp_path, monkeypatch):
    import pandas as pd

    from pawjump.study.tables import write_table

    target = tmp_path / "t.csv"
    target.write_text("old")

    def full_disk(self, path, *args, **kwargs):
        Path(path).write_text("half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(pd.DataFrame, "to_csv", full_disk)
    with pytest.raises(OSError):
        write_table(pd.DataFrame({"a": [1]}), target)
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["t.csv"]


# ------------------------------------------------------------------------- 5. robots weigh what they say

@pytest.mark.parametrize("changes", [{"wheel_mass_kg": 50.0}, {"leg_upper_mass_fraction": 1.0},
                                     {"leg_upper_mass_fraction": 0.95}])
def test_parts_heavier_than_the_leg_are_refused(changes):
    from pawjump.robot.spec import RobotSpecError, default_robot

    with pytest.raises(RobotSpecError, match=r"^wheel_mass_kg, leg_upper_mass_fraction: .* at most"):
        default_robot().replace(**changes)


@pytest.mark.parametrize("name", ["paw", "paw-light-drive", "wlq-light"])
def test_the_simulated_robot_weighs_what_its_file_says(name):
    from pawjump.plant.model import build_plant
    from pawjump.robot.spec import MIN_PART_MASS_KG, load_robot

    spec = load_robot(name)
    total = mujoco.mj_getTotalmass(build_plant(spec).model)
    assert abs(total - spec.total_mass_kg) <= 4 * MIN_PART_MASS_KG + 1e-9   # the four massless-joint shafts


def test_perturbed_fractions_stay_inside_the_leg():
    from pawjump.robot.spec import load_robot
    from pawjump.runs.perturb import perturbed_conditions

    robot = load_robot("paw-light-drive")   # a fraction 0.01 below what its leg leaves room for
    conditions = perturbed_conditions(robot, 40, 0.05, 3, fields=("leg_upper_mass_fraction", "wheel_mass_kg"))
    assert len(conditions) == 40


def test_a_heavy_wheel_file_is_one_line(tmp_path):
    from importlib import resources

    text = resources.files("pawjump.robots").joinpath("paw.toml").read_text()
    heavy = tmp_path / "heavy.toml"
    heavy.write_text("\n".join("wheel_mass_kg = 50.0" if line.startswith("wheel_mass_kg") else line
                               for line in text.splitlines()))
    result = runner.invoke(app, ["export-mjcf", "--robot", str(heavy), "--out", str(tmp_path / "h")])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1 and "wheel_mass_kg" in result.stderr
    assert not (tmp_path / "h").exists()


# --------------------------------------------------------------------------- 6. the simple model

@pytest.mark.parametrize("assignment,field", [("l=1e308", "l"), ("thetadot0=1e200", "thetadot0"), ("d_e=1e308", "d_e"),
                                              ("k=1e12", "k"), ("theta0=1e308", "theta0"), ("l=1e6", "l")])
def test_simple_refuses_inputs_out_of_range_at_once(assignment, field):
    started = time.perf_counter()
    result = runner.invoke(app, ["simple", "--set", assignment, "--json"])
    assert time.perf_counter() - started < 5.0
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert f"{field}: " in result.output and "outside the allowed range" in result.output


def test_the_stance_solver_has_a_wall_clock_guard():
    from pawjump.simple.params import SimpleModelError
    from pawjump.simple.solve import SolveOptions, solve_stance

    started = time.perf_counter()
    with pytest.raises(SimpleModelError, match="wall-clock limit"):
        solve_stance(options=SolveOptions(wall_limit_s=1e-9, max_step_s=1e-6))
    assert time.perf_counter() - started < 5.0


# ------------------------------------------------------------------------------------------- 8. messages

@pytest.mark.parametrize("command", [["robot", "--robot", "[/x].toml", "--json"], ["robot", "--robot", "[/x].toml"],
                                     ["simulate", "--robot", "[bold]x[/bold].toml"],
                                     ["identify-belt", "--robot", "[/x].toml"],
                                     ["robustness", "--robot", "[/x].toml", "--samples", "1"]])
def test_markup_in_user_input_shows_as_written_on_stderr(command):
    result = runner.invoke(app, command)
    assert result.exit_code == 2 and result.stdout == "" and "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert command[command.index("--robot") + 1] in lines[0]


# ------------------------------------------------------------------------------------------ 4. the store

def _evaluations(n: int):
    from pawjump.parameters import PRESETS
    from pawjump.study.record import Evaluation

    manual = PRESETS["manual"].as_dict()
    return [Evaluation(height_m=0.01 * (i + 1), failed=False, failure_reason=None, metrics={}, wall_time_s=0.01,
                       params={k: v + 0.001 * i for k, v in manual.items()}, generation=i // 4, individual=i % 4,
                       optimizer="ga") for i in range(n)]


BOUNDS = {name: (0.0, 100.0) for name in __import__("pawjump.parameters", fromlist=["x"]).PARAMETER_NAMES}


def test_resume_compares_the_robot_hash_not_its_name(tmp_path):
    from pawjump.study import store

    url = f"sqlite:///{tmp_path / 's.db'}"
    config = {"optimizer": "ga", "robot": "PAW"}
    store.open_study(url, "s", config=config, resume=False, provenance={"robot_name": "PAW", "robot_sha256": "aaaa"})
    store.open_study(url, "s", config=config, resume=True, provenance={"robot_name": "PAW", "robot_sha256": "aaaa"})
    with pytest.raises(store.StoreError, match=r"^study: 's' was started on robot 'PAW' with spec SHA-256 aaaa; .*bbbb"):
        store.open_study(url, "s", config=config, resume=True, provenance={"robot_name": "PAW", "robot_sha256": "bbbb"})


def test_a_resume_that_finds_fewer_trials_than_were_stored_says_so(tmp_path, caplog):
    import sqlite3

    from pawjump.study import store

    db = tmp_path / "s.db"
    url = f"sqlite:///{db}"
    study = store.open_study(url, "s", config={"optimizer": "ga"}, resume=False)
    store.add_trials(study, _evaluations(8), BOUNDS)
    assert study.user_attrs[store.COUNT_ATTR] == 8
    with sqlite3.connect(db) as conn:   # what a damaged WAL leaves: the last frames gone
        for table in ("trial_values", "trial_params", "trial_user_attributes"):
            conn.execute(f"DELETE FROM {table} WHERE trial_id > 5")
        conn.execute("DELETE FROM trials WHERE trial_id > 5")
    with caplog.at_level("WARNING", logger="pawjump.study"):
        store.open_study(url, "s", config={"optimizer": "ga"}, resume=True)
    assert "holds 5 trials but 8 were stored (3 lost" in caplog.text


@pytest.mark.parametrize("value", [5, "text", [1, 2]])
def test_a_tampered_config_is_one_store_error(tmp_path, value):
    from pawjump.study import store

    url = f"sqlite:///{tmp_path / 's.db'}"
    study = store.open_study(url, "s", config={"optimizer": "ga"}, resume=False)
    study.set_user_attr(store.CONFIG_ATTR, value)
    with pytest.raises(store.StoreError, match="damaged pawjump_config"):
        store.open_study(url, "s", config={"optimizer": "ga"}, resume=True)
    with pytest.raises(store.StoreError, match="damaged pawjump_config"):
        store.trials_dataframe(url, "s")


def test_a_storage_internal_error_is_one_line():
    from optuna.exceptions import StorageInternalError

    from pawjump.study.store import StoreError

    with pytest.raises(StoreError, match=r"^storage: 'x.db' failed: .*check the store"):
        with preflight.store_errors("x.db"):
            try:
                raise ValueError("database disk image is malformed")
            except ValueError:
                raise StorageInternalError("An exception is raised during the commit.")


@pytest.mark.parametrize("args,message", [
    (["--population", "100000000000000000000"], "population: at most 100000"),
    (["--workers", "100000"], "workers: at most 1024"),
    (["--dask", "not an address"], "is not a scheduler address"),
    (["--study", ""], "--study: an empty name"),
    (["--storage", ""], "storage: an empty URL"),
])
def test_optimize_sizes_and_names_are_checked_before_a_study_is_created(args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    base = ["optimize", "--function", "synthetic", "--population", "4", "--generations", "1", "--storage", str(tmp_path / "o.db")]
    result = runner.invoke(app, [*base, *args])
    assert result.exit_code == 2 and message in result.stderr and "Traceback" not in result.stderr
    assert result.stderr.count("\n") == 1
    assert not (tmp_path / "pawjump.db").exists()
    if (tmp_path / "o.db").exists():
        import optuna
        assert optuna.get_all_study_names(f"sqlite:///{tmp_path / 'o.db'}") == []


@pytest.mark.parametrize("kwargs,message", [({"folds": 1}, "--folds: must be an integer in [2, 100]"),
                                            ({"sobol_n": 1073741824}, "--sobol-n: must be a power of two in [16, 65536]"),
                                            ({"sobol_n": 100}, "--sobol-n"), ({"gp_max_points": 10**9}, "--gp-max-points")])
def test_analysis_sizes_are_checked_first(kwargs, message):
    from pawjump.analysis.errors import AnalysisError, check_sizes

    with pytest.raises(AnalysisError) as info:
        check_sizes(**kwargs)
    assert str(info.value).startswith(message)


# ----------------------------------------------------------------------------- 8. names shown as written

def test_a_robot_named_in_markup_prints_as_written(tmp_path):
    from importlib import resources

    text = resources.files("pawjump.robots").joinpath("paw.toml").read_text()
    path = tmp_path / "m.toml"
    path.write_text("\n".join('name = "[/x] :smile: [bold]b"' if line.startswith("name = ") else line
                              for line in text.splitlines()))
    result = runner.invoke(app, ["robot", "--robot", str(path)])
    assert result.exit_code == 0 and "[/x] :smile: [bold]b robot values" in result.stdout


def test_animate_keeps_a_dash_name_a_file_name(tmp_path, monkeypatch):
    import numpy as np

    from pawjump.viz.animate import write_video

    monkeypatch.chdir(tmp_path)
    frames = (np.zeros((16, 16, 3), dtype=np.uint8) for _ in range(3))
    assert write_video(frames, Path("-evil.mp4"), 10.0, 3) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["-evil.mp4"]
    frames = (np.zeros((16, 16, 3), dtype=np.uint8) for _ in range(3))
    assert write_video(frames, Path("[/x].gif"), 10.0, 3) == 3
    assert (tmp_path / "[/x].gif").stat().st_size > 0


# ------------------------------------------------------------------------------ 5. keys where they belong

def _paw_sections():
    import copy
    from importlib import resources

    from pawjump.robot import tomlfile

    return copy.deepcopy(tomlfile.loads(resources.files("pawjump.robots").joinpath("paw.toml").read_text()))


def test_a_key_given_twice_or_misplaced_is_refused():
    from pawjump.robot.spec import RobotSpecError, robot_from_mapping

    twice = _paw_sections()
    twice["leg"]["body_mass_kg"] = 3.0        # used to override [body] silently
    with pytest.raises(RobotSpecError, match=r"^body_mass_kg: given twice \(under \[body\] and under \[leg\]\)"):
        robot_from_mapping(twice)
    moved = _paw_sections()
    moved["leg"]["body_mass_kg"] = moved["body"].pop("body_mass_kg")
    with pytest.raises(RobotSpecError, match=r"^body_mass_kg: belongs under \[body\], found under \[leg\]"):
        robot_from_mapping(moved)
    typo = _paw_sections()
    typo["leg"]["wheel_mas_kg"] = 0.1
    with pytest.raises(RobotSpecError, match=r"^unknown robot field 'wheel_mas_kg' under \[leg\]; did you mean 'wheel_mass_kg'"):
        robot_from_mapping(typo)


def test_flat_mappings_and_own_sections_still_load():
    import dataclasses

    from pawjump.robot.spec import default_robot, robot_from_mapping

    assert robot_from_mapping(dataclasses.asdict(default_robot())) == default_robot()   # a stored spec
    own = _paw_sections()
    own["mine"] = {"friction": own["contact"].pop("friction")}
    assert robot_from_mapping(own) == default_robot()


# -------------------------------------------------------------------- 2. every writer: atomic, folders guarded

def test_atomic_path_renames_on_success_and_leaves_the_old_file_on_failure(tmp_path):
    from pawjump.files import atomic_path, write_text

    target = tmp_path / "a.csv"
    write_text(target, "old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            assert tmp.parent == tmp_path and tmp.suffix == ".csv" and tmp.name.startswith(".a.")
            tmp.write_text("half")
            raise RuntimeError("the disk filled")
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.csv"]
    write_text(target, "new")
    assert target.read_text() == "new" and [p.name for p in tmp_path.iterdir()] == ["a.csv"]


def test_a_figure_that_fails_to_save_leaves_the_old_one(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    from pawjump.viz.captions import new_figure, save_figure, set_caption

    fig, ax = new_figure()
    ax.plot([0, 1], [0, 1])
    set_caption(fig, "a line")
    target = tmp_path / "f.png"
    save_figure(fig, target)
    before = target.read_bytes()

    def full_disk(self, fname, *args, **kwargs):
        Path(fname).write_bytes(b"\x89PNG half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Figure, "savefig", full_disk)
    with pytest.raises(OSError):
        save_figure(fig, target)
    assert target.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["f.png"]


@pytest.mark.parametrize("command,marker", [
    (["report", "--storage", "missing.db", "--study", "s"], "index.html"),
    (["pi-sweep", "--vary", "k", "--grid", "oat", "--workers", "1"], "summary.json"),
])
def test_report_and_pi_sweep_refuse_a_folder_of_other_files(command, marker, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "README.md").write_text("keep")
    refused = runner.invoke(app, [*command, "--out", "mine"])
    assert refused.exit_code == 2 and "is not empty" in refused.stderr and "--force" in refused.stderr
    empty = runner.invoke(app, [*command, "--out", ""])
    assert empty.exit_code == 2 and "--out: an empty name" in empty.stderr
    (tmp_path / "earlier").mkdir()
    (tmp_path / "earlier" / marker).write_text("{}")   # an earlier run's folder: written again without --force
    again = runner.invoke(app, [*command, "--out", "earlier"])
    assert "is not empty" not in again.stderr
    assert (tmp_path / "mine" / "README.md").read_text() == "keep"


def test_export_mjcf_writes_again_into_its_own_earlier_export(tmp_path):
    out = tmp_path / "mj"
    assert runner.invoke(app, ["export-mjcf", "--out", str(out)]).exit_code == 0
    again = runner.invoke(app, ["export-mjcf", "--out", str(out)])
    assert again.exit_code == 0, again.stderr


def test_a_bound_outside_the_parameters_range_is_refused():
    from pawjump.optimize import default_space
    from pawjump.optimize.space import OptimizeError
    from pawjump.parameters import wide_bounds

    with pytest.raises(OptimizeError, match=r"^bound t_w: 0:100 s is outside t_w's allowed range \[0, 5\] s"):
        default_space().with_bounds({"t_w": (0.0, 100.0)})
    assert default_space().with_bounds(wide_bounds()).names == default_space().names   # 'wide' is inside
