#!/usr/bin/env bash
# Installs the Debian 12 packages scantour needs to build, test and benchmark.
# apt-get only, no recommends; safe to run again (already installed packages are kept).
set -euo pipefail
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (it calls apt-get)" >&2
  exit 1
fi
packages=(
  build-essential cmake pkg-config git ca-certificates clang-format
  libeigen3-dev
  libpcl-dev
  liboctomap-dev
  libembree-dev libtbb-dev
  libompl-dev libode-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libcairo2-dev libproj-dev libgdal-dev gdal-bin
  coinor-libclp-dev
  openmpi-bin libopenmpi-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
