"""The evaluation store: one Optuna RDB study per optimization run, one trial per evaluation.

One record type in and out: :class:`pawjump.study.record.Evaluation` (the store imports nothing else of pawjump).
Schema (docs/CONTRACTS.md): ``trial.params`` holds the parameter names (plus design variables in design
runs); COMPLETE trials have ``value`` = the optimized value (``jump_height_m`` by default; the study's
metric name says which: ``step_clearance_m``, or a robust statistic such as ``q10(step_clearance_m)``);
``user_attrs`` always hold ``jump_height_m`` and every metric of the evaluation (``step_clearance_m`` among them),
``generation``, ``individual`` (position in the generation's batch), ``optimizer`` and ``wall_time_s``.
Failed simulations are FAIL trials with user_attr ``failure_reason``. The study's user_attr
``pawjump_config`` records the settings a resume must match.

The storage is any SQLAlchemy URL (SQLite file by default), so ``optuna-dashboard URL`` opens it. Only
finished evaluations are written (no RUNNING trials), so a killed run leaves a consistent store.

Writing speed: Optuna's public ``Study.add_trial`` issues a few queries per parameter and attribute
(~20 ms a trial on SQLite, as long as a jump simulation). :func:`add_trials` therefore inserts a batch of
finished trials in one transaction with SQLAlchemy Core on Optuna's own tables, when the storage's
schema is the one this was written and tested against; any other schema falls back to ``add_trial``.
Both paths give identical trials (tests/optimize/test_store.py).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import logging
import math
import warnings
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Iterator, Mapping, Sequence

import numpy as np
import optuna
from optuna.distributions import FloatDistribution, distribution_to_json
from optuna.trial import TrialState

from pawjump.study.record import Evaluation, measures
from pawjump.study.urls import mask_url

if TYPE_CHECKING:
    import pandas as pd

DEFAULT_STORAGE = "sqlite:///pawjump.db"
CONFIG_ATTR = "pawjump_config"
PROVENANCE_ATTR = "pawjump_provenance"   # version, date, robot and step of the run that created the study
COUNT_ATTR = "pawjump_stored_trials"     # trials the store held after pawjump's last write (a resume checks it)
# user_attrs written by the store itself (metrics of the same name are overridden by these)
RESERVED_ATTRS = ("generation", "individual", "optimizer", "wall_time_s", "failure_reason")
# Optuna RDB schema the Core bulk writer was checked against (optuna 4.x-5.x: "v3.2.0.a").
_BULK_SCHEMA_VERSIONS = frozenset({"v3.2.0.a"})


class StoreError(RuntimeError):
    """The store cannot be opened, or a study does not match what the caller asks of it."""


# ---------------------------------------------------------------------------------------------- storage

def storage_url(value: str | None, *, must_exist: bool = False) -> str:
    """The SQLAlchemy URL for ``value``: None gives the default SQLite file; a plain path becomes
    ``sqlite:///<absolute path>``; any other URL is returned as given.

    The one rule for a missing SQLite file: a run may create its store, a reader may not. ``must_exist``
    (what every reader passes) refuses an SQLite file that does not exist, since Optuna would silently
    create an empty one; in-memory SQLite and server URLs are not checked.
    """
    if value is not None and not str(value).strip():
        raise StoreError("storage: an empty URL; give an SQLite file (run.db), an SQLAlchemy URL, "
                         f"or leave --storage out for the default {DEFAULT_STORAGE}")
    try:   # a name too long for the file system (ENAMETOOLONG) is one line too
        if value is None:
            url = DEFAULT_STORAGE
        elif "://" in value:
            url = value
        else:
            url = f"sqlite:///{Path(value).expanduser().resolve()}"
        if must_exist:
            path = _sqlite_path(url)
            if path is not None and not path.is_file():
                raise StoreError(mask_url(f"storage: no SQLite file at {path} (from {value!r})"))
    except OSError as exc:
        raise StoreError(mask_url(f"storage: cannot use {_cut(value)!r}: {exc.strerror or exc}")) from None
    return url


def _cut(text: object, limit: int = 120) -> str:
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def _sqlite_path(url: str) -> Path | None:
    """The file of an ``sqlite:///`` URL; None for in-memory SQLite and other databases."""
    prefix = "sqlite:///"
    if not url.startswith(prefix) or url in ("sqlite://", "sqlite:///:memory:"):
        return None
    if url[len(prefix):].startswith("file:"):   # an SQLite URI (``?uri=true``, e.g. mode=ro): SQLite checks it
        return None
    return Path(url[len(prefix):].split("?", 1)[0])


def open_storage(url: str | None) -> optuna.storages.RDBStorage:
    """Open (creating tables if needed) the RDB storage at ``url``; raises StoreError on any failure."""
    url = storage_url(url)
    _check_sqlite_directory(url)
    engine_kwargs: dict[str, Any] = {}
    if url.startswith("sqlite"):
        engine_kwargs = {"connect_args": {"timeout": 60}}
    try:
        storage = optuna.storages.RDBStorage(url, engine_kwargs=engine_kwargs)
    except Exception as exc:  # sqlalchemy errors, missing DB drivers, bad URLs, refused connections
        raise StoreError(mask_url(f"storage: cannot open {url!r}: {type(exc).__name__}: {_first_line(exc)}")) from None
    if url.startswith("sqlite") and ":memory:" not in url and url != "sqlite://":
        _use_wal(storage)
    return storage


def _use_wal(storage: optuna.storages.RDBStorage) -> None:
    """SQLite in WAL mode with synchronous=NORMAL: a commit costs no fsync (30 ms -> <1 ms a batch here),
    readers (optuna-dashboard, analyses) never block the writer, and a killed process loses nothing
    committed (only a power cut could lose the last batches)."""
    from sqlalchemy import event

    def on_connect(dbapi_connection, _record) -> None:
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute("PRAGMA synchronous=NORMAL")
        cursor.close()

    event.listen(storage.engine, "connect", on_connect)
    storage.engine.dispose()  # connections opened while creating the tables lack the pragmas


def _check_sqlite_directory(url: str) -> None:
    path = _sqlite_path(url)
    try:
        missing = path is not None and not path.parent.is_dir()
    except OSError as exc:   # ENAMETOOLONG
        raise StoreError(f"storage: cannot open {_cut(url)!r}: {exc.strerror or exc}") from None
    if missing:
        raise StoreError(f"storage: cannot open {url!r}: directory {str(path.parent)!r} does not exist")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else ""


def _as_storage(storage: str | optuna.storages.BaseStorage | None) -> optuna.storages.BaseStorage:
    if isinstance(storage, optuna.storages.BaseStorage):
        return storage
    return open_storage(storage)


# ------------------------------------------------------------------------------------------------ study

def study_exists(storage: str | optuna.storages.BaseStorage | None, study_name: str) -> bool:
    storage = _as_storage(storage)
    return any(s.study_name == study_name for s in storage.get_all_studies())


def open_study(
    storage: str | optuna.storages.BaseStorage | None,
    study_name: str,
    *,
    config: Mapping[str, Any],
    resume: bool,
    objective_name: str | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> optuna.Study:
    """Create the study (``resume=False``) or reopen it (``resume=True``) and check its settings.

    ``config`` is the JSON-able description of the run (optimizer, seed, population, space, ...). A new
    study must not exist yet; a resumed one must exist and have been started with the same ``config``.
    ``provenance`` (``pawjump.study.provenance.run_provenance``: version, date, robot, step) is stored with a new
    study; on resume its robot hash must match the stored one (a robot file edited under the same name is
    refused). A resumed study holding fewer trials than it recorded storing (a damaged SQLite file drops
    frames after a bad checksum) says so on stderr before the run goes on.
    """
    storage = _as_storage(storage)
    exists = study_exists(storage, study_name)
    config = _jsonable(dict(config))
    if resume:
        if not exists:
            raise StoreError(f"study: no study named {study_name!r} to resume; run without --resume to start it")
        study = optuna.load_study(study_name=study_name, storage=storage)
        _check_config(study_name, study.user_attrs.get(CONFIG_ATTR), config)
        if provenance is not None:
            _check_robot(study_name, study_provenance(study), provenance)
        _say_lost_trials(study)
        if study.metric_names is None:   # a study written before the objective was named
            name_objective(study, objective_name)
        return study
    if exists:
        n = len(optuna.load_study(study_name=study_name, storage=storage).get_trials(deepcopy=False))
        raise StoreError(
            f"study: {study_name!r} already exists ({n} trials); pass --resume to continue it "
            "or choose another --study name"
        )
    with _quiet():
        study = optuna.create_study(storage=storage, study_name=study_name, direction="maximize")
    study.set_user_attr(CONFIG_ATTR, config)
    if provenance is not None:
        study.set_user_attr(PROVENANCE_ATTR, _jsonable(dict(provenance)))
    name_objective(study, objective_name)
    return study


OBJECTIVE_NAME = "jump_height_m"


def name_objective(study: optuna.Study, name: str | None = None) -> None:
    """Name the study's one objective (default ``jump_height_m``; optuna-dashboard shows it instead of
    "Objective 0"): the value its COMPLETE trials hold."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        study.set_metric_names([name or OBJECTIVE_NAME])


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Without Optuna's INFO line for a created study (the CLI prints its own)."""
    logger = logging.getLogger("optuna")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(level)


def study_config(study: optuna.Study) -> dict[str, Any]:
    return _mapping_attr(study, CONFIG_ATTR)


def study_provenance(study: optuna.Study) -> dict[str, Any]:
    """What the study recorded about the run that created it ({} for a study written before it did)."""
    return _mapping_attr(study, PROVENANCE_ATTR)


def _mapping_attr(study: optuna.Study, key: str) -> dict[str, Any]:
    """A study attribute pawjump wrote as a JSON object; a damaged or edited one is a one-line StoreError."""
    value = study.user_attrs.get(key)
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise StoreError(f"study: {study.study_name!r} has a damaged {key} (a {type(value).__name__}, not an object); "
                         "it was edited outside pawjump: restore the store or start a new --study")
    return dict(value)


def _check_robot(study_name: str, stored: Mapping[str, Any], wanted: Mapping[str, Any]) -> None:
    old, new = stored.get("robot_sha256"), wanted.get("robot_sha256")
    if old and new and old != new:
        raise StoreError(
            f"study: {study_name!r} was started on robot {stored.get('robot_name')!r} with spec SHA-256 {old}; this "
            f"run's robot {wanted.get('robot_name')!r} hashes to {new} (its file changed); resume with the robot "
            "the study was started with, or start a new --study")


def _say_lost_trials(study: optuna.Study) -> None:
    recorded = study.user_attrs.get(COUNT_ATTR)
    if not isinstance(recorded, int) or isinstance(recorded, bool):
        return
    found = len(study.get_trials(deepcopy=False))
    if found < recorded:
        logging.getLogger("pawjump.study").warning(
            f"warning: study {study.study_name!r} holds {found} trials but {recorded} were stored "
            f"({recorded - found} lost, e.g. a damaged SQLite file); the resume runs them again")


def study_metadata(storage: str | optuna.storages.BaseStorage | None, study_name: str) -> dict[str, Any]:
    """``{"config": ..., "provenance": ...}`` of a stored study (read only)."""
    study = optuna.load_study(study_name=study_name, storage=_as_storage(storage))
    return {"config": study_config(study), "provenance": study_provenance(study)}


def _check_config(study_name: str, stored: Mapping[str, Any] | None, wanted: Mapping[str, Any]) -> None:
    if stored is None:
        raise StoreError(f"study: {study_name!r} was not written by pawjump optimize (no {CONFIG_ATTR}); cannot resume it")
    if not isinstance(stored, Mapping):
        raise StoreError(f"study: {study_name!r} has a damaged {CONFIG_ATTR} (a {type(stored).__name__}, not an object); "
                         "it was edited outside pawjump: restore the store or start a new --study")
    for key in sorted(set(stored) | set(wanted)):
        if stored.get(key) != wanted.get(key):
            raise StoreError(
                f"study: {study_name!r} was started with {key}={stored.get(key)!r}; "
                f"this run asks for {key}={wanted.get(key)!r} (a resume must use the same settings)"
            )


# ------------------------------------------------------------------------------------------------ write

Bounds = Mapping[str, tuple[float, float]]


def _check_placed(record: Evaluation) -> None:
    if record.generation is None or record.individual is None or record.optimizer is None or not record.params:
        raise StoreError("store: an evaluation needs its params, generation, individual and optimizer to be "
                         "stored (Evaluation.placed)")


def trial_user_attrs(record: Evaluation) -> dict[str, Any]:
    attrs = {str(k): _jsonable(v) for k, v in measures(record.metrics).items()}
    attrs.update(
        generation=int(record.generation),
        individual=int(record.individual),
        optimizer=record.optimizer,
        wall_time_s=float(record.wall_time_s),
    )
    attrs["jump_height_m"] = float(record.height_m) if math.isfinite(float(record.height_m)) else 0.0
    if record.failed:
        attrs["failure_reason"] = record.failure_reason or "unknown"
    return attrs


def trial_distributions(record: Evaluation, bounds: Bounds) -> dict[str, FloatDistribution]:
    """Each parameter's search bounds (lower, upper); a value outside them (the GA does not clip, see
    docs/optimization.md) widens that trial's distribution to include it."""
    out = {}
    for name, value in record.params.items():
        lower, upper = bounds[name]
        out[name] = FloatDistribution(min(lower, float(value)), max(upper, float(value)))
    return out


def _is_complete(record: Evaluation) -> bool:
    return not record.failed and math.isfinite(record.objective_value)


def trial_times(records: Sequence[Evaluation], end: _dt.datetime) -> list[tuple[_dt.datetime, _dt.datetime]]:
    """(start, complete) of each record of a batch that finished at ``end``: the batch laid out back to
    back, each record lasting its ``wall_time_s``, the last one ending at ``end`` (a chunk of evaluations
    is run in one worker and stored when it finishes)."""
    times: list[tuple[_dt.datetime, _dt.datetime]] = []
    for record in reversed(records):
        start = end - _dt.timedelta(seconds=max(float(record.wall_time_s), 0.0))
        times.append((start, end))
        end = start
    return times[::-1]


def _now_utc() -> _dt.datetime:
    return _dt.datetime.now(_dt.timezone.utc).replace(tzinfo=None)  # RDBStorage keeps naive UTC


def frozen_trial(record: Evaluation, bounds: Bounds,
                 times: tuple[_dt.datetime, _dt.datetime] | None = None) -> optuna.trial.FrozenTrial:
    """The record as an Optuna FrozenTrial (COMPLETE with the height, or FAIL with the reason), started
    and completed at ``times`` (default: now minus its wall time, and now)."""
    _check_placed(record)
    complete = _is_complete(record)
    start, end = times or trial_times([record], _now_utc())[0]
    trial = optuna.trial.create_trial(
        state=TrialState.COMPLETE if complete else TrialState.FAIL,
        value=record.objective_value if complete else None,
        params={k: float(v) for k, v in record.params.items()},
        distributions=trial_distributions(record, bounds),
        user_attrs=trial_user_attrs(_failed_if_not_finite(record)),
    )
    trial.datetime_start, trial.datetime_complete = start, end
    return trial


def _failed_if_not_finite(record: Evaluation) -> Evaluation:
    if record.failed or math.isfinite(record.objective_value):
        return record
    what = "height" if record.value is None else "objective value"
    return replace(record, failed=True, failure_reason=f"non-finite {what} {record.objective_value}")


def add_trials(study: optuna.Study, records: Sequence[Evaluation], bounds: Bounds) -> None:
    """Store placed evaluations (``Evaluation.placed``) as trials, in one transaction where the schema
    allows (see module doc). ``bounds``: each parameter's search bounds (lower, upper)."""
    if not records:
        return
    for record in records:
        _check_placed(record)
    storage = _rdb_storage(study)
    if storage is not None and _bulk_ok(storage):
        stored = _bulk_insert(storage, study._study_id, records, bounds)
        study.set_user_attr(COUNT_ATTR, stored)   # what a resume checks for lost trials
    else:
        study.add_trials([frozen_trial(r, bounds, t) for r, t in zip(records, trial_times(records, _now_utc()))])


def _rdb_storage(study: optuna.Study) -> optuna.storages.RDBStorage | None:
    storage = study._storage
    backend = getattr(storage, "_backend", storage)  # optuna wraps RDBStorage in a _CachedStorage
    return backend if isinstance(backend, optuna.storages.RDBStorage) else None


def _bulk_ok(storage: optuna.storages.RDBStorage) -> bool:
    """Whether the store's schema is one the bulk insert writes; asked once per storage object (a schema
    does not change under an open storage; the question costs a query, 2.5 ms, per generation)."""
    known = getattr(storage, "_pawjump_bulk_ok", None)
    if known is not None:
        return known
    try:
        ok = storage.get_current_version() in _BULK_SCHEMA_VERSIONS
    except Exception:
        return False   # not cached: a transient failure is asked again next time
    storage._pawjump_bulk_ok = ok
    return ok


def _bulk_insert(storage: optuna.storages.RDBStorage, study_id: int, records: Sequence[Evaluation],
                 bounds: Bounds) -> int:
    """Insert the records; returns the study's trial count after the insert."""
    from optuna.storages._rdb import models  # Optuna's table definitions (schema checked by _bulk_ok)
    from sqlalchemy import func, insert, select

    trials = models.TrialModel.__table__
    records = [_failed_if_not_finite(r) for r in records]
    times = trial_times(records, _now_utc())
    with storage.engine.begin() as conn:
        number = conn.execute(select(func.count()).select_from(trials).where(trials.c.study_id == study_id)).scalar_one()
        last_id = conn.execute(select(func.max(trials.c.trial_id))).scalar_one() or 0
        conn.execute(insert(trials), [
            dict(number=number + offset, study_id=study_id, datetime_start=times[offset][0],
                 datetime_complete=times[offset][1], state=TrialState.COMPLETE if _is_complete(r) else TrialState.FAIL)
            for offset, r in enumerate(records)
        ])
        ids = dict(conn.execute(
            select(trials.c.number, trials.c.trial_id).where(trials.c.study_id == study_id, trials.c.trial_id > last_id)
        ).all())
        values, params, attrs = [], [], []
        for offset, record in enumerate(records):
            trial_id = ids[number + offset]
            if _is_complete(record):
                values.append(dict(trial_id=trial_id, objective=0, value=record.objective_value,
                                   value_type=models.TrialValueModel.TrialValueType.FINITE))
            for name, dist in trial_distributions(record, bounds).items():
                params.append(dict(trial_id=trial_id, param_name=name, param_value=float(record.params[name]),
                                   distribution_json=distribution_to_json(dist)))
            for key, value in trial_user_attrs(record).items():
                attrs.append(dict(trial_id=trial_id, key=key, value_json=json.dumps(value)))
        if values:
            conn.execute(insert(models.TrialValueModel.__table__), values)
        if params:
            conn.execute(insert(models.TrialParamModel.__table__), params)
        if attrs:
            conn.execute(insert(models.TrialUserAttributeModel.__table__), attrs)
    return number + len(records)


def _jsonable(value: Any) -> Any:
    """JSON-able, with NaN and infinities as None (no NaN is written to the store)."""
    kind = type(value)
    if kind is str or kind is int or kind is bool or value is None:   # most metrics: no checks below apply
        return value
    if kind is float:
        return value if math.isfinite(value) else None
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


# ------------------------------------------------------------------------------------------------- read

def load_evaluations(study: optuna.Study) -> list[Evaluation]:
    """Every finished trial written by the driver, in trial-number order (``number`` set)."""
    out = []
    for trial in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.FAIL)):
        attrs = trial.user_attrs
        if "generation" not in attrs or "individual" not in attrs:
            continue
        failed = trial.state == TrialState.FAIL
        named = "jump_height_m" in attrs   # written since the objective could be other than the height
        metrics = measures({k: v for k, v in attrs.items() if k not in RESERVED_ATTRS})  # older studies: copies
        out.append(
            Evaluation(
                height_m=0.0 if failed else float(attrs["jump_height_m"] if named else trial.value),
                value=_stored_value(trial, failed, named),
                failed=failed,
                failure_reason=attrs.get("failure_reason") if failed else None,
                metrics=metrics,
                wall_time_s=float(attrs.get("wall_time_s", 0.0)),
                params={k: float(v) for k, v in trial.params.items()},
                generation=int(attrs["generation"]),
                individual=int(attrs["individual"]),
                optimizer=attrs.get("optimizer"),
                number=trial.number,
            )
        )
    return out


_FIRST_COLUMNS = ("number", "state", "jump_height_m", "failure_reason", "generation", "individual", "optimizer", "wall_time_s")


def trials_dataframe(storage: str | optuna.storages.BaseStorage | None, study_name: str) -> "pd.DataFrame":
    """One row per trial: number, state, jump_height_m (0.0 for failed), failure_reason, generation,
    individual, optimizer, wall_time_s, the parameter columns (study order), then every other metric, among
    them objective_value (the trial's value: the optimized value; None for failed) and step_clearance_m.
    A reader: a missing SQLite file is refused (``storage_url(must_exist=True)``), never created."""
    if not isinstance(storage, optuna.storages.BaseStorage):
        _check_sqlite_directory(storage_url(storage))   # a missing folder says so first
        storage = storage_url(storage, must_exist=True)
    storage = _as_storage(storage)
    try:
        study = optuna.load_study(study_name=study_name, storage=storage)
    except KeyError as exc:
        raise StoreError(f"study: no study named {study_name!r} in the storage") from exc
    import pandas as pd   # only the tables need it (it costs ~0.3 s of every optimize run's start-up)

    rows = [_trial_row(t) for t in study.get_trials(deepcopy=False)]
    param_names = _ordered_param_names(study)
    frame = pd.DataFrame(rows)
    if frame.empty:
        return pd.DataFrame(columns=[*_FIRST_COLUMNS, *param_names])
    metric_cols = sorted(c for c in frame.columns if c not in _FIRST_COLUMNS and c not in param_names)
    return frame.reindex(columns=[*_FIRST_COLUMNS, *param_names, *metric_cols])


def _ordered_param_names(study: optuna.Study) -> list[str]:
    config_names = [v[0] for v in study_config(study).get("space", [])]
    seen = list(config_names)
    for trial in study.get_trials(deepcopy=False):
        seen.extend(n for n in trial.params if n not in seen)
    return seen


def _trial_row(trial: optuna.trial.FrozenTrial) -> dict[str, Any]:
    attrs = trial.user_attrs
    complete = trial.state == TrialState.COMPLETE
    row: dict[str, Any] = {k: v for k, v in attrs.items()}
    row.update(trial.params)
    row.update(
        number=trial.number,
        state=trial.state.name,
        jump_height_m=_height(trial, complete),
        objective_value=float(trial.value) if complete and trial.value is not None else None,
        failure_reason=attrs.get("failure_reason") if not complete else None,
        generation=attrs.get("generation"),
        individual=attrs.get("individual"),
        optimizer=attrs.get("optimizer"),
        wall_time_s=attrs.get("wall_time_s"),
    )
    return row


def _stored_value(trial: optuna.trial.FrozenTrial, failed: bool, named: bool) -> float | None:
    """The optimized value when it is not the height (``Evaluation.value``), else None."""
    if failed or not named or float(trial.value) == float(trial.user_attrs["jump_height_m"]):
        return None
    return float(trial.value)


def _height(trial: optuna.trial.FrozenTrial, complete: bool) -> float:
    """The jump height of a trial: its user_attr (any objective) or, in older studies, its value."""
    if not complete:
        return 0.0
    if "jump_height_m" in trial.user_attrs:
        return float(trial.user_attrs["jump_height_m"])
    return float(trial.value) if trial.value is not None else 0.0


def group_by_generation(evaluations: Iterable[Evaluation]) -> dict[int, dict[int, Evaluation]]:
    """{generation: {individual: evaluation}}; the first trial wins if a slot was stored twice."""
    out: dict[int, dict[int, Evaluation]] = {}
    for e in evaluations:
        out.setdefault(e.generation, {}).setdefault(e.individual, e)
    return out
