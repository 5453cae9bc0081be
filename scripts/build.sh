#!/usr/bin/env bash
# Installs the dependencies (Debian bookworm packages) and builds sphc in build/ (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${SPHC_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j"$(nproc)"
