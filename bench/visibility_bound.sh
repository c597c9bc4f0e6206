#!/usr/bin/env bash
# Upper bound of six-view prefilter recall (run by hand, after scripts/build-bench.sh): for every
# closed model at d = 2 % of its diagonal, the share of the offset surface seen from any of the
# six axis directions at all (bench/visibility_bound.cpp), beside the recall the surfel
# prefilter reached (bench/results/prefilter.md, CPU backend, 6 views).
# Usage: bash bench/visibility_bound.sh [MODELS_DIR] > bench/results/visibility-bound.md
set -euo pipefail
cd "$(dirname "$0")/.."
models=${1:-../shared/models}
bin=./build-bench/tools/meshoffset
vb=./build-bench/bench/visibility_bound
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# Six-view visibility bound of the surfel prefilter's recall (d = 2 % of the diagonal)"
echo
echo "Machine: $(nproc) cores, $(date -u +%Y-%m-%d). \"seen\": share of the offset mesh's area (face samples)"
echo "facing an axis view and within two pixels (diagonal / 2000) in depth of the nearest surface over"
echo "3x3 pixels in at least one: no rule that marks only what a view sees can find more. \"judged\":"
echo "the same, counting only views the surface faces by at least kMinFacing (0.05), the prefilter's"
echo "limit. \"recall\": bench/results/prefilter.md (points, not area: the two differ by sampling density)."
echo
echo "| model | seen (bound) | judged (bound) | recall, 6 views | +X | -X | +Y | -Y | +Z | -Z |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for f in "$models"/*.off "$models"/*.obj; do
    name=$(basename "$f")
    "$bin" info --json "$f" > "$tmp/info.json"
    python3 -c "import json,sys; sys.exit(0 if json.load(open('$tmp/info.json'))['closed_manifold'] else 1)" || continue
    "$bin" offset "$f" "$tmp/out.ply" -d 2% -q
    "$vb" "$tmp/out.ply" > "$tmp/vb.json"
    python3 - "$name" "$tmp/vb.json" bench/results/prefilter.md <<'PY'
import json, sys
name, vb, page = sys.argv[1], json.load(open(sys.argv[2])), sys.argv[3]
recall = "-"
for line in open(page):
    cells = [c.strip() for c in line.split("|")]
    if len(cells) > 6 and cells[1] == name and cells[2] == "cpu" and cells[3] == "6":
        recall = cells[6]
views = " | ".join(f"{x:.3f}" for x in vb["per_view"])
print(f"| {name} | {vb['seen']:.3f} | {vb['seen_judged']:.3f} | {recall} | {views} |")
PY
done
