#!/usr/bin/env bash
# Installs what kettle needs from Debian 12's packages (when something is missing) and builds it
# into build/. Safe to run again: it installs nothing twice and rebuilds incrementally.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make pkg-config
          pocl-opencl-icd ocl-icd-opencl-dev opencl-headers clinfo
          libopenimageio-dev libglm-dev libembree-dev libcli11-dev libgtest-dev
          libopenvdb-dev libboost-iostreams-dev   # density grids; OpenVDB's headers and CMake module need Boost
          clang libclang-rt-dev   # clang: the fuzz test (tests/fuzz)
          oclgrind)               # the Oclgrind guard (tests/oclgrind)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
