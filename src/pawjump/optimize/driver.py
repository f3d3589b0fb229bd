"""The driver: ask -> evaluate -> tell -> store, one generation (batch) at a time, resumable.

Each generation's new evaluations are stored in one transaction, on a writer thread, while the next
generation evaluates (the optimizer needs only the heights; the store's commit would otherwise keep the
workers waiting). The driver waits for a generation's write before submitting the next one and before it
returns, and stores the finished part of a generation when the run is interrupted inside it.

Resume rebuilds the optimizer by replaying the store: the optimizer is built afresh with the stored
settings and seed; for each generation it asks a batch, takes every individual already stored for that
(generation, individual) slot (checking that the stored parameters are the ones asked), evaluates only
the missing ones, and tells the heights. Optimizers are deterministic given their seed and the heights
they are told, so the replayed run asks exactly what the interrupted one asked: finished evaluations are
neither lost nor repeated, and the resumed run ends where an uninterrupted one would have.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import optuna

from pawjump.study import lease

from pawjump.study import store
from pawjump.optimize.base import Optimizer
from pawjump.optimize.evaluators import Evaluator
from pawjump.optimize.space import OptimizeError
from pawjump.study.record import Evaluation


class ResumeError(RuntimeError):
    """The store does not match what the optimizer asks on replay."""


@dataclass(frozen=True)
class GenerationSummary:
    generation: int
    evaluations: int          # total so far, replayed included
    batch_size: int
    replayed: int             # of this batch, taken from the store
    best_height_m: float      # best so far
    mean_height_m: float      # mean of the population (GA: survivors and children) or of the batch; failed = 0
    failed: int               # of this batch
    wall_time_s: float        # since the run (this process) started
    best_jump_height_m: float = 0.0   # best crossing height (jump_height_m) so far, whatever is optimized


@dataclass(frozen=True)
class Timings:
    """Seconds spent in each step of the loop (this process)."""

    ask_s: float = 0.0
    evaluate_s: float = 0.0
    store_s: float = 0.0      # waiting for the store (the writer thread's commits not overlapped by evaluation)
    tell_s: float = 0.0
    total_s: float = 0.0
    store_write_s: float = 0.0   # the writer thread's time in the store's commits (mostly overlapped)

    @property
    def overhead_s(self) -> float:
        """Optimizer and store time (what is not evaluation)."""
        return self.ask_s + self.tell_s + self.store_s


@dataclass(frozen=True)
class RunResult:
    best_height_m: float
    best_params: dict[str, float] | None
    evaluations: int
    new_evaluations: int
    replayed_evaluations: int
    generations: int
    stop_reasons: dict[str, Any]
    history: tuple[GenerationSummary, ...]
    timings: Timings
    simulated_s: float = 0.0  # sum of the workers' wall time per evaluation (new evaluations)
    best_jump_height_m: float = 0.0              # best crossing height evaluated (any objective)
    best_jump_params: dict[str, float] | None = None
    extra: dict[str, Any] = field(default_factory=dict)


GenerationCallback = Callable[[GenerationSummary], None]
EvaluationCallback = Callable[[int], None]


def _matches(stored: Mapping[str, float], asked: Mapping[str, float]) -> bool:
    if set(stored) != set(asked):
        return False
    return all(math.isclose(stored[n], asked[n], rel_tol=1e-9, abs_tol=1e-12) for n in asked)


class _Clock:
    def __init__(self) -> None:
        self.totals = {"ask": 0.0, "evaluate": 0.0, "store": 0.0, "tell": 0.0}

    def timed(self, key: str, fn, *args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            self.totals[key] += time.perf_counter() - start


def run(
    optimizer: Optimizer,
    evaluator: Evaluator,
    study: optuna.Study,
    *,
    budget: int | None = None,
    on_generation: GenerationCallback | None = None,
    on_evaluations: EvaluationCallback | None = None,
) -> RunResult:
    """Run ``optimizer`` until it stops or ``budget`` evaluations are stored; resumes what ``study`` holds.

    ``on_evaluations(n)`` is called as n new evaluations finish; ``on_generation`` after each tell.
    """
    if budget is not None and (int(budget) != budget or budget < 1):
        raise OptimizeError(f"evaluations: must be a positive integer, got {budget}")
    with lease.hold(study) as held:   # one writer per study (pawjump.study.lease)
        return _run(optimizer, evaluator, study, held, budget=budget, on_generation=on_generation,
                    on_evaluations=on_evaluations)


class _GenerationWriter:
    """Stores each generation's new evaluations in one transaction on a thread of its own, so that the
    next generation evaluates meanwhile; one write in flight at a time, in generation order."""

    def __init__(self, study: optuna.Study, bounds, held, clock: _Clock) -> None:
        self._study, self._bounds, self._held, self._clock = study, bounds, held, clock
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="pawjump-store")
        self._pending: Future | None = None
        self.write_s = 0.0

    def submit(self, placed: list[Evaluation]) -> None:
        """Queue ``placed`` (one generation's) after the write in flight; stored in individual order."""
        self.wait()
        if not placed:
            return
        self._held.check()
        self._pending = self._pool.submit(self._write, sorted(placed, key=lambda r: r.individual))

    def _write(self, placed: list[Evaluation]) -> None:
        start = time.perf_counter()
        try:
            store.add_trials(self._study, placed, self._bounds)
        finally:
            self.write_s += time.perf_counter() - start

    def wait(self) -> None:
        """Block until the write in flight is committed (its error raises here)."""
        pending, self._pending = self._pending, None
        if pending is not None:
            self._clock.timed("store", pending.result)

    def close(self) -> None:
        try:
            self.wait()
        finally:
            self._pool.shutdown(wait=True)


def _run(optimizer, evaluator, study, held, *, budget, on_generation, on_evaluations) -> RunResult:
    started = time.perf_counter()
    clock = _Clock()
    evaluations_stored = store.load_evaluations(study)
    _refuse_duplicate_slots(study.study_name, evaluations_stored)
    stored = store.group_by_generation(evaluations_stored)
    writer = _GenerationWriter(study, optimizer.space.bounds, held, clock)
    history: list[GenerationSummary] = []
    best_height, best_params = 0.0, None
    best_jump, best_jump_params = 0.0, None
    evaluations = new = replayed_total = 0
    simulated = 0.0
    reasons: dict[str, Any] = {}
    unsaved: list[Evaluation] = []   # this generation's finished evaluations, not yet handed to the writer
    try:
        while True:
            reasons = dict(optimizer.stop())
            if budget is not None and evaluations >= budget:
                reasons["evaluations"] = budget
            if reasons:
                break
            generation = optimizer.generation
            batch = clock.timed("ask", optimizer.ask)
            records, replayed = _replay(generation, batch, stored.get(generation, {}))

            def on_chunk(indices: list[int], chunk_records: list[Evaluation]) -> None:
                unsaved.extend(r.placed(params=batch[j], generation=generation, individual=j, optimizer=optimizer.name)
                               for j, r in zip(indices, chunk_records))
                if on_evaluations is not None:
                    on_evaluations(len(indices))

            missing = [j for j in range(len(batch)) if records[j] is None]
            if missing:
                fresh = clock.timed("evaluate", evaluator.evaluate, [batch[j] for j in missing],
                                    lambda idx, recs: on_chunk([missing[i] for i in idx], recs))
                for j, record in zip(missing, fresh, strict=True):
                    records[j] = record
                    simulated += record.wall_time_s
            heights = [r.score for r in records]
            clock.timed("tell", optimizer.tell, batch, heights)
            writer.submit(unsaved)
            unsaved = []

            evaluations += len(batch)
            new += len(missing)
            replayed_total += replayed
            for params, h, r in zip(batch, heights, records):
                if best_params is None or h > best_height:
                    best_height, best_params = h, dict(params)
                crossing = 0.0 if r.failed or not math.isfinite(r.height_m) else float(r.height_m)
                if best_jump_params is None or crossing > best_jump:
                    best_jump, best_jump_params = crossing, dict(params)
            summary = GenerationSummary(
                generation=generation, evaluations=evaluations, batch_size=len(batch), replayed=replayed,
                best_height_m=best_height, mean_height_m=_population_mean(optimizer, heights),
                failed=sum(1 for r in records if r.failed), wall_time_s=time.perf_counter() - started,
                best_jump_height_m=best_jump,
            )
            history.append(summary)
            if on_generation is not None:
                on_generation(summary)
    except BaseException:
        if unsaved:   # interrupted inside a generation: keep what finished (a resume replays it)
            try:
                writer.submit(unsaved)
            except Exception:   # the store or the lease failed too: the interruption is the error to report
                pass
        raise
    finally:
        writer.close()
    total = time.perf_counter() - started
    t = clock.totals
    return RunResult(
        best_height_m=best_height, best_params=best_params, evaluations=evaluations, new_evaluations=new,
        replayed_evaluations=replayed_total, generations=len(history), stop_reasons=reasons,
        history=tuple(history), simulated_s=simulated, best_jump_height_m=best_jump, best_jump_params=best_jump_params,
        timings=Timings(ask_s=t["ask"], evaluate_s=t["evaluate"], store_s=t["store"], tell_s=t["tell"], total_s=total,
                        store_write_s=writer.write_s),
    )


def _population_mean(optimizer: Optimizer, heights: Sequence[float]) -> float:
    population = getattr(optimizer, "population_heights", None)  # the GA keeps survivors without re-asking
    values = population if population is not None and len(population) else heights
    return float(np.mean(values)) if len(values) else 0.0


def _replay(generation: int, batch: Sequence[Mapping[str, float]],
            stored: Mapping[int, Evaluation]) -> tuple[list[Evaluation | None], int]:
    records: list[Evaluation | None] = [None] * len(batch)
    for j, params in enumerate(batch):
        found = stored.get(j)
        if found is None:
            continue
        if not _matches(found.params, params):
            raise ResumeError(
                f"resume: generation {generation}, individual {j}: the store holds {found.params} but the "
                f"optimizer asks for {dict(params)}; the study was written by other settings or code"
            )
        records[j] = found
    extra = set(stored) - set(range(len(batch)))
    if extra:
        raise ResumeError(f"resume: generation {generation} in the store has individuals {sorted(extra)} beyond the batch of {len(batch)}")
    return records, sum(r is not None for r in records)


def _refuse_duplicate_slots(study_name: str, evaluations: Sequence[Evaluation]) -> None:
    """A (generation, individual) slot stored twice means two runs wrote the study at once: refuse it."""
    counts: dict[tuple[int, int], int] = {}
    for e in evaluations:
        counts[(e.generation, e.individual)] = counts.get((e.generation, e.individual), 0) + 1
    twice = sorted(slot for slot, n in counts.items() if n > 1)
    if twice:
        g, i = twice[0]
        raise ResumeError(
            f"resume: study {study_name!r} holds {len(twice)} slot(s) stored more than once (first: generation {g}, "
            f"individual {i}, {counts[twice[0]]} trials): two runs wrote it at once; it cannot be replayed, "
            "start a new study")
