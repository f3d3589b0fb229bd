#!/usr/bin/env bash
# Set up (if needed) and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/pawjump ] || bash scripts/setup.sh
export MPLBACKEND=Agg
.venv/bin/python -m pytest -q "$@"
