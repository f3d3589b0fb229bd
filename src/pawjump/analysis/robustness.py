"""Robustness of a jump to the robot's uncertain values (issue 9, item 6).

Perturb every uncertain robot value (``pawjump.runs.perturb``) and the battery, run the same jump under each
condition, and summarise the jump height and the step clearance. Statistics are over the jumps that did not
fail; failures are counted (with their reasons) apart, since a failed jump has no height.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from pawjump.parameters import JumpParams
from pawjump.runs.perturb import BATTERY_RANGE_V, perturbed_conditions, simulate_conditions
from pawjump.robot.spec import RobotSpec
from pawjump.runs.jump import Scenario

METRICS = ("jump_height_m", "step_clearance_m")


def summary(values: Sequence[float]) -> dict[str, float | None]:
    """mean, std (population), min, max and spread (max - min) of finite values; None when there are none."""
    x = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if x.size == 0:
        return {"mean": None, "std": None, "min": None, "max": None, "spread": None}
    return {"mean": float(x.mean()), "std": float(x.std()), "min": float(x.min()), "max": float(x.max()),
            "spread": float(x.max() - x.min())}


@dataclass(frozen=True)
class RobustnessResult:
    samples: int
    seed: int
    perturb: float
    fields: tuple[str, ...]
    battery_range_v: tuple[float, float]
    values: dict[str, list[float | None]] = field(repr=False)   # metric -> per sample (None where failed)
    battery_v: list[float] = field(repr=False)
    failures: int = 0
    failure_reasons: dict[str, int] = field(default_factory=dict)

    def stats(self, metric: str) -> dict[str, float | None]:
        return summary(self.values[metric])

    def as_dict(self) -> dict:
        return {"samples": self.samples, "seed": self.seed, "perturb": self.perturb,
                "perturbed_fields": list(self.fields), "battery_range_v": list(self.battery_range_v),
                **{m: self.stats(m) for m in METRICS}, "failures": self.failures,
                "failure_reasons": self.failure_reasons,
                "per_sample": [{"battery_v": v, **{m: self.values[m][i] for m in METRICS}}
                               for i, v in enumerate(self.battery_v)]}


def robustness(params: JumpParams, robot: RobotSpec, *, fields: Sequence[str], samples: int = 30,
               perturb: float = 0.01, seed: int = 0, scenario: Scenario | None = None,
               workers: int | None = None, battery_range_v: tuple[float, float] = BATTERY_RANGE_V,
               run: Callable[[RobotSpec, float], Any] | None = None) -> RobustnessResult:
    """Run ``params`` on ``samples`` perturbed copies of ``robot`` and collect the two heights.

    ``run(robot, battery_v)``, when given, replaces the thesis jump: it returns the `BehaviourRun` to
    simulate under each condition (a behaviour preset in its scene: `pawjump.runs.scene.preset_run`)."""
    conditions = perturbed_conditions(robot, samples, perturb, seed, fields=fields, battery_range_v=battery_range_v)
    if run is None:
        results = simulate_conditions(params, conditions, scenario=scenario, workers=workers)
    else:
        results = _simulate_runs(run, conditions, workers)
    values = {m: [None if r.failed else r.metrics.get(m) for r in results] for m in METRICS}
    reasons = Counter(r.failure_reason for r in results if r.failed)
    return RobustnessResult(samples=samples, seed=seed, perturb=perturb, fields=tuple(fields),
                            battery_range_v=tuple(battery_range_v), values=values, battery_v=[v for _, v in conditions],
                            failures=sum(reasons.values()), failure_reasons=dict(reasons))


def _simulate_runs(run: Callable[[RobotSpec, float], Any], conditions: Sequence[tuple[RobotSpec, float]],
                   workers: int | None) -> list:
    """``run(robot, battery_v)`` simulated under each condition, in order, on ``workers`` threads."""
    import os
    from concurrent.futures import ThreadPoolExecutor

    from pawjump.runs.scene import simulate_run

    def one(condition):
        return simulate_run(run(*condition), keep_trace=False)

    workers = (os.cpu_count() or 1) if workers is None else workers
    if workers <= 1 or len(conditions) <= 1:
        return [one(c) for c in conditions]
    with ThreadPoolExecutor(max_workers=min(workers, len(conditions))) as pool:
        return list(pool.map(one, conditions))
