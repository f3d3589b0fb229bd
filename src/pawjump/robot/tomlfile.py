"""Reading a TOML file that a user hands us, refusing what would hurt before parsing it.

A robot description is a few kilobytes; ``tomllib`` reads the whole file into memory and recurses once
per nested array or inline table, so a 200 MB file is read whole and ``a = [[[[...]]]]`` a few thousand
deep raises RecursionError. Both are refused up front with one line: files over ``MAX_BYTES`` by their
size on disk, text nested deeper than ``MAX_DEPTH`` by a scan of its brackets and braces outside
strings and comments.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

MAX_BYTES = 1 << 20    # 1 MiB: a robot file is ~5 kB
MAX_DEPTH = 32         # nested arrays / inline tables (a robot file needs 1)


class TomlFileError(ValueError):
    """The file is too large, too deeply nested or not valid TOML."""


def read_toml(path: str | Path, *, max_bytes: int = MAX_BYTES, max_depth: int = MAX_DEPTH) -> dict[str, Any]:
    """The parsed file; TomlFileError (one line naming the file) if it is refused or invalid."""
    p = Path(path)
    size = p.stat().st_size
    if size > max_bytes:
        raise TomlFileError(f"{p}: {size} bytes is larger than the {max_bytes} bytes a description may have")
    with p.open("rb") as handle:
        raw = handle.read(max_bytes + 1)   # the file may have grown since stat
    if len(raw) > max_bytes:
        raise TomlFileError(f"{p}: larger than the {max_bytes} bytes a description may have")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise TomlFileError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return loads(text, source=str(p), max_depth=max_depth)


def loads(text: str, *, source: str = "<text>", max_depth: int = MAX_DEPTH) -> dict[str, Any]:
    depth = nesting_depth(text)
    if depth > max_depth:
        raise TomlFileError(f"{source}: arrays or inline tables nested {depth} deep; at most {max_depth} allowed")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TomlFileError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:   # pragma: no cover - the depth scan refuses this first
        raise TomlFileError(f"{source}: nested too deeply to parse") from None


def nesting_depth(text: str) -> int:
    """Deepest nesting of ``[``/``{`` in values (table headers count 1), skipping strings and comments."""
    depth = deepest = 0
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c == "#":
            i = _line_end(text, i)
            continue
        if c in "\"'":
            i = _string_end(text, i)
            continue
        if c in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif c in "]}":
            depth = max(depth - 1, 0)
        i += 1
    return deepest


def _line_end(text: str, i: int) -> int:
    end = text.find("\n", i)
    return len(text) if end < 0 else end


def _string_end(text: str, i: int) -> int:
    """Index just past the string starting at ``i`` (basic, literal, or either multi-line form)."""
    quote = text[i]
    if text.startswith(quote * 3, i):
        end = text.find(quote * 3, i + 3)
        while quote == '"' and end > 0 and _escaped(text, end):
            end = text.find(quote * 3, end + 1)
        return len(text) if end < 0 else end + 3
    j = i + 1
    while j < len(text) and text[j] not in (quote, "\n"):
        j += 2 if quote == '"' and text[j] == "\\" else 1
    return j + 1


def _escaped(text: str, i: int) -> bool:
    backslashes = 0
    while i - 1 - backslashes >= 0 and text[i - 1 - backslashes] == "\\":
        backslashes += 1
    return backslashes % 2 == 1
