"""The jump model's step against a PAW-like reference model, microsecond by microsecond (issue 25 item 3).

    python bench/step_cost.py [--repeats N]

Prints, measured in the same run and on the same states (thread CPU time, the least of N repeats):
- the reference model's bare ``mj_step``: one free body, 8 hinges (hip, wheel), 4 slides (the leg springs),
  4 spheres on a plane, implicitfast at 0.5 ms, PAW's masses and geometry (``reference_model``);
- the jump model's bare ``mj_step`` on the states of its own manual-preset run (every step's full
  integration state recorded by the closed loop and set again before each timed step: the contacts,
  stops and friction rows are the jump's);
- the jump model with one of its features taken out at a time (the gearbox friction rows, the travel
  stops, the touch sensors, the belt hinges; and the other integrator: the model is built with Euler
  for torque motors, so that row shows what implicitfast would add), each a difference against the
  whole model on the same states;
- the closed loop's own cost on top of ``mj_step`` (the numba controller, drivetrain, stop rule, tyre law
  and the ``mj_comVel`` the tyre law needs), per step;
- MuJoCo's own stage timers (``mjData.timer``, with ``mjcb_time`` set to a Python clock) for both models
  from rest: where inside ``mj_step`` the difference lies. The Python clock adds about 0.5 us to every
  timed stage, so read these as shares, not as costs.

No figure here is asserted anywhere; docs/benchmarks.md quotes one run of it.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import machine  # noqa: E402
from _states import PHYSICS, cpu_per_step, from_rest_per_step, recorded_states, reference_model  # noqa: E402

from pawjump.parameters import PRESETS  # noqa: E402
from pawjump.plant.kernel import run_profile  # noqa: E402
from pawjump.plant.model import build_spec  # noqa: E402
from pawjump.robot.spec import default_robot  # noqa: E402
from pawjump.runs import jump as S  # noqa: E402



STAGES = ("POSITION", "POS_KINEMATICS", "POS_INERTIA", "POS_COLLISION", "POS_MAKE", "POS_PROJECT", "VELOCITY",
          "ACTUATION", "CONSTRAINT", "ADVANCE", "STEP")


def stage_timers(model, n: int) -> dict[str, float]:
    """us per step of each of MuJoCo's timed stages over n steps from rest (mjcb_time: a Python clock)."""
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    mujoco.set_mjcb_time(lambda: time.perf_counter() * 1e6)
    try:
        mujoco.mj_step(model, data, nstep=n)
    finally:
        mujoco.set_mjcb_time(None)
    timers = {}
    for stage in STAGES:
        t = data.timer[int(getattr(mujoco.mjtTimer, f"mjTIMER_{stage}"))]
        timers[stage] = t.duration / max(t.number, 1)
    return timers


def without_belts(robot) -> mujoco.MjModel:
    spec = build_spec(robot)
    for joint in list(spec.joints):
        if joint.name.startswith("belt_"):
            spec.delete(joint)
    return spec.compile()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    print(machine())
    robot = default_robot()
    params = PRESETS["manual"]
    scenario = S.Scenario()
    plant, profile, qpos0 = S.jump_setup(params, S.robot_for_scenario(robot, scenario), scenario)
    stop = S.jump_stop_rule(params, scenario)
    states = recorded_states(plant, profile, qpos0, stop)
    model = plant.model
    ref = reference_model(robot)
    ref_rest = from_rest_per_step(ref, len(states[0]), args.repeats)
    jump_rest = from_rest_per_step(model, len(states[0]), args.repeats)
    print(f"states: {len(states[0])} steps of the manual preset ({len(states[0]) * model.opt.timestep:.3f} s)")
    print(f"reference model (nv {ref.nv}), bare mj_step from rest: {ref_rest * 1e6:.2f} us/step")
    print(f"jump model (nv {model.nv}), bare mj_step from rest: {jump_rest * 1e6:.2f} us/step "
          f"({jump_rest / ref_rest:.2f}x the reference)")

    variants = {"gearbox friction rows (dof_frictionloss -> 0)": lambda m: m.dof_frictionloss.fill(0.0),
                "travel stops (jnt_limited -> 0)": lambda m: m.jnt_limited.fill(0),
                "touch sensors (disabled)": lambda m: setattr(m.opt, "disableflags",
                                                             m.opt.disableflags | int(mujoco.mjtDisableBit.mjDSBL_SENSOR)),
                "the other integrator (Euler <-> implicitfast)": lambda m: setattr(
                    m.opt, "integrator", int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
                    if m.opt.integrator == mujoco.mjtIntegrator.mjINT_EULER else int(mujoco.mjtIntegrator.mjINT_EULER))}
    models = {}
    for label, change in variants.items():
        models[label] = copy.deepcopy(model)
        change(models[label])
    best = {label: np.inf for label in ("whole", *variants)}
    for _ in range(args.repeats):   # interleaved rounds: a load change hits every variant alike
        best["whole"] = min(best["whole"], cpu_per_step(model, states, 1))
        for label, m in models.items():
            best[label] = min(best[label], cpu_per_step(m, states, 1))
    whole = best["whole"]
    print(f"jump model, bare mj_step on its own run's states: {whole * 1e6:.2f} us/step "
          f"({whole / ref_rest:.2f}x the reference from rest)")
    for label in variants:
        print(f"  {'with' if label.startswith('the other') else 'without'} {label}: {best[label] * 1e6:.2f} us/step, "
              f"saves {(whole - best[label]) * 1e6:+.2f} us")
    belt_rest = from_rest_per_step(without_belts(robot), len(states[0]), args.repeats)
    print(f"  without the belt hinges (4 DOF; from rest): {belt_rest * 1e6:.2f} us/step, saves "
          f"{(jump_rest - belt_rest) * 1e6:+.2f} us against the whole model from rest")
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, states[0][len(states[0]) // 2], PHYSICS)
    mujoco.mj_forward(model, data)
    t0 = time.thread_time()
    for _ in range(20000):
        mujoco.mj_comVel(model, data)
    print(f"mj_comVel (the tyre law's velocities, called before each mj_step): "
          f"{(time.thread_time() - t0) / 20000 * 1e6:.2f} us")
    kernel = []
    for _ in range(args.repeats):
        t0 = time.thread_time()
        out = run_profile(plant, profile, qpos0, stop=stop)
        kernel.append((time.thread_time() - t0) / len(out.log))
    print(f"closed loop (kernel: control, drivetrain, stop rule, tyre law, mj_comVel, mj_step): "
          f"{min(kernel) * 1e6:.2f} us/step, {(min(kernel) - whole) * 1e6:+.2f} us over the bare step")
    jump_t, ref_t = stage_timers(model, 2000), stage_timers(ref, 2000)
    print("MuJoCo stage timers from rest (us/step, Python clock included): stage, jump model, reference, difference")
    for stage in STAGES:
        print(f"  {stage:15s} {jump_t[stage]:7.2f} {ref_t[stage]:7.2f} {jump_t[stage] - ref_t[stage]:+7.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
