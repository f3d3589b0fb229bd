"""Parameter sweeps of the simple model over the Table 4.7 ranges (thesis section 4.5).

A sweep point sets any of the six Table 4.7 variables; the others keep their base values (Tables
4.2/4.3). The initial leg length is swept as a compression below the extended length, d0 = d_e - c,
so varying d_e alone keeps c = 0.013 m as in the base. Every run is recorded: inputs, pi groups,
takeoff velocity and angle, the ending event, upward or descending.
"""

from __future__ import annotations

import itertools
import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from pawjump.files import atomic_path
from pawjump.simple.params import TABLE_4_2, TABLE_4_3, InitialConditions, SimpleModelError, SimpleParams
from pawjump.simple.pi_groups import pi_groups, time_scale_s
from pawjump.simple.solve import SolveOptions, solve_stance


@dataclass(frozen=True)
class SweepAxis:
    """One Table 4.7 variable: name, values (for ``d0``: compressions d_e - d0) [SI], unit, base value."""

    name: str
    values: tuple[float, ...]
    unit: str
    base: float
    description: str


def _steps(lower: float, upper: float, step: float) -> tuple[float, ...]:
    count = int(round((upper - lower) / step)) + 1
    return tuple(round(lower + i * step, 10) for i in range(count))


BASE_COMPRESSION_M = round(TABLE_4_2.d_e - TABLE_4_3.d0, 10)

TABLE_4_7: dict[str, SweepAxis] = {
    "d_e": SweepAxis("d_e", _steps(0.112, 0.312, 0.05), "m", TABLE_4_2.d_e, "extended leg length"),
    "d0": SweepAxis("d0", _steps(0.003, 0.023, 0.005)[::-1], "m", BASE_COMPRESSION_M,
                    "initial leg compression d_e - d0 (d0 from d_e - 0.023 to d_e - 0.003)"),
    "l": SweepAxis("l", _steps(0.222, 0.422, 0.05), "m", TABLE_4_2.l, "body length"),
    "m": SweepAxis("m", _steps(10.7, 20.7, 5.0), "kg", TABLE_4_2.m, "body mass"),
    "I": SweepAxis("I", (0.0372, 0.372, 3.72), "kg m^2", TABLE_4_2.I, "body moment of inertia about the CG"),
    "k": SweepAxis("k", _steps(4400.0, 12400.0, 2000.0), "N/m", TABLE_4_2.k, "leg spring constant"),
}
SWEEP_VARIABLES: tuple[str, ...] = tuple(TABLE_4_7)
GRID_KINDS = ("full", "oat")


def parse_vary(text: str) -> tuple[str, ...]:
    """'d_e,l' -> ('d_e', 'l'); names from :data:`SWEEP_VARIABLES`, no repeats."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise SimpleModelError(f"vary: give at least one of {', '.join(SWEEP_VARIABLES)}")
    for name in names:
        if name not in TABLE_4_7:
            raise SimpleModelError(f"vary: unknown variable {name!r}; allowed: {', '.join(SWEEP_VARIABLES)}")
    if len(set(names)) != len(names):
        raise SimpleModelError(f"vary: repeated variable in {text!r}")
    return names


def build_grid(vary: Sequence[str] = SWEEP_VARIABLES, grid: str = "full",
               *, axes: Mapping[str, SweepAxis] = TABLE_4_7) -> list[dict[str, float]]:
    """Sweep points as dicts of all six variables (``d0`` as compression [m]).

    ``grid='full'``: the full factorial over ``vary``; ``'oat'``: one factor at a time about the base
    (the base point once, then each variable's other values).
    """
    if grid not in GRID_KINDS:
        raise SimpleModelError(f"grid: must be one of {', '.join(GRID_KINDS)}, got {grid!r}")
    vary = parse_vary(",".join(vary))
    base = {name: axis.base for name, axis in axes.items()}
    if grid == "full":
        combos = itertools.product(*(axes[name].values for name in vary))
        return [{**base, **dict(zip(vary, combo))} for combo in combos]
    points = [dict(base)]
    for name in vary:
        points += [{**base, name: value} for value in axes[name].values if not math.isclose(value, base[name])]
    return points


def _inputs_of(point: Mapping[str, float], params: SimpleParams, initial: InitialConditions):
    new_params = params.replace(d_e=point["d_e"], l=point["l"], m=point["m"], I=point["I"], k=point["k"])
    return new_params, initial.replace(d0=point["d_e"] - point["d0"])


def run_point(point: Mapping[str, float], *, params: SimpleParams = TABLE_4_2,
              initial: InitialConditions = TABLE_4_3, options: SolveOptions | None = None) -> dict[str, object]:
    """Solve one sweep point; an inconsistent point is recorded with event ``invalid: <reason>``."""
    record: dict[str, object] = {"l": point["l"], "m": point["m"], "k": point["k"], "I": point["I"],
                                 "d_e": point["d_e"], "compression_m": point["d0"],
                                 "d0": point["d_e"] - point["d0"]}
    try:
        result = solve_stance(*_inputs_of(point, params, initial), options=options)
    except SimpleModelError as exc:
        return {**record, "takeoff_event": f"invalid: {exc}", "took_off": False, "upward": False}
    return {
        **record,
        "takeoff_event": result.takeoff_event,
        "took_off": result.took_off,
        "upward": result.upward,
        "takeoff_time_s": result.takeoff_time_s,
        "takeoff_velocity_m_s": result.takeoff_velocity_m_s,
        "takeoff_angle_rad": result.takeoff_angle_rad,
        "takeoff_vx_m_s": result.takeoff_vx_m_s,
        "takeoff_vy_m_s": result.takeoff_vy_m_s,
        "min_normal_force_n": result.min_normal_force_n,
        "peak_friction_ratio": result.peak_friction_ratio,
        "peak_hip_torque_nm": result.peak_hip_torque_nm,
        "hip_work_j": result.hip_work_j,
        "energy_balance_relative": result.energy_balance_relative,
    }


def _run_chunk(points, params, initial, options) -> list[dict[str, object]]:
    return [run_point(p, params=params, initial=initial, options=options) for p in points]


def _chunks(items: list, size: int) -> Iterable[tuple[int, list]]:
    for start in range(0, len(items), size):
        yield start, items[start:start + size]


def run_sweep(
    points: Sequence[Mapping[str, float]],
    *,
    params: SimpleParams = TABLE_4_2,
    initial: InitialConditions = TABLE_4_3,
    options: SolveOptions | None = None,
    workers: int | None = None,
    chunk_size: int = 50,
    progress: Callable[[int], None] | None = None,
) -> pd.DataFrame:
    """Solve every point (in ``workers`` processes; default: all CPUs, 1 = in this process).

    ``progress(n)`` is called with the number of runs just finished. Returns one row per point, in
    order, with the inputs, the pi groups and the takeoff outcome.
    """
    points = [dict(p) for p in points]
    workers = (os.cpu_count() or 1) if workers is None else workers
    if workers < 1:
        raise SimpleModelError(f"workers: must be >= 1, got {workers}")
    records: list[dict[str, object] | None] = [None] * len(points)
    if workers == 1 or len(points) <= chunk_size:
        for start, chunk in _chunks(points, chunk_size):
            records[start:start + len(chunk)] = _run_chunk(chunk, params, initial, options)
            if progress:
                progress(len(chunk))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_run_chunk, chunk, params, initial, options): (start, len(chunk))
                       for start, chunk in _chunks(points, chunk_size)}
            for future in as_completed(futures):
                start, size = futures[future]
                records[start:start + size] = future.result()
                if progress:
                    progress(size)
    return add_pi_groups(pd.DataFrame.from_records(records))


def add_pi_groups(runs: pd.DataFrame) -> pd.DataFrame:
    """Add ``time_scale_s`` and the six Table 4.6 groups as columns (pi_v NaN where no takeoff)."""
    runs = runs.copy()
    if "takeoff_velocity_m_s" not in runs:
        runs["takeoff_velocity_m_s"] = np.nan
    runs["time_scale_s"] = time_scale_s(runs["l"].to_numpy())
    groups = pi_groups(v_m_s=runs["takeoff_velocity_m_s"].to_numpy(dtype=float), l_m=runs["l"].to_numpy(),
                       m_kg=runs["m"].to_numpy(), k_n_m=runs["k"].to_numpy(), I_kg_m2=runs["I"].to_numpy(),
                       d0_m=runs["d0"].to_numpy(), d_e_m=runs["d_e"].to_numpy())
    for name, values in groups.items():
        runs[name] = values
    return runs


def write_runs(runs: pd.DataFrame, path: os.PathLike | str) -> None:
    """Write runs as CSV, or Parquet when the name ends in .parquet (needs pyarrow or fastparquet)."""
    path = os.fspath(path)
    with atomic_path(path) as tmp:   # a full disk leaves the old table or none
        if path.endswith(".parquet"):
            try:
                runs.to_parquet(tmp, index=False)
            except ImportError as exc:
                raise SimpleModelError(f"format: Parquet needs pyarrow or fastparquet ({exc}); use csv") from None
        else:
            runs.to_csv(tmp, index=False)
