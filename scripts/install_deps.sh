#!/usr/bin/env bash
# Installs every build, test and run dependency of autopose from Debian 12 packages.
# Idempotent: packages already present are left alone; safe to run again.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libpcl-dev libeigen3-dev libflann-dev libboost-dev libvtk9-dev
  libtet1.5-dev libspectra-dev libassimp-dev assimp-testmodels
  libgtest-dev googletest
  xvfb xauth libgl1-mesa-dri
  parallel  # GNU Parallel: the scale-out recipe and its test (doc/scale_out.md)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "[install_deps] all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "[install_deps] installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "[install_deps] done"
