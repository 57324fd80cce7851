#!/usr/bin/env sh
# Every installed program answers --version with the project's version and
# --help with exit 0 (the man pages rely on both).
#   version_test.sh VERSION PROGRAM...
set -eu
version=$1
shift
for prog in "$@"; do
  out=$("$prog" --version) || { echo "FAIL: $prog --version exited $?"; exit 1; }
  [ "$out" = "$version" ] || { echo "FAIL: $prog --version printed '$out', not '$version'"; exit 1; }
  "$prog" --help >/dev/null || { echo "FAIL: $prog --help exited $?"; exit 1; }
  echo "ok: $prog $out"
done
