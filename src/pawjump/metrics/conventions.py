"""The two height conventions of a jump (docs/calibration.md, "Height conventions").

- ``tyre`` (the default, pawjump's since the start): the wheel paths are the tyres' lowest points;
  ``jump_height_m`` and ``step_clearance_m``.
- ``hub``: the wheel paths are the wheel centres (hubs), measured from the same ground;
  ``jump_height_hub_m`` and ``step_clearance_hub_m``. A hub path is its tyre path raised by the wheel
  radius, so where the paths cross the hub height is the tyre height plus the radius, and a run without
  a crossing is 0 in both.

A leaf without numba or MuJoCo: the command line and the optimizers name a convention through it.
"""

from __future__ import annotations

HEIGHT_REFERENCES: tuple[str, ...] = ("tyre", "hub")
DEFAULT_HEIGHT_REFERENCE = "tyre"
# (crossing height key, step clearance key) of each convention in a result's metrics
HEIGHT_KEYS: dict[str, tuple[str, str]] = {
    "tyre": ("jump_height_m", "step_clearance_m"),
    "hub": ("jump_height_hub_m", "step_clearance_hub_m"),
}


class HeightReferenceError(ValueError):
    """An unknown height convention; the message names the allowed ones."""


def check_height_reference(name: str) -> str:
    """``name`` if it is a height convention (tyre, hub), else HeightReferenceError."""
    if name not in HEIGHT_KEYS:
        raise HeightReferenceError(f"height-reference: unknown {name!r}; allowed: {', '.join(HEIGHT_REFERENCES)}")
    return name


def height_key(reference: str) -> str:
    """The metrics key of the crossing height in convention ``reference``."""
    return HEIGHT_KEYS[check_height_reference(reference)][0]


def clearance_key(reference: str) -> str:
    """The metrics key of the step clearance in convention ``reference``."""
    return HEIGHT_KEYS[check_height_reference(reference)][1]
