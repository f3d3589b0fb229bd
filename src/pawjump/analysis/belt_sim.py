"""The belt identification run on a robot: the simulated test of section 2.4.5 fitted hip by hip."""

from __future__ import annotations

from pawjump.analysis.belt import BeltFitError, BeltIdentification, damping_ratio, fit_belt_trace
from pawjump.runs.belt_rig import BeltTestParams, run_belt_test
from pawjump.plant.legs import LEGS
from pawjump.plant.model import build_plant
from pawjump.robot.spec import RobotSpec
from pawjump.plant.derived import belt_inertia_kg_m2


def robot_belt(robot: RobotSpec) -> dict[str, float]:
    """The belt the robot declares, and the zeta that its K, C and I_belt give (eq. 2.33)."""
    i_belt = belt_inertia_kg_m2(build_plant(robot))
    return {"k_belt_nm_rad": robot.belt_stiffness_nm_rad, "c_belt_nm_s_rad": robot.belt_damping_nm_s_rad,
            "i_belt_kg_m2": i_belt,
            "zeta": damping_ratio(robot.belt_stiffness_nm_rad, robot.belt_damping_nm_s_rad, i_belt)}


def identify_belt_in_simulation(robot: RobotSpec, params: BeltTestParams | None = None) -> BeltIdentification:
    """Run the clamped stretch-and-release test on ``robot`` and fit every hip (eqs. 2.31-2.33).

    Raises BeltFitError (with the robot's own zeta in the message) when a hip shows no second peak.
    """
    declared = robot_belt(robot)
    trace = run_belt_test(robot, params)
    fits = []
    for j, leg in enumerate(LEGS):
        try:
            fits.append(fit_belt_trace(trace.time_s, trace.torque_nm[:, j], trace.shaft_angle_rad[:, j],
                                       declared["i_belt_kg_m2"]))
        except BeltFitError as exc:
            raise BeltFitError(f"hip {leg}: {exc}; this robot's K = {declared['k_belt_nm_rad']:.4g} N m/rad, "
                               f"C = {declared['c_belt_nm_s_rad']:.4g} N m s/rad and I_belt = "
                               f"{declared['i_belt_kg_m2']:.3g} kg m^2 give zeta = {declared['zeta']:.3g}") from None
    return BeltIdentification(fits=tuple(fits), hips=LEGS, source="simulation", time_s=trace.time_s,
                              torque_nm=trace.torque_nm, shaft_angle_rad=trace.shaft_angle_rad, robot_belt=declared,
                              threshold_nm=trace.threshold_nm, clamped_leg_motion_rad=trace.leg_motion_rad)
