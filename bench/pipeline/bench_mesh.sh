#!/usr/bin/env bash
# Prints end-to-end meshing figures in one run: tetpress per case (tets, seconds per stage,
# whole-process wall time, tets/s, peak memory and bytes per tet, dihedral range), TetGen 1.5
# and Gmsh HXT on the same surfaces beside it, and optionally a size sweep of the per-tet time.
# Usage: bench/pipeline/bench_mesh.sh [build_dir] [--sweep model:level,level,...] [case ...]
#   --sweep: per level the seconds per million output tets, whole and per stage (other: reading,
#   distances, feature sizes, diamonds, regions, writing), and at the end the slowest / fastest.
#   case = model:edge[:hxt_size:tetgen_volume]; the peers run only where their sizes are given
#   (pick them so that all three make about as many tets). Models: .obj / .off, or a multi-region
#   .json / .msh (tetpress only). Default: spot at -e 0.5% with both peers near 1M tets, saltdome
#   at -l 13, and no sweep.
# tets/s is output tets per second of whole-process wall time less tetpress's own evaluation of
# the result (its fidelity measure, which the peers do not do); both are printed.
# Peers: TetGen from Debian's tetgen (-pq1.414/10 -a VOLUME), Gmsh from python3-gmsh through
# gmsh_hxt.py (surface remeshed at HXT_SIZE, Mesh.Algorithm3D = 10, all cores); their quality
# from ../shared/tools/tetquality. A peer that fails on a surface (Gmsh's reparametrisation
# refuses some) gets a "failed" row with its exit status and last message, and the run goes on.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ] && [ -d "$1" ]; then
  build="$1"
  shift
fi
sweep=""
if [ $# -gt 1 ] && [ "$1" = "--sweep" ]; then
  sweep="$2"
  shift 2
fi
cases=("$@")
data="$root/../shared/data"
if [ ${#cases[@]} -eq 0 ]; then
  cases=("$data/single/spot.obj:0.5%:0.0141:2e-6" "$data/multi/saltdome/multi.json:l13")
fi
tetpress="$build/apps/tetpress/tetpress"
tetquality="$root/../shared/tools/tetquality"
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# run_tetpress MODEL SIZE: one run (SIZE = an -e value, or lN for -l N); prints one table row.
run_tetpress() {
  local model="$1" size="$2" name args
  name="$(basename "$(dirname "$model")")/$(basename "$model")"
  if [ "${size#l}" != "$size" ]; then args=(-l "${size#l}"); else args=(-e "$size"); fi
  /usr/bin/time -f '%e %M' -o "$work/time" "$tetpress" "$model" "${args[@]}" -o "$work/mesh.msh" \
    --report "$work/report.json" -q
  read -r wall rss_kb < "$work/time"
  "$python" - "$work/report.json" "$name" "$size" "$wall" "$rss_kb" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); name, size, wall, rss_kb = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
s = r["seconds"]; q = r["quality"]; tets = q["tets"]; ev = r.get("evaluate_seconds", 0.0)
print(f"{name:<24} {size:<6} {tets:>9} {s.get('grid', 0):>6.2f} {s.get('dmesh', 0):>6.2f} {s.get('regions', 0):>6.2f} "
      f"{s.get('compress', 0):>6.2f} {s.get('improve', 0):>6.2f} {wall:>7.2f} {ev:>6.2f} {tets / (wall - ev):>8.0f} "
      f"{rss_kb / 1024:>7.0f} {rss_kb * 1024 / tets:>6.0f} {q['min_dihedral_deg']:>6.2f} {q['max_dihedral_deg']:>7.2f}")
PY
}

# run_peer MESHER MODEL COMMAND...: runs one peer, timed, its output in $work/peer.log; on failure
# prints a "failed" row naming the exit status and the peer's last message and returns 1.
run_peer() {
  local who="$1" name="$2" status=0
  shift 2
  /usr/bin/time -f '%e %M' -o "$work/time" "$@" > "$work/peer.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    printf '%-8s %-24s failed (exit %d): %s\n' "$who" "$name" "$status" \
      "$(grep -v '^Command exited' "$work/peer.log" | grep -v '^[[:space:]]*$' | tail -n 1 | cut -c1-100)"
    return 1
  fi
}

# peer_row MESHER MODEL MESH WALL RSS_KB: one row from tetquality's figures.
peer_row() {
  "$tetquality" "$3" > "$work/tq.json"
  "$python" - "$work/tq.json" "$1" "$2" "$4" "$5" <<'PY'
import json, sys
q = json.load(open(sys.argv[1])); who, name, wall, rss_kb = sys.argv[2], sys.argv[3], float(sys.argv[4]), int(sys.argv[5])
tets = q["n_tets"]
print(f"{who:<8} {name:<24} {tets:>9} {wall:>7.2f} {tets / wall:>8.0f} {rss_kb / 1024:>7.0f} {rss_kb * 1024 / tets:>6.0f} "
      f"{q['min_dihedral_deg']:>6.2f} {q['max_dihedral_deg']:>7.2f}")
PY
}

echo "tetpress ($(nproc) cores)"
printf '%-24s %-6s %9s %6s %6s %6s %6s %6s %7s %6s %8s %7s %6s %6s %7s\n' model size tets grid dmesh regions compr improve wall_s eval_s tets/s peak_MB B/tet min max
peers=()
for entry in "${cases[@]}"; do
  IFS=: read -r model size hxt_size tetgen_volume <<< "$entry"
  run_tetpress "$model" "$size"
  if [ -n "${hxt_size:-}" ]; then peers+=("$model:$hxt_size:$tetgen_volume"); fi
done

if [ ${#peers[@]} -gt 0 ]; then
  echo
  echo "peers on the same surfaces"
  printf '%-8s %-24s %9s %7s %8s %7s %6s %6s %7s\n' mesher model tets wall_s tets/s peak_MB B/tet min max
  for entry in "${peers[@]}"; do
    IFS=: read -r model hxt_size tetgen_volume <<< "$entry"
    name="$(basename "$(dirname "$model")")/$(basename "$model")"
    if command -v tetgen > /dev/null; then
      "$python" - "$model" "$work/surface.off" <<'PY'
import shutil, sys
v, f = [], []
src = sys.argv[1]
if src.endswith(".off"):
    shutil.copy(src, sys.argv[2])
    sys.exit()
for line in open(src):
    t = line.split()
    if t and t[0] == "v": v.append(t[1:4])
    elif t and t[0] == "f": f.append([int(x.split("/")[0]) - 1 for x in t[1:]])
with open(sys.argv[2], "w") as out:
    out.write(f"OFF\n{len(v)} {len(f)} 0\n")
    for p in v: out.write(" ".join(p) + "\n")
    for p in f: out.write(f"{len(p)} " + " ".join(map(str, p)) + "\n")
PY
      if run_peer TetGen "$name" tetgen -pq1.414/10 -a"$tetgen_volume" -Q "$work/surface.off"; then
        read -r wall rss_kb < "$work/time"
        peer_row TetGen "$name" "$work/surface.1.ele" "$wall" "$rss_kb"
      fi
      rm -f "$work"/surface.1.*
    fi
    if "$python" -c "import gmsh" 2> /dev/null; then
      if run_peer HXT "$name" "$python" "$root/bench/pipeline/gmsh_hxt.py" "$model" "$hxt_size" "$work/hxt.msh" 10; then
        read -r wall rss_kb < "$work/time"
        peer_row HXT "$name" "$work/hxt.msh" "$wall" "$rss_kb"
      fi
      rm -f "$work/hxt.msh"
    fi
  done
fi

if [ -n "$sweep" ]; then
  model="${sweep%%:*}"
  levels="${sweep#*:}"
  echo
  echo "size sweep: seconds per million output tets (whole process less the evaluation; stages too)"
  printf '%-6s %9s %8s %8s %7s %6s %6s %6s %6s %6s %6s\n' level tets wall_s s/Mtet ratio B/tet grid dmesh compr improve other
  : > "$work/sweep"
  for level in ${levels//,/ }; do
    /usr/bin/time -f '%e %M' -o "$work/time" "$tetpress" "$model" -l "$level" -o "$work/mesh.msh" \
      --report "$work/report.json" -q
    read -r wall rss_kb < "$work/time"
    "$python" - "$work/report.json" "$level" "$wall" "$rss_kb" "$work/sweep" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); level, wall, rss_kb, seen = sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
tets = r["quality"]["tets"]; s = r["seconds"]; per = (wall - r.get("evaluate_seconds", 0.0)) / tets * 1e6
firsts = [float(line) for line in open(seen)]
stages = {k: s.get(k, 0.0) / tets * 1e6 for k in ("grid", "dmesh", "compress", "improve")}
other = per - sum(stages.values())
print(f"{level:<6} {tets:>9} {wall:>8.2f} {per:>8.2f} {per / (firsts[0] if firsts else per):>7.2f} {rss_kb * 1024 / tets:>6.0f} "
      f"{stages['grid']:>6.2f} {stages['dmesh']:>6.2f} {stages['compress']:>6.2f} {stages['improve']:>6.2f} {other:>6.2f}")
open(seen, "a").write(f"{per}\n")
PY
  done
  "$python" - "$work/sweep" <<'PY'
import sys
per = [float(line) for line in open(sys.argv[1])]
if per:
    print(f"flatness: slowest / fastest s/Mtet = {max(per):.2f} / {min(per):.2f} = {max(per) / min(per):.2f}x")
PY
fi
