"""Issue 20 item 1: both height conventions, named (tyre: the wheels' lowest points, hub: the wheel centres).

Constructed traces as in tests/metrics/test_metric_rules.py (a known crossing of parabolic wheel arcs), one
real jump of paw-light-drive (the robot that takes off), and the optimizer objective under each reference.
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import optuna
import pytest
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.metrics.conventions import HEIGHT_KEYS, HeightReferenceError, check_height_reference
from pawjump.metrics.jump import (obstacle_height_hub_m, obstacle_height_m, path_crossing, step_clearance_hub_m,
                                  step_clearance_m)
from pawjump.optimize.evaluators import InlineEvaluator
from pawjump.optimize import OptimizerSettings, StopRules, default_space
from pawjump.optimize.plan import RunPlan, Scoring, run_study
from pawjump.optimize.scoring import Scored, metric_name, record_value, robust_record
from pawjump.optimize.space import OptimizeError
from pawjump.study import store
from pawjump.study.record import Evaluation

def _sibling(name: str):
    """The trace builders of a sibling test module (--import-mode=importlib: tests is no package)."""
    spec = importlib.util.spec_from_file_location(f"_height_conventions_{name}", Path(__file__).with_name(f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_rules = _sibling("test_metric_rules")
FRONT_ARC, N, ROBOT, SHIFT, WIDTH = _rules.FRONT_ARC, _rules.N, _rules.ROBOT, _rules.SHIFT, _rules.WIDTH
arc, crossing_height, make_trace = _rules.arc, _rules.crossing_height, _rules.make_trace
metrics_of, reference_arcs = _rules.metrics_of, _rules.reference_arcs

R = ROBOT.wheel_radius_m
ROUNDING_M = 1e-9      # hub - tyre - r: the same crossing read on paths r higher
DISCRETE_M = 2e-4      # a sampled parabola's crossing against the analytic one (test_metric_rules.py)


def test_a_crossing_on_flat_ground_is_the_tyre_height_plus_the_wheel_radius():
    height, reason, m = metrics_of(make_trace(reference_arcs()))
    assert reason is None and height > 0.1
    assert m["jump_height_hub_m"] - m["jump_height_m"] == pytest.approx(R, abs=ROUNDING_M)
    assert m["jump_height_hub_m"] == pytest.approx(crossing_height(0.2, WIDTH, SHIFT) + R, abs=DISCRETE_M)
    assert m["step_clearance_hub_m"] - m["step_clearance_m"] == pytest.approx(R, abs=ROUNDING_M)


def test_the_hub_crossing_is_the_crossing_of_the_hub_paths_themselves():
    """Independently of the metric: intersect the hub (wheel-centre) polylines where both are in the air."""
    x = np.linspace(0.0, 1.0, 2001)
    front, rear = 0.01 + 0.2 * x, np.interp(x, [0, 0.25, 0.5, 0.75, 1.0], [0.005, 0.3, 0.005, 0.3, 0.005])
    _, tyre = path_crossing(x, front, x, rear)
    d = (front + R) - (rear + R)                     # hub paths: the tyre paths raised by r
    k = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))
    hub_crossings = (front[k] + R) + d[k] / (d[k] - d[k + 1]) * ((front[k + 1] + R) - (front[k] + R))
    assert obstacle_height_hub_m(x, front, x, rear, R) == pytest.approx(hub_crossings.max(), abs=1e-12)
    assert obstacle_height_hub_m(x, front, x, rear, R) - tyre == pytest.approx(R, abs=ROUNDING_M)
    assert obstacle_height_m(x, front, x, rear) == tyre


def test_each_side_is_its_own_lower_side_in_both_conventions():
    for left, right in ((0.15, 0.2), (0.2, 0.15)):
        _, _, m = metrics_of(make_trace(reference_arcs(left, right)))
        assert m["jump_height_hub_m"] == pytest.approx(crossing_height(min(left, right), WIDTH, SHIFT) + R,
                                                       abs=DISCRETE_M)
        assert m["jump_height_hub_m"] - m["jump_height_m"] == pytest.approx(R, abs=ROUNDING_M)


def test_rolling_without_flight_is_zero_in_both():
    height, reason, m = metrics_of(make_trace([np.zeros(N)] * 4))
    assert height == 0.0 and reason is None
    assert m["jump_height_m"] == m["jump_height_hub_m"] == 0.0
    assert m["step_clearance_m"] == m["step_clearance_hub_m"] == 0.0


def test_a_failed_jump_is_zero_in_both():
    pitch = np.zeros(N)
    pitch[1300:] = 1.7                                # flips after landing
    height, reason, m = metrics_of(make_trace(reference_arcs(), pitch=pitch))
    assert height == 0.0 and reason.startswith("flipped")
    assert m["jump_height_hub_m"] == 0.0 and m["step_clearance_hub_m"] == 0.0


def test_no_crossing_is_zero_in_both_while_both_clearances_see_the_rear_apex():
    arcs = reference_arcs()
    arcs[2] = arcs[3] = arc(FRONT_ARC[0] + 0.32, FRONT_ARC[1] + 0.32, 0.05)   # the rear path stays below
    height, reason, m = metrics_of(make_trace(arcs))
    assert reason is None and height == 0.0 and m["jump_height_hub_m"] == 0.0
    assert m["step_clearance_hub_m"] - m["step_clearance_m"] == pytest.approx(R, abs=ROUNDING_M)


def test_the_ground_rule_is_the_tyres_in_both_conventions():
    """A crossing 1.5 mm above the ground (contact penetration, not a jump) is 0 in both, although the hubs
    are r above it; a hub path never counts as airborne where its tyre is on the ground."""
    apex, width = 0.02, 0.4
    shift = width * np.sqrt(1 - 0.0015 / apex)
    rear = (FRONT_ARC[0] + 0.32 - shift, FRONT_ARC[1] + 0.32 - shift)
    _, _, m = metrics_of(make_trace([arc(*FRONT_ARC, apex)] * 2 + [arc(*rear, apex)] * 2))
    assert m["jump_height_m"] == m["jump_height_hub_m"] == 0.0
    assert m["step_clearance_m"] == m["step_clearance_hub_m"] == 0.0
    x = np.linspace(0.0, 1.0, 11)
    assert step_clearance_hub_m(x, np.zeros(11), x, np.zeros(11), R) == 0.0 == step_clearance_m(x, np.zeros(11), x, np.zeros(11))


def test_the_conventions_are_named_and_checked():
    assert HEIGHT_KEYS == {"tyre": ("jump_height_m", "step_clearance_m"),
                           "hub": ("jump_height_hub_m", "step_clearance_hub_m")}
    assert check_height_reference("hub") == "hub"
    with pytest.raises(HeightReferenceError, match="height-reference: unknown 'axle'; allowed: tyre, hub"):
        check_height_reference("axle")
    with pytest.raises(OptimizeError, match="allowed: tyre, hub"):
        Scoring(height_reference="axle")


# --------------------------------------------------------------------------------------- a real jump

@pytest.fixture(scope="module")
def light_drive_manual():
    from pawjump.parameters import PRESETS
    from pawjump.robot.spec import load_robot
    from pawjump.runs.jump import simulate

    robot = load_robot("paw-light-drive")
    return robot, simulate(PRESETS["manual"], robot=robot, keep_trace=False)


def test_a_simulated_jump_of_paw_light_drive_is_r_higher_at_the_hubs(light_drive_manual):
    robot, result = light_drive_manual
    m = result.metrics
    assert not result.failed and result.jump_height_m > 0.01      # it takes off and the paths cross
    assert m["jump_height_m"] == result.jump_height_m
    assert abs(m["jump_height_hub_m"] - m["jump_height_m"] - robot.wheel_radius_m) <= 1e-3
    assert abs(m["step_clearance_hub_m"] - m["step_clearance_m"] - robot.wheel_radius_m) <= 1e-3


# --------------------------------------------------------------------------------------- the optimizers

class FakeJumps:
    """Records with a known tyre height (the first parameter) and hub height (tyre + 0.05 m)."""

    def check_names(self, names):
        pass

    def __call__(self, param_sets):
        out = []
        for p in param_sets:
            tyre = float(next(iter(p.values())))
            out.append(Evaluation(tyre, False, None, {"jump_height_hub_m": tyre + 0.05, "step_clearance_m": tyre,
                                                      "step_clearance_hub_m": tyre + 0.05}))
        return out


def test_the_hub_reference_scores_hub_heights_and_keeps_the_tyre_height():
    sets = [{"a": 0.1}, {"a": 0.2}]
    tyre = Scored(FakeJumps(), "crossing")(sets)
    hub = Scored(FakeJumps(), "crossing", "hub")(sets)
    assert [r.score for r in tyre] == [0.1, 0.2] and "height_reference" not in tyre[0].metrics
    assert [r.score for r in hub] == pytest.approx([0.15, 0.25])
    assert [r.height_m for r in hub] == [0.1, 0.2]                # the record's height stays the tyre's
    assert all(r.metrics["height_reference"] == "hub" for r in hub)
    clearance = Scored(FakeJumps(), "clearance", "hub")(sets)
    assert [r.score for r in clearance] == pytest.approx([0.15, 0.25])
    assert record_value(hub[0], "crossing", "hub") == pytest.approx(0.15)
    assert record_value(Evaluation.failure("x"), "crossing", "hub") == 0.0
    assert metric_name("crossing", reference="hub") == "jump_height_hub_m"
    assert metric_name("clearance", 8, "q10", "hub") == "q10(step_clearance_hub_m) over 8 conditions"


def test_the_hub_reference_scores_hub_heights_under_robust_conditions():
    records = FakeJumps()([{"a": 0.1}, {"a": 0.3}])
    tyre = robust_record(records, [37.0, 38.0], "crossing", "mean")
    hub = robust_record(records, [37.0, 38.0], "crossing", "mean", "hub")
    assert tyre.objective_value == pytest.approx(0.2) and "jump_height_hub_m" not in tyre.metrics["robust_conditions"][0]
    assert hub.objective_value == pytest.approx(0.25) and hub.height_m == pytest.approx(0.2)
    assert hub.metrics["jump_height_hub_m"] == pytest.approx(0.25) and hub.metrics["height_reference"] == "hub"


def test_scoring_wraps_and_names_the_hub_reference():
    inner = FakeJumps()
    assert Scoring().wrap(inner) is inner and Scoring().is_default
    hub = Scoring(height_reference="hub")
    assert not hub.is_default and hub.metric_name == "jump_height_hub_m"
    assert hub.config() == {"objective": "crossing", "height_reference": "hub"}
    assert Scoring().config() == {"objective": "crossing"}                       # tyre studies as before
    wrapped = hub.wrap(inner)
    assert isinstance(wrapped, Scored) and wrapped.height_reference == "hub"


def test_a_hub_study_records_its_reference_with_the_study_and_each_trial(tmp_path):
    space = default_space()
    first = space.names[0]
    objective = Scoring(height_reference="hub").wrap(FakeJumps())
    settings = OptimizerSettings(optimizer="cmaes", population=4, seed=0, stop_rules=StopRules(generations=2))
    url = f"sqlite:///{tmp_path / 's.db'}"
    plan = RunPlan(settings, space, objective, url, "hub", scoring=Scoring(height_reference="hub"))
    run_study(plan, InlineEvaluator(objective), resume=False)
    study = optuna.load_study(study_name="hub", storage=url)
    assert store.study_config(study)["scoring"] == {"objective": "crossing", "height_reference": "hub"}
    assert study.metric_names == ["jump_height_hub_m"]
    for trial in study.trials:
        assert trial.user_attrs["height_reference"] == "hub"
        assert trial.value == pytest.approx(trial.params[first] + 0.05)          # the hub height is told
        assert trial.user_attrs["jump_height_m"] == pytest.approx(trial.params[first])


# --------------------------------------------------------------------------------------- the command line

runner = CliRunner()


def test_simulate_refuses_an_unknown_height_reference_before_any_work():
    result = runner.invoke(app, ["simulate", "--preset", "manual", "--height-reference", "axle"])
    assert result.exit_code == 2
    assert "height-reference: unknown 'axle'; allowed: tyre, hub" in result.output


def test_optimize_refuses_an_unknown_height_reference_and_hub_without_wheel_paths(tmp_path):
    args = ["optimize", "--objective", "synthetic", "--storage", f"sqlite:///{tmp_path / 's.db'}", "--generations", "1"]
    result = runner.invoke(app, [*args, "--height-reference", "axle"])
    assert result.exit_code == 2 and "allowed: tyre, hub" in result.output
    result = runner.invoke(app, [*args, "--height-reference", "hub"])
    assert result.exit_code == 2 and "hub needs the simulation" in result.output


def test_simulate_prints_both_conventions_and_headlines_the_chosen_one():
    result = runner.invoke(app, ["simulate", "--preset", "manual", "--robot", "paw-light-drive", "--json",
                                 "--height-reference", "hub"])
    assert result.exit_code == 0, result.output
    payload = json.loads(result.output.splitlines()[0])
    assert payload["height_reference"] == "hub"
    for key in ("jump_height_m", "jump_height_hub_m", "step_clearance_m", "step_clearance_hub_m"):
        assert isinstance(payload[key], float), key
    table = runner.invoke(app, ["simulate", "--preset", "manual", "--robot", "paw-light-drive",
                                "--height-reference", "hub"])
    assert table.exit_code == 0, table.output
    rows = [line for line in table.output.splitlines() if "_m " in line or "_m│" in line]
    assert "jump_height_hub_m" in rows[0] and "step_clearance_hub_m" in rows[1]
    assert "hub convention" in table.output


def test_the_jump_metrics_four_heights_are_the_four_functions_on_each_side():
    """`side_heights_m` (what `jump_metrics` reads, each search done once per side) gives exactly the lower
    side's `obstacle_height_m`, `obstacle_height_hub_m`, `step_clearance_m` and `step_clearance_hub_m`:
    300 random jumps of four wheels (arcs of random apex, width and delay, sometimes never leaving the
    ground), bit for bit."""
    from pawjump.metrics.jump import SIDES, side_heights_m

    rng = np.random.default_rng(7)
    radius = 0.0762
    for _ in range(300):
        n = int(rng.integers(50, 400))
        x = np.sort(rng.uniform(0.0, 1.0, (n, 4)), axis=0) + rng.uniform(-0.3, 0.0, 4)
        s = np.linspace(0.0, 1.0, n)[:, None]
        delay, width, apex = rng.uniform(0, 0.5, 4), rng.uniform(0.1, 0.6, 4), rng.uniform(-0.02, 0.25, 4)
        low = np.clip(apex * (1 - ((s - delay - width / 2) / (width / 2)) ** 2), 0.0, None)
        expected = [min(f(x[:, a], low[:, a], x[:, b], low[:, b], *extra) for a, b in SIDES)
                    for f, extra in ((obstacle_height_m, ()), (obstacle_height_hub_m, (radius,)),
                                     (step_clearance_m, ()), (step_clearance_hub_m, (radius,)))]
        assert side_heights_m(x, low, radius) == tuple(float(v) for v in expected)
