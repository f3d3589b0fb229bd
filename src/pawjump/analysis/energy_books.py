"""Where a jump's energy comes from and goes, from its trace (docs/capability.md, "The 212 mm step").

``jump_energy_book(result, robot)`` sums, from the end of the run-up (tau, plus any inserted rolling) to
the rear wheels' takeoff and over the four legs: the hips' and wheels' rotor work (K_t i w_motor, as in
tests/plant/test_energy_books.py), their shaft work (logged torque x shaft speed), their electrical losses,
the tyres' slip loss (wheel torque x (wheel speed - wheel-centre speed / r) while touching), the
battery's energy, the run-up's and the takeoff's kinetic energy, the body's rotation at takeoff (chassis
pitch inertia only), the CG's rise at the apex and the peak spring energy. A run-time book, not the
closed one of the tests: the kinetic energies use finite-difference CG speeds and the total model mass.

    pawjump analyze energy-books --robot paw-light-drive --preset optimized
"""

from __future__ import annotations

import numpy as np

from pawjump.plant.kernel import plant_for
from pawjump.plant.legs import FRONT, LEGS
from pawjump.parameters import ACCELERATION_TIME_S, JumpParams, preset
from pawjump.robot.spec import RobotSpec, load_robot
from pawjump.runs.jump import JumpResult, Scenario, simulate

GRAVITY_M_S2 = 9.81
TOUCH_N = 1.0   # a wheel touches the ground above this normal force (slip is booked only then)


def _work_j(power_w: np.ndarray, dt_s: float, a: int, b: int) -> float:
    """Energy (J) of a power series (n,) or (n, legs) over samples [a, b), summed over legs."""
    return float(np.sum(power_w[a:b]) * dt_s)


def jump_energy_book(result: JumpResult, robot: RobotSpec) -> dict[str, float]:
    """The energy book (J, m, m/s, rad/s, A; names carry the unit) of a jump that took off, from its trace.

    Raises ValueError when the result has no trace or no takeoff."""
    tr, m = result.trace, result.metrics
    if tr is None or m.get("takeoff_time_s") is None:
        raise ValueError("jump_energy_book: needs a result with its trace and a takeoff")
    t = tr.time_s
    dt = float(np.median(np.diff(t)))
    mass = float(plant_for(robot, dt).model.body_mass.sum())
    start = ACCELERATION_TIME_S + (m.get("rolling_s") or 0.0)
    k0, k1 = int(np.searchsorted(t, start)), int(np.searchsorted(t, m["takeoff_time_s"]))
    vx, vz = np.gradient(tr["cg_x_m"], t), np.gradient(tr["cg_z_m"], t)
    pitch_rate = np.gradient(tr["body_pitch_rad"], t)
    apex = k1 + int(np.argmax(tr["cg_z_m"][k1:]))
    hip_i, hip_w = tr["hip_current_a"], tr["hip_shaft_rate_rad_s"]
    hip_shaft = tr["hip_torque_nm"] * hip_w
    wheel_i, wheel_w = tr["wheel_current_a"], tr["wheel_speed_rad_s"]
    wheel_x = np.stack([tr[f"wheel_x_m_{leg}"] for leg in LEGS], axis=1)
    touching = tr["wheel_normal_force_n"] > TOUCH_N
    centre_w = robot.rolling_wheel_speed_rad_s(np.gradient(wheel_x, t, axis=0))
    spring = 0.5 * robot.leg_stiffness_n_m * tr["leg_compression_m"] ** 2
    battery = tr["battery_voltage_v"] * tr["battery_current_a"]
    window = slice(k0, k1)
    saturated = np.abs(tr["hip_motor_voltage_v"][window]) >= 0.98 * tr["battery_voltage_v"][window, None]
    return {
        "mass_kg": mass,
        "run_up_speed_m_s": float(vx[k0]), "run_up_kinetic_j": 0.5 * mass * float(vx[k0]) ** 2,
        "takeoff_vx_m_s": float(vx[k1]), "takeoff_vz_m_s": float(vz[k1]),
        "takeoff_kinetic_j": 0.5 * mass * float(vx[k1] ** 2 + vz[k1] ** 2),
        "takeoff_pitch_rate_rad_s": float(pitch_rate[k1]),
        "takeoff_rotation_j": 0.5 * robot.body_inertia_kg_m2[1] * float(pitch_rate[k1]) ** 2,
        "apex_cg_rise_m": float(tr["cg_z_m"][apex] - tr["cg_z_m"][0]),
        "apex_potential_j": mass * GRAVITY_M_S2 * float(tr["cg_z_m"][apex] - tr["cg_z_m"][0]),
        "hip_rotor_j": _work_j(robot.hip_torque_constant_nm_a * hip_i * hip_w * robot.hip_reduction, dt, k0, k1),
        "hip_shaft_j": _work_j(hip_shaft, dt, k0, k1),
        "hip_shaft_positive_j": _work_j(np.clip(hip_shaft, 0.0, None), dt, k0, k1),
        "hip_copper_j": _work_j(robot.hip_resistance_ohm * hip_i ** 2, dt, k0, k1),
        "wheel_rotor_j": _work_j(robot.wheel_torque_constant_nm_a * wheel_i * wheel_w * robot.wheel_reduction,
                                 dt, k0, k1),
        "wheel_shaft_j": _work_j(tr["wheel_torque_nm"] * wheel_w, dt, k0, k1),
        "wheel_electrical_loss_j": _work_j((robot.wheel_resistance_ohm + robot.wheel_amp_resistance_ohm
                                            * tr["wheel_duty"] ** 2) * wheel_i ** 2, dt, k0, k1),
        "tyre_slip_j": _work_j(np.where(touching, tr["wheel_torque_nm"] * (wheel_w - centre_w), 0.0), dt, k0, k1),
        "tyre_slip_run_up_j": _work_j(np.where(touching, tr["wheel_torque_nm"] * (wheel_w - centre_w), 0.0),
                                      dt, 0, k0),
        "battery_j": _work_j(battery, dt, k0, k1), "battery_run_up_j": _work_j(battery, dt, 0, k0),
        "spring_peak_rear_j": float(spring[:, ~FRONT].sum(axis=1).max()),
        "spring_peak_front_j": float(spring[:, FRONT].sum(axis=1).max()),
        "hip_peak_current_a": float(np.abs(hip_i).max()),
        "hip_voltage_saturated_share": float(saturated.mean()),
    }


def preset_energy_book(robot: str = "paw-light-drive", preset_name: str = "optimized",
                       values: dict[str, float] | None = None) -> dict[str, float]:
    """`jump_energy_book` of the jump preset ``preset_name`` with the jump parameters ``values`` replaced,
    simulated on ``robot`` (a bundled name or a TOML file): what `pawjump analyze energy-books` prints."""
    spec = load_robot(robot)
    params: JumpParams = preset(preset_name).replace(**(values or {}))
    return jump_energy_book(simulate(params, robot=spec, scenario=Scenario()), spec)
