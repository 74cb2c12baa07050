#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs, and only those that are missing.
# Idempotent: prints what it installs, or that everything is present.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  libvulkan-volk-dev glslang-tools spirv-tools
  libglm-dev libtinygltf-dev nlohmann-json3-dev libopenmesh-dev libopenexr-dev
  libpng-dev libdeflate-dev libstb-dev libcli11-dev
  libgtest-dev libbenchmark-dev
  libglfw3-dev libimgui-dev xvfb xauth
)
if [ "${AR_WITH_OPENCV:-1}" = "1" ]; then PACKAGES+=(libopencv-dev); fi
# The loader fuzz campaigns (tests/fuzz/run_campaign.sh): AFL++ with GCC instrumentation.
if [ "${AR_WITH_FUZZ:-0}" = "1" ]; then PACKAGES+=(afl++); fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
