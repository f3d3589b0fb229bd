"""Joint identification of a robot's uncertain values against measured targets (``pawjump calibrate``).

A *targets file* (TOML, ``load_targets``) lists what was measured on the robot, or what a reference model
gave: jump heights of named parameter sets in a stated height convention (``tyre``: the tyres' lowest
points, pawjump's ``jump_height_m``; ``hub``: the wheel centres, ``jump_height_hub_m``), peak wheel speeds
(``max_rear_wheel_speed_rad_s``), optionally measured time series (a CSV of hip angles, leg lengths or
compressions and wheel speeds against time, compared by RMS) and a belt ring-down (the clamped test of
thesis section 2.4.5, `pawjump.runs.belt_rig`). Two files ship with pawjump (``robots/targets/``):
``thesis`` (the thesis's simulated 93 / 166 mm and 82 rad/s) and ``robot`` (the physical robot's 89 /
168 mm and 77 rad/s).

The search space is every *uncertain* field of the robot (a number whose source in the robot file is not
a thesis table: `pawjump.runs.perturb.uncertain_fields`), each within its allowed range
(`pawjump.robot.spec`), narrowed by the targets file's ``[ranges]`` (the physical ranges of the robot the
targets belong to) and by ``--range NAME=LO,HI``; a range spanning a decade or more of positive values is
searched on a log scale. CMA-ES (`pawjump.optimize.cmaes`, pycma) minimises the loss

    loss = mean over the candidate and ``copies`` perturbed copies (every free value x U(1 +- perturb))
           of  sum_i weight_i z_i^2,   z_i = (achieved_i - target_i) / tolerance_i

(a time series: z^2 is the mean over its columns of (RMS / tolerance)^2). A jump target whose run does not
take off also adds ``SHAPING_WEIGHT * (1 - tanh(CG rise / SHAPING_RISE_M))``, at most 0.5, so that among
candidates that all clear 0 mm the search still prefers those that throw the body higher (a tie-breaker,
small against a missing jump's (93 mm / 10 mm)^2 = 86).

Every candidate is stored as a trial of an Optuna study (`pawjump.study.store`, the same store and driver
as ``pawjump optimize``: `pawjump.optimize.driver`), so a run is resumable: the same command replays the
stored trials and continues. The best candidate is re-run at its nominal values for the achieved-against-
target table and written as a robot TOML file (the base robot's file with the calibrated values replaced,
each line's source ``cal: pawjump calibrate ...``, and a provenance header).
"""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import inspect
import json
import math
import re
import time
from dataclasses import dataclass, field, fields as dc_fields, replace
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from pawjump.optimize.base import StopRules
from pawjump.optimize.cmaes import CMAES
from pawjump.optimize.space import OptimizeError, SearchSpace, Variable
from pawjump.parameters import JUMP_PARAMETERS, PRESETS, JumpParams, Parameter, ParameterError
from pawjump.plant.legs import LEGS
from pawjump.robot import tomlfile
from pawjump.robot.sources import is_thesis_value, robot_sources, sources_from_text
from pawjump.robot.spec import BUNDLED_ROBOTS, FIELD_NAMES, RobotSpec, RobotSpecError, load_robot
from pawjump.runs.perturb import NUMERIC_FIELDS, perturbed_conditions, uncertain_fields
from pawjump.study.record import Evaluation
from pawjump.study.urls import mask_url   # the result (JSON, table, TOML header) shows the store without its password

BUNDLED_TARGETS: dict[str, str] = {"thesis": "thesis.toml", "robot": "robot.toml"}   # name -> robots/targets/
CONVENTIONS = ("tyre", "hub")
ENGINES = ("mujoco", "drake")
HEIGHT_TOLERANCE_M = 0.01      # default scale of a jump height's error (1 cm = loss 1)
WHEEL_TOLERANCE_RAD_S = 5.0    # default scale of a wheel speed's error
BELT_TOLERANCE_RAD = 0.005     # default scale of the ring-down's RMS
SERIES_TOLERANCES = {"hip_angle_rad": 0.02, "wheel_speed_rad_s": 5.0, "leg_length_m": 0.005, "leg_compression_m": 0.005}
SERIES_UNITS = {"hip_angle_rad": "rad", "wheel_speed_rad_s": "rad/s", "leg_length_m": "m", "leg_compression_m": "m"}
WHEEL_METRICS = ("max_rear_wheel_speed_rad_s", "min_rear_wheel_speed_rad_s")
SHAPING_WEIGHT = 0.5           # no-takeoff tie-breaker, per jump target (module doc)
SHAPING_RISE_M = 0.1
INVALID_LOSS = 1.0e4           # a candidate the robot spec refuses (e.g. the leg's parts outweigh the leg)
AT_BOUND_FRACTION = 0.02       # a value within 2 % of its searched range of a bound is reported
LOG_SCALE_RATIO = 10.0         # positive ranges with hi / lo at least this are searched on a log scale
DEFAULT_PERTURB = 0.01
DEFAULT_COPIES = 2
DEFAULT_POPULATION = 12        # about pycma's default (4 + 3 ln n) for 10-20 values; 24 evaluations = 2 generations
DEFAULT_SIGMA0 = 0.2
OBJECTIVE_NAME = "neg_calibration_loss"   # the study maximises; its trial values are -loss
HUB_FALLBACK_NOTE = ("hub heights: this pawjump's results carry no jump_height_hub_m; taken as the tyre "
                     "crossing height + the wheel radius where the paths cross (0 without a crossing)")


class CalibrationError(ValueError):
    """A targets file, a range or a calibration setting is wrong; the message names it, in one line."""


# ------------------------------------------------------------------------------------------- targets

@dataclass(frozen=True)
class JumpTarget:
    name: str
    params: JumpParams
    set_name: str
    height_m: float
    convention: str = "tyre"
    tolerance_m: float = HEIGHT_TOLERANCE_M
    weight: float = 1.0
    source: str = ""


@dataclass(frozen=True)
class WheelTarget:
    name: str
    params: JumpParams
    set_name: str
    value_rad_s: float
    metric: str = "max_rear_wheel_speed_rad_s"
    tolerance_rad_s: float = WHEEL_TOLERANCE_RAD_S
    weight: float = 1.0
    source: str = ""


@dataclass(frozen=True)
class SeriesTarget:
    name: str
    params: JumpParams
    set_name: str
    csv: str
    time_s: np.ndarray = field(repr=False)
    columns: dict[str, np.ndarray] = field(repr=False)      # trace-style column name -> values
    tolerances: dict[str, float] = field(default_factory=dict)   # quantity -> tolerance
    weight: float = 1.0
    source: str = ""


@dataclass(frozen=True)
class BeltTarget:
    name: str
    csv: str
    time_s: np.ndarray = field(repr=False)       # s since the motors switched off
    angle_rad: np.ndarray = field(repr=False)    # shaft angle at the leg relative to its unstretched angle
    threshold_nm: float | None = None
    gearbox_loss: bool = True
    tolerance_rad: float = BELT_TOLERANCE_RAD
    weight: float = 1.0
    source: str = ""


@dataclass(frozen=True)
class Targets:
    name: str
    path: str
    description: str
    jumps: tuple[JumpTarget, ...] = ()
    wheels: tuple[WheelTarget, ...] = ()
    series: tuple[SeriesTarget, ...] = ()
    belt: BeltTarget | None = None
    ranges: dict[str, tuple[float, float]] = field(default_factory=dict)
    sha256: str = ""

    def param_sets(self) -> dict[str, JumpParams]:
        """Every parameter set a target needs, by its name (each is simulated once per robot)."""
        out: dict[str, JumpParams] = {}
        for t in (*self.jumps, *self.wheels, *self.series):
            out[t.set_name] = t.params
        return out

    def rows(self) -> list[tuple[str, float, str]]:
        """(name, target value in SI, unit) of every target, in file order."""
        out = [(t.name, t.height_m, "m") for t in self.jumps]
        out += [(t.name, t.value_rad_s, "rad/s") for t in self.wheels]
        out += [(t.name, 0.0, "RMS/tolerance") for t in self.series]
        if self.belt is not None:
            out.append((self.belt.name, 0.0, "rad RMS"))
        return out


_TOP_KEYS = ("name", "description", "source", "jump", "wheel_speed", "series", "belt", "ranges")
_JUMP_KEYS = ("name", "preset", "params", "height_m", "convention", "tolerance_m", "weight", "source")
_WHEEL_KEYS = ("name", "preset", "params", "value_rad_s", "metric", "tolerance_rad_s", "weight", "source")
_SERIES_KEYS = ("name", "preset", "params", "csv", "tolerance", "weight", "source")
_BELT_KEYS = ("name", "csv", "threshold_nm", "gearbox_loss", "tolerance_rad", "weight", "source")
_SERIES_COLUMN = re.compile(r"^(hip_angle_rad|wheel_speed_rad_s|leg_length_m|leg_compression_m)_(fl|fr|rl|rr)$")


def _refuse_unknown(where: str, table: Mapping[str, Any], allowed: Sequence[str]) -> None:
    if not isinstance(table, Mapping):
        raise CalibrationError(f"{where}: expected a table, got {type(table).__name__}")
    for key in table:
        if key not in allowed:
            raise CalibrationError(f"{where}: unknown field {key!r} (allowed: {', '.join(allowed)})")


def _number(where: str, key: str, value: Any, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise CalibrationError(f"{where}: {key} must be a finite number, got {value!r}")
    if positive and not float(value) > 0.0:
        raise CalibrationError(f"{where}: {key} must be positive, got {value!r}")
    return float(value)


def _params(where: str, entry: Mapping[str, Any]) -> tuple[str, JumpParams]:
    if ("preset" in entry) == ("params" in entry):
        raise CalibrationError(f"{where}: give either preset (one of {', '.join(PRESETS)}) or params (the eight "
                               "jump parameters), not both or neither")
    if "preset" in entry:
        name = entry["preset"]
        if name not in PRESETS:
            raise CalibrationError(f"{where}: unknown preset {name!r} (allowed: {', '.join(PRESETS)})")
        return str(name), PRESETS[name]
    values = entry["params"]
    names = [p.name for p in JUMP_PARAMETERS]
    _refuse_unknown(f"{where} params", values, names)
    missing = [n for n in names if n not in values]
    if missing:
        raise CalibrationError(f"{where} params: missing {', '.join(missing)} (all eight are needed)")
    try:
        params = JumpParams.from_mapping({n: _number(f"{where} params", n, values[n]) for n in names})
    except ParameterError as exc:
        raise CalibrationError(f"{where} params: {exc}") from None
    label = ",".join(f"{n}={values[n]:g}" for n in names)
    return label, params


def _read_csv(where: str, path: Path) -> tuple[list[str], np.ndarray]:
    if not path.is_file():
        raise CalibrationError(f"{where}: csv file {str(path)!r} does not exist")
    with path.open(newline="") as fh:
        rows = list(csv.reader(row for row in fh if row.strip() and not row.lstrip().startswith("#")))
    if len(rows) < 3:
        raise CalibrationError(f"{where}: csv {path.name} needs a header and at least two rows")
    header = [h.strip() for h in rows[0]]
    try:
        data = np.array([[float(v) for v in r] for r in rows[1:]], dtype=float)
    except ValueError as exc:
        raise CalibrationError(f"{where}: csv {path.name}: a value is not a number ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(header) or not np.all(np.isfinite(data)):
        raise CalibrationError(f"{where}: csv {path.name}: every row needs {len(header)} finite numbers")
    if "time_s" not in header:
        raise CalibrationError(f"{where}: csv {path.name} has no time_s column")
    t = data[:, header.index("time_s")]
    if np.any(np.diff(t) <= 0):
        raise CalibrationError(f"{where}: csv {path.name}: time_s must increase strictly")
    return header, data


def _targets_text(targets: str | Path) -> tuple[str, str, Path | None]:
    """(text, the path shown, the folder CSV paths are relative to) of a bundled name or a file."""
    name = str(targets)
    if name in BUNDLED_TARGETS:
        res = resources.files("pawjump.robots").joinpath("targets", BUNDLED_TARGETS[name])
        return res.read_text(), f"bundled targets/{BUNDLED_TARGETS[name]}", None
    path = Path(name)
    if not path.is_file():
        raise CalibrationError(f"targets: {name!r} is neither a bundled targets file ({', '.join(BUNDLED_TARGETS)}) "
                               f"nor a TOML file (it {'does not exist' if not path.exists() else 'is not a file'})")
    return path.read_text(), str(path), path.parent


def load_targets(targets: str | Path) -> Targets:
    """The targets a bundled name (``thesis``, ``robot``) or a TOML file lists; CalibrationError (one line
    naming the field) on anything unknown or malformed."""
    text, shown, folder = _targets_text(targets)
    try:
        data = tomlfile.loads(text, source=shown)
    except tomlfile.TomlFileError as exc:
        raise CalibrationError(str(exc)) from None
    where = f"targets {shown}"
    _refuse_unknown(where, data, _TOP_KEYS)
    jumps, wheels, series = [], [], []
    for i, entry in enumerate(_entries(where, data, "jump")):
        w = f"{where} [[jump]] {i + 1}"
        _refuse_unknown(w, entry, _JUMP_KEYS)
        set_name, params = _params(w, entry)
        if "height_m" not in entry:
            raise CalibrationError(f"{w}: height_m is missing")
        convention = entry.get("convention", "tyre")
        if convention not in CONVENTIONS:
            raise CalibrationError(f"{w}: convention must be one of {', '.join(CONVENTIONS)}, got {convention!r}")
        jumps.append(JumpTarget(
            name=str(entry.get("name", f"{set_name} jump height ({convention})")), params=params, set_name=set_name,
            height_m=_number(w, "height_m", entry["height_m"]), convention=convention,
            tolerance_m=_number(w, "tolerance_m", entry.get("tolerance_m", HEIGHT_TOLERANCE_M), positive=True),
            weight=_number(w, "weight", entry.get("weight", 1.0)), source=str(entry.get("source", ""))))
    for i, entry in enumerate(_entries(where, data, "wheel_speed")):
        w = f"{where} [[wheel_speed]] {i + 1}"
        _refuse_unknown(w, entry, _WHEEL_KEYS)
        set_name, params = _params(w, entry)
        if "value_rad_s" not in entry:
            raise CalibrationError(f"{w}: value_rad_s is missing")
        metric = entry.get("metric", WHEEL_METRICS[0])
        if metric not in WHEEL_METRICS:
            raise CalibrationError(f"{w}: metric must be one of {', '.join(WHEEL_METRICS)}, got {metric!r}")
        wheels.append(WheelTarget(
            name=str(entry.get("name", f"{set_name} {metric}")), params=params, set_name=set_name,
            value_rad_s=_number(w, "value_rad_s", entry["value_rad_s"]), metric=metric,
            tolerance_rad_s=_number(w, "tolerance_rad_s", entry.get("tolerance_rad_s", WHEEL_TOLERANCE_RAD_S), positive=True),
            weight=_number(w, "weight", entry.get("weight", 1.0)), source=str(entry.get("source", ""))))
    for i, entry in enumerate(_entries(where, data, "series")):
        series.append(_series_target(f"{where} [[series]] {i + 1}", entry, folder))
    belt = None
    if "belt" in data:
        belt = _belt_target(f"{where} [belt]", data["belt"], folder)
    ranges = {}
    if "ranges" in data:
        table = data["ranges"]
        if not isinstance(table, Mapping):
            raise CalibrationError(f"{where} [ranges]: expected a table of NAME = [LO, HI]")
        for name, pair in table.items():
            ranges[name] = _range_pair(f"{where} [ranges]", name, pair)
    if not (jumps or wheels or series or belt):
        raise CalibrationError(f"{where}: lists no target (needs [[jump]], [[wheel_speed]], [[series]] or [belt])")
    names = [r[0] for r in Targets("", "", "", tuple(jumps), tuple(wheels), tuple(series), belt).rows()]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise CalibrationError(f"{where}: target name {twice[0]!r} appears twice")
    return Targets(name=str(data.get("name", Path(shown).stem)), path=shown, description=str(data.get("description", "")),
                   jumps=tuple(jumps), wheels=tuple(wheels), series=tuple(series), belt=belt, ranges=ranges,
                   sha256=hashlib.sha256(text.encode()).hexdigest()[:16])


def _entries(where: str, data: Mapping[str, Any], key: str) -> list[Mapping[str, Any]]:
    value = data.get(key, [])
    if isinstance(value, Mapping):
        value = [value]
    if not isinstance(value, list):
        raise CalibrationError(f"{where}: {key} must be an array of tables ([[{key}]])")
    return value


def _range_pair(where: str, name: str, pair: Any) -> tuple[float, float]:
    if not isinstance(pair, list) or len(pair) != 2:
        raise CalibrationError(f"{where}: {name} must be [LO, HI], got {pair!r}")
    lo, hi = (_number(where, name, v) for v in pair)
    return lo, hi


def _series_target(where: str, entry: Mapping[str, Any], folder: Path | None) -> SeriesTarget:
    _refuse_unknown(where, entry, _SERIES_KEYS)
    set_name, params = _params(where, entry)
    if "csv" not in entry:
        raise CalibrationError(f"{where}: csv is missing")
    path = Path(entry["csv"]) if folder is None else folder / entry["csv"]
    header, data = _read_csv(where, path)
    columns = {}
    for j, name in enumerate(header):
        if name == "time_s":
            continue
        if not _SERIES_COLUMN.match(name):
            raise CalibrationError(f"{where}: csv {path.name}: unknown column {name!r} (allowed: time_s and "
                                   f"{{{', '.join(SERIES_TOLERANCES)}}}_{{{', '.join(LEGS)}}})")
        columns[name] = data[:, j]
    if not columns:
        raise CalibrationError(f"{where}: csv {path.name} has no column besides time_s")
    tolerances = dict(SERIES_TOLERANCES)
    given = entry.get("tolerance", {})
    _refuse_unknown(f"{where} tolerance", given, tuple(SERIES_TOLERANCES))
    tolerances.update({k: _number(f"{where} tolerance", k, v, positive=True) for k, v in given.items()})
    return SeriesTarget(name=str(entry.get("name", f"{set_name} time series ({path.name})")), params=params,
                        set_name=set_name, csv=str(path), time_s=data[:, header.index("time_s")], columns=columns,
                        tolerances=tolerances, weight=_number(where, "weight", entry.get("weight", 1.0)),
                        source=str(entry.get("source", "")))


def _belt_target(where: str, entry: Mapping[str, Any], folder: Path | None) -> BeltTarget:
    _refuse_unknown(where, entry, _BELT_KEYS)
    if "csv" not in entry:
        raise CalibrationError(f"{where}: csv is missing")
    path = Path(entry["csv"]) if folder is None else folder / entry["csv"]
    header, data = _read_csv(where, path)
    if "shaft_angle_rad" not in header:
        raise CalibrationError(f"{where}: csv {path.name} needs the columns time_s (s since the motors switched "
                               "off) and shaft_angle_rad")
    extra = [h for h in header if h not in ("time_s", "shaft_angle_rad")]
    if extra:
        raise CalibrationError(f"{where}: csv {path.name}: unknown column {extra[0]!r} (allowed: time_s, shaft_angle_rad)")
    gearbox = entry.get("gearbox_loss", True)
    if not isinstance(gearbox, bool):
        raise CalibrationError(f"{where}: gearbox_loss must be true or false, got {gearbox!r}")
    threshold = entry.get("threshold_nm")
    return BeltTarget(name=str(entry.get("name", f"belt ring-down ({path.name})")), csv=str(path),
                      time_s=data[:, header.index("time_s")], angle_rad=data[:, header.index("shaft_angle_rad")],
                      threshold_nm=None if threshold is None else _number(where, "threshold_nm", threshold, positive=True),
                      gearbox_loss=gearbox,
                      tolerance_rad=_number(where, "tolerance_rad", entry.get("tolerance_rad", BELT_TOLERANCE_RAD), positive=True),
                      weight=_number(where, "weight", entry.get("weight", 1.0)), source=str(entry.get("source", "")))


# ---------------------------------------------------------------------------------------------- space

_META = {f.name: f.metadata for f in dc_fields(RobotSpec)}


def Dimension(name: str, lower: float, upper: float, log: bool, unit: str) -> Parameter:   # noqa: N802 (the API's name)
    """One searched robot field: a `pawjump.parameters.Parameter` (the one parameter type) without a
    default, searched on a log10 scale where ``log``."""
    return Parameter(name, unit, lower, upper, log=log)


def allowed_range(name: str) -> tuple[float, float]:
    low, high, _ = _META[name]["range"]
    return float(low), float(high)


def _allowed_text(name: str) -> str:
    low, high, inclusive = _META[name]["range"]
    return f"{'[' if inclusive else '('}{low:g}, {high:g}] {_META[name]['unit']}".rstrip()


def parse_range(text: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LO,HI`` (the CLI's ``--range``); CalibrationError naming the field on a malformed one."""
    name, sep, rest = text.partition("=")
    name = name.strip()
    parts = rest.split(",")
    if not sep or not name or len(parts) != 2:
        raise CalibrationError(f"range: expected NAME=LO,HI, got {text!r}")
    try:
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise CalibrationError(f"range {name}: LO and HI must be numbers, got {rest!r}") from None
    return name, (lo, hi)


def check_range(name: str, lo: float, hi: float, calibratable: Sequence[str], *, what: str = "range") -> None:
    """A range of a calibratable field inside its allowed range; CalibrationError naming both otherwise."""
    if name not in FIELD_NAMES:
        raise CalibrationError(f"{what} {name}: unknown robot field")
    if name not in calibratable:
        reason = ("is not a number" if name not in NUMERIC_FIELDS or name == "body_inertia_kg_m2" else
                  "is drawn by the robustness study, not calibrated" if name == "battery_voltage_v" else
                  "comes from a thesis table, not calibrated")
        raise CalibrationError(f"{what} {name}: {reason}; calibratable: {', '.join(calibratable)}")
    low, high, inclusive = _META[name]["range"]
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise CalibrationError(f"{what} {name}: LO must not exceed HI, got {lo:g},{hi:g} (allowed range {_allowed_text(name)})")
    if lo < low or (lo == low and not inclusive) or hi > high:
        raise CalibrationError(f"{what} {name}: {lo:g},{hi:g} is outside its allowed range {_allowed_text(name)}")


def calibratable_fields(robot: RobotSpec, sources: Mapping[str, str]) -> tuple[str, ...]:
    """The robot's uncertain scalar fields (not from a thesis table, not the battery, not a tuple)."""
    return tuple(n for n in uncertain_fields(sources) if not isinstance(getattr(robot, n), tuple))


def search_dimensions(robot: RobotSpec, sources: Mapping[str, str], targets: Targets | None = None,
                      ranges: Mapping[str, tuple[float, float]] | None = None,
                      free: Sequence[str] | None = None) -> tuple[list[Parameter], dict[str, float]]:
    """(the searched dimensions, the fields held at a value by a range LO = HI).

    Each uncertain field's allowed range, narrowed by the targets' ``[ranges]``, then by ``ranges``
    (``--range``); ``free`` (None: every uncertain field) chooses which are searched.
    """
    names = calibratable_fields(robot, sources)
    ranges = dict(ranges or {})
    file_ranges = dict(targets.ranges) if targets is not None else {}
    for name, (lo, hi) in file_ranges.items():
        if name in FIELD_NAMES and name not in names:
            continue   # a thesis value of this robot: the file's range is for a robot where it is uncertain
        check_range(name, lo, hi, names, what=f"targets {targets.path} [ranges]")
    for name, (lo, hi) in ranges.items():
        check_range(name, lo, hi, names)
    if free is not None:
        for name in free:
            if name not in names:
                check_range(name, 0.0, 0.0, names, what="free")   # raises, naming why
        chosen = [n for n in names if n in set(free) or n in ranges]
    else:
        chosen = list(names)
    dims, held = [], {}
    for name in chosen:
        lo, hi = allowed_range(name)
        if name in file_ranges:   # the physical range the targets' robot was measured in
            lo, hi = max(lo, file_ranges[name][0]), min(hi, file_ranges[name][1])
        if name in ranges:        # --range: replaces it (inside the allowed range, checked above)
            lo, hi = ranges[name]
        if lo == hi:
            held[name] = lo
            continue
        if not math.isfinite(hi):
            hi = max(abs(getattr(robot, name)) * 10.0, lo + 1.0)
        if lo <= 0.0 and not _META[name]["range"][2]:
            lo = math.nextafter(0.0, 1.0) if hi > 0 else lo
        log = lo > 0.0 and hi / lo >= LOG_SCALE_RATIO
        dims.append(Dimension(name, float(lo), float(hi), log, _META[name]["unit"]))
    if not dims:
        raise CalibrationError("calibrate: nothing to search (every chosen field is held by a range LO = HI)")
    return dims, held


# ------------------------------------------------------------------------------------------ measuring

@dataclass(frozen=True)
class Measurement:
    """What one robot achieves on every target (SI), the loss and the tie-breaker's share."""

    achieved: dict[str, float]
    loss: float
    shaping: float
    hub_fallback: bool = False
    invalid: str | None = None


def engine_simulator(engine: str) -> Callable[..., Any]:
    """The ``simulate`` of an engine; CalibrationError in one line when it is not available here."""
    if engine not in ENGINES:
        raise CalibrationError(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
    from pawjump.runs.jump import simulate

    if engine == "mujoco":
        return simulate
    if "engine" not in inspect.signature(simulate).parameters:
        raise CalibrationError("engine: drake is not available in this pawjump (no Drake engine behind "
                               "simulate); use --engine mujoco")
    try:
        from pawjump.plant.drake_engine import check_engine
        check_engine("drake")
    except ImportError:
        raise CalibrationError("engine: drake is not available in this pawjump (no Drake engine module); "
                               "use --engine mujoco") from None
    except Exception as exc:   # EngineUnavailable: Drake not installed
        raise CalibrationError(f"engine: drake is not available: {exc}") from None

    def drake_simulate(params, **kwargs):
        return simulate(params, engine="drake", **kwargs)

    return drake_simulate


def _hub_height(result, robot: RobotSpec) -> tuple[float, bool]:
    hub = result.metrics.get("jump_height_hub_m")
    if hub is not None:
        return float(hub), False
    tyre = float(result.jump_height_m)
    return (tyre + robot.wheel_radius_m if tyre > 0.0 else 0.0), True


def _cg_rise(trace) -> float:
    from pawjump.parameters import ACCELERATION_TIME_S

    t = trace.time_s
    z = trace["cg_z_m"]
    start = int(np.searchsorted(t, ACCELERATION_TIME_S))
    if start >= len(z):
        return 0.0
    return float(max(z[start:].max() - z[start], 0.0))


def _series_z2(target: SeriesTarget, trace, robot: RobotSpec) -> float:
    t = trace.time_s
    total = 0.0
    for column, measured in target.columns.items():
        m = _SERIES_COLUMN.match(column)
        quantity, leg = m.group(1), m.group(2)
        if quantity == "leg_length_m":
            sim = robot.leg_length_m - trace[f"leg_compression_m_{leg}"]
        else:
            sim = trace[f"{quantity}_{leg}"]
        rms = float(np.sqrt(np.mean((np.interp(target.time_s, t, sim) - measured) ** 2)))
        total += (rms / target.tolerances[quantity]) ** 2
    return total / len(target.columns)


def _belt_rms(target: BeltTarget, robot: RobotSpec) -> float:
    from pawjump.runs.belt_rig import BeltTestParams, run_belt_test

    a0 = float(target.angle_rad[0])
    threshold = target.threshold_nm or max(robot.belt_stiffness_nm_rad * abs(a0), 1e-3)
    ring = float(min(max(target.time_s[-1] + 0.01, 0.05), 10.0))
    trace = run_belt_test(robot, BeltTestParams(threshold_nm=threshold, ring_down_s=ring, gearbox_loss=target.gearbox_loss))
    after = trace.time_s >= trace.switch_off_s
    t = trace.time_s[after] - trace.switch_off_s
    sim = trace.shaft_angle_rad[after, 0]
    sim = sim * (1.0 if sim[0] >= 0 else -1.0)
    measured = target.angle_rad * (1.0 if a0 >= 0 else -1.0)
    return float(np.sqrt(np.mean((np.interp(target.time_s, t, sim) - measured) ** 2)))


def measure(robot: RobotSpec, targets: Targets, *, engine: str = "mujoco", timestep_s: float | None = None) -> Measurement:
    """Run every parameter set the targets need on ``robot`` and score each target (loss: module doc)."""
    from pawjump.runs.jump import Scenario, jump_only

    simulate = engine_simulator(engine)
    scenario = jump_only(Scenario() if timestep_s is None else Scenario(timestep_s=timestep_s))
    need_trace = {t.set_name for t in (*targets.jumps, *targets.series)}
    results = {name: simulate(params, robot=robot, scenario=scenario, keep_trace=name in need_trace)
               for name, params in targets.param_sets().items()}
    achieved: dict[str, float] = {}
    loss = shaping = 0.0
    fallback = False
    for t in targets.jumps:
        r = results[t.set_name]
        if t.convention == "tyre":
            h = float(r.jump_height_m)
        else:
            h, used = _hub_height(r, robot)
            fallback = fallback or used
        achieved[t.name] = h
        loss += t.weight * ((h - t.height_m) / t.tolerance_m) ** 2
        if r.metrics.get("takeoff_time_s") is None and r.trace is not None:
            s = t.weight * SHAPING_WEIGHT * (1.0 - math.tanh(_cg_rise(r.trace) / SHAPING_RISE_M))
            shaping += s
    for t in targets.wheels:
        v = results[t.set_name].metrics.get(t.metric)
        v = float(v) if v is not None and math.isfinite(v) else 0.0
        achieved[t.name] = v
        loss += t.weight * ((v - t.value_rad_s) / t.tolerance_rad_s) ** 2
    for t in targets.series:
        z2 = _series_z2(t, results[t.set_name].trace, robot)
        achieved[t.name] = math.sqrt(z2)
        loss += t.weight * z2
    if targets.belt is not None:
        rms = _belt_rms(targets.belt, robot)
        achieved[targets.belt.name] = rms
        loss += targets.belt.weight * (rms / targets.belt.tolerance_rad) ** 2
    return Measurement(achieved=achieved, loss=float(loss + shaping), shaping=float(shaping), hub_fallback=fallback)


def _invalid(targets: Targets, reason: str) -> Measurement:
    return Measurement(achieved={n: 0.0 for n, _, _ in targets.rows()}, loss=INVALID_LOSS, shaping=0.0, invalid=reason)


@dataclass
class CalibrationObjective:
    """``objective(param_sets) -> list[Evaluation]`` for the driver: each candidate's loss averaged over
    itself and ``copies`` perturbed copies (the same draws for every candidate: a smooth function of the
    values). The trial value is -loss (the store's studies maximise)."""

    base: RobotSpec
    targets: Targets
    held: dict[str, float] = field(default_factory=dict)
    perturb: float = DEFAULT_PERTURB
    copies: int = DEFAULT_COPIES
    seed: int = 0
    engine: str = "mujoco"
    timestep_s: float | None = None

    def robot(self, values: Mapping[str, float]) -> RobotSpec:
        return self.base.replace(**{**self.held, **values})

    def conditions(self, values: Mapping[str, float]) -> list[RobotSpec]:
        robot = self.robot(values)
        if self.copies <= 0 or self.perturb <= 0:
            return [robot]
        drawn = perturbed_conditions(robot, self.copies, self.perturb, self.seed, fields=list(values))
        return [robot] + [r for r, _ in drawn]

    def evaluate_one(self, values: Mapping[str, float]) -> tuple[float, list[Measurement]]:
        try:
            robots = self.conditions(values)
        except RobotSpecError as exc:
            return INVALID_LOSS, [_invalid(self.targets, str(exc))]
        found = []
        for robot in robots:
            try:
                found.append(measure(robot, self.targets, engine=self.engine, timestep_s=self.timestep_s))
            except RobotSpecError as exc:
                found.append(_invalid(self.targets, str(exc)))
        return float(np.mean([m.loss for m in found])), found

    def __call__(self, param_sets: list[dict[str, float]]) -> list[Evaluation]:
        out = []
        for values in param_sets:
            loss, found = self.evaluate_one(values)
            mean = {n: float(np.mean([m.achieved.get(n, 0.0) for m in found])) for n, _, _ in self.targets.rows()}
            metrics: dict[str, Any] = {"calibration_loss": loss, "nominal_loss": found[0].loss,
                                       "shaping": float(np.mean([m.shaping for m in found]))}
            metrics.update({f"achieved: {n}": v for n, v in mean.items()})
            invalid = next((m.invalid for m in found if m.invalid), None)
            if invalid:
                metrics["invalid"] = invalid
            height = mean.get(self.targets.jumps[0].name, 0.0) if self.targets.jumps else 0.0
            out.append(Evaluation(height_m=height, failed=False, metrics=metrics, value=-loss))
        return out


# ---------------------------------------------------------------------------------------- optimizer

class ScaledCMAES:
    """CMA-ES (`pawjump.optimize.cmaes.CMAES`) in the search scale of each dimension (log10 where the
    range spans a decade), asking and told in the robot's own values: the driver stores those."""

    name = "cmaes"

    def __init__(self, dims: Sequence[Parameter], start: Mapping[str, float], *, population: int, seed: int,
                 sigma0: float) -> None:
        self.dims = list(dims)
        self.space = SearchSpace(tuple(Variable(d.name, d.lower, d.upper) for d in self.dims))
        internal = SearchSpace(tuple(Variable(d.name, *d.search_bounds) for d in self.dims))
        x0 = {d.name: d.to_search(min(max(start[d.name], d.lower), d.upper)) for d in self.dims}
        self._inner = CMAES(internal, population=population, seed=seed, start=x0, sigma0=sigma0,
                            stop_rules=StopRules(generations=None))
        self._asked_internal: list[dict[str, float]] | None = None

    @property
    def generation(self) -> int:
        return self._inner.generation

    def ask(self) -> list[dict[str, float]]:
        self._asked_internal = self._inner.ask()
        return [{d.name: min(max(d.from_search(x[d.name]), d.lower), d.upper) for d in self.dims}
                for x in self._asked_internal]

    def tell(self, param_sets, heights) -> None:
        self._inner.tell(self._asked_internal, heights)
        self._asked_internal = None

    def stop(self) -> dict[str, Any]:
        return self._inner.stop()

    @property
    def result(self):
        return self._inner.result


# -------------------------------------------------------------------------------------------- output

def _toml_value(value: Any) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


def _robot_text(robot: RobotSpec, robot_arg: str | Path | RobotSpec | None) -> str:
    """The base robot's TOML text (its file, or one written from the spec with every source unspecified)."""
    if not isinstance(robot_arg, RobotSpec):
        name = "paw" if robot_arg is None else str(robot_arg)
        if name in BUNDLED_ROBOTS:
            return resources.files("pawjump.robots").joinpath(BUNDLED_ROBOTS[name]).read_text()
        if Path(name).is_file():
            return Path(name).read_text()
    return "".join(f"{f} = {_toml_value(getattr(robot, f))}\n" for f in FIELD_NAMES)


_LINE_KEY = re.compile(r"^(\s*)([A-Za-z0-9_]+)(\s*=\s*)([^#\n]*?)(\s*)(#.*)?$")


def calibrated_toml(base_text: str, changes: Mapping[str, Any], sources: Mapping[str, str], header: Sequence[str]) -> str:
    """``base_text`` with each changed field's value (and its trailing source comment) replaced, fields
    the base file lacks appended, and ``header`` (comment lines) on top."""
    done: set[str] = set()
    lines = []
    for line in base_text.splitlines():
        m = _LINE_KEY.match(line)
        if m and m.group(2) in changes and m.group(2) not in done and "[" not in m.group(4):
            name = m.group(2)
            comment = f"   # {sources[name]}" if sources.get(name) else ""
            line = f"{m.group(1)}{name}{m.group(3)}{_toml_value(changes[name])}{comment}"
            done.add(name)
        lines.append(line)
    rest = [n for n in changes if n not in done]
    if rest:
        lines.append("")
        lines.append("# fields the base file did not set (their defaults), set by the calibration")
        lines += [f"{n} = {_toml_value(changes[n])}" + (f"   # {sources[n]}" if sources.get(n) else "") for n in rest]
    return "\n".join([*(f"# {h}" if h else "#" for h in header), *lines]) + "\n"


# ------------------------------------------------------------------------------------------- the run

@dataclass(frozen=True)
class TargetRow:
    name: str
    target: float
    achieved: float
    unit: str
    achieved_perturbed: float

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "target": self.target, "achieved": self.achieved, "unit": self.unit,
                "achieved_perturbed_mean": self.achieved_perturbed}


@dataclass(frozen=True)
class CalibrationResult:
    targets: Targets
    robot_file: str
    values: dict[str, float]              # the calibrated values (searched ones)
    start_values: dict[str, float]
    held: dict[str, float]
    dims: tuple[Parameter, ...]
    loss: float                           # the best candidate's loss averaged over the perturbations
    nominal_loss: float                   # its loss at the nominal values (the written robot)
    rows: tuple[TargetRow, ...]
    at_bounds: dict[str, str]             # name -> "lower" | "upper"
    evaluations: int
    new_evaluations: int
    replayed_evaluations: int
    storage: str
    study: str
    seed: int
    engine: str
    wall_time_s: float
    notes: tuple[str, ...] = ()
    start_loss: float | None = None       # the robot as given (values clipped into the ranges), nominal

    def as_dict(self) -> dict[str, Any]:
        return {
            "targets": [r.as_dict() for r in self.rows], "loss": self.loss, "nominal_loss": self.nominal_loss,
            "evaluations": self.evaluations, "new_evaluations": self.new_evaluations,
            "replayed_evaluations": self.replayed_evaluations, "at_bounds": list(self.at_bounds),
            "at_bound_sides": self.at_bounds, "robot_file": self.robot_file, "targets_file": self.targets.path,
            "values": self.values, "start_values": self.start_values, "held": self.held,
            "ranges": {d.name: [d.lower, d.upper] for d in self.dims},
            "log_scaled": [d.name for d in self.dims if d.log],
            "storage": self.storage, "study": self.study, "seed": self.seed, "engine": self.engine,
            "start_loss": self.start_loss, "wall_time_s": self.wall_time_s, "notes": list(self.notes),
        }


def at_bounds(values: Mapping[str, float], dims: Sequence[Parameter], fraction: float = AT_BOUND_FRACTION) -> dict[str, str]:
    """Each value within ``fraction`` of its searched range (in the search scale) of a bound."""
    out = {}
    for d in dims:
        f = d.fraction(values[d.name])
        if f <= fraction:
            out[d.name] = "lower"
        elif f >= 1.0 - fraction:
            out[d.name] = "upper"
    return out


def calibrate(
    targets: str | Path | Targets,
    *,
    robot: str | Path | RobotSpec | None = None,
    out: str | Path,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    free: Sequence[str] | None = None,
    evaluations: int = 120,
    seed: int = 0,
    storage: str | None = None,
    study: str | None = None,
    engine: str = "mujoco",
    population: int = DEFAULT_POPULATION,
    sigma0: float = DEFAULT_SIGMA0,
    perturb: float = DEFAULT_PERTURB,
    copies: int = DEFAULT_COPIES,
    workers: int = 2,
    timestep_s: float | None = None,
    on_generation: Callable[[Any], None] | None = None,
    now: _dt.datetime | None = None,
) -> CalibrationResult:
    """Calibrate ``robot``'s uncertain values against ``targets`` and write the calibrated robot to ``out``.

    The study (``storage``: an SQLAlchemy URL or SQLite path, default the SQLite file beside ``out`` with
    the suffix ``.db``; ``study``: default ``calibrate``) is continued when it exists and was started with
    the same settings: its stored candidates are replayed, not re-run.
    """
    from pawjump.optimize import driver
    from pawjump.optimize.evaluators import InlineEvaluator, LocalThreadEvaluator
    from pawjump.study import store
    from pawjump.study.provenance import run_provenance, robot_sha256

    started = time.perf_counter()
    if int(evaluations) != evaluations or evaluations < 1:
        raise CalibrationError(f"evaluations: must be a positive integer, got {evaluations}")
    if not (0.0 <= perturb <= 0.2):
        raise CalibrationError(f"perturb: must be in [0, 0.2] (relative), got {perturb}")
    if int(copies) != copies or copies < 0:
        raise CalibrationError(f"copies: must be a non-negative integer, got {copies}")
    engine_simulator(engine)   # refuses an engine that is not here, before any work
    tg = targets if isinstance(targets, Targets) else load_targets(targets)
    try:
        base = load_robot(robot)
        sources = dict(robot_sources(robot)) if not isinstance(robot, RobotSpec) else {n: "" for n in FIELD_NAMES}
    except RobotSpecError as exc:
        raise CalibrationError(str(exc)) from None
    dims, held = search_dimensions(base, sources, tg, ranges, free)
    out = Path(out)
    storage_arg = storage if storage else str(out.with_suffix(".db"))
    study_name = study or "calibrate"
    start = {d.name: float(getattr(base, d.name)) for d in dims}
    optimizer = ScaledCMAES(dims, start, population=population, seed=seed, sigma0=sigma0)
    objective = CalibrationObjective(base, tg, held=held, perturb=perturb, copies=copies, seed=seed, engine=engine,
                                     timestep_s=timestep_s)
    config = {"command": "calibrate", "targets": tg.path, "targets_sha256": tg.sha256, "robot": base.name,
              "robot_sha256": robot_sha256(base), "space": [[d.name, d.lower, d.upper, d.log] for d in dims],
              "held": held, "seed": seed, "population": population, "sigma0": sigma0, "perturb": perturb,
              "copies": copies, "engine": engine, "timestep_s": timestep_s}
    url = store.storage_url(storage_arg)
    storage_obj = store.open_storage(url)
    resume = store.study_exists(storage_obj, study_name)
    try:
        st = store.open_study(storage_obj, study_name, config=config, resume=resume, objective_name=OBJECTIVE_NAME,
                              provenance=run_provenance(base, timestep_s=timestep_s))
    except store.StoreError as exc:   # an existing study of other settings: say how to start afresh
        raise CalibrationError(f"{exc}; give another --study or --storage to start a new calibration") from None
    evaluator = (InlineEvaluator(objective) if workers <= 0 else LocalThreadEvaluator(objective, workers=workers))
    try:
        run = driver.run(optimizer, evaluator, st, budget=int(evaluations), on_generation=on_generation)
    finally:
        evaluator.close()
    records = store.load_evaluations(st)
    best = max(records, key=lambda r: r.objective_value)
    values = {d.name: float(best.params[d.name]) for d in dims}
    loss = -float(best.objective_value)
    nominal = measure(objective.robot(values), tg, engine=engine, timestep_s=timestep_s)
    try:   # the robot as given (its values clipped into the ranges), at its nominal values
        start_loss = measure(objective.robot(start), tg, engine=engine, timestep_s=timestep_s).loss
    except RobotSpecError:
        start_loss = None
    perturbed_mean = {k: float(v) for k, v in best.metrics.items() if k.startswith("achieved: ")}
    rows = tuple(TargetRow(name, target, nominal.achieved[name], unit, perturbed_mean.get(f"achieved: {name}", math.nan))
                 for name, target, unit in tg.rows())
    bounds = at_bounds(values, dims)
    notes = []
    if nominal.hub_fallback:
        notes.append(HUB_FALLBACK_NOTE)
    if run.evaluations > evaluations:
        notes.append(f"{run.evaluations} evaluations for a budget of {evaluations}: CMA-ES evaluates whole "
                     f"generations of {population}")
    stamp = (now or _dt.datetime.now(_dt.timezone.utc)).strftime("%Y-%m-%d %H:%M UTC")
    result = CalibrationResult(
        targets=tg, robot_file=str(out), values=values, start_values=start, held=held, dims=tuple(dims), loss=loss,
        nominal_loss=nominal.loss, rows=rows, at_bounds=bounds, evaluations=len(records),
        new_evaluations=run.new_evaluations, replayed_evaluations=run.replayed_evaluations, storage=mask_url(url),
        study=study_name, seed=seed, engine=engine, wall_time_s=time.perf_counter() - started, notes=tuple(notes),
        start_loss=start_loss)
    write_robot(result, base, robot, sources, stamp)
    return result


def provenance_header(result: CalibrationResult, base: RobotSpec, stamp: str) -> list[str]:
    from pawjump import __version__

    lines = [f"Calibrated by `pawjump calibrate` (pawjump {__version__}) on {stamp}, from the robot {base.name!r}.",
             f"targets: {result.targets.name} ({result.targets.path}, sha256 {result.targets.sha256})"
             + (f": {' '.join(result.targets.description.split())}" if result.targets.description else ""),
             f"loss {result.loss:.4g} (mean over the candidate and its perturbed copies), {result.nominal_loss:.4g} at "
             f"these values" + (f", {result.start_loss:.4g} for the robot as given" if result.start_loss is not None else "")
             + f"; {result.evaluations} evaluations (CMA-ES, seed {result.seed}, engine {result.engine}); "
             f"study {result.study!r} in {result.storage}",
             "achieved against target (at these values):"]
    for r in result.rows:
        scale, unit = (1e3, "mm") if r.unit == "m" else (1.0, r.unit)
        lines.append(f"  {r.name}: {scale * r.achieved:.4g} {unit} (target {scale * r.target:.4g} {unit})")
    lines.append("searched: " + "; ".join(f"{d.name} [{d.lower:.4g}, {d.upper:.4g}]" + (" log" if d.log else "")
                                          for d in result.dims))
    if result.held:
        lines.append("held: " + ", ".join(f"{k} = {v:.4g}" for k, v in result.held.items()))
    lines.append("at a bound (within 2 % of its range): "
                 + (", ".join(f"{n} at its {side}" for n, side in result.at_bounds.items()) or "none"))
    lines += list(result.notes)
    return lines + [""]


def write_robot(result: CalibrationResult, base: RobotSpec, robot_arg, sources: Mapping[str, str], stamp: str) -> None:
    text = _robot_text(base, robot_arg)
    changes: dict[str, Any] = {**result.held, **result.values}
    new_sources = dict(sources)
    for name in changes:
        d = next((d for d in result.dims if d.name == name), None)
        where = f"range [{d.lower:.4g}, {d.upper:.4g}]" if d else "held by --range"
        new_sources[name] = (f"cal: pawjump calibrate {stamp[:10]} (targets {result.targets.name}), {where}; "
                             f"was {getattr(base, name):.6g}")
    changes["name"] = f"{base.name} (calibrated: {result.targets.name})"
    changes["provenance"] = (f"{base.provenance}; uncertain values calibrated by pawjump calibrate against "
                             f"{result.targets.name} on {stamp[:10]}")
    new_sources["name"] = new_sources["provenance"] = ""
    out_text = calibrated_toml(text, changes, new_sources, provenance_header(result, base, stamp))
    check = tomlfile.loads(out_text, source=result.robot_file)
    from pawjump.robot.spec import robot_from_mapping

    robot_from_mapping(check)   # what is written loads
    Path(result.robot_file).write_text(out_text)
