#!/usr/bin/env bash
# Every mesh of ../shared/models-wild (real downloads with their defects) offset at 1, 2 and 5 %
# of the diagonal (run by hand): outcome, wall time, peak memory, the check's deviation, meshoffset
# eval's Hausdorff and crease error against the winding-number solid's offset, crossing pairs and
# whether the output is closed. Each offset gets TIMEOUT seconds (default 600).
# Usage: bash bench/wild.sh [PERCENT ...] > bench/results/wild.md
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${MESHOFFSET_BIN:-./build/tools/meshoffset}
limit=${TIMEOUT:-600}
percents=("$@")
[ ${#percents[@]} -gt 0 ] || percents=(1 2 5)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# Real-world meshes (../shared/models-wild) at 1, 2 and 5 % of the diagonal"
echo
echo "Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(date -u +%Y-%m-%d),"
echo "commit $(git rev-parse --short HEAD); t = 1e-3 of the diagonal; each offset limited to $limit s."
echo "exit 0: written, checked within t; 9: refused as defective (written with --keep-defective for the"
echo "evaluation); 124: time limit. deviation: the check's (in t); Hausdorff and crease error: meshoffset"
echo "eval against the offset of the winding-number solid (in t); crossing: pairs of output triangles"
echo "that cross (eval); closed: no boundary or non-manifold edges. Repairs: the warning lines offset printed."
echo
echo "| mesh | d | exit | wall s | peak MB | triangles | deviation (t) | Hausdorff (t) | crease (t) | crossing | closed | repairs |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for pct in "${percents[@]}"; do
    for f in ../shared/models-wild/*.stl ../shared/models-wild/*.off ../shared/models-wild/*.obj ../shared/models-wild/*.ply; do
        [ -e "$f" ] || continue
        rm -f "$tmp/out.ply" "$tmp/stats.json"
        rc=0
        start=$(date +%s.%N)
        timeout "$limit" /usr/bin/time -f "%M" -o "$tmp/rss" "$bin" offset "$f" "$tmp/out.ply" -d "$pct%" \
            --keep-defective --stats "$tmp/stats.json" 2> "$tmp/err" || rc=$?
        wall=$(echo "$(date +%s.%N) - $start" | bc)
        ev="{}"
        [ -f "$tmp/out.ply" ] && ev=$(timeout "$limit" "$bin" eval "$f" "$tmp/out.ply" -d "$pct%" --json 2> /dev/null || echo "{}")
        python3 - "$(basename "$f")" "$pct" "$rc" "$wall" "$tmp/rss" "$tmp/stats.json" "$ev" "$tmp/err" <<'PY'
import json, os, sys
name, pct, rc, wall, rss, stats, ev, err = sys.argv[1:]
st = json.load(open(stats)) if os.path.exists(stats) else {}
ev = json.loads(ev)
t = st.get("tolerance")
peak = f"{int(open(rss).read().split()[-1]) / 1024:.0f}" if os.path.exists(rss) and open(rss).read().strip() else "-"
fmt = lambda x: f"{x / t:.2f}" if t else "-"
dev = f"{st['check_deviation_of_tolerance']:.2f}" if st.get("checked") else "-"
closed = "-"
if "boundary_edges" in ev:
    closed = "yes" if ev["boundary_edges"] == 0 and ev["nonmanifold_edges"] == 0 else f"no ({ev['boundary_edges']} boundary)"
lines = open(err).read().splitlines()
repairs = "; ".join(l.split("warning: ", 1)[1] for l in lines if "warning: " in l)[:160] or "-"
if rc not in ("0", "9"):
    repairs = (lines[-1] if lines else "")[:120]
print(f"| {name} | {pct} % | {rc} | {float(wall):.1f} | {peak} | {st.get('triangles', '-')} | {dev} | "
      f"{fmt(ev['hausdorff']) if 'hausdorff' in ev else '-'} | {fmt(ev['crease_error']) if 'crease_error' in ev else '-'} | "
      f"{ev.get('self_intersections', '-')} | {closed} | {repairs} |")
PY
    done
done
