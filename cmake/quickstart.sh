#!/usr/bin/env bash
# Installs what is missing, builds closure-lod, and runs the main job on the bundled
# example: the car paint material simplified into its whole LOD chain.
set -euo pipefail
cd "$(dirname "$0")/.."
bash cmake/setup-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target closure-lod
./build/closure-lod lod shaders/examples/car_paint.osl -o out/car_paint
echo "closure-lod: outputs in out/car_paint/"
ls -l out/car_paint
