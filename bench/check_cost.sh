#!/usr/bin/env bash
# The check's cost side by side (run by hand): each model offset with the check by two builds,
# OLD and NEW, back to back, and once with --no-check by NEW; the check's seconds (its stage in
# --stats, every round) against that wall time. Only the check may differ between the builds.
# Usage: OLD=/path/meshoffset NEW=/path/meshoffset [MODELS="a.off b.obj"] bash bench/check_cost.sh 1 2
set -euo pipefail
cd "$(dirname "$0")/.."
old=${OLD:?OLD=build of the baseline}
new=${NEW:-./build/tools/meshoffset}
percents=("$@")
[ ${#percents[@]} -gt 0 ] || percents=(1 2)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| model | d | check s old | check s new | new / old | wall s --no-check | old / no-check wall | new / no-check wall | same output |"
echo "|---|---|---|---|---|---|---|---|---|"
for pct in "${percents[@]}"; do
    for f in ${MODELS:-../shared/models/*.off ../shared/models/*.obj}; do
        [ -e "$f" ] || continue
        "$old" offset "$f" "$tmp/old.ply" -d "$pct%" -q --keep-defective --stats "$tmp/old.json" 2> /dev/null || true
        "$new" offset "$f" "$tmp/new.ply" -d "$pct%" -q --keep-defective --stats "$tmp/new.json" 2> /dev/null || true
        start=$(date +%s.%N)
        "$new" offset "$f" "$tmp/plain.ply" -d "$pct%" -q --no-check --keep-defective 2> /dev/null || true
        plain=$(echo "$(date +%s.%N) - $start" | bc)
        same=no
        cmp -s "$tmp/old.ply" "$tmp/new.ply" && same=yes
        python3 - "$(basename "$f")" "$pct" "$plain" "$tmp/old.json" "$tmp/new.json" "$same" <<'PY'
import json, sys
name, pct, plain, old, new, same = sys.argv[1:]
plain = float(plain)
def check_s(path):
    return sum(s["seconds"] for s in json.load(open(path))["stages"] if s["name"].endswith("check"))
o, n = check_s(old), check_s(new)
print(f"| {name} | {pct} % | {o:.3f} | {n:.3f} | {n / o:.2f} | {plain:.2f} | {o / plain * 100:.0f} % | {n / plain * 100:.0f} % | {same} |")
PY
    done
done
