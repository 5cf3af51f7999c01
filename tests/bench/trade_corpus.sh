#!/usr/bin/env bash
# The corpus-wide trade table (issue #6): every hand-written material of
# shaders/materials plus a sample of the MaterialX corpus, through `closure-lod trade`
# on the example scene (the reference sphere under sky_a, asset root shaders/materials) at a small film and spp, so
# that it runs in a few minutes on 2 cores. Prints the per-level summary (median and
# p95 of relMSE bias and HDR-FLIP, median and p95 speed-up, bake cost) and writes
# trade.csv, trade.json, summary.md, trade.svg and contact_sheet.png to OUT.
#   bash tests/bench/trade_corpus.sh [BUILD_DIR] [OUT]      (defaults: build, out/trade_corpus)
#   SIZE=48 SPP=8 THREADS=2 override the film size, samples per pixel and threads;
#   LIMIT=N measures only the first N materials of the sorted list.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
OUT=${2:-out/trade_corpus}
SIZE=${SIZE:-48}
SPP=${SPP:-8}
THREADS=${THREADS:-2}
LIMIT=${LIMIT:-0}
BIN="$BUILD/closure-lod"
[ -x "$BIN" ] || { echo "trade_corpus: no $BIN (build it first: ninja -C $BUILD closure-lod)" >&2; exit 2; }
MX=../shared/corpus/materialx/osl
mkdir -p "$OUT"
MANIFEST="$OUT/manifest.txt"
# The example scene with its asset root at shaders/materials, where those materials'
# textures are (texture() names resolve against the root, and may not leave it).
SCENE="$OUT/scene.json"
cat > "$SCENE" <<JSON
{
  "name": "trade_corpus",
  "description": "shaders/examples/scene.json with the asset root at shaders/materials (written by tests/bench/trade_corpus.sh)",
  "root": "$PWD/shaders/materials",
  "camera": {"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30},
  "film": {"width": 256, "height": 256, "spp": 64},
  "environment": {"type": "latlong", "file": "$(cd ../shared/reference && pwd)/env/sky_a.exr", "scale": 1.0},
  "objects": [
    {"name": "ball", "mesh": "$(cd ../shared/reference && pwd)/meshes/sphere.obj", "material": {"expression": "diffuse(N)"}}
  ],
  "integrator": {"max_depth": 16, "rr_depth": 5, "seed": 0}
}
JSON
{
  echo "# shaders/materials (all) and a MaterialX sample; absolute paths"
  for f in shaders/materials/*.osl; do echo "$PWD/$f"; done
  # One of each MaterialX family and look: glTF PBR, OpenPBR, Standard Surface, UsdPreviewSurface.
  for n in gltf_pbr_gold gltf_pbr_plastic gltf_pbr_carpaint open_pbr_carpaint open_pbr_velvet \
           open_pbr_aluminum_brushed standard_surface_copper standard_surface_jade standard_surface_marble_solid \
           standard_surface_wood_tiled standard_surface_thin_film usd_preview_surface_gold \
           usd_preview_surface_plastic; do
    [ -f "$MX/$n.osl" ] && echo "$(cd "$MX" && pwd)/$n.osl"
  done
} > "$MANIFEST"
echo "trade_corpus: $(grep -vc '^#' "$MANIFEST") materials (limit ${LIMIT}, 0 = all), ${SIZE}x${SIZE}, $SPP spp (reference x4), $THREADS threads"
echo "trade_corpus: load before: $(uptime | sed 's/.*load average: //')"
# exit 1 (some materials failed to measure) still leaves the tables; report it, go on.
set +e
/usr/bin/time -f "trade_corpus: wall %e s, user %U s, sys %S s, max RSS %M KiB" \
  "$BIN" trade "$MANIFEST" --scene "$SCENE" --width "$SIZE" --height "$SIZE" --spp "$SPP" \
  --threads "$THREADS" --limit "$LIMIT" -o "$OUT"
rc=$?
set -e
echo "trade_corpus: load after: $(uptime | sed 's/.*load average: //'); exit $rc"
exit $rc
