#!/usr/bin/env bash
# Builds (Release) and runs the core benchmarks, cncfnn beside fuzzylite 6.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
build=${CNCFNN_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" --target core_benchmark -j"$(nproc)"
"$build/bench/core_benchmark" "$@"
