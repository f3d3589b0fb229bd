"""CLI commands of the co-simulation: simulate, standup, standing-jump, animate."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    pass
