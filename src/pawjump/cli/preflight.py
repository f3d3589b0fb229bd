"""Check before work, report after: what a command needs is checked before its first evaluation.

Each check is one call from a command and raises :class:`PreflightError` (a ``ValueError``, so the
commands print it as their one-line ``error:``) naming the option and what is wrong:

- :func:`output_dir` / :func:`output_file` / :func:`output_folder`: ``--plot``, ``--out``, ``--trace`` can be
  created and written, found by creating, writing and removing a probe (not ``os.access``, which says yes
  to root on ``/proc``); ENAMETOOLONG, ENOSPC, EROFS, EACCES, EISDIR, ENOTDIR are one line naming the path;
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

from pawjump.study.urls import mask_url

if TYPE_CHECKING:   # the store stack (Optuna, SQLAlchemy) loads only when a check needs it: start-up cost
    import optuna


class PreflightError(ValueError):
    """Something a command will need later cannot work; found before any work."""


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def output_dir(path: Path | str | None, option: str) -> None:
    """``path`` is a writable folder or can be created as one (None: the option was not given): found by
    trying, not by ``os.access`` (which says yes to root on ``/proc`` or a read-only mount)."""
    if path is None:
        return
    _empty_name(path, option)
    path = Path(path)
    try:
        if path.exists():
            if not path.is_dir():
                raise PreflightError(f"{option}: {_shown(path)!r} exists and is not a folder; give a folder name")
            _probe_file_in(path, path, option, what="folder")
            return
        _try_create(path, option, folder=True)
    except OSError as exc:
        raise _cannot(path, option, exc, what="folder") from None


def output_file(path: Path | str | None, option: str, *, suffixes: tuple[str, ...] = ()) -> None:
    """``path`` can be written as a file (its folder exists or can be created), with one of ``suffixes``:
    a file is created and removed there (an existing file is opened, not changed)."""
    if path is None:
        return
    _empty_name(path, option)
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise PreflightError(f"{option}: {_shown(path)!r} must end in {' or '.join(suffixes)}")
    try:
        if path.is_dir():
            raise PreflightError(f"{option}: {_shown(path)!r} is a folder; give a file name")
        if path.exists():
            _probe_file_in(path.parent, path, option, what="file")   # written beside it, then renamed
            os.close(os.open(path, os.O_WRONLY))                      # opened, not truncated
            return
        _try_create(path, option, folder=False)
    except OSError as exc:
        raise _cannot(path, option, exc, what="file") from None


def output_folder(path: Path | str | None, option: str, *, force: bool = False, markers: tuple[str, ...] = ()) -> None:
    """A folder a command fills with several files: not an empty name (that would be the current folder),
    and new or empty unless ``force`` (files there of the same names would be replaced) or it holds every
    one of ``markers`` (the files that say it is this command's own output from an earlier run)."""
    if path is None:
        return
    _empty_name(path, option)
    folder = Path(path)
    try:   # refused before the probe, which would touch the folder
        ours = bool(markers) and all((folder / m).is_file() for m in markers)
        full = not force and not ours and folder.is_dir() and any(folder.iterdir())
    except OSError as exc:
        raise _cannot(folder, option, exc, what="folder") from None
    if full:
        raise PreflightError(f"{option}: folder {_shown(folder)!r} is not empty; give a new or empty folder, "
                             "or pass --force to replace the files it writes there")
    output_dir(path, option)


_PROBE_BYTES = b"\0" * 4096   # a write, not just a name: a full disk fails here (ENOSPC), not after the work


def _empty_name(path: Path | str, option: str) -> None:
    if str(path).strip() == "":
        raise PreflightError(f"{option}: an empty name; give a path (an empty name would mean the current folder)")


def _shown(path: Path | str, limit: int = 120) -> str:
    """The path as the message names it (a name too long for the file system is cut, with its length)."""
    text = str(path)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def _cannot(path: Path, option: str, exc: OSError, *, what: str) -> PreflightError:
    reason = exc.strerror or type(exc).__name__
    where = f" ({_shown(exc.filename)!r})" if exc.filename and str(exc.filename) != str(path) \
        and not str(exc.filename).rpartition("/")[2].startswith(".pawjump-probe-") else ""
    return PreflightError(f"{option}: cannot write {_shown(path)!r}: {reason}{where}; give a {what} you can write")


def _probe_file_in(folder: Path, path: Path, option: str, *, what: str) -> None:
    """Create, write and remove a probe file in ``folder``."""
    import tempfile

    handle, name = tempfile.mkstemp(prefix=".pawjump-probe-", dir=folder)
    try:
        os.write(handle, _PROBE_BYTES)
    finally:
        os.close(handle)
        with contextlib.suppress(OSError):
            os.unlink(name)


def _try_create(path: Path, option: str, *, folder: bool) -> None:
    """Create ``path`` (a folder, or a file with a few bytes) and its missing folders, then remove them all."""
    missing = []
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        missing.append(parent)
        parent = parent.parent
    created: list[Path] = []
    try:
        for d in reversed(missing):
            os.mkdir(d)
            created.append(d)
        if folder:
            os.mkdir(path)
            created.append(path)
            _probe_file_in(path, path, option, what="folder")
        else:
            handle = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            try:
                os.write(handle, _PROBE_BYTES)
            finally:
                os.close(handle)
                with contextlib.suppress(OSError):
                    os.unlink(path)
    finally:
        for d in reversed(created):
            with contextlib.suppress(OSError):
                os.rmdir(d)


def storage_url(url: str) -> None:
    """Refuse an in-memory SQLite URL: the run's evaluations would vanish with the process (and worker
    processes or a resume could never see them)."""
    lowered = url.lower()
    if lowered in ("sqlite://", "sqlite:///:memory:") or "mode=memory" in lowered or lowered.startswith("sqlite:///:memory:"):
        raise PreflightError(f"storage: {mask_url(url)!r} is an in-memory database, so nothing would be kept; "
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
    return mask_url(getattr(storage, "url", storage.engine.url))


@contextlib.contextmanager
def store_errors(url: str) -> Iterator[None]:
    """Database errors inside the block become one StoreError line naming the store."""
    from optuna.exceptions import StorageInternalError
    from sqlalchemy.exc import SQLAlchemyError

    from pawjump.study.store import StoreError

    try:
        yield
    except (SQLAlchemyError, sqlite3.Error, StorageInternalError) as exc:
        orig = getattr(exc, "orig", None) or exc
        if isinstance(exc, StorageInternalError) and exc.__context__ is not None:   # optuna wraps the driver's error
            orig = getattr(exc.__context__, "orig", None) or exc.__context__
        raise StoreError(mask_url(f"storage: {url!r} failed: {type(orig).__name__}: {_first_line(orig)}; "
                                  "check the store (a damaged file: restore it or give another --storage)")) from None
