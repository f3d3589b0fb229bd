"""What every optimizer shares: the ask/tell interface, stop rules and best-so-far bookkeeping.

Every optimizer (thesis GA, CMA-ES, TPE, GP) maximizes jump height with the pycma-style interface:

- ``ask() -> list[dict]``: the next batch of parameter sets (one generation);
- ``tell(param_sets, heights)``: the heights of exactly that batch, in order (failed jumps: 0.0);
- ``stop() -> dict``: why it should stop (empty while it should go on);
- ``result``: an :class:`OptimizerResult`.

Given the same settings and seed, and told the same heights, an optimizer asks the same batches. The
driver relies on this to resume a run from the store by replaying it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, Sequence

import numpy as np

from pawjump.optimize.space import OptimizeError, SearchSpace


class Optimizer(Protocol):
    name: str
    space: SearchSpace

    @property
    def generation(self) -> int:
        """Number of batches told so far."""

    def ask(self) -> list[dict[str, float]]: ...

    def tell(self, param_sets: Sequence[Mapping[str, float]], heights: Sequence[float]) -> None: ...

    def stop(self) -> dict[str, Any]: ...

    @property
    def result(self) -> "OptimizerResult": ...


@dataclass(frozen=True)
class OptimizerResult:
    best_params: dict[str, float] | None
    best_height_m: float
    evaluations: int
    generations: int
    stop: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StopRules:
    """Stop after ``generations`` batches, at ``goal_height_m``, or after ``patience`` batches without
    improvement of the best height. None switches a rule off."""

    generations: int | None = 50
    goal_height_m: float | None = None
    patience: int | None = None

    def __post_init__(self) -> None:
        if self.generations is not None and self.generations < 1:
            raise OptimizeError(f"generations: must be at least 1, got {self.generations}")
        if self.patience is not None and self.patience < 1:
            raise OptimizeError(f"patience: must be at least 1 generation, got {self.patience}")
        if self.goal_height_m is not None and not (math.isfinite(self.goal_height_m) and self.goal_height_m > 0):
            raise OptimizeError(f"goal height: must be a positive number of metres, got {self.goal_height_m}")

    def reasons(self, best_history: Sequence[float]) -> dict[str, Any]:
        """``best_history``: the best height so far after each told batch."""
        out: dict[str, Any] = {}
        done = len(best_history)
        if self.generations is not None and done >= self.generations:
            out["generations"] = self.generations
        if self.goal_height_m is not None and done and best_history[-1] >= self.goal_height_m:
            out["goal_height_m"] = self.goal_height_m
        if self.patience is not None and done > self.patience and best_history[-1] <= best_history[-1 - self.patience]:
            out["patience"] = self.patience
        return out


def clean_heights(heights: Sequence[float], expected: int) -> np.ndarray:
    """Heights as floats, non-finite ones as 0.0; the count must match the asked batch."""
    values = np.asarray([float(h) for h in heights], dtype=float)
    if values.shape != (expected,):
        raise OptimizeError(f"tell: expected {expected} heights (the last ask), got {values.size}")
    values[~np.isfinite(values)] = 0.0
    return values


class BestTracker:
    """Best-so-far bookkeeping shared by the optimizers (first of equal heights wins)."""

    def __init__(self) -> None:
        self.best_params: dict[str, float] | None = None
        self.best_height_m = 0.0
        self.evaluations = 0
        self.history: list[float] = []

    def update(self, param_sets: Sequence[Mapping[str, float]], heights: np.ndarray) -> None:
        for params, height in zip(param_sets, heights):
            if self.best_params is None or height > self.best_height_m:
                self.best_params, self.best_height_m = dict(params), float(height)
        self.evaluations += len(heights)
        self.history.append(self.best_height_m)

    def result(self, stop: dict[str, Any]) -> OptimizerResult:
        return OptimizerResult(
            best_params=None if self.best_params is None else dict(self.best_params),
            best_height_m=self.best_height_m,
            evaluations=self.evaluations,
            generations=len(self.history),
            stop=stop,
        )


class TrackedOptimizer:
    """What every batch optimizer shares: one pending batch at a time (``self._asked``), the best-so-far
    (``self._tracker``) and the stop rules (``self._rules``). Subclasses set those three in __init__."""

    _asked: Any
    _tracker: BestTracker
    _rules: StopRules

    @property
    def generation(self) -> int:
        return len(self._tracker.history)

    def _check_can_ask(self) -> None:
        if self._asked is not None:
            raise OptimizeError("ask: the previous batch has not been told yet")

    def _check_can_tell(self) -> None:
        if self._asked is None:
            raise OptimizeError("tell: nothing was asked")

    def stop(self) -> dict[str, Any]:
        return self._rules.reasons(self._tracker.history)

    @property
    def result(self) -> OptimizerResult:
        return self._tracker.result(self.stop())


MAX_POPULATION = 100_000   # a batch is held in memory (numpy arrays, one trial each): 1e20 is refused, not tried


def check_population(population: int) -> int:
    if int(population) != population or population < 2:
        raise OptimizeError(f"population: must be an integer of at least 2, got {population}")
    if population > MAX_POPULATION:
        raise OptimizeError(f"population: at most {MAX_POPULATION} individuals a generation, got {population}")
    return int(population)


def start_vector(space: SearchSpace, start: Mapping[str, float] | None, *, clip: bool) -> np.ndarray | None:
    """The seed individual as a vector in space order (clipped into the bounds if ``clip``)."""
    if start is None:
        return None
    unknown = sorted(set(start) - set(space.names))
    if unknown:
        raise OptimizeError(f"seed individual: unknown parameter {unknown[0]!r}; allowed: {', '.join(space.names)}")
    vector = space.vector(start)
    return space.clip(vector) if clip else vector
