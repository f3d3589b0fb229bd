#!/usr/bin/env bash
# Set up (if needed) and run the main job on the default PAW: the thesis genetic algorithm.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/pawjump ] || bash scripts/setup.sh
export MPLBACKEND=Agg
.venv/bin/pawjump optimize "$@"
