#!/usr/bin/env bash
# Installs the Debian packages ohmdem needs (only those missing), then
# configures and builds it in ./build. Idempotent: run it as often as you like.
#
#   bash scripts/setup.sh            # Release build in ./build
#   OHMDEM_NATIVE=ON bash scripts/setup.sh   # tune for this CPU (-march=native)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config   # compiler and build tools
  libeigen3-dev                      # sparse/dense linear algebra, direct solvers
  libopenmpi-dev openmpi-bin         # distributed runs
  libhypre-dev                       # algebraic multigrid preconditioner (solver "amg-cg")
  voro++-dev                         # Laguerre (radical Voronoi) cells: surfaces = "voronoi"
  liblua5.4-dev                      # case scripts
  libhdf5-dev                        # state files (C API)
  hdf5-tools                         # h5diff: the tests compare files written on 1 and k ranks
  catch2                             # unit tests (Debian ships 2.13)
  ngspice                            # independent check of small networks
  gnuplot-nox                        # benchmark plots (benchmarks/*.gp)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "ohmdem setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DOHMDEM_NATIVE="${OHMDEM_NATIVE:-OFF}" >/dev/null
cmake --build build -j "$(nproc)"
