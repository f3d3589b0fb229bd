"""What every command that writes files prints about them."""

from __future__ import annotations

from typing import Iterable

import typer


def print_written(written: Iterable, *, as_json: bool) -> None:
    """One ``wrote PATH: CAPTION`` line per figure written (``pawjump.viz.captions.WrittenFile``): on stdout,
    or on stderr beside ``--json`` so that stdout stays one JSON object."""
    for w in written:
        typer.echo(w.line(), err=as_json)
