#!/usr/bin/env bash
# Installs every Debian 12 package meshoffset needs to build, test and render.
# Idempotent and quiet; any failure stops the script with a message.
set -euo pipefail

packages=(
    build-essential cmake pkg-config
    libtbb-dev libglm-dev
    libvulkan-dev mesa-vulkan-drivers glslang-tools
    libgtest-dev libgmock-dev libcli11-dev
    libpng-dev nlohmann-json3-dev
    python3-dev python3-numpy python3-pybind11 pybind11-dev python3-pytest
)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}" >&2
if ! $SUDO apt-get update -qq >/dev/null; then
    echo "install-deps: apt-get update failed" >&2; exit 1
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; then
    echo "install-deps: apt-get install failed for: ${missing[*]}" >&2; exit 1
fi
