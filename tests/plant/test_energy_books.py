"""Energy books of a whole running jump: both presets, on the bundled PAW and on PAW-light-drive.

(a) Electrical, from the trace alone: what the battery delivers at its terminals (the kernel's
    ``energy_drawn_j``) = motor copper losses + wheel-amplifier losses + magnetic energy + mechanical
    work at the motor rotors + the back-emf term (K_w - K_t) i w_m (Table 2.3's wheel constants differ
    by 3.6 %; booked explicitly, see docs/testing.md), plus one term the model's discretisation creates
    (bounded). The ideal source's energy = terminal energy + battery loss. Every term is computed here
    from the circuit equations (hip: the RL winding's exact exponential over the step, reconstructed from
    the logged mean and end currents; wheel: eq. 2.27 with the logged duty), so the book holds to
    rounding: tolerance 1e-9 of the energy drawn (float64 sums of ~10^4 terms).
(b) Mechanical, from MuJoCo's forces: the run is replayed step by step through the kernel's own loop
    (``kernel.closed_loop(...).step``: controller, tyre law, mj_step; the replayed trace is asserted
    identical to simulate()'s) with MuJoCo's energy computation on. Work over each step (force of the
    step times the mean velocity of the step) of the actuators, the joint dampers (implicit: -B v_{k+1};
    the hip gearbox's viscous loss is one of them), the gearbox Coulomb loss (frictionloss rows of
    qfrc_constraint), the contacts and spring end stops (the other constraint rows) and the tyre law
    (xfrc_applied, mapped to joint forces) = change of kinetic + potential (gravity + joint springs)
    energy. Semi-implicit Euler with explicit tyre and controller forces does not conserve energy
    exactly; its error is first order in the step, so the residual must (i) be below 0.2 % of the
    actuators' gross work and (ii) shrink by half (+-35 %) when the step halves: a missing or wrong
    force would not vanish with dt.
(c) Between them, the transmissions: rotor work (trace) = joint work at the kernel's sampled speeds
    (MuJoCo) + transmission loss, and the loss is >= 0 in every step of every motor (the efficiency acts
    by the direction of power flow, drivetrain.transmitted_torque).

Measured terms are in docs/testing.md.
"""

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from pawjump.plant import kernel
from pawjump.runs import jump as S
from pawjump.plant.model import build_plant
from pawjump.parameters import PRESETS
from pawjump.robot.spec import RobotSpec, load_robot
from pawjump.plant.trace import Trace

ROUNDING = 1e-9
ROBOTS = ("paw", "paw-light-drive")
DT = S.Scenario().timestep_s


@pytest.fixture(scope="module", params=[(r, p) for r in ROBOTS for p in ("manual", "optimized")],
                ids=lambda rp: f"{rp[0]}-{rp[1]}")
def jump(request):
    robot_name, preset = request.param
    robot = S.robot_for_scenario(robot_name, S.Scenario())
    return robot, preset, S.simulate(PRESETS[preset], robot=robot)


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


def electrical_book(trace: Trace, dt: float, r: RobotSpec) -> Electrical:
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
    )


def test_energy_drawn_is_the_battery_terminal_energy_of_the_trace(jump):
    robot, _, result = jump
    book = electrical_book(result.trace, DT, robot)
    assert result.metrics["energy_drawn_j"] == pytest.approx(book.terminal, rel=ROUNDING)
    assert book.source == pytest.approx(book.terminal + book.battery_loss, rel=ROUNDING)


def test_electrical_book_closes(jump):
    robot, _, result = jump
    b = electrical_book(result.trace, DT, robot)
    spent = b.copper + b.amplifier + b.magnetic + b.rotor_work + b.constant_mismatch + b.pi_sampling
    assert b.terminal == pytest.approx(spent, rel=ROUNDING)
    assert b.copper > 0 and b.amplifier > 0 and b.rotor_work > 0


def test_electrical_model_artefacts_are_small(jump):
    """Terms the model's discretisation creates, bounded: the battery's previous-step current against the
    physical R_b i_b^2 (0.03 % measured), and the hip PI voltage held at its start-of-step value (0.1 % of
    the hip energy measured). Bounds: 0.3 % and 1 %, ten times the measured, so a change of the kernel
    that books energy differently shows up."""
    robot, _, result = jump
    b = electrical_book(result.trace, DT, robot)
    ib = result.trace["battery_current_a"]
    physical = robot.battery_resistance_ohm * np.sum(ib ** 2) * DT
    assert abs(b.battery_loss - physical) <= 3e-3 * physical
    assert abs(b.pi_sampling) <= 1e-2 * b.hip_electrical


def test_back_emf_mismatch_is_the_only_unbooked_power(jump):
    """Table 2.3's wheel motor has K_t = 0.0163 N m/A but K_w = 0.0169 V s/rad (an ideal DC motor has
    K_t = K_w in SI); the values are the thesis's and are kept. The book carries the difference
    (K_w - K_t) i w_m as its own line. With the constants made equal (K_w := K_t on both motors) the
    same jump's book closes without that line, so it is the only power the motor model leaves unbooked."""
    robot, preset, result = jump
    b = electrical_book(result.trace, DT, robot)
    wheel = robot.wheel_speed_constant_v_s_rad - robot.wheel_torque_constant_nm_a
    assert wheel > 0 and abs(b.constant_mismatch) > 1e3 * ROUNDING * b.terminal   # without it the book is open
    if preset != "manual":
        return   # the matched-constants jump once per robot is enough
    ideal = robot.replace(wheel_speed_constant_v_s_rad=robot.wheel_torque_constant_nm_a,
                          hip_speed_constant_v_s_rad=robot.hip_torque_constant_nm_a)
    matched = electrical_book(S.simulate(PRESETS[preset], robot=ideal).trace, DT, ideal)
    assert matched.constant_mismatch == 0.0
    assert matched.terminal == pytest.approx(matched.copper + matched.amplifier + matched.magnetic
                                             + matched.rotor_work + matched.pi_sampling, rel=ROUNDING)


@dataclass
class Mechanical:
    kinetic: float          # change over the run
    potential: float        # gravity + joint springs, change over the run
    actuators: float        # joint work of the motor torques (force of the step x mean step velocity)
    actuators_gross: float
    actuators_at_step_start: float   # the same torques times the step-start velocity the kernel samples
    gearbox_damping: float  # hip shaft dampers (the gearbox's viscous loss), implicit: -B v_{k+1}
    other_damping: float    # belt and leg dampers
    gearbox_friction: float  # the gearbox Coulomb loss: frictionloss rows of the constraint force
    contacts: float         # contacts (normal; friction off the floor) and the spring end stops
    tyre: float             # the tyre law's friction (xfrc_applied at the wheels)
    tyre_at_step_start: np.ndarray   # per step: the tyre law's force x slip velocity (<= 0), J
    step_residual: np.ndarray        # per step: energy change - work of every force, J
    hold_gross: float       # sum over steps of |actuator force x (mean - step-start velocity)| dt
    output_power_w: np.ndarray       # per step: joint power of each motor at its sampled speed, (n, 8) hips + wheels
    log: np.ndarray


def mechanical_book(robot: RobotSpec, preset: str, dt: float, n_steps: int) -> Mechanical:
    """Replay the jump step by step, through the kernel's own loop, with MuJoCo's energy on."""
    scenario = S.Scenario(timestep_s=dt)
    _, profile, qpos0 = S.jump_setup(PRESETS[preset], robot, scenario)
    plant = build_plant(robot, timestep_s=dt)
    model = plant.model
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    loop = kernel.closed_loop(plant, profile, data)
    index = plant.index
    hip_dofs, wheel_dofs = np.asarray(index.shaft_dof), np.asarray(index.wheel_dof)
    motors = np.concatenate([hip_dofs, wheel_dofs])
    wheels = np.asarray(index.wheel_body)
    gearbox = np.zeros(model.nv, dtype=bool)
    gearbox[hip_dofs] = True
    damping = model.dof_damping
    energy = np.zeros(n_steps + 1)   # energy[k]: kinetic + potential at the start of step k
    work = np.zeros((n_steps, 7))
    tyre_start = np.zeros(n_steps)
    output_power = np.zeros((n_steps, 8))
    qfrc_tyre = np.zeros(model.nv)
    hold = np.zeros(n_steps)
    for k in range(n_steps):
        v0 = data.qvel.copy()
        assert loop.step(k, k + 1) == (k + 1, 0)
        v1 = data.qvel
        mean_v = 0.5 * (v0 + v1)
        # kinematics (xipos, Jacobians) are still those of the step's start: mj_step integrates only qpos, qvel
        qfrc_tyre[:] = 0.0
        for b in wheels:
            mujoco.mj_applyFT(model, data, data.xfrc_applied[b, :3].copy(), data.xfrc_applied[b, 3:].copy(),
                              data.xipos[b].copy(), int(b), qfrc_tyre)
        rows = slice(0, data.nefc)
        friction = data.efc_type[rows] == mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF
        friction_work = float(np.sum(data.efc_force[rows][friction] * mean_v[data.efc_id[rows][friction]]))
        damper = -(damping * v1) * mean_v
        work[k] = (data.qfrc_actuator @ mean_v, data.qfrc_actuator @ v0, damper[gearbox].sum(),
                   damper[~gearbox].sum(), friction_work, data.qfrc_constraint @ mean_v - friction_work,
                   qfrc_tyre @ mean_v)
        tyre_start[k] = qfrc_tyre @ v0 * dt
        output_power[k] = data.qfrc_actuator[motors] * v0[motors]
        energy[k] = data.energy.sum()   # mj_step computed it at the step's start state
        hold[k] = abs(data.qfrc_actuator @ (mean_v - v0))
        if k == 0:
            e0 = data.energy.copy()
    mujoco.mj_forward(model, data)
    energy[n_steps] = data.energy.sum()
    change = data.energy - e0
    work *= dt
    return Mechanical(kinetic=float(change[1]), potential=float(change[0]), actuators=float(work[:, 0].sum()),
                      actuators_gross=float(np.abs(work[:, 0]).sum()), actuators_at_step_start=float(work[:, 1].sum()),
                      gearbox_damping=float(work[:, 2].sum()), other_damping=float(work[:, 3].sum()),
                      gearbox_friction=float(work[:, 4].sum()), contacts=float(work[:, 5].sum()),
                      tyre=float(work[:, 6].sum()), tyre_at_step_start=tyre_start, output_power_w=output_power,
                      step_residual=np.diff(energy) - work.sum(axis=1) + work[:, 1], hold_gross=float(hold.sum() * dt),
                      log=loop.log[:n_steps])


def _residual(m: Mechanical) -> float:
    return m.kinetic + m.potential - (m.actuators + m.gearbox_damping + m.other_damping + m.gearbox_friction
                                      + m.contacts + m.tyre)


@pytest.fixture(scope="module")
def books(jump):
    robot, preset, result = jump
    n = len(result.trace.time_s)
    return robot, result, mechanical_book(robot, preset, DT, n), mechanical_book(robot, preset, DT / 2, 2 * n)


def test_replay_is_the_simulated_jump(books):
    _, result, m, _ = books
    assert np.array_equal(m.log, result.trace.data)


def test_mechanical_book_closes_to_the_integrator_error(books):
    """The net residual is below 0.1 % of the actuators' gross work (measured <= 0.02 %), and the
    per-step residuals, whose sum over the run is the integrator's first-order error, halve (+-20 %)
    with the step (measured 0.50-0.51 on all four jumps): a missing or wrong force would leave a
    per-step residual that does not vanish with dt. (The net residual alone is a sum of errors of both
    signs and does not halve cleanly: +5.4 mJ -> +4.9 mJ on PAW-light-drive's optimized jump.)"""
    _, _, m, fine = books
    assert np.sum(m.step_residual) == pytest.approx(_residual(m), abs=1e-9)
    assert abs(_residual(m)) <= 1e-3 * m.actuators_gross
    coarse_gross, fine_gross = np.abs(m.step_residual).sum(), np.abs(fine.step_residual).sum()
    assert fine_gross == pytest.approx(coarse_gross / 2, rel=0.2)   # first order in dt


def test_every_loss_term_dissipates(books):
    """Dampers, the gearbox's Coulomb loss, contacts and the tyre law only take energy out over a jump.
    The tyre law's force x slip velocity is -mu N |v|^2 / max(|v|, v_reg) <= 0; MuJoCo applies it with
    the step's Jacobian while the law found the contact point's velocity with the previous step's
    kinematics (mj_comVel on the last mj_step's positions), so a step where the slip reverses can show
    a positive power of order dt: bounded at 1e-6 of the tyre's dissipation (measured 3e-9, one step)."""
    robot, _, m, _ = books
    assert m.other_damping < 0 and m.contacts < 0 and m.tyre < 0
    tyre = m.tyre_at_step_start
    assert tyre[tyre > 0].sum() <= 1e-6 * abs(tyre.sum())
    if robot.hip_gearbox_damping_nm_s_rad > 0:
        assert m.gearbox_damping < 0
    else:
        assert m.gearbox_damping == 0.0
    if robot.hip_gearbox_friction_nm > 0:
        assert m.gearbox_friction < 0
    else:
        assert m.gearbox_friction == 0.0


def _rotor_power_w(trace: Trace, r: RobotSpec) -> np.ndarray:
    """K_t i w_m of each motor, (n, 8): hips then wheels."""
    hip = r.hip_torque_constant_nm_a * trace["hip_shaft_rate_rad_s"] * r.hip_reduction * trace["hip_current_a"]
    wheel = r.wheel_torque_constant_nm_a * trace["wheel_speed_rad_s"] * r.wheel_reduction * trace["wheel_current_a"]
    return np.hstack([hip, wheel])


def test_a_backdriven_gearbox_creates_no_energy(books):
    """Transmission loss = rotor power (trace) - joint power at the sampled speed (MuJoCo's actuator
    force): in every step of every motor 0 <= loss <= (1 - eta) x the larger of the two (the efficiency
    is a ratio of powers in the direction they flow), and the loads do drive the motors in these jumps
    (braking wheels, hips pushed back), so the reverse direction is exercised."""
    robot, result, m, _ = books
    rotor = _rotor_power_w(result.trace, robot)
    loss = rotor - m.output_power_w
    eta = np.r_[np.full(4, robot.hip_alpha / robot.hip_reduction), np.full(4, robot.wheel_alpha / robot.wheel_reduction)]
    scale = np.maximum(np.abs(rotor), np.abs(m.output_power_w))
    assert np.all(loss >= -ROUNDING * (1 + scale))
    assert np.all(loss <= (1 - eta) * scale + ROUNDING * (1 + scale))
    backdriven = rotor < 0
    assert backdriven[:, :4].any() and backdriven[:, 4:].any()


def test_motor_work_reaches_the_joints_through_the_gearbox(books):
    """Mechanical work at the rotors (trace) = joint work at the kernel's sampled speeds (MuJoCo, which
    applies the torque the trace logs) + transmission loss (> 0 over a jump). The joints then move at the step's mean speed, not the sampled one: that
    zero-order-hold term vanishes with the step: at most 1 % of the gross work, and its gross sum at
    least halves with the step (measured 0.50 on PAW, 0.32 on PAW-light-drive, whose light hip rotor
    makes the shaft's own mode fast against 0.5 ms)."""
    robot, result, m, fine = books
    tr = result.trace
    logged = np.hstack([tr["hip_torque_nm"] * tr["hip_shaft_rate_rad_s"], tr["wheel_torque_nm"] * tr["wheel_speed_rad_s"]])
    np.testing.assert_allclose(m.output_power_w, logged, rtol=ROUNDING, atol=ROUNDING)   # MuJoCo applied the logged torque
    rotor = float(_rotor_power_w(tr, robot).sum() * DT)
    loss = rotor - float(logged.sum() * DT)
    assert loss > 0
    assert rotor == pytest.approx(m.actuators_at_step_start + loss, rel=ROUNDING)
    assert abs(m.actuators - m.actuators_at_step_start) <= 0.01 * m.actuators_gross
    assert fine.hold_gross <= 0.6 * m.hold_gross
