#!/usr/bin/env bash
# Installs every build, test and run-time dependency from Debian 12 packages. Idempotent: does
# nothing when all packages are present. Run as root (or with sudo available).
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config clang clang-format libclang-rt-14-dev
  libvulkan-dev vulkan-tools mesa-vulkan-drivers vulkan-validationlayers
  glslang-tools glslang-dev glslc spirv-tools spirv-headers
  libglfw3-dev libglm-dev libtinygltf-dev nlohmann-json3-dev libstb-dev libeigen3-dev
  libpugixml-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  libsuitesparse-dev libopenblas-dev
  xvfb xauth ffmpeg
  libespeak-ng-dev espeak-ng-data parallel
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
