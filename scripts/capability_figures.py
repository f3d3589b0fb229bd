"""The behaviour presets' animations and stills in docs/figures (docs/capability.md, issue 12).

Usage:
    PYTHONPATH=src python scripts/capability_figures.py [NAME ...] [--out docs/figures]

For each behaviour preset (`pawjump.behaviours.presets`; default: all) it writes
``capability_NAME.gif`` (the side view at 20 frames per simulated second, 640 x 300, the scene drawn:
`pawjump.viz.animate.animate_behaviour`) and ``capability_NAME.png`` (four frames stacked: before the edge
or takeoff, at it, in the air, after the landing: `pawjump.viz.animate.snapshot_strip`), and prints each
run's outcome.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pawjump.viz.animate import animate_behaviour, snapshot_strip
from pawjump.behaviours.presets import BEHAVIOUR_PRESETS
from pawjump.plant.legs import FRONT
from pawjump.behaviours.registry import front_edge_time_s
from pawjump.runs.scene import preset_run


def last_rear_takeoff_s(trace, after_s: float) -> float:
    """Start (s) of the longest time both rear wheels were off the ground after ``after_s`` (the last jump's
    flight, not a bounce)."""
    t = trace.time_s
    off = (trace["wheel_normal_force_n"][:, ~FRONT] <= 1.0).all(axis=1) & (t > after_s)
    edges = np.diff(np.concatenate([[0], off.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)   # runs of `off`: [start, end)
    if not len(starts):
        return float(t[-1] - 1.0)
    longest = np.argmax(t[np.minimum(ends, len(t) - 1)] - t[starts])
    return float(t[starts[longest]])


def still_times_s(run, metrics, trace=None) -> list[float]:
    """Four moments of the run (s): around the edge for a step-down, around the flight for a jump, the
    first and the last jump for stairs by the approach (``trace``: the run's, to find its last takeoff)."""
    if run.behaviour.name == "step-down":
        edge = front_edge_time_s(run.setting)
        return [edge - 0.3, edge + 0.1, edge + 0.3, edge + 0.8]
    takeoff, landing = metrics["takeoff_time_s"], metrics["landing_time_s"]
    landing = landing if landing is not None else takeoff + 0.3
    if run.scene.kind == "stairs" and metrics.get("approach_s") and trace is not None:   # stairs by the approach
        return [takeoff, landing + 0.4, last_rear_takeoff_s(trace, landing + 1.0), trace.time_s[-1] - 0.3]
    return [takeoff - 0.25, takeoff, 0.5 * (takeoff + landing), landing + 0.4]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", default=sorted(BEHAVIOUR_PRESETS))
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    ap.add_argument("--fps", type=int, default=20, help="frames per simulated second of the GIFs")
    args = ap.parse_args()
    for name in args.names:
        run = preset_run(BEHAVIOUR_PRESETS[name])
        used, result = animate_behaviour(run, args.out / f"capability_{name}.gif", fps=args.fps, width_px=640,
                                         height_px=300, progress=False, preset=name)
        times = still_times_s(run, result.metrics, result.trace)
        snapshot_strip(run, args.out / f"capability_{name}.png", times, width_px=640, height_px=260, preset=name)
        m = result.metrics
        print(f"{name}: {used} renderer, stills at {', '.join(f'{t:.2f}' for t in times)} s; "
              f"landed_on_step {m.get('landed_on_step')}, final speed {m['final_speed_m_s']:.2f} m/s")


if __name__ == "__main__":
    main()
