"""Values the docs quote from the robot file or compute from it, read back from their source.

Generic, so a recalibration of robots/paw.toml only needs the pages updated, not this test:
- every backticked ``name = number`` in docs/*.md whose name is a RobotSpec field must equal the bundled
  robot's value to the digits printed;
- every table row whose first cell is a RobotSpec field, in a table with an ``adopted`` or ``value``
  column, must agree the same way where that cell is a number (``cal``, ``-`` and text are skipped;
  a unit of ms is read as 1e-3 s);
- the table after ``<!-- checked: motor_limits -->`` must agree with ``drivetrain.motor_limits``.
"""

import re
from pathlib import Path

import pytest

from pawjump.plant.drivetrain import motor_limits
from pawjump.robot.spec import FIELD_NAMES, default_robot

DOCS = sorted((Path(__file__).resolve().parents[2] / "docs").glob("*.md"))
ROBOT = default_robot()
NUMBER = r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def _agrees(printed: str, value: float, scale: float = 1.0) -> bool:
    """``value`` rounds to the printed number (its last printed digit, +-half a unit)."""
    mantissa, _, exponent = printed.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    unit = 10.0 ** (-decimals + (int(exponent) if exponent else 0))
    return abs(value - float(printed) * scale) <= 0.5 * unit * scale * (1 + 1e-9) + 1e-15


def _inline_quotes():
    for doc in DOCS:
        for m in re.finditer(r"`([a-z][a-z0-9_]*) = (" + NUMBER + r")`", doc.read_text()):
            if m.group(1) in FIELD_NAMES:
                yield pytest.param(doc.name, m.group(1), m.group(2), id=f"{doc.name}:{m.group(1)}")


def _table_rows():
    for doc in DOCS:
        lines = doc.read_text().splitlines()
        for i, line in enumerate(lines):
            if not line.startswith("|") or i + 1 >= len(lines) or not lines[i + 1].startswith("|---"):
                continue
            header = [c.strip().lower() for c in line.strip("|").split("|")]
            column = next((header.index(h) for h in ("adopted", "value") if h in header[1:]), None)
            if column is None:
                continue
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                cells = [c.strip() for c in row.strip("|").split("|")]
                m = re.match(r"(" + NUMBER + r")( ms)?\b", cells[column]) if len(cells) > column else None
                if cells[0] in FIELD_NAMES and m:
                    yield pytest.param(doc.name, cells[0], m.group(1), 1e-3 if m.group(2) else 1.0,
                                       id=f"{doc.name}:table:{cells[0]}")


@pytest.mark.parametrize("doc, name, printed", list(_inline_quotes()))
def test_inline_robot_values_match_the_robot_file(doc, name, printed):
    value = getattr(ROBOT, name)
    assert _agrees(printed, value), f"{doc} quotes `{name} = {printed}`, robots/paw.toml has {value}"


@pytest.mark.parametrize("doc, name, printed, scale", list(_table_rows()))
def test_table_robot_values_match_the_robot_file(doc, name, printed, scale):
    value = getattr(ROBOT, name)
    assert _agrees(printed, value, scale), f"{doc} tabulates {name} as {printed}, robots/paw.toml has {value}"


MOTOR_ROWS = {
    "hip torque, current limited": "hip_current_limited_torque_nm",
    "hip stall torque": "hip_stall_torque_nm",
    "wheel stall torque": "wheel_stall_torque_nm",
    "hip no-load speed at the leg": "hip_no_load_speed_rad_s",
    "wheel no-load speed": "wheel_no_load_speed_rad_s",
}


def test_motor_limits_table_matches_the_motor_model():
    text = (Path(__file__).resolve().parents[2] / "docs" / "robot.md").read_text()
    table = text[text.index("<!-- checked: motor_limits -->"):].split("\n\n")[0].splitlines()[1:]
    header = [c.strip() for c in table[0].strip("|").split("|")]
    column = header.index(f"model ({ROBOT.battery_voltage_v:g} V)")
    limits = motor_limits(ROBOT)
    seen = set()
    for row in table[2:]:
        cells = [c.strip() for c in row.strip("|").split("|")]
        printed = re.match(NUMBER, cells[column]).group(0)
        field = MOTOR_ROWS[cells[0]]
        assert _agrees(printed, getattr(limits, field)), f"robot.md: {cells[0]} {printed}, model {getattr(limits, field)}"
        seen.add(field)
    assert seen == set(MOTOR_ROWS.values())


def test_the_checks_find_the_quotes():
    """The scanners are not silently empty: robot.md and calibration.md quote robot values."""
    inline = {p.values[:2] for p in _inline_quotes()}
    assert ("robot.md", "contact_timeconst_s") in inline and ("robot.md", "leg_stiffness_n_m") in inline
    tabled = {p.values[:2] for p in _table_rows()}
    assert ("calibration.md", "wheel_radius_m") in tabled and ("calibration.md", "contact_timeconst_s") in tabled
    assert _agrees("3.9", 0.003932, 1e-3) and not _agrees("5.3", 0.003932, 1e-3)
    assert _agrees("1.01e-7", 1.01e-7) and not _agrees("1.01e-7", 1.03e-7)
