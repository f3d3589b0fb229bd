"""Plant: build the MuJoCo model of a wheeled-leg quadruped from a RobotSpec.

Per leg: body -> gearbox shaft (hip hinge, motor rotor reflected as armature, gearbox Coulomb and
viscous loss as the joint's frictionloss and damping) -> leg (belt hinge,
K_belt/C_belt as joint stiffness and damping, eq. 2.30; the integrator treats only the damping
implicitly, the stiffness is explicit) -> spring carriage (slide joint,
positive = compression, stiffness k, range [0, travel]) -> wheel (hinge, sphere tyre).
World frame: x forward, y left, z up; hip angles are rotations about +y, positive sweeps the leg back.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import mujoco
import numpy as np

from pawjump.plant.legs import FRONT, LEGS
from pawjump.robot.spec import RobotSpec, RobotSpecError
from pawjump.plant.scene import Scene, add_scene, as_scene

DEFAULT_TIMESTEP_S = 0.0005

_FLOOR_BITS = 1
_WHEEL_BITS = 2
_BODY_BITS = 4


@dataclass(frozen=True)
class Obstacle:
    """A step in the robot's path: a box of ``height_m`` whose near face is ``distance_m`` ahead of the
    robot's starting body centre, ``depth_m`` long (the robot lands on top of it)."""

    height_m: float
    distance_m: float
    depth_m: float = 3.0

    def __post_init__(self) -> None:
        if not (0.0 < self.height_m <= 1.0):
            raise ValueError(f"obstacle height_m: must be in (0, 1] m, got {self.height_m}")
        if not (0.3 <= self.distance_m <= 50.0):
            raise ValueError(f"obstacle distance_m: must be in [0.3, 50] m (clear of the robot), got {self.distance_m}")
        if not (0.1 <= self.depth_m <= 20.0):
            raise ValueError(f"obstacle depth_m: must be in [0.1, 20] m, got {self.depth_m}")


@dataclass(frozen=True, eq=False)
class PlantIndex:
    """Addresses into MjData arrays, ordered as LEGS."""

    shaft_qpos: np.ndarray
    shaft_dof: np.ndarray
    belt_qpos: np.ndarray
    belt_dof: np.ndarray
    spring_qpos: np.ndarray
    spring_dof: np.ndarray
    wheel_qpos: np.ndarray
    wheel_dof: np.ndarray
    hip_actuator: np.ndarray
    wheel_actuator: np.ndarray
    hip_current_act: np.ndarray   # MjData.act address of each hip dcmotor's winding current (-1: torque motors)
    wheel_body: np.ndarray
    wheel_touch_adr: np.ndarray
    body_touch_adr: int
    root_body: int


@dataclass(frozen=True, eq=False)
class Plant:
    """A compiled MuJoCo model of ``robot`` with the addresses the controller reads (``index``)."""

    robot: RobotSpec
    model: mujoco.MjModel
    index: PlantIndex


def hip_positions_m(robot: RobotSpec) -> np.ndarray:
    """(4, 3) hip axis positions in the body frame, ordered as LEGS."""
    half_l = robot.hip_separation_m / 2.0
    yf = robot.body_front_width_m / 2.0 + robot.leg_lateral_offset_m
    yr = robot.body_rear_width_m / 2.0 + robot.leg_lateral_offset_m
    z = robot.hip_height_above_body_centre_m
    return np.array([[half_l, yf, z], [half_l, -yf, z], [-half_l, yr, z], [-half_l, -yr, z]])


def wheel_centre_depth_m(robot: RobotSpec) -> float:
    """Distance from hip axis to wheel centre with the leg fully extended."""
    return robot.leg_length_m - robot.wheel_radius_m


def wheel_axle_inertia_kg_m2(robot: RobotSpec) -> float:
    """Inertia about the wheel axle: the tyre (a solid sphere of the wheel mass) plus the reflected rotor."""
    return 0.4 * robot.wheel_mass_kg * robot.wheel_radius_m ** 2 + robot.wheel_rotor_inertia_kg_m2 * robot.wheel_reduction ** 2


def _add_leg(spec: mujoco.MjSpec, body, name: str, hip_pos: np.ndarray, robot: RobotSpec) -> None:
    hinge = mujoco.mjtJoint.mjJNT_HINGE
    depth = wheel_centre_depth_m(robot)
    leg_rest = robot.leg_mass_kg - robot.wheel_mass_kg
    upper_mass = robot.leg_upper_mass_fraction * robot.leg_mass_kg
    lower_mass = max(leg_rest - upper_mass, 1e-3)

    # ipos must be set with an explicit mass: MuJoCo 4.0.1 compiles an unset ipos at the body's pos (again)
    shaft = body.add_body(name=f"shaft_{name}", pos=hip_pos.tolist(), ipos=[0, 0, 0], mass=1e-3,
                          inertia=[1e-6, 1e-6, 1e-6])
    shaft.add_joint(name=f"hip_{name}", type=hinge, axis=[0, 1, 0],
                    armature=robot.hip_rotor_inertia_kg_m2 * robot.hip_reduction ** 2,
                    frictionloss=robot.hip_gearbox_friction_nm, damping=robot.hip_gearbox_damping_nm_s_rad)

    leg = shaft.add_body(name=f"leg_{name}", pos=[0, 0, 0])
    belt = leg.add_joint(name=f"belt_{name}", type=hinge, axis=[0, 1, 0],
                         damping=robot.belt_damping_nm_s_rad)
    belt.stiffness = [robot.belt_stiffness_nm_rad, 0.0, 0.0]
    upper_len = depth * 0.6
    leg.add_geom(name=f"upper_{name}", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[0.012, 0, 0],
                 fromto=[0, 0, 0, 0, 0, -upper_len], mass=upper_mass, contype=0, conaffinity=0,
                 rgba=[0.3, 0.3, 0.35, 1])

    lower = leg.add_body(name=f"lower_{name}", pos=[0, 0, -depth])
    spring = lower.add_joint(name=f"spring_{name}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
                             damping=robot.leg_damping_n_s_m, limited=True,
                             range=[0.0, robot.leg_travel_m])
    spring.stiffness = [robot.leg_stiffness_n_m, 0.0, 0.0]
    spring.solref_limit = [robot.leg_stop_timeconst_s, 1.0]   # the travel stops (0.02 s: MuJoCo's default)
    if robot.leg_spring_preload_n > 0.0:   # spring reference beyond the stop: F = F0 + k q pushes the carriage out
        spring.springref = -robot.leg_spring_preload_n / robot.leg_stiffness_n_m
    lower.add_geom(name=f"lowerleg_{name}", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[0.009, 0, 0],
                   fromto=[0, 0, 0, 0, 0, depth * 0.5], mass=lower_mass, contype=0, conaffinity=0,
                   rgba=[0.6, 0.6, 0.65, 1])

    wheel = lower.add_body(name=f"wheel_{name}", pos=[0, 0, 0])
    wheel.add_joint(name=f"wheel_{name}", type=hinge, axis=[0, 1, 0],
                    armature=robot.wheel_rotor_inertia_kg_m2 * robot.wheel_reduction ** 2)
    r = robot.wheel_radius_m
    wheel.add_geom(name=f"tyre_{name}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r, 0, 0],
                   mass=robot.wheel_mass_kg, contype=_WHEEL_BITS, conaffinity=_FLOOR_BITS, condim=1,
                   friction=[robot.friction, 0.005, 0.0001],
                   solref=[robot.contact_timeconst_s, robot.contact_dampratio], rgba=[0.1, 0.1, 0.1, 1])
    wheel.add_site(name=f"touch_{name}", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r * 1.1, 0, 0],
                   rgba=[0, 0, 0, 0])


def set_hip_drive(act, robot: RobotSpec) -> None:
    """The hip actuator: a torque motor (ctrl = joint torque, N m) for ``motor_model = "kernel"``; for
    "mujoco" MuJoCo's dcmotor (Table 2.3's K_T, K_w, R and L, the winding current as its activation
    state; ctrl = terminal voltage, V; gear = nG nT), so the back-emf is damping the integrator sees."""
    if robot.motor_model == "kernel":
        act.set_to_motor()
        return
    act.set_to_dcmotor(motorconst=[robot.hip_torque_constant_nm_a, robot.hip_speed_constant_v_s_rad],
                       resistance=robot.hip_resistance_ohm, inductance=[robot.hip_inductance_h, 0.0])
    act.gear = [robot.hip_reduction, 0, 0, 0, 0, 0]


def set_wheel_drive(act, robot: RobotSpec) -> None:
    """The wheel actuator: a torque motor for "kernel"; for "mujoco" a dcmotor without electrical state
    (the thesis neglects the wheel winding's inductance, eq. 2.27) with the motor's own K_T, K_w and R
    (the amplifier's duty-dependent resistance stays in the kernel), gear = the wheel reduction."""
    if robot.motor_model == "kernel":
        act.set_to_motor()
        return
    act.set_to_dcmotor(motorconst=[robot.wheel_torque_constant_nm_a, robot.wheel_speed_constant_v_s_rad],
                       resistance=robot.wheel_resistance_ohm)
    act.gear = [robot.wheel_reduction, 0, 0, 0, 0, 0]


def integrator_for(robot: RobotSpec) -> int:
    """MuJoCo's Euler for the kernel's torque motors, implicitfast for MuJoCo's dcmotors.

    With torque motors the only velocity-dependent forces MuJoCo sees are the joints' dampers, and its
    Euler integrator already treats joint damping implicitly: implicitfast factors the same matrix
    (M + h D) and gives bit-identical runs (tests/plant/test_integrator.py), at the extra cost of
    assembling the velocity derivatives (about 0.5 us of a 17-19 us step, bench/step_cost.py). A dcmotor's
    back-emf is an actuator damping only implicitfast integrates implicitly."""
    if robot.motor_model == "kernel":
        return int(mujoco.mjtIntegrator.mjINT_EULER)
    return int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)


def build_spec(robot: RobotSpec, *, timestep_s: float = DEFAULT_TIMESTEP_S,
               obstacle: Obstacle | Scene | None = None) -> mujoco.MjSpec:
    """The editable MuJoCo spec: floor, light, optional obstacle, the robot (module docstring) with torque
    actuators ``hip_*``/``wheel_*`` that the controller drives, and touch sensors on wheels and body.

    Args:
        robot: The robot description.
        timestep_s: Integration step, s (`integrator_for`'s integrator, pyramidal friction cones).
        obstacle: A step to place ahead of the robot, a `pawjump.plant.scene.Scene`, or None for open ground.
    """
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.option.timestep = timestep_s
    spec.option.integrator = integrator_for(robot)
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20, 5, 0.1], condim=1,
                            contype=_FLOOR_BITS, conaffinity=_WHEEL_BITS | _BODY_BITS,
                            friction=[robot.friction, 0.005, 0.0001],
                            solref=[robot.contact_timeconst_s, robot.contact_dampratio], rgba=[0.8, 0.8, 0.75, 1])
    spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1])
    add_scene(spec, as_scene(obstacle), robot)

    body = spec.worldbody.add_body(name="body", pos=[0, 0, robot.leg_length_m])
    body.add_freejoint(name="root")
    body.explicitinertial = True
    # ipos must be set: left unset, MuJoCo 4.0.1 puts the CoM at pos above the chassis centre
    body.ipos = [robot.body_com_forward_m, 0.0, robot.body_com_height_m]
    body.mass = robot.body_mass_kg
    body.inertia = list(robot.body_inertia_kg_m2)
    width = 0.5 * (robot.body_front_width_m + robot.body_rear_width_m)
    size = [robot.body_length_m / 2, width / 2, robot.body_height_m / 2]
    body.add_geom(name="chassis", type=mujoco.mjtGeom.mjGEOM_BOX, size=size, mass=0.0,
                  contype=_BODY_BITS, conaffinity=_FLOOR_BITS, rgba=[0.75, 0.2, 0.15, 1])
    body.add_site(name="touch_body", type=mujoco.mjtGeom.mjGEOM_BOX, size=[s * 1.02 for s in size],
                  rgba=[0, 0, 0, 0])
    for name, hip in zip(LEGS, hip_positions_m(robot)):
        _add_leg(spec, body, name, hip, robot)

    for name in LEGS:
        act = spec.add_actuator(name=f"hip_{name}", target=f"hip_{name}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        set_hip_drive(act, robot)
    for name in LEGS:
        act = spec.add_actuator(name=f"wheel_{name}", target=f"wheel_{name}", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        set_wheel_drive(act, robot)
    for name in [*LEGS, "body"]:
        spec.add_sensor(name=f"touch_{name}", type=mujoco.mjtSensor.mjSENS_TOUCH,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"touch_{name}")
    return spec


def _current_act(model: mujoco.MjModel, actuators: np.ndarray) -> np.ndarray:
    """The act address of each actuator's last activation (a dcmotor's current), -1 where it has none."""
    return np.array([model.actuator_actadr[a] + model.actuator_actnum[a] - 1 if model.actuator_actnum[a] else -1
                     for a in actuators], dtype=np.int64)


def _index(model: mujoco.MjModel) -> PlantIndex:
    def jnt(prefix: str, field: str) -> np.ndarray:
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{prefix}_{n}") for n in LEGS]
        return np.array([getattr(model, field)[i] for i in ids], dtype=np.int64)

    def obj(kind, names) -> np.ndarray:
        return np.array([mujoco.mj_name2id(model, kind, n) for n in names], dtype=np.int64)

    sensors = obj(mujoco.mjtObj.mjOBJ_SENSOR, [f"touch_{n}" for n in LEGS])
    body_sensor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, "touch_body")
    return PlantIndex(
        shaft_qpos=jnt("hip", "jnt_qposadr"), shaft_dof=jnt("hip", "jnt_dofadr"),
        belt_qpos=jnt("belt", "jnt_qposadr"), belt_dof=jnt("belt", "jnt_dofadr"),
        spring_qpos=jnt("spring", "jnt_qposadr"), spring_dof=jnt("spring", "jnt_dofadr"),
        wheel_qpos=jnt("wheel", "jnt_qposadr"), wheel_dof=jnt("wheel", "jnt_dofadr"),
        hip_actuator=obj(mujoco.mjtObj.mjOBJ_ACTUATOR, [f"hip_{n}" for n in LEGS]),
        wheel_actuator=obj(mujoco.mjtObj.mjOBJ_ACTUATOR, [f"wheel_{n}" for n in LEGS]),
        hip_current_act=_current_act(model, obj(mujoco.mjtObj.mjOBJ_ACTUATOR, [f"hip_{n}" for n in LEGS])),
        wheel_body=obj(mujoco.mjtObj.mjOBJ_BODY, [f"wheel_{n}" for n in LEGS]),
        wheel_touch_adr=np.array([model.sensor_adr[s] for s in sensors], dtype=np.int64),
        body_touch_adr=int(model.sensor_adr[body_sensor]),
        root_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "body"),
    )


# Every MuJoCo warning means the step's result cannot be trusted: the bad-state ones (MuJoCo then resets
# the data to the model's default pose, which reads as a flip or a jump), a full contact or constraint
# buffer (contacts dropped), a bad control or a non-positive inertia.
MUJOCO_WARNINGS: dict[str, str] = {
    "mjWARN_BADQPOS": "bad position (qpos non-finite or huge; MuJoCo reset the state)",
    "mjWARN_BADQVEL": "bad velocity (qvel non-finite or huge; MuJoCo reset the state)",
    "mjWARN_BADQACC": "bad acceleration (qacc non-finite or huge; MuJoCo reset the state)",
    "mjWARN_BADCTRL": "bad control (ctrl non-finite or huge)",
    "mjWARN_CONTACTFULL": "contact buffer full (contacts dropped)",
    "mjWARN_CNSTRFULL": "constraint buffer full (constraints dropped)",
    "mjWARN_INERTIA": "non-positive-definite inertia",
}


def mujoco_warning(data: mujoco.MjData) -> str | None:
    """The first MuJoCo warning raised in ``data`` (as a phrase), or None: any of them is a divergence."""
    for name, phrase in MUJOCO_WARNINGS.items():
        if data.warning[getattr(mujoco.mjtWarning, name)].number > 0:
            return f"{phrase}, {name}"
    return None


def build_plant(robot: RobotSpec, *, timestep_s: float = DEFAULT_TIMESTEP_S,
                obstacle: Obstacle | Scene | None = None) -> Plant:
    """Compile `build_spec` once and index it by name."""
    try:
        model = build_spec(robot, timestep_s=timestep_s, obstacle=obstacle).compile()
    except ValueError as exc:   # MuJoCo's compiler refuses the values (e.g. an impossible inertia)
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotSpecError(f"robot {robot.name!r}: MuJoCo cannot build a model from it: "
                             f"{message.removeprefix('Error: ')}") from exc
    return Plant(robot=robot, model=model, index=_index(model))


def crouch_pose(plant: Plant, hip_angles_rad: np.ndarray, compression_m: np.ndarray | None = None) -> np.ndarray:
    """qpos with the given hip angles and leg compressions, all four wheels touching a flat floor."""
    robot, model, idx = plant.robot, plant.model, plant.index
    hips = hip_positions_m(robot)
    compression = np.zeros(4) if compression_m is None else np.asarray(compression_m, dtype=float)
    depth = wheel_centre_depth_m(robot) - compression
    # wheel centres in the body frame (x, z)
    xw = hips[:, 0] - depth * np.sin(hip_angles_rad)
    zw = hips[:, 2] - depth * np.cos(hip_angles_rad)
    xf, zf = xw[FRONT].mean(), zw[FRONT].mean()
    xr, zr = xw[~FRONT].mean(), zw[~FRONT].mean()
    pitch = np.arctan2(zf - zr, xf - xr)   # rotation about +y (positive: nose down)
    height = robot.wheel_radius_m + xf * np.sin(pitch) - zf * np.cos(pitch)
    qpos = model.qpos0.copy()
    qpos[2] = height
    qpos[3:7] = [np.cos(pitch / 2), 0.0, np.sin(pitch / 2), 0.0]
    qpos[idx.shaft_qpos] = hip_angles_rad
    qpos[idx.spring_qpos] = compression
    return qpos


_SCRATCH = threading.local()


def _scratch_data(model: mujoco.MjModel) -> mujoco.MjData:
    """One MjData of ``model`` per thread for kinematics-only work (mj_kinematics and mj_comPos read
    nothing but qpos and the model, so a reused one gives the same numbers; allocating one costs ~0.6 ms,
    held under the GIL)."""
    entry = getattr(_SCRATCH, "entry", None)
    if entry is None or entry[0] is not model:
        entry = _SCRATCH.entry = (model, mujoco.MjData(model))
    return entry[1]


def static_crouch_pose(plant: Plant, hip_angles_rad: np.ndarray) -> np.ndarray:
    """Crouch pose with each spring pre-compressed by its static share of the weight (rigid-body statics).

    Starting near equilibrium keeps the settling transient small; the controller holds the rest.
    """
    robot, model = plant.robot, plant.model
    data = _scratch_data(model)
    qpos = crouch_pose(plant, hip_angles_rad)
    for _ in range(3):
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        x_wheel = data.xpos[plant.index.wheel_body, 0]
        x_cg = data.subtree_com[plant.index.root_body, 0]
        xf, xr = x_wheel[FRONT].mean(), x_wheel[~FRONT].mean()
        weight = robot.total_mass_kg * -model.opt.gravity[2]
        front_share = np.clip((x_cg - xr) / (xf - xr), 0.0, 1.0)
        load = np.where(FRONT, front_share, 1.0 - front_share) * weight / 2.0
        w, _, y, _ = qpos[3:7]
        pitch = 2.0 * np.arctan2(y, w)
        axis_tilt = hip_angles_rad + pitch
        axial = load * np.cos(axis_tilt) - robot.leg_spring_preload_n
        compression = np.clip(axial / robot.leg_stiffness_n_m, 0.0, robot.leg_travel_m)
        qpos = crouch_pose(plant, hip_angles_rad, compression)
    return qpos


def plant_from_spec(robot: RobotSpec, spec: mujoco.MjSpec) -> Plant:
    """Compile a (possibly edited) spec of ``robot`` into an indexed Plant; variants such as the clamped belt
    test edit the spec that ``build_spec`` returns and compile it here."""
    model = spec.compile()
    return Plant(robot=robot, model=model, index=_index(model))


def explicit_inertials(spec: mujoco.MjSpec, model: mujoco.MjModel) -> None:
    """Give every moving body of ``spec`` the inertial ``model`` compiled for it (the XML writer keeps only
    explicit inertials: the MJCF export and the Drake engine write the robot as simulated)."""
    for body in spec.bodies:
        if body.name == "world":
            continue
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body.name)
        body.explicitinertial = True
        body.mass = float(model.body_mass[i])
        body.ipos = model.body_ipos[i].tolist()
        body.iquat = model.body_iquat[i].tolist()
        body.inertia = model.body_inertia[i].tolist()
        body.fullinertia = [np.nan] * 6
