#!/usr/bin/env bash
# Configures and builds the project (Release by default) into ./build with two jobs.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_TYPE="${BUILD_TYPE:-Release}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" >/dev/null
cmake --build build -j "${JOBS:-2}"
