"""The thesis GA: elimination, truncation, breeding statistics, the <2-survivor rule, seeding, clipping."""

import numpy as np
import pytest

from pawjump.optimize import StopRules, default_space
from pawjump.optimize.ga import GAConfig, ThesisGA, breed, breed_children, select_survivors
from pawjump.optimize.space import OptimizeError
from pawjump.parameters import PRESETS


def test_zero_heights_are_eliminated():
    heights = [0.0, 0.1, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert list(select_survivors(heights, population=10)) == [1, 3]


def test_more_than_half_alive_keeps_the_best_half_best_first():
    heights = [0.01, 0.09, 0.05, 0.07, 0.02, 0.08, 0.03, 0.06, 0.04, 0.10]
    assert list(select_survivors(heights, population=10)) == [9, 1, 5, 3, 7]


def test_exactly_half_alive_all_kept_and_ties_keep_the_earlier():
    heights = [0.0, 0.05, 0.0, 0.05, 0.0, 0.02, 0.0, 0.05, 0.0, 0.01]
    assert list(select_survivors(heights, population=10)) == [1, 3, 7, 5, 9]


def test_negative_heights_are_eliminated_like_zero_ones():
    """A negative value (a failed jump scored below zero) never survives: only heights above zero do."""
    assert list(select_survivors([-0.1, 0.05, 0.0, -2.0, 0.01, 0.0], population=6)) == [1, 4]


def test_odd_population_keeps_floor_half():
    assert len(select_survivors(np.linspace(0.1, 1.0, 31), population=31)) == 15


@pytest.mark.parametrize("k, inside", [(1.0, 0.6827), (2.0, 0.9545)])
def test_breeding_normal_around_parents_mean_with_sigma_distance_over_k(k, inside):
    rng = np.random.default_rng(0)
    a, b = np.array([1.0, -2.0, 5.0]), np.array([3.0, 2.0, 5.0])
    children = np.array([breed(a, b, np.full(3, k), rng) for _ in range(20000)])
    np.testing.assert_allclose(children.mean(axis=0), [2.0, 0.0, 5.0], atol=0.03)
    np.testing.assert_allclose(children.std(axis=0), [1.0 / k, 2.0 / k, 0.0], rtol=0.03)
    between = np.mean((children[:, 0] > 1.0) & (children[:, 0] < 3.0))
    assert between == pytest.approx(inside, abs=0.01)   # P(|Z| < k)


def test_breeding_uses_two_distinct_parents():
    rng = np.random.default_rng(1)
    parents = np.array([[0.0], [10.0]])
    children = breed_children(parents, 200, np.array([1e9]), rng)  # huge k: child = mean of its parents
    np.testing.assert_allclose(children, 5.0)


def test_per_chromosome_k():
    space = default_space()
    k = GAConfig(k={"t_r2": 3.0}).k_vector(space)
    assert k[space.names.index("t_r2")] == 3.0 and k[0] == 1.0
    with pytest.raises(OptimizeError, match="k: unknown parameter 'nope'"):
        GAConfig(k={"nope": 2.0}).k_vector(space)
    with pytest.raises(OptimizeError, match="k delta_r1"):
        GAConfig(k=0.0).k_vector(space)


def test_config_is_frozen_and_names_the_first_unknown_parameter():
    """GAConfig is a frozen (hashable, immutable) value, and of several unknown k names the error names
    the first in sorted order."""
    import dataclasses

    config = GAConfig(k={"zz": 2.0, "aa": 2.0})
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.population = 3
    assert hash(GAConfig()) == hash(GAConfig())
    with pytest.raises(OptimizeError, match="k: unknown parameter 'aa'; allowed: delta_r1"):
        config.k_vector(default_space())


def test_defaults_are_the_thesis_ga_and_no_population_before_the_first_tell():
    """The thesis GA's population of 30 and k = 1; a fresh GA has no population heights yet."""
    config = GAConfig()
    assert (config.population, config.k, config.default_k, config.clip) == (30, 1.0, 1.0, False)
    ga = ThesisGA(default_space())
    assert ga.population == 30 and ga.population_heights.shape == (0,)


def _ga(**kw):
    config = GAConfig(population=kw.pop("population", 10), **{k: kw.pop(k) for k in list(kw) if k in ("clip", "reevaluate_survivors", "k")})
    return ThesisGA(default_space(), config=config, seed=kw.pop("seed", 0), start=kw.pop("start", PRESETS["manual"].as_dict()),
                    stop_rules=kw.pop("stop_rules", StopRules(generations=50)))


def test_initial_population_uniform_in_bounds_with_the_seed_first_unclipped():
    space = default_space()
    ga = _ga(population=200)
    batch = ga.ask()
    assert len(batch) == 200
    assert batch[0] == PRESETS["manual"].as_dict()        # omega2 = 88, above its 80 bound, kept as given
    rest = np.array([space.vector(p) for p in batch[1:]])
    assert np.all(rest >= space.lower) and np.all(rest <= space.upper)
    # uniform: mean at the middle of each range, std = range / sqrt(12)
    span = space.upper - space.lower
    np.testing.assert_allclose(rest.mean(axis=0), space.lower + span / 2, atol=0.06 * span.max())
    np.testing.assert_allclose(rest.std(axis=0) / span, 1 / np.sqrt(12), rtol=0.15)


def test_survivors_are_kept_and_only_children_are_asked():
    ga = _ga(population=10)
    first = ga.ask()
    heights = [0.1 * (i + 1) for i in range(10)]
    ga.tell(first, heights)
    second = ga.ask()
    assert len(second) == 5
    assert all(p not in first for p in second)
    ga.tell(second, [0.0] * 5)
    assert ga.result.best_params == first[9] and ga.result.best_height_m == pytest.approx(1.0)
    assert ga.result.evaluations == 15


def test_reevaluate_survivors_asks_the_whole_population():
    ga = _ga(population=10, reevaluate_survivors=True)
    first = ga.ask()
    ga.tell(first, [0.1 * (i + 1) for i in range(10)])
    second = ga.ask()
    assert len(second) == 10 and second[:5] == [first[i] for i in (9, 8, 7, 6, 5)]


def test_fewer_than_two_survivors_refill_uniformly():
    space = default_space()
    ga = _ga(population=10)
    first = ga.ask()
    ga.tell(first, [0.0] * 9 + [0.05])      # one survivor
    second = ga.ask()
    assert len(second) == 9
    values = np.array([space.vector(p) for p in second])
    assert np.all(values >= space.lower) and np.all(values <= space.upper)
    ga.tell(second, [0.0] * 9)              # the one survivor survives again (it is the only nonzero)
    assert len(ga.ask()) == 9


def test_exactly_two_survivors_breed():
    """Issue 24: two survivors are enough to breed (the <2 rule refills only below two). With a huge k
    every child is the mean of its two parents, so all eight children are the midpoint of the two; a
    uniform refill would put them anywhere in the bounds."""
    space = default_space()
    ga = _ga(population=10, k=1e12)
    first = ga.ask()
    ga.tell(first, [0.0, 0.05] + [0.0] * 7 + [0.02])      # exactly two non-zero heights
    second = ga.ask()
    assert len(second) == 8
    midpoint = 0.5 * (space.vector(first[1]) + space.vector(first[9]))
    np.testing.assert_allclose(np.array([space.vector(p) for p in second]), np.tile(midpoint, (8, 1)),
                               rtol=1e-9)


def test_children_not_clipped_by_default_clipped_on_request():
    space = default_space()
    outside = {"default": 0, "clip": 0}
    for mode in outside:
        ga = _ga(population=30, clip=(mode == "clip"), k=0.5, seed=3)
        for _ in range(5):
            batch = ga.ask()
            values = np.array([space.vector(p) for p in batch])
            if ga.generation > 0:
                outside[mode] += int(np.sum((values < space.lower) | (values > space.upper)))
            ga.tell(batch, list(np.random.default_rng(ga.generation).uniform(0.01, 0.2, len(batch))))
    assert outside["default"] > 0 and outside["clip"] == 0


def test_reproducible_and_seed_dependent(bowl):
    def run(seed):
        ga = _ga(population=12, seed=seed, stop_rules=StopRules(generations=6))
        asked = []
        while not ga.stop():
            batch = ga.ask()
            asked.append(batch)
            ga.tell(batch, [r.score for r in bowl(batch)])
        return asked, ga.result
    a1, r1 = run(5)
    a2, r2 = run(5)
    a3, _ = run(6)
    assert a1 == a2 and r1 == r2
    assert a1[1] != a3[1]


def test_population_below_two_rejected():
    with pytest.raises(OptimizeError, match="population: must be an integer of at least 2, got 1"):
        _ga(population=1)


def test_protocol_misuse():
    ga = _ga()
    with pytest.raises(OptimizeError, match="nothing was asked"):
        ga.tell([], [])
    batch = ga.ask()
    with pytest.raises(OptimizeError, match="not been told"):
        ga.ask()
    with pytest.raises(OptimizeError, match="expected 10 heights"):
        ga.tell(batch, [0.1])
