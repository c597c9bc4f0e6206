#!/usr/bin/env bash
# Speed benchmark (issue 16, run by hand): a baseline build and the current build side by side
# in one run, on the finely tessellated stand-in (shape golf-ball) at 2 and 5 % and on the
# sample and wild meshes at 2 %: wall, peak memory, faces, the check's deviation, the slowest
# stages, per output triangle. Each pair runs back to back, so machine noise hits both alike.
# Usage: BASE_BIN=/path/to/old/meshoffset bash bench/speed.sh > bench/results/speed.md
#   (build the baseline from a revision: git worktree add /tmp/base REV && cmake -S /tmp/base
#    -B /tmp/base/build && cmake --build /tmp/base/build --target meshoffset)
# MODELS: space-separated mesh paths (default: the stand-in, then ../shared/models and
# ../shared/models-wild).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${MESHOFFSET_BIN:-./build/tools/meshoffset}
base=${BASE_BIN:?set BASE_BIN to the baseline meshoffset}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" shape golf-ball "$tmp/golf-ball.stl"
cases=("$tmp/golf-ball.stl 2%" "$tmp/golf-ball.stl 5%")
if [ -n "${MODELS:-}" ]; then
    for m in $MODELS; do cases+=("$m 2%"); done
else
    for m in ../shared/models/*.off ../shared/models/*.obj ../shared/models-wild/*.stl ../shared/models-wild/*.off; do
        cases+=("$m 2%")
    done
fi
echo "# Speed: baseline against current, side by side"
echo
echo "Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(date -u +%Y-%m-%d);"
echo "default tolerance (1e-3 of the diagonal), all threads. Deviation: the output check's, in t."
echo "us/tri: wall per output triangle."
echo
echo "| mesh | d | build | wall s | peak MB | faces out | deviation t | exit | us/tri | crease search s | exact trim s | sheet points | near points |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
    read -r mesh d <<< "$c"
    for which in baseline current; do
        b=$bin
        [ "$which" = baseline ] && b=$base
        rc=0
        /usr/bin/time -f "%e %M" -o "$tmp/time" timeout 900 "$b" offset "$mesh" "$tmp/out.ply" -d "$d" -q \
            --stats "$tmp/stats.json" --keep-defective > /dev/null 2>&1 || rc=$?
        [ -s "$tmp/stats.json" ] || echo '{}' > "$tmp/stats.json"
        python3 - "$(basename "$mesh")" "$d" "$which" "$rc" "$tmp" <<'PY'
import json, sys
name, d, which, rc, tmp = sys.argv[1:6]
st = json.load(open(f"{tmp}/stats.json"))
wall, rss = open(f"{tmp}/time").read().split("\n")[-2].split()
stage = {s["name"]: s["seconds"] for s in st.get("stages", [])}
tri = st.get("triangles", 0)
dev = st.get("check_deviation_of_tolerance")
print(f"| {name} | {d} | {which} | {wall} | {int(rss)//1024} | {tri} | {'-' if dev is None else f'{dev:.2f}'} | {rc} | "
      f"{(1e6 * float(wall) / tri) if tri else 0:.0f} | {stage.get('trim-boundary points', 0):.2f} | "
      f"{stage.get('exact trim', 0):.2f} | {st.get('dense_points', '-')} | {st.get('near_points', '-')} |")
PY
        rm -f "$tmp/stats.json"
    done
done
