"""pawjump command line (Typer). Each area registers its own commands; this module only wires them."""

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
    # Each area owns a `commands` module with `register(app)`; imports stay inside so `--help` is quick.
    from pawjump import commands_sim

    commands_sim.register(app)

    from pawjump import commands_optimize

    commands_optimize.register(app)

    from pawjump import commands_analysis

    commands_analysis.register(app)

    from pawjump import commands_simple

    commands_simple.register(app)

    from pawjump import commands_export

    commands_export.register(app)


_register_commands()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
