"""One writer per study: a lease row with a heartbeat, in the same database as the study.

A run (fresh or resumed) holds the lease of its study for its lifetime. The lease is one row of the
table ``pawjump_study_lease`` (created beside Optuna's tables through SQLAlchemy Core, so it works on
SQLite and PostgreSQL alike): the study's name, a random holder id, the holder's host and pid, and the
time of its last heartbeat. A thread renews the heartbeat every ``heartbeat_s`` (5 s); the driver
checks that it still holds the lease before every write.

A lease is free when no row exists, when its last heartbeat is older than ``expiry_s`` (30 s: the
holder died or lost the database), or at once when its holder ran on this host and that process no
longer exists (a killed run can be resumed without waiting). Taking a stale lease is a compare-and-swap
on (holder, heartbeat), so of two processes racing for it exactly one wins. Times are the holders' own
clocks (seconds since the epoch): hosts sharing a study should keep their clocks within a few seconds.
"""

from __future__ import annotations

import contextlib
import os
import socket
import threading
import time
import uuid
from dataclasses import dataclass
from typing import Iterator

import optuna
import sqlalchemy as sa
from sqlalchemy.exc import IntegrityError, OperationalError, ProgrammingError, SQLAlchemyError

from pawjump.study.store import StoreError

LEASE_TABLE = "pawjump_study_lease"
HEARTBEAT_S = 5.0
EXPIRY_S = 30.0

_METADATA = sa.MetaData()
_LEASES = sa.Table(
    LEASE_TABLE, _METADATA,
    sa.Column("study_name", sa.String(512), primary_key=True),
    sa.Column("holder", sa.String(64), nullable=False),
    sa.Column("host", sa.String(255), nullable=False),
    sa.Column("pid", sa.Integer, nullable=False),
    sa.Column("acquired_at", sa.Float, nullable=False),     # s since the epoch, holder's clock
    sa.Column("heartbeat_at", sa.Float, nullable=False),
)


class StudyLockedError(StoreError):
    """Another live process holds the study's lease."""


@dataclass(frozen=True)
class Holder:
    """Who holds a lease: ``holder`` is a random id per run; ``heartbeat_at`` in s since the epoch."""

    holder: str
    host: str
    pid: int
    heartbeat_at: float

    def describe(self, now_s: float) -> str:
        return f"host {self.host} pid {self.pid}, last heartbeat {max(now_s - self.heartbeat_at, 0.0):.1f} s ago"


def _this_host() -> str:
    return socket.gethostname()


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:   # exists, owned by someone else
        return True
    return True


class StudyLease:
    """The lease of ``study_name`` in the database behind ``engine``: ``acquire``, ``check``, ``release``."""

    def __init__(self, engine: sa.engine.Engine, study_name: str, *, heartbeat_s: float = HEARTBEAT_S,
                 expiry_s: float = EXPIRY_S) -> None:
        if not 0 < heartbeat_s < expiry_s:
            raise ValueError(f"lease: need 0 < heartbeat_s < expiry_s, got {heartbeat_s} and {expiry_s}")
        self.engine = engine
        self.study_name = study_name
        self.heartbeat_s = heartbeat_s
        self.expiry_s = expiry_s
        self.me = Holder(uuid.uuid4().hex, _this_host(), os.getpid(), 0.0)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lost: str | None = None

    # --------------------------------------------------------------------------------- acquire
    def acquire(self) -> None:
        """Take the lease and start the heartbeat; StudyLockedError if a live process holds it."""
        now = time.time()
        row = dict(study_name=self.study_name, holder=self.me.holder, host=self.me.host, pid=self.me.pid,
                   acquired_at=now, heartbeat_at=now)
        try:
            _create_table(self.engine)
            try:
                with self.engine.begin() as conn:
                    conn.execute(sa.insert(_LEASES).values(**row))
            except IntegrityError:
                self._take_over(row)
        except SQLAlchemyError as exc:
            raise StoreError(f"storage: cannot write the study's lease (is the store writable?): "
                             f"{type(exc).__name__}: {_first_line(exc)}") from exc
        self._thread = threading.Thread(target=self._beat, name=f"lease:{self.study_name}", daemon=True)
        self._thread.start()

    def _take_over(self, row: dict) -> None:
        current = self.holder()
        now = time.time()
        if current is None:   # released between our insert and our read: try once more
            try:
                with self.engine.begin() as conn:
                    conn.execute(sa.insert(_LEASES).values(**row))
                return
            except IntegrityError:
                raise StudyLockedError(f"study: {self.study_name!r} was just taken by another run") from None
        if not self._stale(current, now):
            raise StudyLockedError(
                f"study: {self.study_name!r} is being written by another run ({current.describe(now)}); "
                f"wait for it to finish or stop it (its lease expires {self.expiry_s:g} s after its last heartbeat)")
        with self.engine.begin() as conn:
            taken = conn.execute(
                sa.update(_LEASES)
                .where(_LEASES.c.study_name == self.study_name, _LEASES.c.holder == current.holder,
                       _LEASES.c.heartbeat_at == current.heartbeat_at)
                .values(**{k: v for k, v in row.items() if k != "study_name"})
            ).rowcount
        if taken != 1:
            winner = self.holder()
            raise StudyLockedError(f"study: {self.study_name!r} was just taken by another run "
                                   f"({winner.describe(time.time()) if winner else 'released again'})")

    def _stale(self, current: Holder, now_s: float) -> bool:
        if now_s - current.heartbeat_at > self.expiry_s:
            return True
        return current.host == self.me.host and current.pid != self.me.pid and not _pid_alive(current.pid)

    # ------------------------------------------------------------------------------- heartbeat
    def _beat(self) -> None:
        last_ok = time.monotonic()
        while not self._stop.wait(self.heartbeat_s):
            try:
                with self.engine.begin() as conn:
                    renewed = conn.execute(
                        sa.update(_LEASES)
                        .where(_LEASES.c.study_name == self.study_name, _LEASES.c.holder == self.me.holder)
                        .values(heartbeat_at=time.time())
                    ).rowcount
            except SQLAlchemyError as exc:
                if time.monotonic() - last_ok > self.expiry_s:
                    self._lost = f"no heartbeat for {self.expiry_s:g} s ({type(exc).__name__}: {_first_line(exc)})"
                    return
                continue
            if renewed != 1:
                winner = self.holder()
                self._lost = f"taken by {winner.describe(time.time()) if winner else 'nobody (row removed)'}"
                return
            last_ok = time.monotonic()

    def holder(self) -> Holder | None:
        """The lease's current holder as stored, or None if the study has no lease."""
        with self.engine.connect() as conn:
            found = conn.execute(sa.select(_LEASES).where(_LEASES.c.study_name == self.study_name)).first()
        if found is None:
            return None
        return Holder(found.holder, found.host, int(found.pid), float(found.heartbeat_at))

    def check(self) -> None:
        """Raise StoreError unless this run still holds the lease (called before every write)."""
        if self._lost is None:
            try:
                current = self.holder()
            except SQLAlchemyError as exc:
                raise StoreError(f"storage: cannot read the study's lease: {type(exc).__name__}: {_first_line(exc)}") from exc
            if current is None or current.holder != self.me.holder:
                self._lost = f"taken by {current.describe(time.time())}" if current else "the lease row was removed"
        if self._lost is not None:
            raise StudyLockedError(f"study: {self.study_name!r}: this run lost its lease ({self._lost}); "
                                   "stopped without writing (continue with --resume)")

    # --------------------------------------------------------------------------------- release
    def release(self) -> None:
        """Stop the heartbeat and delete the lease row if it is still ours (never raises)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=self.heartbeat_s + 1.0)
        with contextlib.suppress(SQLAlchemyError):
            with self.engine.begin() as conn:
                conn.execute(sa.delete(_LEASES).where(_LEASES.c.study_name == self.study_name,
                                                      _LEASES.c.holder == self.me.holder))

    def __enter__(self) -> "StudyLease":
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _create_table(engine: sa.engine.Engine) -> None:
    try:
        _METADATA.create_all(engine, checkfirst=True)
    except (IntegrityError, ProgrammingError, OperationalError):
        # two processes creating it at once (PostgreSQL: duplicate type/relation): it exists now
        if not sa.inspect(engine).has_table(LEASE_TABLE):
            raise


class _NoLease:
    """For studies outside an RDB (Optuna's in-memory storage): one process, nothing to lock."""

    def check(self) -> None:
        pass


@contextlib.contextmanager
def hold(study: optuna.Study, **kwargs) -> Iterator[StudyLease | _NoLease]:
    """Hold the lease of ``study`` for the ``with`` block (no-op for non-RDB storages)."""
    backend = getattr(study._storage, "_backend", study._storage)   # optuna wraps RDBStorage in a cache
    if not isinstance(backend, optuna.storages.RDBStorage):
        yield _NoLease()
        return
    with StudyLease(backend.engine, study.study_name, **kwargs) as lease:
        yield lease


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else ""
