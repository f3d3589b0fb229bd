"""numba's ``njit`` with an on-disk cache that follows the whole package's sources.

numba keys a cached kernel on its own source file only: after an edit to a function it calls in another
module (a drivetrain law, the stop rule, the tyre law), the stale machine code would load and run
silently. Every pawjump kernel's cache stamp here is the modification times and sizes of the kernels'
sources: every module that compiles a kernel (imports ``njit`` from here) and every pawjump module those
import, transitively (a kernel can only call or freeze into its code what its module imports). An edit
there recompiles (once); an edit elsewhere (the CLI, the optimizers, the analyses) does not, and an
unchanged install always loads. Import ``njit`` from here, not from numba, in every module of the package.

Two start-up measures (issue 25, docs/benchmarks.md "Cold start"): a cached pawjump kernel loads with
numba's runtime initialised, not its whole target refreshed (only compiling needs the registries, and
numba's compiler refreshes before it compiles), and numba's import-time "is there a BLAS?" is answered
from the file system instead of by importing ``scipy.linalg``. Where a numba release lacks the internals
used, numba's own behaviour is kept.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import os
import re
import sys
from functools import lru_cache

from numba import njit
from numba.core import caching
from numba.core.runtime import rtsys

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


def _cython_blas_on_disk() -> bool:
    """Whether SciPy ships ``scipy.linalg.cython_blas``, asked of the file system: importing it to find out
    loads all of ``scipy.linalg`` (~0.35 s of a cold ``pawjump simulate``)."""
    scipy_spec = importlib.util.find_spec("scipy")
    for folder in (scipy_spec.submodule_search_locations or []) if scipy_spec else []:
        linalg = os.path.join(folder, "linalg")
        if os.path.isdir(linalg) and any(name.startswith("cython_blas.") for name in os.listdir(linalg)):
            return True
    return False


def _ensure_blas_from_disk(numba_linalg):
    """numba's ``ensure_blas`` with the same outcome (ImportError without SciPy's cython BLAS, then the
    Fortran integer width check) but without importing ``scipy.linalg``: numba imports it only to ask.
    numba's C helpers import ``scipy.linalg.cython_blas`` themselves when a kernel first calls BLAS."""
    def ensure_blas() -> None:
        if not _cython_blas_on_disk():
            raise ImportError("scipy 0.16+ is required for linear algebra")
        int_width_check = getattr(numba_linalg, "_check_lapack_int_width", None)   # numba >= 0.68
        if int_width_check is not None:
            int_width_check()
    return ensure_blas


class _PatchNumbaLinalgOnImport(importlib.abc.MetaPathFinder):
    """Replaces ``numba.np.linalg.ensure_blas`` when numba imports that module. numba imports it
    (through ``numba.np.arraymath``, which asks for BLAS at import) whenever a cached kernel's
    environment names an array function, so the question must be answered before anything calls it."""

    def find_spec(self, name, path, target=None):
        if name != "numba.np.linalg":
            return None
        sys.meta_path.remove(self)
        try:
            spec = importlib.util.find_spec(name)
        finally:
            sys.meta_path.insert(0, self)
        if spec is None or spec.loader is None:
            return spec
        numba_exec = spec.loader.exec_module

        def exec_module(module):
            numba_exec(module)
            module.ensure_blas = _ensure_blas_from_disk(module)
            if self in sys.meta_path:
                sys.meta_path.remove(self)
        spec.loader.exec_module = exec_module
        return spec


if "numba.np.linalg" in sys.modules:
    sys.modules["numba.np.linalg"].ensure_blas = _ensure_blas_from_disk(sys.modules["numba.np.linalg"])
elif not any(isinstance(f, _PatchNumbaLinalgOnImport) for f in sys.meta_path):
    sys.meta_path.insert(0, _PatchNumbaLinalgOnImport())

_LOCATORS = [_package_wide(c) for c in (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator,
                                         caching.UserWideCacheLocator)]
for _locator in reversed(_LOCATORS):
    if not any(c.__name__ == _locator.__name__ for c in caching.CacheImpl._locator_classes):
        caching.CacheImpl._locator_classes.insert(0, _locator)


def _load_pawjump_kernel(self, sig, target_context):
    """``Cache.load_overload`` for pawjump's kernels: numba refreshes its whole target before loading a
    cached function (every typing and lowering registry: ~0.4 s of a cold ``pawjump simulate``), which
    only compiling needs, and numba's compiler refreshes by itself before it compiles. Loading machine
    code needs the runtime's symbols (NRT) only, so those are what is initialised here."""
    if not isinstance(self._impl.locator, _PAWJUMP_LOCATORS):
        return caching.Cache._numba_load_overload(self, sig, target_context)
    rtsys.initialize(target_context)
    with self._guard_against_spurious_io_errors():
        return self._load_overload(sig, target_context)


_PAWJUMP_LOCATORS = tuple(c for c in caching.CacheImpl._locator_classes if c.__name__.startswith("Pawjump"))
_NUMBA_HAS_LOAD_PARTS = all(hasattr(caching.Cache, name) for name in ("_load_overload", "_guard_against_spurious_io_errors"))
if _NUMBA_HAS_LOAD_PARTS and not hasattr(caching.Cache, "_numba_load_overload"):   # once, also across reloads
    caching.Cache._numba_load_overload = caching.Cache.load_overload
    caching.Cache.load_overload = _load_pawjump_kernel
