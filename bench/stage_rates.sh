#!/usr/bin/env bash
# Points per second of each cloud stage on the bundled sample at the default tolerance,
# 1 and 2 threads, side by side in one run (offset-cloud issue benchmark).
# Usage: bash bench/stage_rates.sh [MESH] [DISTANCE] > bench/results/stage-rates.md
set -euo pipefail
cd "$(dirname "$0")/.."
mesh=${1:-samples/part.off}
dist=${2:-2%}
bin=${MESHOFFSET_BIN:-./build/tools/meshoffset}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for th in 1 2; do "$bin" offset "$mesh" "$tmp/o.ply" -d "$dist" -q --threads $th --stats "$tmp/s$th.json"; done
python3 - "$tmp" "$mesh" "$dist" <<'PY'
import json, sys
tmp, mesh, dist = sys.argv[1:]
a, b = (json.load(open(f"{tmp}/s{t}.json")) for t in (1, 2))
print(f"# Stage rates: {mesh}, d = {dist}, t = 1e-3 of the diagonal\n")
print("Points are what each stage produced (triangles for the meshing stages).\n")
print("| stage | points | 1 thread s | points/s | 2 threads s | points/s | speed-up |")
print("|---|---|---|---|---|---|---|")
for x, y in zip(a["stages"], b["stages"]):
    r1 = x["points"] / max(x["seconds"], 1e-9); r2 = y["points"] / max(y["seconds"], 1e-9)
    print(f"| {x['name']} | {x['points']} | {x['seconds']:.3f} | {r1:,.0f} | {y['seconds']:.3f} | {r2:,.0f} | {x['seconds']/max(y['seconds'],1e-9):.2f} |")
print(f"| **total** | | {a['seconds']:.2f} | | {b['seconds']:.2f} | | {a['seconds']/b['seconds']:.2f} |")
PY
