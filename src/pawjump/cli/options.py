"""The option helpers the commands share: ``NAME=VALUE`` assignments and which options were given."""

from __future__ import annotations

import math

import typer

from pawjump.parameters import ParameterError

ROBOT_HELP = "Robot: paw, paw-light-drive, wlq-light or a TOML file [default: paw]."


def parse_assignments(items: list[str] | None) -> dict[str, float]:
    """Parse ``NAME=VALUE`` strings into floats; the error names the offending item."""
    out: dict[str, float] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(f"--set {item!r}: expected NAME=VALUE")
        try:
            number = float(value)
        except ValueError:
            raise ParameterError(f"{name}: expected a number, got {value!r}") from None
        if not math.isfinite(number):
            raise ParameterError(f"{name}: must be finite, got {value}")
        out[name] = number
    return out


def scene_options_given(ctx: typer.Context, **values) -> dict:
    """Those of the scene options ``values`` (`pawjump.behaviours.presets.SCENE_OPTIONS` names) given on the
    command line, with their values."""
    # by name: Typer carries its own copy of click, whose ParameterSource is not click.core's
    return {name: value for name, value in values.items()
            if getattr(ctx.get_parameter_source(name), "name", None) == "COMMANDLINE"}
