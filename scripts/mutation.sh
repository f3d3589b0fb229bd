#!/usr/bin/env bash
# Mutation testing with cosmic-ray (the `mutation` extra: pip install -e '.[mutation]').
#
# Usage: scripts/mutation.sh [MODULE ...]; the default is the set of issue 24, which fits BUDGET_S:
#   outcomes (the scene outcomes, metrics/outcome.py), ga, response_surface, global_sensitivity, lease,
#   design, perturb, flight_law, edge_timing. Also: metrics (the jump metrics, metrics/jump.py), flight
#   (flight and contact detection, metrics/flight.py), drivetrain.
# Each module runs in its own throwaway copy of the tree (the working tree is never mutated), with only
# the fast tests that cover it (no MuJoCo time loop: every mutant changes the package's numba stamp,
# pawjump/plant/jit.py, so a test that simulates would recompile every kernel, ~50 s, per mutant).
#
# Budget: BUDGET_S (default 1200 s, the whole run) with JOBS modules at once (default 2). Each module gets
# BUDGET_S * JOBS / (number of modules) s; after its baseline (the tests on the unmutated copy, timed) it
# keeps a seeded uniform random sample (scripts/mutation_sample.py, SEED=0) of as many mutants as fit the
# rest of its share at 1.25 baselines each, at least MIN_SAMPLE (5), and `cosmic-ray exec` is stopped at
# the end of its share (what ran is kept; the rest stays pending). SAMPLE=N fixes the sample size instead,
# SAMPLE=all runs every mutant (no time limit). The per-mutant timeout is 3 baselines (at least 30 s): a
# timeout counts as killed in cosmic-ray, so the summary lists timeouts apart.
# Operators left out (scripts/mutation.toml): arithmetic -> bitwise/shift/modulo/power/floor-division and
# comparisons -> `is`/`is not`.
# Prints one summary line per module (scripts/mutation_summary.py) and each survivor's diff; the sessions
# are kept in $OUT (default: a temp folder) for cr-report / cr-html.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${VENV:-$ROOT/.venv}/bin
declare -A PATHS=(
  [outcomes]=metrics/outcome [metrics]=metrics/jump [flight]=metrics/flight [drivetrain]=plant/drivetrain [ga]=optimize/ga
  [response_surface]=analysis/response_surface [global_sensitivity]=analysis/global_sensitivity
  [lease]=study/lease [design]=robot/design [perturb]=runs/perturb [flight_law]=plant/flight_law
  [edge_timing]=runs/edge_timing
)
declare -A TESTS=(
  [outcomes]="tests/metrics/test_outcome_metrics.py"
  [metrics]="tests/metrics/test_metric_rules.py tests/metrics/test_metrics.py tests/metrics/test_outcome_metrics.py"
  [flight]="tests/metrics/test_metric_rules.py tests/metrics/test_metrics.py tests/metrics/test_outcome_metrics.py"
  [drivetrain]="tests/plant/test_drivetrain_laws.py tests/plant/test_drivetrain.py"
  [ga]="tests/optimize/test_ga.py"
  [response_surface]="tests/analysis/test_response_surface.py"
  [global_sensitivity]="tests/analysis/test_global_sensitivity.py"
  [lease]="tests/optimize/test_lease.py -k 'not second_writer'"
  [design]="tests/robot/test_design_scaling.py -k 'not reproduces'"
  [perturb]="tests/runs/test_perturb.py -k 'not robustness'"
  [flight_law]="tests/plant/test_flight_law.py -k 'not simulation and not zero_law and not stairs and not registry and not step_search'"
  [edge_timing]="tests/runs/test_edge_timing.py"
)
# a module restricted to a section: the regex of the section's first line (mutants from there to the end)
declare -A FROM=()
DEFAULT=(outcomes ga response_surface global_sensitivity lease design perturb flight_law edge_timing)

run_one() {   # run_one MODULE SHARE_S: one module's session in $OUT/MODULE, its log in $OUT/MODULE.log
  local mod=$1 share=$2 work="$OUT/$1" start base timeout n lines="" section=""
  start=$(date +%s)
  rm -rf "$work" && mkdir -p "$work"
  cp -r "$ROOT/src" "$ROOT/tests" "$ROOT/pyproject.toml" "$work/"
  sed "s#MODULE#${PATHS[$mod]}#; s#TESTS#${TESTS[$mod]}#" "$ROOT/scripts/mutation.toml" > "$work/session.toml"
  cd "$work"
  # bounds-checked numba: a mutant indexing past an array raises instead of reading stray memory
  export PYTHONPATH=src MPLBACKEND=Agg NUMBA_CACHE_DIR="$work/.numba" NUMBA_BOUNDSCHECK=1 PATH="$BIN:$PATH"
  if [ -n "${FROM[$mod]:-}" ]; then
    section=$(grep -n -m1 -E "${FROM[$mod]}" "src/pawjump/${PATHS[$mod]}.py" | cut -d: -f1)
    lines="--lines $section:"
  fi
  cosmic-ray init session.toml session.sqlite
  cr-filter-operators session.sqlite session.toml
  local t0; t0=$(date +%s)
  cosmic-ray baseline session.toml
  base=$(( $(date +%s) - t0 )); base=$(( base > 1 ? base : 1 ))
  timeout=$(( 3 * base > 30 ? 3 * base : 30 ))
  sed -i "s/^timeout = .*/timeout = $timeout.0/" session.toml
  if [ "${SAMPLE:-}" = all ]; then
    n=all
  elif [ -n "${SAMPLE:-}" ]; then
    n=$SAMPLE
  else
    n=$(( (share - ($(date +%s) - start)) * 4 / (5 * base) ))
    n=$(( n > ${MIN_SAMPLE:-5} ? n : ${MIN_SAMPLE:-5} ))
  fi
  # shellcheck disable=SC2086
  python "$ROOT/scripts/mutation_sample.py" session.sqlite "$n" "${SEED:-0}" $lines
  echo "$mod: baseline ${base} s, mutant timeout ${timeout} s, share ${share} s"
  if [ "$n" = all ] || [ -n "${SAMPLE:-}" ]; then
    nice -n 5 cosmic-ray exec session.toml session.sqlite
  else
    local left=$(( share - ($(date +%s) - start) ))
    timeout -k 10 $(( left > base ? left : base )) nice -n 5 cosmic-ray exec session.toml session.sqlite \
      || echo "$mod: stopped at the end of its share; the mutants not run stay pending"
  fi
  python "$ROOT/scripts/mutation_summary.py" session.sqlite --name "$mod: ${PATHS[$mod]}.py${lines:+ from line ${section}}"
}

if [ "${1:-}" = --one ]; then   # internal: one module (called in parallel below)
  OUT=$2 run_one "$3" "$4" > "$2/$3.log" 2>&1 || { echo "$3: failed, see $2/$3.log" >&2; exit 1; }
  exit 0
fi

OUT=${OUT:-$(mktemp -d -t pawjump-mutation.XXXX)}
mkdir -p "$OUT"
MODULES=("$@")
[ ${#MODULES[@]} -gt 0 ] || MODULES=("${DEFAULT[@]}")
for mod in "${MODULES[@]}"; do
  [ -n "${TESTS[$mod]:-}" ] || { echo "module: unknown '$mod'; allowed: ${!TESTS[*]}" >&2; exit 2; }
done
JOBS=${JOBS:-2}
SHARE=$(( ${BUDGET_S:-1200} * JOBS / ${#MODULES[@]} ))
echo "mutation: ${#MODULES[@]} modules, $JOBS at once, ${SHARE} s each; sessions in $OUT"
status=0
printf '%s\n' "${MODULES[@]}" | xargs -P "$JOBS" -I{} "$0" --one "$OUT" {} "$SHARE" || status=$?
for mod in "${MODULES[@]}"; do
  sed -n '/^== /,$p' "$OUT/$mod.log" 2>/dev/null || echo "$mod: no summary (see $OUT/$mod.log)"
done
exit $status
