#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test (unit and image).
# This is the README's second command and what .ci/run calls.
set -euo pipefail
cd "$(dirname "$0")/.."
bash cmake/setup-deps.sh
BUILD=${BUILD_DIR:-build}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD" -j "$(nproc)"
# Progress bars off: the test logs are read by people and by CI.
export CLOSURE_LOD_NO_PROGRESS=1
ctest --test-dir "$BUILD" --output-on-failure -j 1 --timeout 900
