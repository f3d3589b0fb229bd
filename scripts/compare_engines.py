"""Compare the two engines (issue 20 item 2; docs/validation.md): the stand-up, the manual and optimized
presets and physical-wide on MuJoCo and on Drake, with the agreement checks.

    python scripts/compare_engines.py [--variants] [--json FILE]

Prints the agreement figures (stand-up final hip height, hip-angle RMS over the manual preset's first
0.5 s) and a Markdown table per run: jump heights (tyre and hub conventions), takeoff time, rear normal
force at t_w, max rear compression, CG rise, max pitch. ``--variants`` adds the two runs that separate the
engines' modelling differences: Drake with the MuJoCo plant's explicit tyre law in place of SAP's Coulomb
friction, and MuJoCo with stiff travel stops (2 ms, against the 20 ms default; Drake's are SAP's near-rigid
limits). Needs the drake extra (pip install pawjump[drake]).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from pawjump.parameters import PRESETS
from pawjump.plant.legs import FRONT
from pawjump.runs.jump import simulate
from pawjump.runs.manoeuvres import stand_up

ENGINES = ("mujoco", "drake")
JUMPS = ("manual", "optimized", "physical-wide")


def rear_force_at(trace, t_s: float, window_s: float = 0.005) -> float:
    """Mean total normal force on the two rear wheels over t_s +- window_s (N)."""
    t = trace.time_s
    near = np.abs(t - t_s) <= window_s
    if not near.any():
        return float("nan")
    return float(trace["wheel_normal_force_n"][near][:, ~FRONT].sum(axis=1).mean())


def drake_tyre_law(params):
    """The thesis jump on Drake with the MuJoCo plant's tyre law (a diagnostic: the runner's
    ``RunOptions(drake_friction="tyre-law")``), measured as `simulate` measures it."""
    from pawjump.runs.jump import Scenario, robot_for_scenario, run_jump
    from pawjump.runs.runner import RunOptions

    scenario = Scenario()
    return run_jump(params, robot_for_scenario(None, scenario), scenario,
                    RunOptions(engine="drake", drake_friction="tyre-law"))


def jump_row(name: str, engine: str) -> tuple[dict, object]:
    params = PRESETS[name]
    started = time.perf_counter()
    if engine == "drake + tyre law":
        result = drake_tyre_law(params)
    elif engine == "mujoco, 2 ms stops":
        from pawjump.robot.spec import load_robot

        result = simulate(params, robot=load_robot(None).replace(leg_stop_timeconst_s=0.002))
    else:
        result = simulate(params, engine=engine)
    wall = time.perf_counter() - started
    trace, m = result.trace, result.metrics
    cg_z = trace["cg_z_m"]
    return {
        "run": name, "engine": engine,
        "jump_height_m": result.jump_height_m, "jump_height_hub_m": m.get("jump_height_hub_m"),
        "takeoff_time_s": m.get("takeoff_time_s"),
        "rear_normal_force_at_t_w_n": rear_force_at(trace, params.t_w),
        "max_rear_compression_m": m.get("max_rear_leg_compression_m"),
        "cg_rise_m": float(cg_z.max() - cg_z[0]),
        "max_pitch_rad": m.get("max_body_pitch_rad"),
        "stop_reason": m.get("stop_reason"), "failure_reason": result.failure_reason,
        "simulated_s": float(trace.time_s[-1]), "wall_s": wall,
    }, result


def standup_row(engine: str) -> dict:
    started = time.perf_counter()
    result = stand_up(engine=engine)
    wall = time.perf_counter() - started
    trace = result.trace
    return {"run": "stand-up", "engine": engine, "final_hip_height_m": result.final_hip_height_m,
            "max_hip_torque_nm": result.max_hip_torque_nm,
            "final_hip_angle_rad": [round(float(a), 4) for a in trace["hip_angle_rad"][-1]],
            "final_compression_m": [round(float(c), 4) for c in trace["leg_compression_m"][-1]],
            "simulated_s": float(trace.time_s[-1]), "wall_s": wall}


def hip_rms_first(runs, until_s: float = 0.5) -> list[float]:
    """Per-leg RMS (rad) of the hip-angle difference between two runs (same step) over [0, until_s)."""
    n = int(np.sum(runs[0].trace.time_s < until_s))
    gap = runs[0].trace["hip_angle_rad"][:n] - runs[1].trace["hip_angle_rad"][:n]
    return np.sqrt(np.mean(gap ** 2, axis=0)).tolist()


def fmt(value, scale=1.0, digits=1) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    return f"{value * scale:.{digits}f}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="also write every row to this JSON file")
    parser.add_argument("--variants", action="store_true",
                        help="add Drake with the tyre law and MuJoCo with 2 ms travel stops")
    args = parser.parse_args(argv)
    stand = [standup_row(e) for e in ENGINES]
    kinds = (*ENGINES, "drake + tyre law", "mujoco, 2 ms stops") if args.variants else ENGINES
    done = {(name, e): jump_row(name, e) for name in JUMPS for e in kinds}
    rows = [row for row, _ in done.values()]
    rms = hip_rms_first([done[("manual", e)][1] for e in ENGINES])
    dh = abs(stand[0]["final_hip_height_m"] - stand[1]["final_hip_height_m"])
    print(f"stand-up final hip height: mujoco {stand[0]['final_hip_height_m'] * 1000:.2f} mm, "
          f"drake {stand[1]['final_hip_height_m'] * 1000:.2f} mm, |dh| {dh * 1000:.2f} mm (<= 2)")
    print(f"manual preset hip-angle RMS over 0.5 s (fl fr rl rr): {[round(r, 4) for r in rms]} rad (<= 0.02)")
    for s in stand:
        print(f"  stand-up {s['engine']}: final hip angles {s['final_hip_angle_rad']} rad, compression "
              f"{s['final_compression_m']} m, max hip torque {s['max_hip_torque_nm']:.1f} N m, "
              f"wall {s['wall_s']:.0f} s")
    print()
    print("| run | engine | height tyre / hub (mm) | takeoff (s) | rear N at t_w (N) | max rear compression (mm) "
          "| CG rise (mm) | max pitch (rad) | ended |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['run']} | {r['engine']} | {fmt(r['jump_height_m'], 1000)} / {fmt(r['jump_height_hub_m'], 1000)} "
              f"| {fmt(r['takeoff_time_s'], 1, 3)} | {fmt(r['rear_normal_force_at_t_w_n'], 1, 0)} "
              f"| {fmt(r['max_rear_compression_m'], 1000)} | {fmt(r['cg_rise_m'], 1000)} "
              f"| {fmt(r['max_pitch_rad'], 1, 3)} | {r['stop_reason']} |")
    for s in stand:
        print(f"| stand-up | {s['engine']} | final hip height {s['final_hip_height_m'] * 1000:.1f} mm | | | | | | |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"standup": stand, "jumps": rows, "manual_hip_rms_rad": rms, "standup_dh_m": dh}, f, indent=1)
    return 0 if dh <= 0.002 and max(rms) <= 0.02 else 1


if __name__ == "__main__":
    sys.exit(main())
