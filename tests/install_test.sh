#!/usr/bin/env bash
# cmake --install the build into a temporary prefix, then build examples/ against the installed
# package alone (find_package(meshoffset)) and run it.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR [CXXFLAGS] (the sanitizer build passes its flags)
set -euo pipefail
build=$1 src=$2 flags=${3:-}
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix/usr" >/dev/null
cmake -S "$src/examples" -B "$prefix/example" -DCMAKE_PREFIX_PATH="$prefix/usr" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$prefix/example" >/dev/null
LD_LIBRARY_PATH="$prefix/usr/lib:$prefix/usr/lib/x86_64-linux-gnu" "$prefix/example/offset_in_memory"
