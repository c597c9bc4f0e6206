#!/usr/bin/env bash
# Configure and build meshoffset (Release) into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
# The Python module is built for Debian's python3 (where python3-numpy and pybind11 are), also
# where another python3 comes first on PATH.
python=$(command -v /usr/bin/python3 || command -v python3)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE="$python" -DPYTHON_EXECUTABLE="$python" >/dev/null
cmake --build build -j"$(nproc)"
