"""Jump optimization: the thesis GA, CMA-ES, Optuna's TPE and a GP optimizer behind one ask/tell
interface; a driver that asks, evaluates a batch (in-process, local processes or Dask), stores it in the
Optuna evaluation store (``pawjump.study.store``) and tells, resuming from the store.

Modules: ``space`` (search space: (name, lower, upper) list), ``base`` (interface, stop rules), ``ga``,
``cmaes``, ``optuna_samplers``, ``gp``, ``registry`` (names, settings), ``evaluators``, ``synthetic``
(objectives with known maxima), ``driver``.

The entry point is :func:`optimize_jump` (``pawjump.optimize.optimize_jump``): one call runs what
``pawjump optimize`` runs and returns an :class:`OptimizationResult`.
"""

from pawjump.optimize.api import OptimizationResult, optimize_jump
from pawjump.optimize.base import Optimizer, OptimizerResult, StopRules
from pawjump.optimize.registry import OPTIMIZER_NAMES, OptimizerSettings, make_optimizer
from pawjump.optimize.space import OptimizeError, SearchSpace, Variable, default_space

__all__ = [
    "OPTIMIZER_NAMES",
    "OptimizationResult",
    "OptimizeError",
    "Optimizer",
    "OptimizerResult",
    "OptimizerSettings",
    "SearchSpace",
    "StopRules",
    "Variable",
    "default_space",
    "make_optimizer",
    "optimize_jump",
    "StoreError",
]


def __getattr__(name: str):
    # The store's error (what optimize_jump raises when a study cannot be opened as asked), loaded lazily:
    # `import pawjump.optimize` loads no Optuna.
    if name == "StoreError":
        from pawjump.study.store import StoreError

        return StoreError
    raise AttributeError(f"module 'pawjump.optimize' has no attribute {name!r}")
