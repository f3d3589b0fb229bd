"""The evaluation store: round trip, FAIL trials with reasons, fast path == Optuna's add_trial, resume checks."""

import dataclasses
import math

import optuna
import pandas as pd
import pytest

from pawjump.study import store
from pawjump.parameters import PARAMETER_NAMES, PRESETS
from pawjump.study.record import Evaluation

BOUNDS = {p: (0.0, 100.0) for p in PARAMETER_NAMES}


def _records(n=6):
    manual = PRESETS["manual"].as_dict()
    out = []
    for i in range(n):
        failed = i % 3 == 2
        params = {k: v + 0.01 * i for k, v in manual.items()}
        if i == 4:
            params["omega2"] = 120.0            # outside its bounds (the GA does not clip)
        out.append(Evaluation(height_m=0.0 if failed else 0.01 * (i + 1), failed=failed,
                              failure_reason="tipped over" if failed else None, metrics={"takeoff_time_s": 0.7 + i},
                              wall_time_s=0.03, params=params, generation=i // 3, individual=i % 3, optimizer="ga"))
    return out


def _study(url, name="s", resume=False, config=None):
    return store.open_study(url, name, config=config or {"optimizer": "ga", "seed": 0}, resume=resume)


def test_round_trip(storage_url):
    records = _records()
    study = _study(storage_url)
    store.add_trials(study, records[:4], BOUNDS)
    store.add_trials(study, records[4:], BOUNDS)
    frame = store.trials_dataframe(storage_url, "s")
    assert list(frame.columns[:8]) == ["number", "state", "jump_height_m", "failure_reason", "generation",
                                       "individual", "optimizer", "wall_time_s"]
    assert list(frame.columns[8:16]) == list(PARAMETER_NAMES)
    assert list(frame["number"]) == list(range(6))
    assert list(frame["state"]) == ["COMPLETE", "COMPLETE", "FAIL"] * 2
    assert list(frame["jump_height_m"]) == [r.height_m for r in records]
    assert frame.loc[2, "failure_reason"] == "tipped over" and frame.loc[2, "jump_height_m"] == 0.0
    assert frame.loc[4, "omega2"] == 120.0 and frame.loc[1, "delta_r1"] == records[1].params["delta_r1"]
    assert list(frame["takeoff_time_s"]) == [0.7 + i for i in range(6)]
    assert list(frame["generation"]) == [0, 0, 0, 1, 1, 1]

    loaded = optuna.load_study(study_name="s", storage=storage_url)
    assert loaded.direction == optuna.study.StudyDirection.MAXIMIZE
    assert loaded.best_value == pytest.approx(0.05) and loaded.best_trial.params["omega2"] == 120.0
    evaluations = store.load_evaluations(loaded)
    assert [(e.generation, e.individual) for e in evaluations] == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
    assert evaluations[2].failed and evaluations[2].failure_reason == "tipped over" and evaluations[2].height_m == 0.0
    assert evaluations[4].params == records[4].params   # exact floats back


def test_fast_path_equals_optunas_add_trial(storage_url):
    records = _records()
    fast = _study(storage_url, "fast")
    store.add_trials(fast, records, BOUNDS)
    slow = _study(storage_url, "slow")
    slow.add_trials([store.frozen_trial(r, BOUNDS) for r in records])
    pd.testing.assert_frame_equal(store.trials_dataframe(storage_url, "fast"), store.trials_dataframe(storage_url, "slow"))
    a, b = fast.get_trials(), slow.get_trials()
    assert [(t.params, t.distributions, t.user_attrs, t.state, t.value) for t in a] == \
           [(t.params, t.distributions, t.user_attrs, t.state, t.value) for t in b]


def test_non_finite_height_is_a_failure(storage_url):
    record = _records(1)[0]
    bad = dataclasses.replace(record, height_m=math.nan)
    study = _study(storage_url)
    store.add_trials(study, [bad], BOUNDS)
    (trial,) = study.get_trials()
    assert trial.state.name == "FAIL" and trial.user_attrs["failure_reason"] == "non-finite height nan"


def test_new_study_must_not_exist_and_resume_must_match(storage_url):
    study = _study(storage_url, config={"optimizer": "ga", "seed": 1})
    store.add_trials(study, _records(2), BOUNDS)
    with pytest.raises(store.StoreError, match=r"'s' already exists \(2 trials\); pass --resume"):
        _study(storage_url, config={"optimizer": "ga", "seed": 1})
    with pytest.raises(store.StoreError, match="started with seed=1; this run asks for seed=2"):
        _study(storage_url, resume=True, config={"optimizer": "ga", "seed": 2})
    with pytest.raises(store.StoreError, match="no study named 'other' to resume"):
        _study(storage_url, "other", resume=True)
    assert len(_study(storage_url, resume=True, config={"optimizer": "ga", "seed": 1}).trials) == 2


@pytest.mark.parametrize("url, message", [
    ("sqlite:////no/such/dir/x.db", "directory '/no/such/dir' does not exist"),
    ("postgresql://u:p@127.0.0.1:1/db", "cannot open"),
    ("nosuchdialect://x", "cannot open"),
])
def test_unreachable_storage_is_a_clear_error(url, message):
    with pytest.raises(store.StoreError, match=message):
        store.open_storage(url)


def test_storage_url_defaults_and_paths(tmp_path):
    assert store.storage_url(None) == "sqlite:///pawjump.db"
    assert store.storage_url(str(tmp_path / "a.db")) == f"sqlite:///{tmp_path / 'a.db'}"
    assert store.storage_url("mysql://h/db") == "mysql://h/db"


def test_unknown_study_in_dataframe(storage_url):
    _study(storage_url)
    with pytest.raises(store.StoreError, match="no study named 'zzz'"):
        store.trials_dataframe(storage_url, "zzz")


def test_one_record_goes_in_and_comes_back(storage_url):
    """The store writes an Evaluation and reads back the same Evaluation (plus its trial number)."""
    records = _records()
    study = _study(storage_url)
    store.add_trials(study, records, BOUNDS)
    back = store.load_evaluations(study)
    assert back == [dataclasses.replace(r, number=i) for i, r in enumerate(records)]
    assert all("jump_height_m" not in e.metrics and "failed" not in e.metrics for e in back)
    with pytest.raises(store.StoreError, match="needs its params, generation, individual and optimizer"):
        store.add_trials(study, [Evaluation(0.1, False)], BOUNDS)
