"""Counts behind docs/architecture.md: modules per package, imports that point up a layer, import cycles.

    python scripts/architecture.py            # the table
    python scripts/architecture.py --json     # one JSON object (what tests/test_architecture.py reads)

An import is read from the source (``ast``), at module level and inside functions alike: a lazy import
still ties two layers. ``LAYERS`` is the house plan, lowest first; a package may import from a lower
layer only, never from its own layer's peers or from above. Exit status 1 when an import points up or
a cycle exists.
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "src" / "pawjump"

LAYERS: list[tuple[str, ...]] = [
    ("parameters", "files"),     # the thesis jump's 8 parameters and their bounds | atomic file writes: leaves
    ("robot",),                  # RobotSpec, sources, design scaling, TOML, bundled robots
    ("plant",),                  # MuJoCo model, drivetrain, tyre, control, numba time loop, trace
    ("behaviours", "metrics"),   # profiles, registry, presets | measurements on a trace
    ("runs",),                   # everything that starts a simulation
    ("study", "viz"),            # the store | figures, animation, viewer, MJCF export
    ("simple",),                 # the 2-DOF model (validated against runs)
    ("optimize", "analysis"),    # optimizers and their studies | chapter-6 analyses
    ("cli",),                    # parsing, preflight, printing
]
LAYER_OF = {name: i for i, names in enumerate(LAYERS) for name in names}
DATA_PACKAGES = {"robots"}      # the bundled robot TOML files: no code


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE_DIR.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """pawjump modules this file imports (``from pawjump.x import y`` counts y when y is a module)."""
    me = module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name in known)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            for alias in node.names:
                candidate = f"{base}.{alias.name}"
                found.add(candidate if candidate in known else base)
    return {m for m in found if m in known and m != me}


def unit_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def measure() -> dict:
    files = sorted(PACKAGE_DIR.rglob("*.py"))
    known = {module_name(f) for f in files}
    graph = {module_name(f): imported_modules(f, known) for f in files}
    modules_per_package: dict[str, int] = {}
    for f in files:
        if f.name == "__init__.py":
            continue
        unit = unit_of(module_name(f))
        key = unit if f.parent != PACKAGE_DIR else "(top level)"
        modules_per_package[key] = modules_per_package.get(key, 0) + 1
    upward, unplaced = [], set()
    for source, targets in graph.items():
        a = unit_of(source)
        if a is None:                      # pawjump/__init__.py: the facade may re-export any layer
            continue
        for target in targets:
            b = unit_of(target)
            if b is None or b == a:
                continue
            for unit in (a, b):
                if unit not in LAYER_OF and unit not in DATA_PACKAGES:
                    unplaced.add(unit)
            if a in LAYER_OF and b in LAYER_OF and LAYER_OF[b] >= LAYER_OF[a]:
                upward.append(f"{source} -> {target}")
    unit_graph: dict[str, set[str]] = {}
    for source, targets in graph.items():
        a = unit_of(source)
        if a is None:
            continue
        unit_graph.setdefault(a, set()).update(u for u in map(unit_of, targets) if u and u != a)
    return {
        "top_level_modules": modules_per_package.get("(top level)", 0),
        "packages": sorted(u for u in LAYER_OF if (PACKAGE_DIR / u / "__init__.py").exists()),
        "modules_per_package": dict(sorted(modules_per_package.items())),
        "imports": sum(len(t) for t in graph.values()),
        "upward_imports": sorted(upward),
        "unplaced_units": sorted(unplaced),
        "module_cycles": cycles(graph),
        "package_cycles": cycles(unit_graph),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    counts = measure()
    if args.json:
        print(json.dumps(counts, indent=2))
    else:
        print(f"{'package':<14}{'modules':>8}")
        for name, n in counts["modules_per_package"].items():
            print(f"{name:<14}{n:>8}")
        print(f"imports between pawjump modules: {counts['imports']}")
        print(f"imports that point up a layer:   {len(counts['upward_imports'])}")
        for line in counts["upward_imports"]:
            print(f"  {line}")
        print(f"module cycles: {len(counts['module_cycles'])}, package cycles: {len(counts['package_cycles'])}")
        for unit in counts["unplaced_units"]:
            print(f"  not in LAYERS: {unit}")
    bad = counts["upward_imports"] or counts["module_cycles"] or counts["package_cycles"] or counts["unplaced_units"]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
