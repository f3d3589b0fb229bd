"""The CLI reference page, generated from the Typer app: every command, its help and every option.

``python -m pawjump.cli.reference`` prints it as Markdown; the docs build (the mkdocs hook
``scripts/mkdocs_cli_reference.py``) adds it as ``cli.md``, so the page is always the app's own help,
never a copy.
"""

from __future__ import annotations

import typer


def _commands(group, ctx, prefix: str):
    """(full name, command, context) of every command under the click group ``group`` (Typer's own copy of
    click, so nothing here names click's classes), in the order ``--help`` lists them."""
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        if cmd is None or getattr(cmd, "hidden", False):
            continue
        sub = cmd.context_class(cmd, info_name=name, parent=ctx)
        if hasattr(cmd, "list_commands"):
            yield from _commands(cmd, sub, f"{prefix}{name} ")
        else:
            yield f"{prefix}{name}", cmd, sub


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def markdown(app: typer.Typer | None = None) -> str:
    """The reference page of ``app`` (default: ``pawjump.cli.app``) as Markdown."""
    if app is None:
        from pawjump.cli import app
    root = typer.main.get_command(app)
    ctx = root.context_class(root, info_name="pawjump")
    lines = ["# Command line reference", "",
             "Generated from the Typer app (`pawjump.cli.reference`) at each docs build: the same text as "
             "`pawjump COMMAND --help`. Every `--preset` takes any preset of `pawjump.PRESETS` (a jump-parameter "
             "preset or a behaviour preset with its robot and scene); `--json` prints one JSON object on stdout.", ""]
    commands = list(_commands(root, ctx, ""))
    lines += ["| command | what it does |", "|---|---|"]
    for name, cmd, _ in commands:
        anchor = "pawjump-" + name.replace(" ", "-")   # the heading's id (mkdocs' toc slug)
        lines.append(f"| [`pawjump {name}`](#{anchor}) | {_cell(cmd.get_short_help_str(limit=120))} |")
    lines.append("")
    for name, cmd, sub in commands:
        usage = " ".join(cmd.collect_usage_pieces(sub))
        lines += [f"## pawjump {name}", "", "```", f"pawjump {name} {usage}".rstrip(), "```", ""]
        for paragraph in (cmd.help or "").strip().split("\n\n"):
            if paragraph.strip():
                lines += [" ".join(paragraph.split()), ""]
        rows = [p.get_help_record(sub) for p in cmd.get_params(sub)]
        rows = [r for r in rows if r is not None]
        if rows:
            lines += ["| option | help |", "|---|---|"]
            lines += [f"| `{_cell(opt)}` | {_cell(text)} |" for opt, text in rows]
            lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def main() -> None:
    print(markdown(), end="")


if __name__ == "__main__":
    main()
