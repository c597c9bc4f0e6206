#!/usr/bin/env bash
# Install dependencies, build, run every test. The CI entry point (.ci/run calls this).
#   bash scripts/test.sh              Release build in build/, all tests
#   bash scripts/test.sh --sanitize   the same under AddressSanitizer and UBSan in build-sanitize/
#                                     (by hand: about three times slower, not in CI)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
if [ "${1:-}" = "--sanitize" ]; then
    python=$(command -v /usr/bin/python3 || command -v python3)
    cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMESHOFFSET_SANITIZE=ON \
          -DPython3_EXECUTABLE="$python" -DPYTHON_EXECUTABLE="$python" >/dev/null
    cmake --build build-sanitize -j"$(nproc)"
    cd build-sanitize
    # Mesa's lavapipe and LLVM keep allocations until exit: not ours (scripts/lsan.supp).
    export LSAN_OPTIONS="suppressions=$PWD/../scripts/lsan.supp:print_suppressions=0"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    ctest --output-on-failure -j"$(nproc)" --timeout 1800
    exit
fi
bash scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 600
