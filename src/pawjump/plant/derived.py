"""Quantities that follow from a robot spec, read from its compiled MuJoCo model and the drivetrain's own
functions, so they stay true when the model changes: the hip shaft's inertia, the unsprung (carriage)
mass, the tyre friction MuJoCo uses, the motor limits and the belt's damping ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from pawjump.plant.drivetrain import motor_limits
from pawjump.plant.model import Plant, build_plant
from pawjump.robot.spec import RobotSpec

ABOVE_ZERO = (0.0, math.inf)


@dataclass(frozen=True)
class DerivedValue:
    """One derived quantity with its unit, documented range (low exclusive, high inclusive) and meaning."""

    value: float
    unit: str
    low: float
    high: float
    description: str

    def as_dict(self) -> dict:
        return {"value": self.value, "unit": self.unit, "range": [self.low, self.high if math.isfinite(self.high) else None],
                "description": self.description}


def _inertia_about_joint(model: mujoco.MjModel, joint: int) -> float:
    """Rotational inertia of the joint's own body (not its children) about the hinge axis, kg m^2."""
    body = model.jnt_bodyid[joint]
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[body])
    rot = rot.reshape(3, 3)
    axis = model.jnt_axis[joint] / np.linalg.norm(model.jnt_axis[joint])
    local_axis = rot.T @ axis
    about_com = float(local_axis @ (model.body_inertia[body] * local_axis))
    offset = model.body_ipos[body] - model.jnt_pos[joint]
    radial = offset - (offset @ axis) * axis
    return about_com + float(model.body_mass[body] * radial @ radial)


def reflected_hip_inertia_kg_m2(plant: Plant) -> float:
    """Rotor and gearbox inertia reflected to the leg: the hip hinge's armature, J (nG nT)^2 (mean of the legs)."""
    return float(np.mean(plant.model.dof_armature[plant.index.shaft_dof]))


def belt_inertia_kg_m2(plant: Plant) -> float:
    """I_belt of eq. 2.33: everything that turns with the gearbox shaft against the belt when the leg is
    clamped, in leg-angle coordinates: the armature plus the shaft body's own inertia about the hinge."""
    own = [_inertia_about_joint(plant.model, plant.model.dof_jntid[d]) for d in plant.index.shaft_dof]
    return reflected_hip_inertia_kg_m2(plant) + float(np.mean(own))


def unsprung_mass_per_leg_kg(plant: Plant) -> float:
    """Mass below the spring slide joint (carriage, wheel motor, wheel): the subtree it moves (mean of the legs)."""
    bodies = plant.model.dof_bodyid[plant.index.spring_dof]
    return float(np.mean(plant.model.body_subtreemass[bodies]))


def tyre_friction(plant: Plant) -> float:
    """Sliding friction of a tyre on the floor as MuJoCo combines it (the larger of the two geoms')."""
    model = plant.model
    tyres = [g for g in range(model.ngeom) if model.geom_bodyid[g] in set(plant.index.wheel_body) and model.geom_contype[g]]
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    tyre = float(np.mean(model.geom_friction[tyres, 0]))
    return max(tyre, float(model.geom_friction[floor, 0])) if floor >= 0 else tyre


def derived_values(robot: RobotSpec) -> dict[str, DerivedValue]:
    """The derived quantities of ``robot`` (motor values at its nominal battery, speeds and torques at the leg)."""
    plant = build_plant(robot)
    limits = motor_limits(robot)
    i_belt = belt_inertia_kg_m2(plant)
    zeta = robot.belt_damping_nm_s_rad / (2.0 * math.sqrt(robot.belt_stiffness_nm_rad * i_belt))
    omega_n = math.sqrt(robot.belt_stiffness_nm_rad / i_belt)
    return {
        "reflected_hip_inertia_kg_m2": DerivedValue(reflected_hip_inertia_kg_m2(plant), "kg m^2", *ABOVE_ZERO,
                                                    "rotor + gearbox reflected to the leg: the hip hinge's armature"),
        "belt_inertia_kg_m2": DerivedValue(i_belt, "kg m^2", *ABOVE_ZERO,
                                           "I_belt (eq. 2.33): armature + the shaft body, about the hip axis"),
        "belt_zeta": DerivedValue(zeta, "-", *ABOVE_ZERO,
                                  "belt damping ratio C / (2 sqrt(K I_belt)); above 1: overdamped, no ring-down"),
        "belt_natural_frequency_hz": DerivedValue(omega_n / (2 * math.pi), "Hz", *ABOVE_ZERO,
                                                  "sqrt(K / I_belt) / 2 pi of the clamped shaft"),
        "unsprung_mass_per_leg_kg": DerivedValue(unsprung_mass_per_leg_kg(plant), "kg", 0.0, robot.leg_mass_kg,
                                                 "mass below the spring slide joint, from the compiled model"),
        "friction": DerivedValue(tyre_friction(plant), "-", *ABOVE_ZERO, "tyre/floor sliding friction MuJoCo uses"),
        "total_mass_kg": DerivedValue(float(plant.model.body_mass.sum()), "kg", *ABOVE_ZERO,
                                      "sum of the compiled model's body masses"),
        "hip_alpha": DerivedValue(robot.hip_alpha, "-", *ABOVE_ZERO, "nG etaG nT etaT (eq. 2.8)"),
        "wheel_alpha": DerivedValue(robot.wheel_alpha, "-", *ABOVE_ZERO, "wheel nG etaG nT etaT (eq. 2.11)"),
        "hip_no_load_speed_rad_s": DerivedValue(limits.hip_no_load_speed_rad_s, "rad/s", *ABOVE_ZERO,
                                                "V_bf / K_w / (nG nT), at the leg"),
        "hip_stall_torque_nm": DerivedValue(limits.hip_stall_torque_nm, "N m", *ABOVE_ZERO,
                                            "alpha_Hip K_T V_bf / R at the leg (no current limit)"),
        "hip_current_limited_torque_nm": DerivedValue(limits.hip_current_limited_torque_nm, "N m", *ABOVE_ZERO,
                                                      "alpha_Hip K_T i_limit at the leg"),
        "wheel_no_load_speed_rad_s": DerivedValue(limits.wheel_no_load_speed_rad_s, "rad/s", *ABOVE_ZERO,
                                                  "V_bf / K_w / (nG nT), at the wheel"),
        "wheel_stall_torque_nm": DerivedValue(limits.wheel_stall_torque_nm, "N m", *ABOVE_ZERO,
                                              "duty 1 through the wheel amplifier, at the wheel"),
    }
