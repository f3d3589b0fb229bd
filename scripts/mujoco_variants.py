"""MuJoCo variants that could hide a mechanism (issue 20 item 3): each measured on both presets and physical-wide.

    python scripts/mujoco_variants.py [--robot paw] [--out docs/figures/mujoco_variants.json]

Variants (every other value as the robot file says):
- ``baseline``: the bundled model (explicit tyre law, 20 ms travel stops, the file's contact softness);
- ``rigid-stops``: the travel stops' solref time constant 1 ms (MuJoCo's floor at a 0.5 ms step);
- ``contact-1ms`` .. ``contact-5ms``: the tyre/floor contact time constant;
- ``mujoco-friction``: MuJoCo's own tyre friction (condim 3, elliptic cone, 10 noslip iterations) with
  pawjump's explicit tyre law switched off; ``mujoco-friction-pyramidal``: the same, pyramidal cone, no noslip;
- ``vreg-0.05``: the explicit law's regularisation speed 0.05 m/s instead of the file's;
- ``front-servoed``: the front wheels servoed throughout (the thesis lets them spin freely from tau to 0.7 s);
- ``half-step``: the baseline at 0.25 ms (is the baseline converged in the step?).

Printed per run: tyre and hub heights, takeoff time, rear normal force at t_w, max rear compression, CG rise
from the start, max pitch. No value is tuned here: each variant is one physical alternative, measured.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys

import mujoco
import numpy as np

from pawjump.behaviours import profiles
from pawjump.parameters import preset
from pawjump.plant import kernel, model as plant_model
from pawjump.plant.tyre import TYRE_CONSTANT_NAMES
from pawjump.robot.spec import load_robot
from pawjump.runs import jump as runs_jump
from pawjump.runs.jump import Scenario, simulate

PRESETS = ("manual", "optimized", "physical-wide")


@contextlib.contextmanager
def mujoco_friction(cone: int, noslip_iterations: int):
    """MuJoCo solves the tyre friction (condim 3) and pawjump's explicit tyre law is off (mu = 0 there)."""
    original_plant_for, original_constants = runs_jump.plant_for, kernel.plant_constants
    friction_at = TYRE_CONSTANT_NAMES.index("friction")

    def plant_for(robot, timestep_s, obstacle=None):
        spec = plant_model.build_spec(robot, timestep_s=timestep_s, obstacle=obstacle)
        for geom in spec.geoms:
            if geom.condim == 1:
                geom.condim = 3
        spec.option.cone = cone
        spec.option.noslip_iterations = noslip_iterations
        compiled = spec.compile()
        return plant_model.Plant(robot=robot, model=compiled, index=plant_model._index(compiled))

    def plant_constants(plant, timestep_s):
        consts, ix, tyre = original_constants(plant, timestep_s)
        tyre = tyre.copy()
        tyre[friction_at] = 0.0
        return consts, ix, tyre

    runs_jump.plant_for, kernel.plant_constants = plant_for, plant_constants
    try:
        yield
    finally:
        runs_jump.plant_for, kernel.plant_constants = original_plant_for, original_constants


@contextlib.contextmanager
def front_wheels_servoed():
    original = profiles.FRONT_WHEEL_FREE_END_S
    profiles.FRONT_WHEEL_FREE_END_S = 0.5   # = tau: the free-spin window is empty
    try:
        yield
    finally:
        profiles.FRONT_WHEEL_FREE_END_S = original


def measures(result, robot) -> dict:
    m, tr = result.metrics, result.trace
    t = tr["time_s"]
    rear = ["wheel_normal_force_n_rl", "wheel_normal_force_n_rr"]
    k_tw = int(np.searchsorted(t, result.params.t_w))
    rear_n_at_tw = float(sum(tr[c][min(k_tw, len(t) - 1)] for c in rear))
    cg_z = tr["cg_z_m"]
    return {"jump_height_m": m.get("jump_height_m"), "jump_height_hub_m": m.get("jump_height_hub_m"),
            "takeoff_time_s": m.get("takeoff_time_s"), "rear_normal_force_at_t_w_n": rear_n_at_tw,
            "max_rear_leg_compression_m": m.get("max_rear_leg_compression_m"),
            "cg_rise_m": float(cg_z.max() - cg_z[0]), "max_body_pitch_rad": m.get("max_body_pitch_rad"),
            "failed": result.failed, "failure_reason": result.failure_reason}


def variants(robot):
    """(name, robot, scenario, context factory) of every variant."""
    none = contextlib.nullcontext
    yield "baseline", robot, Scenario(), none
    yield "half-step", robot, Scenario(timestep_s=2.5e-4), none
    yield "rigid-stops", robot.replace(leg_stop_timeconst_s=1e-3), Scenario(), none
    for ms in (1, 2, 5):
        yield f"contact-{ms}ms", robot.replace(contact_timeconst_s=ms * 1e-3), Scenario(), none
    yield "mujoco-friction", robot, Scenario(), lambda: mujoco_friction(mujoco.mjtCone.mjCONE_ELLIPTIC, 10)
    yield "mujoco-friction-pyramidal", robot, Scenario(), lambda: mujoco_friction(mujoco.mjtCone.mjCONE_PYRAMIDAL, 0)
    yield "vreg-0.05", robot.replace(tyre_slip_velocity_m_s=0.05), Scenario(), none
    yield "front-servoed", robot, Scenario(), front_wheels_servoed


def run_one(name, robot, scenario, context, preset_name) -> dict:
    with context():
        result = simulate(preset(preset_name), robot=robot, scenario=scenario)
    return {"variant": name, "preset": preset_name, **measures(result, robot)}


def _mm(value) -> str:
    return "-" if value is None else f"{value * 1000:.0f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="paw")
    parser.add_argument("--out", default=None, help="write the rows as JSON here")
    args = parser.parse_args(argv)
    robot = load_robot(args.robot)
    rows = []
    print(f"{'variant':<27}{'preset':<15}{'tyre mm':>8}{'hub mm':>8}{'takeoff s':>10}{'rear N@t_w':>11}"
          f"{'rear mm':>8}{'CG rise mm':>11}{'pitch':>7}", flush=True)
    for name, spec, scenario, context in variants(robot):
        for preset_name in PRESETS:
            r = run_one(name, spec, scenario, context, preset_name)
            rows.append(r)
            takeoff = "-" if r["takeoff_time_s"] is None else f"{r['takeoff_time_s']:.3f}"
            print(f"{name:<27}{preset_name:<15}{_mm(r['jump_height_m']):>8}{_mm(r['jump_height_hub_m']):>8}"
                  f"{takeoff:>10}{r['rear_normal_force_at_t_w_n']:>11.0f}{_mm(r['max_rear_leg_compression_m']):>8}"
                  f"{_mm(r['cg_rise_m']):>11}{r['max_body_pitch_rad'] or 0:>7.2f}", flush=True)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            json.dump({"robot": robot.name, "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
