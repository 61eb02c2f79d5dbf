#!/usr/bin/env bash
# Installs every Debian 12 package umbra needs to build, test and run its demo.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev libopenimageio-dev openimageio-tools libopencv-dev
  libeigen3-dev libcgal-dev libopenmesh-dev libgeographiclib-dev
  catch2 nlohmann-json3-dev libcli11-dev libgeotiff-dev libtiff-dev liberfa-dev libceres-dev
  gdal-bin jq
)
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update
"${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${packages[@]}"
