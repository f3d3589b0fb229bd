"""Write tables (a trace, a study's trials) as CSV or Parquet, chosen by the file's suffix."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

from pawjump.files import atomic_path

if TYPE_CHECKING:   # pandas loads only when a table is written or read (start-up cost of the CLI)
    import pandas as pd

TABLE_SUFFIXES = (".csv", ".parquet")
PROVENANCE_KEY = "pawjump_provenance"   # the Parquet schema's metadata key; in a CSV, its first line's tag
CSV_PROVENANCE_PREFIX = f"# {PROVENANCE_KEY}: "


def check_table_path(path: str | Path, option: str = "--out") -> Path:
    """The path as a Path; ValueError naming ``option`` unless it ends in .csv or .parquet."""
    p = Path(path)
    if p.suffix.lower() not in TABLE_SUFFIXES:
        raise ValueError(f"{option}: the file must end in .csv or .parquet, got {p.name!r}")
    return p


def write_table(frame: pd.DataFrame, path: str | Path, option: str = "--out", *,
                provenance: Mapping[str, Any] | None = None) -> Path:
    """Write ``frame`` to ``path`` (.csv without the index; .parquet through pyarrow); returns the path.

    ``provenance`` (``pawjump.study.provenance.trace_provenance``: version, robot, preset, parameters,
    engine, git commit) goes with the table: in a Parquet file as the schema's metadata under
    :data:`PROVENANCE_KEY` (JSON), in a CSV as its first line, ``# pawjump_provenance: {...}``
    (:func:`read_table` skips it; :func:`read_provenance` reads either back).
    """
    p = check_table_path(path, option)
    p.parent.mkdir(parents=True, exist_ok=True)
    text = None if provenance is None else json.dumps(dict(provenance), sort_keys=True, default=str)
    # written beside it and renamed into place: a full disk or a kill leaves the old file or none, never half a table
    with atomic_path(p) as tmp:
        if p.suffix.lower() == ".csv":
            if text is not None:   # the provenance line first, the table appended below it
                Path(tmp).write_text(CSV_PROVENANCE_PREFIX + text + "\n")
            frame.to_csv(tmp, index=False, mode="w" if text is None else "a")
        else:
            _write_parquet(_flat(frame), tmp, text)
    return p


def _write_parquet(frame: pd.DataFrame, path: Path, provenance_json: str | None) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    if provenance_json is not None:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               PROVENANCE_KEY.encode(): provenance_json.encode()})
    pq.write_table(table, path)


def read_provenance(path: str | Path) -> dict[str, Any] | None:
    """The provenance :func:`write_table` stored with a table (None for a table written without one)."""
    p = check_table_path(path, "path")
    if p.suffix.lower() == ".csv":
        with p.open() as handle:
            first = handle.readline()
        return json.loads(first[len(CSV_PROVENANCE_PREFIX):]) if first.startswith(CSV_PROVENANCE_PREFIX) else None
    import pyarrow.parquet as pq

    raw = (pq.read_schema(p).metadata or {}).get(PROVENANCE_KEY.encode())
    return None if raw is None else json.loads(raw)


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
    if p.suffix.lower() != ".csv":
        return pd.read_parquet(p, engine="pyarrow")
    with p.open() as handle:
        skip = 1 if handle.readline().startswith(CSV_PROVENANCE_PREFIX) else 0
    return pd.read_csv(p, skiprows=skip)
