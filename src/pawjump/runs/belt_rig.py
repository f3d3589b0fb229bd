"""The hip belt test of thesis section 2.4.5, in simulation.

The robot lies on its belly, held down, with every leg and wheel clamped so that no external part moves:
only the four gearbox shafts (the hip hinges, carrying the rotor and gearbox inertia as armature) turn,
against the belts' spring-damper (K_belt, C_belt). The legs are commanded to stand up at a steady speed, so
the normal closed loop (hip PID -> amplifier -> RL motor, stepped by the one runner,
`pawjump.runs.runner.execute`) ramps the motors' torque and stretches the belts; at a torque threshold the motors are switched off (zero current) and the
shafts ring down. The result is the trace the thesis measured (time, motor torque, shaft angle per hip),
which ``pawjump.analysis.belt`` fits with eqs. 2.31-2.33.

Coordinates: pawjump's shaft hinge is in leg-angle coordinates (the reduction nG nT is folded into the
armature, I = J_rotor (nG nT)^2), so the shaft angle and the torque here are at the leg, as in eq. 2.30.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from pawjump.plant.control import Profile
from pawjump.plant.drivetrain import motor_limits
from pawjump.plant.legs import FRONT, LEGS
from pawjump.plant.model import DEFAULT_TIMESTEP_S, Plant, build_spec, plant_from_spec
from pawjump.robot.spec import RobotSpec
from pawjump.runs.jump import time_grid
from pawjump.runs.runner import RunOptions, RunSetup, execute
from pawjump.plant.trace import C_HIP_T, Trace

CLAMP_TIMECONST_STEPS = 2.0   # clamp constraints' solref time constant, in time steps (MuJoCo's stiffest advised)
CLAMP_IMPEDANCE = 0.999       # clamp solimp: stiff enough that a leg moves < 0.1 % of its belt's stretch


class BeltTestError(ValueError):
    """The belt test cannot run as asked (threshold out of reach, bad settings)."""


@dataclass(frozen=True)
class BeltTestParams:
    """Settings of the simulated belt test.

    ``threshold_nm`` is the motor torque at the leg at which the motors switch off; ``None`` takes
    ``threshold_fraction`` of the hip's current-limited torque (the thesis gives no number; Figure 2.7's
    ramp stays well inside the motors' range). The legs are commanded from the belly pose (legs parallel to
    the ground, as the stand-up starts) towards vertical at ``ramp_rate_rad_s``. ``gearbox_loss`` keeps the
    robot's gearbox Coulomb and viscous loss on the shafts (as in the thesis's test on the real robot, whose
    eq. 2.33 then lumps it into C_belt); False tests the belt alone.
    """

    threshold_nm: float | None = None
    threshold_fraction: float = 0.4
    ramp_rate_rad_s: float = 0.5
    ring_down_s: float = 0.6
    timestep_s: float = DEFAULT_TIMESTEP_S
    front_start_rad: float = -math.pi / 2
    rear_start_rad: float = math.pi / 2
    gearbox_loss: bool = True

    def __post_init__(self) -> None:
        if self.threshold_nm is not None and not (0.0 < self.threshold_nm < 1e4):
            raise BeltTestError(f"threshold_nm: must be in (0, 1e4) N m, got {self.threshold_nm}")
        if not (0.0 < self.threshold_fraction <= 1.0):
            raise BeltTestError(f"threshold_fraction: must be in (0, 1], got {self.threshold_fraction}")
        if not (0.01 <= self.ramp_rate_rad_s <= 20.0):
            raise BeltTestError(f"ramp_rate_rad_s: must be in [0.01, 20] rad/s, got {self.ramp_rate_rad_s}")
        if not (0.05 <= self.ring_down_s <= 10.0):
            raise BeltTestError(f"ring_down_s: must be in [0.05, 10] s, got {self.ring_down_s}")
        for name in ("front_start_rad", "rear_start_rad"):
            if not (0.1 <= abs(getattr(self, name)) <= math.pi):
                raise BeltTestError(f"{name}: its size must be in [0.1, pi] rad (the legs stand up towards 0), "
                                    f"got {getattr(self, name)}")

    def start_angles_rad(self) -> np.ndarray:
        return np.where(FRONT, self.front_start_rad, self.rear_start_rad)


@dataclass(frozen=True)
class BeltTestTrace:
    """What the test records, per hip (columns in LEGS order).

    ``shaft_angle_rad`` is the gearbox shaft angle at the leg relative to its unstretched angle;
    ``torque_nm`` the motor torque at the leg (alpha_Hip K_T i). ``leg_motion_rad`` is the largest motion of
    a clamped leg (a check on the clamps; it should be negligible against the stretch).
    """

    time_s: np.ndarray
    torque_nm: np.ndarray
    shaft_angle_rad: np.ndarray
    switch_off_s: float
    threshold_nm: float
    leg_motion_rad: float
    robot: RobotSpec = field(repr=False)


def _clamp(spec: mujoco.MjSpec, joint: str, value: float, slope: float = 0.0, other: str = "",
           timestep_s: float = DEFAULT_TIMESTEP_S) -> None:
    """Equality: joint = value + slope * other (MuJoCo's joint polynomial about qpos0 = 0)."""
    eq = spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=joint, name2=other, objtype=mujoco.mjtObj.mjOBJ_JOINT)
    eq.data[:5] = [value, slope, 0.0, 0.0, 0.0]
    eq.solref = [CLAMP_TIMECONST_STEPS * timestep_s, 1.0]
    eq.solimp = [CLAMP_IMPEDANCE, CLAMP_IMPEDANCE, 0.001, 0.5, 2.0]


def clamped_plant(robot: RobotSpec, params: BeltTestParams) -> Plant:
    """The robot held down on its belly: the body fixed to the world, each leg held at its start angle
    (leg angle = shaft + belt stretch), each spring and wheel locked; contacts off (nothing touches)."""
    spec = build_spec(robot, timestep_s=params.timestep_s)
    spec.delete(spec.joint("root"))
    body = spec.body("body")
    body.pos = [0.0, 0.0, robot.body_height_m / 2.0]
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    for leg, start in zip(LEGS, params.start_angles_rad()):
        _clamp(spec, f"belt_{leg}", float(start), -1.0, f"hip_{leg}", params.timestep_s)
        _clamp(spec, f"spring_{leg}", 0.0, timestep_s=params.timestep_s)
        _clamp(spec, f"wheel_{leg}", 0.0, timestep_s=params.timestep_s)
    return plant_from_spec(robot, spec)


def _motors_off(robot: RobotSpec) -> RobotSpec:
    """The same robot with the hip controller's output at zero: the amplifier then holds zero current."""
    return robot.replace(hip_kp_nm_rad=0.0, hip_kd_nm_s_rad=0.0, hip_ki_nm_rad_s=0.0)


def stand_up_ramp(params: BeltTestParams, time_s: np.ndarray) -> Profile:
    """Desired leg angles from the belly pose towards vertical at a steady speed; wheel amplifiers off."""
    start = params.start_angles_rad()
    direction = -np.sign(start)
    travel = np.minimum(params.ramp_rate_rad_s * time_s[:, None], np.abs(start)[None, :])
    moving = params.ramp_rate_rad_s * time_s[:, None] < np.abs(start)[None, :]
    zeros = np.zeros((len(time_s), 4))
    return Profile(time_s=time_s, hip_angle_rad=start + direction * travel,
                   hip_rate_rad_s=np.where(moving, direction * params.ramp_rate_rad_s, 0.0),
                   wheel_angle_rad=zeros, wheel_speed_rad_s=zeros.copy(), wheel_enabled=zeros.copy(),
                   wheel_reanchor=zeros.copy())


def _hold(time_s: np.ndarray, angles_rad: np.ndarray) -> Profile:
    zeros = np.zeros((len(time_s), 4))
    return Profile(time_s=time_s, hip_angle_rad=np.broadcast_to(angles_rad, zeros.shape).copy(),
                   hip_rate_rad_s=zeros, wheel_angle_rad=zeros.copy(), wheel_speed_rad_s=zeros.copy(),
                   wheel_enabled=zeros.copy(), wheel_reanchor=zeros.copy())


def run_belt_test(robot: RobotSpec, params: BeltTestParams | None = None) -> BeltTestTrace:
    """Stretch the belts with the motors, switch the motors off at the threshold, record the ring-down.

    The ring-down starts from the pose the motors were switched off in, at rest: the stretch is
    quasi-static (the shaft creeps at the ramp rate times Kp / (Kp + K_belt)), and the peak ratio of eq. 2.32
    does not depend on how a linear free oscillation starts. Raises BeltTestError when the commanded
    stand-up never reaches the threshold torque.
    """
    p = params or BeltTestParams()
    if not p.gearbox_loss:
        robot = robot.replace(hip_gearbox_friction_nm=0.0, hip_gearbox_damping_nm_s_rad=0.0)
    threshold = p.threshold_nm if p.threshold_nm is not None else (
        p.threshold_fraction * motor_limits(robot).hip_current_limited_torque_nm)
    plant = clamped_plant(robot, p)
    start = p.start_angles_rad()
    ramp_s = float(np.abs(start).max()) / p.ramp_rate_rad_s + 0.5
    ramp_t = time_grid(ramp_s, p.timestep_s)

    def reached(log: np.ndarray, k: int) -> bool:
        return bool(np.abs(log[k, C_HIP_T:C_HIP_T + 4]).max() >= threshold)

    qpos0 = plant.model.qpos0.copy()
    qpos0[plant.index.shaft_qpos] = start
    ramp = execute(RunSetup(plant, stand_up_ramp(p, ramp_t), qpos0, should_stop=reached, check_every_steps=1),
                   RunOptions(record_every_steps=1))   # the last frame is the ring-down's start
    if ramp.diverged:
        raise BeltTestError(f"belt test: the stretch phase {ramp.diverged}")
    ramp_trace = Trace(ramp.log)
    peak = float(np.abs(ramp_trace["hip_torque_nm"]).max())
    if peak < threshold:
        raise BeltTestError(f"belt test: the hip torque peaked at {peak:.2f} N m, below the switch-off threshold "
                            f"{threshold:.2f} N m")
    off_t = time_grid(p.ring_down_s, p.timestep_s)
    off_plant = Plant(robot=_motors_off(robot), model=plant.model, index=plant.index)
    ring = execute(RunSetup(off_plant, _hold(off_t, start), ramp.qpos_frames[-1]))
    if ring.diverged:
        raise BeltTestError(f"belt test: the ring-down {ring.diverged}")
    ring_trace = Trace(ring.log)
    # the ramp's last row is the state the motors were switched off in: the ring-down's first row repeats it
    stretch = slice(0, len(ramp_trace.time_s) - 1)
    switch_off_s = float(ramp_trace.time_s[-1])
    time_s = np.concatenate([ramp_trace.time_s[stretch], switch_off_s + ring_trace.time_s])

    def joined(column: str) -> np.ndarray:
        return np.vstack([ramp_trace[column][stretch], ring_trace[column]])

    leg = joined("hip_angle_rad") - start
    return BeltTestTrace(time_s=time_s, torque_nm=joined("hip_torque_nm"), shaft_angle_rad=joined("shaft_angle_rad") - start,
                         switch_off_s=switch_off_s, threshold_nm=float(threshold), leg_motion_rad=float(np.abs(leg).max()),
                         robot=robot)
