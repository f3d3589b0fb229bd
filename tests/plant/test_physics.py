"""Issue 9: the bundled PAW's physical values, the tyre law, the gearbox loss, the clean tyre contact and
the step size (docs/robot.md and docs/calibration.md have the record)."""

import math

import numpy as np
import pytest

from pawjump.metrics.jump import rear_contact_chatter_fraction
from pawjump.plant.model import wheel_axle_inertia_kg_m2
from pawjump.parameters import PRESETS
from pawjump.robot.spec import default_robot, load_robot
from pawjump.runs.manoeuvres import stand_up
from pawjump.runs.jump import Scenario, simulate
from pawjump.plant.tyre import regularised_coulomb, stable_regularisation_m_s

ROBOT = default_robot()


# --- physical values --------------------------------------------------------------------------------

def test_reflected_hip_inertia_makes_the_belt_underdamped_as_in_figure_2_8():
    reflected = ROBOT.hip_rotor_inertia_kg_m2 * ROBOT.hip_reduction ** 2
    assert 0.02 <= reflected <= 0.16      # RE 35 class rotor + GP 42 C gearhead through 97.98:1
    zeta = ROBOT.belt_damping_nm_s_rad / (2 * math.sqrt(ROBOT.belt_stiffness_nm_rad * reflected))   # eq. 2.33
    assert 0.2 <= zeta <= 0.6             # two peaks A1, A2 visible in the ring-down


def test_carriage_friction_and_hip_height_are_physical():
    carriage = ROBOT.leg_mass_kg * (1 - ROBOT.leg_upper_mass_fraction)   # lower leg + wheel, below the spring
    assert 0.35 <= carriage <= 0.7
    assert 0.8 <= ROBOT.friction <= 1.1
    # legs parallel to the floor while the robot lies on its belly (section 2.6) must clear the floor
    assert ROBOT.hip_height_above_body_centre_m >= ROBOT.wheel_radius_m - ROBOT.body_height_m / 2 - 1e-9
    assert ROBOT.hip_gearbox_friction_nm > 0 and ROBOT.hip_gearbox_damping_nm_s_rad > 0


def test_a_robot_file_without_the_new_fields_gets_their_defaults(tmp_path):
    import importlib.resources as res

    text = res.files("pawjump.robots").joinpath("paw.toml").read_text()
    keep = [line for line in text.splitlines()
            if not line.startswith(("tyre_slip_velocity_m_s", "hip_gearbox_friction_nm", "hip_gearbox_damping"))]
    path = tmp_path / "old.toml"
    path.write_text("\n".join(keep))
    old = load_robot(path)
    assert old.hip_gearbox_friction_nm == 0.0 and old.hip_gearbox_damping_nm_s_rad == 0.0
    assert old.tyre_slip_velocity_m_s == 0.05


# --- tyre law ---------------------------------------------------------------------------------------

def test_tyre_law_opposes_the_slip_and_saturates_at_mu_n():
    fx, fy = regularised_coulomb(3.0, -4.0, 100.0, 0.9, 0.3)        # 5 m/s skid
    assert math.hypot(fx, fy) == pytest.approx(90.0)
    assert fx < 0 < fy and fx / fy == pytest.approx(-3.0 / 4.0)
    fx, fy = regularised_coulomb(0.03, 0.0, 100.0, 0.9, 0.3)        # creep: linear below v_reg
    assert fx == pytest.approx(-90.0 * 0.1) and fy == 0.0
    assert regularised_coulomb(0.0, 0.0, 100.0, 0.9, 0.3) == (0.0, 0.0)


def test_tyre_regularisation_keeps_an_explicit_step_from_reversing_the_slip():
    inertia, r, dt, mu = wheel_axle_inertia_kg_m2(ROBOT), ROBOT.wheel_radius_m, 5e-4, ROBOT.friction
    for normal in (10.0, 60.0, 400.0, 2000.0):
        v_reg = stable_regularisation_m_s(normal, mu, dt, r, inertia, ROBOT.tyre_slip_velocity_m_s)
        slip = 0.5 * v_reg                                    # inside the linear (stiffest) zone
        force, _ = regularised_coulomb(slip, 0.0, normal, mu, v_reg)
        new_slip = slip + dt * force * r * r / inertia       # the wheel's spin responds to the friction torque
        assert 0.0 <= new_slip < slip


# --- rear-tyre chatter ------------------------------------------------------------------------------

def test_chatter_fraction_counts_unloaded_steps_of_a_tyre_at_the_floor():
    t = np.arange(0, 1.0, 0.001)
    touch = np.full((t.size, 4), 60.0)
    low = np.zeros((t.size, 4))
    touch[(t > 0.75) & (t < 0.80), 2] = 0.0         # rear-left reads zero for 50 ms while on the floor
    touch[(t > 0.85) & (t < 0.90), 3] = 0.0         # rear-right in the air: lifted 5 mm, not chatter
    low[(t > 0.85) & (t < 0.90), 3] = 0.005
    k = int(np.searchsorted(t, 0.95))
    frac = rear_contact_chatter_fraction(t, touch, low, 0.70, k)
    assert frac == pytest.approx(0.049 / 0.25, abs=0.01)
    # no takeoff: the window runs to the end of the arrays (0.70-1.0 s, 300 steps, the same 49 unloaded)
    assert rear_contact_chatter_fraction(t, touch, low, 0.70, None) == pytest.approx(0.049 / 0.30, abs=0.01)
    assert rear_contact_chatter_fraction(t, touch, low, 1.5, None) is None      # braking after the run: no window


@pytest.fixture(scope="module")
def presets_two_steps():
    out = {}
    for name in ("manual", "optimized"):
        for dt in (5e-4, 2.5e-4):
            out[name, dt] = simulate(PRESETS[name], scenario=Scenario(timestep_s=dt), keep_trace=False)
    return out


@pytest.fixture(scope="module")
def light_drive_two_steps():
    """PAW-light-drive takes off, so its braking window (t_w to the rear takeoff) exists."""
    robot = load_robot("paw-light-drive")
    return {(name, dt): simulate(PRESETS[name], robot=robot, scenario=Scenario(timestep_s=dt), keep_trace=False)
            for name in ("manual", "optimized") for dt in (5e-4, 2.5e-4)}


@pytest.mark.parametrize("name", ["manual", "optimized"])
def test_rear_tyres_do_not_chatter_while_braking(light_drive_two_steps, name):
    coarse = light_drive_two_steps[name, 5e-4].metrics["rear_contact_chatter_fraction"]
    fine = light_drive_two_steps[name, 2.5e-4].metrics["rear_contact_chatter_fraction"]
    assert coarse is not None and fine is not None
    assert coarse < 0.05 and fine < 0.05
    assert abs(coarse - fine) < 0.02                    # not a step-size artefact


@pytest.mark.parametrize("name", ["manual", "optimized"])
def test_rear_tyres_do_not_chatter_while_braking_physical_paw(presets_two_steps, name):
    """Neither preset takes off on the physical PAW: the window runs from t_w to the end of the jump
    window, while the braked rear tyres skid on the floor (where the chatter was)."""
    coarse = presets_two_steps[name, 5e-4].metrics["rear_contact_chatter_fraction"]
    fine = presets_two_steps[name, 2.5e-4].metrics["rear_contact_chatter_fraction"]
    assert coarse is not None and fine is not None
    assert coarse < 0.05 and fine < 0.05
    assert abs(coarse - fine) < 0.02                    # not a step-size artefact


# --- gearbox loss on the stand-up (Figures 2.12-2.13) ---------------------------------------------

def test_gearbox_friction_holds_the_legs_and_raises_the_peak_torque():
    with_loss = stand_up(robot=ROBOT)
    ideal = stand_up(robot=ROBOT.replace(hip_gearbox_friction_nm=0.0, hip_gearbox_damping_nm_s_rad=0.0))
    assert not with_loss.failed and not ideal.failed

    def holding_torque(result):   # before the legs are commanded to move (t < start_s = 0.2 s)
        t = result.trace.time_s
        return np.abs(result.trace["hip_torque_nm"][(t > 0.05) & (t < 0.2)]).max()

    # Holding: the gearbox's Coulomb loss (1.5 N m, more than the ~0.16 N m the ideal gearbox's PD holds)
    # carries part of the static load, so the motor's holding torque falls; an ideal dry friction would
    # carry all of it, but MuJoCo's frictionloss is a soft constraint that lets the shaft creep and the PD
    # answers the creep (measured 0.099 against 0.156 N m since the efficiency acts by the direction of
    # power flow: the ideal case's transmission now also resists backdriving, the ratio was < 0.5 before).
    assert holding_torque(with_loss) < holding_torque(ideal)
    # Standing up the leg moves against the loss: the peak rises by the loss, about T_c + c |w|, no more
    # (measured +1.56 N m with T_c + c |w|max = 1.58 N m); 5 % for the slightly different trajectories.
    rate = np.abs(np.gradient(with_loss.trace["hip_angle_rad"], with_loss.trace.time_s, axis=0)).max()
    most = ROBOT.hip_gearbox_friction_nm + ROBOT.hip_gearbox_damping_nm_s_rad * rate
    rise = with_loss.max_hip_torque_nm - ideal.max_hip_torque_nm
    assert 0.5 * ROBOT.hip_gearbox_friction_nm < rise < 1.05 * most
    # the leg angles stay essentially identical (the thesis: the angle match is what validates the model)
    angle = lambda r: r.trace["hip_angle_rad"]   # noqa: E731
    assert np.abs(angle(with_loss) - angle(ideal)).max() < 0.05


# --- step size ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["manual", "optimized"])
def test_default_step_agrees_with_an_eighth_millisecond_run(presets_two_steps, name):
    reference = simulate(PRESETS[name], scenario=Scenario(timestep_s=1.25e-4), keep_trace=False)
    default = presets_two_steps[name, 5e-4]
    assert default.metrics["step_clearance_m"] == pytest.approx(reference.metrics["step_clearance_m"], abs=0.002)
    assert default.metrics["max_rear_wheel_speed_rad_s"] == pytest.approx(
        reference.metrics["max_rear_wheel_speed_rad_s"], abs=1.0)
    assert default.metrics["max_body_pitch_rad"] == pytest.approx(reference.metrics["max_body_pitch_rad"], abs=0.01)
