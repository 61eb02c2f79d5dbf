#!/usr/bin/env bash
# The Debian 12 packages umbra needs to build, test and run its demo. `make demo` and `make test` call this
# first: with everything installed it says nothing; as root it installs what is missing (apt-get); otherwise
# it prints the one command to run and stops.
#   scripts/install-deps.sh           install what is missing (root), or say how
#   scripts/install-deps.sh --check   only report what is missing (exit 1 if anything is)
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev libopenimageio-dev openimageio-tools libopencv-dev
  libeigen3-dev libcgal-dev libopenmesh-dev libgeographiclib-dev
  catch2 nlohmann-json3-dev libcli11-dev libgeotiff-dev libtiff-dev liberfa-dev libceres-dev libxxhash-dev
  gdal-bin jq python3 gnuplot-nox ffmpeg chromium slurm-wlm clang-14 libclang-rt-14-dev
)
if ! command -v dpkg-query > /dev/null; then
  echo "install-deps: not a Debian system; install the equivalents of: ${packages[*]}" >&2
  exit 0
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "${1:-}" = "--check" ]; then
  echo "install-deps: missing Debian packages: ${missing[*]}" >&2
  exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing Debian packages: ${missing[*]}" >&2
  echo "install-deps: run once:  sudo $0   (or: sudo apt-get install ${missing[*]})" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends "${missing[@]}"
