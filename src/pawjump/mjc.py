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


mj_step_c = c_function("mj_step")
mj_com_vel_c = c_function("mj_comVel")
