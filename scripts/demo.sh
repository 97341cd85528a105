#!/usr/bin/env bash
# Sets up, builds and runs the main job on the bundled example (examples/spot.obj): meshes
# it into out/spot.msh with a JSON report, then judges the mesh with ../shared/tools/tetquality.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh" "$root/build"
mkdir -p "$root/out"
tetpress="$root/build/apps/tetpress/tetpress"
"$tetpress" info "$root/examples/spot.obj" > "$root/out/spot-info.json"
"$tetpress" "$root/examples/spot.obj" -o "$root/out/spot.msh" -e 1% --report "$root/out/spot-report.json"
echo "demo: wrote out/spot.msh, out/spot-report.json and out/spot-info.json"
evaluator="$root/../shared/tools/tetquality"
if [ -x "$evaluator" ]; then
  "$evaluator" "$root/out/spot.msh" --surface "$root/examples/spot.obj" > "$root/out/spot-tetquality.json"
  /usr/bin/python3 - "$root/out/spot-tetquality.json" <<'PY'
import json, sys
q = json.load(open(sys.argv[1]))
d = q["distance"]
print(f"demo: tetquality: {q['n_tets']} tets, dihedral {q['min_dihedral_deg']:.2f}..{q['max_dihedral_deg']:.2f} deg, "
      f"{q['n_inverted']} inverted, Hausdorff {100 * d['hausdorff_rel']:.3f}% of the diagonal")
PY
fi
