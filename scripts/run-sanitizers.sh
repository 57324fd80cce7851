#!/usr/bin/env bash
# Sanitizer part of CI (docs/testing.md):
#   1. Debug (_GLIBCXX_ASSERTIONS) + ASan + UBSan, every target but the
#      benchmarks, running the unit and integration labels;
#   2. TSan, only the daemon's test targets and the daemon, running the
#      daemon's unit tests (its threads, queues, stop and signal handling).
# Any sanitizer report aborts the test that raised it. Tests that cannot run
# under a sanitizer are skipped by CMake (cmake/Sanitizers.cmake) with the reason.
#   CNCFNN_SANITIZE_STAGES="asan tsan" (default both) picks the stages.
set -euo pipefail
cd "$(dirname "$0")/.."

jobs=$(nproc)
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
common=(-G Ninja -DCMAKE_BUILD_TYPE=Debug -DCNCFNN_WERROR=ON -DCNCFNN_BUILD_BENCHMARKS=OFF "${launcher[@]}")
stages=${CNCFNN_SANITIZE_STAGES:-asan tsan}

# LCM over udpm (the daemon's integration tests) needs a multicast route, even on loopback.
if ! ip route show | grep -q '^239.255.0.0/16'; then
  if [ "$(id -u)" -eq 0 ]; then ip route replace 239.255.0.0/16 dev lo; else sudo ip route replace 239.255.0.0/16 dev lo; fi
fi

# detect_leaks: LeakSanitizer too; abort_on_error: a core-dump-style abort
# that ctest reports as a failure with the report above it.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp}

start=$SECONDS
if [[ " $stages " == *" asan "* ]]; then
  b=${CNCFNN_ASAN_BUILD_DIR:-build-asan}
  cmake -S . -B "$b" "${common[@]}" -DCNCFNN_SANITIZE=address,undefined
  cmake --build "$b" -j"$jobs"
  ctest --test-dir "$b" --output-on-failure -j"$jobs" -L 'unit|integration'
  echo "run-sanitizers: asan+ubsan stage done at $((SECONDS - start)) s"
fi
if [[ " $stages " == *" tsan "* ]]; then
  b=${CNCFNN_TSAN_BUILD_DIR:-build-tsan}
  cmake -S . -B "$b" "${common[@]}" -DCNCFNN_SANITIZE=thread
  # The daemon's tests and what they run (Ninja's per-folder "all"); nothing else.
  cmake --build "$b" -j"$jobs" --target tests/daemon/all
  # The unit tests registered in tests/daemon/ (the targets built above): the
  # loop, queues, notifier, stop, signals and cycle in one process. Not the
  # integration label: it runs the real daemon against its 1 ms deadlines,
  # which the TSan build (5-15x slower) cannot keep; those run under ASan.
  ctest --test-dir "$b/tests/daemon" --output-on-failure -j"$jobs" -L unit
  echo "run-sanitizers: tsan stage done at $((SECONDS - start)) s"
fi
