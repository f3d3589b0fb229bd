"""Jump a robot of your own: start from the bundled PAW's TOML, change values, simulate.

    python examples/custom_robot.py --out out/examples

Every value in the file is SI and validated on load: a wrong one is refused with its name and range.
"""

import argparse
import importlib.resources
from pathlib import Path

import pawjump
from pawjump.robot.spec import RobotSpecError, load_robot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for the robot file")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    text = importlib.resources.files("pawjump.robots").joinpath("paw.toml").read_text()
    lighter = text.replace("body_mass_kg = 15.7 ", "body_mass_kg = 13.0 ").replace('name = "PAW"', 'name = "PAW-light"')
    path = args.out / "paw_light.toml"
    path.write_text(lighter)
    robot = load_robot(path)
    print(f"{robot.name}: body {robot.body_mass_kg} kg, total {robot.total_mass_kg:.2f} kg")

    for spec in (load_robot(None), robot):
        result = pawjump.simulate(pawjump.PRESETS["manual"], robot=spec)
        print(f"{spec.name:9s} manual preset clears {result.jump_height_m * 1000:5.1f} mm")

    broken = path.with_name("broken.toml")
    broken.write_text(lighter.replace("leg_stiffness_n_m = 4200.0", "leg_stiffness_n_m = -1"))
    try:
        load_robot(broken)
    except RobotSpecError as exc:
        print(f"a bad value is refused: {exc}")


if __name__ == "__main__":
    main()
