#!/usr/bin/env bash
# Fuzzes the mesh readers (STL, OBJ, PLY, OFF) and the batch manifest parser with libFuzzer under
# AddressSanitizer and UBSan: `bash scripts/fuzz.sh SECONDS [TARGET...]` runs each target for
# SECONDS (default 600) from the seeds in fuzz/seeds/ plus the corpus grown by earlier runs
# (build-fuzz/corpus/). Findings land in build-fuzz/findings/; one line per target is printed:
# executions, coverage, corpus size and whether anything was found. Exit 1 on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(stl obj ply off manifest)

bash scripts/install-deps.sh
command -v clang++ >/dev/null || { echo "fuzz: clang++ is needed (apt-get install -y clang)" >&2; exit 1; }
cmake -S . -B build-fuzz -DMESHOFFSET_FUZZ=ON -DMESHOFFSET_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build build-fuzz -j"$(nproc)" >/dev/null

found=0
mkdir -p build-fuzz/findings build-fuzz/logs
for t in "${targets[@]}"; do
    corpus=build-fuzz/corpus/$t
    mkdir -p "$corpus"
    log=build-fuzz/logs/$t.log
    # -malloc_limit_mb: a header that claims a billion elements must not allocate them.
    rc=0
    build-fuzz/fuzz/fuzz_$t "$corpus" "fuzz/seeds/$t" -max_total_time="$seconds" -max_len=65536 \
        -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 \
        -artifact_prefix=build-fuzz/findings/$t- >"$log" 2>&1 || rc=$?
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
    ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
    status="no finding"
    if [ $rc -ne 0 ]; then status="FINDING (exit $rc, see $log)"; found=1; fi
    echo "fuzz_$t: ${seconds} s, $runs executions, coverage $cov edges / $ft features, corpus $(ls "$corpus" | wc -l) files, $status"
done
exit $found
