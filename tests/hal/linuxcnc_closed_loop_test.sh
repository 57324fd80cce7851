#!/usr/bin/env bash
# Closed loop on a real, headless LinuxCNC: a G-code slot program
# (tests/hal/linuxcnc/slot.ngc) cuts a stepped stock; the force comes from
# the project's force model fed with LinuxCNC's own joint positions, path
# speed and spindle speed (linuxcnc_force_plant, a HAL component); cncfnnd
# reads it on its force pins (force_source: linuxcnc, the shipped
# cncfnn_force.hal) and regulates through motion.adaptive-feed (cnc:
# linuxcnc, cncfnn.hal) after M52 P1.
#   linuxcnc_closed_loop_test.sh CNCFNND PLANT SOURCE_DIR
# Runs (docs/linuxcnc.md, "Closed-loop test"):
#   A. without the daemon, M52 P0, F140: the constant feed that holds the
#      reference (750 N) on the deepest step, what a program without
#      adaptive control must use;
#   B. the same program at F300 (750 N on the shallow steps) with the
#      daemon and M52 P1; LinuxCNC's own override at 50 % for a stretch.
# Checks: B's force settles into the +-5 % band of the reference after
# every depth change (settling as docs/simulation.md defines it); B's
# machining time is below A's; motion.adaptive-feed never below 0 (every
# 1 ms sample of the plant); during the override stretch the path speed is
# F x adaptive-feed x 0.5; SIGTERM: the daemon's safe stop leaves the feed
# held and the machine standing.
set -euo pipefail

daemon=$(realpath "$1") plant=$(realpath "$2") src=$(realpath "$3")
. "$src/tests/hal/linuxcnc_test_lib.sh"
lcnc_prepare "$@"

ref=750 band_pct=5
f_const=140 f_adaptive=300
# The stock: START:END:TOP (mm); the tip runs at Z 0 (slot.ngc's comment).
stock=(10:24:2.0 24:36:3.5 36:50:2.0)
# Depth changes as the cutter's leading edge meets them (axis + local
# radius of the 20 mm ball at the deeper depth: 6.0 mm at 2.0, 7.6 at 3.5):
# entry at axis 10 - 6.0, step up at 24 - 7.6, step down at 36 - 7.6.
arrivals=(4.0 16.4 28.4)
# LinuxCNC's own override is 50 % from X 42 to 46 (the band is judged before it).
override_x=42 override_end_x=46

cp "$src/packaging/linuxcnc/cncfnn.hal" "$src/packaging/linuxcnc/cncfnn_force.hal" "$work/"
for run in const:$f_const:0 adaptive:$f_adaptive:1; do
  IFS=: read -r name feed m52 <<< "$run"
  { echo "#1 = $feed"; echo "#2 = $m52"; cat "$src/tests/hal/linuxcnc/slot.ngc"; } > "$work/slot_$name.ngc"
done
cat > "$work/plant.hal" <<'HAL'
net plant-x-pos joint.0.pos-fb => plant.x-pos
net plant-z-pos joint.2.pos-fb => plant.z-pos
net cncfnn-current-vel motion.current-vel => plant.velocity
net cncfnn-spindle-speed spindle.0.speed-out => plant.spindle-rpm
net cncfnn-feed-override halui.feed-override.value => plant.feed-override
HAL
cat > "$work/plant_to_daemon.hal" <<'HAL'
net cncfnn-force-x plant.force-x
net cncfnn-force-y plant.force-y
net cncfnn-force-z plant.force-z
net cncfnn-force-seq plant.seq
net cncfnn-adaptive-feed plant.adaptive-feed
HAL
cat > "$work/cncfnnd.yaml" <<YAML
rt:
  enabled: false
hal:
  force_source: linuxcnc
  cnc: linuxcnc
  linuxcnc:
    component: cncfnn
    force_seq_timeout_us: 50000
controller:
  type: pi
  pi:
    kp_pct_per_n: 0.05
    ki_pct_per_n_s: 1.0
supervisor:
  override_max_pct: 100
state:
  directory: $work/state
YAML
mkdir -p "$work/state"

lcnc_start "$src"

# --- the plant ------------------------------------------------------------------
# The plant stands for physics: as root it runs SCHED_FIFO (chrt, kept across
# setpriv), so a loaded host does not freeze the force for tens of ms (seen
# without it: a 100 ms gap in the plant's samples, a tooth peak of 299 N).
plant_prio=()
if [ "$(id -u)" -eq 0 ] && chrt -f 40 true 2>/dev/null; then
  plant_prio=(chrt -f 40)
else
  echo "WARNING: the plant runs without SCHED_FIFO (not root or not allowed): its force may stall on a loaded host"
fi
start_plant() {  # LOG
  (cd "$work" && exec "${plant_prio[@]}" "${user_cmd[@]}" "$plant" plant "$src/sim/data/materials.yaml" "$1" "${stock[@]}" \
     > "$work/plant.log" 2>&1) &
  plant_pid=$!
  lcnc_own "$plant_pid"
  wait_for 10 getp plant.seq || fail "the plant's component did not appear"
  echo "plant: $(chrt -p "$plant_pid" | tr '\n' ' ')"
}
start_plant "$work/teeth_const.txt"
as_user halcmd -f "$work/plant.hal" || fail "wiring the plant failed"

# run_program NAME: runs slot_NAME.ngc to its end; prints its wall time
run_program() {
  rsh set mode auto
  rsh set open "$work/slot_$1.ngc"
  local t0
  t0=$(date +%s.%N)
  rsh set run
  wait_for 5 pin_is halui.program.is-running TRUE || fail "program $1 did not start"
  wait_for 60 pin_is halui.program.is-idle TRUE || fail "program $1 did not end within 60 s"
  echo "program $1: $(elapsed "$t0") s wall"
}
pin_is() { [ "$(getp "$1")" = "$2" ]; }

stop_plant() {
  kill "$plant_pid"; wait "$plant_pid" 2>/dev/null || true; lcnc_forget "$plant_pid"
}

# --- A. constant feed, no daemon ----------------------------------------------
run_program const

# --- B. the daemon regulates --------------------------------------------------
stop_plant
start_plant "$work/teeth_adaptive.txt"
as_user halcmd -f "$work/plant.hal" || fail "wiring the plant failed"
(cd "$work" && exec "${user_cmd[@]}" "$daemon" --config "$work/cncfnnd.yaml" > "$work/cncfnnd.log" 2>&1) &
daemon_pid=$!
lcnc_own "$daemon_pid"
wait_for 20 getp cncfnn.adaptive-enable || fail "the daemon's component 'cncfnn' did not appear within 20 s"
for f in cncfnn.hal cncfnn_force.hal plant_to_daemon.hal; do
  as_user halcmd -f "$work/$f" || fail "halcmd -f $f failed"
done
echo "cncfnnd ready and wired"
rsh set mode auto
rsh set open "$work/slot_adaptive.ngc"
t0=$(date +%s.%N)
rsh set run
wait_for 5 pin_is halui.program.is-running TRUE || fail "program adaptive did not start"
x_past() { awk -v x="$(getp joint.0.pos-fb)" -v l="$1" 'BEGIN { exit !(x >= l) }'; }
x_below() { awk -v x="$(getp joint.0.pos-fb)" -v l="$1" 'BEGIN { exit !(x < l) }'; }
# The previous program ended at X 50: first back to the start, then the pass.
wait_for 20 x_below 10 || fail "X did not go back to the start of the pass"
wait_for 60 x_past "$override_x" || fail "X did not reach $override_x"
rsh set feed_override 50
wait_for 60 x_past "$override_end_x" || fail "X did not reach $override_end_x at LinuxCNC's override 50 %"
rsh set feed_override 100
wait_for 60 pin_is halui.program.is-idle TRUE || fail "program adaptive did not end within 60 s"
echo "program adaptive: $(elapsed "$t0") s wall"

# --- SIGTERM during a move: safe stop, feed held ---------------------------------
rsh set mode mdi
rsh set mdi M52 P1
rsh set mdi M53 P1
rsh set mdi G1 X90 F$f_adaptive
wait_for 5 pin_near motion.current-vel "$(awk -v f="$f_adaptive" 'BEGIN { print f / 60 }')" 0.05 ||
  fail "motion.current-vel = $(getp motion.current-vel) in air at F$f_adaptive"
kill -TERM "$daemon_pid"
for _ in $(seq 1 100); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
kill -0 "$daemon_pid" 2>/dev/null && fail "cncfnnd still running 10 s after SIGTERM"
lcnc_forget "$daemon_pid"
grep -q "safe state" "$work/cncfnnd.log" || fail "the daemon did not report the safe state"
sleep 0.5
echo "after SIGTERM: motion.feed-hold = $(getp motion.feed-hold), motion.current-vel = $(getp motion.current-vel)"
[ "$(getp motion.feed-hold)" = TRUE ] || fail "motion.feed-hold is not set after the daemon's safe stop"
pin_near motion.current-vel 0 1e-9 || fail "the machine still moves after the safe stop: $(getp motion.current-vel) mm/s"

# --- the figures, from the plant's tooth log (written when it ends) -----------------
stop_plant

# columns: t_s x_mm z_mm depth_mm vel_mm_s af_min af feed_override peak_n
const_log=$work/teeth_const.txt adaptive_log=$work/teeth_adaptive.txt
# in_cut_s LOG: machining time, first to last tooth that cut (peak above 20 N)
in_cut_s() { awk '$9 > 20 { if (t0 == "") t0 = $1; t1 = $1 } END { printf "%.2f", t1 - t0 }' "$1"; }
t_const=$(in_cut_s "$const_log") t_adaptive=$(in_cut_s "$adaptive_log")
echo "machining time (in cut): constant F$f_const $t_const s, adaptive F$f_adaptive $t_adaptive s"
awk -v a="$t_adaptive" -v c="$t_const" 'BEGIN { exit !(a > 0 && a < c) }' ||
  fail "the adaptive run ($t_adaptive s) was not faster than the constant feed ($t_const s)"
# The constant feed is the one that holds the reference on the deepest step:
# its largest tooth peak there (whole cutter on the step).
peak_const=$(awk '$3 < 0.01 && $2 >= 24 && $2 < 28.4 && $9 > p { p = $9 } END { printf "%.0f", p }' "$const_log")
echo "constant feed, deepest step: largest tooth peak $peak_const N (reference $ref N)"
# adaptive-feed, every 1 ms while the daemon ran
af_min=$(awk 'NR == 1 || $6 < m { m = $6 } END { print m }' "$adaptive_log")
af_min_cut=$(awk '$9 > 20 && (m == "" || $6 < m) { m = $6 } END { print m }' "$adaptive_log")
echo "motion.adaptive-feed: smallest of the plant's 1 ms samples $af_min (0 before the daemon is wired and after its stop ramp), in cut $af_min_cut"
awk -v m="$af_min" 'BEGIN { exit !(m >= 0) }' || fail "motion.adaptive-feed went below 0: $af_min"
# Settling (docs/simulation.md): from a change's arrival until the tooth-peak
# force stays within +-band_pct of the reference up to the next change (the
# last window ends where LinuxCNC's override changes). Each must settle within
# max_settle_s and then stay in the band for at least min_hold_s.
max_settle_s=5 min_hold_s=0.5
awk -v ref="$ref" -v band="$band_pct" -v arr="${arrivals[*]} $override_x" -v max_s="$max_settle_s" \
    -v hold_s="$min_hold_s" '
  BEGIN { n = split(arr, a, " ") - 1; lo = ref * (1 - band / 100); hi = ref * (1 + band / 100) }
  $3 < 0.01 && $3 > -0.01 {  # the cutting pass at Z 0
    for (i = 1; i <= n; ++i) if ($2 >= a[i] && $2 < a[i + 1]) break
    if (i > n) next
    if (!(i in t0)) { t0[i] = $1; last_out[i] = $1 }
    t1[i] = $1; teeth[i]++
    if ($9 < lo || $9 > hi) { last_out[i] = $1; out[i]++ }
  }
  END {
    bad = 0
    for (i = 1; i <= n; ++i) {
      settle = last_out[i] - t0[i]; held = t1[i] - last_out[i]
      ok = (i in t0) && settle <= max_s && held >= hold_s
      printf "change at x=%s: settled after %.2f s, then in the band for %.2f s (%d of %d teeth out of the band) %s\n",
             a[i], settle, held, out[i], teeth[i], ok ? "ok" : "FAILED"
      bad += !ok
    }
    exit bad > 0
  }' "$adaptive_log" || fail "the force did not settle into +-$band_pct % of $ref N after every change"
# LinuxCNC's own override: the path speed is F x adaptive-feed x override.
# halui.feed-override.value follows the override LinuxCNC applies with
# halui's own period (0.1 s), so 0.2 s at both ends of the stretch are left out.
t_fo=($(awk '$8 > 0.25 && $8 < 0.75 { if (a == "") a = $1; b = $1 } END { print a, b }' "$adaptive_log"))
[ "${#t_fo[@]}" -eq 2 ] || fail "no samples at LinuxCNC's override 50 %"
awk -v f="$f_adaptive" -v t_on="${t_fo[0]}" -v t_off="${t_fo[1]}" '
  $1 >= t_on + 0.2 && $1 <= t_off - 0.2 && $3 > -0.01 && $3 < 0.01 && $2 < 51 {  # in the G1 pass, before its end
    r = $5 / (f / 60 * $7 * $8); n++; if (min == "" || r < min) min = r; if (r > max) max = r; v += $5; a += $7 }
  $1 < t_on && $1 >= t_on - 0.5 && $3 < 0.01 { v1 += $5; a1 += $7; n1++ }
  END { if (n < 15) { print "only " n " samples at 50 % override"; exit 1 }
        if (n1 > 0) printf "override 100 %%, the 0.5 s before: mean path speed %.3f mm/s at mean adaptive-feed %.3f\n", v1 / n1, a1 / n1
        printf "override 50 %%: %d teeth, mean path speed %.3f mm/s at mean adaptive-feed %.3f; speed / (F x adaptive-feed x override) %.3f..%.3f\n", n, v / n, a / n, min, max
        exit !(min > 0.95 && max < 1.05) }' "$adaptive_log" ||
  fail "the path speed did not follow F x adaptive-feed x LinuxCNC's override"
echo "PASS in $(elapsed "$lcnc_t_begin") s"
