"""Export a robot as a MuJoCo Menagerie-style folder: ``paw.xml``, ``scene.xml``, ``README.md``.

The robot file is written by MuJoCo itself (``MjSpec.to_xml``) from the same spec pawjump simulates
(`pawjump.plant.model.build_spec`), with three changes that make it stand on its own:

- every body gets an explicit ``<inertial>`` copied from the compiled model (mass, centre of mass,
  principal axes and moments), because MuJoCo's XML writer drops inertials the spec left implicit and
  a massless moving body is then rejected on reload;
- the hip and wheel drives, which pawjump computes outside MuJoCo (PID -> amplifier -> motor), become
  MuJoCo actuators: position servos on the hips with Table 2.1's hip gains, velocity servos on the
  wheels with Table 2.1's wheel derivative gain, each force-limited by the motor model's torque limit
  (current-limited hip torque, wheel stall torque, `pawjump.plant.drivetrain.motor_limits`); with
  ``motor_model = "mujoco"`` they are MuJoCo's dcmotors instead, driven by their on-board PID;
- a ``home`` keyframe: legs vertical, springs pre-compressed by their static load.

``scene.xml`` holds the floor (same friction and contact softness as the simulation's floor), a light,
an optional obstacle, and ``<include file="paw.xml"/>``; ``python -m mujoco.viewer --mjcf scene.xml``
opens it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from xml.sax.saxutils import quoteattr

import mujoco
import numpy as np

from pawjump.files import write_text
from pawjump.plant.drivetrain import MotorLimits, motor_limits
from pawjump.plant.legs import LEGS
from pawjump.plant.model import Obstacle, build_plant, build_spec, explicit_inertials, static_crouch_pose
from pawjump.robot.spec import RobotSpec

ROBOT_FILE = "paw.xml"
SCENE_FILE = "scene.xml"
README_FILE = "README.md"
HOME_KEY = "home"
_WORLD_GEOMS = ("floor", "obstacle")
NO_SOURCE = "(no source given in the robot file)"


@dataclass(frozen=True)
class ExportedFolder:
    """Paths of the files `export_mjcf` wrote."""

    robot_xml: Path
    scene_xml: Path
    readme: Path

    @property
    def files(self) -> tuple[Path, Path, Path]:
        return (self.robot_xml, self.scene_xml, self.readme)


def _mujoco_actuators(spec: mujoco.MjSpec, robot: RobotSpec, limits: MotorLimits) -> None:
    """Hip position servos and wheel velocity servos in place of the torque motors pawjump drives."""
    hip_limit = limits.hip_current_limited_torque_nm
    wheel_limit = limits.wheel_stall_torque_nm
    for act in spec.actuators:
        if act.name.startswith("hip_"):
            act.set_to_position(kp=robot.hip_kp_nm_rad, kv=robot.hip_kd_nm_s_rad)
            limit = hip_limit
        else:
            act.set_to_velocity(kv=robot.wheel_kd_nm_s_rad)
            limit = wheel_limit
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-limit, limit]


SERVO_INPUTS = int(mujoco.mjtCtrlInput.mjINPUT_POS | mujoco.mjtCtrlInput.mjINPUT_VEL)


def _dcmotor_actuators(spec: mujoco.MjSpec, robot: RobotSpec) -> None:
    """For ``motor_model = "mujoco"``: MuJoCo's dcmotors (Table 2.3's K_T, K_w, R, the hip's L as a current
    state, gear = the reduction) commanded by their on-board PID in place of pawjump's amplifiers.

    The controller works on the actuator's length, the motor shaft angle (n x the joint angle), in motor
    torque: Table 2.1's joint-space gains divided by n^2 give the same joint torque per joint error, the
    hip's integral limit (rad s at the leg) times n bounds the integral; it drives V = R/K tau + K w
    clamped to the battery's V_bf, the hip current is limited to Table 2.3's 20 A."""
    for act in spec.actuators:
        if act.name.startswith("hip_"):
            n = robot.hip_reduction
            act.set_to_dcmotor(
                motorconst=[robot.hip_torque_constant_nm_a, robot.hip_speed_constant_v_s_rad],
                resistance=robot.hip_resistance_ohm, inductance=[robot.hip_inductance_h, 0.0],
                saturation=[0.0, robot.hip_current_limit_a, 0.0],
                controller=[robot.hip_kp_nm_rad / n ** 2, robot.hip_ki_nm_rad_s / n ** 2, robot.hip_kd_nm_s_rad / n ** 2,
                            0.0, robot.hip_integral_limit_rad_s * n, robot.battery_voltage_v],
                ctrlspec=SERVO_INPUTS)
        else:
            n = robot.wheel_reduction
            act.set_to_dcmotor(
                motorconst=[robot.wheel_torque_constant_nm_a, robot.wheel_speed_constant_v_s_rad],
                resistance=robot.wheel_resistance_ohm,
                controller=[0.0, 0.0, robot.wheel_kd_nm_s_rad / n ** 2, 0.0, 0.0, robot.battery_voltage_v],
                ctrlspec=int(mujoco.mjtCtrlInput.mjINPUT_VEL))
        act.gear = [n, 0, 0, 0, 0, 0]


def export_controls(robot: RobotSpec) -> int:
    """Length of the exported model's ctrl: one per torque servo; pos + vel per hip dcmotor, vel per wheel."""
    return (3 if robot.motor_model == "mujoco" else 2) * len(LEGS)


def _delete_world_geoms(spec: mujoco.MjSpec) -> None:
    for geom in list(spec.worldbody.geoms):
        if geom.name in _WORLD_GEOMS:
            spec.delete(geom)
    for light in list(spec.worldbody.lights):
        spec.delete(light)


def robot_spec_for_export(robot: RobotSpec) -> mujoco.MjSpec:
    """The robot alone (no floor, light or obstacle) with explicit inertials, MuJoCo actuators (torque
    servos, or dcmotors with their on-board PID for ``motor_model = "mujoco"``) and a ``home`` keyframe;
    compiles on its own and round-trips through ``to_xml``."""
    plant = build_plant(robot)
    spec = build_spec(robot)
    explicit_inertials(spec, plant.model)
    if robot.motor_model == "mujoco":
        _dcmotor_actuators(spec, robot)
    else:
        _mujoco_actuators(spec, robot, motor_limits(robot))
    _delete_world_geoms(spec)
    home = static_crouch_pose(plant, np.zeros(len(LEGS)))
    spec.add_key(name=HOME_KEY, qpos=home.tolist(), ctrl=[0.0] * export_controls(robot))
    return spec


def _floor_attrs(robot: RobotSpec) -> dict[str, str]:
    """Contact attributes of the simulation's floor, read from the spec pawjump simulates."""
    floor = next(g for g in build_spec(robot).worldbody.geoms if g.name == "floor")
    fmt = lambda values: " ".join(f"{v:.6g}" for v in values)   # noqa: E731 - tiny local helper
    return {"contype": str(floor.contype), "conaffinity": str(floor.conaffinity),
            "friction": fmt(floor.friction), "solref": fmt(floor.solref)}


def scene_xml(robot: RobotSpec, obstacle: Obstacle | None = None) -> str:
    """scene.xml text: checker floor, light, skybox, optional obstacle, ``<include file="paw.xml"/>``."""
    f = _floor_attrs(robot)
    contact = f'contype="{f["contype"]}" conaffinity="{f["conaffinity"]}" friction="{f["friction"]}" solref="{f["solref"]}"'
    obstacle_geom = ""
    if obstacle is not None:
        half = (obstacle.depth_m / 2, 1.5, obstacle.height_m / 2)
        obstacle_geom = (f'\n    <geom name="obstacle" type="box" size="{half[0]:.6g} {half[1]:.6g} {half[2]:.6g}" '
                         f'pos="{obstacle.distance_m + half[0]:.6g} 0 {half[2]:.6g}" {contact} material="step"/>')
    return f"""<mujoco model={quoteattr(f"{robot.name} scene")}>
  <include file="{ROBOT_FILE}"/>

  <statistic center="0.3 0 0.15" extent="1.2"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="120" elevation="-20"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
      markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
    <material name="step" rgba="0.45 0.5 0.6 1"/>
  </asset>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" {contact} material="groundplane"/>{obstacle_geom}
  </worldbody>
</mujoco>
"""


_TOML_LINE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.+?)\s*(?:#\s*(.*))?$")


def toml_value_sources(toml_text: str) -> dict[str, str]:
    """``{field: comment}`` from a robot TOML's ``name = value  # source`` lines (empty if no comment)."""
    out = {}
    for line in toml_text.splitlines():
        m = _TOML_LINE.match(line)
        if m and not m.group(2).startswith("#"):
            out[m.group(1)] = (m.group(3) or "").strip()
    return out


def _actuator_section(robot: RobotSpec, limits: MotorLimits) -> str:
    """The README's actuator section for the robot's motor model."""
    if robot.motor_model == "mujoco":
        return _dcmotor_section(robot)
    return f"""## Actuators (MuJoCo's own servos, not pawjump's drivetrain)
pawjump computes each motor's torque outside MuJoCo, through a PID, the amplifier and an RL motor model
with the shared battery (thesis section 2.4). The export gives MuJoCo servos with the same gains and
torque limits instead:

| actuator | type | gains | force limit |
|---|---|---|---|
| `hip_*` | position, on `hip_*` | kp = {robot.hip_kp_nm_rad:g} N m/rad, kv = {robot.hip_kd_nm_s_rad:g} N m s/rad (Table 2.1 hip Kp, Kd) | +-{limits.hip_current_limited_torque_nm:.4g} N m: current-limited hip torque alpha_Hip K_t i_max = {robot.hip_alpha:.4g} x {robot.hip_torque_constant_nm_a:g} x {robot.hip_current_limit_a:g} A |
| `wheel_*` | velocity, on `wheel_*` | kv = {robot.wheel_kd_nm_s_rad:g} N m s/rad (Table 2.1 wheel Kd) | +-{limits.wheel_stall_torque_nm:.4g} N m: wheel stall torque at duty 1 and {robot.battery_voltage_v:g} V through the amplifier |

What the servos leave out: the hip PID's integral term (Ki = {robot.hip_ki_nm_rad_s:g}), the wheel PID's
angle term (Kp = {robot.wheel_kp_nm_rad:g}; pawjump tracks the integrated wheel angle), back-emf and the
battery sag, so the servos are stronger at speed than the real drives. Use pawjump for jumps; use this
export to look at, drive and reuse the robot.
"""


def _dcmotor_section(robot: RobotSpec) -> str:
    n_hip, n_wheel = robot.hip_reduction, robot.wheel_reduction
    return f"""## Actuators (MuJoCo's native `dcmotor`, `motor_model = "mujoco"`)
The hip and wheel motors are MuJoCo dcmotors with Table 2.3's constants (MuJoCo uses one motor constant
K = sqrt(K_T K_w) for torque and back-emf), the gear ratio as the actuator's gear, and the back-emf as
damping the implicit integrator sees. pawjump drives them through its amplifier models (the hip's PI
current loop with v_set, the wheel's duty factor and 0.45 ohm, the shared battery, the transmission
efficiency); the export drives them with each dcmotor's on-board PID instead:

| actuator | ctrl | motor | controller (motor shaft, motor torque) |
|---|---|---|---|
| `hip_*` | position and velocity setpoints of the motor shaft: leg angle (rad) x {n_hip:.5g}, leg rate x {n_hip:.5g} | R = {robot.hip_resistance_ohm:g} ohm, K_T = {robot.hip_torque_constant_nm_a:g} N m/A, K_w = {robot.hip_speed_constant_v_s_rad:g} V s/rad, L = {robot.hip_inductance_h:g} H (current as activation), current limit {robot.hip_current_limit_a:g} A, gear {n_hip:.5g} | Table 2.1's Kp {robot.hip_kp_nm_rad:g}, Ki {robot.hip_ki_nm_rad_s:g}, Kd {robot.hip_kd_nm_s_rad:g} / gear^2, integral limit {robot.hip_integral_limit_rad_s:g} rad s x gear, Vmax = V_bf {robot.battery_voltage_v:g} V |
| `wheel_*` | velocity setpoint of the motor shaft: wheel speed (rad/s) x {n_wheel:.5g} | R = {robot.wheel_resistance_ohm:g} ohm, K_T = {robot.wheel_torque_constant_nm_a:g} N m/A, K_w = {robot.wheel_speed_constant_v_s_rad:g} V s/rad, gear {n_wheel:.5g} | Table 2.1's Kd {robot.wheel_kd_nm_s_rad:g} / gear^2, Vmax = V_bf {robot.battery_voltage_v:g} V |

What the export leaves out: the amplifiers' own dynamics (the on-board PID commands V = R/K tau + K w, an
ideal current drive), the battery sag, the wheel PID's angle term, the wheel amplifier's resistance and the
gearbox efficiencies (a dcmotor has none). Use pawjump for jumps; use this export to look at, drive and
reuse the robot.
"""


def readme_text(robot: RobotSpec, toml_text: str, limits: MotorLimits, obstacle: Obstacle | None) -> str:
    """README.md: how the files were made and the provenance of every value."""
    from pawjump import __version__   # lazy: pawjump/__init__ is the package root

    sources = toml_value_sources(toml_text)
    rows = []
    for f in fields(robot):
        if f.name in ("name", "provenance"):
            continue
        value = getattr(robot, f.name)
        text = (", ".join(f"{v:g}" for v in value) if isinstance(value, tuple)
                else value if isinstance(value, str) else f"{value:g}")
        rows.append(f"| `{f.name}` | {text} | {f.metadata['unit']} | {sources.get(f.name, '') or NO_SOURCE} |")
    obstacle_line = ("none" if obstacle is None else
                     f"a {obstacle.height_m * 1000:.0f} mm step, near edge {obstacle.distance_m:g} m ahead of the "
                     f"start, {obstacle.depth_m:g} m deep")
    table = "\n".join(rows)
    return f"""# {robot.name} (MJCF, exported by pawjump {__version__})

{robot.provenance}

- `{ROBOT_FILE}`: the robot, written by MuJoCo's `MjSpec.to_xml` from the spec pawjump simulates
  (`pawjump.plant.model.build_spec`). Frame: x forward, y left, z up; hip angles rotate about +y, positive
  sweeps the leg back.
- `{SCENE_FILE}`: checker floor (same friction and contact softness as pawjump's floor), light,
  obstacle: {obstacle_line}; includes `{ROBOT_FILE}`.
- Open it: `python -m mujoco.viewer --mjcf={SCENE_FILE}` (keyframe `{HOME_KEY}`: legs vertical, springs
  at their static compression).

## Kinematic tree, per leg (`fl`, `fr`, `rl`, `rr`)
`body` (free joint `root`) -> `shaft_*` (hinge `hip_*`: gearbox output; motor rotor reflected as
armature) -> `leg_*` (hinge `belt_*`: the belt's compliance, K_belt/C_belt as joint stiffness and
damping, eq. 2.30) -> `lower_*` (slide `spring_*`: positive = compression, stiffness k, range
[0, travel]) -> `wheel_*` (hinge `wheel_*`, sphere tyre `tyre_*`). Sites `touch_*` carry the touch
sensors pawjump reads for contact.

## Inertials
Every body carries an explicit `<inertial>` copied from pawjump's compiled model (mass, centre of mass,
principal moments and axes), so the export has exactly the masses and inertias pawjump simulates.

{_actuator_section(robot, limits)}
## Every value and its source
Sources as written in the robot file (T2.x = thesis tables; phys = physical argument; cal = calibration,
see pawjump's docs/robot.md and docs/calibration.md).

| field | value | unit | source |
|---|---|---|---|
{table}
"""


def robot_source_text(path: str | Path | None) -> str:
    """The robot TOML's text (its comments carry each value's source); ``None``: the bundled PAW."""
    if path is None:
        return resources.files("pawjump.robots").joinpath("paw.toml").read_text()
    return Path(path).read_text()


def export_mjcf(out_dir: str | Path, robot: RobotSpec, *, robot_toml_text: str,
                obstacle: Obstacle | None = None) -> ExportedFolder:
    """Write paw.xml, scene.xml and README.md into ``out_dir`` (created if missing). Every text is built
    first, then each file is written to a temporary file beside it and renamed into place: a failure
    (a full disk, a kill) leaves the old file or none, never a truncated one."""
    if str(out_dir).strip() == "":
        raise ValueError("--out: an empty folder name; give the folder to write into (e.g. --out paw_mjcf)")
    out = Path(out_dir)
    spec = robot_spec_for_export(robot)
    folder = ExportedFolder(out / ROBOT_FILE, out / SCENE_FILE, out / README_FILE)
    texts = (spec.to_xml(), scene_xml(robot, obstacle), readme_text(robot, robot_toml_text, motor_limits(robot), obstacle))
    out.mkdir(parents=True, exist_ok=True)
    for path, text in zip(folder.files, texts):
        write_text(path, text)
    return folder
