#!/usr/bin/env bash
# Installs everything formtune needs from Debian's packages (Debian 12).
# Safe to run again; needs root (or sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libnlopt-cxx-dev libsundials-dev libceres-dev
  libbenchmark-dev libgtest-dev libgmock-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  gnuplot-nox                  # figures of the reports (SVG and PNG)
  openmpi-bin libopenmpi-dev   # optional: mpirun formtune tune (FORMTUNE_WITH_MPI, docs/cluster.md)
  python3-numpy python3-scipy  # the SciPy peer of benchmarks/peers/
  clang libfuzzer-14-dev       # the fuzz targets of tests/fuzz (scripts/fuzz.sh)
  clang-format                 # scripts/check-format.sh (CI checks .clang-format)
  pybind11-dev python3-pybind11 python3-dev python3-venv   # the Python module formtune (docs/python.md)
  python3-pytest python3-matplotlib python3-setuptools python3-wheel python3-pip
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
