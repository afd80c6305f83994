#!/usr/bin/env bash
# Installs every Debian 12 package toonface needs to build, run and test.
# Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config clang-format
  # vision
  libopencv-dev opencv-data libdlib-dev libdlib-data libsvm-dev libeigen3-dev
  libblas-dev liblapack-dev libgif-dev libjpeg-dev libpng-dev
  # rendering
  libosmesa6-dev libglfw3-dev libgl-dev
  # tests of the --preview window: a headless X server, xwininfo
  xvfb xauth x11-utils
  # media
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libx264-dev ffmpeg
  linux-libc-dev v4l-utils
  # tests/v4l2: a real kernel under qemu (vivid, v4l2loopback built at test time)
  qemu-system-x86 busybox-static kmod
  # the unit: systemd-analyze security (tests/integration/install_test.cpp), and
  # systemd as PID 1 in the V4L2 guest (its group "service")
  systemd
  # config, cli, logging, json
  libtomlplusplus-dev libcli11-dev libspdlog-dev nlohmann-json3-dev libsystemd-dev
  # the VDFES builder: its sketches (SVG), its patches' subdivision; the authoring
  # scripts (models/*/author_*.py)
  libpugixml-dev libopenmesh-dev python3
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # fuzz/: libFuzzer harnesses (clang, its sanitizer runtimes, llvm-symbolizer)
  clang libclang-rt-14-dev lld llvm
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
