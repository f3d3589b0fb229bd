"""The MJCF export: loads in plain MuJoCo, matches the internal model, stands under its own actuators."""

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from pawjump.cli import app
from pawjump.plant.drivetrain import motor_limits
from pawjump.viz.mjcf_export import HOME_KEY, NO_SOURCE, export_mjcf, robot_source_text, toml_value_sources
from pawjump.plant.model import LEGS, Obstacle, build_plant
from pawjump.robot.spec import FIELD_NAMES, default_robot


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("paw_mjcf")
    return export_mjcf(out, default_robot(), robot_toml_text=robot_source_text(None))


def _names(model, kind, count):
    return [mujoco.mj_id2name(model, kind, i) for i in range(count)]


@pytest.mark.parametrize("file_attr", ["robot_xml", "scene_xml"])
def test_exported_files_match_the_internal_model(exported, file_attr):
    internal = build_plant(default_robot()).model
    model = mujoco.MjModel.from_xml_path(str(getattr(exported, file_attr)))
    assert _names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody) == _names(internal, mujoco.mjtObj.mjOBJ_BODY, internal.nbody)
    assert _names(model, mujoco.mjtObj.mjOBJ_JOINT, model.njnt) == _names(internal, mujoco.mjtObj.mjOBJ_JOINT, internal.njnt)
    np.testing.assert_array_equal(model.jnt_type, internal.jnt_type)
    for field in ("body_mass", "body_inertia", "body_ipos", "jnt_stiffness", "dof_damping", "dof_armature",
                  "jnt_range", "body_pos"):
        np.testing.assert_allclose(getattr(model, field), getattr(internal, field), rtol=1e-5, atol=1e-9,
                                   err_msg=field)
    assert model.body_subtreemass[1] == pytest.approx(internal.body_subtreemass[1])
    assert model.body_subtreemass[1] == pytest.approx(default_robot().total_mass_kg, abs=0.005)   # + 4 x 1 g shafts


def test_actuators_carry_table_2_1_gains_and_the_motor_torque_limits(exported):
    robot = default_robot()
    limits = motor_limits(robot)
    model = mujoco.MjModel.from_xml_path(str(exported.robot_xml))
    for leg in LEGS:
        hip = model.actuator(f"hip_{leg}")
        assert hip.gainprm[0] == pytest.approx(robot.hip_kp_nm_rad)
        assert hip.biasprm[1:3] == pytest.approx([-robot.hip_kp_nm_rad, -robot.hip_kd_nm_s_rad])
        assert hip.forcerange == pytest.approx([-limits.hip_current_limited_torque_nm, limits.hip_current_limited_torque_nm], rel=1e-5)
        wheel = model.actuator(f"wheel_{leg}")
        assert wheel.gainprm[0] == pytest.approx(robot.wheel_kd_nm_s_rad)
        assert wheel.forcerange == pytest.approx([-limits.wheel_stall_torque_nm, limits.wheel_stall_torque_nm], rel=1e-5)


def _drop(scene_path, *, actuated: bool, lift_m: float = 0.03, seconds: float = 2.0):
    """Start from the home pose lifted by ``lift_m`` with relaxed springs; return (home z, z history, data)."""
    model = mujoco.MjModel.from_xml_path(str(scene_path))
    if not actuated:   # no actuators and no gearbox Coulomb loss (which alone holds the legs, as the thesis's do)
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION | mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, HOME_KEY))
    home_z = float(data.qpos[2])
    data.qpos[2] += lift_m
    for leg in LEGS:
        data.qpos[model.joint(f"spring_{leg}").qposadr[0]] = 0.0
    z = []
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)
        z.append(data.qpos[2])
    return home_z, np.array(z), data


def test_exported_robot_dropped_on_the_floor_stands_under_its_actuators(exported):
    home_z, z, data = _drop(exported.scene_xml, actuated=True)
    last_half_second = z[-int(0.5 / 0.0005):]
    assert np.all(np.abs(last_half_second - home_z) < 0.03), (home_z, last_half_second.min(), last_half_second.max())
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
    # the actuators (and gearbox friction) do the holding: without them the legs fold and the body sinks
    _, z_limp, _ = _drop(exported.scene_xml, actuated=False)
    assert z_limp[-1] < home_z - 0.1


def test_scene_has_floor_light_obstacle_and_includes_the_robot(tmp_path):
    folder = export_mjcf(tmp_path, default_robot(), robot_toml_text=robot_source_text(None),
                         obstacle=Obstacle(height_m=0.1, distance_m=1.0))
    text = folder.scene_xml.read_text()
    assert '<include file="paw.xml"/>' in text and "<light" in text
    model = mujoco.MjModel.from_xml_path(str(folder.scene_xml))
    box = model.geom("obstacle")
    assert box.size[2] == pytest.approx(0.05) and box.pos[0] - box.size[0] == pytest.approx(1.0)
    assert model.nkey == 1


def test_readme_lists_every_value_with_the_robot_files_source(exported):
    text = exported.readme.read_text()
    sources = toml_value_sources(robot_source_text(None))
    for name in FIELD_NAMES:
        if name in ("name", "provenance"):
            continue
        row = next(line for line in text.splitlines() if line.startswith(f"| `{name}` |"))
        assert row.endswith(f"| {sources[name] or NO_SOURCE} |"), row
    assert "T2.2" in text and "cal:" in text


def test_export_mjcf_command(tmp_path):
    result = CliRunner().invoke(app, ["export-mjcf", "--out", str(tmp_path / "paw"), "--obstacle-height", "0.1"])
    assert result.exit_code == 0, result.output
    assert "scene.xml" in result.stdout
    mujoco.MjModel.from_xml_path(str(tmp_path / "paw" / "scene.xml"))
    bad = CliRunner().invoke(app, ["export-mjcf", "--out", str(tmp_path / "x"), "--obstacle-height", "3"])
    assert bad.exit_code == 2 and "obstacle height_m" in bad.stderr and bad.stdout == ""


@pytest.fixture(scope="module")
def exported_dcmotor(tmp_path_factory):
    out = tmp_path_factory.mktemp("paw_mjcf_dcmotor")
    return export_mjcf(out, default_robot().replace(motor_model="mujoco"), robot_toml_text=robot_source_text(None))


def test_dcmotor_export_carries_table_2_3s_motors(exported_dcmotor):
    robot = default_robot()
    model = mujoco.MjModel.from_xml_path(str(exported_dcmotor.robot_xml))
    for leg in LEGS:
        hip, wheel = model.actuator(f"hip_{leg}"), model.actuator(f"wheel_{leg}")
        for act, r, n in ((hip, robot.hip_resistance_ohm, robot.hip_reduction),
                          (wheel, robot.wheel_resistance_ohm, robot.wheel_reduction)):
            assert act.gaintype[0] == mujoco.mjtGain.mjGAIN_DCMOTOR and act.biastype[0] == mujoco.mjtBias.mjBIAS_DCMOTOR
            assert act.gainprm[0] == pytest.approx(r) and act.gear[0] == pytest.approx(n)
            assert act.gainprm[7] == pytest.approx(robot.battery_voltage_v)   # the controller's Vmax
        assert hip.dynprm[0] == pytest.approx(robot.hip_inductance_h / robot.hip_resistance_ohm)   # L/R: current state
        assert hip.gainprm[4] * robot.hip_reduction ** 2 == pytest.approx(robot.hip_kp_nm_rad, rel=1e-5)   # joint-space Kp
        k = hip.gainprm[1]
        assert hip.forcerange[1] == pytest.approx(k * robot.hip_current_limit_a, rel=1e-5)
    assert "MuJoCo's native `dcmotor`" in exported_dcmotor.readme.read_text()


def test_dcmotor_export_dropped_on_the_floor_stands(exported_dcmotor):
    home_z, z, data = _drop(exported_dcmotor.scene_xml, actuated=True)
    last_half_second = z[-int(0.5 / 0.0005):]
    assert np.all(np.abs(last_half_second - home_z) < 0.03), (home_z, last_half_second.min(), last_half_second.max())
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]


def test_export_mjcf_command_motor_model(tmp_path):
    result = CliRunner().invoke(app, ["export-mjcf", "--out", str(tmp_path / "p"), "--motor-model", "mujoco"])
    assert result.exit_code == 0, result.output
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "p" / "scene.xml"))
    assert model.actuator("hip_fl").gaintype[0] == mujoco.mjtGain.mjGAIN_DCMOTOR
    bad = CliRunner().invoke(app, ["export-mjcf", "--out", str(tmp_path / "x"), "--motor-model", "dc"])
    assert bad.exit_code == 2 and "motor_model" in bad.stderr and bad.stdout == ""
