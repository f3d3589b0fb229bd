"""Synthetic objectives with known maxima, for tests and smoke runs of the optimization layer.

They follow the objective contract of ``evaluators.py`` (picklable, ``objective(param_sets) -> records``)
and so run on every backend without the co-simulation.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from pawjump.study.record import Evaluation
from pawjump.optimize.space import SearchSpace


@dataclass(frozen=True)
class Bowl:
    """height = peak_m * (1 - r^2), r^2 = sum(((x - centre) / width)^2); outside r < 1 the jump fails.

    The maximum is ``peak_m`` at ``centre``. ``delay_s`` sleeps per evaluation (to mimic a simulation).
    """

    centre: tuple[tuple[str, float], ...]
    width: tuple[tuple[str, float], ...]
    peak_m: float = 0.2
    delay_s: float = 0.0

    @classmethod
    def in_space(cls, space: SearchSpace, *, peak_m: float = 0.2, position: float = 0.6,
                 width: float = 1.0, delay_s: float = 0.0) -> "Bowl":
        """A bowl centred at ``position`` of each variable's range, ``width`` ranges wide (per variable)."""
        span = space.upper - space.lower
        centre = space.lower + position * span
        return cls(tuple(zip(space.names, map(float, centre))), tuple(zip(space.names, map(float, width * span))),
                   peak_m, delay_s)

    @property
    def maximum(self) -> dict[str, float]:
        return dict(self.centre)

    def height(self, params: Mapping[str, float]) -> tuple[float, float]:
        """(height, r^2) of one parameter set."""
        r2 = float(sum(((params[n] - c) / w) ** 2 for (n, c), (_, w) in zip(self.centre, self.width)))
        return self.peak_m * (1.0 - r2), r2

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        out = []
        for params in param_sets:
            if self.delay_s:
                time.sleep(self.delay_s)
            height, r2 = self.height(params)
            if r2 >= 1.0:
                out.append(Evaluation.failure("synthetic: outside the bowl (r >= 1)"))
                continue
            metrics = {"bowl_r2": r2, "takeoff_velocity_m_s": float(np.sqrt(2 * 9.81 * height)),
                       "step_clearance_m": height}
            out.append(Evaluation(height, False, None, metrics))
        return out


@dataclass(frozen=True)
class Terraced:
    """Both objectives of a jump, with one known maximum (``peak_m`` at ``centre``): the clearance is the
    continuous bowl ``peak_m * (1 - r^2)``; the crossing height is the same bowl cut into terraces of
    ``step_m`` (floor), with a crack ring ``|r - crack_r| < crack_width`` where it falls to 0.6x (as a
    near-tangent crossing does), so it is discontinuous like ``jump_height_m``. Outside r < 1: failed.
    """

    bowl: Bowl
    step_m: float = 0.01
    crack_r: float = 0.5
    crack_width: float = 0.05

    @classmethod
    def in_space(cls, space: SearchSpace, **kwargs) -> "Terraced":
        return cls(Bowl.in_space(space, **kwargs))

    @property
    def maximum(self) -> dict[str, float]:
        return self.bowl.maximum

    @property
    def peak_m(self) -> float:
        return self.bowl.peak_m

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        out = []
        for params in param_sets:
            clearance, r2 = self.bowl.height(params)
            if r2 >= 1.0:
                out.append(Evaluation.failure("synthetic: outside the bowl (r >= 1)"))
                continue
            crossing = self.step_m * np.floor(clearance / self.step_m)
            if abs(np.sqrt(r2) - self.crack_r) < self.crack_width:
                crossing *= 0.6
            out.append(Evaluation(float(crossing), False, None, {"step_clearance_m": clearance, "bowl_r2": r2}))
        return out


@dataclass(frozen=True)
class Crashing:
    """Wraps an objective; a process evaluating an individual with ``params[name] > threshold`` dies.

    With ``once_dir`` each such individual kills only its first process (a marker file records it), so
    its retry succeeds. It never kills the process that built it (the test runner, in-process).
    """

    inner: object
    name: str
    threshold: float
    once_dir: str | None = None
    owner_pid: int = -1

    @classmethod
    def around(cls, inner, name: str, threshold: float, once_dir: str | None = None) -> "Crashing":
        return cls(inner, name, threshold, once_dir, os.getpid())

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        for params in param_sets:
            if params[self.name] > self.threshold and os.getpid() != self.owner_pid and self._first_time(params):
                os._exit(17)
        return self.inner(param_sets)

    def _first_time(self, params: Mapping[str, float]) -> bool:
        if self.once_dir is None:
            return True
        marker = Path(self.once_dir) / f"{params[self.name]!r}"
        try:
            marker.touch(exist_ok=False)
        except FileExistsError:
            return False
        return True


@dataclass(frozen=True)
class Raising:
    """Wraps an objective; raises RuntimeError for individuals with ``params[name] > threshold``."""

    inner: object
    name: str
    threshold: float

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        for params in param_sets:
            if params[self.name] > self.threshold:
                raise RuntimeError(f"synthetic error for {self.name}={params[self.name]!r}")
        return self.inner(param_sets)
