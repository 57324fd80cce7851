#!/usr/bin/env bash
# Installs the dependencies, builds (Release, warnings as errors) and runs every
# test, the hardware-in-the-loop (hil) label included.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
build=${CNCFNN_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCNCFNN_WERROR=ON
cmake --build "$build" -j"$(nproc)"
# LCM over udpm (the daemon's integration tests) needs a multicast route, even on loopback.
if ! ip route show | grep -q '^239.255.0.0/16'; then
  if [ "$(id -u)" -eq 0 ]; then ip route replace 239.255.0.0/16 dev lo; else sudo ip route replace 239.255.0.0/16 dev lo; fi
fi
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "$@"
