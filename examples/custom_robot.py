"""Jump a robot of your own: start from the bundled PAW's TOML, change values, simulate.

    python examples/custom_robot.py --out out/examples

Every value in the file is SI and validated on load: a wrong one is refused with its name and range.
Both robots run the ``physical-wide`` preset (the thesis GA's best over the physical limits): the bundled
PAW does not take off with the thesis's manual and optimized presets (docs/calibration.md).
"""

import argparse
import importlib.resources
from pathlib import Path

import pawjump

PRESET = "physical-wide"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the robot file")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    text = importlib.resources.files("pawjump.robots").joinpath("paw.toml").read_text()
    lighter = text.replace("body_mass_kg = 15.7 ", "body_mass_kg = 13.0 ").replace('name = "PAW"', 'name = "PAW-light"')
    path = args.out / "paw_light.toml"
    path.write_text(lighter)
    robot = pawjump.load_robot(path)
    print(f"{robot.name}: body {robot.body_mass_kg} kg, total {robot.total_mass_kg:.2f} kg")

    for spec in (pawjump.load_robot(None), robot):
        result = pawjump.simulate(pawjump.PRESETS[PRESET], robot=spec)
        takeoff_s = result.metrics["takeoff_time_s"]
        if takeoff_s is None:
            print(f"{spec.name:9s} {PRESET}: no takeoff ({result.metrics['zero_height_reason']})")
        else:
            print(f"{spec.name:9s} {PRESET}: clears {result.jump_height_m * 1000:5.1f} mm, takeoff at {takeoff_s:.3f} s")

    broken = path.with_name("broken.toml")
    broken.write_text(lighter.replace("leg_stiffness_n_m = 4200.0", "leg_stiffness_n_m = -1"))
    try:
        pawjump.load_robot(broken)
    except pawjump.RobotSpecError as exc:
        print(f"a bad value is refused: {exc}")


if __name__ == "__main__":
    main()
