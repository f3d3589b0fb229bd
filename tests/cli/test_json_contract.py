"""The one output contract of --json (issue 22 item 7): each command prints one compact JSON object on one
line of stdout, with exactly the keys its schema documents (docs/cli-json.md), each of its documented type;
human text goes to stderr."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import pytest
import typer
import yaml
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.cli.contract import JSON_ONLY, SCHEMAS, markdown, shaped, undocumented
from pawjump.study.tables import read_provenance

ROOT = Path(__file__).resolve().parents[2]
_TYPES = {"number": (int, float), "integer": (int,), "string": (str,), "boolean": (bool,), "object": (dict,),
          "array": (list,), "null": (type(None),)}


def _is(value, kind: str) -> bool:
    for name in kind.split("|"):
        if isinstance(value, bool) and name in ("number", "integer"):
            continue
        if isinstance(value, _TYPES[name]):
            return True
    return False


def _invoke(args: list[str], cwd: Path):
    """Run the command in ``cwd`` (the files it writes land there); returns (result, cwd)."""
    with contextlib.chdir(cwd):
        return CliRunner().invoke(app, args, catch_exceptions=False), cwd


def _check(command: str, result) -> dict:
    assert result.exit_code == 0, result.stderr[-2000:]
    lines = result.stdout.splitlines()
    assert len(lines) == 1, f"{command}: {len(lines)} lines on stdout:\n{result.stdout[:2000]}"
    obj = json.loads(lines[0])
    assert isinstance(obj, dict)
    assert lines[0] == json.dumps(obj, separators=(",", ":")), f"{command}: not compact"
    schema = SCHEMAS[command]
    assert list(obj) == list(schema), (f"{command}: missing {sorted(set(schema) - set(obj))}, "
                                       f"undocumented {sorted(set(obj) - set(schema))}")
    for key, (kind, _, _) in schema.items():
        assert _is(obj[key], kind), f"{command}.{key}: {obj[key]!r} is not {kind}"
    return obj


CASES = [
    ("simulate", ["simulate", "--json"]),
    ("simulate", ["simulate", "--preset", "paw-step70", "--json"]),
    ("simulate", ["simulate", "--preset", "physical-wide", "--obstacle-height", "0.03", "--json"]),
    ("simulate", ["simulate", "--preset", "paw-stairs60", "--json"]),
    ("standup", ["standup", "--json"]),
    ("standing-jump", ["standing-jump", "--json"]),
    ("sensitivity", ["sensitivity", "--vary", "omega2=90,100", "--preset", "physical-wide", "--json"]),
    ("simple", ["simple", "--json"]),
    ("robot", ["robot", "--json"]),
    ("robot", ["robot", "--robot", "paw-light-drive", "--json"]),
    ("identify-belt", ["identify-belt", "--json"]),
    ("robustness", ["robustness", "--samples", "2", "--json"]),
    ("analyze battery", ["analyze", "battery", "--voltages", "37,38", "--json"]),
    ("analyze energy-books", ["analyze", "energy-books"]),
    ("animate", ["animate", "--preset", "physical-wide", "--out", "a.gif", "--fps", "5", "--renderer", "matplotlib",
                 "--json"]),
    ("export-mjcf", ["export-mjcf", "--out", "mjcf", "--json"]),
    ("pi-sweep", ["pi-sweep", "--vary", "d_e", "--grid", "oat", "--out", "sweep", "--no-figures", "--workers", "1",
                  "--json"]),
    ("step-search", ["step-search", "--population", "2", "--generations", "1", "--duration", "1.2"]),
    ("calibrate", ["calibrate", "--targets", "thesis", "--evaluations", "2", "--population", "2", "--copies", "0",
                   "--workers", "0", "--out", "cal.toml", "--storage", "cal.db", "--json"]),
]


@pytest.mark.parametrize("command,args", CASES, ids=[" ".join(a[:3]) for _, a in CASES])
def test_json_is_one_compact_line_with_every_documented_key(tmp_path, command, args):
    result, _ = _invoke(args, tmp_path)
    _check(command, result)


def test_simulate_json_with_files_sends_the_wrote_lines_to_stderr_and_the_trace_carries_provenance(tmp_path):
    result, cwd = _invoke(["simulate", "--preset", "physical-wide", "--trace", "t.parquet", "--plot", "figs",
                           "--json"], tmp_path)
    obj = _check("simulate", result)
    assert obj["trace"] == "t.parquet" and len(obj["figures"]) == 6 and obj["jump_height_m"] > 0
    assert "wrote figs/hip_angles.png" in result.stderr
    provenance = read_provenance(cwd / "t.parquet")
    assert provenance["robot_name"] == "PAW" and provenance["preset"] == "physical-wide"
    assert provenance["params"] == obj["params"] and provenance["engine"] == "mujoco"


def test_simulate_csv_trace_has_a_provenance_comment_line(tmp_path):
    result, cwd = _invoke(["simulate", "--preset", "manual", "--set", "omega2=90", "--trace", "t.csv", "--json"],
                          tmp_path)
    obj = _check("simulate", result)
    assert obj["figures"] is None and obj["note"] is None or isinstance(obj["note"], str)
    first = (cwd / "t.csv").read_text().splitlines()[0]
    assert first.startswith("# pawjump_provenance: ")
    assert read_provenance(cwd / "t.csv")["preset"] == "manual with --set"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A synthetic study (fast): 60 trials of CMA-ES on the bowl."""
    folder = tmp_path_factory.mktemp("study")
    url = f"sqlite:///{folder / 's.db'}"
    result = CliRunner().invoke(app, ["optimize", "--function", "synthetic", "--optimizer", "cmaes",
                                      "--evaluations", "60", "--population", "10", "--workers", "0", "--storage",
                                      url, "--study", "syn", "--plot", str(folder / "conv"), "--json"])
    return url, result


def test_optimize_json(study):
    _, result = study
    obj = _check("optimize", result)
    assert obj["evaluations"] == 60 and len(obj["plot"]) == 2 and obj["best_design"] is None
    assert "wrote" in result.stderr and "wrote" not in result.stdout


@pytest.mark.parametrize("command,extra", [("analyze rsm", []),
                                           ("analyze surrogate", ["--sobol-n", "64", "--models", "quadratic"])])
def test_analyze_json(tmp_path, study, command, extra):
    url, _ = study
    result, _ = _invoke([*command.split(), "--storage", url, "--study", "syn", "--params", "omega2,t_w", *extra,
                         "--json"], tmp_path)
    obj = _check(command, result)
    for warning in obj["warnings"]:   # human text beside the object goes to stderr
        assert f"warning: {warning}" in result.stderr


def test_export_trials_json_and_the_table_carries_the_study_provenance(tmp_path, study):
    url, _ = study
    result, cwd = _invoke(["export-trials", "--storage", url, "--study", "syn", "--out", "trials.parquet", "--json"],
                          tmp_path)
    obj = _check("export-trials", result)
    assert obj["trials"] == 60 and obj["robot"] is None   # a synthetic study records no robot
    assert "wrote trials.parquet (60 trials)" in result.stderr
    provenance = read_provenance(cwd / "trials.parquet")
    assert provenance["study"] == "syn" and "robot_spec" not in provenance and provenance["pawjump_version"]


def test_report_json(tmp_path, study):
    url, _ = study
    result, _ = _invoke(["report", "--storage", url, "--study", "syn", "--out", "rep", "--no-best-jump",
                         "--no-animation", "--sobol-n", "64", "--gp-max-points", "50", "--json"], tmp_path)
    obj = _check("report", result)
    assert obj["index"] == "rep/index.html" and "Convergence" in obj["sections"]
    assert "wrote rep/index.html" in result.stderr


def _json_commands() -> list[str]:
    root = typer.main.get_command(app)
    ctx = root.context_class(root, info_name="pawjump")
    found = []
    for name in root.list_commands(ctx):
        cmd = root.get_command(ctx, name)
        subs = [(f"{name} {s}", cmd.get_command(ctx, s)) for s in cmd.list_commands(ctx)] \
            if hasattr(cmd, "list_commands") else [(name, cmd)]
        found += [full for full, c in subs if any("--json" in p.opts for p in c.params)]
    return found


def test_every_command_with_json_has_a_schema_and_a_test():
    assert sorted([*_json_commands(), *JSON_ONLY]) == sorted(SCHEMAS)
    tested = {c for c, _ in CASES} | {"optimize", "analyze rsm", "analyze surrogate", "export-trials", "report"}
    assert tested == set(SCHEMAS)


def test_shaped_fills_absent_keys_with_null_and_keeps_an_undocumented_one():
    out = shaped("standup", {"failed": False, "extra_m": 1.0})
    assert list(out)[:len(SCHEMAS["standup"])] == list(SCHEMAS["standup"]) and out["failure_reason"] is None
    assert out["extra_m"] == 1.0 and undocumented("standup", out) == ["extra_m"]


def test_the_schema_page_is_generated_and_in_the_nav():
    assert (ROOT / "docs" / "cli-json.md").read_text() == markdown(), \
        "docs/cli-json.md is stale: python -m pawjump.cli.contract > docs/cli-json.md"
    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    assert {"JSON output (--json)": "cli-json.md"} in nav


@pytest.mark.parametrize("key,unit", [("takeoff_velocity_m_s", "m/s"), ("max_rear_wheel_speed_rad_s", "rad/s"),
                                      ("peak_hip_torque_nm", "N m"), ("k_belt_nm_rad", "N m/rad"),
                                      ("max_landing_impact_n", "N"), ("sobol_n", ""), ("failed", "")])
def test_units_come_from_the_key_names(key, unit):
    units = {k: u for schema in SCHEMAS.values() for k, (_, u, _) in schema.items()}
    assert units[key] == unit
