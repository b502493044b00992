#!/usr/bin/env bash
# Installs every Debian package memdem needs (idempotent, non-interactive; fast when all are present), then
# configures and builds (Release) into build/. Usage: bash scripts/setup.sh [--no-build | --program-only]
# (--program-only builds just build/memdem, as the main job needs; the default builds the test suites too).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake git pkg-config ca-certificates          # compiler and build tools
  libeigen3-dev                                                  # dem: linear algebra
  libdeal.ii-dev libsundials-dev                                 # fem_ref: deal.II 9.4 (UMFPACK, LAPACK, ARPACK, MPI)
  libarpack2-dev                                                 # dem: ARPACK for the DEM modal analysis (D18)
  calculix-ccx                                                   # ccx_ref: CalculiX 2.20, the third reference (issue 15)
  libopenmpi-dev openmpi-bin                                     # MPI (deal.II, parameter studies)
  libgsl-dev                                                     # compare: splines, FFT, fits
  libvtk9-dev                                                    # VTK XML output
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev       # JSON, command line, logging
  libgtest-dev libgmock-dev libbenchmark-dev                     # tests and benchmarks
  python3 python3-matplotlib python3-numpy                       # plots
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} Debian packages present"
fi

[ "${1:-}" = "--no-build" ] && exit 0
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
if [ "${1:-}" = "--program-only" ]; then
  cmake --build build -j"$jobs" --target memdem
  echo "setup: built build/memdem"
else
  cmake --build build -j"$jobs"
  echo "setup: built build/memdem and the test suites"
fi
