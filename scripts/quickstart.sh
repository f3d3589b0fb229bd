#!/usr/bin/env bash
# Set up (if needed) and run the main job on the default PAW: the thesis genetic algorithm
# (population 30, 50 generations). Results: out/quickstart.db (an Optuna study, open it with
# optuna-dashboard) and out/quickstart/convergence.png. Run it again to resume or re-show the result.
set -euo pipefail
cd "$(dirname "$0")/.."
# The main job needs the package alone (no test, gp or docs extras: scripts/test.sh installs those).
[ -x .venv/bin/pawjump ] || bash scripts/setup.sh main
export MPLBACKEND=Agg
mkdir -p out
args=(--storage sqlite:///out/quickstart.db --study paw-ga --plot out/quickstart)
[ -f out/quickstart.db ] && args+=(--resume)
.venv/bin/pawjump optimize "${args[@]}" "$@"
