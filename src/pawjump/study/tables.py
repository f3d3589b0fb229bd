"""Write tables (a trace, a study's trials) as CSV or Parquet, chosen by the file's suffix."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from pawjump.files import atomic_path

if TYPE_CHECKING:   # pandas loads only when a table is written or read (start-up cost of the CLI)
    import pandas as pd

TABLE_SUFFIXES = (".csv", ".parquet")


def check_table_path(path: str | Path, option: str = "--out") -> Path:
    """The path as a Path; ValueError naming ``option`` unless it ends in .csv or .parquet."""
    p = Path(path)
    if p.suffix.lower() not in TABLE_SUFFIXES:
        raise ValueError(f"{option}: the file must end in .csv or .parquet, got {p.name!r}")
    return p


def write_table(frame: pd.DataFrame, path: str | Path, option: str = "--out") -> Path:
    """Write ``frame`` to ``path`` (.csv without the index; .parquet through pyarrow); returns the path."""
    p = check_table_path(path, option)
    p.parent.mkdir(parents=True, exist_ok=True)
    # written beside it and renamed into place: a full disk or a kill leaves the old file or none, never half a table
    with atomic_path(p) as tmp:
        if p.suffix.lower() == ".csv":
            frame.to_csv(tmp, index=False)
        else:
            _flat(frame).to_parquet(tmp, index=False, engine="pyarrow")
    return p


def _flat(frame: pd.DataFrame) -> pd.DataFrame:
    """Nested values (dicts, lists: e.g. a stored metric that is a mapping) as JSON text, for Parquet."""
    out = frame.copy()
    for column in out.columns[out.dtypes == object]:
        if out[column].map(lambda v: isinstance(v, (dict, list, tuple))).any():
            out[column] = out[column].map(lambda v: json.dumps(v) if isinstance(v, (dict, list, tuple)) else v)
    return out


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a table `write_table` wrote."""
    import pandas as pd

    p = check_table_path(path, "path")
    return pd.read_csv(p) if p.suffix.lower() == ".csv" else pd.read_parquet(p, engine="pyarrow")
