"""Twelve-variable individuals: held variables, unbuildable designs stored as failed individuals."""

import pytest

from pawjump.study import store
from pawjump.robot.design import DESIGN_NAMES, DesignError, design_of
from pawjump.optimize import OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize import driver
from pawjump.optimize.evaluators import InlineEvaluator
from pawjump.optimize.objectives import DesignObjective, SimulationObjective, TipBackPenalty
from pawjump.optimize.plan import plan_design
from pawjump.optimize.space import OptimizeError
from pawjump.parameters import PARAMETER_NAMES, PRESETS
from pawjump.robot.spec import default_robot, load_robot

PAW = default_robot()
MANUAL = PRESETS["manual"].as_dict()


def test_paw_design_individual_scores_as_the_plain_simulation():
    # on PAW-light-drive, a robot whose manual preset jumps (the physical PAW's clears 0 mm, docs/calibration.md)
    light = load_robot("paw-light-drive")
    individual = {**MANUAL, **design_of(light)}
    designed = DesignObjective(light, DESIGN_NAMES)([individual])[0]
    plain = SimulationObjective(robot=light)([MANUAL])[0]
    assert designed == plain and designed.height_m > 0.05


def test_unbuildable_individuals_are_failed_records_not_crashes():
    objective = DesignObjective(PAW, DESIGN_NAMES)
    records = objective([{**MANUAL, "d": 0.05}, {**MANUAL, "m": -1.0}, {**MANUAL, "k": 300.0},
                         {**MANUAL, "t_r2": 0.5}])
    assert all(r.failed and r.height_m == 0.0 and r.score == 0.0 for r in records)
    assert records[0].failure_reason.startswith("unbuildable design: d: leg length 0.05 m must exceed")
    assert records[1].failure_reason.startswith("unbuildable design: m: body mass must be positive")
    assert records[2].failure_reason.startswith("unbuildable design: k: 300 N/m lets the springs bottom out")
    assert records[3].failure_reason.startswith("invalid parameters: t_r2")


def test_unbuildable_proposals_are_stored_as_fail_trials(tmp_path):
    """Every leg the optimizer may propose is too short: the run finishes, every trial FAIL with its reason."""
    plan = plan_design(default_space(), robot=PAW, design_names=("d",), overrides={"d": (0.05, 0.115)}, penalty=None)
    settings = OptimizerSettings(optimizer="cmaes", population=4, seed=3, stop_rules=StopRules(generations=2),
                                 start_overrides=plan.start_overrides)
    study = store.open_study(f"sqlite:///{tmp_path / 's.db'}", "bad-legs", config={"x": 1}, resume=False)
    result = driver.run(make_optimizer(settings, plan.space), InlineEvaluator(plan.objective), study)
    assert result.evaluations == 8 and result.best_height_m == 0.0
    frame = store.trials_dataframe(f"sqlite:///{tmp_path / 's.db'}", "bad-legs")
    assert (frame["state"] == "FAIL").all() and len(frame) == 8
    assert frame["failure_reason"].str.startswith("unbuildable design: d: leg length").all()
    assert frame["d"].between(0.05, 0.115).all()


def test_held_variables_leave_the_space_and_fill_every_individual():
    plan = plan_design(default_space(), robot=PAW, design_names=DESIGN_NAMES,
                       overrides={"m": (12.0, 12.0), "omega1": (41.0, 41.0), "d": (0.18, 0.30)},
                       penalty=TipBackPenalty())
    assert "m" not in plan.space.names and "omega1" not in plan.space.names and len(plan.space) == 10
    assert plan.space.bounds["d"] == (0.18, 0.30)
    assert plan.objective.design_names == ("d", "l", "k") and plan.objective.fixed == {"m": 12.0, "omega1": 41.0}
    assert plan.start_overrides == {"d": 0.212, "l": 0.322, "k": 4200.0}   # PAW, inside the bounds
    full = plan.objective.individual({n: 0.0 for n in plan.space.names})
    assert list(full) == [*PARAMETER_NAMES, *DESIGN_NAMES] and full["m"] == 12.0 and full["omega1"] == 41.0
    assert plan.objective.robot({**MANUAL, "d": 0.25, "l": 0.3, "k": 5000.0}).body_mass_kg == 12.0
    assert plan.config() == {"base_robot": "PAW", "design_names": ["d", "l", "k"], "fixed": {"m": 12.0, "omega1": 41.0},
                             "tipback_penalty": 0.0}


def test_held_components_without_design_search():
    """A given robot (motor, gearbox, battery) with only the jump searched and the mass held."""
    plan = plan_design(default_space(), robot=PAW, design_names=(), overrides={"m": (10.0, 10.0)}, penalty=None)
    assert plan.space.names == PARAMETER_NAMES and plan.objective.fixed == {"m": 10.0}
    assert plan.objective.robot(MANUAL).body_mass_kg == 10.0 and plan.bounds == {}


@pytest.mark.parametrize("names, overrides, error, message", [
    ((), {"d": (0.2, 0.3)}, OptimizeError, "bound d: d is not searched; add it to --design"),
    (("d",), {"x": (1.0, 1.0)}, OptimizeError, "bound: unknown parameter 'x'"),
    (("d",), {"m": (-1.0, -1.0)}, DesignError, "m: body mass must be positive"),
    (("d",), {n: (1.0, 1.0) for n in [*PARAMETER_NAMES, "d"]}, OptimizeError, "every variable is held fixed"),
])
def test_bad_plans_are_refused(names, overrides, error, message):
    with pytest.raises(error, match=message):
        plan_design(default_space(), robot=PAW, design_names=names, overrides=overrides, penalty=None)


def test_objective_names_are_checked():
    objective = DesignObjective(PAW, ("d",))
    with pytest.raises(OptimizeError, match="parameters: l cannot be searched here"):
        objective.check_names([*PARAMETER_NAMES, "l"])
    with pytest.raises(OptimizeError, match="parameters: omega1 neither searched nor fixed"):
        objective.check_names([n for n in PARAMETER_NAMES if n != "omega1"])
    with pytest.raises(DesignError, match="design: unknown variable 'q'"):
        DesignObjective(PAW, ("q",))
