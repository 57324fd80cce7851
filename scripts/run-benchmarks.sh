#!/usr/bin/env bash
# Builds (Release) and runs the core benchmarks, cncfnn beside fuzzylite 6.
# CNCFNN_BENCH=sim runs the simulator's force-model benchmark instead.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
build=${CNCFNN_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
bench=${CNCFNN_BENCH:-core}_benchmark
cmake --build "$build" --target "$bench" -j"$(nproc)"
"$build/bench/$bench" "$@"
