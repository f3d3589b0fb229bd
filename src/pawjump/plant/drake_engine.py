"""A second engine: the same robot, drivetrain and controller on Drake's MultibodyPlant (issue 20 item 2).

Drake (``pip install pawjump[drake]``, an optional extra) parses the robot's MJCF, written by MuJoCo from
the spec pawjump simulates (`pawjump.plant.model.build_spec`; the same file ``pawjump export-mjcf``
writes, without its servos, sensors and keyframe): 23 positions, 18 bodies, the masses and inertias, the
joints' damping and the travel stops' range. What the parser drops is added here:

- the rotors' reflected inertia (MuJoCo's joint ``armature``) as the rotor inertia of a ``JointActuator``
  on each hip shaft and wheel (gear ratio 1: the actuators take the joint torque the kernel computes);
- the belts (``RevoluteSpring``, K_belt, eq. 2.30; the belt damping is the joint's parsed damping) and the
  leg springs (``PrismaticSpring``, k, with the preload as its nominal position, as MuJoCo's springref);
- the gearbox's Coulomb loss (MuJoCo's ``frictionloss``, a constraint there) as a regularised Coulomb
  torque on the hip shaft, applied explicitly with the control torques (``hip_coulomb_torque``);
- the floor, a half space with Coulomb friction (static = dynamic = the robot's ``friction``), point
  contact solved by SAP (``DiscreteContactApproximation.kSap``), its stiffness and dissipation from the
  MuJoCo contact's time constant (``contact_parameters``); collisions inside the robot are filtered, as
  MuJoCo's contype/conaffinity bits do.

Differences that stay (docs/validation.md): Drake's travel stops are SAP's near-rigid limit constraints
(MuJoCo's are soft, ``leg_stop_timeconst_s``); the tyre-floor friction is SAP's Coulomb cone (MuJoCo's
contacts are frictionless and pawjump's explicit regularised tyre law, `pawjump.plant.tyre`, acts
instead; ``friction="tyre-law"`` runs that law on Drake too, a diagnostic that separates the two);
Drake's contact forces and body poses are those of the current state (MuJoCo's kernel reads the previous
step's touch sensors).

The controller is not re-implemented: each control step (the plant's own step, ``Scenario.timestep_s``)
builds MuJoCo-layout views of Drake's state (qpos, qvel, body poses, the robot's CG, touch forces) and
calls the MuJoCo kernel's own numba functions on them: the flight law (`flight_law.apply_flight_law`),
the controller, amplifiers, motors and battery (`kernel._control_step`, which calls
`pawjump.plant.drivetrain` and `pawjump.plant.control`) and the stop machine (`stoprule.stop_update`).
So the trace has the same layout (`pawjump.plant.trace`) and the same metrics and stop rules apply.
Only ``motor_model = "kernel"`` (torque motors) is supported.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from pawjump.plant.control import Profile
from pawjump.plant.flight_law import apply_flight_law
from pawjump.plant.kernel import IX, S, RunOutcome, _control_step, initial_state, plant_constants
from pawjump.plant.legs import LEGS
from pawjump.plant.model import Plant, build_spec, explicit_inertials
from pawjump.plant.stoprule import OUTCOME_NAMES, SS, initial_stop_state, never_stop, stop_update
from pawjump.plant.trace import LOG_COLUMNS
from pawjump.plant.tyre import apply_tyre_friction
from pawjump.robot.spec import RobotSpec

ENGINES: tuple[str, ...] = ("mujoco", "drake")
FRICTION_MODELS: tuple[str, ...] = ("coulomb", "tyre-law")   # Drake's tyre friction (`drake_rig`)
DRAKE_MISSING = "--engine drake needs Drake, an optional extra: pip install pawjump[drake]"
COULOMB_STABILITY = 1.2   # w_reg >= this x dt F / I: one explicit step of the loss never reverses the shaft


class EngineUnavailable(ValueError):
    """The requested engine cannot run here (Drake not installed, or a run it does not support)."""


def check_engine(engine: str, *, obstacle: object | None = None) -> str:
    """``engine`` if it is one of ENGINES and can run this run here (Drake: installed, open ground: the
    floor is the only surface its plant has); else EngineUnavailable, in one line."""
    if engine not in ENGINES:
        raise EngineUnavailable(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
    if engine == "drake":
        if not drake_available():
            raise EngineUnavailable(DRAKE_MISSING)
        if obstacle is not None:
            raise EngineUnavailable("--engine drake: runs on open ground only (no obstacle, steps or drop)")
    return engine


def drake_available() -> bool:
    """True where pydrake can be imported."""
    try:
        import pydrake.multibody.plant  # noqa: F401
    except ImportError:
        return False
    return True


def robot_mjcf(robot: RobotSpec, timestep_s: float) -> str:
    """The robot's MJCF as MuJoCo writes it from the simulated spec (`build_spec`): the robot alone (no floor,
    light, scene, actuators or sensors), every body with the explicit inertial of the compiled model (the
    XML writer keeps only explicit ones: `explicit_inertials`, as the MJCF export)."""
    spec = build_spec(robot, timestep_s=timestep_s)
    explicit_inertials(spec, spec.compile())
    for item in [*spec.worldbody.geoms, *spec.worldbody.lights, *spec.worldbody.bodies]:
        if item.name != "body":
            spec.delete(item)
    for item in [*spec.actuators, *spec.sensors]:
        spec.delete(item)
    return spec.to_xml()


def contact_parameters(robot: RobotSpec) -> tuple[float, float]:
    """(point-contact stiffness, N/m; SAP dissipation time scale, s) equivalent to MuJoCo's tyre contact.

    MuJoCo's soft contact (solref = [tc, zeta], impedance d = 0.95 once the penetration passes solimp's
    width) is a spring-damper per unit effective mass: omega = 1 / (d tc zeta), damping 2 zeta omega.
    A tyre carries about a quarter of the robot (m_eff = M / 4), so k = m_eff omega^2, and SAP's linear
    dissipation k tau_d v gives the same damping with tau_d = 2 zeta / omega."""
    d = 0.95
    omega = 1.0 / (d * robot.contact_timeconst_s * robot.contact_dampratio)
    m_eff = robot.total_mass_kg / 4.0
    return m_eff * omega ** 2, 2.0 * robot.contact_dampratio / omega


def hip_coulomb_torque(rate_rad_s: float, friction_nm: float, inertia_kg_m2: float, dt_s: float) -> float:
    """The gearbox's Coulomb loss on a hip shaft turning at ``rate_rad_s``: -F sign(w), ramped in linearly
    below w_reg = 1.2 dt F / I (an explicit step of it never reverses the shaft; MuJoCo solves the same
    loss as a frictionloss constraint)."""
    if friction_nm <= 0.0:
        return 0.0
    w_reg = max(1e-9, COULOMB_STABILITY * dt_s * friction_nm / inertia_kg_m2)
    return -friction_nm * min(max(rate_rad_s / w_reg, -1.0), 1.0)


@dataclass(frozen=True, eq=False)
class DrakeRig:
    """The Drake diagram of one robot at one step and the maps between its state and MuJoCo's layout."""

    robot: RobotSpec
    timestep_s: float
    diagram: object
    plant: object
    instance: object
    q_joint: np.ndarray      # Drake position index of each MuJoCo hinge/slide qpos address (mj_q_joint)
    mj_q_joint: np.ndarray
    v_joint: np.ndarray      # Drake velocity index of each MuJoCo dof address (mj_v_joint)
    mj_v_joint: np.ndarray
    root: object             # the chassis body
    wheels: tuple            # the wheel bodies, LEGS order
    actuated_v: np.ndarray   # Drake velocity index of each actuator's joint (actuator order: hips, wheels)


def _drake_joint_maps(plant, model: mujoco.MjModel):
    """(Drake q index, MuJoCo qpos address, Drake v index, MuJoCo dof address) of every 1-dof joint."""
    dq, mq, dv, mv = [], [], [], []
    for j in range(model.njnt):
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            continue
        joint = plant.GetJointByName(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j))
        dq.append(joint.position_start())
        mq.append(model.jnt_qposadr[j])
        dv.append(joint.velocity_start())
        mv.append(model.jnt_dofadr[j])
    return tuple(np.array(a, dtype=np.int64) for a in (dq, mq, dv, mv))


@lru_cache(maxsize=8)
def drake_rig(robot: RobotSpec, timestep_s: float, friction: str = "coulomb") -> DrakeRig:
    """Build (once per robot, step and friction model) the Drake diagram: the parsed MJCF, the force
    elements and actuators the parser drops, the floor (module docstring). ``friction``: "coulomb" (SAP's
    Coulomb friction at the tyres, the engine's own) or "tyre-law" (frictionless contacts and pawjump's
    explicit tyre law, as the MuJoCo plant: a diagnostic that isolates the friction model)."""
    if friction not in FRICTION_MODELS:
        raise EngineUnavailable(f"friction: must be one of {', '.join(FRICTION_MODELS)}, got {friction!r}")
    if robot.motor_model != "kernel":
        raise EngineUnavailable(f"--engine drake: runs motor_model = \"kernel\" (torque motors) only, "
                                f"robot {robot.name!r} has {robot.motor_model!r}")
    from pydrake.geometry import (CollisionFilterDeclaration, GeometrySet, HalfSpace, ProximityProperties,
                                  Role, RoleAssign)
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction, DiscreteContactApproximation
    from pydrake.multibody.tree import PrismaticSpring, RevoluteSpring
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, timestep_s)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.ERROR)   # the parser's warnings: the elements added below
    try:
        (instance,) = Parser(plant).AddModelsFromString(robot_mjcf(robot, timestep_s), "xml")
    finally:
        drake_log.setLevel(level)
    mj = build_spec(robot, timestep_s=timestep_s).compile()
    for leg in LEGS:
        belt = plant.GetJointByName(f"belt_{leg}")
        spring = plant.GetJointByName(f"spring_{leg}")
        plant.AddForceElement(RevoluteSpring(belt, 0.0, robot.belt_stiffness_nm_rad))
        nominal = -robot.leg_spring_preload_n / robot.leg_stiffness_n_m if robot.leg_spring_preload_n > 0 else 0.0
        plant.AddForceElement(PrismaticSpring(spring, nominal, robot.leg_stiffness_n_m))
    actuated = []
    for kind in ("hip", "wheel"):
        for leg in LEGS:
            joint = plant.GetJointByName(f"{kind}_{leg}")
            act = plant.AddJointActuator(f"{kind}_{leg}", joint)
            jid = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, f"{kind}_{leg}")
            act.set_default_rotor_inertia(float(mj.dof_armature[mj.jnt_dofadr[jid]]))
            act.set_default_gear_ratio(1.0)
            actuated.append(joint)
    stiffness, dissipation = contact_parameters(robot)
    floor = ProximityProperties()
    mu = robot.friction if friction == "coulomb" else 0.0
    floor.AddProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
    floor.AddProperty("material", "point_contact_stiffness", stiffness)
    floor.AddProperty("material", "relaxation_time", dissipation)
    floor_id = plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "floor", floor)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    robot_geoms = []
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        if gid == floor_id:
            continue
        robot_geoms.append(gid)
        props = ProximityProperties(inspector.GetProximityProperties(gid))
        for name, value in (("coulomb_friction", CoulombFriction(mu, mu)),
                            ("point_contact_stiffness", stiffness), ("relaxation_time", dissipation)):
            if props.HasProperty("material", name):
                props.UpdateProperty("material", name, value)
            else:
                props.AddProperty("material", name, value)
        scene_graph.AssignRole(plant.get_source_id(), gid, props, RoleAssign.kReplace)
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeWithin(GeometrySet(robot_geoms)))
    diagram = builder.Build()
    dq, mq, dv, mv = _drake_joint_maps(plant, mj)
    return DrakeRig(robot=robot, timestep_s=timestep_s, diagram=diagram, plant=plant, instance=instance,
                    q_joint=dq, mj_q_joint=mq, v_joint=dv, mj_v_joint=mv, root=plant.GetBodyByName("body"),
                    wheels=tuple(plant.GetBodyByName(f"wheel_{leg}") for leg in LEGS),
                    actuated_v=np.array([joint.velocity_start() for joint in actuated], dtype=np.int64))


def _to_drake(rig: DrakeRig, qpos: np.ndarray, qvel: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Drake (q, v) of a MuJoCo (qpos, qvel): the free joint's [x, quat] -> [quat, x]; MuJoCo's angular
    velocity is in the body frame, Drake's in the world frame."""
    q = np.zeros(rig.plant.num_positions())
    v = np.zeros(rig.plant.num_velocities())
    q[0:4] = qpos[3:7] / np.linalg.norm(qpos[3:7])
    q[4:7] = qpos[0:3]
    q[rig.q_joint] = qpos[rig.mj_q_joint]
    if qvel is not None:
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, q[0:4])
        v[0:3] = rot.reshape(3, 3) @ qvel[3:6]
        v[3:6] = qvel[0:3]
        v[rig.v_joint] = qvel[rig.mj_v_joint]
    return q, v


def _apply_tyre_law(rig, pc, port, xpos, cvel, com, sens, xfrc, wheel_bodies, touch, root_id, tyre) -> None:
    """pawjump's tyre law (`pawjump.plant.tyre.apply_tyre_friction`, the MuJoCo plant's) on Drake's state:
    MuJoCo-layout wheel velocities in, the forces at the wheel centres applied as external spatial forces."""
    from pydrake.common.value import AbstractValue
    from pydrake.multibody.math import SpatialForce
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce

    c = com[root_id]
    for j, body in enumerate(rig.wheels):
        velocity = rig.plant.EvalBodySpatialVelocityInWorld(pc, body)
        w, v = velocity.rotational(), velocity.translational()
        b = wheel_bodies[j]
        cvel[b, 0:3] = w
        cvel[b, 3:6] = v + np.cross(w, c - xpos[b])   # the body-fixed point at the robot's CG, as mj_comVel
    apply_tyre_friction(xpos, cvel, com, sens, xfrc, wheel_bodies, touch, root_id, tyre)
    forces = []
    for j, body in enumerate(rig.wheels):
        f = ExternallyAppliedSpatialForce()
        f.body_index = body.index()
        f.p_BoBq_B = np.zeros(3)
        row = xfrc[wheel_bodies[j]]
        f.F_Bq_W = SpatialForce(row[3:6], row[0:3])
        forces.append(f)
    port.FixValue(pc, AbstractValue.Make(forces))


def run_profile_drake(plant: Plant, profile: Profile, qpos0: np.ndarray, *, qvel0: np.ndarray | None = None,
                      stop: np.ndarray | None = None, qpos_every: int = 0, friction: str = "coulomb") -> RunOutcome:
    """`pawjump.plant.kernel.run_profile` on Drake: the closed loop of ``plant``'s robot along ``profile`` from
    the MuJoCo-layout ``qpos0`` (and ``qvel0``), with the same controller, drivetrain, flight law and stop
    machine, stepped at the plant's step; returns the same `RunOutcome` (trace layout, energy, stop reason;
    ``qpos_frames`` in MuJoCo's qpos layout). ``friction="tyre-law"``: the MuJoCo plant's explicit tyre law
    in place of SAP's Coulomb friction (`drake_rig`; a diagnostic, docs/validation.md)."""
    if not drake_available():
        raise EngineUnavailable(DRAKE_MISSING)
    model, robot = plant.model, plant.robot
    dt = float(model.opt.timestep)
    rig = drake_rig(robot, dt, friction)
    dp = rig.plant
    context = rig.diagram.CreateDefaultContext()
    pc = dp.GetMyMutableContextFromRoot(context)
    q0, v0 = _to_drake(rig, np.asarray(qpos0, dtype=float), None if qvel0 is None else np.asarray(qvel0, dtype=float))
    dp.SetPositions(pc, q0)
    dp.SetVelocities(pc, v0)
    actuation = dp.get_actuation_input_port().FixValue(pc, np.zeros(dp.num_actuators()))
    contact_port = dp.get_contact_results_output_port()

    n = len(profile.time_s)
    prof = profile.packed()
    consts, ix, tyre = (a.copy() for a in plant_constants(plant, dt))
    tyre_law = friction == "tyre-law"
    cvel = np.zeros((model.nbody, 6))
    xfrc = np.zeros((model.nbody, 6))
    force_port = dp.get_applied_spatial_force_input_port()
    wheel_bodies = np.array([int(b) for b in plant.index.wheel_body], dtype=np.int64)
    touch = np.array(ix[IX.wheel_touch_adr:IX.wheel_touch_adr + 4], dtype=np.int64)
    state = initial_state()
    log = np.empty((n, len(LOG_COLUMNS)))
    every = int(qpos_every)
    frames = np.zeros(((n + every - 1) // every if every else 1, model.nq))
    stop_consts = never_stop() if stop is None else np.ascontiguousarray(stop, dtype=np.float64)
    stop_state = initial_stop_state()
    qpos = model.qpos0.copy()
    qvel = np.zeros(model.nv)
    sens = np.zeros(max(model.nsensordata, 1))
    xpos = np.zeros((model.nbody, 3))
    xmat = np.zeros((model.nbody, 9))
    com = np.zeros((model.nbody, 3))
    ctrl = np.zeros(model.nu)
    act = np.zeros(1)
    qfrc = np.zeros(model.nv)
    u = np.zeros(dp.num_actuators())
    root_id = int(plant.index.root_body)
    wheel_ids = [int(b) for b in plant.index.wheel_body]
    world = dp.world_body().index()
    touch_of = {rig.wheels[j].index(): int(ix[IX.wheel_touch_adr + j]) for j in range(4)}
    touch_of[rig.root.index()] = int(ix[IX.body_touch_adr])
    hip_v = rig.actuated_v[:4]
    hip_act, wheel_act = ix[IX.hip_actuator:IX.hip_actuator + 4], ix[IX.wheel_actuator:IX.wheel_actuator + 4]
    armature = robot.hip_rotor_inertia_kg_m2 * robot.hip_reduction ** 2
    friction = robot.hip_gearbox_friction_nm
    diverged, reason, k = None, "cap", 0
    for k in range(n):
        q = dp.GetPositions(pc)
        v = dp.GetVelocities(pc)
        if not math.isfinite(float(q.sum() + v.sum())):   # the last step diverged: its row is the last
            diverged = f"simulation diverged (non-finite state) at t={k * dt:.4f} s"
            reason = "diverged"
            k -= 1
            break
        qpos[0:3] = q[4:7]
        qpos[3:7] = q[0:4]
        qpos[rig.mj_q_joint] = q[rig.q_joint]
        pose = dp.EvalBodyPoseInWorld(pc, rig.root)
        rot = pose.rotation().matrix()
        qvel[0:3] = v[3:6]
        qvel[3:6] = rot.T @ v[0:3]
        qvel[rig.mj_v_joint] = v[rig.v_joint]
        xpos[root_id] = pose.translation()
        xmat[root_id] = rot.ravel()
        for j, body in enumerate(rig.wheels):
            xpos[wheel_ids[j]] = dp.EvalBodyPoseInWorld(pc, body).translation()
        com[root_id] = dp.CalcCenterOfMassPositionInWorld(pc, [rig.instance])
        sens[:] = 0.0
        results = contact_port.Eval(pc)
        for i in range(results.num_point_pair_contacts()):   # every contact is with the floor (normal +z)
            info = results.point_pair_contact_info(i)
            body = info.bodyA_index()
            adr = touch_of.get(info.bodyB_index() if body == world else body)
            if adr is not None:
                sens[adr] += abs(float(info.contact_force()[2]))
        if every > 0 and k % every == 0:
            frames[k // every, :] = qpos
        apply_flight_law(k, prof, qvel, xmat, root_id, stop_consts, stop_state, dt)
        if _control_step(k, qpos, qvel, sens, xpos, xmat, com, ctrl, prof, consts, state, ix, log, act, qfrc):
            diverged = f"simulation diverged (non-finite state) at t={k * dt:.4f} s"
            reason = "diverged"
            k -= 1
            break
        code = stop_update(k, log, qvel, stop_consts, stop_state)
        if code != 0:
            stop_state[SS.outcome] = code
            reason = OUTCOME_NAMES[int(code)]
            break
        for j in range(4):
            u[j] = ctrl[hip_act[j]] + hip_coulomb_torque(float(v[hip_v[j]]), friction, armature, dt)
            u[4 + j] = ctrl[wheel_act[j]]
        if tyre_law:
            _apply_tyre_law(rig, pc, force_port, xpos, cvel, com, sens, xfrc, wheel_bodies, touch, root_id, tyre)
        actuation.GetMutableData().get_mutable_value().SetFromVector(u)
        rig.diagram.ExecuteForcedEvents(context, publish=False)
    k = max(k, 0)
    return RunOutcome(log=log[: k + 1], energy_j=float(state[S.energy]), diverged=diverged,
                      qpos_frames=frames[: k // every + 1] if every else None, stop_reason=reason)
