"""numba's ``njit`` with an on-disk cache that follows the whole package's sources.

numba keys a cached kernel on its own source file only: after an edit to a function it calls in another
module (a drivetrain law, the stop rule, the tyre law), the stale machine code would load and run
silently. Every pawjump kernel's cache stamp here is the modification times and sizes of all the
package's ``.py`` files, so any edit recompiles (once) and an unchanged install always loads.
Import ``njit`` from here, not from numba, in every module of the package.
"""

from __future__ import annotations

import os
from functools import lru_cache

from numba import njit
from numba.core import caching

__all__ = ["njit"]

_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))   # the pawjump package root


@lru_cache(maxsize=1)
def package_stamp() -> tuple[float, int]:
    """(latest mtime, summed size) of every .py file of the package."""
    latest, total = 0.0, 0
    for root, _, files in os.walk(_PACKAGE):
        for name in files:
            if name.endswith(".py"):
                st = os.stat(os.path.join(root, name))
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
