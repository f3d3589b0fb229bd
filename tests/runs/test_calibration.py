"""Both presets against the calibration targets of issue 9 (docs/calibration.md has the record).

With the physical values of issue 9 (real hip rotor and gearbox inertia, a 0.45 kg carriage, friction
0.9, hips one wheel radius above the belly, gearbox loss) and, since round 2, the chassis's centre of
mass at the chassis centre (it was 0.212 m above it), the presets do not take off at all; the missed
targets are strict xfails carrying the measured numbers, so a model change that reaches them shows up
as an XPASS.
"""

import pytest

from pawjump.parameters import PRESETS
from pawjump.runs.jump import simulate


@pytest.fixture(scope="module")
def results():
    return {name: simulate(PRESETS[name], keep_trace=False) for name in ("manual", "optimized")}


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="physical PAW: the manual preset does not take off (0 mm, step_clearance "
                                       "0 mm), target 84-102 mm (thesis 93, robot 89); see docs/calibration.md")
def test_manual_preset_inside_target(results):
    assert 0.084 <= results["manual"].jump_height_m <= 0.102


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="physical PAW: the optimized preset does not take off (0 mm, step_clearance "
                                       "0 mm), target >= 141 mm (thesis 166, robot 168); see docs/calibration.md")
def test_optimized_preset_reaches_target(results):
    assert results["optimized"].jump_height_m >= 0.141


@pytest.fixture(scope="module")
def rear_wheel_peaks():
    """Peak rear wheel speed (rad/s) of the optimized preset with omega2 = 97.2 and 120 rad/s."""
    return [simulate(PRESETS["optimized"].replace(omega2=w), keep_trace=False).metrics["max_rear_wheel_speed_rad_s"]
            for w in (97.2, 120.0)]


def test_rear_wheels_saturate_whatever_omega2_asks(rear_wheel_peaks):
    """Thesis 6.2.2: omega2 = 97.2 and 120 rad/s both gave 77 rad/s on the robot (82 in simulation)."""
    assert abs(rear_wheel_peaks[0] - rear_wheel_peaks[1]) < 2.0


def test_rear_wheels_saturate_near_82_rad_s(rear_wheel_peaks):
    """Target 72-92 rad/s (thesis 82, robot 77). Was a strict xfail at 72.0 / 71.6 rad/s; since the
    transmission efficiency acts by the direction of power flow the physical PAW reads 78.4 / 77.4."""
    assert all(72.0 <= p <= 92.0 for p in rear_wheel_peaks)


# --- the physical PAW outside Table 5.4's bounds (issue 9 round 3) ---------------------------------

@pytest.fixture(scope="module")
def physical_wide():
    from pawjump.runs.jump import Scenario

    return {dt: simulate(PRESETS["physical-wide"], scenario=Scenario(timestep_s=dt), keep_trace=False)
            for dt in (5e-4, 2.5e-4)}


def test_the_physical_paw_jumps_with_the_wide_bounds_preset(physical_wide):
    """The preset found with `--bounds wide` takes off on the physical PAW: a real jump (the rear wheels
    leave after the front ones) over a step of several centimetres, not a lift of a few millimetres."""
    result = physical_wide[5e-4]
    assert not result.metrics["failed"]
    assert result.metrics["takeoff_time_s"] is not None and result.metrics["flight_time_s"] > 0.1
    assert result.metrics["step_clearance_m"] > 0.03


def test_the_wide_bounds_jump_is_converged_in_the_step(physical_wide):
    coarse, fine = physical_wide[5e-4], physical_wide[2.5e-4]
    assert fine.jump_height_m == pytest.approx(coarse.jump_height_m, abs=0.002)
    assert fine.metrics["takeoff_time_s"] == pytest.approx(coarse.metrics["takeoff_time_s"], abs=1e-3)
