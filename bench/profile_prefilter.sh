#!/usr/bin/env bash
# Prefilter hit rate and net time (issue: Vulkan surfel prefilter): every closed model at
# d = 2% of the diagonal: the CPU splatter with 6 and 14 views, the Vulkan backend (whatever device
# `meshoffset device` names: lavapipe here, a GPU on a GPU machine) with 6.
# Usage: bash bench/profile_prefilter.sh [MODELS_DIR] > bench/results/prefilter.md
set -euo pipefail
cd "$(dirname "$0")/.."
models=${1:-../shared/models}
bin=${MESHOFFSET_BIN:-./build/tools/meshoffset}
files=("$models"/*.off "$models"/*.obj)
[ -e "${files[0]}" ] || files=(samples/part.off)
echo "# Surfel prefilter profile, d = 2% of the diagonal, t = 1e-3 of it"
echo
echo "Machine: $(nproc) cores, $(date -u +%Y-%m-%d); Vulkan device: $("$bin" device). Net saving = exact trim of all points minus"
echo "(prefilter + exact trim of the rest); negative means the prefilter costs time."
echo
echo "| model | backend | views | points | valid | recall | false positives | prefilter s | readback s | exact trim s | net saving s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for f in "${files[@]}"; do
    "$bin" info --json "$f" | python3 -c "import json,sys; sys.exit(0 if json.load(sys.stdin)['closed_manifold'] else 1)" || continue
    for run in "cpu 6" "cpu 14" "vulkan 6"; do
        set -- $run
        "$bin" profile-prefilter "$f" -d 2% --backend $1 --views $2 --json | python3 -c "
import json, sys
j = json.load(sys.stdin)
print(f\"| $(basename "$f") | $1 | $2 | {j['points']} | {j['valid_points']} | {j['recall']:.3f} | {j['false_positives']} | {j['render_s']:.2f} | {j['readback_s']:.2f} | {j['exact_trim_s']:.2f} | {j['net_saving_s']:+.2f} |\")"
    done
done
