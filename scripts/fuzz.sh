#!/usr/bin/env bash
# libFuzzer runs of the parsers (docs/testing.md).
#   scripts/fuzz.sh [SECONDS] [TARGET...]   each target SECONDS long (default 600)
#   scripts/fuzz.sh --smoke                 CI: every target CNCFNN_FUZZ_SMOKE_SECONDS (default 60) long
# Targets: yaml_reader daemon_config scenario model_text can_protocol (default: all).
# Builds with clang in its own directory (CNCFNN_FUZZ_BUILD_DIR, default
# build-fuzz), ASan and UBSan on, beside the normal gcc build. Each target
# starts from fuzz/corpus/TARGET and keeps what it finds in
# BUILD/corpus/TARGET; a crash leaves BUILD/artifacts/TARGET-crash-* and makes
# the script exit non-zero after the other targets ran. Targets run one per
# core at a time.
set -euo pipefail
cd "$(dirname "$0")/.."

all=(yaml_reader daemon_config scenario model_text can_protocol)
seconds=600
if [ "${1:-}" = "--smoke" ]; then
  seconds=${CNCFNN_FUZZ_SMOKE_SECONDS:-60}
  shift
elif [[ "${1:-}" =~ ^[0-9]+$ ]]; then
  seconds=$1
  shift
fi
targets=("$@")
[ "${#targets[@]}" -eq 0 ] && targets=("${all[@]}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz.sh: unknown target $t (known: ${all[*]})" >&2; exit 2; }
done

build=${CNCFNN_FUZZ_BUILD_DIR:-build-fuzz}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" \
  -DCMAKE_CXX_COMPILER=clang++ -DCNCFNN_FUZZ=ON -DCNCFNN_SANITIZE=address,undefined \
  -DCNCFNN_BUILD_TESTS=OFF -DCNCFNN_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# One target per core at a time (each libFuzzer run is one process on one core).
run_target() {
  local t=$1 corpus="$build/corpus/$1"
  mkdir -p "$corpus" "$build/artifacts"
  local rc=0
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$build/artifacts/$t-" "$corpus" "fuzz/corpus/$t" 2>"$build/fuzz_$t.log" || rc=$?
  echo "$rc" >"$build/fuzz_$t.rc"
}
parallel=$(nproc)
running=0
for t in "${targets[@]}"; do
  echo "== fuzz_$t: $seconds s"
  run_target "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait
# Reports in target order; runs went on past a crash in one target so that one report covers all five.
failed=()
for t in "${targets[@]}"; do
  echo "== fuzz_$t"
  if [ "$(cat "$build/fuzz_$t.rc")" != 0 ]; then
    failed+=("$t")
    tail -60 "$build/fuzz_$t.log"
  fi
  grep -E '^stat::number_of_executed_units|^stat::new_units_added|^Done' "$build/fuzz_$t.log" || true
done
if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz.sh: crashes in ${failed[*]} (inputs in $build/artifacts/)" >&2
  exit 1
fi
echo "fuzz.sh: ${#targets[@]} targets, $seconds s each, no crash"
