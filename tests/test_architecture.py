"""The house plan of docs/architecture.md holds: imports point down the layers, no cycle, a short top level."""

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "architecture.py"


def _counts():
    spec = importlib.util.spec_from_file_location("architecture", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.measure()


def test_no_import_points_up_a_layer_and_there_is_no_cycle():
    counts = _counts()
    assert counts["upward_imports"] == []
    assert counts["module_cycles"] == [] and counts["package_cycles"] == []
    assert counts["unplaced_units"] == []


def test_the_top_level_is_a_facade_over_the_packages():
    counts = _counts()
    assert counts["top_level_modules"] <= 12
    assert len(counts["packages"]) >= 8


def test_an_upward_import_is_reported(tmp_path, monkeypatch):
    """The checker itself: a plant module importing a run is caught."""
    spec = importlib.util.spec_from_file_location("architecture", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    pkg = tmp_path / "pawjump"
    for sub in ("plant", "runs"):
        (pkg / sub).mkdir(parents=True)
        (pkg / sub / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "runs" / "jump.py").write_text("from pawjump.plant import kernel\n")
    (pkg / "plant" / "kernel.py").write_text("from pawjump.runs.jump import simulate\n")
    monkeypatch.setattr(module, "PACKAGE_DIR", pkg)
    counts = module.measure()
    assert counts["upward_imports"] == ["pawjump.plant.kernel -> pawjump.runs.jump"]
    assert counts["module_cycles"] == [["pawjump.plant.kernel", "pawjump.runs.jump"]]
