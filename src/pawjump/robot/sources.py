"""Where each robot value comes from: the trailing comment of its line in the robot TOML file.

``key = value   # T2.2 front-rear hip separation`` gives ``key`` the source ``"T2.2 front-rear hip separation"``
and the tag ``"T2.2"`` (the first token, trailing punctuation dropped: ``cal:`` -> ``cal``). A value with no
trailing comment, or a robot given without a file, has the source ``"unspecified"``.

The scanner reads TOML's lexical structure (basic, literal and multi-line strings, arrays over several
lines, tables) so a ``#`` inside a string is not taken for a comment; the values themselves are left to
``tomllib``.
"""

from __future__ import annotations

import math
import re
from dataclasses import fields
from importlib import resources
from pathlib import Path

from pawjump.robot.spec import BUNDLED_ROBOTS, FIELD_NAMES, RobotSpec, RobotSpecError

UNSPECIFIED = "unspecified"
_KEY = re.compile(r"[A-Za-z0-9_.-]+")
_THESIS_TABLE = re.compile(r"^T\d+\.\d+")
_TAG = re.compile(r"[^\s:;,]+")


def _skip_string(text: str, i: int) -> int:
    """Index just past the TOML string starting at text[i] (a quote character)."""
    quote = text[i]
    if text.startswith(quote * 3, i):
        end = text.find(quote * 3, i + 3)
        while quote == '"' and end > 0 and _escaped(text, end):
            end = text.find(quote * 3, end + 1)
        if end < 0:
            raise RobotSpecError("robot file: unterminated multi-line string")
        end += 3
        while end < len(text) and text[end] == quote:   # up to two quotes may close the content
            end += 1
        return end
    j = i + 1
    while j < len(text) and text[j] != "\n":
        if quote == '"' and text[j] == "\\":
            j += 2
            continue
        if text[j] == quote:
            return j + 1
        j += 1
    raise RobotSpecError(f"robot file: unterminated string at line {text.count(chr(10), 0, i) + 1}")


def _escaped(text: str, i: int) -> bool:
    n = 0
    while i - 1 - n >= 0 and text[i - 1 - n] == "\\":
        n += 1
    return n % 2 == 1


def _value_comment(text: str, i: int) -> tuple[str | None, int]:
    """Scan a value starting at text[i]; return (its first trailing comment or None, index after its line)."""
    depth, comment = 0, None
    while i < len(text):
        ch = text[i]
        if ch in "\"'":
            i = _skip_string(text, i)
            continue
        if ch == "#":
            end = text.find("\n", i)
            end = len(text) if end < 0 else end
            if comment is None:
                comment = text[i + 1:end].strip()
            i = end
            continue
        if ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "\n" and depth <= 0:
            return comment, i + 1
        i += 1
    return comment, i


def sources_from_text(text: str) -> dict[str, str]:
    """Field -> its line's trailing comment, for every field of RobotSpec (``unspecified`` when absent).

    Keys may sit under any table (tables are only for reading, as in ``robot_from_mapping``); a dotted key
    counts by its last part.
    """
    found: dict[str, str] = {}
    i, n = 0, len(text)
    while i < n:
        j = i
        while j < n and text[j] in " \t":
            j += 1
        match = _KEY.match(text, j)
        k = match.end() if match else j
        while k < n and text[k] in " \t":
            k += 1
        if match is None or k >= n or text[k] != "=":
            line_end = text.find("\n", j)
            i = n if line_end < 0 else line_end + 1   # blank, comment-only, table header or not a key line
            continue
        comment, i = _value_comment(text, k + 1)
        if comment:
            found[match.group(0).split(".")[-1]] = comment
    return {name: found.get(name, UNSPECIFIED) for name in FIELD_NAMES}


def robot_sources(path: str | Path | None = None) -> dict[str, str]:
    """Sources of a robot file's values; ``None`` or a bundled robot's short name reads that bundled file
    (as ``load_robot`` does)."""
    name = "paw" if path is None else str(path)
    if name in BUNDLED_ROBOTS:
        return sources_from_text(resources.files("pawjump.robots").joinpath(BUNDLED_ROBOTS[name]).read_text())
    p = Path(path)
    if not p.is_file():
        raise RobotSpecError(f"robot file {str(p)!r} does not exist")
    return sources_from_text(p.read_text())


def source_tag(source: str) -> str:
    """A source's first token, up to a colon or space: ``"cal: hips at the bottom"`` -> ``"cal"``."""
    match = _TAG.match(source.strip())
    return match.group(0) if match else UNSPECIFIED


def is_thesis_value(source: str) -> bool:
    """True when a value's source is a thesis table (tag ``T2.2``, ``T2.3/...`` and so on)."""
    return bool(_THESIS_TABLE.match(source_tag(source)))


def spec_values(spec: RobotSpec, path: str | Path | None = None) -> dict[str, dict]:
    """Every field of ``spec``: value, unit, allowed range [low, high] (None for unbounded or text), whether
    the low end is included, source and tag, with the sources read from ``path`` (None: bundled PAW)."""
    sources = robot_sources(path)
    out: dict[str, dict] = {}
    for f in fields(spec):
        allowed = f.metadata["range"]
        entry = {"value": getattr(spec, f.name), "unit": f.metadata["unit"], "range": None, "low_inclusive": None,
                 "source": sources[f.name], "tag": source_tag(sources[f.name])}
        if allowed is not None:
            low, high, inclusive = allowed
            entry.update(range=[low, high if math.isfinite(high) else None], low_inclusive=inclusive)
        out[f.name] = entry
    return out
