#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a fixed
# budget, seeded with the project's shaders and rule files. Prints the executions.
#   bash cmake/fuzz.sh [SECONDS_PER_TARGET]   (default 120); CL_JOBS (default nproc) sets the build jobs
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${1:-120}
bash cmake/setup-deps.sh
if ! command -v clang++-14 >/dev/null; then
  if [ "$(id -u)" -eq 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang-14 libfuzzer-14-dev libclang-rt-14-dev
  else
    echo "fuzz: needs clang-14 libfuzzer-14-dev libclang-rt-14-dev (apt-get install as root)" >&2; exit 1
  fi
fi
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCLOSURE_LOD_FUZZ=ON -DCLOSURE_LOD_SANITIZE=ON
cmake --build build-fuzz -j "${CL_JOBS:-$(nproc)}" --target fuzz_frontend fuzz_rules fuzz_scene
mkdir -p build-fuzz/corpus-frontend build-fuzz/corpus-rules build-fuzz/corpus-scene
find shaders -name '*.osl' -size -64k | head -400 | xargs -I{} cp {} build-fuzz/corpus-frontend/ 2>/dev/null || true
cp rules/*.rules build-fuzz/corpus-rules/ 2>/dev/null || true
cp tests/rewrite/fixtures/*.rules build-fuzz/corpus-rules/ 2>/dev/null || true
# The scene seeds: the reference scenes with their root made absolute (the fuzzer's input
# file lives in /dev/shm, so a relative root would leave every mesh unfound), and the
# bundled example.
REF=$(cd ../shared/reference 2>/dev/null && pwd || true)
for f in tests/reference/*.json; do
  sed "s|\"root\": \"[^\"]*\"|\"root\": \"${REF:-.}\"|" "$f" > "build-fuzz/corpus-scene/$(basename "$f")"
done
sed -e "s|\.\./\.\./\.\./shared/reference|${REF:-.}|g" -e "s|\"shader\": \"|\"shader\": \"$PWD/shaders/examples/|" \
  shaders/examples/scene.json > build-fuzz/corpus-scene/example.json
export ASAN_OPTIONS=detect_leaks=0
for t in frontend rules scene; do
  echo "== fuzz_$t for ${SECS}s"
  ./build-fuzz/tests/fuzz/fuzz_$t -max_total_time="$SECS" -timeout=10 -rss_limit_mb=4096 -max_len=65536 \
    -print_final_stats=1 build-fuzz/corpus-$t 2>&1 | grep -E "stat::number_of_executed_units|stat::peak_rss|ERROR|SUMMARY|crash-|Done" || true
done
