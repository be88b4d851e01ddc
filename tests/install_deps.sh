#!/usr/bin/env bash
# Installs every Debian 12 package Impasto builds, runs and tests with. Safe to run again: when all
# are present already it changes nothing and does not touch the network.
set -euo pipefail
# openimageio-tools: OpenImageIO's CMake package refers to its tools (iconvert...) and fails without them.
# libglfw3-dev, libimgui-dev: the `impasto view` window (GLFW) and its parameter panel (Dear ImGui).
# slurm-wlm, munge: the farm test runs a one-node Slurm cluster on localhost (tests/farm_slurm_test.sh).
packages=(
  cmake ninja-build g++ pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools
  libglm-dev libopencv-dev libopenimageio-dev openimageio-tools libcli11-dev nlohmann-json3-dev libgtest-dev
  libpng-dev libjpeg62-turbo-dev
  opencv-doc ffmpeg gmic
  frei0r-plugins-dev
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev gstreamer1.0-tools gstreamer1.0-plugins-base
  gstreamer1.0-plugins-good
  vulkan-tools xvfb xdotool x11-apps x11-utils netpbm libxcb1-dev
  slurm-wlm munge
  libglfw3-dev libimgui-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install_deps: installing ${missing[*]}" >&2
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
