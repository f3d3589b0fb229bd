"""The simple PAW model (thesis chapter 4): 2-DOF stance, takeoff events, pi groups and sweeps.

Stands beside the full model and never imports it, except :mod:`pawjump.simple.validation`, which
runs the full model's standing jump on request. Sweeps (pandas) live in :mod:`pawjump.simple.sweep`.
"""

from pawjump.simple.params import (
    INITIAL_CONDITION_NAMES,
    INPUT_NAMES,
    PARAMETER_NAMES,
    TABLE_4_2,
    TABLE_4_3,
    InitialConditions,
    SimpleModelError,
    SimpleParams,
    split_inputs,
)
from pawjump.simple.pi_groups import PiGroups, pi_groups, pi_groups_of, time_scale_s
from pawjump.simple.solve import EVENT_NAMES, SolveOptions, StanceResult, solve_stance

__all__ = [
    "EVENT_NAMES", "INITIAL_CONDITION_NAMES", "INPUT_NAMES", "PARAMETER_NAMES", "TABLE_4_2", "TABLE_4_3",
    "InitialConditions", "PiGroups", "SimpleModelError", "SimpleParams", "SolveOptions", "StanceResult",
    "pi_groups", "pi_groups_of", "solve_stance", "split_inputs", "time_scale_s",
]
