"""Diagnostic (issue 9 round 3, docs/calibration.md): a running jump with an external nose-up torque on the
chassis during a time window, to measure how much pitch-up angular impulse the model lacks. Not physical.

usage: python scripts/pitch_torque_diagnostic.py PRESET TORQUE_NM T0_S T1_S [field=value ...]
e.g.   python scripts/pitch_torque_diagnostic.py manual 40 0.6 0.7
"""

from __future__ import annotations

import math
import sys

import mujoco

from pawjump.metrics import jump as M
from pawjump.plant.kernel import closed_loop
from pawjump.parameters import PRESETS
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import Scenario, jump_setup, jump_stop_rule, takeoff_deadline_s
from pawjump.plant.trace import Trace


def run(preset: str, torque_nm: float, t0_s: float, t1_s: float, robot) -> str:
    """One jump with ``torque_nm`` nose-up on the chassis over [t0_s, t1_s); a one-line summary."""
    p, scenario = PRESETS[preset], Scenario()
    plant, profile, qpos0 = jump_setup(p, robot, scenario)
    model, data = plant.model, mujoco.MjData(plant.model)
    data.qpos[:] = qpos0
    mujoco.mj_forward(model, data)
    loop = closed_loop(plant, profile, data, stop=jump_stop_rule(p, scenario))
    n, dt, root, k = len(profile.time_s), model.opt.timestep, plant.index.root_body, 0
    while k < n:
        data.xfrc_applied[root, 4] = -torque_nm if t0_s <= k * dt < t1_s else 0.0   # about -y: nose up
        k, status = loop.step(k, min(k + 2, n))
        if status:
            break
    trace = Trace(loop.log[:max(k - 1, 0) + 1])
    height, reason, m = M.jump_metrics(trace, robot, 0.0, None, p.t_w, takeoff_deadline_s(p, scenario))
    m.update(M.crossing_and_obstacle_metrics(trace, robot, None, reason is not None, m["jump_end_time_s"]))
    w = (trace.time_s > 0.5) & (trace.time_s < 1.0)
    return (f"{preset}: {torque_nm} N m over {t0_s}-{t1_s} s: jump_height {height * 1000:.1f} mm, step_clearance "
            f"{(m.get('step_clearance_m') or 0) * 1000:.1f} mm, max pitch {math.degrees(trace['body_pitch_rad'][w].max()):.1f} deg, "
            f"rear compression {trace['leg_compression_m'][w][:, 2:].max() * 1000:.1f} mm, failure {reason}")


if __name__ == "__main__":
    name, torque, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    changes = {k: float(v) for k, v in (a.split("=") for a in sys.argv[5:])}
    print(run(name, torque, t0, t1, load_robot("paw").replace(**changes)))
