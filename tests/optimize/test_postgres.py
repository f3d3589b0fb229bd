"""A real multi-writer deployment (issue 14, item 10): writers on one study through a PostgreSQL server
started by the test session (scripts/postgres.sh), evaluating on Dask workers, with the study lease.

Skipped, with the reason printed, only when the server cannot start."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from pawjump.study import store
POPULATION, GENERATIONS = 10, 30   # long enough to outlast a second writer's start-up (~10 s on a busy machine)
TOTAL = POPULATION + (GENERATIONS - 1) * 5          # the thesis GA: the population, then 5 children a generation


@pytest.fixture(scope="module")
def dask_address():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def _writer(url, address, *extra, delay="0.3"):
    args = ["optimize", "--objective", f"synthetic:{delay}", "--dask", address, "--population", str(POPULATION),
            "--generations", str(GENERATIONS), "--seed", "3", "--storage", url, "--json", *extra]
    return subprocess.Popen([sys.executable, "-m", "pawjump.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _count(url):
    try:
        return len(store.trials_dataframe(url, "paw-ga-seed3"))
    except Exception:
        return 0


def _wait_for(url, n, proc, timeout_s=90):
    deadline = time.monotonic() + timeout_s
    while _count(url) < n and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)


def _slots(url):
    frame = store.trials_dataframe(url, "paw-ga-seed3")
    return list(zip(frame["generation"], frame["individual"]))


def test_two_writers_one_study_lose_and_duplicate_nothing(postgres_url, dask_address):
    first = _writer(postgres_url, dask_address)
    _wait_for(postgres_url, POPULATION, first)
    # a second writer while the first runs: refused in one line, nothing written
    second = _writer(postgres_url, dask_address, "--resume", delay="0")
    _, err = second.communicate(timeout=120)
    assert first.poll() is None, "the first writer ended before the second one started: slow machine?"
    assert second.returncode == 2 and len(err.strip().splitlines()) == 1, err
    assert f"is being written by another run (host " in err and f"pid {first.pid}," in err
    # the first writer dies mid-run (SIGKILL); its lease goes with it
    _wait_for(postgres_url, 30, first)
    os.kill(first.pid, signal.SIGKILL)
    first.wait()
    killed_at = _count(postgres_url)
    assert POPULATION <= killed_at < TOTAL
    # two writers race to resume (faster objective: same heights, so the replay matches)
    racers = [_writer(postgres_url, dask_address, "--resume", delay="0.02") for _ in range(2)]
    outcomes = [(p.returncode, out, err) for p in racers for out, err in [p.communicate(timeout=300)]]
    assert all(code in (0, 2) for code, _, _ in outcomes), outcomes
    done = [json.loads(out) for code, out, _ in outcomes if code == 0]
    refused = [err for code, _, err in outcomes if code == 2]
    assert done and all("being written by another run" in e or "just taken by another run" in e for e in refused)
    # whoever lost the race was refused, or (if it started after the winner finished) found nothing to do
    assert sum(d["new_evaluations"] for d in done) == TOTAL - killed_at
    assert all(d["evaluations"] == TOTAL for d in done)
    slots = _slots(postgres_url)
    assert len(slots) == TOTAL and len(set(slots)) == TOTAL     # no lost, no duplicated trials


def test_read_only_postgres_store_is_refused_before_work(postgres_url, dask_address):
    read_only = postgres_url + "?options=-c%20default_transaction_read_only%3Don"
    proc = _writer(read_only, dask_address)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2 and len(err.strip().splitlines()) == 1, err
    assert "read-only transaction" in err and "Traceback" not in err
