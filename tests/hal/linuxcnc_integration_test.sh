#!/usr/bin/env bash
# cncfnnd's `linuxcnc` CNC backend against a real, headless LinuxCNC
# simulation (tests/hal/linuxcnc/sim.ini: linuxcncrsh display, core_sim.hal,
# NO_FORCE_HOMING), wired with the shipped packaging/linuxcnc/cncfnn.hal.
#   linuxcnc_integration_test.sh CNCFNND PIN_PROBE SOURCE_DIR
# Checks, with LinuxCNC's own pins read by halcmd:
#   1. M52 P1 and a G1 move at F600: motion.current-vel = 10 mm/s;
#   2. the real backend (linuxcnc_pin_probe) never lets a negative or NaN
#      override reach motion.adaptive-feed (0 and a fault), > 100 % gives 1;
#   3. cncfnnd (hal.cnc: linuxcnc, emulated force, constant 50 % override):
#      motion.adaptive-feed = 0.5 and motion.current-vel halves; LinuxCNC's
#      own feed override (50 %) still multiplies; the pin is never < 0;
#   4. SIGTERM: the daemon's safe stop leaves motion.feed-hold set and the
#      machine standing;
#   5. force_source: linuxcnc alone (cnc: sim_fanuc): a component with just
#      the force pins, a clean start and stop.
# LinuxCNC refuses to run as root: as root the test runs it as a system user
# it creates (cncfnn-lcnc-test), inside a network namespace of its own, so
# linuxcncrsh's port 5007 (it listens on all interfaces) is reachable only on
# that namespace's loopback. Exit 77 (skipped) only when LinuxCNC is missing.
set -euo pipefail

daemon=$(realpath "$1") probe=$(realpath "$2") src=$(realpath "$3")
. "$src/tests/hal/linuxcnc_test_lib.sh"
lcnc_prepare "$@"

cp "$src/packaging/linuxcnc/cncfnn.hal" "$work/"
cat > "$work/cncfnnd.yaml" <<YAML
rt:
  enabled: false
hal:
  force_source: emulated
  cnc: linuxcnc
  linuxcnc:
    component: cncfnn
controller:
  type: constant
  constant:
    override_pct: 50
state:
  directory: $work/state
YAML
mkdir -p "$work/state"

# --- 1. LinuxCNC up --------------------------------------------------------
lcnc_start "$src"
rsh set mode mdi
rsh set mdi M52 P1
rsh set mdi M53 P1
rsh set mdi G1 X400 F600
wait_for 5 pin_near motion.current-vel 10 0.05 || true
v0=$(getp motion.current-vel)
echo "M52 P1, G1 F600, adaptive-feed 1: motion.current-vel = $v0 mm/s"
near "$v0" 10 0.05 || fail "motion.current-vel = $v0 at F600 (expected 10 mm/s)"

# --- 2. the backend's clamp, on LinuxCNC's own pin ---------------------------
x_before=$(getp joint.0.pos-fb)
as_user "$probe" cncfnnprobe -50 nan 150 30 inf > "$work/probe.log" 2>&1 || { cat "$work/probe.log"; fail "linuxcnc_pin_probe failed"; }
x_after=$(getp joint.0.pos-fb)
cat "$work/probe.log"
expect_probe() {  # REQUEST STATUS PIN_VALUE
  grep -q "^request=$1 status=$2 motion.adaptive-feed=$3 x0=" "$work/probe.log" ||
    fail "probe: request $1 should give status $2 and motion.adaptive-feed $3"
}
expect_probe -50 fault 0
expect_probe nan fault 0
expect_probe inf fault 0
expect_probe 150 ok 1
expect_probe 30 ok 0.3
# Never backwards along the path (the move runs in +X): X never fell in any step.
echo "X during the probe: $x_before -> $x_after mm"
back=$(awk '{ split($4, a, "="); split($5, b, "="); if (b[2] < a[2]) print }' "$work/probe.log")
[ -z "$back" ] || fail "X fell while the probe commanded: $back"
awk -v a="$x_before" -v b="$x_after" 'BEGIN { exit !(b > a) }' || fail "X went from $x_before to $x_after"
as_user halcmd unlinkp motion.adaptive-feed >/dev/null

# --- 3. cncfnnd drives motion.adaptive-feed ----------------------------------
t_d=$(date +%s.%N)
(cd "$work" && exec "${user_cmd[@]}" "$daemon" --config "$work/cncfnnd.yaml" > "$work/cncfnnd.log" 2>&1) &
daemon_pid=$!
lcnc_own "$daemon_pid"
wait_for 20 getp cncfnn.adaptive-enable || fail "the daemon's component 'cncfnn' did not appear within 20 s"
kill -0 "$daemon_pid" 2>/dev/null || fail "cncfnnd exited"
as_user halcmd -f "$work/cncfnn.hal" || fail "halcmd -f cncfnn.hal failed"
echo "cncfnnd component ready and wired: $(elapsed "$t_d") s after its start"
( while :; do getp motion.adaptive-feed; sleep 0.05; done > "$work/samples.txt" 2>/dev/null ) &
sampler_pid=$!
lcnc_own "$sampler_pid"
wait_for 5 pin_near motion.adaptive-feed 0.5 0.001 || fail "motion.adaptive-feed = $(getp motion.adaptive-feed), expected 0.5 (the daemon's 50 %)"
wait_for 5 pin_near motion.current-vel 5 0.05 || fail "motion.current-vel = $(getp motion.current-vel) at 50 %, expected 5 mm/s"
echo "daemon at 50 %: motion.adaptive-feed = $(getp motion.adaptive-feed), motion.current-vel = $(getp motion.current-vel) mm/s (was $v0), cncfnn.adaptive-enable = $(getp cncfnn.adaptive-enable)"
[ "$(getp cncfnn.program-running)" = TRUE ] || fail "cncfnn.program-running is not TRUE during the move"
# LinuxCNC's own override still multiplies: 50 % x 50 %.
rsh set feed_override 50
wait_for 5 pin_near motion.current-vel 2.5 0.05 || fail "motion.current-vel = $(getp motion.current-vel) at 50 % x 50 %, expected 2.5"
echo "LinuxCNC override 50 % on top: motion.current-vel = $(getp motion.current-vel) mm/s, cncfnn.feed-override = $(getp cncfnn.feed-override)"
pin_near cncfnn.feed-override 0.5 0.001 || fail "cncfnn.feed-override = $(getp cncfnn.feed-override), expected 0.5"
rsh set feed_override 100

# --- 4. SIGTERM: safe stop with feed hold --------------------------------------
kill -TERM "$daemon_pid"
for _ in $(seq 1 100); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$daemon_pid" 2>/dev/null && fail "cncfnnd still running 10 s after SIGTERM"
lcnc_forget "$daemon_pid"
kill "$sampler_pid"; wait "$sampler_pid" 2>/dev/null || true; lcnc_forget "$sampler_pid"
grep -q "safe state" "$work/cncfnnd.log" || fail "the daemon did not report the safe state"
echo "after SIGTERM: motion.feed-hold = $(getp motion.feed-hold), motion.current-vel = $(getp motion.current-vel)"
[ "$(getp motion.feed-hold)" = TRUE ] || fail "motion.feed-hold is not set after the daemon's safe stop"
sleep 0.5
pin_near motion.current-vel 0 1e-9 || fail "the machine still moves after the safe stop: $(getp motion.current-vel) mm/s"
n=$(wc -l < "$work/samples.txt")
bad=$(awk '!($1 == $1 + 0 && $1 >= 0 && $1 <= 1)' "$work/samples.txt" | head -3)
[ "$n" -gt 10 ] || fail "only $n samples of motion.adaptive-feed"
[ -z "$bad" ] || fail "motion.adaptive-feed outside [0, 1]: $bad"
echo "motion.adaptive-feed sampled $n times while the daemon ran: all in [0, 1]"

# --- 5. the force source alone: force pins on a component without CNC pins ----
cat > "$work/force_only.yaml" <<YAML
rt:
  enabled: false
hal:
  force_source: linuxcnc
  cnc: sim_fanuc
  linuxcnc:
    component: cncfnnf
state:
  directory: $work/state
YAML
lcnc_chown_work
(cd "$work" && exec "${user_cmd[@]}" "$daemon" --config "$work/force_only.yaml" > "$work/force_only.log" 2>&1) &
daemon_pid=$!
lcnc_own "$daemon_pid"
wait_for 20 getp cncfnnf.force-x || fail "the force-only component 'cncfnnf' did not appear within 20 s"
pins=$(as_user halcmd -s show pin cncfnnf | awk 'NF { print $NF }' | sort | tr '\n' ' ')
echo "force source alone: pins $pins"
[ "$pins" = "cncfnnf.force-seq cncfnnf.force-valid cncfnnf.force-x cncfnnf.force-y cncfnnf.force-z " ] ||
  fail "the force-only component has pins '$pins'"
grep -q "force_source=linuxcnc cnc=sim_fanuc" "$work/force_only.log" || fail "the daemon did not report force_source=linuxcnc"
kill -TERM "$daemon_pid"
for _ in $(seq 1 100); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$daemon_pid" 2>/dev/null && fail "the force-only cncfnnd still running 10 s after SIGTERM"
rc=0; wait "$daemon_pid" 2>/dev/null || rc=$?
lcnc_forget "$daemon_pid"
[ "$rc" -eq 0 ] || fail "the force-only cncfnnd exited with $rc"
echo "PASS in $(elapsed "$lcnc_t_begin") s"
