"""numba's ``njit`` with an on-disk cache that follows the whole package's sources.

numba keys a cached kernel on its own source file only: after an edit to a function it calls in another
module (a drivetrain law, the stop rule, the tyre law), the stale machine code would load and run
silently. Every pawjump kernel's cache stamp here is the modification times and sizes of the kernels'
sources: every module that compiles a kernel (imports ``njit`` from here) and every pawjump module those
import, transitively (a kernel can only call or freeze into its code what its module imports). An edit
there recompiles (once); an edit elsewhere (the CLI, the optimizers, the analyses) does not, and an
unchanged install always loads. Import ``njit`` from here, not from numba, in every module of the package.
"""

from __future__ import annotations

import os
import re
from functools import lru_cache

from numba import njit
from numba.core import caching

__all__ = ["njit"]

_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))   # the pawjump package root


_PAWJUMP_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+pawjump((?:\.\w+)*)[ \t]+import[ \t]+(?:\(([^)]*)\)|([\w \t,]+))"
                             r"|import[ \t]+pawjump((?:\.\w+)*))", re.MULTILINE)
_KERNEL_MARK = "from pawjump.plant.jit import njit"


def _module_file(dotted: str) -> str | None:
    """The source file of pawjump module ``dotted`` ("" is the package itself), or None."""
    base = os.path.join(_PACKAGE, *dotted.split(".")) if dotted else _PACKAGE
    for candidate in (base + ".py", os.path.join(base, "__init__.py")):
        if os.path.isfile(candidate):
            return candidate
    return None


def _imported_files(source: str) -> set[str]:
    """The pawjump source files ``source`` imports (``from pawjump.a import b`` names a.py, or a/b.py
    where b is a module)."""
    found: set[str] = set()
    for from_module, grouped, names, plain in _PAWJUMP_IMPORT.findall(source):
        dotted = (from_module or plain).lstrip(".")
        path = _module_file(dotted)
        if path:
            found.add(path)
        for name in (grouped or names).replace(",", " ").split():
            sub = _module_file(f"{dotted}.{name}" if dotted else name)
            if sub:
                found.add(sub)
    return found


def kernel_sources() -> list[str]:
    """Every module that compiles a kernel and the pawjump modules it imports, transitively (sorted)."""
    every = [os.path.join(root, name) for root, _, files in os.walk(_PACKAGE) for name in files
             if name.endswith(".py")]
    texts = {path: open(path, encoding="utf-8").read() for path in every}
    todo = [path for path, text in texts.items() if _KERNEL_MARK in text] + [os.path.abspath(__file__)]
    seen: set[str] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo.extend(_imported_files(texts.get(path) or open(path, encoding="utf-8").read()) - seen)
    return sorted(seen)


@lru_cache(maxsize=1)
def package_stamp() -> tuple[float, int]:
    """(latest mtime, summed size) of the kernels' sources (`kernel_sources`)."""
    latest, total = 0.0, 0
    for path in kernel_sources():
        st = os.stat(path)
        latest, total = max(latest, st.st_mtime), total + st.st_size
    return latest, total


def _in_package(py_file: str) -> bool:
    return os.path.abspath(py_file).startswith(_PACKAGE + os.sep)


def _package_wide(base):
    class Locator(base):
        def get_source_stamp(self):
            return package_stamp()

        @classmethod
        def from_function(cls, py_func, py_file):
            return super().from_function(py_func, py_file) if _in_package(py_file) else None

    Locator.__name__ = f"Pawjump{base.__name__}"
    return Locator


_LOCATORS = [_package_wide(c) for c in (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator,
                                         caching.UserWideCacheLocator)]
for _locator in reversed(_LOCATORS):
    if not any(c.__name__ == _locator.__name__ for c in caching.CacheImpl._locator_classes):
        caching.CacheImpl._locator_classes.insert(0, _locator)
