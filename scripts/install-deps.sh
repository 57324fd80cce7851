#!/usr/bin/env bash
# Installs every Debian 12 package cncfnn needs to build, test, benchmark, run
# and package (cpack -G DEB, lintian).
# Idempotent: apt-get install of already-installed packages is a no-op.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ccache
  clang libclang-rt-14-dev  # libFuzzer and its sanitizer runtimes: fuzz/
  libeigen3-dev
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev default-jdk-headless libjchart2d-java
  libspdlog-dev libfmt-dev
  libyaml-cpp-dev
  libcli11-dev
  libreaderwriterqueue-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libsystemd-dev systemd
  can-utils iproute2
  dpkg-dev fakeroot lintian
  libfuzzylite-dev
  rt-tests
  gnuplot-nox
  qemu-system-x86 busybox-static cpio kmod xz-utils zstd
  linuxcnc-uspace linuxcnc-uspace-dev  # the linuxcnc CNC backend and its integration test (docs/linuxcnc.md)
  libcomedi-dev  # the comedi force source; its HIL test uses comedi_config's package libcomedi0 (docs/hardware.md)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
