#!/usr/bin/env bash
# Install dependencies, build, and run the main job on the bundled sample part.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out
./build/tools/meshoffset info samples/part.off
./build/tools/meshoffset offset samples/part.off out/part-offset.ply --distance 2% --stats out/part-offset.json \
    --render out/part-offset.png
./build/tools/meshoffset eval samples/part.off out/part-offset.ply --distance 2%
