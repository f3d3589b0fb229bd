"""What the step benchmarks share: the PAW-like reference model, the states of a jump's own run, and the
cost of one bare ``mj_step`` from each of them (thread CPU time, MuJoCo's rollout running the loop in C)."""

from __future__ import annotations

import time

import mujoco
import numpy as np
from mujoco import rollout

from pawjump.plant.kernel import closed_loop

PHYSICS = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
CONTROLS = int(mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED | mujoco.mjtState.mjSTATE_QFRC_APPLIED)


def reference_model(robot) -> mujoco.MjModel:
    """One free body, per leg a hip hinge, a spring slide (travel stop) and a wheel hinge with a sphere,
    on a plane; implicitfast, 0.5 ms; PAW's masses, hip positions, leg length and wheel radius."""
    half = [robot.body_length_m / 2, robot.body_front_width_m / 2, robot.body_height_m / 2]
    x, y_front, y_rear = robot.hip_separation_m / 2, robot.body_front_width_m / 2, robot.body_rear_width_m / 2
    r = robot.wheel_radius_m
    legs = ""
    for i, (hx, hy) in enumerate(((x, y_front), (x, -y_front), (-x, y_rear), (-x, -y_rear))):
        legs += f"""
      <body pos="{hx} {hy} 0">
        <joint name="hip{i}" type="hinge" axis="0 1 0" armature="0.074" damping="0.05"/>
        <inertial pos="0 0 -0.09" mass="0.9" diaginertia="0.004 0.004 0.0003"/>
        <body pos="0 0 -{robot.leg_length_m - r:.4f}">
          <joint name="spring{i}" type="slide" axis="0 0 1" stiffness="{robot.leg_stiffness_n_m}"
                 range="0 {robot.leg_travel_m}" limited="true"/>
          <inertial pos="0 0 0" mass="0.2" diaginertia="1e-4 1e-4 1e-4"/>
          <body>
            <joint name="wheel{i}" type="hinge" axis="0 1 0" armature="2e-4"/>
            <geom type="sphere" size="{r}" mass="{robot.wheel_mass_kg}"/>
          </body>
        </body>
      </body>"""
    xml = f"""
<mujoco model="reference">
  <option timestep="0.0005" integrator="implicitfast"/>
  <worldbody>
    <geom name="floor" type="plane" size="20 5 0.1"/>
    <body name="trunk" pos="0 0 {robot.leg_length_m:.4f}">
      <freejoint/>
      <geom type="box" size="{half[0]} {half[1]} {half[2]}" mass="{robot.body_mass_kg}"/>
      {legs}
    </body>
  </worldbody>
  <actuator>
    {''.join(f'<motor joint="hip{i}"/><motor joint="wheel{i}"/>' for i in range(4))}
  </actuator>
</mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def recorded_states(plant, profile, qpos0, stop) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(physics state, controls and applied forces, warm start) of every step of the closed loop's run,
    one row a step: the state and warm start before the step, the controls and tyre forces the kernel
    applied in it. The run is stepped once, one step a call, until its stop rule ends it."""
    model = plant.model
    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    loop = closed_loop(plant, profile, data, stop=stop)
    states, controls, warm = [], [], []
    for k in range(len(profile.time_s)):
        state = np.empty(mujoco.mj_stateSize(model, PHYSICS))
        mujoco.mj_getState(model, data, state, PHYSICS)
        warm.append(data.qacc_warmstart.copy())
        _, status = loop.step(k, k + 1)   # logs row k, sets the controls and the tyre forces, steps
        control = np.empty(mujoco.mj_stateSize(model, CONTROLS))
        mujoco.mj_getState(model, data, control, CONTROLS)
        states.append(state)
        controls.append(control)
        if status != 0:
            break
    return np.array(states), np.array(controls), np.array(warm)


def cpu_per_step(model, recorded, repeats: int) -> float:
    """Thread CPU seconds per mj_step from each recorded state with its controls (MuJoCo's rollout:
    the loop over states runs in C)."""
    states, controls, warm = recorded
    data = mujoco.MjData(model)
    out = np.empty((len(states), 1, mujoco.mj_stateSize(model, PHYSICS)))
    sensors = np.empty((len(states), 1, model.nsensordata))
    times = []
    for _ in range(repeats):
        t0 = time.thread_time()
        rollout.rollout(model, data, states, controls[:, None, :], control_spec=CONTROLS, nstep=1,
                        initial_warmstart=warm, state=out, sensordata=sensors)
        times.append(time.thread_time() - t0)
    return min(times) / len(states)


def from_rest_per_step(model, n: int, repeats: int) -> float:
    data = mujoco.MjData(model)
    times = []
    for _ in range(repeats):
        mujoco.mj_resetData(model, data)
        mujoco.mj_forward(model, data)
        t0 = time.thread_time()
        mujoco.mj_step(model, data, nstep=n)
        times.append(time.thread_time() - t0)
    return min(times) / n
