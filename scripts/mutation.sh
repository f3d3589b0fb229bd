#!/usr/bin/env bash
# Mutation testing of src/pawjump/metrics/jump.py and src/pawjump/plant/drivetrain.py with cosmic-ray.
# Runs in a throwaway copy of the tree (the working tree is never mutated), with only the fast tests that
# cover each module (constructed traces and the drivetrain kernels, no MuJoCo run).
# Usage: scripts/mutation.sh [metrics|drivetrain ...]   (default: both). Needs the `mutation` extra.
# SAMPLE=N keeps a seeded random sample of N mutants per module (SEED=0 by default): a full metrics/jump.py
# run is ~660 mutants at 3-15 s each depending on the machine's load.
# Prints cr-report per module; the sessions are kept in $OUT (default: a temp folder) for cr-html.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${VENV:-$ROOT/.venv}/bin
OUT=${OUT:-$(mktemp -d -t pawjump-mutation.XXXX)}
declare -A TESTS=(
  [metrics]="tests/sim/test_metric_rules.py tests/sim/test_metrics.py"
  [drivetrain]="tests/sim/test_drivetrain_laws.py tests/sim/test_drivetrain.py"
)
MODULES=("$@")
[ ${#MODULES[@]} -gt 0 ] || MODULES=(metrics drivetrain)
for mod in "${MODULES[@]}"; do
  [ -n "${TESTS[$mod]:-}" ] || { echo "module: unknown '$mod'; allowed: ${!TESTS[*]}" >&2; exit 2; }
  work="$OUT/$mod"
  rm -rf "$work" && mkdir -p "$work"
  cp -r "$ROOT/src" "$ROOT/tests" "$ROOT/pyproject.toml" "$work/"
  sed "s#MODULE#$mod#; s#TESTS#${TESTS[$mod]}#" "$ROOT/scripts/mutation.toml" > "$work/session.toml"
  (
    cd "$work"
    # bounds-checked numba: a mutant indexing past an array raises instead of reading stray memory
    export PYTHONPATH=src MPLBACKEND=Agg NUMBA_CACHE_DIR="$work/.numba" NUMBA_BOUNDSCHECK=1 PATH="$BIN:$PATH"
    cosmic-ray init session.toml session.sqlite
    cr-filter-operators session.sqlite session.toml
    [ -z "${SAMPLE:-}" ] || python "$ROOT/scripts/mutation_sample.py" session.sqlite "$SAMPLE" "${SEED:-0}"
    cosmic-ray baseline session.toml
    nice -n 5 cosmic-ray exec session.toml session.sqlite
    cr-report session.sqlite --show-pending | tail -n 4
  )
  echo "$mod: session $work/session.sqlite"
done
