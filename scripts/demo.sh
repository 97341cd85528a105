#!/usr/bin/env bash
# Sets up, builds and runs the main job on the bundled example model (examples/spot.obj).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh" "$root/build"
mkdir -p "$root/out"
"$root/build/apps/tetpress/tetpress" info "$root/examples/spot.obj" | tee "$root/out/spot-info.json"
