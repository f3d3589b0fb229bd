"""The docs build with warnings as errors, their examples run, and the docstrings say what they claim."""

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import pawjump
from pawjump.parameters import JUMP_PARAMETERS

ROOT = Path(__file__).resolve().parents[1]


def _env() -> dict[str, str]:
    env = {**os.environ, "MPLBACKEND": "Agg", "NO_MKDOCS_2_WARNING": "1"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def test_mkdocs_build_strict(tmp_path):
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                         cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "pawjump.runs.jump.simulate" in api and "pawjump.runs.jump.JumpResult" in api


def _documented_members():
    text = (ROOT / "docs" / "api.md").read_text()
    for module, members in re.findall(r"::: (pawjump[\w.]*)\n    options:\n      members: \[([^\]]*)\]", text):
        for name in (m.strip() for m in members.split(",")):
            yield module, name


@pytest.mark.parametrize("module,name", list(_documented_members()))
def test_every_documented_member_has_a_docstring(module, name):
    obj = getattr(importlib.import_module(module), name)
    if isinstance(obj, (tuple, dict)):   # module constants are documented by the module's own text
        return
    doc = (obj.__doc__ or "").strip()
    assert doc and not doc.startswith(f"{name}("), f"{module}.{name} has no docstring of its own"


def test_simulate_docstring_gives_each_parameter_its_unit_and_table_5_4_bounds():
    doc = pawjump.simulate.__doc__
    rows = dict(re.findall(r"\| `(\w+)` \| ([^|]+\|[^|]+)\|", doc))
    assert set(rows) == {p.name for p in JUMP_PARAMETERS}
    for p in JUMP_PARAMETERS:
        unit, bounds = (c.strip() for c in rows[p.name].split("|"))
        assert unit == p.unit
        assert bounds == f"{p.lower:g} to {p.upper:g}"
    assert pawjump.JumpResult.__doc__ and "jump_height_m" in pawjump.JumpResult.__doc__


EXAMPLES = [
    ("simulate_and_plot.py", ["--out", "{tmp}"], "wrote"),
    ("optimize_and_analyze.py", ["--evaluations", "10", "--population", "5", "--out", "{tmp}"], "best of 10 jumps"),
    ("custom_robot.py", ["--out", "{tmp}"], "a bad value is refused: leg_stiffness_n_m"),
    ("real_step.py", ["--height", "0.05", "--distance", "1.5"], "cleared = True"),
]
# Each example shows jumps that take off: how many "clears N mm" lines it prints, every N above 0.
JUMPS_SHOWN = {"simulate_and_plot.py": 3, "custom_robot.py": 2, "optimize_and_analyze.py": 0, "real_step.py": 0}


def test_examples_folder_is_the_list_tested():
    assert sorted(p.name for p in (ROOT / "examples").glob("*.py")) == sorted(e[0] for e in EXAMPLES)


@pytest.mark.parametrize("script,args,expected", EXAMPLES, ids=[e[0] for e in EXAMPLES])
def test_example_runs(tmp_path, script, args, expected):
    argv = [a.format(tmp=tmp_path) for a in args]
    out = subprocess.run([sys.executable, str(ROOT / "examples" / script), *argv], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert expected in out.stdout, out.stdout
    heights_mm = [float(h) for h in re.findall(r"clears\s+([\d.]+) mm", out.stdout)]
    assert len(heights_mm) == JUMPS_SHOWN[script] and all(h > 0 for h in heights_mm), out.stdout
    assert "no takeoff" not in out.stdout, out.stdout
    best = re.search(r"best of \d+ jumps on [\w-]+: ([\d.]+) mm", out.stdout)
    assert (best is not None and float(best.group(1)) > 0) == (script == "optimize_and_analyze.py"), out.stdout


def test_license_and_citation():
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert citation["cff-version"] == "1.2.0" and citation["version"] == pawjump.__version__
    thesis = next(r for r in citation["references"] if r["type"] == "thesis")
    assert thesis["title"] == "Jumping Behaviour for a Wheeled Quadruped Robot: Analysis and Experiments"
    assert thesis["authors"][0]["family-names"] == "Harmat" and thesis["year"] == 2008
    assert "## [Unreleased]" in (ROOT / "CHANGELOG.md").read_text()


def test_cli_reference_is_generated_from_the_app():
    """docs' cli.md is written by the mkdocs hook from the Typer app: every command and option is there."""
    import typer

    from pawjump.cli import app
    from pawjump.cli.reference import markdown

    page = markdown()
    root = typer.main.get_command(app)
    ctx = root.context_class(root, info_name="pawjump")
    for name in root.list_commands(ctx):
        cmd = root.get_command(ctx, name)
        names = [f"{name} {sub}" for sub in cmd.list_commands(ctx)] if hasattr(cmd, "list_commands") else [name]
        for full in names:
            assert f"## pawjump {full}\n" in page, full
    assert "`--preset <str>`" in page and "paw-step70" in page
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    assert "scripts/mkdocs_cli_reference.py" in config["hooks"]
    assert {"Command line reference": "cli.md"} in config["nav"] and {"Getting started": "getting-started.md"} in config["nav"]
    assert not (ROOT / "docs" / "cli.md").exists()   # generated at each build, never a copy
