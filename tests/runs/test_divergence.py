"""Divergence is detected on every MuJoCo warning, and no NaN reaches a result, the JSON or the store
(issue 14, item 8)."""

import json
import math
import subprocess
import sys

import mujoco
import pytest

from pawjump.runs import jump as S
from pawjump.study import store
from pawjump.study.record import Evaluation
from pawjump.metrics.jump import finite_metrics, jump_metrics
from pawjump.plant.kernel import run_profile
from pawjump.plant.model import MUJOCO_WARNINGS, mujoco_warning
from pawjump.parameters import PRESETS, JumpParams, ParameterError
from pawjump.robot.spec import default_robot
from pawjump.plant.trace import Trace


def _no_nan(text):
    def refuse(name):
        raise AssertionError(f"{name} in the JSON output")
    return json.loads(text, parse_constant=refuse)


def test_a_bad_position_reset_is_a_divergence_not_a_jump():
    """The reproduction: MuJoCo resets a bad qpos to the default pose and steps on; the run was then
    measured as if nothing happened (a flip, a jump or nothing at all)."""
    scenario = S.Scenario()
    plant, profile, qpos0 = S.jump_setup(PRESETS["optimized"], default_robot(), scenario)
    bad = qpos0.copy()
    bad[plant.index.wheel_qpos[0]] = 1e11   # above mjMAXVAL: mjWARN_BADQPOS at the first step
    outcome = run_profile(plant, profile, bad, stop=S.jump_stop_rule(PRESETS["optimized"], scenario))
    assert outcome.diverged is not None and "bad position" in outcome.diverged and "mjWARN_BADQPOS" in outcome.diverged
    _, reason, metrics = jump_metrics(Trace(outcome.log), plant.robot, outcome.energy_j, outcome.diverged)
    assert reason == outcome.diverged and metrics["failed"]


def test_every_mujoco_warning_counts_as_divergence():
    names = {n for n in dir(mujoco.mjtWarning) if n.startswith("mjWARN_")}
    assert names <= set(MUJOCO_WARNINGS), f"MuJoCo warnings without a divergence phrase: {names - set(MUJOCO_WARNINGS)}"
    model = S.plant_for(default_robot(), 0.0005).model
    for name in sorted(names):
        data = mujoco.MjData(model)
        assert mujoco_warning(data) is None
        data.warning[getattr(mujoco.mjtWarning, name)].number = 1
        assert mujoco_warning(data).endswith(name)


def test_a_diverging_robot_gives_a_failed_result_without_nan():
    robot = default_robot().replace(leg_stiffness_n_m=1e7)   # inside the range; explodes at 0.5 ms
    result = S.simulate(PRESETS["optimized"], robot=robot, scenario=S.Scenario(duration_s=0.6), keep_trace=False)
    assert result.failed and "diverged" in result.failure_reason and result.jump_height_m == 0.0
    assert not [k for k, v in result.metrics.items() if isinstance(v, float) and not math.isfinite(v)]


def test_finite_metrics_replaces_and_names():
    clean, bad = finite_metrics({"a": 1.0, "b": math.nan, "c": -math.inf, "d": None, "e": "x"})
    assert clean == {"a": 1.0, "b": None, "c": None, "d": None, "e": "x"} and bad == ["b", "c"]


def test_huge_wheel_speed_is_refused_by_the_registry():
    """The reproduction: ``--set omega1=1e308`` overflowed the profile and put NaN in two metrics."""
    with pytest.raises(ParameterError, match=r"^omega1: 1e\+308 rad/s is outside the allowed range \[-1000, 1000\] rad/s$"):
        PRESETS["optimized"].replace(omega1=1e308)
    with pytest.raises(ParameterError, match="delta_r1: .* outside the allowed range"):
        JumpParams.from_mapping({"delta_r1": 7.0}, base=PRESETS["manual"])
    cli = subprocess.run([sys.executable, "-m", "pawjump.cli", "simulate", "--set", "omega1=1e308", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 2 and "Traceback" not in cli.stderr + cli.stdout
    assert "omega1: 1e+308 rad/s is outside the allowed range" in cli.stdout + cli.stderr


def test_the_fastest_allowed_wheel_speed_gives_json_without_nan():
    cli = subprocess.run([sys.executable, "-m", "pawjump.cli", "simulate", "--set", "omega1=1000", "--set", "omega2=-1000",
                          "--json"], capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0, cli.stderr
    _no_nan(cli.stdout)


def test_no_nan_is_written_to_the_store(tmp_path):
    study = store.open_study(f"sqlite:///{tmp_path / 's.db'}", "s", config={}, resume=False)
    record = Evaluation(0.1, False, None, metrics={"energy_drawn_j": math.nan, "peak": math.inf, "ok": 1.0},
                        params={"x": 0.5}, generation=0, individual=0, optimizer="ga")
    store.add_trials(study, [record], {"x": (0.0, 1.0)})
    attrs = store.load_evaluations(study)[0].metrics
    assert attrs["energy_drawn_j"] is None and attrs["peak"] is None and attrs["ok"] == 1.0
