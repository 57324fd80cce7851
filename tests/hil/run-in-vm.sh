#!/usr/bin/env bash
# Runs a command where vcan works and returns its exit status.
#
#   run-in-vm.sh [--env NAME]... [--vcan IFACE]... [--module "NAME [PARAM=VALUE]..."]...
#                [--timeout SECONDS] -- COMMAND [ARG]...
#
# On a host whose kernel has CAN it runs COMMAND directly in a throw-away network
# namespace (unshare -n) with vcan0 up. Otherwise (no CONFIG_CAN, no KVM, as on
# the project's CI machines) it boots a throw-away qemu VM under TCG with
# Debian's own kernel, which ships can, can-raw and vcan as modules; the host's
# root is mounted read-only with a tmpfs overlay, so host-built binaries run at
# their host paths, in the current directory. See docs/can-protocol.md (HIL).
# --module loads one more module of that kernel (with its dependencies and
# parameters) before COMMAND, e.g. --module "comedi_test amplitude=4000000";
# it needs the VM, so a host with CAN runs such a command in the VM as well.
#
# Environment:
#   CNCFNN_HIL_SKIP=1      skip (prints that it skipped, exit 77); nothing else skips
#   CNCFNN_HIL_MODE        auto (default) | host | vm
#   CNCFNN_HIL_CACHE       kernel cache (default ~/.cache/cncfnn-hil)
#   CNCFNN_HIL_KEEP=1      keep the per-run temp dir (console log, initramfs)
# Exit status: COMMAND's status; 77 skipped; 125 infrastructure failure (the VM
# could not be brought up or gave no result, after one retry).
set -euo pipefail

readonly kInfraRc=125
readonly kSkipRc=77
readonly kBase_modules="can can-raw vcan virtio_pci 9pnet_virtio 9p overlay"

say() { printf 'hil: %s\n' "$*" >&2; }
die_infra() {
  printf '\nhil: INFRASTRUCTURE FAILURE: %s\n' "$*" >&2
  printf 'hil: the HIL tests did NOT run. Set CNCFNN_HIL_SKIP=1 to skip them explicitly.\n\n' >&2
  exit "$kInfraRc"
}
now_s() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now_s)" 'BEGIN { printf "%.1f", b - a }'; }
# Single-quotes a word for /bin/sh.
shq() { printf "'%s'" "$(printf '%s' "$1" | sed "s/'/'\\\\''/g")"; }

envs=(PATH HOME LANG TERM GTEST_COLOR GTEST_FILTER GTEST_OUTPUT CNCFNN_HIL_OUT CNCFNN_HIL_RUN_MODE)
vcans=()
extra_modules=()  # "NAME [PARAM=VALUE]..." each
timeout_s=300
while [[ $# -gt 0 ]]; do
  case "$1" in
    --env) envs+=("$2"); shift 2 ;;
    --vcan) vcans+=("$2"); shift 2 ;;
    --module) extra_modules+=("$2"); shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "run-in-vm.sh: unknown option '$1' (usage: [--env N] [--vcan IF] [--module "M [P=V]..."] [--timeout S] -- CMD...)" >&2
       exit 2 ;;
  esac
done
[[ $# -gt 0 ]] || { echo "run-in-vm.sh: no command given after --" >&2; exit 2; }
[[ ${#vcans[@]} -gt 0 ]] || vcans=(vcan0)

if [[ "${CNCFNN_HIL_SKIP:-0}" == 1 ]]; then
  say "SKIPPED because CNCFNN_HIL_SKIP=1: $*"
  exit "$kSkipRc"
fi

start=$(now_s)
mode=${CNCFNN_HIL_MODE:-auto}

# ------------------------------------------------------------------ host mode
host_has_can() {
  command -v unshare >/dev/null && command -v ip >/dev/null && command -v cansend >/dev/null || return 1
  unshare -n sh -c 'ip link add dev vcan0 type vcan && ip link set vcan0 up && cansend vcan0 123#00' \
    >/dev/null 2>&1
}

run_on_host() {
  say "mode=host (the kernel has CAN): running in a throw-away network namespace"
  local setup="ip link set lo up && ip route add 239.255.0.0/16 dev lo"
  for v in "${vcans[@]}"; do setup+=" && ip link add dev $v type vcan && ip link set $v up"; done
  set +e
  CNCFNN_HIL_RUN_MODE=host unshare -n sh -c "$setup && exec \"\$@\"" sh "$@"
  local rc=$?
  set -e
  say "finished rc=$rc in $(elapsed "$start") s"
  exit "$rc"
}

if [[ ${#extra_modules[@]} -eq 0 ]] && { [[ "$mode" == host ]] || { [[ "$mode" == auto ]] && host_has_can; }; }; then
  run_on_host "$@"
fi

# ------------------------------------------------------------ kernel cache
for tool in qemu-system-x86_64 busybox cpio dpkg apt-get modinfo flock timeout xz ldd od; do
  command -v "$tool" >/dev/null || die_infra "'$tool' not found (scripts/install-deps.sh installs it)"
done
busybox_bin=$(command -v busybox)
if ldd "$busybox_bin" >/dev/null 2>&1; then  # ldd fails on a static binary
  die_infra "$busybox_bin is dynamically linked: install busybox-static"
fi

cache=${CNCFNN_HIL_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/cncfnn-hil}
mkdir -p "$cache"
exec 9>"$cache/.lock"
flock 9  # one preparer at a time; the kernel dir is read-only afterwards

# apt-cache takes about 1.5 s: its answer is reused for a day.
pkg=""
if [[ -f "$cache/package" && -n $(find "$cache/package" -mmin -1440 2>/dev/null) ]]; then
  pkg=$(cat "$cache/package")
fi
if [[ -z "$pkg" ]]; then
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null |
    sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -n 1 || true)
  [[ -n "$pkg" ]] && echo "$pkg" >"$cache/package"
fi
if [[ -z "$pkg" ]]; then
  # Offline: fall back on the newest kernel already cached.
  pkg=$(ls -1 "$cache" 2>/dev/null | grep '^linux-image-' | sort -V | tail -n 1 || true)
  [[ -n "$pkg" ]] || die_infra "apt-cache knows no linux-image-amd64 and nothing is cached in $cache"
fi
kdir="$cache/$pkg"
extra_names=""
for m in "${extra_modules[@]}"; do extra_names+=" ${m%% *}"; done
# The cache keeps every module any run asked for (a new one re-prepares it once).
wanted_modules="$kBase_modules$extra_names"
if [[ -f "$kdir/modules.wanted" ]]; then
  wanted_modules="$(cat "$kdir/modules.wanted") $extra_names"
fi
wanted_modules=$(printf '%s\n' $wanted_modules | awk '!seen[$0]++' | tr '\n' ' ')

resolve_modules() {  # $1 = module tree, $2 = names: prints them with dependencies, dependencies first
  local mroot="$1" seen="" order=""
  visit() {
    local m="$1" f deps d
    case " $seen " in *" $m "*) return ;; esac
    seen="$seen $m"
    f=$(find "$mroot" -name "$m.ko" -o -name "$m.ko.xz" | head -n 1)
    [[ -n "$f" ]] || die_infra "module $m not found in $pkg"
    deps=$(modinfo -F depends "$f" | tr ',' ' ')
    for d in $deps; do visit "$d"; done
    order="$order $m"
  }
  for m in $2; do visit "$m"; done
  echo "$order"
}

prepare_kernel() {
  say "preparing $pkg in $kdir (download and unpack, once)"
  local t0 work
  t0=$(now_s)
  work=$(mktemp -d "${TMPDIR:-/tmp}/cncfnn-hil-prep.XXXXXX")
  chmod 755 "$work"
  chown _apt "$work" 2>/dev/null || true  # apt's _apt user downloads into it
  (cd "$work" && apt-get download "$pkg" >/dev/null) || { rm -rf "$work"; die_infra "apt-get download $pkg failed"; }
  dpkg -x "$work"/*.deb "$work/x" || { rm -rf "$work"; die_infra "dpkg -x of $pkg failed"; }
  mkdir -p "$work/k/modules"
  cp "$work"/x/boot/vmlinuz-* "$work/k/vmlinuz"
  local mroot order m f
  mroot=$(ls -d "$work"/x/lib/modules/*)
  order=$(resolve_modules "$mroot" "$wanted_modules") || die_infra "resolving the modules of $pkg failed"
  for m in $order; do
    f=$(find "$mroot" -name "$m.ko" -o -name "$m.ko.xz" | head -n 1)
    case "$f" in *.xz) xz -dc "$f" >"$work/k/modules/$m.ko" ;; *) cp "$f" "$work/k/modules/$m.ko" ;; esac
  done
  echo "$wanted_modules" >"$work/k/modules.wanted"
  # The base set's load order, as runners before --module read it from a shared cache.
  resolve_modules "$mroot" "$kBase_modules" >"$work/k/modules.order" || die_infra "resolving the base modules failed"
  # The uncompressed kernel boots about 3 s faster under TCG (PVH entry point).
  local off
  off=$(LC_ALL=C grep -obUaP '\xFD7zXZ\x00' "$work/k/vmlinuz" | head -n 1 | cut -d: -f1 || true)
  # (process substitution, not a pipe: xz stops at the stream's end and tail's
  # SIGPIPE would fail the pipeline under pipefail)
  if [[ -n "$off" ]] &&
    xz -dc --single-stream < <(tail -c +"$((off + 1))" "$work/k/vmlinuz") >"$work/k/vmlinux" 2>/dev/null &&
    [[ $(head -c 4 "$work/k/vmlinux" | od -An -tx1 | tr -d ' \n') == 7f454c46 ]]; then
    :
  else
    rm -f "$work/k/vmlinux"
  fi
  rm -rf "$kdir"
  mv "$work/k" "$kdir"
  rm -rf "$work"
  touch "$kdir/.complete"
  say "kernel ready in $(elapsed "$t0") s ($(du -sh "$kdir" | cut -f1))"
}

# (not "|| prepare_kernel": errexit does not apply inside a function on the left of ||)
needs_prepare() {
  [[ -f "$kdir/.complete" && -f "$kdir/modules.wanted" ]] || return 0
  local m
  for m in $wanted_modules; do [[ -f "$kdir/modules/$m.ko" ]] || return 0; done
  return 1
}
if needs_prepare; then prepare_kernel; fi
# Keep only the current kernel in the cache.
for old in "$cache"/linux-image-*; do [[ "$old" == "$kdir" ]] || rm -rf "$old"; done
flock -u 9

kernel="$kdir/vmlinuz"
[[ -f "$kdir/vmlinux" ]] && kernel="$kdir/vmlinux"
run_order=$(resolve_modules "$kdir/modules" "$kBase_modules$extra_names") || die_infra "resolving this run's modules failed"

# ---------------------------------------------------------------- one VM run
write_init() {  # $1 = initramfs root, $2 = nonce, $3 = out dir
  cat >"$1/init" <<EOF
#!/bin/busybox sh
# cncfnn HIL guest init. Never exits: a dying init panics the kernel.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
infra() { echo "CNCFNN-HIL-INFRA-$2 \$*"; poweroff -f; sleep 60; }
while read -r m params; do insmod /modules/\$m.ko \$params || infra "insmod \$m \$params failed"; done < /modules.order
mkdir -p /host /rw /newroot
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000,ro hostroot /host || infra "9p mount of / failed"
mount -t tmpfs -o size=512m tmpfs /rw
mkdir -p /rw/upper /rw/work
mount -t overlay overlay -o lowerdir=/host,upperdir=/rw/upper,workdir=/rw/work /newroot || infra "overlay failed"
mount -t proc proc /newroot/proc
mount -t sysfs sys /newroot/sys
mount -t devtmpfs dev /newroot/dev
mkdir -p /newroot/dev/shm /newroot$3
mount -t tmpfs tmpfs /newroot/dev/shm
mount -t 9p -o trans=virtio,version=9p2000.L,msize=512000 hilout /newroot$3 || infra "9p mount of $3 failed"
ip link set lo up
ip route add 239.255.0.0/16 dev lo
for v in \$(cat /vcans); do
  ip link add dev \$v type vcan && ip link set \$v up || infra "vcan \$v failed"
done
cp /run.sh /newroot/cncfnn-hil-run.sh
echo "CNCFNN-HIL-BOOTED-$2 uptime=\$(cut -d' ' -f1 /proc/uptime)"
chroot /newroot /bin/sh /cncfnn-hil-run.sh
rc=\$?
echo "CNCFNN-HIL-RESULT-$2 rc=\$rc uptime=\$(cut -d' ' -f1 /proc/uptime)"
echo \$rc > /newroot$3/rc
sync
# isa-debug-exit: qemu exits with ((rc + 1) << 1) | 1, a second result channel.
code=\$(( rc + 1 > 126 ? 126 : rc + 1 ))
printf "\\\\\$(printf %03o \$code)" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
poweroff -f
sleep 60
EOF
  chmod +x "$1/init"
}

write_run_script() {  # $1 = path; the command runs in the host's cwd with the listed env
  {
    echo "#!/bin/sh"
    local n
    for n in "${envs[@]}"; do
      if [[ -n "${!n+x}" ]]; then echo "export $n=$(shq "${!n}")"; fi
    done
    echo "cd $(shq "$PWD") || exit $kInfraRc"
    printf 'exec'
    local a
    for a in "${cmd[@]}"; do printf ' %s' "$(shq "$a")"; done
    echo
  } >"$1"
}

boot_once() {  # sets run_rc (command status) or returns 1 on infrastructure failure
  local tmp nonce out t0 qpid booted="" result="" qrc
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/cncfnn-hil.XXXXXX")
  nonce=$(od -An -N6 -tx1 /dev/urandom | tr -d ' \n')
  out="$tmp/out"
  mkdir -p "$tmp/root"/{bin,proc,sys,dev,modules} "$out"
  cp "$busybox_bin" "$tmp/root/bin/busybox"
  # This run's modules only, dependencies first, each line "name [params]".
  local m line
  : >"$tmp/root/modules.order"
  for m in $run_order; do
    cp "$kdir/modules/$m.ko" "$tmp/root/modules/"
    line=$m
    for e in "${extra_modules[@]}"; do [[ "${e%% *}" == "$m" && "$e" == *" "* ]] && line="$m ${e#* }"; done
    echo "$line" >>"$tmp/root/modules.order"
  done
  printf '%s\n' "${vcans[@]}" >"$tmp/root/vcans"
  write_init "$tmp/root" "$nonce" "$out"
  CNCFNN_HIL_OUT="$out" CNCFNN_HIL_RUN_MODE=vm write_run_script "$tmp/root/run.sh"
  (cd "$tmp/root" && find . | cpio -o -H newc --quiet >"$tmp/initramfs.cpio")

  : >"$tmp/console.log"
  t0=$(now_s)
  local boot_limit=90
  timeout --kill-after=5 "$timeout_s" qemu-system-x86_64 \
    -machine q35 -accel tcg,thread=multi -cpu max -smp 2 -m 1024 \
    -nodefaults -no-reboot -display none -monitor none \
    -serial "file:$tmp/console.log" \
    -device isa-debug-exit,iobase=0xf4,iosize=0x04 \
    -kernel "$kernel" -initrd "$tmp/initramfs.cpio" \
    -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init" \
    -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
    -virtfs "local,path=$out,mount_tag=hilout,security_model=none,multidevs=remap" \
    >"$tmp/qemu.log" 2>&1 &
  qpid=$!
  current_qpid=$qpid
  # Boot watchdog: a guest that does not reach init in time is killed and retried.
  while kill -0 "$qpid" 2>/dev/null; do
    if [[ -z "$booted" ]] && tr -d '\r' <"$tmp/console.log" 2>/dev/null | grep -q "CNCFNN-HIL-BOOTED-$nonce"; then
      booted=$(elapsed "$t0")
    fi
    if [[ -z "$booted" ]] && awk -v a="$t0" -v b="$(now_s)" -v l="$boot_limit" 'BEGIN { exit !(b - a > l) }'; then
      say "boot watchdog: no guest init after ${boot_limit} s, killing qemu"
      kill "$qpid" 2>/dev/null || true
      break
    fi
    sleep 0.2
  done
  set +e
  wait "$qpid"
  qrc=$?
  set -e
  current_qpid=""
  local log
  log=$(tr -d '\r' <"$tmp/console.log" 2>/dev/null || true)
  # Everything the guest printed between the markers is the command's output.
  printf '%s\n' "$log" | sed -n "/CNCFNN-HIL-BOOTED-$nonce/,/CNCFNN-HIL-RESULT-$nonce/p" |
    sed '1d;$d'
  result=$(printf '%s\n' "$log" | grep -o "CNCFNN-HIL-RESULT-$nonce rc=[0-9]*" | tail -n 1 | sed 's/.*rc=//' || true)
  local guest_up
  guest_up=$(printf '%s\n' "$log" | grep -o "CNCFNN-HIL-BOOTED-$nonce uptime=[0-9.]*" | sed 's/.*uptime=//' || true)
  if [[ -z "$result" && -f "$out/rc" ]]; then result=$(cat "$out/rc"); fi
  if [[ -z "$result" ]] && (( qrc >= 3 && qrc % 2 == 1 && qrc != 125 )); then result=$(( (qrc - 1) / 2 - 1 )); fi
  if [[ -z "$result" ]]; then
    say "no result from the guest (qemu status $qrc); console tail:"
    printf '%s\n' "$log" | tail -n 30 | sed 's/^/  | /' >&2
    sed 's/^/  qemu| /' "$tmp/qemu.log" >&2 || true
    printf '%s\n' "$log" | grep "CNCFNN-HIL-INFRA-$nonce" >&2 || true
    [[ "${CNCFNN_HIL_KEEP:-0}" == 1 ]] && say "kept $tmp" || rm -rf "$tmp"
    return 1
  fi
  say "mode=vm kernel=$(basename "$kernel") ($pkg): guest init at ${guest_up:-?} s guest uptime," \
    "host saw init after ${booted:-?} s, VM total $(elapsed "$t0") s"
  [[ "${CNCFNN_HIL_KEEP:-0}" == 1 ]] && say "kept $tmp" || rm -rf "$tmp"
  run_rc=$result
  return 0
}

cmd=("$@")
run_rc=""
current_qpid=""
# If ctest's timeout or a signal ends this script, take the VM down with it.
trap '[[ -n "$current_qpid" ]] && kill "$current_qpid" 2>/dev/null; exit 130' INT TERM
trap '[[ -n "$current_qpid" ]] && kill "$current_qpid" 2>/dev/null || true' EXIT
if ! boot_once; then
  say "retrying once with a fresh VM"
  boot_once || die_infra "the VM gave no result twice (see the console tails above)"
fi
say "finished rc=$run_rc in $(elapsed "$start") s"
exit "$run_rc"
