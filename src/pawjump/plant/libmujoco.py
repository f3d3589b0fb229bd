"""MuJoCo's C functions through ctypes, from the library beside the Python bindings, so the numba time
loop can call them with the GIL released (``mj_step``, and ``mj_comVel`` for the tyre law)."""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco


def _libmujoco() -> ctypes.CDLL:
    here = os.path.dirname(mujoco.__file__)
    candidates = sorted(glob.glob(os.path.join(here, "libmujoco.so*")) + glob.glob(os.path.join(here, "libmujoco*.dylib"))
                        + glob.glob(os.path.join(here, "mujoco.dll")))
    if not candidates:   # pragma: no cover - every wheel ships the library beside the bindings
        raise ImportError(f"libmujoco not found beside the mujoco bindings in {here}")
    return ctypes.CDLL(candidates[0])


def c_function(name: str):
    """``void name(const mjModel*, mjData*)`` from libmujoco, callable from numba."""
    fn = getattr(_libmujoco(), name)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    fn.restype = None
    return fn


def _numba_external(name: str):
    """``void name(const mjModel*, mjData*)`` as a numba external function: the compiled kernel calls
    the symbol by name (resolved in libmujoco, loaded into the process here), so unlike a ctypes
    pointer it holds no address and numba can cache the kernel on disk."""
    from llvmlite import binding
    from numba import types

    binding.load_library_permanently(_libmujoco()._name)
    return types.ExternalFunction(name, types.void(types.intp, types.intp))


mj_step_c = _numba_external("mj_step")
mj_com_vel_c = _numba_external("mj_comVel")
