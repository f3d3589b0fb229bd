"""The driver's pipeline (issue 25): one store transaction per generation, written while the next
generation evaluates; the thread evaluator hands out one individual per task."""

import threading
import time

import pandas as pd
import pytest

from pawjump.optimize import OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize import driver
from pawjump.optimize.evaluators import InlineEvaluator, LocalThreadEvaluator
from pawjump.study import store


def _run(url, name, evaluator, generations=4, population=10):
    settings = OptimizerSettings(optimizer="ga", population=population, seed=4,
                                 stop_rules=StopRules(generations=generations))
    space = default_space()
    study = store.open_study(url, name, config=settings.resume_config(space), resume=False)
    return driver.run(make_optimizer(settings, space), evaluator, study)


def _rows(url, name):
    frame = store.trials_dataframe(url, name).sort_values(["generation", "individual"]).reset_index(drop=True)
    return frame.drop(columns=["number", "wall_time_s"])


def test_one_store_transaction_per_generation_on_the_writer_thread(storage_url, bowl, monkeypatch):
    calls = []
    real = store.add_trials

    def counted(study, records, bounds):
        calls.append((threading.current_thread().name, sorted({r.generation for r in records}),
                      [r.individual for r in records]))
        return real(study, records, bounds)

    monkeypatch.setattr(store, "add_trials", counted)
    result = _run(storage_url, "s", InlineEvaluator(bowl, batch_size=3))
    assert len(calls) == result.generations == 4
    assert [gens for _, gens, _ in calls] == [[0], [1], [2], [3]]
    assert all(name.startswith("pawjump-store") for name, _, _ in calls)
    assert all(ind == sorted(ind) for _, _, ind in calls)          # stored in individual order
    assert len(store.trials_dataframe(storage_url, "s")) == result.evaluations
    assert result.timings.store_write_s > 0
    assert result.timings.total_s >= result.timings.evaluate_s + result.timings.overhead_s - 1e-6


def test_the_next_generation_evaluates_while_the_last_one_is_written(storage_url, bowl, monkeypatch):
    """A slow store (0.2 s a commit) overlaps the next generation's evaluation (0.2 s): four
    generations take well under the 1.6 s of a serial store-then-evaluate loop."""
    real = store.add_trials

    def slow(study, records, bounds):
        time.sleep(0.2)
        return real(study, records, bounds)

    class Slow:
        description = "slow"

        def evaluate(self, param_sets, on_chunk=None):
            time.sleep(0.2)
            return InlineEvaluator(bowl).evaluate(param_sets, on_chunk)

        def close(self):
            pass

    monkeypatch.setattr(store, "add_trials", slow)
    result = _run(storage_url, "s", Slow())
    assert result.timings.store_write_s >= 0.8
    assert result.timings.total_s < 1.45          # serial: 4 x (0.2 + 0.2) = 1.6 s at the least
    assert len(store.trials_dataframe(storage_url, "s")) == result.evaluations


def test_a_store_error_is_raised_not_lost(storage_url, bowl, monkeypatch):
    def broken(study, records, bounds):
        raise RuntimeError("disk full")

    monkeypatch.setattr(store, "add_trials", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        _run(storage_url, "s", InlineEvaluator(bowl))


def test_threads_give_the_inline_records(tmp_path, bowl):
    inline, threads = f"sqlite:///{tmp_path / 'a.db'}", f"sqlite:///{tmp_path / 'b.db'}"
    _run(inline, "s", InlineEvaluator(bowl))
    evaluator = LocalThreadEvaluator(bowl, workers=2)
    try:
        _run(threads, "s", evaluator)
    finally:
        evaluator.close()
    pd.testing.assert_frame_equal(_rows(inline, "s"), _rows(threads, "s"))


def test_thread_tasks_hold_one_individual(bowl):
    sizes = []

    def objective(param_sets):
        sizes.append(len(param_sets))
        return bowl(param_sets)

    lower = {name: low for name, (low, _) in default_space().bounds.items()}
    evaluator = LocalThreadEvaluator(objective, workers=2)
    try:
        records = evaluator.evaluate([dict(lower) for _ in range(7)])
    finally:
        evaluator.close()
    assert sizes == [1] * 7 and len(records) == 7
