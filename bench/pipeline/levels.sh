#!/usr/bin/env bash
# Several resolutions in one run against the separate runs, same machine, same run:
#   bench/pipeline/levels.sh [build] [model:levels ...]   e.g. spot.obj:12,14,16 fandisk.obj:2%,1%,0.5%
# prints the wall seconds of `tetpress -l 12,14,16` (or -e), of each separate run, and the ratio.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
shift || true
binary="$build/apps/tetpress/tetpress"
data="$root/../shared/data"
cases=("$@")
[ ${#cases[@]} -eq 0 ] && cases=("spot.obj:12,14,16" "fandisk.obj:2%,1%,0.5%")
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

find_model() {
  for candidate in "$root/examples/$1" "$data/single/$1" "$data/multi/${1%.*}/$1" "$data/dirty/$1"; do
    [ -f "$candidate" ] && { echo "$candidate"; return; }
  done
  echo "levels.sh: no model $1" >&2
  exit 2
}

seconds() {  # wall seconds of a command
  local start end
  start=$(date +%s.%N)
  "$@" >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'
}

printf "%-14s %-16s %10s %10s %8s\n" model levels together separate ratio
for entry in "${cases[@]}"; do
  model="$(find_model "${entry%%:*}")"
  list="${entry#*:}"
  flag=-l
  [[ "$list" == *%* ]] && flag=-e
  together=$(seconds "$binary" "$model" -o "$scratch/out.msh" "$flag" "$list" -q)
  separate=0
  IFS=',' read -ra values <<< "$list"
  for value in "${values[@]}"; do
    one=$(seconds "$binary" "$model" -o "$scratch/one.msh" "$flag" "$value" -q)
    separate=$(awk -v a="$separate" -v b="$one" 'BEGIN { printf "%.3f", a + b }')
  done
  printf "%-14s %-16s %10.2f %10.2f %8.3f\n" "$(basename "$model")" "$flag $list" "$together" "$separate" \
    "$(awk -v a="$together" -v b="$separate" 'BEGIN { printf "%.3f", a / b }')"
done
