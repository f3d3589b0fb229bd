"""Issue 11: both objectives (crossing, clearance), ``auto``, ``--robust``, active bounds, both values stored."""

import json

import numpy as np
import optuna
import pytest
from typer.testing import CliRunner

from pawjump.study import store
from pawjump.cli import app
from pawjump.optimize import OPTIMIZER_NAMES, OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize import driver
from pawjump.optimize.auto import AutoOptimizer, auto_plan
from pawjump.optimize.evaluators import InlineEvaluator
from pawjump.optimize.plan import RunPlan, Scoring, run_study
from pawjump.optimize.report import active_bounds
from pawjump.optimize.scoring import RobustObjective, Scored, statistic
from pawjump.optimize.space import OptimizeError
from pawjump.optimize.synthetic import Bowl, Terraced
from pawjump.parameters import JUMP_PARAMETERS, WIDE_BOUNDS, wide_bounds

# (population, generations) per optimizer on the 8-D terraced bowl (as tests/optimize/test_optimizers.py)
BUDGET = {"ga": (20, 25), "cmaes": (12, 25), "tpe": (10, 20), "gp": (10, 12), "optuna-gp": (6, 6),
          "cmaes-ipop": (12, 25), "auto": (16, 25), "lq-cmaes": (10, 15)}


def _loop(optimizer, objective):
    records = []
    while not optimizer.stop():
        batch = optimizer.ask()
        got = objective(batch)
        records += list(zip(batch, got))
        optimizer.tell(batch, [r.score for r in got])
    return records


def _search(name, objective, seed, budget):
    """One run on the terraced bowl: (r2 of the best point, best crossing found / peak, told == best)."""
    function = Terraced.in_space(default_space())
    population, generations = budget
    optimizer = make_optimizer(OptimizerSettings(optimizer=name, population=population, seed=seed,
                                                 stop_rules=StopRules(generations=generations)), default_space())
    records = _loop(optimizer, Scored(function, objective))
    _, r2 = function.bowl.height(optimizer.result.best_params)
    best_crossing = max(r.height_m for _, r in records)  # the crossing height found, whatever was optimized
    expected = max(r.objective_value for _, r in records if not r.failed)
    told_is_best = optimizer.result.best_height_m == pytest.approx(expected)
    return r2, best_crossing / function.peak_m, told_is_best


# The sequential GP on the stepped (crossing) objective amplifies 1e-11 differences between BLAS kernels
# into another search path, so one seed is one draw of a wide distribution (issue 24). Measured at 8 x 8,
# seeds 0-5 with the default OpenBLAS kernel and 0-9 with OPENBLAS_CORETYPE=Prescott: r2 of the best point
# 0.012-0.108 in 14 of 16 runs, 0.337 and 0.345 in two. A bootstrap of those 16 puts the median of 7 seeds
# below 0.081 in 90 % and below 0.108 in 99 % of draws: the test asserts the median of 7 <= 0.12.
GP_CROSSING_SEEDS, GP_CROSSING_BUDGET, GP_CROSSING_MEDIAN_R2 = range(7), (8, 8), 0.12
SINGLE_SEED_CASES = [(name, objective) for name in OPTIMIZER_NAMES for objective in ("crossing", "clearance")
                     if (name, objective) != ("optuna-gp", "crossing")]   # that one: the median test below


@pytest.mark.parametrize(("name", "objective"), SINGLE_SEED_CASES)
def test_every_optimizer_finds_the_known_optimum_on_both_objectives(name, objective):
    r2, found, told_is_best = _search(name, objective, 0, BUDGET[name])
    assert r2 <= 0.1                                     # near the known maximum
    assert found >= 0.85
    assert told_is_best


def test_optuna_gp_finds_the_crossing_optimum_in_the_median():
    runs = [_search("optuna-gp", "crossing", seed, GP_CROSSING_BUDGET) for seed in GP_CROSSING_SEEDS]
    r2s, found, told = zip(*runs)
    assert np.median(r2s) <= GP_CROSSING_MEDIAN_R2, r2s
    assert np.median(found) >= 0.85, found
    assert all(told)


def test_scored_tells_the_clearance_and_keeps_the_crossing():
    function = Terraced.in_space(default_space())
    point = function.maximum
    crossing, = function([point])
    clearance, = Scored(function, "clearance")([point])
    assert clearance.height_m == crossing.height_m                # the crossing stays the record's height
    assert clearance.score == pytest.approx(function.peak_m)      # the continuous clearance is told
    assert crossing.score == crossing.height_m


def test_auto_picks_its_components_deterministically_from_the_seed():
    assert auto_plan(3, 8) == auto_plan(3, 8)
    assert auto_plan(3, 8) != auto_plan(4, 8)
    assert auto_plan(3, 8).global_seed != auto_plan(4, 8).global_seed
    bowl = Bowl.in_space(default_space())

    def asks(seed):
        optimizer = AutoOptimizer(default_space(), seed=seed, stop_rules=StopRules(generations=4))
        return [p for p, _ in _loop(optimizer, bowl)], optimizer.plan

    (a, plan_a), (b, plan_b), (c, _) = asks(5), asks(5), asks(6)
    assert a == b and plan_a == plan_b
    assert a != c
    config = OptimizerSettings(optimizer="auto", seed=5).resume_config(default_space())
    assert config["auto_plan"] == auto_plan(5, 8).as_dict()   # stored with the study
    with pytest.raises(OptimizeError, match="seed: must be a non-negative integer"):
        auto_plan(-1, 8)


def test_auto_switches_from_its_global_phase_to_cmaes_from_the_best_point():
    bowl = Bowl.in_space(default_space())
    optimizer = AutoOptimizer(default_space(), seed=0, stop_rules=StopRules(generations=3))
    first = optimizer.ask()
    assert len(first) == optimizer.plan.global_batch and optimizer.phase == "global"
    optimizer.tell(first, [r.score for r in bowl(first)])
    second = optimizer.ask()
    optimizer.tell(second, [r.score for r in bowl(second)])
    assert optimizer.phase == "local"
    local = optimizer.ask()
    assert len(local) == optimizer.plan.local_population


def test_active_bounds_reports_values_within_one_percent_of_the_range():
    bounds = {"a": (0.0, 10.0), "b": (0.0, 10.0), "c": (-5.0, 5.0), "d": (0.0, 1.0)}
    params = {"a": 0.05, "b": 9.95, "c": 0.0, "d": 1.2}
    assert active_bounds(params, bounds) == {"a": "lower", "b": "upper", "d": "upper"}
    assert active_bounds({"a": 0.2}, bounds) == {}
    assert active_bounds(None, bounds) == {}


def test_an_optimum_outside_the_box_shows_its_bounds_active(tmp_path):
    space = default_space()
    inside = Bowl.in_space(space, position=0.5, width=2.0)
    centre = {**dict(inside.centre), "t_w": 0.80}             # t_w's maximum beyond its 0.73 s upper bound
    bowl = Bowl(tuple(centre.items()), inside.width)
    settings = OptimizerSettings(optimizer="cmaes", population=10, seed=0, stop_rules=StopRules(generations=30))
    url = f"sqlite:///{tmp_path / 's.db'}"
    result = run_study(RunPlan(settings, space, bowl, url, "outside"), InlineEvaluator(bowl), resume=False)
    assert active_bounds(result.best_params, space.bounds) == {"t_w": "upper"}
    wide = space.with_bounds({"t_w": (0.58, 0.95)})
    result = run_study(RunPlan(settings, wide, bowl, url, "inside"), InlineEvaluator(bowl), resume=False)
    assert active_bounds(result.best_params, wide.bounds) == {}


def test_wide_bounds_contain_table_5_4_and_give_a_reason_each():
    assert set(WIDE_BOUNDS) == {p.name for p in JUMP_PARAMETERS}
    for p in JUMP_PARAMETERS:
        low, high, reason = WIDE_BOUNDS[p.name]
        assert low <= p.lower and p.upper <= high and reason
    assert wide_bounds()["t_w"][1] > 0.73


runner = CliRunner()


def _cli(*args):
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, result.output
    return result


@pytest.mark.parametrize("objective, value_column, metric", [
    ("crossing", "jump_height_m", "jump_height_m"), ("clearance", "step_clearance_m", "step_clearance_m")])
def test_both_objective_values_stored_for_every_trial(tmp_path, objective, value_column, metric):
    url = f"sqlite:///{tmp_path / 'o.db'}"
    out = _cli("optimize", "--function", "synthetic", "--objective", objective, "--workers", "0",
               "--population", "6", "--generations", "3", "--storage", url, "--study", "s", "--json")
    summary = json.loads(out.stdout)
    assert summary["objective"] == metric and "active_bounds" in summary
    frame = store.trials_dataframe(url, "s")
    complete = frame[frame.state == "COMPLETE"]
    assert len(frame) == summary["new_evaluations"] and len(complete) > 0
    assert frame.jump_height_m.notna().all()          # failed trials too (0 m)
    assert complete.jump_height_m.notna().all() and complete.step_clearance_m.notna().all()
    assert np.allclose(complete.objective_value, complete[value_column])
    study = optuna.load_study(study_name="s", storage=url)
    assert study.metric_names == [metric]
    # the stored records replay as told: resume asks nothing new
    again = json.loads(_cli("optimize", "--function", "synthetic", "--objective", objective, "--workers", "0",
                            "--population", "6", "--generations", "3", "--storage", url, "--study", "s",
                            "--json", "--resume").stdout)
    assert again["new_evaluations"] == 0 and again["best_height_m"] == summary["best_height_m"]


def test_a_resume_with_another_objective_is_refused(tmp_path):
    url = f"sqlite:///{tmp_path / 'o.db'}"
    base = ["optimize", "--function", "synthetic", "--workers", "0", "--population", "4", "--generations", "1",
            "--storage", url, "--study", "s"]
    _cli(*base, "--objective", "clearance")
    result = runner.invoke(app, [*base, "--objective", "crossing", "--resume"])
    assert result.exit_code == 2 and "scoring" in result.stderr


def test_bad_objective_and_robust_settings_fail_in_one_line(tmp_path):
    url = f"sqlite:///{tmp_path / 'o.db'}"
    for args, message in [(["--objective", "speed"], "objective: unknown 'speed'; allowed: crossing, clearance"),
                          (["--robust", "0"], "robust: must be an integer number of conditions in [1, 1000]"),
                          (["--robust", "2", "--robust-stat", "max"], "robust-stat: unknown 'max'; allowed: mean, q10")]:
        result = runner.invoke(app, ["optimize", "--workers", "0", "--storage", url, *args])
        assert result.exit_code == 2 and message in " ".join(result.stderr.split()), result.stderr


def test_robust_statistics():
    assert statistic([1.0, 2.0, 3.0], "mean") == 2.0
    assert statistic(list(range(11)), "q10") == pytest.approx(1.0)


def test_robust_evaluates_n_conditions_per_candidate_and_stores_each(tmp_path):
    from pawjump.robot.spec import load_robot

    robot = load_robot("paw-light-drive")
    n = 3
    scoring = Scoring("clearance", robust_n=n, robust_stat="q10", robust_seed=0)
    objective = scoring.wrap(None, robot=robot)
    assert isinstance(objective, RobustObjective) and len(objective.conditions) == n
    voltages = [v for _, v in objective.conditions]
    assert all(36.5 <= v <= 38.5 for v in voltages) and len(set(voltages)) == n
    space = default_space()
    settings = OptimizerSettings(optimizer="cmaes", population=2, seed=0, stop_rules=StopRules(generations=1))
    url = f"sqlite:///{tmp_path / 'r.db'}"
    plan = RunPlan(settings, space, objective, url, "robust", scoring=scoring)
    run_study(plan, InlineEvaluator(objective), resume=False)
    frame = store.trials_dataframe(url, "robust")
    assert len(frame) == 2
    for _, row in frame.iterrows():
        conditions = row["robust_conditions"]
        assert len(conditions) == n                                   # each condition's evaluation is stored
        assert [c["battery_voltage_v"] for c in conditions] == pytest.approx(voltages)
        if row["state"] == "COMPLETE":
            assert row["objective_value"] == pytest.approx(statistic([c["step_clearance_m"] for c in conditions], "q10"))
            assert row["jump_height_m"] == pytest.approx(statistic([c["jump_height_m"] for c in conditions], "q10"))
    assert optuna.load_study(study_name="robust", storage=url).metric_names == ["q10(step_clearance_m) over 3 conditions"]
    assert store.study_config(optuna.load_study(study_name="robust", storage=url))["scoring"]["robust_n"] == n


def test_auto_defaults_to_the_clearance_and_the_ga_to_the_crossing(tmp_path):
    url = f"sqlite:///{tmp_path / 'o.db'}"
    for optimizer, metric in (("auto", "step_clearance_m"), ("ga", "jump_height_m")):
        out = _cli("optimize", "--function", "synthetic", "--optimizer", optimizer, "--workers", "0",
                   "--population", "4", "--generations", "1", "--storage", url, "--json")
        assert json.loads(out.stdout)["objective"] == metric


def test_analyze_fits_either_stored_value(tmp_path):
    """On the terraced bowl the clearance is exactly quadratic and the crossing is not: the response
    surface of ``--objective clearance`` fits it exactly, that of the (default) crossing less well."""
    space = default_space()
    function = Terraced.in_space(space, width=2.0)
    settings = OptimizerSettings(optimizer="tpe", population=20, seed=0, stop_rules=StopRules(generations=5))
    url = f"sqlite:///{tmp_path / 'a.db'}"
    objective = Scored(function, "clearance")
    run_study(RunPlan(settings, space, objective, url, "a", scoring=Scoring("clearance")),
              InlineEvaluator(objective), resume=False)
    fits = {}
    for name in ("crossing", "clearance"):
        out = _cli("analyze", "rsm", "--storage", url, "--study", "a", "--objective", name, "--json")
        fits[name] = json.loads(out.stdout)
    assert fits["clearance"]["response"] == "step_clearance_m" and fits["crossing"]["response"] == "jump_height_m"
    assert fits["clearance"]["r2"] > 0.999
    assert fits["crossing"]["r2"] < fits["clearance"]["r2"]
    bad = runner.invoke(app, ["analyze", "rsm", "--storage", url, "--study", "a", "--objective", "speed"])
    assert bad.exit_code != 0 and "objective: unknown 'speed'; allowed: crossing, clearance" in bad.output
