"""The per-jump work outside the kernel (issue 10 item 2) is a faster route to the same numbers: the cached
per-plant constants stay what they are computed as and are never handed to the kernel to write, and the
fast paths (profile building and packing, metric scans) give bit-identical results to the plain numpy
they replace."""

from __future__ import annotations

import numpy as np
import pytest

from pawjump.metrics import flight as F
from pawjump.metrics import jump as M
from pawjump.plant.control import PROFILE_BLOCKS, Profile, cumulative_angle, piecewise_linear
from pawjump.plant.drivetrain import drivetrain_constants
from pawjump.plant.kernel import closed_loop, plant_addresses, plant_constants, plant_for, run_profile, _fresh_data
from pawjump.plant.legs import FRONT
from pawjump.plant.model import wheel_axle_inertia_kg_m2
from pawjump.parameters import random_params
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import Scenario, jump_setup, jump_stop_rule, simulate, simulate_many
from pawjump.plant.tyre import tyre_constants

LIGHT = load_robot("paw-light-drive")
DT = Scenario().timestep_s


def _fresh_constants(plant):
    return (drivetrain_constants(plant.robot, DT), plant_addresses(plant),
            tyre_constants(plant.robot, DT, wheel_axle_inertia_kg_m2(plant.robot)))


def test_cached_plant_constants_are_read_only_and_unchanged_by_runs():
    plant = plant_for(LIGHT, DT)
    cached = plant_constants(plant, DT)
    assert all(not a.flags.writeable for a in cached)
    with pytest.raises(ValueError):
        cached[0][0] = 1.0
    simulate_many(random_params(4, seed=3), robot=LIGHT, workers=2)
    for got, fresh in zip(plant_constants(plant, DT), _fresh_constants(plant)):
        assert np.array_equal(got, fresh)
    assert plant_constants(plant, DT) is cached


def test_closed_loop_hands_the_kernel_copies_of_the_cached_constants():
    p = random_params(1, seed=4)[0]
    plant, profile, _ = jump_setup(p, LIGHT, Scenario())
    loop = closed_loop(plant, profile, _fresh_data(plant.model))
    handed = [a for a in loop.args if isinstance(a, np.ndarray)]
    for cached in plant_constants(plant, DT):
        assert not any(np.shares_memory(cached, a) for a in handed)
        assert any(a.shape == cached.shape and np.array_equal(a, cached) and a.flags.writeable for a in handed)


def test_threads_give_the_serial_results_bit_for_bit():
    sets = random_params(6, seed=5)
    serial = [simulate(p, robot=LIGHT) for p in sets]
    threaded = simulate_many(sets, robot=LIGHT, workers=2, keep_trace=True)
    for a, b in zip(serial, threaded):
        assert np.array_equal(a.trace.data, b.trace.data)
        assert repr(a.metrics) == repr(b.metrics)


def _piecewise_linear_general(t, kt, kv):
    """control.piecewise_linear's general (any time order) path, as it was before the sorted fast path."""
    kt, kv = np.asarray(kt, dtype=float), np.asarray(kv, dtype=float)
    idx = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 1)
    nxt = np.minimum(idx + 1, len(kt) - 1)
    span = kt[nxt] - kt[idx]
    slope_seg = np.where(span > 0, (kv[nxt] - kv[idx]) / np.where(span > 0, span, 1.0), 0.0)
    slope = np.where((t >= kt[0]) & (t < kt[-1]), slope_seg, 0.0)
    value = kv[idx] + slope * (t - kt[idx])
    value = np.where(t < kt[0], kv[0], value)
    return np.where(t >= kt[-1], kv[-1], value), slope


@pytest.mark.parametrize("seed", range(6))
def test_piecewise_linear_on_a_grid_matches_the_general_formula_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    t = np.arange(3000) * 5e-4 - 0.1 * (seed % 2)
    kt = np.sort(rng.uniform(-0.2, 1.8, size=int(rng.integers(1, 8))))
    if seed % 3 == 0 and len(kt) > 2:
        kt[1] = kt[2]   # a step
    kv = rng.normal(size=len(kt))
    for got, want in zip(piecewise_linear(t, kt, kv), _piecewise_linear_general(t, kt, kv)):
        assert np.array_equal(got, want)
    shuffled = rng.permutation(t)   # the general path, unchanged
    for got, want in zip(piecewise_linear(shuffled, kt, kv), _piecewise_linear_general(shuffled, kt, kv)):
        assert np.array_equal(got, want)


def test_profile_packing_and_wheel_angle_match_plain_numpy():
    p = random_params(1, seed=6)[0]
    _, profile, _ = jump_setup(p, LIGHT, Scenario())
    packed = profile.packed()
    assert packed.flags.c_contiguous and packed.dtype == np.float64
    want = [np.zeros(profile.hip_angle_rad.shape) if getattr(profile, n) is None else getattr(profile, n).astype(float)
            for n in PROFILE_BLOCKS]   # the flight law's blocks are None outside its behaviour
    assert np.array_equal(packed, np.hstack(want))
    speed = profile.wheel_speed_rad_s
    want = np.zeros_like(speed)
    want[1:] = np.cumsum(0.5 * (speed[1:] + speed[:-1]) * DT, axis=0)
    assert np.array_equal(cumulative_angle(speed, DT), want)
    assert np.array_equal(cumulative_angle(speed[:1], DT), np.zeros((1, 4)))


def test_profile_packing_keeps_numpy_rules_for_uneven_blocks():
    n = 5
    blocks = {name: np.ones((n, 4)) for name in PROFILE_BLOCKS}
    blocks["wheel_reanchor"] = np.ones((n, 3))
    packed = Profile(time_s=np.arange(n) * DT, **blocks).packed()
    assert packed.shape == (n, 4 * len(PROFILE_BLOCKS) - 1)


def _step_clearance_union(fx, fh, rx, rh):
    """metrics.step_clearance_m as first written (np.union1d grid)."""
    def first(x, h):
        new = np.concatenate([[True], x[1:] > np.maximum.accumulate(x)[:-1]])
        return x[new], h[new]
    (fx, fh), (rx, rh) = first(fx, fh), first(rx, rh)
    lo, hi = max(fx[0], rx[0]), min(fx[-1], rx[-1])
    if hi <= lo:
        return 0.0
    grid = np.union1d(fx[(fx >= lo) & (fx <= hi)], rx[(rx >= lo) & (rx <= hi)])
    best = float(np.minimum(np.interp(grid, fx, fh), np.interp(grid, rx, rh)).max()) if grid.size else 0.0
    return best if best > M.CLEAR_OF_GROUND_M else 0.0


def test_step_clearance_matches_the_union_grid_bit_for_bit():
    rng = np.random.default_rng(7)
    nonzero = 0
    for _ in range(400):
        m = int(rng.integers(2, 50))
        fx, rx = np.cumsum(rng.normal(0.01, 0.01, m)), np.cumsum(rng.normal(0.01, 0.01, m)) + rng.normal(0, 0.05)
        fh, rh = np.cumsum(rng.normal(0, 0.05, m)), np.cumsum(rng.normal(0, 0.05, m))
        want = _step_clearance_union(fx, fh, rx, rh)
        assert repr(M.step_clearance_m(fx, fh, rx, rh)) == repr(want)
        nonzero += want > 0
    assert nonzero > 50


def _rear_takeoff_numpy(t, touch, front, after_s, before_s):
    """metrics.find_rear_takeoff as first written (boolean masks and runs)."""
    late = t > after_s
    front_air = np.all(touch[:, front] < F.CONTACT_FORCE_N, axis=1) & late
    if not front_air.any():
        return None, None
    rear_air = np.all(touch[:, ~front] < F.CONTACT_FORCE_N, axis=1) & late
    rear_air[:int(np.argmax(front_air))] = False
    for start, stop in F.true_runs(rear_air):
        if before_s is not None and t[start] > before_s:
            break
        if t[stop - 1] - t[start] >= F.MIN_FLIGHT_S:
            return int(start), int(stop) if stop < len(t) else None
    return None, None


def test_rear_takeoff_scan_matches_the_boolean_runs():
    rng = np.random.default_rng(8)
    found = 0
    for _ in range(500):
        n = int(rng.integers(1, 300))
        t = np.arange(n) * 5e-4 * int(rng.integers(1, 40))
        touch = np.repeat(rng.choice([0.0, 0.2, 1.0, np.nan], size=(n // 10 + 1, 4), p=[.4, .1, .45, .05]),
                          10, axis=0)[:n]
        for after, before in ((0.0, None), (0.02, 0.05)):
            flight = F.find_rear_takeoff(t, touch, FRONT, after, before)
            want = _rear_takeoff_numpy(t, touch, FRONT, after, before)
            assert (flight.takeoff_index, flight.landing_index) == want
            found += want[0] is not None
    assert found > 50


def test_a_run_uses_the_cached_constants_it_would_compute():
    p = random_params(1, seed=9)[0]
    plant, profile, qpos0 = jump_setup(p, LIGHT, Scenario())
    plant_constants.cache_clear()
    first = run_profile(plant, profile, qpos0, stop=jump_stop_rule(p, Scenario()))
    again = run_profile(plant, profile, qpos0, stop=jump_stop_rule(p, Scenario()))   # from the cache
    assert np.array_equal(first.log, again.log) and first.energy_j == again.energy_j
