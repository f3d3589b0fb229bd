"""One writer per study (issue 14, item 6): the lease, its heartbeat and expiry, and resume refusing a
study that two writers already corrupted."""

import os
import subprocess
import sys
import threading
import time

import optuna
import pytest
import sqlalchemy as sa

from pawjump.study.record import Evaluation
from pawjump.study import lease
from pawjump.study import store
from pawjump.optimize import OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize import driver
from pawjump.optimize.evaluators import InlineEvaluator

ARGS = ["optimize", "--objective", "synthetic:0.05", "--workers", "0", "--population", "10", "--generations", "30"]


def _count(db):
    try:
        return store.trials_dataframe(f"sqlite:///{db}", "paw-ga-seed0").shape[0]
    except Exception:
        return 0


def test_second_writer_is_refused_in_one_line(tmp_path):
    """The reproduction: a GA writes a file store; a --resume of the same study while it runs is refused
    (today it wrote 255 trials for 172 slots), and the first run ends with every slot once."""
    db = tmp_path / "s.db"
    first = subprocess.Popen([sys.executable, "-m", "pawjump.cli", *ARGS, "--storage", str(db), "--json"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while _count(db) < 10 and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    second = subprocess.run([sys.executable, "-m", "pawjump.cli", *ARGS, "--storage", str(db), "--json", "--resume"],
                            capture_output=True, text=True, timeout=120)
    out, err = first.communicate(timeout=120)
    assert first.returncode == 0, err.decode()
    assert second.returncode == 2 and second.stdout == ""   # a refused run is a usage error: exit 2
    lines = second.stderr.strip().splitlines()
    assert len(lines) == 1 and "'paw-ga-seed0' is being written by another run" in lines[0]
    assert f"pid {first.pid}" in lines[0] and "last heartbeat" in lines[0]
    frame = store.trials_dataframe(f"sqlite:///{db}", "paw-ga-seed0")
    slots = list(zip(frame["generation"], frame["individual"]))
    assert len(frame) == 10 + 29 * 5 == len(set(slots))


@pytest.fixture
def engine(storage_url):
    return store.open_storage(storage_url).engine


def _put(engine, study, *, host, pid, age_s):
    lease._create_table(engine)
    now = time.time()
    with engine.begin() as conn:
        conn.execute(sa.insert(lease._LEASES).values(study_name=study, holder="other", host=host, pid=pid,
                                                    acquired_at=now - age_s, heartbeat_at=now - age_s))


def test_live_foreign_lease_refuses_expired_one_is_taken(engine):
    _put(engine, "s", host="elsewhere", pid=1, age_s=5.0)
    with pytest.raises(lease.StudyLockedError, match=r"host elsewhere pid 1, last heartbeat 5\.\d s ago"):
        lease.StudyLease(engine, "s").acquire()
    _put(engine, "t", host="elsewhere", pid=1, age_s=31.0)
    taken = lease.StudyLease(engine, "t")
    taken.acquire()
    try:
        assert taken.holder().holder == taken.me.holder
        taken.check()
    finally:
        taken.release()
    assert taken.holder() is None


def test_dead_process_on_this_host_frees_its_lease_at_once(engine):
    dead = subprocess.Popen(["true"])
    dead.wait()
    _put(engine, "s", host=lease._this_host(), pid=dead.pid, age_s=0.0)
    with lease.StudyLease(engine, "s") as held:
        held.check()


def test_of_two_racing_for_a_stale_lease_one_wins(engine):
    _put(engine, "s", host="elsewhere", pid=1, age_s=60.0)
    leases = [lease.StudyLease(engine, "s") for _ in range(4)]
    outcomes = []
    barrier = threading.Barrier(len(leases))

    def grab(held):
        barrier.wait()
        try:
            held.acquire()
            outcomes.append("won")
        except lease.StudyLockedError:
            outcomes.append("refused")

    threads = [threading.Thread(target=grab, args=(held,)) for held in leases]
    [t.start() for t in threads]
    [t.join() for t in threads]
    try:
        assert sorted(outcomes) == ["refused"] * 3 + ["won"]
    finally:
        [held.release() for held in leases]


def test_a_holder_renewing_between_the_read_and_the_take_over_keeps_its_lease(engine, monkeypatch):
    """Issue 24: taking a stale lease is a compare-and-swap on (holder, heartbeat). The reader sees a
    heartbeat 60 s old; before its update the holder (a run that was only slow) renews it. The update must
    find no row with the heartbeat it read, so the reader is refused and the live holder keeps the lease;
    a swap on the holder alone would steal it."""
    _put(engine, "s", host="elsewhere", pid=1, age_s=60.0)
    reader = lease.StudyLease(engine, "s")
    read = lease.StudyLease.holder
    renewed = []

    def read_then_holder_renews(self):
        seen = read(self)
        if seen is not None and seen.holder == "other" and not renewed:
            with engine.begin() as conn:
                conn.execute(sa.update(lease._LEASES).where(lease._LEASES.c.study_name == "s")
                             .values(heartbeat_at=time.time()))
            renewed.append(True)
        return seen

    monkeypatch.setattr(lease.StudyLease, "holder", read_then_holder_renews)
    try:
        with pytest.raises(lease.StudyLockedError,
                           match=r"was just taken by another run \(host elsewhere pid 1, last heartbeat \d"):
            reader.acquire()
    finally:
        monkeypatch.undo()
        reader.release()   # stops a stolen lease's heartbeat; never deletes another holder's row
    assert renewed and reader.holder().holder == "other"
    assert time.time() - reader.holder().heartbeat_at < 5.0


def test_heartbeat_renews_and_a_lost_lease_stops_writes(engine):
    held = lease.StudyLease(engine, "s", heartbeat_s=0.05, expiry_s=1.0)
    held.acquire()
    try:
        first = held.holder().heartbeat_at
        time.sleep(0.3)
        assert held.holder().heartbeat_at > first
        with engine.begin() as conn:   # another run took it over (e.g. after a network partition)
            conn.execute(sa.update(lease._LEASES).values(holder="thief", host="elsewhere", pid=7))
        time.sleep(0.3)                # the heartbeat finds it first and names the new holder
        with pytest.raises(lease.StudyLockedError, match="lost its lease .taken by host elsewhere pid 7, last heartbeat"):
            held.check()
    finally:
        held.release()
    assert held.holder().holder == "thief"   # release never deletes another holder's row


def test_a_heartbeat_that_cannot_reach_the_database_for_the_expiry_loses_the_lease(engine):
    """The heartbeat survives a database error shorter than the expiry and gives the lease up after it:
    with every write failing for 0.6 s (expiry 0.3 s) the next check refuses to write."""
    from sqlalchemy.exc import OperationalError

    class Unreachable:
        def begin(self):
            raise OperationalError("UPDATE pawjump_study_lease", {}, Exception("server closed the connection"))

        def connect(self):
            return engine.connect()

    held = lease.StudyLease(engine, "s", heartbeat_s=0.05, expiry_s=0.3)
    held.acquire()
    try:
        held.engine = Unreachable()
        time.sleep(0.6)
        with pytest.raises(lease.StudyLockedError, match=r"lost its lease \(no heartbeat for 0.3 s \(OperationalError"):
            held.check()
    finally:
        held.engine = engine
        held.release()


def _settings():
    return OptimizerSettings(optimizer="ga", population=10, seed=0, stop_rules=StopRules(generations=3))


def test_resume_refuses_a_study_with_duplicate_slots(storage_url, bowl):
    space = default_space()
    config = _settings().resume_config(space)
    study = store.open_study(storage_url, "s", config=config, resume=False)
    driver.run(make_optimizer(_settings(), space), InlineEvaluator(bowl), study)
    dup = store.load_evaluations(study)[3]   # what a second, concurrent writer left behind
    store.add_trials(study, [Evaluation(dup.height_m, False, params=dup.params, generation=dup.generation,
                                        individual=dup.individual, optimizer="ga")], space.bounds)
    resumed = store.open_study(storage_url, "s", config=config, resume=True)
    with pytest.raises(driver.ResumeError, match=r"1 slot\(s\) stored more than once \(first: generation 0, individual 3, 2 trials\)"):
        driver.run(make_optimizer(_settings(), space), InlineEvaluator(bowl), resumed)


def test_in_memory_optuna_storage_needs_no_lease(bowl):
    study = optuna.create_study(direction="maximize")
    result = driver.run(make_optimizer(_settings(), default_space()), InlineEvaluator(bowl), study)
    assert result.evaluations == len(study.trials) == 10 + 2 * 5
