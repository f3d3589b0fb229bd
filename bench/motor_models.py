"""The two motor models (RobotSpec.motor_model "kernel" and "mujoco") on the same jumps, and mujoco.rollout.

    .venv/bin/python bench/motor_models.py [--quick]
Prints, for paw-light-drive's manual and optimized presets and the default PAW: jump_height_m,
step_clearance_m and the peak rear wheel speed of both models at several steps (0.125 ms is the
reference), the RMS difference of the hip current, wheel speed and hip angle traces between the models,
the cost of one jump of each (mean and best of 5, with the load average: a shared machine's numbers are
noisy), and mujoco.rollout replaying recorded jumps open loop against the numba closed loop on the same
steps. ``--quick`` runs the 0.5 ms step only and fewer timings.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from pawjump.plant.kernel import closed_loop
from pawjump.parameters import PRESETS
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import Scenario, jump_setup, simulate

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine  # noqa: E402

JUMPS = (("paw-light-drive", "manual"), ("paw-light-drive", "optimized"), ("paw", "manual"), ("paw", "optimized"))
MODELS = ("kernel", "mujoco")
TRACES = ("hip_current_a", "wheel_speed_rad_s", "hip_angle_rad")
REPLAY_INPUTS = int(mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED
                    | mujoco.mjtState.mjSTATE_XFRC_APPLIED)
FULL = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)


def _run(robot: str, preset: str, model: str, dt_s: float, keep_trace: bool = True):
    return simulate(PRESETS[preset], robot=robot, scenario=Scenario(timestep_s=dt_s, motor_model=model),
                    keep_trace=keep_trace)


def _mm(value) -> str:
    return "  null" if value is None else f"{value * 1e3:6.1f}"


def outcomes(steps_ms: tuple[float, ...]) -> None:
    print("\n## jump outcome by motor model and step (mm; peak rear wheel speed rad/s)")
    print("robot            preset     dt ms  model   height  step_clr  rear_peak")
    for robot, preset in JUMPS:
        for dt_ms in steps_ms:
            for model in MODELS:
                r = _run(robot, preset, model, dt_ms * 1e-3, keep_trace=False)
                m = r.metrics
                print(f"{robot:16s} {preset:9s} {dt_ms:6.3f}  {model:6s} {_mm(r.jump_height_m)}  "
                      f"{_mm(m.get('step_clearance_m'))}    {m['max_rear_wheel_speed_rad_s']:6.1f}"
                      f"{'  FAILED ' + str(r.failure_reason) if r.failed else ''}", flush=True)


def trace_differences(dt_s: float) -> None:
    print(f"\n## RMS difference kernel - mujoco over the common run, dt {dt_s * 1e3:.3f} ms (RMS of the kernel's trace)")
    for robot, preset in JUMPS:
        a, b = (_run(robot, preset, model, dt_s).trace for model in MODELS)
        n = min(len(a.time_s), len(b.time_s))
        cells = []
        for col in TRACES:
            x, y = a[col][:n], b[col][:n]
            cells.append(f"{col} {np.sqrt(np.mean((x - y) ** 2)):.3g} ({np.sqrt(np.mean(x ** 2)):.3g})")
        print(f"{robot:16s} {preset:9s} " + ", ".join(cells), flush=True)


def costs(repeats: int) -> None:
    print(f"\n## cost of one jump (ms of one core; mean / best of {repeats}; early stop as in simulate)")
    for robot, preset in JUMPS[:2]:
        for model, dt_s in (("kernel", 5e-4), ("mujoco", 5e-4), ("mujoco", 1e-3)):
            _run(robot, preset, model, dt_s, keep_trace=False)   # warm: numba, model build
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                r = _run(robot, preset, model, dt_s, keep_trace=False)
                times.append(time.perf_counter() - t0)
            steps = r.metrics["simulated_time_s"] / dt_s
            print(f"{robot:16s} {preset:9s} {model:6s} dt {dt_s * 1e3:.2f} ms: {np.mean(times) * 1e3:6.1f} / "
                  f"{np.min(times) * 1e3:6.1f} ms, {np.min(times) / steps * 1e6:5.1f} us/step "
                  f"({steps:.0f} steps)", flush=True)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


def record(robot: str, preset: str, n_steps: int):
    """One closed-loop jump of the mujoco motor model: the plant, its initial full physics state, the
    (n_steps, ...) inputs MuJoCo saw (ctrl = voltages, qfrc_applied = transmission loss, xfrc_applied =
    the tyre law) and the states after each step."""
    spec = load_robot(robot).replace(motor_model="mujoco")
    plant, profile, qpos0 = jump_setup(PRESETS[preset], spec, Scenario())
    model = plant.model
    data = mujoco.MjData(model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    x0 = np.zeros(mujoco.mj_stateSize(model, FULL))
    mujoco.mj_getState(model, data, x0, FULL)
    loop = closed_loop(plant, profile, data)
    inputs = np.zeros((n_steps, mujoco.mj_stateSize(model, REPLAY_INPUTS)))
    states = np.zeros((n_steps, x0.size))
    for k in range(n_steps):
        loop.step(k, k + 1)
        mujoco.mj_getState(model, data, inputs[k], REPLAY_INPUTS)
        mujoco.mj_getState(model, data, states[k], FULL)
    return plant, profile, qpos0, x0, inputs, states


def rollout_against_loop(n_jumps: int, n_steps: int) -> None:
    print(f"\n## mujoco.rollout (open-loop replay of recorded inputs) against the numba closed loop, "
          f"{n_jumps} jumps x {n_steps} steps, paw-light-drive optimized, mujoco motor model")
    plant, profile, qpos0, x0, inputs, states = record("paw-light-drive", "optimized", n_steps)
    model = plant.model
    replayed, _ = rollout.rollout(model, mujoco.MjData(model), x0, inputs[None], control_spec=REPLAY_INPUTS)
    print(f"replay of one recorded jump: max |state difference| {np.max(np.abs(replayed[0] - states)):.3g}")
    x0s, us = np.tile(x0, (n_jumps, 1)), np.tile(inputs, (n_jumps, 1, 1))
    for nthread in (1, 2):
        datas = [mujoco.MjData(model) for _ in range(nthread)]
        with rollout.Rollout(nthread=nthread) as pool:
            pool.rollout(model, datas, x0s[:2], us[:2], control_spec=REPLAY_INPUTS)
            t0 = time.perf_counter()
            pool.rollout(model, datas, x0s, us, control_spec=REPLAY_INPUTS)
            t = time.perf_counter() - t0
        print(f"rollout nthread={nthread}: {t:.3f} s, {t / n_jumps / n_steps * 1e6:.1f} us/step")

    def loop_once(_):
        data = mujoco.MjData(model)
        data.qpos[:] = qpos0
        mujoco.mj_forward(model, data)
        closed_loop(plant, profile, data).step(0, n_steps)

    for workers in (1, 2):
        loop_once(0)
        t0 = time.perf_counter()
        with ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(loop_once, range(n_jumps)))
        t = time.perf_counter() - t0
        print(f"numba closed loop, {workers} thread(s): {t:.3f} s, {t / n_jumps / n_steps * 1e6:.1f} us/step")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")


def main() -> None:
    quick = "--quick" in sys.argv
    print(f"machine: {machine()}, mujoco {mujoco.__version__}")
    outcomes((0.5,) if quick else (0.125, 0.25, 0.5, 0.75, 1.0))
    trace_differences(5e-4)
    if not quick:
        trace_differences(1.25e-4)
    costs(3 if quick else 5)
    rollout_against_loop(8 if quick else 32, 3000)


if __name__ == "__main__":
    main()
