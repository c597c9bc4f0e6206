#!/usr/bin/env bash
# Install dependencies, build, run every test. The CI entry point (.ci/run calls this).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 600
