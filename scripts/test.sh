#!/usr/bin/env bash
# Set up (if needed) and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/pawjump ] || bash scripts/setup.sh
.venv/bin/python -c "import hypothesis, psycopg, mkdocs, imageio_ffmpeg, pyarrow, pydrake" 2>/dev/null || .venv/bin/python -m pip install -q -e ".[test,gp,docs,drake]"
# PostgreSQL for the multi-writer test: installed from Debian's packages if missing (fast when present);
# without it that test is skipped with its reason.
bash scripts/postgres.sh install || echo "test.sh: PostgreSQL unavailable; its tests will be skipped" >&2
export MPLBACKEND=Agg
.venv/bin/python -m pytest -q "$@"
