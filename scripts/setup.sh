#!/usr/bin/env bash
# Installs forestinv's Debian packages (idempotent) and builds it in Release
# into build/. Usage: scripts/setup.sh   (as root, or with sudo available)
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libpcl-dev libceres-dev libopencv-dev libgdal-dev libtbb-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libtorch-dev
  librosbag-storage-dev libsensor-msgs-dev libroslz4-dev python3-ament-package
  libbz2-dev liblz4-dev libzstd-dev libsqlite3-dev libpng-dev
  snakemake chromium
  libgtest-dev libgmock-dev libbenchmark-dev
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

# Warnings are errors in CI (CI=true), plain warnings on a user's machine.
WERROR=OFF
if [ "${CI:-}" = "true" ]; then WERROR=ON; fi
JOBS="${FORESTINV_JOBS:-$(nproc)}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFORESTINV_WERROR="$WERROR"
cmake --build build -j"$JOBS"
echo "setup: built build/forestinv"
