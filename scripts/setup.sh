#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine for gssrtk: installs the packages, configures and builds.
# Idempotent; run as root (or with sudo available). Usage: ./scripts/setup.sh [build-dir]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"

packages=(
  build-essential cmake pkg-config git ca-certificates
  libeigen3-dev libsuitesparse-dev libblas-dev liblapack-dev zlib1g-dev
  libmrpt-dev mrpt-apps
  libgtest-dev googletest
  clang libclang-rt-14-dev          # libFuzzer targets and sanitizers
  rtklib                            # rnx2rtkp: the peer we compare against
  xvfb xauth imagemagick            # GUI smoke tests (RawLogViewer) and screenshots
  time                              # /usr/bin/time for peak-memory measurements
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2
echo "setup: built in $build"
