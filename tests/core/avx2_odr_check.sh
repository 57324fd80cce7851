#!/usr/bin/env sh
# The AVX2 translation units must define no weak (inline or template)
# symbols: the linker could pick such a copy, with AVX instructions, for
# baseline code (ODR). Arguments: the object files of cncfnn_core.
set -eu
found=0
for o in "$@"; do
  case "$o" in *_avx2.cpp.o | *_avx2.cpp.obj) ;; *) continue ;; esac
  found=$((found + 1))
  symbols=$(nm -C --defined-only "$o")  # set -e: a failing nm fails the test
  weak=$(printf '%s\n' "$symbols" | awk '$2 ~ /^[WVuiv]$/ && $3 != "DW.ref.__gxx_personality_v0"')
  if [ -n "$weak" ]; then
    echo "weak symbols in $o:"
    echo "$weak"
    exit 1
  fi
  echo "$o: strong symbols only"
done
[ "$found" -ge 2 ] || { echo "expected the two AVX2 objects, found $found"; exit 1; }
