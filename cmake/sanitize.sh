#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer and UndefinedBehaviorSanitizer and
# runs every test under them. One command: bash cmake/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash cmake/setup-deps.sh
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLOSURE_LOD_SANITIZE=ON
cmake --build build-asan -j "$(nproc)"
export CLOSURE_LOD_NO_PROGRESS=1
# Embree and TBB keep allocations alive until exit; leak checking reports those, not ours.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j 1 --timeout 3600
