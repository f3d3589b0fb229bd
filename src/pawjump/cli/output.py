"""What every command that writes files prints about them."""

from __future__ import annotations

from typing import Iterable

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
