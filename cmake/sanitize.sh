#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer and UndefinedBehaviorSanitizer and
# runs every test under them. One command: bash cmake/sanitize.sh
#   CL_ASAN_DIR (default build-asan) and CL_JOBS (default nproc) override the defaults;
#   arguments after the script are passed to ctest (e.g. -R pipeline).
#   Only the test binaries are built (the benches and the CLI add nothing that ctest runs);
#   CL_ASAN_ALL=1 builds every target; CL_ASAN_TESTS="eval render" only those test
#   binaries (then pass -R '^(eval|render)$' for ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
DIR=${CL_ASAN_DIR:-build-asan}
JOBS=${CL_JOBS:-$(nproc)}
bash cmake/setup-deps.sh
# -O1 -g1: the optimisation level the sanitizers are made for (no frames folded away)
# and line tables for the reports, at about half the compile time of -O2 -g.
cmake -S . -B "$DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLOSURE_LOD_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
if [ "${CL_ASAN_ALL:-0}" = 1 ]; then
  cmake --build "$DIR" -j "$JOBS"
else
  # One test_<dir> binary per tests/<dir>/ holding .cpp files (tests/CMakeLists.txt).
  targets=()
  for d in ${CL_ASAN_TESTS:-}; do targets+=("test_$d"); done
  [ ${#targets[@]} -gt 0 ] || for d in tests/*/; do
    d=${d%/}; d=${d#tests/}
    case $d in bench|fuzz) continue ;; esac
    compgen -G "tests/$d/*.cpp" >/dev/null && targets+=("test_$d")
  done
  # The CLI too: ctest's cli_* checks run the closure-lod binary.
  cmake --build "$DIR" -j "$JOBS" --target "${targets[@]}" closure-lod
fi
export CLOSURE_LOD_NO_PROGRESS=1
# Embree and TBB keep allocations alive until exit; leak checking reports those, not ours.
# OpenImageIO 2.4's TextureSystem::destroy() deletes its implementation through the
# base class with a sized delete (inside libOpenImageIO, not our code): not checked.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:new_delete_type_mismatch=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$DIR" --output-on-failure -j 1 --timeout 3600 "$@"
