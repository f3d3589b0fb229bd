"""run_study: the one way to start a run builds the resume configuration (design included)."""

import pytest

from pawjump.study import store
from pawjump.optimize import OptimizerSettings, StopRules, default_space
from pawjump.optimize.evaluators import InlineEvaluator
from pawjump.optimize.objectives import TipBackPenalty
from pawjump.optimize.plan import RunPlan, plan_design, run_study
from pawjump.optimize.synthetic import Bowl
from pawjump.robot.spec import default_robot


def _settings(**kw):
    return OptimizerSettings(optimizer="cmaes", population=4, seed=1, stop_rules=StopRules(generations=2), **kw)


def test_a_resume_replays_what_the_first_run_stored(storage_url, space, bowl):
    plan = RunPlan(_settings(), space, bowl, storage_url, "plain")
    first = run_study(plan, InlineEvaluator(bowl), resume=False)
    again = run_study(plan, InlineEvaluator(bowl), resume=True)
    assert first.evaluations == again.evaluations == 8 and first.new_evaluations == 8
    assert again.new_evaluations == 0 and again.best_height_m == first.best_height_m
    with pytest.raises(store.StoreError, match="already exists"):
        run_study(plan, InlineEvaluator(bowl), resume=False)


def test_the_design_is_part_of_what_a_resume_must_match(storage_url):
    def design_plan(penalty):
        design = plan_design(default_space(), robot=default_robot(), design_names=("d",), overrides={},
                             penalty=penalty)
        objective = Bowl.in_space(design.space)
        settings = _settings(start_overrides=design.start_overrides)
        return RunPlan(settings, design.space, objective, storage_url, "design", design=design), objective

    plan, objective = design_plan(TipBackPenalty(0.0))
    assert plan.resume_config()["design"]["tipback_penalty"] == 0.0
    run_study(plan, InlineEvaluator(objective), resume=False)
    other, objective = design_plan(None)
    with pytest.raises(store.StoreError, match="started with design="):
        run_study(other, InlineEvaluator(objective), resume=True)
