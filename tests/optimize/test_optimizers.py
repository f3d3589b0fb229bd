"""One test set over every optimizer (GA, CMA-ES, TPE, GP) on a synthetic objective with a known maximum."""

import numpy as np
import pytest

from pawjump.optimize import OPTIMIZER_NAMES, OptimizerSettings, StopRules, default_space, make_optimizer
from pawjump.optimize.space import OptimizeError

# per optimizer: (population, generations) giving it a fair small budget on the 8-D bowl. optuna-gp fits a
# GP per asked point (~1 s each on this machine), so it gets the smallest budget that still reaches the
# 90 % mark (6 x 6; 6 x 4 reaches 0.167 of 0.2 m), and the property tests below run it for 2 generations.
BUDGET = {"ga": (20, 25), "cmaes": (12, 25), "tpe": (10, 20), "gp": (10, 12), "optuna-gp": (6, 6),
          "cmaes-ipop": (12, 25), "auto": (16, 25),   # auto: its own batch sizes (16 in the global phase)
          "lq-cmaes": (10, 15)}
# lq-CMA-ES asks one evaluation at a time; its stop rules count ``population`` evaluations a generation
ONE_AT_A_TIME = ("lq-cmaes",)


def _batches(name, generations):
    """The batches (asks) an optimizer of BUDGET makes in ``generations`` generations of its settings."""
    return generations * BUDGET[name][0] if name in ONE_AT_A_TIME else generations


def _loop(optimizer, objective):
    asked = []
    while not optimizer.stop():
        batch = optimizer.ask()
        asked.append(batch)
        optimizer.tell(batch, [r.score for r in objective(batch)])
    return asked


def _make(name, seed=0, **rules):
    population, generations = BUDGET[name]
    rules.setdefault("generations", generations)
    return make_optimizer(OptimizerSettings(optimizer=name, population=population, seed=seed,
                                            stop_rules=StopRules(**rules)), default_space())


@pytest.mark.parametrize("name", OPTIMIZER_NAMES)
def test_reaches_the_known_maximum(name, bowl):
    optimizer = _make(name)
    _loop(optimizer, bowl)
    result = optimizer.result
    height, r2 = bowl.height(result.best_params)
    assert result.best_height_m == pytest.approx(height)
    assert result.best_height_m >= 0.9 * bowl.peak_m, result
    assert r2 <= 0.1
    batches = _batches(name, BUDGET[name][1])
    assert result.generations == batches and result.stop == {"generations": batches}


@pytest.mark.parametrize("name", OPTIMIZER_NAMES)
def test_same_seed_same_run(name, bowl):
    runs = [_loop(_make(name, seed=s, generations=2), bowl) for s in (7, 7, 8)]   # gen 2 is model-driven
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


@pytest.mark.parametrize("name", [n for n in OPTIMIZER_NAMES if n != "ga"])
def test_box_optimizers_stay_in_bounds(name, bowl, space):
    for batch in _loop(_make(name, generations=2), bowl):
        values = np.array([space.vector(p) for p in batch])
        assert np.all(values >= space.lower) and np.all(values <= space.upper)


@pytest.mark.parametrize("name", OPTIMIZER_NAMES)
def test_goal_height_and_patience_stop(name, bowl):
    goal = _make(name, generations=50, goal_height_m=0.05)
    _loop(goal, bowl)
    assert "goal_height_m" in goal.stop() and goal.result.best_height_m >= 0.05
    flat = _make(name, generations=50, patience=2)
    _loop(flat, lambda batch: [type(r)(0.1, False) for r in bowl(batch)])  # nothing ever improves
    assert flat.stop().get("patience") == _batches(name, 2) and flat.generation == _batches(name, 2) + 1


@pytest.mark.parametrize("name", OPTIMIZER_NAMES)
def test_ask_tell_protocol(name):
    optimizer = _make(name)
    with pytest.raises(OptimizeError, match="nothing was asked"):
        optimizer.tell([], [])
    batch = optimizer.ask()
    assert len(batch) == (1 if name in ONE_AT_A_TIME else BUDGET[name][0]) and set(batch[0]) == set(default_space().names)
    with pytest.raises(OptimizeError, match="not been told"):
        optimizer.ask()
    with pytest.raises(OptimizeError, match="heights"):
        optimizer.tell(batch, [0.1] * (len(batch) + 1))
    optimizer.tell(batch, [float("nan")] * len(batch))   # non-finite heights count as 0
    assert optimizer.generation == 1


@pytest.mark.parametrize("name", ["cmaes", "lq-cmaes"])
def test_pycma_optimizers_leave_numpy_global_random_state_alone(name, bowl):
    np.random.seed(123)
    expected = np.random.rand()
    np.random.seed(123)
    optimizer = _make(name)
    for _ in range(3):
        batch = optimizer.ask()
        optimizer.tell(batch, [r.score for r in bowl(batch)])
    assert np.random.rand() == expected


@pytest.mark.parametrize("bad, message", [
    (dict(optimizer="sgd"), "optimizer: unknown 'sgd'; allowed: ga, cmaes, tpe, gp"),
    (dict(population=1), "population: must be an integer of at least 2"),
    (dict(seed=-1), "seed: must be a non-negative integer"),
])
def test_bad_settings(bad, message):
    with pytest.raises(OptimizeError, match=message):
        OptimizerSettings(**bad)


def test_space_errors(space):
    with pytest.raises(OptimizeError, match="bound omega1: lower bound 70 must be below the upper bound 30"):
        space.with_bounds({"omega1": (70.0, 30.0)})
    with pytest.raises(OptimizeError, match="bound: unknown parameter 'omega9'; allowed: delta_r1"):
        space.with_bounds({"omega9": (0.0, 1.0)})
    extended = space.extended([("d", 0.1, 0.2), ("k", 1000.0, 4000.0)])
    assert extended.names[-2:] == ("d", "k") and len(extended) == 10


def test_optimizers_accept_extra_design_variables(bowl):
    space = default_space().extended([("d", 0.1, 0.2), ("m", 15.0, 25.0)])
    from pawjump.optimize.synthetic import Bowl
    objective = Bowl.in_space(space)
    for name in OPTIMIZER_NAMES:
        optimizer = make_optimizer(OptimizerSettings(optimizer=name, population=6, stop_rules=StopRules(generations=2)), space)
        batch = _loop(optimizer, objective)[-1]
        assert set(batch[0]) == set(space.names)
        assert optimizer.result.best_params["d"] > 0


def test_lq_cmaes_ends_pycmas_thread_when_dropped(bowl):
    import gc
    import threading

    before = set(threading.enumerate())
    optimizer = _make("lq-cmaes")
    batch = optimizer.ask()
    optimizer.tell(batch, [r.score for r in bowl(batch)])
    started = [t for t in set(threading.enumerate()) - before if t.name == "lq-cmaes"]
    assert len(started) == 1 and started[0].is_alive()   # pycma's loop waits on its thread for the next value
    del optimizer
    gc.collect()
    started[0].join(timeout=5)
    assert not started[0].is_alive()
