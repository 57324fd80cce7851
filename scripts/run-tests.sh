#!/usr/bin/env bash
# Installs the dependencies, builds (Release, warnings as errors) and runs every
# test, the hardware-in-the-loop (hil) label included.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
build=${CNCFNN_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCNCFNN_WERROR=ON
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "$@"
