#!/usr/bin/env bash
# Prints a table of end-to-end meshing runs: per-stage seconds, tets, tets/s and peak memory
# (bytes per tet), for tetpress on the given models and edge lengths, and TetGen 1.5 beside
# it when `tetgen` is installed (Debian package tetgen; -pq1.2 on the same surface).
# Usage: bench/pipeline/bench_mesh.sh [build_dir] [model.obj:edge ...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
shift || true
cases=("$@")
if [ ${#cases[@]} -eq 0 ]; then
  data="$root/../shared/data/single"
  cases=("$data/spot.obj:2%" "$data/spot.obj:1%" "$data/spot.obj:0.5%" "$data/fandisk.obj:1%" "$data/rocker-arm.obj:0.5%")
fi
tetpress="$build/apps/tetpress/tetpress"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

printf '%-14s %-6s %9s %8s %8s %8s %8s %8s %8s %9s %8s %7s %7s\n' model edge tets grid_s dmesh_s comp_s impr_s total_s wall_s tets/s B/tet min_deg max_deg
for entry in "${cases[@]}"; do
  model="${entry%%:*}"
  edge="${entry##*:}"
  name="$(basename "$model" .obj)"
  /usr/bin/time -f '%e %M' -o "$work/time" "$tetpress" "$model" -o "$work/mesh.msh" -e "$edge" --report "$work/report.json" -q
  read -r wall rss_kb < "$work/time"
  /usr/bin/python3 - "$work/report.json" "$name" "$edge" "$wall" "$rss_kb" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); name, edge, wall, rss_kb = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
s = r["seconds"]; q = r["quality"]; tets = q["tets"]
print(f"{name:<14} {edge:<6} {tets:>9} {s.get('grid', 0):>8.2f} {s.get('dmesh', 0):>8.2f} {s.get('compress', 0):>8.2f} "
      f"{s.get('improve', 0):>8.2f} {r['total_seconds']:>8.2f} {wall:>8.2f} {tets / r['total_seconds']:>9.0f} "
      f"{rss_kb * 1024 / tets:>8.0f} {q['min_dihedral_deg']:>7.2f} {q['max_dihedral_deg']:>7.2f}")
PY
done

if command -v tetgen > /dev/null; then
  echo
  printf '%-14s %-8s %9s %8s %9s %8s %7s %7s\n' model switches tets wall_s tets/s B/tet min_deg max_deg
  for entry in "${cases[@]}"; do
    model="${entry%%:*}"
    name="$(basename "$model" .obj)"
    [ -f "$work/$name.off" ] || /usr/bin/python3 - "$model" "$work/$name.off" <<'PY'
import sys
v, f = [], []
for line in open(sys.argv[1]):
    t = line.split()
    if t and t[0] == "v": v.append(t[1:4])
    elif t and t[0] == "f": f.append([int(x.split("/")[0]) - 1 for x in t[1:]])
with open(sys.argv[2], "w") as out:
    out.write(f"OFF\n{len(v)} {len(f)} 0\n")
    for p in v: out.write(" ".join(p) + "\n")
    for p in f: out.write(f"{len(p)} " + " ".join(map(str, p)) + "\n")
PY
    for switches in -pq1.2; do
      /usr/bin/time -f '%e %M' -o "$work/time" tetgen "$switches" -Q "$work/$name.off" > /dev/null
      read -r wall rss_kb < "$work/time"
      "$root/../shared/tools/tetquality" "$work/$name.1.ele" > "$work/tq.json"
      /usr/bin/python3 - "$work/tq.json" "$name" "$switches" "$wall" "$rss_kb" <<'PY'
import json, sys
q = json.load(open(sys.argv[1])); name, sw, wall, rss_kb = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
tets = q["n_tets"]
print(f"{name:<14} {sw:<8} {tets:>9} {wall:>8.2f} {tets / wall:>9.0f} {rss_kb * 1024 / tets:>8.0f} "
      f"{q['min_dihedral_deg']:>7.2f} {q['max_dihedral_deg']:>7.2f}")
PY
      rm -f "$work/$name".1.*
    done
  done
fi
