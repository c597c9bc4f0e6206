#!/usr/bin/env bash
# Two builds of meshoffset side by side (run by hand): each model offset by OLD, NEW, NEW and
# OLD, back to back, so that the machine's load is shared alike; exit code, faces written, the
# check's deviation (in t), wall seconds (the faster of each build's two) and peak memory of
# each, NEW's wall over OLD's, and whether the two wrote the same file byte for byte.
# Usage: OLD=/path/to/old/meshoffset bash bench/side_by_side.sh [PERCENT ...] > result.md
#        MODELS="a.off b.stl" ... (only these files; default every sample and wild mesh)
set -euo pipefail
cd "$(dirname "$0")/.."
old=${OLD:?set OLD to the meshoffset binary to compare with}
new=${NEW:-./build/tools/meshoffset}
percents=("$@")
[ ${#percents[@]} -gt 0 ] || percents=(2)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), $(date -u +%Y-%m-%d)."
echo "OLD: $old, NEW: $new"
echo
echo "| model | d | exit old / new | faces old / new | deviation (t) old / new | wall s old / new | new / old wall | peak MB old / new | same output |"
echo "|---|---|---|---|---|---|---|---|---|"
run() { # bin model pct tag -> tag.rc tag.json tag.time
    local rc=0
    /usr/bin/time -f "%e %M" -o "$tmp/$4.time" "$1" offset "$2" "$tmp/$4.ply" -d "$3%" -q --keep-defective \
        --stats "$tmp/$4.json" 2> /dev/null || rc=$?
    echo "$rc" > "$tmp/$4.rc"
}
field() { # tag key
    python3 -c "import json,sys; s=json.load(open('$tmp/$1.json')); print(s.get('$2', '-'))" 2> /dev/null || echo "-"
}
for pct in "${percents[@]}"; do
    for f in ${MODELS:-../shared/models/*.off ../shared/models/*.obj ../shared/models-wild/*.stl ../shared/models-wild/*.off}; do
        [ -e "$f" ] || continue
        rm -f "$tmp"/*.json "$tmp"/*.ply
        # Old, new, new, old, each wall the faster of its two: the first run of a pair is slower
        # here (its fresh pages come from the host, the second reuses them), which flattered
        # whichever build ran second by up to a fifth on small meshes.
        run "$old" "$f" "$pct" old
        run "$new" "$f" "$pct" new
        run "$new" "$f" "$pct" new2
        run "$old" "$f" "$pct" old2
        read -r wo mo < <(tail -1 "$tmp/old.time")
        read -r wn mn < <(tail -1 "$tmp/new.time")
        read -r wo2 _ < <(tail -1 "$tmp/old2.time")
        read -r wn2 _ < <(tail -1 "$tmp/new2.time")
        wo=$(echo "if ($wo2 < $wo) $wo2 else $wo" | bc -l) wn=$(echo "if ($wn2 < $wn) $wn2 else $wn" | bc -l)
        dev_o=$(field old check_deviation_of_tolerance) dev_n=$(field new check_deviation_of_tolerance)
        same=no
        cmp -s "$tmp/old.ply" "$tmp/new.ply" && same=yes
        printf '| %s | %s %% | %s / %s | %s / %s | %.2f / %.2f | %.2f / %.2f | %.2f | %d / %d | %s |\n' "$(basename "$f")" "$pct" \
            "$(cat "$tmp/old.rc")" "$(cat "$tmp/new.rc")" "$(field old triangles)" "$(field new triangles)" \
            "${dev_o/-/0}" "${dev_n/-/0}" "$wo" "$wn" "$(echo "$wn / $wo" | bc -l)" $((mo / 1024)) $((mn / 1024)) "$same"
    done
done
