#!/usr/bin/env bash
# Set up (if needed) and run the main job on the default PAW: the thesis genetic algorithm (population 30,
# 50 generations) over every jump parameter's physical limits (`--bounds wide`), seeded with the
# `physical-wide` preset. With Table 5.4's bounds the bundled PAW does not take off (docs/calibration.md:
# the thesis's timing brakes while the chassis is lifted off its rear wheels), so the main job searches the
# wider, physically allowed timing. Then the best jump is simulated again with its thesis-style figures and
# an animation, and one line compares it with the thesis.
# Results in out/quickstart/: the Optuna study (quickstart.db; optuna-dashboard opens it), convergence.png,
# best/ (the figures), jump.gif and best.json. Run it again to resume or re-show the result.
set -euo pipefail
cd "$(dirname "$0")/.."
# The main job needs the package alone (no test, gp or docs extras: scripts/test.sh installs those).
[ -x .venv/bin/pawjump ] || bash scripts/setup.sh main
export MPLBACKEND=Agg
out=out/quickstart
mkdir -p "$out"
args=(--bounds wide --start physical-wide --storage "sqlite:///$out/quickstart.db" --study paw-ga-wide --plot "$out")
[ -f "$out/quickstart.db" ] && args+=(--resume)
.venv/bin/pawjump optimize "${args[@]}" "$@" --json > "$out/optimize.json"
# the best jump's eight parameters as --set options
mapfile -t sets < <(.venv/bin/python -c "
import json, sys
best = json.load(open(sys.argv[1]))['best_jump_params']
print('\n'.join(f'--set={name}={value!r}' for name, value in best.items()))" "$out/optimize.json")
.venv/bin/pawjump simulate "${sets[@]}" --plot "$out/best" --json > "$out/best.json"
.venv/bin/pawjump animate "${sets[@]}" --fps 25 --out "$out/jump.gif" > /dev/null
.venv/bin/python - "$out/optimize.json" "$out/best.json" <<'PY'
import json, sys
opt, best = (json.load(open(p)) for p in sys.argv[1:3])
tyre, hub = best["jump_height_m"] * 1000, (best.get("jump_height_hub_m") or 0.0) * 1000
took_off = best.get("takeoff_time_s") is not None
print(f"quickstart: {opt['evaluations']} jumps evaluated; the best jump on the bundled PAW "
      f"{'takes off at %.3f s and ' % best['takeoff_time_s'] if took_off else 'does not take off: '}"
      f"clears {tyre:.0f} mm (tyre paths; {hub:.0f} mm on the hub paths) with timing outside Table 5.4, "
      f"against the thesis's simulated 166 mm and the real robot's 168 mm with Table 5.5's timing "
      f"({tyre / 166:.0%} of the thesis). Figures: out/quickstart/best/, animation: out/quickstart/jump.gif")
sys.exit(0 if took_off else 1)
PY
