"""What optuna-dashboard reads from a pawjump study: the objective's name and direction, each trial's
real start and end, the failure reason."""

import datetime as dt

import optuna
import pytest

from pawjump.study import store
from pawjump.parameters import PARAMETER_NAMES, PRESETS
from pawjump.study.record import Evaluation

BOUNDS = {p: (0.0, 100.0) for p in PARAMETER_NAMES}
WALL_S = (0.25, 0.5, 0.75)


def _records():
    manual = PRESETS["manual"].as_dict()
    return [Evaluation(0.0 if i == 1 else 0.1 + 0.01 * i, i == 1, "tipped back" if i == 1 else None, metrics={},
                       wall_time_s=w, params={**manual, "omega1": 40.0 + i}, generation=0, individual=i, optimizer="ga")
            for i, w in enumerate(WALL_S)]


@pytest.mark.parametrize("path", ["bulk", "add_trial"])
def test_dashboard_metadata(storage_url, monkeypatch, path):
    if path == "add_trial":   # the fallback writer for schemas the bulk writer was not checked against
        monkeypatch.setattr(store, "_bulk_ok", lambda storage: False)
    study = store.open_study(storage_url, "s", config={"optimizer": "ga"}, resume=False)
    before = dt.datetime.now(dt.timezone.utc).replace(tzinfo=None)
    store.add_trials(study, _records(), BOUNDS)
    after = dt.datetime.now(dt.timezone.utc).replace(tzinfo=None)

    loaded = optuna.load_study(study_name="s", storage=storage_url)
    assert loaded.metric_names == ["jump_height_m"]
    assert loaded.direction == optuna.study.StudyDirection.MAXIMIZE
    trials = loaded.get_trials()
    durations = [(t.datetime_complete - t.datetime_start).total_seconds() for t in trials]
    assert durations == pytest.approx(WALL_S, abs=1e-5)
    # laid back to back, the last ending when the batch was stored
    assert all(a.datetime_complete == b.datetime_start for a, b in zip(trials, trials[1:]))
    assert before <= trials[-1].datetime_complete <= after
    assert trials[1].state == optuna.trial.TrialState.FAIL and trials[1].user_attrs["failure_reason"] == "tipped back"
    assert "failure_reason" not in trials[0].user_attrs


def test_resume_names_an_unnamed_study(storage_url):
    raw = optuna.create_study(storage=storage_url, study_name="old", direction="maximize")
    raw.set_user_attr(store.CONFIG_ATTR, {"optimizer": "ga"})
    assert raw.metric_names is None
    resumed = store.open_study(storage_url, "old", config={"optimizer": "ga"}, resume=True)
    assert resumed.metric_names == ["jump_height_m"]


def test_trial_times_lay_a_batch_back_to_back():
    end = dt.datetime(2026, 1, 1, 12, 0, 0)
    times = store.trial_times(_records(), end)
    assert times[-1][1] == end
    assert times[0][0] == end - dt.timedelta(seconds=sum(WALL_S))
    assert [(b - a).total_seconds() for a, b in times] == pytest.approx(WALL_S)
