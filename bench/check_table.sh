#!/usr/bin/env bash
# The output check on every mesh (run by hand): each model of ../shared/models and
# ../shared/models-wild offset at the given distances (default 1 2 5 10 % of the diagonal) with the
# check and, side by side, without it; the outcome (exit code), the check's reported deviation,
# meshoffset eval's Hausdorff of what was written, crossing pairs, and both wall times.
# Usage: bash bench/check_table.sh [PERCENT ...] > bench/results/check.md
#        MODELS="a.off b.stl" bash bench/check_table.sh 5 (only these files; no header with NO_HEADER=1)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${MESHOFFSET_BIN:-./build/tools/meshoffset}
percents=("$@")
[ ${#percents[@]} -gt 0 ] || percents=(1 2 5 10)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -z "${NO_HEADER:-}" ]; then
echo "# The output check on every model (t = 1e-3 of the bbox diagonal)"
echo
echo "Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(date -u +%Y-%m-%d)."
echo "exit: 0 written and within t; 9 refused as defective (--keep-defective wrote it for the evaluation);"
echo "6 input refused before any work. deviation: the check's largest |dist - d| (in t) on the kept"
echo "round; Hausdorff: meshoffset eval on the written mesh (in t); rounds: repair rounds of the kept"
echo "mesh. Wall times are whole-command seconds, with the check and with --no-check, run back to back;"
echo "check stages: the seconds of the check itself (every round), against the wall time without it;"
echo "local repair: the seconds of the repairs at its failures (their checks included)."
echo
echo "| model | d | exit | deviation (t) | eval Hausdorff (t) | crossing pairs | rounds | wall s | wall s --no-check | check stages s | check / no-check wall | local repair s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
fi
for pct in "${percents[@]}"; do
    for f in ${MODELS:-../shared/models/*.off ../shared/models/*.obj ../shared/models-wild/*.stl ../shared/models-wild/*.off}; do
        [ -e "$f" ] || continue
        name=$(basename "$f")
        rm -f "$tmp/out.ply" "$tmp/stats.json"
        start=$(date +%s.%N)
        rc=0
        "$bin" offset "$f" "$tmp/out.ply" -d "$pct%" -q --keep-defective --stats "$tmp/stats.json" 2> "$tmp/err" || rc=$?
        wall=$(echo "$(date +%s.%N) - $start" | bc)
        start=$(date +%s.%N)
        "$bin" offset "$f" "$tmp/plain.ply" -d "$pct%" -q --no-check --keep-defective 2> /dev/null || true
        plain=$(echo "$(date +%s.%N) - $start" | bc)
        ev="{}"
        [ -f "$tmp/out.ply" ] && ev=$("$bin" eval "$f" "$tmp/out.ply" -d "$pct%" --json 2> /dev/null || echo "{}")
        python3 - "$name" "$pct" "$rc" "$wall" "$plain" "$tmp/stats.json" "$ev" "$tmp/err" <<'PY'
import json, os, sys
name, pct, rc, wall, plain, stats, ev, err = sys.argv[1:]
st = json.load(open(stats)) if os.path.exists(stats) else {}
ev = json.loads(ev)
t = st.get("tolerance") or (1e-3 * ev["diagonal"] if "diagonal" in ev else None)
dev = f"{st['check_deviation_of_tolerance']:.2f}" if st.get("checked") else "-"
haus = f"{ev['hausdorff'] / t:.2f}" if "hausdorff" in ev and t else "-"
cross = str(ev.get("self_intersections", "-"))
rounds = str(st.get("repair_rounds", "-"))
wall, plain = float(wall), float(plain)
check_s = sum(s["seconds"] for s in st.get("stages", []) if s["name"].endswith("check"))
repair_s = sum(s["seconds"] for s in st.get("stages", []) if s["name"] == "local repair")
share = f"{check_s / plain * 100:.0f} %" if st and plain > 0 else "-"
note = ""
if rc == "6":
    note = " (" + open(err).read().strip().split(": ", 1)[-1][:60] + ")"
print(f"| {name} | {pct} % | {rc}{note} | {dev} | {haus} | {cross} | {rounds} | {wall:.1f} | {plain:.1f} | {check_s:.2f} | {share} | {repair_s:.2f} |")
PY
    done
done
