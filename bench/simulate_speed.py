"""Co-simulation speed: closed-loop step cost against a bare mj_step, one jump, a batch of 30 jumps.

    .venv/bin/python bench/simulate_speed.py
Prints its figures and the machine it ran on. Targets (issue 2): closed loop within 1.3x of bare
mj_step; one 1.2 s jump under 40 ms of one core; a batch of 30 jumps using both cores.
"""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco

from pawjump.parameters import PRESETS, random_params
from pawjump.plant.kernel import run_profile
from pawjump.runs.jump import Scenario, jump_setup, simulate, simulate_many
from pawjump.robot.spec import default_robot

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import best_of, machine  # noqa: E402



def main() -> None:
    print(f"machine: {machine()}, mujoco {mujoco.__version__}")
    robot, scenario = default_robot(), Scenario(stop_after_landing_s=10.0)
    params = PRESETS["optimized"]
    plant, profile, qpos0 = jump_setup(params, robot, scenario)
    n = len(profile.time_s)
    simulate(params)   # warm up numba and caches

    data = mujoco.MjData(plant.model)

    def bare():
        data.qpos[:] = qpos0
        data.qvel[:] = 0
        mujoco.mj_forward(plant.model, data)
        for _ in range(n):
            mujoco.mj_step(plant.model, data)

    t_bare = best_of(bare)
    t_loop = best_of(lambda: run_profile(plant, profile, qpos0))
    print(f"steps per 1.2 s jump: {n} at dt = {scenario.timestep_s * 1e3:.2f} ms")
    print(f"bare mj_step:            {t_bare / n * 1e6:7.2f} us/step")
    print(f"closed loop (ctrl+step): {t_loop / n * 1e6:7.2f} us/step  ratio {t_loop / t_bare:.2f}x (target <= 1.3x)")
    t_jump = best_of(lambda: simulate(params, scenario=scenario, keep_trace=False))
    print(f"one 1.2 s jump incl. metrics: {t_jump * 1e3:.1f} ms (target < 40 ms)")
    t_default = best_of(lambda: simulate(params, keep_trace=False))
    print(f"one jump with early stop after landing (default): {t_default * 1e3:.1f} ms")

    sets = random_params(30, seed=0)
    t1 = best_of(lambda: simulate_many(sets, workers=1), repeats=2)
    t2 = best_of(lambda: simulate_many(sets, workers=2), repeats=2)
    print(f"batch of 30 jumps: 1 worker {t1:.2f} s, 2 workers {t2:.2f} s (speed-up {t1 / t2:.2f}x, "
          f"includes process start-up)")


if __name__ == "__main__":
    main()
