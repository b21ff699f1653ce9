#!/usr/bin/env bash
# Installs hexo's build dependencies (Debian bookworm, as root) and builds it into ./build.
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
if [ "$(id -u)" -eq 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends \
    ca-certificates cmake g++ make pkg-config \
    libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libsundials-dev libsuitesparse-dev catch2 \
    libosmesa6-dev libpng-dev libcairo2-dev libgif-dev fonts-dejavu-core \
    libcli11-dev nlohmann-json3-dev libbenchmark-dev python3 > /dev/null
else
  echo "setup.sh: not root, skipping apt-get (the packages must already be installed)" >&2
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHEXO_WARNINGS_AS_ERRORS=ON > /dev/null
cmake --build build -j"$(nproc)"
