"""The helpers every command shares: what it prints about the files it writes, its one-line errors and
exit status, and JSON-safe values."""

from __future__ import annotations

import math
from typing import Any, Iterable, NoReturn

import typer


def print_written(written: Iterable, *, as_json: bool) -> None:
    """One ``wrote PATH: CAPTION`` line per figure written (``pawjump.viz.captions.WrittenFile``): on stdout,
    or on stderr beside ``--json`` so that stdout stays one JSON object."""
    for w in written:
        typer.echo(w.line(), err=as_json)


def error_message(message: object) -> str:
    """The text of an ``error:`` line: one line, every storage password masked (``study.urls.mask_url``).
    It is printed as plain text, never read as Rich markup, so a ``[/x]`` in a path shows as written."""
    from pawjump.study.urls import mask_url

    lines = [line.strip() for line in mask_url(message).strip().splitlines() if line.strip()]
    return " ".join(lines) or "unknown error"


def print_error(message: object, *, console=None) -> None:
    """``error: MESSAGE`` on stderr (or on ``console``), as :func:`error_message` shapes it."""
    from rich.console import Console
    from rich.text import Text

    console = console or Console(stderr=True, soft_wrap=True, markup=False, emoji=False)
    console.print(Text.assemble(("error:", "bold red"), " ", error_message(message)), highlight=False, soft_wrap=True)


def fail(message: object, code: int = 2) -> NoReturn:
    """``error: MESSAGE`` on stderr (:func:`print_error`) and exit status ``code`` (2: bad input)."""
    print_error(message)
    raise typer.Exit(code=code)


def jsonable(value: Any) -> Any:
    """``value`` made JSON-safe: NaN and inf -> None, NumPy scalars -> Python, tuples -> lists, keys -> str."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
