#!/usr/bin/env bash
# Installs hexo's build dependencies (Debian bookworm, as root), builds it into ./build and installs
# the Python package into a virtual environment at ./.venv (which sees Debian's NumPy, pytest,
# matplotlib and pandas; pip fetches the build backend, scikit-build-core, and pybind11 from PyPI).
set -euo pipefail
cd "$(dirname "$0")/.."
export DEBIAN_FRONTEND=noninteractive
if [ "$(id -u)" -eq 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends \
    ca-certificates cmake g++ make pkg-config \
    libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libsundials-dev libsuitesparse-dev catch2 \
    libosmesa6-dev libpng-dev libcairo2-dev libgif-dev fonts-dejavu-core \
    libcli11-dev nlohmann-json3-dev libbenchmark-dev python3 \
    python3-dev python3-venv python3-pip python3-numpy python3-pytest python3-matplotlib python3-pandas > /dev/null
else
  echo "setup.sh: not root, skipping apt-get (the packages must already be installed)" >&2
fi
# optional (HEXO_PINOCCHIO=1): Pinocchio for the benchmark's side-by-side comparison (bench/CMakeLists.txt),
# the PyPI wheel `pin` in a virtual environment of its own (it brings a NumPy 2 that Debian's pandas and
# matplotlib in .venv cannot use; about 0.5 GB, and the benchmark takes about a minute longer to build)
if [ "${HEXO_PINOCCHIO:-0}" = 1 ]; then
  [ -x .venv-pinocchio/bin/python ] || /usr/bin/python3 -m venv .venv-pinocchio
  .venv-pinocchio/bin/python -m pip install -q --disable-pip-version-check pin
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHEXO_WARNINGS_AS_ERRORS=ON > /dev/null
cmake --build build -j"$(nproc)"
# Debian's Python (its NumPy and headers), whatever python3 comes first on the PATH
python=/usr/bin/python3
[ -x "$python" ] || python=$(command -v python3)
[ -x .venv/bin/python ] || "$python" -m venv --system-site-packages .venv
# the Python package: the library compiled once more, statically, into the extension (build/python)
CMAKE_BUILD_PARALLEL_LEVEL=$(nproc) .venv/bin/python -m pip install -q --disable-pip-version-check .
