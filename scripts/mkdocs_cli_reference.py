"""mkdocs hook (mkdocs.yml ``hooks``): adds ``cli.md``, the command line reference generated from the
Typer app (`pawjump.cli.reference.markdown`), to every docs build. Nothing is written into docs/: the page
is the app's help as it is at build time, never a copy that could fall behind."""

from mkdocs.structure.files import File


def on_files(files, config):
    from pawjump.cli.reference import markdown

    files.append(File.generated(config, "cli.md", content=markdown()))
    return files
