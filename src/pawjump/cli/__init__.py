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
    rich_markup_mode=None,   # help text is plain: units in brackets ("[s]") and URLs show as written
)


def _print_version(value: bool) -> None:
    if value:
        from pawjump import __version__

        print(f"pawjump {__version__}")
        raise typer.Exit()


@app.callback()
def _main_options(
    version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Simulate, optimize and explain jumps of wheeled-leg quadruped robots (default robot: PAW)."""


def _register_commands() -> None:
    # One module per command group, each with `register(app)`. They keep their library imports inside
    # the commands (lazy imports, for start-up cost), so `pawjump --help` loads no MuJoCo, numba or Optuna.
    from pawjump.cli import analysis, calibrate, export, optimize, robot, search, sim, simple

    for group in (sim, optimize, search, analysis, simple, robot, export, calibrate):
        group.register(app)


_register_commands()


def main() -> None:
    app()
