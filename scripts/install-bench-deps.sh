#!/usr/bin/env bash
# What the benchmarks need beyond the main build (never needed by the build or the tests):
# OpenVDB for the volumetric baseline (its CMake module wants Boost iostreams), GNU time for
# peak memory, python3 for the driver, nanoflann for the spatial-index micro-benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
apt-get update
apt-get install -y libopenvdb-dev libboost-iostreams-dev libnanoflann-dev time python3
