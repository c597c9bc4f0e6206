#!/usr/bin/env bash
# Build meshoffset and the benchmark programs (bench/, -DMESHOFFSET_BENCH=ON) into build-bench/.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMESHOFFSET_BENCH=ON -DMESHOFFSET_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)"
