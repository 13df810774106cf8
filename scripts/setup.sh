#!/usr/bin/env bash
# Installs every Debian 12 package vdbnoise needs to build, test and render. Idempotent.
# Usage: scripts/setup.sh [--with-blender]   (root or sudo; apt-get only)
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libopenvdb-dev libopenvdb-tools python3-openvdb
  libnanovdb-dev libnanovdb-tools  # .nvdb output; nanovdb_validate and nanovdb_convert in tests
  libopenexr-dev libimath-dev libtbb-dev libblosc-dev zlib1g-dev libboost-iostreams-dev
  libglm-dev libcli11-dev nlohmann-json3-dev libpng-dev libassimp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev llvm  # .ci/sanitize.sh: clang, libFuzzer runtime, llvm-symbolizer
  clang-format  # .ci/check_style.sh (clang-format 14)
  python3-numpy python3-matplotlib
  pybind11-dev python3-pytest  # the Python module and its tests
  slurm-wlm munge  # tests/slurm: a one-node Slurm cluster (ctest -L slurm)
)
if [[ "${1:-}" == "--with-blender" ]]; then
  packages+=(blender)
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
