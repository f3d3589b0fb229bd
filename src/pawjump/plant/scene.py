"""Scenes: what the robot runs over, as plain data (boxes on the floor), and the MuJoCo geoms built from it.

A `Scene` is a tuple of axis-aligned `Box` es standing on the floor (z = 0), each spanning
``[x_min_m, x_max_m]`` along the robot's path (x forward, the robot's body centre starts at x = 0) and the
full width of the path. The robot starts on the ground under x = 0: the floor, or the top of a box that
covers x = 0 (a raised platform: the step-down scene). Constructors: `box_scene` (one step),
`stairs_scene` (N steps), `drop_scene` (a platform ending ahead). Nothing here depends on a robot but
the contact values `add_scene` copies from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from pawjump.robot.spec import RobotSpec

FLOOR_BITS = 1     # collision bits: what the wheels and the body collide with
WHEEL_BITS = 2
BODY_BITS = 4
PATH_HALF_WIDTH_M = 1.5   # every box spans the path's full width (y in [-1.5, 1.5] m)
LANDING_LENGTH_M = 3.0    # the top of the last stair (room to land and roll on)
PLATFORM_BEHIND_M = 3.0   # a drop scene's platform reaches this far behind the start


def _check(name: str, value: float, low: float, high: float, *, open_low: bool = False, unit: str = "m") -> float:
    """``value`` as a float, or ValueError naming ``name`` and the range ([low, high], or (low, high])."""
    value = float(value)
    ok = (low < value <= high) if open_low else (low <= value <= high)
    if not (np.isfinite(value) and ok):
        bracket = "(" if open_low else "["
        raise ValueError(f"{name}: must be in {bracket}{low:g}, {high:g}] {unit}, got {value:g}")
    return value


@dataclass(frozen=True)
class Box:
    """A box on the floor: x from ``x_min_m`` to ``x_max_m`` (m, along the path), top at ``top_m`` (m)."""

    x_min_m: float
    x_max_m: float
    top_m: float

    def __post_init__(self) -> None:
        _check("box top_m", self.top_m, 0.0, 1.0, open_low=True)
        _check("box x_min_m", self.x_min_m, -50.0, 50.0)
        _check("box x_max_m", self.x_max_m, self.x_min_m + 0.01, 70.0)

    @property
    def length_m(self) -> float:
        return self.x_max_m - self.x_min_m


@dataclass(frozen=True)
class Scene:
    """The ground the robot runs on: the floor plus ``boxes`` (a tuple, in path order) and a ``kind``
    naming what the boxes form ("open", "box", "stairs", "drop"; the metrics read it). ``top_contact``:
    the tyres' friction on the box tops, "tyre-law" (the floor's explicit law, `pawjump.plant.tyre`; the boxes'
    contacts frictionless in MuJoCo, faces and corners included) or "mujoco" (MuJoCo's friction on every
    box contact, as before round 5)."""

    boxes: tuple[Box, ...] = ()
    kind: str = "open"
    top_contact: str = "tyre-law"

    def __post_init__(self) -> None:
        if self.kind not in SCENE_KINDS:
            raise ValueError(f"scene kind: must be one of {', '.join(SCENE_KINDS)}, got {self.kind!r}")
        if self.top_contact not in TOP_CONTACTS:
            raise ValueError(f"scene top_contact: must be one of {', '.join(TOP_CONTACTS)}, got {self.top_contact!r}")
        object.__setattr__(self, "boxes", tuple(self.boxes))

    def ground_height_m(self, x_m) -> np.ndarray:
        """Height of the ground (floor or the highest box top) under each x (m); same shape as ``x_m``."""
        x = np.asarray(x_m, dtype=float)
        h = np.zeros_like(x)
        for b in self.boxes:
            h = np.where((x >= b.x_min_m) & (x <= b.x_max_m), np.maximum(h, b.top_m), h)
        return h

    @property
    def start_height_m(self) -> float:
        """Height of the ground the robot starts on (the top of a box covering x = 0, else 0)."""
        return float(self.ground_height_m(0.0))

    @property
    def boxes_ahead(self) -> tuple[Box, ...]:
        """The boxes whose near face is ahead of the start (the steps to climb), in path order."""
        return tuple(b for b in self.boxes if b.x_min_m > 0.0)

    @property
    def first_edge_m(self) -> float | None:
        """x of the first thing ahead: the near face of the first step, or the far edge of the platform."""
        if self.kind == "drop":
            return self.boxes[0].x_max_m
        ahead = self.boxes_ahead
        return ahead[0].x_min_m if ahead else None


SCENE_KINDS = ("open", "box", "stairs", "drop")
TOP_CONTACTS = ("tyre-law", "mujoco")


def box_scene(height_m: float, distance_m: float, length_m: float = 3.0) -> Scene:
    """One step: a box of ``height_m`` whose near face is ``distance_m`` ahead, ``length_m`` long."""
    h = _check("obstacle height_m", height_m, 0.0, 1.0, open_low=True)
    d = _check("obstacle distance_m", distance_m, 0.3, 50.0)
    length = _check("obstacle length_m", length_m, 0.1, 20.0)
    return Scene((Box(d, d + length, h),), kind="box")


def stairs_scene(steps: int, rise_m: float, tread_m: float, distance_m: float) -> Scene:
    """``steps`` steps of ``rise_m`` each, ``tread_m`` deep, the first face ``distance_m`` ahead; the last
    step's top is LANDING_LENGTH_M long."""
    if isinstance(steps, bool) or int(steps) != steps or not (1 <= steps <= 10):
        raise ValueError(f"steps: must be an integer in [1, 10], got {steps}")
    rise = _check("step rise_m", rise_m, 0.0, 0.5, open_low=True)
    tread = _check("step tread_m", tread_m, 0.1, 5.0)
    d = _check("obstacle distance_m", distance_m, 0.3, 50.0)
    n = int(steps)
    boxes = [Box(d + i * tread, d + (i + 1) * tread if i < n - 1 else d + i * tread + LANDING_LENGTH_M, (i + 1) * rise)
             for i in range(n)]
    return Scene(tuple(boxes), kind="stairs")


def drop_scene(height_m: float, distance_m: float) -> Scene:
    """A step down: the robot starts on a platform ``height_m`` high whose far edge is ``distance_m`` ahead."""
    h = _check("drop height_m", height_m, 0.0, 1.0, open_low=True)
    d = _check("drop distance_m", distance_m, 0.3, 50.0)
    return Scene((Box(-PLATFORM_BEHIND_M, d, h),), kind="drop")


def as_scene(obstacle) -> Scene:
    """The Scene of a model's ``obstacle`` argument: None (open ground), a Scene, or a
    `pawjump.plant.model.Obstacle` (one box named "obstacle", as the obstacle has always been built)."""
    if obstacle is None:
        return Scene()
    if isinstance(obstacle, Scene):
        return obstacle
    return Scene((Box(obstacle.distance_m, obstacle.distance_m + obstacle.depth_m, obstacle.height_m),), kind="box")


def box_names(scene: Scene) -> list[str]:
    """Geom names of the scene's boxes: "obstacle" for a one-box step (the name the animation and the MJCF
    export know), else "box_0", "box_1", ..."""
    if scene.kind == "box" and len(scene.boxes) == 1:
        return ["obstacle"]
    return [f"box_{i}" for i in range(len(scene.boxes))]


def add_scene(spec: mujoco.MjSpec, scene: Scene, robot: RobotSpec) -> None:
    """Add the scene's boxes to ``spec``'s world as static geoms with the floor's contact values: with
    ``top_contact`` "tyre-law" frictionless in MuJoCo (condim 1, as the floor: `pawjump.plant.tyre`'s law acts on
    their tops, `tyre_tops` finds them), else with MuJoCo's friction (condim 3)."""
    condim = 1 if scene.top_contact == "tyre-law" else 3
    for name, b in zip(box_names(scene), scene.boxes):
        half = [b.length_m / 2, PATH_HALF_WIDTH_M, b.top_m / 2]
        spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                                pos=[b.x_min_m + half[0], 0.0, half[2]], condim=condim,
                                contype=FLOOR_BITS, conaffinity=WHEEL_BITS | BODY_BITS,
                                friction=[robot.friction, 0.005, 0.0001],
                                solref=[robot.contact_timeconst_s, robot.contact_dampratio],
                                rgba=[0.45, 0.5, 0.6, 1])


def tyre_tops(model: mujoco.MjModel) -> np.ndarray:
    """(k, 3) (x_min, x_max, top height) in m of the compiled scene's box tops that the explicit tyre law
    acts on: the world's box geoms the wheels collide with whose contacts are frictionless (condim 1)."""
    rows = []
    for g in range(model.ngeom):
        if (model.geom_bodyid[g] == 0 and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
                and model.geom_condim[g] == 1 and model.geom_contype[g] & FLOOR_BITS):
            (x, _, z), (hx, _, hz) = model.geom_pos[g], model.geom_size[g]
            rows.append((x - hx, x + hx, z + hz))
    return np.array(rows, dtype=np.float64).reshape(-1, 3)
