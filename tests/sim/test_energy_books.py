"""Energy books of a whole running jump, both presets.

(a) Electrical, from the trace alone: what the battery delivers at its terminals (the kernel's
    ``energy_drawn_j``) = motor copper losses + wheel-amplifier losses + magnetic energy + mechanical
    work at the motor rotors, plus two terms the model's own equations create (listed, each bounded).
    The ideal source's energy = terminal energy + battery loss. Every term is computed here from the
    circuit equations (hip: the RL winding's exact exponential over the step, reconstructed from the
    logged mean and end currents; wheel: eq. 2.27 with the logged duty), so the book holds to rounding:
    tolerance 1e-9 of the energy drawn (float64 sums of ~10^4 terms).
(b) Mechanical, from MuJoCo's forces: the run is replayed step by step (same kernel, same mj_step; the
    replayed trace is asserted identical to simulate()'s) with MuJoCo's energy computation on. Work of
    the actuators, the joint dampers (implicit: -B v_{k+1}) and the constraints (contacts, spring end
    stops) over each step (force at the step start times the mean velocity of the step) = change of
    kinetic + potential (gravity + joint springs) energy. Semi-implicit Euler does not conserve energy
    exactly; its error is first order in the step, so the residual must (i) be below 0.1 % of the
    actuators' gross work and (ii) halve, within 30 %, when the step halves: a missing or wrong force
    would not vanish with dt. Measured (0.5 ms): residual -0.016 J (manual) and +0.007 J (optimized) of
    ~110 J of actuator work; at 0.25 ms -0.007 J and +0.003 J.

Measured terms (0.5 ms, J) are in docs/testing.md.
"""

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from pawjump import kernel
from pawjump import simulation as S
from pawjump.trace import LOG_COLUMNS
from pawjump.drivetrain import drivetrain_constants
from pawjump.model import build_plant
from pawjump.parameters import PRESETS
from pawjump.robot import default_robot

ROBOT = default_robot()
ROUNDING = 1e-9


@pytest.fixture(scope="module", params=["manual", "optimized"])
def jump(request):
    return request.param, S.simulate(PRESETS[request.param])


@dataclass
class Electrical:
    source: float          # ideal cell V_bf * i_b
    battery_loss: float    # R_b i_b(previous step) i_b: the model's battery uses the previous step's current
    terminal: float        # v_b i_b summed from the trace
    copper: float          # R int i^2, hips and wheels
    amplifier: float       # wheel PWM amplifier, lambda^2 R_amp i^2
    magnetic: float        # hip windings, L i^2 / 2 at the end minus the start
    rotor_work: float      # mechanical work at the rotors, K_t i w_m
    constant_mismatch: float   # (K_w - K_t) i w_m: back-emf power not turned into rotor work
    pi_sampling: float     # hip: the kernel books the PI amplifier's start-of-step voltage over the step
    hip_electrical: float
    hip_rotor_positive: float
    hip_rotor_negative: float
    wheel_rotor_negative: float


def electrical_book(trace, dt) -> Electrical:
    r = ROBOT
    vb, ib = trace["battery_voltage_v"], trace["battery_current_a"]
    ib_prev = np.concatenate([[0.0], ib[:-1]])
    # hips: the winding follows i(t) = i_inf + (i0 - i_inf) exp(-t / tau) over each step
    v_m, i_mean, i_end = trace["hip_motor_voltage_v"], trace["hip_current_a"], trace["hip_current_end_a"]
    i0 = np.vstack([np.zeros((1, 4)), i_end[:-1]])
    w_hip = trace["hip_shaft_rate_rad_s"] * r.hip_reduction
    saturated = np.abs(v_m) >= vb[:, None]
    gain = np.where(saturated, r.hip_resistance_ohm, r.hip_amp_kp_v_a + r.hip_resistance_ohm)
    tau = r.hip_inductance_h / gain
    decay = np.exp(-dt / tau)
    f = (1 - decay) * tau / dt
    i_inf = (i_mean - i0 * f) / (1 - f)
    a = i0 - i_inf
    assert np.allclose(i_inf + a * decay, i_end, rtol=0, atol=1e-9), "hip end current is not the RL solution"
    int_i = i_mean * dt
    int_i2 = i_inf ** 2 * dt + 2 * i_inf * a * tau * (1 - decay) + a ** 2 * tau / 2 * (1 - decay ** 2)
    hip_rotor = r.hip_torque_constant_nm_a * w_hip * i_mean * dt
    # wheels: (lambda v_b - K_w w) = i (R + lambda^2 R_amp), no inductance (eq. 2.27)
    duty, i_w = trace["wheel_duty"], trace["wheel_current_a"]
    w_wheel = trace["wheel_speed_rad_s"] * r.wheel_reduction
    wheel_rotor = r.wheel_torque_constant_nm_a * w_wheel * i_w * dt
    return Electrical(
        source=float(np.sum(r.battery_voltage_v * ib) * dt),
        battery_loss=float(np.sum(r.battery_resistance_ohm * ib_prev * ib) * dt),
        terminal=float(np.sum(vb * ib) * dt),
        copper=float(r.hip_resistance_ohm * int_i2.sum() + r.wheel_resistance_ohm * np.sum(i_w ** 2) * dt),
        amplifier=float(r.wheel_amp_resistance_ohm * np.sum(duty ** 2 * i_w ** 2) * dt),
        magnetic=float(np.sum(r.hip_inductance_h / 2 * (i_end ** 2 - i0 ** 2))),
        rotor_work=float(hip_rotor.sum() + wheel_rotor.sum()),
        constant_mismatch=float((r.hip_speed_constant_v_s_rad - r.hip_torque_constant_nm_a) * np.sum(w_hip * int_i)
                                + (r.wheel_speed_constant_v_s_rad - r.wheel_torque_constant_nm_a)
                                * np.sum(w_wheel * i_w) * dt),
        pi_sampling=float(r.hip_amp_kp_v_a * np.sum(np.where(saturated, 0.0, int_i2 - i0 * int_i))),
        hip_electrical=float(np.sum(v_m * i_mean) * dt),
        hip_rotor_positive=float(hip_rotor[hip_rotor > 0].sum()),
        hip_rotor_negative=float(hip_rotor[hip_rotor < 0].sum()),
        wheel_rotor_negative=float(wheel_rotor[wheel_rotor < 0].sum()),
    )


def test_energy_drawn_is_the_battery_terminal_energy_of_the_trace(jump):
    _, result = jump
    book = electrical_book(result.trace, S.Scenario().timestep_s)
    assert result.metrics["energy_drawn_j"] == pytest.approx(book.terminal, rel=ROUNDING)
    assert book.source == pytest.approx(book.terminal + book.battery_loss, rel=ROUNDING)


def test_electrical_book_closes(jump):
    _, result = jump
    b = electrical_book(result.trace, S.Scenario().timestep_s)
    spent = b.copper + b.amplifier + b.magnetic + b.rotor_work + b.constant_mismatch + b.pi_sampling
    assert b.terminal == pytest.approx(spent, rel=ROUNDING)
    assert b.copper > 0 and b.amplifier > 0 and b.rotor_work > 0


def test_electrical_model_artefacts_are_small(jump):
    """Terms the model's discretisation creates, bounded: the battery's previous-step current against the
    physical R_b i_b^2 (0.03 % measured), and the hip PI voltage held at its start-of-step value (0.1 % of
    the hip energy measured). Bounds: 0.3 % and 1 %, ten times the measured, so a change of the kernel
    that books energy differently shows up."""
    _, result = jump
    dt = S.Scenario().timestep_s
    b = electrical_book(result.trace, dt)
    ib = result.trace["battery_current_a"]
    physical = ROBOT.battery_resistance_ohm * np.sum(ib ** 2) * dt
    assert abs(b.battery_loss - physical) <= 3e-3 * physical
    assert abs(b.pi_sampling) <= 1e-2 * b.hip_electrical


@pytest.mark.xfail(strict=True, reason="model bug: the hip and wheel transmissions apply their efficiency as a "
                   "constant torque factor in both directions, so a backdriven gearbox returns more work to the "
                   "motor than the load put in (negative loss); reported in docs/testing.md")
def test_a_backdriven_gearbox_creates_no_energy(jump):
    _, result = jump
    b = electrical_book(result.trace, S.Scenario().timestep_s)
    hip_eta = ROBOT.hip_alpha / ROBOT.hip_reduction
    wheel_eta = ROBOT.wheel_alpha / ROBOT.wheel_reduction
    # while the load drives the rotor (rotor work < 0) the joint work is rotor work / eta in a lossy gearbox;
    # the model gives rotor work * eta, so its 'loss' (1 - eta) * rotor work is negative
    assert (1 - hip_eta) * b.hip_rotor_negative >= 0 and (1 - wheel_eta) * b.wheel_rotor_negative >= 0


@pytest.mark.xfail(strict=True, reason="robot data: PAW's wheel motor has K_t = 0.0163 N m/A but K_w = 0.0169 V s/rad "
                   "(thesis Table 2.3); an ideal DC motor has K_t = K_w in SI, so 3.6 % of the back-emf power "
                   "vanishes; reported in docs/testing.md")
def test_back_emf_power_is_the_rotor_work(jump):
    _, result = jump
    b = electrical_book(result.trace, S.Scenario().timestep_s)
    assert abs(b.constant_mismatch) <= 1e-3 * b.rotor_work


# ------------------------------------------------------------------------------------------ mechanical

@dataclass
class Mechanical:
    kinetic: float          # change over the run
    potential: float        # gravity + joint springs, change over the run
    actuators: float        # joint work of the motor torques (force at step start x mean step velocity)
    actuators_gross: float
    actuators_at_step_start: float   # the same torques times the step-start velocity the kernel samples
    damping: float          # joint dampers (belt, leg), implicit: -B v_{k+1}
    constraints: float      # contacts (normal, friction) and the spring end stops
    log: np.ndarray


def mechanical_book(preset: str, dt: float, n_steps: int) -> Mechanical:
    """Replay the jump step by step with MuJoCo's energy on; the kernel and mj_step calls are those of
    simulation.run_profile, so the trace is the same."""
    params, scenario = PRESETS[preset], S.Scenario(timestep_s=dt)
    _, profile, qpos0 = S.jump_setup(params, ROBOT, scenario)
    plant = build_plant(ROBOT, timestep_s=dt)
    model = plant.model
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    prof, consts = profile.packed(), drivetrain_constants(ROBOT, dt)
    state = kernel.initial_state()
    ix = kernel.plant_addresses(plant)
    log = np.zeros((len(profile.time_s), len(LOG_COLUMNS)))
    damping = model.dof_damping
    e0 = data.energy.copy()
    work = np.zeros((n_steps, 4))
    for k in range(n_steps):
        kernel._control_step(k, data.qpos, data.qvel, data.sensordata, data.xpos, data.xmat, data.subtree_com,
                        data.ctrl, prof, consts, state, ix, log)
        v0 = data.qvel.copy()
        mujoco.mj_step(model, data)
        v1 = data.qvel
        mean_v = 0.5 * (v0 + v1)
        work[k] = (data.qfrc_actuator @ mean_v, -(damping * v1) @ mean_v, data.qfrc_constraint @ mean_v,
                   data.qfrc_actuator @ v0)
    mujoco.mj_forward(model, data)
    change = data.energy - e0
    work *= dt
    return Mechanical(kinetic=float(change[1]), potential=float(change[0]), actuators=float(work[:, 0].sum()),
                      actuators_gross=float(np.abs(work[:, 0]).sum()), actuators_at_step_start=float(work[:, 3].sum()),
                      damping=float(work[:, 1].sum()), constraints=float(work[:, 2].sum()), log=log[:n_steps])


def _residual(m: Mechanical) -> float:
    return m.kinetic + m.potential - (m.actuators + m.damping + m.constraints)


@pytest.fixture(scope="module")
def books(jump):
    name, result = jump
    dt = S.Scenario().timestep_s
    n = len(result.trace.time_s)
    return name, result, mechanical_book(name, dt, n), mechanical_book(name, dt / 2, 2 * n)


def test_replay_is_the_simulated_jump(books):
    _, result, m, _ = books
    assert np.array_equal(m.log, result.trace.data)


def test_mechanical_book_closes_to_the_integrator_error(books):
    _, _, m, fine = books
    coarse_residual, fine_residual = _residual(m), _residual(fine)
    assert abs(coarse_residual) <= 1e-3 * m.actuators_gross
    assert abs(fine_residual) == pytest.approx(abs(coarse_residual) / 2, rel=0.3)   # first order in dt
    assert m.damping < 0 and m.constraints < 0          # dampers and contacts only dissipate over a jump


def test_motor_work_reaches_the_joints_through_the_gearbox(books):
    """Mechanical work at the rotors (trace) = joint work at the kernel's sampled speeds (MuJoCo) +
    gearbox loss (1 - eta) K_t i w_m. The joints then move at the step's mean speed, not the sampled one:
    that zero-order-hold term is first order in dt too (0.7 J of 109 J at 0.5 ms, 0.3 J at 0.25 ms)."""
    _, result, m, fine = books
    tr = result.trace
    dt = S.Scenario().timestep_s
    r = ROBOT
    hip_rotor = r.hip_torque_constant_nm_a * tr["hip_shaft_rate_rad_s"] * r.hip_reduction * tr["hip_current_a"]
    wheel_rotor = r.wheel_torque_constant_nm_a * tr["wheel_speed_rad_s"] * r.wheel_reduction * tr["wheel_current_a"]
    gearbox = ((1 - r.hip_alpha / r.hip_reduction) * hip_rotor.sum()
               + (1 - r.wheel_alpha / r.wheel_reduction) * wheel_rotor.sum()) * dt
    rotor = (hip_rotor.sum() + wheel_rotor.sum()) * dt
    assert rotor == pytest.approx(m.actuators_at_step_start + gearbox, rel=ROUNDING)
    hold, hold_fine = m.actuators - m.actuators_at_step_start, fine.actuators - fine.actuators_at_step_start
    assert abs(hold) <= 0.01 * m.actuators_gross
    assert abs(hold_fine) == pytest.approx(abs(hold) / 2, rel=0.3)
