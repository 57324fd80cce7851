# Shared by the LinuxCNC tests (sourced, bash): run as root in a network
# namespace of its own as a system user (LinuxCNC refuses root; linuxcncrsh's
# port 5007 listens on all interfaces), start a headless LinuxCNC from
# tests/hal/linuxcnc/sim.ini, talk to it over linuxcncrsh, read pins with
# halcmd, and end everything on exit. Before sourcing: set -euo pipefail.
# After sourcing: lcnc_prepare "$@" (re-executes the calling script as needed).

lcnc_t_begin=$(date +%s.%N)
elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

# lcnc_prepare "$@": skip without LinuxCNC; as root re-run the caller in a
# fresh network namespace as the test user; sets user_cmd and work.
lcnc_prepare() {
  if ! command -v linuxcnc >/dev/null || ! command -v halcmd >/dev/null; then
    echo "SKIPPED: LinuxCNC is not installed (apt-get install linuxcnc-uspace linuxcnc-uspace-dev)"
    exit 77
  fi
  if [ "$(id -u)" -eq 0 ] && [ -z "${CNCFNN_LCNC_IN_NETNS:-}" ]; then
    local user=cncfnn-lcnc-test
    id "$user" >/dev/null 2>&1 || useradd --system --no-create-home --home-dir /nonexistent --shell /usr/sbin/nologin "$user"
    exec env CNCFNN_LCNC_IN_NETNS=1 CNCFNN_LCNC_USER="$user" unshare --net -- "$0" "$@"
  fi
  if [ -n "${CNCFNN_LCNC_IN_NETNS:-}" ]; then
    ip link set lo up
    ip route replace 239.255.0.0/16 dev lo  # the daemon's LCM (multicast on loopback)
    # setpriv execs (runuser would fork): a background job's $! is the program itself.
    user_cmd=(setpriv --reuid="$CNCFNN_LCNC_USER" --regid="$CNCFNN_LCNC_USER" --init-groups --)
    echo "network namespace of its own: linuxcncrsh (port 5007) reachable only on its loopback"
  else
    user_cmd=()
    echo "WARNING: not root: LinuxCNC runs as $(id -un) in the host's network namespace; linuxcncrsh listens on port 5007 on all interfaces while the test runs"
  fi
  work=$(mktemp -d /tmp/cncfnn-lcnc-test.XXXXXX)
  chmod 755 "$work"
  trap lcnc_cleanup EXIT
}

as_user() { "${user_cmd[@]}" "$@"; }
# After writing the test's files into $work.
lcnc_chown_work() { [ -z "${CNCFNN_LCNC_USER:-}" ] || chown -R "$CNCFNN_LCNC_USER" "$work"; }

# Processes the test started, ended by their pids on exit (LinuxCNC last).
lcnc_pid="" lcnc_own_pids=()
lcnc_own() { lcnc_own_pids+=("$1"); }
lcnc_forget() {  # PID: it ended; never signal its number again
  local p keep=()
  for p in "${lcnc_own_pids[@]}"; do [ "$p" = "$1" ] || keep+=("$p"); done
  lcnc_own_pids=("${keep[@]}")
}
fail() {
  echo "FAIL: $*"
  local f
  for f in "$work"/*.log; do
    [ -e "$f" ] || continue
    echo "--- $(basename "$f")"; tail -30 "$f" 2>/dev/null || true
  done
  exit 1
}
lcnc_cleanup() {
  set +e
  local p
  for p in "${lcnc_own_pids[@]}"; do [ -n "$p" ] && kill "$p" 2>/dev/null; done
  if [ -n "$lcnc_pid" ] && kill -0 "$lcnc_pid" 2>/dev/null; then
    # The display (our linuxcncrsh, the one listening on 5007) ending makes
    # the linuxcnc script shut everything down.
    exec 3>&- 2>/dev/null
    local rsh_pid
    rsh_pid=$(ss -Hltnp 'sport = :5007' 2>/dev/null | grep -o 'pid=[0-9]*' | head -1 | cut -d= -f2)
    [ -n "$rsh_pid" ] && kill "$rsh_pid"
    for _ in $(seq 1 100); do kill -0 "$lcnc_pid" 2>/dev/null || break; sleep 0.1; done
    kill "$lcnc_pid" 2>/dev/null
  fi
  # CNCFNN_LCNC_KEEP=DIR: keep the run's files (logs, traces) for a look.
  [ -n "${CNCFNN_LCNC_KEEP:-}" ] && mkdir -p "$CNCFNN_LCNC_KEEP" && cp -r "$work"/. "$CNCFNN_LCNC_KEEP"/
  rm -rf "$work"
}

getp() { as_user halcmd getp "$1"; }
# near VALUE EXPECTED TOLERANCE
near() { awk -v v="$1" -v e="$2" -v t="$3" 'BEGIN { exit !(v == v + 0 && (v - e) <= t && (e - v) <= t) }'; }
pin_near() { near "$(getp "$1")" "$2" "$3"; }  # pin_near PIN EXPECTED TOLERANCE
# wait_for SECONDS COMMAND...: polls every 0.1 s
wait_for() {
  local n=$(( $1 * 10 )); shift
  for _ in $(seq 1 "$n"); do "$@" >/dev/null 2>&1 && return 0; sleep 0.1; done
  return 1
}
rsh() {  # one linuxcncrsh request (echo on: the reply starts with the request); a NAK fails
  printf '%s\r\n' "$*" >&3
  local reply="" line t=5
  while IFS= read -r -t "$t" line <&3; do reply+="${line%$'\r'} | "; t=0.2; done
  echo "rsh: $* -> ${reply% | }"
  case "$reply" in *NAK*) fail "linuxcncrsh refused '$*': $reply" ;; esac
}

# lcnc_start SRC: LinuxCNC from $work/sim.ini (copied with sim.tbl from SRC),
# then linuxcncrsh on fd 3, machine on.
lcnc_start() {
  cp "$1/tests/hal/linuxcnc/sim.ini" "$1/tests/hal/linuxcnc/sim.tbl" "$work/"
  lcnc_chown_work
  local t0
  t0=$(date +%s.%N)
  (cd "$work" && exec "${user_cmd[@]}" env HOME="$work" linuxcnc "$work/sim.ini" > "$work/linuxcnc.log" 2>&1) &
  lcnc_pid=$!
  listening() { exec 9<>/dev/tcp/127.0.0.1/5007 && exec 9>&-; }
  wait_for 60 listening || fail "linuxcncrsh did not listen on 127.0.0.1:5007 within 60 s"
  wait_for 10 getp motion.adaptive-feed || fail "motion.adaptive-feed not in HAL"
  echo "LinuxCNC start-up (to linuxcncrsh listening): $(elapsed "$t0") s"
  exec 3<>/dev/tcp/127.0.0.1/5007
  rsh hello EMC cncfnn-test 1.0
  rsh set enable EMCTOO
  rsh set estop off
  rsh set machine on
}
