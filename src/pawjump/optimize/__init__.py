"""Jump optimization: the thesis GA, CMA-ES, Optuna's TPE and a GP optimizer behind one ask/tell
interface; a driver that asks, evaluates a batch (in-process, local processes or Dask), stores it in the
Optuna evaluation store (``pawjump.study.store``) and tells, resuming from the store.

Modules: ``space`` (search space: (name, lower, upper) list), ``base`` (interface, stop rules), ``ga``,
``cmaes``, ``optuna_samplers``, ``gp``, ``registry`` (names, settings), ``evaluators``, ``synthetic``
(objectives with known maxima), ``driver``.
"""

from pawjump.optimize.base import Optimizer, OptimizerResult, StopRules
from pawjump.optimize.registry import OPTIMIZER_NAMES, OptimizerSettings, make_optimizer
from pawjump.optimize.space import OptimizeError, SearchSpace, Variable, default_space

__all__ = [
    "OPTIMIZER_NAMES",
    "OptimizeError",
    "Optimizer",
    "OptimizerResult",
    "OptimizerSettings",
    "SearchSpace",
    "StopRules",
    "Variable",
    "default_space",
    "make_optimizer",
]
