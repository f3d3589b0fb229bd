"""pawjump: simulate, optimize and explain jumps of wheeled-leg quadruped robots (default: PAW)."""

import os as _os

# Headless machines have no window system: MuJoCo's offscreen renderer then needs EGL, chosen before
# mujoco is first imported. A user's own MUJOCO_GL always wins.
if "MUJOCO_GL" not in _os.environ and not _os.environ.get("DISPLAY"):
    _os.environ["MUJOCO_GL"] = "egl"

# numba caches the compiled kernels beside the sources; in a read-only install (site-packages owned by
# root, a container image) it would fail to write them, so they go to the user's cache directory.
# A user's own NUMBA_CACHE_DIR always wins.
if "NUMBA_CACHE_DIR" not in _os.environ and not _os.access(_os.path.dirname(__file__), _os.W_OK):
    _os.environ["NUMBA_CACHE_DIR"] = _os.path.join(
        _os.environ.get("XDG_CACHE_HOME") or _os.path.join(_os.path.expanduser("~"), ".cache"), "pawjump", "numba")

from pawjump.parameters import JUMP_PARAMETERS, PARAMETER_NAMES, JumpParams, Parameter, ParameterError
from pawjump.parameters import PRESETS as JUMP_PRESETS
# One preset namespace: the jump-parameter presets (PRESETS["manual"] is a JumpParams) and the behaviour
# presets (PRESETS["paw-step70"], with its robot and scene); PRESETS.entry(name) describes either.
from pawjump.behaviours.presets import PRESETS

__version__ = "0.1.0"

__all__ = ["JUMP_PARAMETERS", "JUMP_PRESETS", "PARAMETER_NAMES", "PRESETS", "JumpParams", "Parameter", "ParameterError",
           "JumpResult", "Obstacle", "RobotSpec", "RobotSpecError", "Scenario", "load_robot", "optimize_jump",
           "OptimizationResult", "one_at_a_time", "plan_for_obstacle", "simulate", "simulate_many",
           "study_response_surface"]

# Lazy entry points: `import pawjump` stays light (MuJoCo, numba, Optuna load only when a name is used).
# name -> the module that defines it; pawjump.optimize and pawjump.analysis are the subpackages' own pages.
_LAZY = {
    "simulate": "pawjump.runs.jump", "simulate_many": "pawjump.runs.jump", "JumpResult": "pawjump.runs.jump",
    "Scenario": "pawjump.runs.jump", "plan_for_obstacle": "pawjump.runs.jump",
    "Obstacle": "pawjump.plant.model",
    "RobotSpec": "pawjump.robot.spec", "RobotSpecError": "pawjump.robot.spec", "load_robot": "pawjump.robot.spec",
    "optimize_jump": "pawjump.optimize.api", "OptimizationResult": "pawjump.optimize.api",
    "study_response_surface": "pawjump.analysis.study", "one_at_a_time": "pawjump.analysis.sensitivity",
}


_SUBPACKAGES = ("optimize", "analysis")   # `import pawjump` then `pawjump.optimize.optimize_jump(...)` works


def __getattr__(name: str):
    import importlib

    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _SUBPACKAGES:
        return importlib.import_module(f"pawjump.{name}")
    raise AttributeError(f"module 'pawjump' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
