#!/usr/bin/env bash
# Offset benchmark (run by hand): every closed model at d = 2% of the diagonal, default
# tolerance, 1 and 2 threads; wall time, peak RSS, faces, Hausdorff, crease error, topology.
# Usage: bash bench/run_models.sh [MODELS_DIR] > bench/results/models.md
set -euo pipefail
cd "$(dirname "$0")/.."
models=${1:-../shared/models}
bin=${MESHOFFSET_BIN:-./build/tools/meshoffset}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# meshoffset on the sample models (d = 2% of the bbox diagonal, t = 1e-3 of it)"
echo
echo "Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(date -u +%Y-%m-%d)."
echo "Hausdorff and crease error are relative to the diagonal; times are whole-command wall times."
echo
echo "| model | faces in | threads | wall s | peak MB | faces out | Hausdorff | crease err | holes patched | closed | self-int. | slowest stage |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
files=("$models"/*.off "$models"/*.obj)
[ -e "${files[0]}" ] || files=(samples/part.off) # the bundled sample is a copy of models/part.off
for f in "${files[@]}"; do
    name=$(basename "$f")
    "$bin" info --json "$f" > "$tmp/info.json"
    python3 -c "import json,sys; sys.exit(0 if json.load(open('$tmp/info.json'))['closed_manifold'] else 1)" || continue
    for th in 1 2; do
        /usr/bin/time -f "%e %M" -o "$tmp/time" "$bin" offset "$f" "$tmp/out.ply" -d 2% -q --threads $th \
            --stats "$tmp/stats.json" --keep-defective || true
        [ "$th" = 2 ] && "$bin" eval "$f" "$tmp/out.ply" -d 2% --json > "$tmp/eval.json" || echo '{}' > "$tmp/eval.json"
        python3 - "$name" "$th" "$tmp" <<'PY'
import json, sys
name, th, tmp = sys.argv[1], sys.argv[2], sys.argv[3]
info = json.load(open(f"{tmp}/info.json")); st = json.load(open(f"{tmp}/stats.json"))
ev = json.load(open(f"{tmp}/eval.json")) if th == "2" else {}
wall, rss = open(f"{tmp}/time").read().split("\n")[-2].split()
slow = max(st["stages"], key=lambda s: s["seconds"])
closed = st["boundary_edges"] == 0 and st["nonmanifold_edges"] == 0 and st["nonmanifold_vertices"] == 0
fmt = lambda k: f"{ev[k]:.2e}" if k in ev else "-"
print(f"| {name} | {info['faces']} | {th} | {wall} | {int(rss)//1024} | {st['triangles']} | {fmt('hausdorff_rel')} | "
      f"{fmt('crease_error_rel')} | {st['holes_patched']} | {'yes' if closed else 'NO'} | "
      f"{ev.get('self_intersections', '-')} | {slow['name']} {slow['seconds']:.2f} s |")
PY
    done
done
