#!/usr/bin/env bash
# Installs what the build needs (Debian 12 packages, with apt-get, as root), then configures
# and builds into build/. Both README commands start with it; running it again is cheap.
#   ./setup.sh            install missing packages, configure, build
#   BUILD_DIR=dir ./setup.sh   build elsewhere
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake ninja-build git pkg-config
  libvulkan-dev mesa-vulkan-drivers glslang-tools
  libglm-dev libembree-dev libopenexr-dev nlohmann-json3-dev libgtest-dev libpng-dev
  libtinyobjloader-dev libtinygltf-dev
  gnuplot-nox
  clang libclang-rt-14-dev
  vulkan-validationlayers
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -eq 0 ]; then sudo=""; elif command -v sudo >/dev/null; then sudo="sudo"; else
    echo "setup: these Debian packages are missing and installing them needs root: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build=${BUILD_DIR:-build}
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
fi
cmake --build "$build" -j "$(nproc)"
