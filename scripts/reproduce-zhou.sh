#!/usr/bin/env bash
# Reproduces the milling experiments of Zhou, Li and Jin (Figs. 5-14) in the
# simulator, as docs/reproduction.md reports them:
#   1. the paper's protocol: fnn on fig05, fig09, fig12 in that order, each run
#      warm-started from the model the run before learned;
#   2. every controller side by side on each scenario (cncfnn-sim compare,
#      with the loop's overshoot floor);
#   3. PNG figures of the warm-started runs (scripts/plot-trace.sh).
# Usage: scripts/reproduce-zhou.sh [BUILD_DIR] [OUT_DIR]
#   defaults: build, build/reproduction (docs/reproduction/ holds a copy).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=${2:-$build/reproduction}
sim=$build/tools/cncfnn-sim
[[ -x $sim ]] || { echo "$0: $sim not built (cmake --build $build)" >&2; exit 2; }
mkdir -p "$out/warm" "$out/compare"
scenarios=("$root/scenarios/fig05_depth_steps_up.yaml" "$root/scenarios/fig09_depth_up_down.yaml"
           "$root/scenarios/fig12_ramp_gap.yaml")

echo "== 1. warm-started fnn runs (the paper's protocol)"
"$sim" run --controller fnn --warm-start --out-dir "$out/warm" --model-out "$out/warm/model-after-fig12.fnn" \
  "${scenarios[@]}" > "$out/warm/summaries.json"
python3 - "$out/warm" <<'PY'
import json, sys, pathlib
d = pathlib.Path(sys.argv[1])
print("| run | scenario | EBP learning time [ms] | SN learning time [ms] | mean overshoot [%] | max overshoot [%] | steady-state abs error [%] | machining time [s] | peak force [N] |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
for i, s in enumerate(["fig05", "fig09", "fig12"], 1):
    j = json.loads((d / f"{s}-fnn.json").read_text())
    ms = lambda v: "not reached" if v is None or v < 0 else f"{v * 1000:.0f}"
    print(f"| {i} | {s} | {ms(j['learning_time_ebp_s'])} | {ms(j['learning_time_sn_s'])} | "
          f"{j['mean_overshoot_pct']:.1f} | {j['max_overshoot_pct']:.1f} | {j['steady_state_abs_error_pct']:.2f} | "
          f"{j['machining_time_s']:.1f} | {j['peak_force_n']:.0f} |")
PY

echo "== 2. every controller on each scenario (cold start)"
for s in "${scenarios[@]}"; do
  name=$(basename "$s" .yaml)
  "$sim" compare "$s" --no-trace --out-dir "$out/compare" --markdown "$out/compare/$name.md" > /dev/null
  echo "-- $name"
  cat "$out/compare/$name.md"
done

echo "== 3. figures"
if command -v gnuplot > /dev/null; then
  for s in fig05 fig09 fig12; do "$root/scripts/plot-trace.sh" "$out/warm/$s-fnn.csv" "$out/warm/$s-fnn"; done
  ls "$out"/warm/*.png
else
  echo "gnuplot not found: no figures (scripts/install-deps.sh installs it)"
fi
