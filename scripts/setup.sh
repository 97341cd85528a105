#!/usr/bin/env bash
# Installs every Debian package that building, testing and benchmarking tetpress needs.
# Idempotent: when everything is present it only checks and returns.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libgtest-dev libbenchmark-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libtbb-dev
  libcgal-dev libgmp-dev libmpfr-dev tetgen    # bench only: CGAL's AABB tree and TetGen for comparison
  python3-numpy python3-scipy python3-meshio    # ../shared/tools/tetquality and read-back tests
  gmsh python3-gmsh                             # read-back tests of the writers
  pybind11-dev python3-pybind11 python3-pytest  # the Python module and its tests
  libcairo2-dev                                 # --picture (PNG and SVG)
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
