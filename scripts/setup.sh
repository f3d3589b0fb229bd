#!/usr/bin/env bash
# Create .venv and install pawjump: `bash scripts/setup.sh` with its test, GP-optimizer and docs extras
# (what scripts/test.sh and the docs build need); `bash scripts/setup.sh main` the package alone (what the
# main job, scripts/quickstart.sh, and every command need: no pytest, PyTorch or mkdocs).
set -euo pipefail
cd "$(dirname "$0")/.."
extras="[test,gp,docs]"
[ "${1:-}" = "main" ] && extras=""
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".${extras}"
