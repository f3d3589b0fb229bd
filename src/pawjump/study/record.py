"""The evaluation record: one frozen dataclass from the objective to the store and back.

An objective produces an :class:`Evaluation` (height, failed, reason, metrics); the evaluator adds its
wall time; the driver places it in the run (parameters, generation, individual, optimizer) and the store
writes it as a trial and reads it back as the same type (with the trial ``number``). Nothing of the
rest of pawjump is imported here, so the store stays independent of the simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

# What an Evaluation holds in its own fields, never again inside ``metrics``.
RECORD_KEYS = ("jump_height_m", "failed", "failure_reason")


@dataclass(frozen=True)
class Evaluation:
    """One evaluation of one individual.

    ``height_m``: the jump height, m (0.0 when failed); ``failure_reason``: None unless failed;
    ``metrics``: the evaluation's other JSON-able scalar measures (not height, failed or reason);
    ``wall_time_s``: the worker's time for it. Its place in a run, set by the driver before it is stored:
    ``params`` (the values asked), ``generation``, ``individual`` (position in the batch), ``optimizer``;
    ``number``: the trial number, once read back from the store. ``value``: the value the optimizer is
    told and the store's trial value when it is not the height (the step clearance, a robust statistic;
    see ``pawjump.optimize.scoring``); None: the height.
    """

    height_m: float
    failed: bool
    failure_reason: str | None = None
    metrics: Mapping[str, Any] = field(default_factory=dict)
    wall_time_s: float = 0.0
    params: Mapping[str, float] = field(default_factory=dict)
    generation: int | None = None
    individual: int | None = None
    optimizer: str | None = None
    number: int | None = None
    value: float | None = None

    @classmethod
    def failure(cls, reason: str) -> "Evaluation":
        return cls(0.0, True, reason)

    @property
    def score(self) -> float:
        """The height an optimizer is told: 0.0 for a failed or non-finite evaluation."""
        value = self.objective_value
        return value if not self.failed and math.isfinite(value) else 0.0

    @property
    def objective_value(self) -> float:
        """The optimized value: ``value`` when set, else the height (m)."""
        return float(self.height_m if self.value is None else self.value)

    def placed(self, *, params: Mapping[str, float], generation: int, individual: int, optimizer: str) -> "Evaluation":
        """This evaluation at its place in a run (what the store needs to write it)."""
        return replace(self, params=dict(params), generation=int(generation), individual=int(individual),
                       optimizer=optimizer)


def measures(metrics: Mapping[str, Any]) -> dict[str, Any]:
    """``metrics`` without the keys an Evaluation holds in its own fields (RECORD_KEYS)."""
    return {k: v for k, v in metrics.items() if k not in RECORD_KEYS}
