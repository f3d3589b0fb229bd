"""Check before work, report after: what a command needs is checked before its first evaluation.

Each check is one call from a command and raises :class:`PreflightError` (a ``ValueError``, so the
commands print it as their one-line ``error:``) naming the option and what is wrong:

- :func:`output_dir` / :func:`output_file`: ``--plot``, ``--out`` can be created and written;
- :func:`storage_url`: the store keeps what is written (``sqlite://`` is an in-memory database);
- :func:`writable_store`: a write into the store succeeds (a read-only or locked store is found
  before the first evaluation, not after it);
- :func:`store_errors`: database errors after opening (corrupt page, locked, read-only, lost server)
  become one-line StoreErrors instead of tracebacks.
"""

from __future__ import annotations

import contextlib
import os
import sqlite3
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

if TYPE_CHECKING:   # the store stack (Optuna, SQLAlchemy) loads only when a check needs it: start-up cost
    import optuna


class PreflightError(ValueError):
    """Something a command will need later cannot work; found before any work."""


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _creatable(path: Path, option: str) -> None:
    """The nearest existing ancestor of ``path`` is a writable folder."""
    parent = path.parent
    while not parent.exists():
        if parent == parent.parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise PreflightError(f"{option}: cannot create {str(path)!r}: {str(parent)!r} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise PreflightError(f"{option}: cannot create {str(path)!r}: folder {str(parent)!r} is not writable")
    _probe(parent, path, option)


def _probe(parent: Path, path: Path, option: str) -> None:
    """Create and remove a folder in ``parent``: ``os.access`` says yes to root everywhere, also where
    nothing can be created (``/proc``, a read-only mount)."""
    import tempfile

    try:
        os.rmdir(tempfile.mkdtemp(prefix=".pawjump-probe-", dir=parent))
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise PreflightError(f"{option}: cannot create {str(path)!r} in {str(parent)!r}: {reason}; "
                             "give a folder you can write") from None


def output_dir(path: Path | str | None, option: str) -> None:
    """``path`` is a writable folder or can be created as one (None: the option was not given)."""
    if path is None:
        return
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise PreflightError(f"{option}: {str(path)!r} exists and is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise PreflightError(f"{option}: folder {str(path)!r} is not writable")
        return
    _creatable(path, option)


def output_file(path: Path | str | None, option: str, *, suffixes: tuple[str, ...] = ()) -> None:
    """``path`` can be written as a file (its folder exists or can be created), with one of ``suffixes``."""
    if path is None:
        return
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise PreflightError(f"{option}: {str(path)!r} must end in {' or '.join(suffixes)}")
    if path.is_dir():
        raise PreflightError(f"{option}: {str(path)!r} is a folder; give a file name")
    if path.exists():
        if not os.access(path, os.W_OK):
            raise PreflightError(f"{option}: {str(path)!r} is not writable")
        return
    _creatable(path, option)


def storage_url(url: str) -> None:
    """Refuse an in-memory SQLite URL: the run's evaluations would vanish with the process (and worker
    processes or a resume could never see them)."""
    lowered = url.lower()
    if lowered in ("sqlite://", "sqlite:///:memory:") or "mode=memory" in lowered or lowered.startswith("sqlite:///:memory:"):
        raise PreflightError(f"storage: {url!r} is an in-memory database, so nothing would be kept; "
                             "give a file (--storage run.db) or a database server URL")


def writable_store(storage: optuna.storages.RDBStorage) -> None:
    """Write into the store and roll back: a read-only, locked or full store fails here, before work."""
    import sqlalchemy as sa
    from sqlalchemy.exc import SQLAlchemyError

    from pawjump.study import lease
    from pawjump.study.store import StoreError

    engine = storage.engine
    try:
        lease._create_table(engine)
        with engine.connect() as conn:
            transaction = conn.begin()
            try:
                conn.execute(sa.insert(lease._LEASES).values(
                    study_name="pawjump-preflight-probe", holder="probe", host="probe", pid=0,
                    acquired_at=0.0, heartbeat_at=0.0))
            finally:
                transaction.rollback()
    except SQLAlchemyError as exc:
        orig = getattr(exc, "orig", None) or exc
        raise StoreError(f"storage: {_shown_url(storage)!r} is not writable: {type(orig).__name__}: {_first_line(orig)}") from None


def _shown_url(storage: optuna.storages.RDBStorage) -> str:
    """The storage URL as given, without its password."""
    url = str(getattr(storage, "url", storage.engine.url))
    password = storage.engine.url.password
    return url.replace(f":{password}@", ":***@") if password else url


@contextlib.contextmanager
def store_errors(url: str) -> Iterator[None]:
    """Database errors inside the block become one StoreError line naming the store."""
    from sqlalchemy.exc import SQLAlchemyError

    from pawjump.study.store import StoreError

    try:
        yield
    except (SQLAlchemyError, sqlite3.Error) as exc:
        orig = getattr(exc, "orig", None) or exc
        raise StoreError(f"storage: {url!r} failed: {type(orig).__name__}: {_first_line(orig)}") from None
