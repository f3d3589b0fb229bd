"""Reading a study into plain arrays, through ``pawjump.study.store.trials_dataframe`` (docs/CONTRACTS.md).

Before the store is asked, the study name is checked against the storage (so an unknown study gets an
error listing the studies there) and an SQLite file that does not exist is refused (Optuna would
otherwise create an empty one).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import optuna
import pandas as pd

from pawjump.analysis.errors import AnalysisError, UnknownParameterError, UnknownStudyError
from pawjump.parameters import PARAMETER_NAMES
from pawjump.robot.design import DESIGN_NAMES
from pawjump.study.store import StoreError, storage_url
from pawjump.study.store import trials_dataframe as store_trials_dataframe
from pawjump.study.urls import mask_url

HEIGHT_COLUMN = "jump_height_m"
# ``--objective``: which stored value an analysis fits (both are stored for every trial, pawjump.study.store)
RESPONSE_COLUMNS = {"crossing": "jump_height_m", "clearance": "step_clearance_m"}


def response_column(objective: str) -> str:
    if objective not in RESPONSE_COLUMNS:
        raise AnalysisError(f"objective: unknown {objective!r}; allowed: {', '.join(RESPONSE_COLUMNS)}")
    return RESPONSE_COLUMNS[objective]
DESIGN_VARIABLES = DESIGN_NAMES   # design runs of the generalized model (thesis Table 6.3): d, l, k, m


@dataclass(frozen=True)
class StudyData:
    """The successful trials of a study as arrays: ``X`` (n, p) in ``names`` order and ``y`` (n,) in metres."""

    X: np.ndarray
    y: np.ndarray
    names: tuple[str, ...]
    n_total: int
    n_failed: int
    response: str = HEIGHT_COLUMN   # the column ``y`` holds

    def to_df(self) -> pd.DataFrame:
        df = pd.DataFrame(self.X, columns=list(self.names))
        df[self.response] = self.y
        return df


def reader_url(storage: str) -> str:
    """``store.storage_url`` as a reader asks for it: a missing SQLite file is refused, not created."""
    try:
        return storage_url(storage, must_exist=True)
    except StoreError as exc:
        raise UnknownStudyError(str(exc)) from exc


def study_names(storage: str) -> list[str]:
    try:
        return list(optuna.get_all_study_names(storage=reader_url(storage)))
    except UnknownStudyError:
        raise
    except Exception as exc:  # SQLAlchemy/Optuna raise many types for a bad URL
        first = (str(exc).strip().splitlines() or [""])[0]   # one line: SQLAlchemy appends the SQL and a link
        raise UnknownStudyError(mask_url(f"storage: cannot open {storage!r}: {first or type(exc).__name__}")) from None


def trials_dataframe(storage: str, study_name: str) -> pd.DataFrame:
    """One row per trial of ``study_name``; raises :class:`UnknownStudyError` naming the studies there."""
    names = study_names(storage)
    if study_name not in names:
        listed = ", ".join(repr(n) for n in names) or "none"
        raise UnknownStudyError(mask_url(f"study: no study {study_name!r} in {storage!r}; studies there: {listed}"))
    try:
        return store_trials_dataframe(reader_url(storage), study_name)
    except StoreError as exc:
        raise UnknownStudyError(str(exc)) from exc


def default_names(df: pd.DataFrame) -> tuple[str, ...]:
    """The registry parameters present in ``df``, then any design variables (d, l, k, m) present."""
    names = [n for n in PARAMETER_NAMES if n in df.columns]
    names += [n for n in DESIGN_VARIABLES if n in df.columns]
    if not names:
        raise UnknownParameterError(
            f"parameters: the study has none of the registry parameters ({', '.join(PARAMETER_NAMES)}); "
            f"columns: {', '.join(map(str, df.columns))}"
        )
    return tuple(names)


def check_names(df: pd.DataFrame, names: Sequence[str]) -> tuple[str, ...]:
    names = tuple(names)
    if not names:
        raise UnknownParameterError("parameters: at least one parameter is needed")
    allowed = default_names(df)
    for name in names:
        if name not in allowed:
            raise UnknownParameterError(f"parameter: unknown {name!r}; allowed for this study: {', '.join(allowed)}")
    if len(set(names)) != len(names):
        raise UnknownParameterError(f"parameters: repeated name in {', '.join(names)}")
    return names


def successful(df: pd.DataFrame, names: Sequence[str] | None = None, response: str = HEIGHT_COLUMN) -> StudyData:
    """COMPLETE trials with a finite ``response`` (default the height) and finite parameters (zero values
    are kept: they are outcomes)."""
    names = default_names(df) if names is None else check_names(df, names)
    if response not in df.columns:
        raise AnalysisError(f"{response}: column missing from the trials table (a study stored before both "
                            "objective values were kept has only jump_height_m)")
    state = df["state"].astype(str) if "state" in df.columns else pd.Series("COMPLETE", index=df.index)
    X = df[list(names)].to_numpy(dtype=float)
    y = pd.to_numeric(df[response], errors="coerce").to_numpy(dtype=float)
    ok = (state.to_numpy() == "COMPLETE") & np.isfinite(y) & np.all(np.isfinite(X), axis=1)
    _check_varies(X[ok], names)
    return StudyData(X=X[ok], y=y[ok], names=names, n_total=len(df), n_failed=int((~ok).sum()), response=response)


def _check_varies(X: np.ndarray, names: Sequence[str]) -> None:
    if len(X) < 2:
        return
    for j, name in enumerate(names):
        if np.ptp(X[:, j]) == 0.0:
            raise AnalysisError(
                f"parameter: {name!r} is constant ({X[0, j]:g}) in the successful trials, so its terms cannot "
                "be fitted; leave it out of the parameter list"
            )


def load_study(storage: str, study_name: str, names: Sequence[str] | None = None,
               response: str = HEIGHT_COLUMN) -> StudyData:
    """The successful trials of a stored study as arrays: ``X`` (trials x ``names``), ``y`` (``response``, m).

    ``storage`` is an SQLAlchemy URL or SQLite file (never created: a missing file is an error); ``names``
    default to every parameter the study varied. Raises ``AnalysisError`` naming the study or parameter.
    """
    return successful(trials_dataframe(storage, study_name), names, response)
