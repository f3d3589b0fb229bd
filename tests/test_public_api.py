"""The public API (issue 22 item 5): the entry points of simulation, optimization and analysis are typed,
documented and lazy; the examples use nothing else; py.typed ships with the wheel."""

import ast
import inspect
import subprocess
import sys
import tomllib
import typing
from pathlib import Path

import pytest

import pawjump
import pawjump.analysis
import pawjump.optimize

ROOT = Path(__file__).resolve().parents[1]
PUBLIC_MODULES = {"pawjump": pawjump, "pawjump.optimize": pawjump.optimize, "pawjump.analysis": pawjump.analysis}
ENTRY_POINTS = [pawjump.simulate, pawjump.optimize.optimize_jump, pawjump.analysis.study_response_surface,
                pawjump.analysis.one_at_a_time, pawjump.analysis.load_study]


def test_every_name_in_all_resolves():
    for module in PUBLIC_MODULES.values():
        for name in module.__all__:
            assert getattr(module, name) is not None, f"{module.__name__}.{name}"


def test_top_level_aliases_are_the_subpackage_entry_points():
    assert pawjump.optimize_jump is pawjump.optimize.optimize_jump
    assert pawjump.study_response_surface is pawjump.analysis.study_response_surface
    assert pawjump.one_at_a_time is pawjump.analysis.one_at_a_time


@pytest.mark.parametrize("fn", ENTRY_POINTS, ids=lambda f: f.__name__)
def test_entry_points_are_typed_and_documented(fn):
    signature = inspect.signature(fn)
    hints = typing.get_type_hints(fn)
    for name in signature.parameters:
        assert name in hints, f"{fn.__name__}({name}) has no annotation"
    assert "return" in hints, f"{fn.__name__} has no return annotation"
    doc = inspect.getdoc(fn) or ""
    assert len(doc.splitlines()) >= 3, f"{fn.__name__}'s docstring is one line"


def test_optimize_jump_docstring_names_every_argument():
    doc = pawjump.optimize.optimize_jump.__doc__
    for name in inspect.signature(pawjump.optimize.optimize_jump).parameters:
        assert f"        {name}: " in doc, name


def test_the_subpackages_load_on_first_use():
    code = ("import sys, pawjump; assert 'pawjump.analysis' not in sys.modules; "
            "print(pawjump.analysis.study_response_surface.__name__, pawjump.optimize.optimize_jump.__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["study_response_surface", "optimize_jump"]


def test_import_pawjump_loads_no_mujoco_numba_or_optuna():
    code = ("import sys, pawjump, pawjump.optimize; "
            "print(*sorted(m for m in ('mujoco', 'numba', 'optuna') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_py_typed_is_shipped():
    assert (ROOT / "src" / "pawjump" / "py.typed").is_file()
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "py.typed" in config["tool"]["setuptools"]["package-data"]["pawjump"]


def _pawjump_uses(tree: ast.AST) -> tuple[set[str], set[tuple[str, str]]]:
    """(modules imported from pawjump, (public module, attribute) read on it) in one example."""
    imported, used = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {a.name for a in node.names if a.name.startswith("pawjump")}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("pawjump"):
            imported.add(node.module)
            used |= {(node.module, a.name) for a in node.names}
        elif isinstance(node, ast.Attribute):
            chain = ast.unparse(node.value)
            if chain in PUBLIC_MODULES:
                used.add((chain, node.attr))
    return imported, used


@pytest.mark.parametrize("script", sorted(p.name for p in (ROOT / "examples").glob("*.py")))
def test_examples_use_only_the_public_api(script):
    imported, used = _pawjump_uses(ast.parse((ROOT / "examples" / script).read_text()))
    assert imported and imported <= set(PUBLIC_MODULES), f"{script} imports {sorted(imported - set(PUBLIC_MODULES))}"
    subpackages = {name.rpartition(".")[2] for name in PUBLIC_MODULES if "." in name}
    for module, name in used:
        if module == "pawjump" and name in subpackages:
            continue
        assert name in PUBLIC_MODULES[module].__all__, f"{script} uses {module}.{name}, not in its __all__"


def test_api_page_documents_optimization_and_analysis():
    text = (ROOT / "docs" / "api.md").read_text()
    assert "## Optimization\n" in text and "## Analysis\n" in text
    assert "::: pawjump.optimize.api\n    options:\n      members: [optimize_jump, OptimizationResult]" in text
    assert "members: [study_response_surface," in text and "members: [one_at_a_time," in text


def test_optimize_jump_refuses_bad_settings_naming_them():
    with pytest.raises(pawjump.optimize.OptimizeError, match="evaluations: must be a positive integer, got 0"):
        pawjump.optimize.optimize_jump(evaluations=0)
    with pytest.raises(pawjump.optimize.OptimizeError, match="bounds: expected a mapping"):
        pawjump.optimize.optimize_jump(bounds="narrow")
    with pytest.raises(pawjump.optimize.OptimizeError, match="t_w's allowed range"):
        pawjump.optimize.optimize_jump(bounds={"t_w": (0.0, 100.0)}, evaluations=1)


def test_optimize_jump_then_the_study_response_surface(tmp_path):
    """A small CMA-ES run on the robot that jumps, stored, then read back by the analysis entry point."""
    url = f"sqlite:///{tmp_path / 'api.db'}"
    best = pawjump.optimize.optimize_jump(optimizer="cmaes", evaluations=8, population=4, seed=1,
                                          robot="paw-light-drive", storage=url, study="api")
    assert best.evaluations == 8 and best.stop_reasons == {"evaluations": 8}
    assert best.best_height_m > 0.05 and best.robot == "PAW-light-drive" and best.storage == url
    assert set(best.best_params) == set(pawjump.PARAMETER_NAMES)
    data, rsm = pawjump.analysis.study_response_surface(url, "api", ["omega2", "t_w"])
    assert data.n_total == 8 and rsm.n == len(data.y) >= 7
    with pytest.raises(pawjump.optimize.StoreError, match="already exists"):
        pawjump.optimize.optimize_jump(optimizer="cmaes", evaluations=8, population=4, seed=1,
                                       robot="paw-light-drive", storage=url, study="api")


def test_optimize_jump_says_when_every_evaluation_scored_the_same():
    best = pawjump.optimize.optimize_jump(generations=1, population=3)   # the bundled PAW's thesis GA start
    assert best.storage is None and best.study == "paw-ga-seed0"
    assert best.best_height_m == 0.0 and "scored the same" in best.warnings[0]
