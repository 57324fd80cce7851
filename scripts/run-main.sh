#!/usr/bin/env bash
# The main job: installs the dependencies, builds, and runs the daemon cncfnnd
# on the embedded simulation (emulated Kistler/charge amplifier/PCL-818HG
# chain and simulated FANUC, the paper's set-up) with the shipped example
# config, publishing telemetry over LCM.
#   scripts/run-main.sh [SECONDS]     default 40 s (one program and a bit); 0 = until Ctrl-C
# Watch it live from another terminal with scripts/lcm-spy.sh, or record it:
#   lcm-logger --lcm-url='udpm://239.255.76.67:7667?ttl=0' out/cncfnnd.lcmlog
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-40}
./scripts/install-deps.sh
build=${CNCFNN_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCNCFNN_WERROR=ON
cmake --build "$build" -j"$(nproc)" --target cncfnnd
# LCM over udpm needs a multicast route, even on loopback.
if ! ip route show | grep -q '^239.255.0.0/16'; then
  if [ "$(id -u)" -eq 0 ]; then ip route replace 239.255.0.0/16 dev lo; else sudo ip route replace 239.255.0.0/16 dev lo; fi
fi
state=out/state
mkdir -p "$state"
args=(--config config/cncfnnd.yaml --state-dir "$state" --latency-report out/latency.txt)
if [ "$secs" != "0" ]; then args+=(--run-for-s "$secs"); fi
echo "run-main: cncfnnd ${args[*]}"
exec "$build/daemon/cncfnnd" "${args[@]}"
