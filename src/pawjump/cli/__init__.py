"""pawjump command line (Typer): ``app`` and ``main``; each command group (``sim``, ``optimize``,
``analysis``, ``simple``) registers its own commands, this module only wires them. Parsing and printing only."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="pawjump",
    help="Simulate, optimize and explain jumps of wheeled-leg quadruped robots (default robot: PAW).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _register_commands() -> None:
    # One module per command group, each with `register(app)`. They keep their library imports inside
    # the commands (lazy imports, for start-up cost), so `pawjump --help` loads no MuJoCo, numba or Optuna.
    from pawjump.cli import analysis, optimize, robot, sim, simple

    for group in (sim, optimize, analysis, simple, robot):
        group.register(app)


_register_commands()


def main() -> None:
    app()
