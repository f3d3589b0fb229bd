"""Evaluation: many parameter sets at once, in this process, on a local process pool, or on Dask.

An *objective* is a picklable callable ``objective(param_sets) -> list[Evaluation]`` (same order):
those of ``pawjump.optimize.objectives`` (the co-simulation, the default) or of ``pawjump.optimize.synthetic``.
An *evaluator* runs an objective over a batch, a chunk of individuals per task, and reports each chunk
as it finishes (so the driver can store it at once):

- :class:`InlineEvaluator` (``workers=0``): in this process;
- :class:`LocalThreadEvaluator` (``workers=N``, the default local backend): N threads in this process,
  one individual per task, taken as threads come free (the co-simulation's time loop and path crossings
  run in numba with the GIL released, so threads use every core without process start-up, and no thread
  waits at the end of a batch for another's longer share; docs/benchmarks.md measures both);
- :class:`LocalPoolEvaluator` (``workers=N, local="processes"``): a pool of N spawned processes, one
  chunk per worker (isolates a crashing objective);
- :class:`DaskEvaluator` (``dask=ADDRESS``): chunks submitted to an existing dask.distributed cluster.

The records depend only on the parameter sets, never on the backend or the chunking. A chunk that fails
(its worker died, or the objective raised) has its individuals retried once, each on its own (a fresh
process for the local pool), so one bad individual cannot take its neighbours down; an individual that
fails again is recorded as a failed evaluation with the reason, and the run carries on. (Dask also
reschedules the tasks of a worker that dies by itself before reporting a failure here.)
"""

from __future__ import annotations

import math
import os
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool, ProcessPoolExecutor
from dataclasses import replace
from typing import Callable, Mapping, Protocol, Sequence

from pawjump.optimize.space import OptimizeError
from pawjump.study.record import Evaluation
from pawjump.optimize.worker_guard import exit_with_parent

ChunkCallback = Callable[[list[int], list[Evaluation]], None]


class EvaluationError(RuntimeError):
    """An evaluation backend cannot be used (e.g. no Dask scheduler at the address)."""


Objective = Callable[[list[dict[str, float]]], list[Evaluation]]


class Evaluator(Protocol):
    description: str

    def evaluate(self, param_sets: Sequence[Mapping[str, float]], on_chunk: ChunkCallback | None = None) -> list[Evaluation]:
        """Records in the order of ``param_sets``; ``on_chunk(indices, records)`` as chunks finish."""

    def close(self) -> None: ...


# ------------------------------------------------------------------------------------------- chunks

def run_chunk(objective: Objective, chunk: list[dict[str, float]]) -> list[Evaluation]:
    """Evaluate one chunk (in a worker); each record gets its share of the chunk's wall time."""
    start = time.perf_counter()
    records = list(objective(list(chunk)))
    if len(records) != len(chunk):
        raise RuntimeError(f"objective returned {len(records)} records for {len(chunk)} parameter sets")
    share = (time.perf_counter() - start) / max(len(chunk), 1)
    return [replace(r, wall_time_s=share) for r in records]


def chunk_indices(n: int, batch_size: int) -> list[list[int]]:
    return [list(range(i, min(i + batch_size, n))) for i in range(0, n, batch_size)]


def _check_batch_size(batch_size: int | None) -> None:
    if batch_size is not None and (int(batch_size) != batch_size or batch_size < 1):
        raise OptimizeError(f"batch size: must be a positive integer, got {batch_size}")


def _describe(exc: BaseException) -> str:
    if isinstance(exc, BrokenProcessPool):
        return "worker died"
    text = str(exc).strip().splitlines()
    return f"evaluation error: {type(exc).__name__}" + (f": {text[0]}" if text else "")


class _Collector:
    """Gathers records into place and forwards each finished chunk."""

    def __init__(self, n: int, on_chunk: ChunkCallback | None) -> None:
        self.records: list[Evaluation | None] = [None] * n
        self._on_chunk = on_chunk

    def deliver(self, indices: list[int], records: list[Evaluation]) -> None:
        for i, r in zip(indices, records, strict=True):
            self.records[i] = r
        if self._on_chunk is not None:
            self._on_chunk(list(indices), list(records))

    def done(self) -> list[Evaluation]:
        assert all(r is not None for r in self.records)
        return list(self.records)  # type: ignore[arg-type]


def _retry_failure(first: str, exc: BaseException) -> Evaluation:
    return Evaluation.failure(f"{_describe(exc)} (retried once; first attempt: {first})")


# ----------------------------------------------------------------------------------------- backends

class InlineEvaluator:
    """Evaluate in this process (``--workers 0``): for debugging and profiling."""

    def __init__(self, objective: Objective, *, batch_size: int | None = None) -> None:
        _check_batch_size(batch_size)
        self.objective = objective
        self.batch_size = batch_size
        self.description = "in-process"

    def evaluate(self, param_sets, on_chunk=None):
        collector = _Collector(len(param_sets), on_chunk)
        for indices in chunk_indices(len(param_sets), self.batch_size or max(len(param_sets), 1)):
            try:
                collector.deliver(indices, run_chunk(self.objective, [dict(param_sets[i]) for i in indices]))
            except Exception as exc:
                for i in indices:
                    collector.deliver([i], [self._retry(dict(param_sets[i]), _describe(exc))])
        return collector.done()

    def _retry(self, params: dict[str, float], first: str) -> Evaluation:
        return retry_alone(self.objective, params, first)

    def close(self) -> None:
        pass


def retry_alone(objective: Objective, params: dict[str, float], first: str) -> Evaluation:
    """One individual of a chunk that raised, evaluated on its own; a second failure is recorded as a
    failed evaluation carrying both reasons."""
    try:
        return run_chunk(objective, [params])[0]
    except Exception as exc:
        return _retry_failure(first, exc)



class LocalThreadEvaluator:
    """``workers`` threads in this process; by default one individual per task, handed to whichever
    thread is free (a task costs a queue hand-off, not a process start, so the threads balance a batch
    whose jumps last from 0.7 to 2.5 s to within one jump). A chunk that raises has its individuals
    retried once, each on its own."""

    def __init__(self, objective: Objective, *, workers: int = 2, batch_size: int | None = None) -> None:
        if int(workers) != workers or workers < 1:
            raise OptimizeError(f"workers: must be a positive integer for local threads (0 evaluates in-process), got {workers}")
        _check_batch_size(batch_size)
        self.objective = objective
        self.workers = int(workers)
        self.batch_size = batch_size
        self.description = f"local threads ({self.workers} workers)"
        self._executor: ThreadPoolExecutor | None = None

    def evaluate(self, param_sets, on_chunk=None):
        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=self.workers)
        collector = _Collector(len(param_sets), on_chunk)
        size = self.batch_size or 1
        futures = {self._executor.submit(run_chunk, self.objective, [dict(param_sets[i]) for i in idx]): idx
                   for idx in chunk_indices(len(param_sets), size)}
        failed: dict[int, str] = {}
        for future in as_completed(futures):
            indices = futures[future]
            try:
                collector.deliver(indices, future.result())
            except Exception as exc:
                failed.update({i: _describe(exc) for i in indices})
        retries = {self._executor.submit(self._retry, dict(param_sets[i]), first): i for i, first in sorted(failed.items())}
        for future in as_completed(retries):
            collector.deliver([retries[future]], [future.result()])
        return collector.done()

    def _retry(self, params: dict[str, float], first: str) -> Evaluation:
        return retry_alone(self.objective, params, first)

    def close(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None


class LocalPoolEvaluator:
    """A pool of ``workers`` spawned processes; by default one chunk per worker per batch."""

    def __init__(self, objective: Objective, *, workers: int = 2, batch_size: int | None = None) -> None:
        if int(workers) != workers or workers < 1:
            raise OptimizeError(f"workers: must be a positive integer for a process pool (0 evaluates in-process), got {workers}")
        _check_batch_size(batch_size)
        import multiprocessing

        self.objective = objective
        self.workers = int(workers)
        self.batch_size = batch_size
        self.description = f"local process pool ({self.workers} workers)"
        self._context = multiprocessing.get_context("spawn")
        self._executor: ProcessPoolExecutor | None = None

    def _pool(self) -> ProcessPoolExecutor:
        if self._executor is None:
            self._executor = ProcessPoolExecutor(max_workers=self.workers, mp_context=self._context,
                                                 initializer=exit_with_parent, initargs=(os.getpid(),))
        return self._executor

    def _discard_pool(self) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def evaluate(self, param_sets, on_chunk=None):
        collector = _Collector(len(param_sets), on_chunk)
        size = self.batch_size or max(1, math.ceil(len(param_sets) / self.workers))
        failed: dict[int, str] = {}
        pool = self._pool()
        futures = {pool.submit(run_chunk, self.objective, [dict(param_sets[i]) for i in idx]): idx
                   for idx in chunk_indices(len(param_sets), size)}
        broken = False
        for future in as_completed(futures):
            indices = futures[future]
            try:
                records = future.result()
            except Exception as exc:
                broken = broken or isinstance(exc, BrokenProcessPool)
                failed.update({i: _describe(exc) for i in indices})
            else:
                collector.deliver(indices, records)
        if broken:
            self._discard_pool()
        if failed:
            self._retry(param_sets, failed, collector)
        return collector.done()

    def _retry(self, param_sets, failed: dict[int, str], collector: _Collector) -> None:
        with ThreadPoolExecutor(max_workers=self.workers) as threads:
            futures = {threads.submit(self._isolated, dict(param_sets[i]), first): i for i, first in sorted(failed.items())}
            for future in as_completed(futures):
                collector.deliver([futures[future]], [future.result()])

    def _isolated(self, params: dict[str, float], first: str) -> Evaluation:
        with ProcessPoolExecutor(max_workers=1, mp_context=self._context, initializer=exit_with_parent,
                                 initargs=(os.getpid(),)) as single:
            try:
                return single.submit(run_chunk, self.objective, [params]).result()[0]
            except Exception as exc:
                return _retry_failure(first, exc)

    def close(self) -> None:
        self._discard_pool()


def _check_dask_address(address: str, timeout_s: float) -> None:
    """A TCP address without a port (``--dask 'not an address'``) is refused before a Client is made: a
    Client that fails to start prints a traceback from its ``__del__`` at exit."""
    from distributed.comm import get_address_host_port, parse_address

    if not (isinstance(timeout_s, (int, float)) and 0.0 < timeout_s <= 3600.0):
        raise OptimizeError(f"dask timeout: must be in (0, 3600] s, got {timeout_s!r}")
    try:
        scheme, _ = parse_address(address)
        if scheme in ("tcp", "tls"):
            get_address_host_port(address)
    except (ValueError, TypeError) as exc:
        raise EvaluationError(f"dask: {address!r} is not a scheduler address ({exc}); "
                              "give HOST:PORT or tcp://HOST:PORT") from None


class DaskEvaluator:
    """Chunks of a batch as tasks on an existing dask.distributed cluster at ``address``."""

    def __init__(self, objective: Objective, address: str, *, batch_size: int | None = None, timeout_s: float = 10.0) -> None:
        _check_batch_size(batch_size)
        from distributed import Client

        self.objective = objective
        self.batch_size = batch_size
        self.address = address
        _check_dask_address(address, timeout_s)
        try:
            self._client = Client(address, timeout=timeout_s, set_as_default=False)
        except Exception as exc:
            raise EvaluationError(
                f"dask: cannot reach a scheduler at {address!r} within {timeout_s:g} s: {type(exc).__name__}: {exc}"
            ) from exc
        self.description = f"dask cluster at {address}"

    def _threads(self) -> int:
        return max(1, sum(self._client.nthreads().values()))

    def evaluate(self, param_sets, on_chunk=None):
        from distributed import as_completed as dask_completed

        collector = _Collector(len(param_sets), on_chunk)
        size = self.batch_size or max(1, math.ceil(len(param_sets) / self._threads()))
        futures = {}
        for idx in chunk_indices(len(param_sets), size):
            future = self._client.submit(run_chunk, self.objective, [dict(param_sets[i]) for i in idx], pure=False)
            futures[future.key] = (future, idx)
        failed: dict[int, str] = {}
        with self._client.as_current():
            for future in dask_completed([f for f, _ in futures.values()]):
                indices = futures[future.key][1]
                try:
                    records = future.result()
                except Exception as exc:
                    failed.update({i: _describe(exc) for i in indices})
                else:
                    collector.deliver(indices, records)
        self._retry(param_sets, failed, collector)
        return collector.done()

    def _retry(self, param_sets, failed: dict[int, str], collector: _Collector) -> None:
        from distributed import as_completed as dask_completed

        futures = {}
        for i, first in sorted(failed.items()):
            future = self._client.submit(run_chunk, self.objective, [dict(param_sets[i])], pure=False)
            futures[future.key] = (future, i, first)
        with self._client.as_current():
            for future in dask_completed([f for f, _, _ in futures.values()]):
                _, i, first = futures[future.key]
                try:
                    record = future.result()[0]
                except Exception as exc:
                    record = _retry_failure(first, exc)
                collector.deliver([i], [record])

    def close(self) -> None:
        self._client.close()


LOCAL_BACKENDS = ("threads", "processes")
DEFAULT_LOCAL = "threads"   # measured faster for the co-simulation: docs/benchmarks.md (bench/throughput.py)


MAX_WORKERS = 1024   # local threads or processes of one run


def check_options(*, workers: int = 2, dask: str | None = None, batch_size: int | None = None,
                  dask_timeout_s: float = 10.0, local: str = DEFAULT_LOCAL) -> None:
    """make_evaluator's checks of its options, starting nothing (the CLI runs them before the store opens)."""
    _check_batch_size(batch_size)
    if dask:
        _check_dask_address(dask, dask_timeout_s)
        return
    if int(workers) != workers or workers < 0:
        raise OptimizeError(f"workers: must be 0 (in-process) or a positive integer, got {workers}")
    if workers > MAX_WORKERS:
        raise OptimizeError(f"workers: at most {MAX_WORKERS} local workers, got {workers}")
    if workers and local not in LOCAL_BACKENDS:
        raise OptimizeError(f"local workers: must be one of {', '.join(LOCAL_BACKENDS)}, got {local!r}")


def make_evaluator(objective: Objective, *, workers: int = 2, dask: str | None = None, batch_size: int | None = None,
                   dask_timeout_s: float = 10.0, local: str = DEFAULT_LOCAL) -> Evaluator:
    """``dask`` wins over ``workers``; ``workers=0`` evaluates in this process; otherwise ``local``
    (``threads`` or ``processes``) says how the local workers run."""
    if dask:
        return DaskEvaluator(objective, dask, batch_size=batch_size, timeout_s=dask_timeout_s)
    if int(workers) != workers or workers < 0:
        raise OptimizeError(f"workers: must be 0 (in-process) or a positive integer, got {workers}")
    if workers > MAX_WORKERS:
        raise OptimizeError(f"workers: at most {MAX_WORKERS} local workers, got {workers}")
    if workers == 0:
        return InlineEvaluator(objective, batch_size=batch_size)
    if local not in LOCAL_BACKENDS:
        raise OptimizeError(f"local workers: must be one of {', '.join(LOCAL_BACKENDS)}, got {local!r}")
    if local == "threads":
        return LocalThreadEvaluator(objective, workers=workers, batch_size=batch_size)
    return LocalPoolEvaluator(objective, workers=workers, batch_size=batch_size)
