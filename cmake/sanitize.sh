#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer and UndefinedBehaviorSanitizer and
# runs every test under them. One command: bash cmake/sanitize.sh
#   CL_ASAN_DIR (default build-asan) and CL_JOBS (default nproc) override the defaults;
#   arguments after the script are passed to ctest (e.g. -R test_pipeline).
set -euo pipefail
cd "$(dirname "$0")/.."
DIR=${CL_ASAN_DIR:-build-asan}
JOBS=${CL_JOBS:-$(nproc)}
bash cmake/setup-deps.sh
cmake -S . -B "$DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLOSURE_LOD_SANITIZE=ON
cmake --build "$DIR" -j "$JOBS"
export CLOSURE_LOD_NO_PROGRESS=1
# Embree and TBB keep allocations alive until exit; leak checking reports those, not ours.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$DIR" --output-on-failure -j 1 --timeout 3600 "$@"
