"""Jump onto a real step: time the jump from the distance to it, then simulate the run with the step there.

    python examples/real_step.py --height 0.08 --distance 2.0

It runs on the comparison robot ``paw-light-drive`` by default: since the issue-9 centre-of-mass fix the
physical PAW (``--robot paw``) does not take off with either preset (docs/calibration.md), so it cannot
clear a step and the jump cannot be timed to one. PAW-light-drive keeps the old, non-physical light hip
drive and high centre of mass, and still jumps.
"""

import argparse

import pawjump


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--height", type=float, default=0.08, help="step height, m")
    parser.add_argument("--distance", type=float, default=2.0, help="its near edge ahead of the start, m")
    parser.add_argument("--preset", default="optimized", choices=sorted(pawjump.PRESETS.jump),
                        help="jump-parameter preset (the behaviour presets carry their own scene: pawjump simulate --preset)")
    parser.add_argument("--robot", default="paw-light-drive",
                        help="bundled robot or TOML file (default paw-light-drive: the physical PAW does not jump)")
    args = parser.parse_args()

    params = pawjump.PRESETS[args.preset]
    step = pawjump.Obstacle(height_m=args.height, distance_m=args.distance)
    timing = pawjump.plan_for_obstacle(params, step, robot=args.robot)   # roll at omega1 until the crossing point meets the edge
    print(f"roll {timing.rolling_s:.3f} s before the jump")
    scenario = pawjump.Scenario(obstacle=step, timing=timing, duration_s=1.6, stop_after_landing_s=0.3)
    result = pawjump.simulate(params, robot=args.robot, scenario=scenario)
    m = result.metrics
    at = lambda key: "none" if m[key] is None else f"{m[key]:.3f} s"   # noqa: E731 - None: did not happen
    print(f"{args.height * 1000:.0f} mm step at {args.distance} m: cleared = {m['obstacle_cleared']}; "
          f"takeoff at {at('takeoff_time_s')}, landing at {at('landing_time_s')}")
    if result.failed:
        print(f"failed: {result.failure_reason}")


if __name__ == "__main__":
    main()
