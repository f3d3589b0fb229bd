"""Where a study's numbers come from: the pawjump version, the date, the robot (its whole spec and a hash
of it) and the simulation step, stored with the study when it is created (``store.PROVENANCE_ATTR``) and
printed by the report."""

from __future__ import annotations

import dataclasses
import datetime as _dt
import hashlib
import json
from typing import Any, Mapping

from pawjump.robot.spec import RobotSpec, robot_from_mapping

HASH_CHARS = 16   # of the SHA-256 hex digest: enough to tell two specs apart, short enough to print


def _version() -> str:
    from pawjump import __version__   # lazy: pawjump/__init__ is the package root and imports the simulation

    return __version__


def robot_mapping(robot: RobotSpec) -> dict[str, Any]:
    """The spec as a JSON-able mapping (``robot_from_mapping`` rebuilds the same spec from it)."""
    return json.loads(json.dumps(dataclasses.asdict(robot)))


def robot_sha256(robot: RobotSpec) -> str:
    """The first :data:`HASH_CHARS` hex digits of the SHA-256 of the spec's canonical JSON (sorted keys)."""
    text = json.dumps(robot_mapping(robot), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:HASH_CHARS]


def run_provenance(robot: RobotSpec | None, *, timestep_s: float | None,
                   now: _dt.datetime | None = None) -> dict[str, Any]:
    """What a new study records about its run: version, UTC creation time, robot (name, hash, spec), step."""
    stamp = (now or _dt.datetime.now(_dt.timezone.utc)).isoformat(timespec="seconds")
    out: dict[str, Any] = {"pawjump_version": _version(), "created_utc": stamp,
                           "timestep_s": None if timestep_s is None else float(timestep_s)}
    if robot is not None:
        out.update(robot_name=robot.name, robot_sha256=robot_sha256(robot), robot_spec=robot_mapping(robot))
    return out


def git_commit() -> str | None:
    """The commit of the pawjump source tree, when it runs from a git checkout (None otherwise: an
    installed wheel, no git, or a tree git cannot read)."""
    import subprocess
    from pathlib import Path

    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).resolve().parent, capture_output=True,
                             text=True, timeout=5, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    sha = out.stdout.strip()
    return sha if out.returncode == 0 and len(sha) == 40 else None


def trace_provenance(robot: RobotSpec, *, preset: str | None, params: Mapping[str, float] | None,
                     engine: str = "mujoco", timestep_s: float | None = None,
                     now: _dt.datetime | None = None) -> dict[str, Any]:
    """What a trace file records about its run: pawjump version, UTC time, robot (name and spec hash),
    preset, the eight jump parameters, engine, step and the source's git commit (None outside a checkout)."""
    stamp = (now or _dt.datetime.now(_dt.timezone.utc)).isoformat(timespec="seconds")
    return {"pawjump_version": _version(), "created_utc": stamp, "robot_name": robot.name,
            "robot_sha256": robot_sha256(robot), "preset": preset,
            "params": None if params is None else {k: float(v) for k, v in params.items()},
            "engine": engine, "timestep_s": None if timestep_s is None else float(timestep_s),
            "git_sha": git_commit()}


def robot_of(provenance: Mapping[str, Any]) -> RobotSpec | None:
    """The robot a provenance record holds (None when it holds none, e.g. a synthetic objective's run)."""
    spec = provenance.get("robot_spec")
    return None if not spec else robot_from_mapping(spec)
