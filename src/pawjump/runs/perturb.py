"""Perturbed operating conditions: a robot's uncertain values and its battery drawn at random.

``perturbed_conditions`` scales each chosen robot value by an independent uniform factor 1 + u,
u in [-rel, +rel], and draws the battery voltage uniformly in ``battery_range_v`` (the charge PAW's pack
runs at; default 36.5-38.5 V). It is deterministic for a seed. Every perturbed robot is re-validated by
RobotSpec; a value at its range's edge is moved only inwards (clamped to the range).

Which values are uncertain is the caller's choice; ``uncertain_fields`` gives the usual one: every number
whose source in the robot file is not a thesis table (``pawjump.robot.sources``).
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import fields as dc_fields
from dataclasses import replace
from typing import Mapping, Sequence

import numpy as np

from pawjump.parameters import JumpParams
from pawjump.robot.spec import FIELD_NAMES, RobotSpec, RobotSpecError, max_upper_mass_fraction
from pawjump.robot.sources import is_thesis_value
from pawjump.runs.jump import JumpResult, Scenario, simulate

BATTERY_RANGE_V = (36.5, 38.5)
BATTERY_FIELD = "battery_voltage_v"   # drawn on its own, never scaled
MAX_REL = 0.5

_META = {f.name: f.metadata for f in dc_fields(RobotSpec)}
NUMERIC_FIELDS: tuple[str, ...] = tuple(n for n in FIELD_NAMES if _META[n]["range"] is not None)


def uncertain_fields(sources: Mapping[str, str]) -> tuple[str, ...]:
    """The numeric fields (battery excepted) whose source is not a thesis table, in RobotSpec order."""
    return tuple(n for n in NUMERIC_FIELDS if n != BATTERY_FIELD and not is_thesis_value(sources.get(n, "")))


def _check_fields(names: Sequence[str]) -> tuple[str, ...]:
    for name in names:
        if name not in FIELD_NAMES:
            raise RobotSpecError(f"perturbed field: unknown robot field {name!r}")
        if name not in NUMERIC_FIELDS:
            raise RobotSpecError(f"perturbed field {name!r}: not a number")
        if name == BATTERY_FIELD:
            raise RobotSpecError(f"perturbed field {name!r}: the battery is drawn within battery_range_v, not scaled")
    return tuple(dict.fromkeys(names))


def _clamp(name: str, value: float) -> float:
    low, high, inclusive = _META[name]["range"]
    if value > high:
        return high
    if value < low or (value == low and not inclusive):
        return low if inclusive else math.nextafter(low, math.inf)
    return value


def _inside_the_leg(changes: dict, robot: RobotSpec) -> dict:
    """A perturbed upper-leg fraction moved down to what the (perturbed) leg and wheel masses leave room for
    (RobotSpec refuses a lower leg under MIN_PART_MASS_KG), like a value at its range's edge."""
    name = "leg_upper_mass_fraction"
    if name in changes:
        top = max_upper_mass_fraction(changes.get("leg_mass_kg", robot.leg_mass_kg),
                                      changes.get("wheel_mass_kg", robot.wheel_mass_kg))
        if changes[name] > top:
            changes[name] = top
    return changes


def _scaled(robot: RobotSpec, name: str, factors: np.ndarray):
    value = getattr(robot, name)
    if isinstance(value, tuple):
        return tuple(_clamp(name, v * float(f)) for v, f in zip(value, factors))
    return _clamp(name, value * float(factors[0]))


def perturbed_conditions(robot: RobotSpec, n: int, rel: float, seed: int, *, fields: Sequence[str],
                         battery_range_v: tuple[float, float] = BATTERY_RANGE_V) -> list[tuple[RobotSpec, float]]:
    """``n`` (robot, battery voltage V) pairs: each of ``fields`` scaled by 1 + U(-rel, rel), the battery
    U(battery_range_v). A tuple-valued field (the body inertia) gets one factor per component."""
    if not (isinstance(n, int) and 1 <= n <= 100_000):
        raise ValueError(f"samples: must be an integer in [1, 100000], got {n!r}")
    if not (0.0 <= rel <= MAX_REL):
        raise ValueError(f"perturb: must be in [0, {MAX_REL}] (a relative amount), got {rel}")
    low_v, high_v = battery_range_v
    if not (0.0 < low_v <= high_v <= 100.0):
        raise ValueError(f"battery_range_v: must satisfy 0 < low <= high <= 100 V, got {battery_range_v}")
    names = _check_fields(fields)
    widths = [len(getattr(robot, f)) if isinstance(getattr(robot, f), tuple) else 1 for f in names]
    rng = np.random.default_rng(seed)
    factors = 1.0 + rng.uniform(-rel, rel, size=(n, sum(widths)))
    battery = rng.uniform(low_v, high_v, size=n)
    edges = np.cumsum([0, *widths])
    out = []
    for i in range(n):
        changes = _inside_the_leg({f: _scaled(robot, f, factors[i, edges[j]:edges[j + 1]]) for j, f in enumerate(names)},
                                  robot)
        try:
            out.append((robot.replace(**changes), float(battery[i])))
        except RobotSpecError as exc:
            raise RobotSpecError(f"perturbed sample {i} (seed {seed}, perturb {rel}): {exc}") from None
    return out


def simulate_conditions(params: JumpParams, conditions: Sequence[tuple[RobotSpec, float]], *,
                        scenario: Scenario | None = None, workers: int | None = None) -> list[JumpResult]:
    """The same jump under each (robot, battery V) condition, in order, on ``workers`` threads.

    ``simulate_many`` runs many parameter sets on one robot; here the robot changes from run to run.
    """
    base = scenario or Scenario()
    jobs = [(robot, replace(base, battery_voltage_v=v)) for robot, v in conditions]

    def one(job) -> JumpResult:
        return simulate(params, robot=job[0], scenario=job[1], keep_trace=False)

    workers = (os.cpu_count() or 1) if workers is None else workers
    if workers <= 1 or len(jobs) <= 1:
        return [one(j) for j in jobs]
    with ThreadPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
        return list(pool.map(one, jobs))
