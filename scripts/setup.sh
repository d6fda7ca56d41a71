#!/usr/bin/env bash
# Installs every dependency from Debian's packages (Debian 12). Run as root (or with sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libspectra-dev libsundials-dev
  cyclonedds-dev cyclonedds-tools libfastrtps-dev libfastcdr-dev fastddsgen
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox iproute2 procps clang-format
  libhdf5-dev python3-h5py slurm-wlm munge
  pybind11-dev python3-dev python3-numpy
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
