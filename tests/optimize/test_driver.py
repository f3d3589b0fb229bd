"""The driver: every evaluation stored once, resume by replay (no loss, no repeat), identical across backends."""

import pandas as pd
import distributed   # a core dependency (dask[distributed]), not an optional extra
import pytest

from pawjump.study import store
from pawjump.optimize import OPTIMIZER_NAMES, OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize import driver
from pawjump.optimize.evaluators import InlineEvaluator, LocalPoolEvaluator, DaskEvaluator
from pawjump.optimize.space import OptimizeError

POPULATION = {"ga": 10, "cmaes": 8, "tpe": 6, "gp": 6, "optuna-gp": 4, "cmaes-ipop": 8, "auto": 8, "lq-cmaes": 8}   # optuna-gp: ~1 s a point; 5 x 4 > 15


def _settings(name, seed=0, generations=5):
    return OptimizerSettings(optimizer=name, population=POPULATION[name], seed=seed,
                             stop_rules=StopRules(generations=generations))


def _run(url, study_name, settings, evaluator, *, resume=False, budget=None, **kw):
    space = default_space()
    study = store.open_study(url, study_name, config=settings.resume_config(space), resume=resume)
    return driver.run(make_optimizer(settings, space), evaluator, study, budget=budget, **kw)


class Interrupting:
    """An evaluator that is 'killed' (KeyboardInterrupt) after delivering ``chunks`` chunks."""

    def __init__(self, inner, chunks):
        self.inner, self.left, self.description = inner, chunks, "interrupting"

    def evaluate(self, param_sets, on_chunk=None):
        def forward(indices, records):
            if self.left == 0:
                raise KeyboardInterrupt
            self.left -= 1
            on_chunk(indices, records)
        return self.inner.evaluate(param_sets, forward)

    def close(self):
        pass


def _slots(url, name):
    frame = store.trials_dataframe(url, name)
    return list(zip(frame["generation"], frame["individual"]))


def test_every_evaluation_is_one_trial(storage_url, bowl):
    seen = []
    result = _run(storage_url, "s", _settings("ga"), InlineEvaluator(bowl), on_generation=seen.append)
    frame = store.trials_dataframe(storage_url, "s")
    assert len(frame) == result.evaluations == result.new_evaluations == 10 + 4 * 5
    assert [s.generation for s in seen] == list(range(5)) and seen[-1].evaluations == 30
    assert set(frame["optimizer"]) == {"ga"} and frame["bowl_r2"].notna().sum() == (frame["state"] == "COMPLETE").sum()
    assert result.best_height_m == frame["jump_height_m"].max()
    assert result.timings.total_s >= result.timings.evaluate_s + result.timings.overhead_s - 1e-6


@pytest.mark.parametrize("name", OPTIMIZER_NAMES)
def test_resume_after_interrupt_neither_loses_nor_repeats(storage_url, bowl, name):
    settings = _settings(name)
    full = _run(storage_url, "full", settings, InlineEvaluator(bowl, batch_size=3))
    with pytest.raises(KeyboardInterrupt):
        _run(storage_url, "cut", settings, Interrupting(InlineEvaluator(bowl, batch_size=3), chunks=5))
    stored = len(_slots(storage_url, "cut"))
    assert 5 <= stored <= 15 < full.evaluations                      # five chunks of at most three
    resumed = _run(storage_url, "cut", settings, InlineEvaluator(bowl, batch_size=3), resume=True)
    slots = _slots(storage_url, "cut")
    assert len(slots) == len(set(slots)) == full.evaluations       # nothing repeated, nothing lost
    assert resumed.replayed_evaluations == stored and resumed.new_evaluations == full.evaluations - stored
    assert (resumed.best_height_m, resumed.best_params) == (full.best_height_m, full.best_params)
    a = store.trials_dataframe(storage_url, "full").sort_values(["generation", "individual"]).reset_index(drop=True)
    b = store.trials_dataframe(storage_url, "cut").sort_values(["generation", "individual"]).reset_index(drop=True)
    cols = ["generation", "individual", "jump_height_m", "state", *default_space().names]
    pd.testing.assert_frame_equal(a[cols], b[cols])


def test_resume_with_other_code_or_seed_is_refused(storage_url, bowl):
    _run(storage_url, "s", _settings("ga", seed=1), InlineEvaluator(bowl))
    space = default_space()
    study = store.open_study(storage_url, "s", config=_settings("ga", seed=1).resume_config(space), resume=True)
    other = make_optimizer(_settings("ga", seed=2), space)  # as if the code had changed under the same config
    with pytest.raises(driver.ResumeError, match="generation 0, individual 1: the store holds"):
        driver.run(other, InlineEvaluator(bowl), study)


def test_budget_stops_after_whole_batches(storage_url, bowl):
    result = _run(storage_url, "s", _settings("cmaes", generations=100), InlineEvaluator(bowl), budget=20)
    assert result.evaluations == 24 and result.stop_reasons == {"evaluations": 20}
    with pytest.raises(OptimizeError, match="evaluations: must be a positive integer"):
        _run(storage_url, "t", _settings("cmaes"), InlineEvaluator(bowl), budget=0)


def test_backends_give_identical_runs(tmp_path, bowl):
    settings = _settings("ga", seed=3, generations=4)
    frames = {}
    pool = LocalPoolEvaluator(bowl, workers=2)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        backends = {"inline": InlineEvaluator(bowl), "pool": pool, "dask": DaskEvaluator(bowl, cluster.scheduler_address)}
        try:
            for label, evaluator in backends.items():
                url = f"sqlite:///{tmp_path / label}.db"
                _run(url, "s", settings, evaluator)
                frame = store.trials_dataframe(url, "s").sort_values(["generation", "individual"]).reset_index(drop=True)
                frames[label] = frame.drop(columns=["number", "wall_time_s"])
        finally:
            for evaluator in backends.values():
                evaluator.close()
    pd.testing.assert_frame_equal(frames["inline"], frames["pool"])
    pd.testing.assert_frame_equal(frames["inline"], frames["dask"])
