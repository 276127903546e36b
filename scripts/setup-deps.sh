#!/usr/bin/env bash
# Installs the Debian 12 packages HSS needs (through sudo when not root).
# Quiet and quick when everything is already there.
set -euo pipefail
pkgs=(
  cmake ninja-build g++ pkg-config
  libvtk9-dev libvtk9-qt-dev python3-vtk9 qtbase5-dev
  libtet1.5-dev libglm-dev libhidapi-dev libjsoncpp-dev
  libbenchmark-dev libgtest-dev
  xvfb xauth x11-apps imagemagick
  libcgal-demo
  python3-numpy
  umockdev libumockdev-dev
)
missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
