"""Evaluation backends: identical records in-process, on a process pool and on Dask; retry-once for
dying workers and raising objectives; clear errors for bad backends."""

import types

import distributed   # a core dependency (dask[distributed]), not an optional extra
import pytest

from pawjump.optimize import OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize.evaluators import (
    DaskEvaluator, EvaluationError, InlineEvaluator, LocalPoolEvaluator, make_evaluator,
)
from pawjump.optimize import objectives
from pawjump.optimize.objectives import SimulationObjective
from pawjump.optimize.space import OptimizeError
from pawjump.study.record import Evaluation
from pawjump.optimize.synthetic import Crashing, Raising


def _batch(n=9, seed=0):
    optimizer = make_optimizer(OptimizerSettings(population=n, seed=seed), default_space())
    return optimizer.ask()


def _comparable(records):
    return [(r.height_m, r.failed, r.failure_reason, dict(r.metrics)) for r in records]


def test_pool_matches_inline_and_reports_chunks(bowl):
    batch = _batch(9)
    chunks = []
    inline = InlineEvaluator(bowl).evaluate(batch)
    pool = LocalPoolEvaluator(bowl, workers=2, batch_size=4)
    try:
        records = pool.evaluate(batch, on_chunk=lambda idx, recs: chunks.append(idx))
        again = pool.evaluate(batch)        # the pool is reused
    finally:
        pool.close()
    assert _comparable(records) == _comparable(inline) == _comparable(again)
    assert sorted(chunks) == [[0, 1, 2, 3], [4, 5, 6, 7], [8]]
    assert all(r.wall_time_s >= 0 for r in records)


@pytest.mark.parametrize("once", [True, False])
def test_dying_worker_is_retried_once_then_failed(bowl, tmp_path, once):
    batch = _batch(6)
    omega = sorted(p["omega1"] for p in batch)
    # once: one individual kills its first worker only, and its retry succeeds;
    # always: the two with the highest omega1 kill every worker that evaluates them
    threshold = omega[-2] if once else omega[-3]
    objective = Crashing.around(bowl, "omega1", threshold, once_dir=str(tmp_path) if once else None)
    expected = InlineEvaluator(bowl).evaluate(batch)
    pool = LocalPoolEvaluator(objective, workers=2)
    try:
        records = pool.evaluate(batch)
        follow_up = pool.evaluate(batch[:1])   # the run carries on with a fresh pool
    finally:
        pool.close()
    culprits = [i for i, p in enumerate(batch) if p["omega1"] > threshold]
    assert len(culprits) == (1 if once else 2)
    for i, (got, want) in enumerate(zip(records, expected)):
        if i in culprits and not once:
            assert got.failed and got.height_m == 0.0
            assert got.failure_reason == "worker died (retried once; first attempt: worker died)"
        else:                                  # innocent neighbours (and a recovered culprit) are unharmed
            assert _comparable([got]) == _comparable([want])
    assert _comparable(follow_up) == _comparable(expected[:1])


def test_raising_objective_retried_then_failed_in_process(bowl):
    batch = _batch(5)
    threshold = sorted(p["t_w"] for p in batch)[-2]
    records = InlineEvaluator(Raising(bowl, "t_w", threshold), batch_size=2).evaluate(batch)
    expected = InlineEvaluator(bowl).evaluate(batch)
    for p, got, want in zip(batch, records, expected):
        if p["t_w"] > threshold:
            assert got.failed and got.failure_reason.startswith("evaluation error: RuntimeError: synthetic error")
            assert "retried once" in got.failure_reason
        else:
            assert _comparable([got]) == _comparable([want])


def test_dask_local_cluster_matches_local(bowl):
    batch = _batch(7)
    threshold = sorted(p["t_w"] for p in batch)[-2]
    objective = Raising(bowl, "t_w", threshold)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        dask = DaskEvaluator(objective, cluster.scheduler_address, batch_size=3)
        try:
            records = dask.evaluate(batch)
        finally:
            dask.close()
    assert _comparable(records) == _comparable(InlineEvaluator(objective).evaluate(batch))
    assert sum("evaluation error" in (r.failure_reason or "") for r in records) == 1


def test_unreachable_dask_address_is_a_clear_error(bowl):
    with pytest.raises(EvaluationError, match=r"dask: cannot reach a scheduler at 'tcp://127.0.0.1:9' within 1 s"):
        DaskEvaluator(bowl, "tcp://127.0.0.1:9", timeout_s=1.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(workers=-1), "workers: must be 0"),
    (dict(workers=2, batch_size=0), "batch size: must be a positive integer"),
])
def test_bad_evaluator_settings(bowl, kwargs, message):
    with pytest.raises(OptimizeError, match=message):
        make_evaluator(bowl, **kwargs)


def test_simulation_objective_converts_results_and_invalid_params(monkeypatch):
    """The default objective against a stand-in simulate_many (the contract of docs/CONTRACTS.md)."""
    calls = []

    def simulate_many(param_sets, *, robot=None, scenario=None, workers=None):
        calls.append((len(param_sets), workers))
        out = []
        for p in param_sets:
            failed = p.omega3 > 40
            out.append(types.SimpleNamespace(
                params=p, jump_height_m=0.0 if failed else 0.1, failed=failed,
                failure_reason="tipped over" if failed else None,
                metrics={"jump_height_m": 0.0 if failed else 0.1, "takeoff_time_s": 0.71, "failed": failed,
                         "failure_reason": "tipped over" if failed else None, "trace_like": [1, 2]}))
        return out

    monkeypatch.setattr(objectives, "simulate_many", simulate_many)
    objective = SimulationObjective()
    batch = _batch(4)
    batch[1] = {**batch[1], "omega3": 45.0}
    batch[2] = {**batch[2], "t_r1": 0.8, "t_r2": 0.7}          # rear rotation ends before it starts
    records = InlineEvaluator(objective).evaluate(batch)
    assert calls == [(3, 1)]
    assert records[0] == Evaluation(0.1, False, None, {"takeoff_time_s": 0.71}, records[0].wall_time_s)
    assert records[1].failed and records[1].failure_reason == "tipped over"
    assert records[2].failed and records[2].failure_reason.startswith("invalid parameters: t_r2")
    with pytest.raises(OptimizeError, match="takes only the jump parameters"):
        objective.check_names([*default_space().names, "d"])
