#!/usr/bin/env bash
# The Debian package end to end: builds it with CPack from a built tree, lints
# it, installs it with dpkg -i, checks the installed files, config, unit and
# system user, runs the installed daemon on the embedded simulation as the
# cncfnn user, removes it (only the conffile may stay) and purges it (nothing
# stays).
#
#   package_test.sh BUILD_DIR SOURCE_DIR
#
# It installs a package system-wide and needs root, so it runs only with
# CNCFNN_PACKAGE_TEST=1 (.ci/run sets it); otherwise it exits 77 (skipped). It
# refuses to run where a cncfnn package or user already exists, and purges what
# it installed on every exit, failure included.
set -euo pipefail

build=$(realpath "$1")
src=$(realpath "$2")
readonly kSkip=77
readonly kMaxExposure=2.0
unit=/lib/systemd/system/cncfnnd.service

say() { printf 'package_test: %s\n' "$*"; }
fail() { printf 'package_test: FAIL: %s\n' "$*" >&2; exit 1; }

if [[ "${CNCFNN_PACKAGE_TEST:-0}" != 1 ]]; then
  say "SKIPPED: installs a package system-wide; set CNCFNN_PACKAGE_TEST=1 to run it (as root)"
  exit "$kSkip"
fi
[[ "$(id -u)" -eq 0 ]] || fail "needs root (dpkg -i, runuser)"
for tool in cpack dpkg-deb dpkg-shlibdeps lintian fakeroot systemd-analyze runuser; do
  command -v "$tool" >/dev/null || fail "$tool not found (scripts/install-deps.sh installs it)"
done
if dpkg-query -W -f='${Status}' cncfnn 2>/dev/null | grep -q 'installed\|config-files'; then
  fail "a cncfnn package is already on this machine; this test would replace and purge it"
fi
getent passwd cncfnn >/dev/null && fail "a user cncfnn already exists; this test would delete it on purge"

start=$(date +%s.%N)
work=$(mktemp -d /tmp/cncfnn-package-test.XXXXXX)
installed=0
cleanup() {
  local rc=$?
  if [[ "$installed" -eq 1 ]]; then
    dpkg --purge cncfnn >/dev/null 2>&1 || say "cleanup: dpkg --purge cncfnn failed"
  fi
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT

say "cpack -G DEB"
(cd "$build" && cpack -G DEB -B "$work/cpack" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack"; }
deb=$(find "$work/cpack" -maxdepth 1 -name 'cncfnn_*.deb' | head -n 1)
[[ -n "$deb" ]] || fail "cpack made no cncfnn_*.deb"
dpkg-deb --info "$deb"
depends=$(dpkg-deb -f "$deb" Depends)
libs=(liblcm libspdlog libyaml-cpp libsystemd systemd)
# The comedi force source, where the build has it (dpkg-shlibdeps adds libcomedi0).
if ldd "$build/daemon/cncfnnd" | grep -q 'libcomedi\.so'; then libs+=(libcomedi0); fi
for lib in "${libs[@]}"; do
  [[ "$depends" == *"$lib"* ]] || fail "Depends lacks $lib: $depends"
done
[[ "$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles)" == /etc/cncfnn/cncfnnd.yaml ]] ||
  fail "conffiles is not exactly /etc/cncfnn/cncfnnd.yaml"

say "lintian (no error may remain)"
lintian --fail-on error "$deb" | tee "$work/lintian.txt" ||
  fail "lintian found errors"

say "dpkg -i"
installed=1
dpkg -i "$deb"
dpkg -L cncfnn | sort >"$work/files.txt"
getent passwd cncfnn >/dev/null || fail "no cncfnn user after install"
getent group cncfnn >/dev/null || fail "no cncfnn group after install"
[[ "$(getent passwd cncfnn | cut -d: -f7)" == /usr/sbin/nologin ]] || fail "cncfnn has a login shell"
for tool in cncfnnd cncfnnctl fnnctl cncfnn-sim cncfnn-lcm2csv cncfnn-leeteng cncfnn-robot cncfnn-canpeer; do
  [[ -x /usr/bin/$tool ]] || fail "/usr/bin/$tool missing"
  /usr/bin/$tool --version | grep -q '[0-9]\+\.[0-9]\+\.[0-9]\+' || fail "$tool --version"
  # Installed binaries must not lean on the source or build tree.
  if grep -q -a -e "$src" -e "$build" /usr/bin/$tool; then fail "/usr/bin/$tool names $src or $build"; fi
done
for page in man8/cncfnnd.8 man5/cncfnnd.yaml.5 man1/fnnctl.1 man1/cncfnn-sim.1 man1/cncfnn-lcm2csv.1 \
            man1/cncfnn-leeteng.1 man1/cncfnn-robot.1 man1/cncfnn-canpeer.1 man1/cncfnnctl.1; do
  [[ -f /usr/share/man/$page.gz ]] || fail "man page $page.gz missing"
done
for f in /usr/share/cncfnn/materials.yaml /usr/share/cncfnn/scenarios/fig05_depth_steps_up.yaml \
         /usr/share/doc/cncfnn/daemon.md /usr/lib/sysusers.d/cncfnn.conf "$unit" \
         /usr/share/doc/cncfnn/examples/linuxcnc/cncfnn.hal /usr/share/doc/cncfnn/examples/linuxcnc/cncfnn.ini \
         /usr/share/doc/cncfnn/examples/comedi/comedi.conf /usr/share/doc/cncfnn/examples/comedi/60-cncfnn-comedi.rules; do
  [[ -f "$f" ]] || fail "$f missing"
done
if [[ -f "$build/daemon/cncfnn-lcmtypes.jar" ]]; then
  [[ -f /usr/share/cncfnn/cncfnn-lcmtypes.jar ]] || fail "the LCM types jar was built but is not installed"
fi
grep -qx 'ExecStart=/usr/bin/cncfnnd .*' "$unit" || fail "unit ExecStart is not /usr/bin/cncfnnd"
scen=$(/usr/bin/cncfnn-sim default-scenario) || fail "cncfnn-sim default-scenario"  # not piped: grep -q closing early would fail it
grep -q 'Ti6Al4V' <<<"$scen" || fail "cncfnn-sim did not find the installed materials"

say "cncfnnd --check-config /etc/cncfnn/cncfnnd.yaml"
/usr/bin/cncfnnd --check-config /etc/cncfnn/cncfnnd.yaml

say "systemd-analyze verify $unit"
verify_out=$(systemd-analyze verify "$unit" 2>&1) || { echo "$verify_out"; fail "systemd-analyze verify"; }
[[ -z "$verify_out" ]] || { echo "$verify_out"; fail "systemd-analyze verify printed findings"; }

# The shipped comedi drop-in (docs/hardware.md) as an integrator installs it: the unit
# with it still verifies without a finding.
dropin=/etc/systemd/system/cncfnnd.service.d
say "systemd-analyze verify $unit with the comedi drop-in"
mkdir -p "$dropin"
cp /usr/share/doc/cncfnn/examples/comedi/comedi.conf "$dropin/comedi.conf"
verify_out=$(systemd-analyze verify "$unit" 2>&1) || { rm -rf "$dropin"; echo "$verify_out"; fail "systemd-analyze verify with the comedi drop-in"; }
rm -rf "$dropin"
[[ -z "$verify_out" ]] || { echo "$verify_out"; fail "systemd-analyze verify with the comedi drop-in printed findings"; }

say "systemd-analyze security --offline=true $unit"
systemd-analyze security --offline=true "$unit" >"$work/security.txt" 2>&1 || true
exposure=$(sed -n 's/.*Overall exposure level for cncfnnd.service: \([0-9.]*\).*/\1/p' "$work/security.txt")
[[ -n "$exposure" ]] || { cat "$work/security.txt"; fail "no exposure level from systemd-analyze security"; }
say "exposure $exposure (limit $kMaxExposure)"
awk -v e="$exposure" -v m="$kMaxExposure" 'BEGIN { exit !(e <= m) }' || {
  grep -v '^  ✓' "$work/security.txt"; fail "exposure $exposure > $kMaxExposure"; }

say "the installed daemon on the embedded simulation, as user cncfnn, 3 s"
ip route show | grep -q '^239.255.0.0/16' || ip route replace 239.255.0.0/16 dev lo  # LCM udpm
state="$work/state"
install -d -o cncfnn -g cncfnn -m 0750 "$state"
chmod 0755 "$work"
runuser -u cncfnn -- /usr/bin/cncfnnd --config /etc/cncfnn/cncfnnd.yaml --state-dir "$state" --run-for-s 3 \
  >"$work/daemon.log" 2>&1 &
daemon_pid=$!
# The control socket (no RuntimeDirectory outside systemd: the state directory):
# the group may talk to the daemon, others may not.
for _ in $(seq 100); do [[ -S "$state/control.sock" ]] && break; sleep 0.05; done
runuser -u cncfnn -- /usr/bin/cncfnnctl --socket "$state/control.sock" status >"$work/ctl.txt" 2>&1 \
  || { cat "$work/ctl.txt"; fail "cncfnnctl status as cncfnn"; }
grep -q '"controller":"fnn"' "$work/ctl.txt" || { cat "$work/ctl.txt"; fail "cncfnnctl status printed no status"; }
if runuser -u nobody -- /usr/bin/cncfnnctl --socket "$state/control.sock" disable >"$work/ctl-nobody.txt" 2>&1; then
  fail "cncfnnctl as nobody was accepted"
fi
grep -q 'Permission denied' "$work/ctl-nobody.txt" || { cat "$work/ctl-nobody.txt"; fail "nobody: not EACCES"; }
wait "$daemon_pid" || { cat "$work/daemon.log"; fail "cncfnnd as cncfnn exited $?"; }
[[ ! -e "$state/control.sock" ]] || fail "the control socket is left after the stop"
tail -n 3 "$work/daemon.log"
[[ -s "$state/model.txt" ]] || fail "the daemon saved no model in $state"
[[ "$(stat -c %U "$state/model.txt")" == cncfnn ]] || fail "the model is not owned by cncfnn"

say "dpkg -r: only the conffile may stay"
dpkg -r cncfnn
while read -r f; do
  [[ "$f" == /etc/cncfnn/cncfnnd.yaml || -d "$f" ]] && continue  # directories: shared with others (/lib, /usr/bin)
  if [[ -e "$f" || -L "$f" ]]; then fail "$f is left after dpkg -r"; fi
done <"$work/files.txt"
[[ -f /etc/cncfnn/cncfnnd.yaml ]] || fail "dpkg -r removed the conffile"

say "dpkg --purge: nothing stays"
dpkg --purge cncfnn
installed=0
[[ ! -e /etc/cncfnn ]] || fail "/etc/cncfnn is left after purge"
[[ ! -e /var/lib/cncfnn ]] || fail "/var/lib/cncfnn is left after purge"
if getent passwd cncfnn >/dev/null || getent group cncfnn >/dev/null; then fail "cncfnn user or group left after purge"; fi
if dpkg-query -W cncfnn >/dev/null 2>&1; then fail "dpkg still knows cncfnn after purge"; fi

say "passed in $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }') s"
