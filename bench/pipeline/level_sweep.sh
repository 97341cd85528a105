#!/usr/bin/env bash
# Prints, per model and finest level, what each stage did: tets, halted marked vertices, seconds
# per stage, dihedral range after compression and after the improvement stage (tetpress's
# report, which agrees with ../shared/tools/tetquality), H / finest edge and the volume error.
# Usage: bench/pipeline/level_sweep.sh [build_dir] [model:level,level,...[:option,option] ...]
#   a level ending in % is an edge length (-e) instead; the options after a second colon go to
#   tetpress (e.g. cow.obj:1%:--allow-self-intersections).
#   default: spot at levels 12..19 (all three residues mod 3).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
shift || true
cases=("$@")
if [ ${#cases[@]} -eq 0 ]; then
  cases=("$root/../shared/data/single/spot.obj:12,13,14,15,16,17,18,19")
fi
tetpress="$build/apps/tetpress/tetpress"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

printf '%-16s %3s %9s %7s %6s %6s %6s %6s %6s %6s %6s %13s %13s %6s %7s %8s\n' model lvl tets halted '%' \
  grid_s dmesh_s regn_s comp_s impr_s total_s 'compressed' 'improved' H/edge vol% B/tet
for entry in "${cases[@]}"; do
  model="${entry%%:*}"
  rest="${entry#*:}"
  levels="${rest%%:*}"
  options=()
  if [ "$rest" != "$levels" ]; then
    extra="${rest#*:}"
    read -r -a options <<< "${extra//,/ }"
  fi
  name="$(basename "$model")"
  case "$name" in multi.json | *.msh) name="$(basename "$(dirname "$model")")" ;; esac
  for level in ${levels//,/ }; do
    resolution=(-l "$level")
    case "$level" in *%) resolution=(-e "$level") ;; esac
    /usr/bin/time -f '%e %M' -o "$work/time" "$tetpress" "$model" -o "$work/mesh.msh" "${resolution[@]}" "${options[@]}" --report "$work/report.json" -q
    read -r wall rss_kb < "$work/time"
    /usr/bin/python3 - "$work/report.json" "$name" "$level" "$rss_kb" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); name, level, rss_kb = sys.argv[2], sys.argv[3], int(sys.argv[4])
s, q, c, f, i = r["seconds"], r["quality"], r["compress"], r["fidelity"], r["improve"]
tets = q["tets"]
before = f"{i.get('min_dihedral_before_deg', q['min_dihedral_deg']):.2f}/{i.get('max_dihedral_before_deg', q['max_dihedral_deg']):.2f}"
after = f"{q['min_dihedral_deg']:.2f}/{q['max_dihedral_deg']:.2f}"
pct = 100.0 * c["halted"] / max(1, c["marked"])
print(f"{name[-16:]:<16} {level:>3} {tets:>9} {c['halted']:>7} {pct:>6.1f} {s.get('grid', 0):>6.1f} {s.get('dmesh', 0):>6.1f} "
      f"{s.get('regions', 0):>6.1f} {s.get('compress', 0):>6.1f} {s.get('improve', 0):>6.1f} {r['total_seconds']:>6.1f} "
      f"{before:>13} {after:>13} {f['hausdorff_over_finest_edge']:>6.2f} {100 * f['volume_error_rel']:>7.3f} "
      f"{rss_kb * 1024 / tets:>8.0f}")
PY
  done
done
