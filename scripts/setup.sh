#!/usr/bin/env bash
# Create .venv and install pawjump with its test, GP-optimizer and docs dependencies.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[test,gp,docs]"
