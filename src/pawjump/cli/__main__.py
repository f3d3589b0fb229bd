"""``python -m pawjump.cli``: the same command line as the ``pawjump`` console script."""

from pawjump.cli import main

main()
