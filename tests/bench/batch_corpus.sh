#!/usr/bin/env bash
# The batch figure of issue #6: the whole corpus (shaders/manifest.txt: the project's
# shaders and ../shared/corpus) through `closure-lod batch --target T --bake DIR -j N`,
# cold (empty output folder), incremental (nothing changed), after `touch` of one input
# (mtime only: content hashes decide, so nothing runs) and after an edit of one input
# (exactly that material runs). The inputs are copied to OUT/tree first, so that the
# edit does not touch the checkout or ../shared. Prints wall and CPU (user+sys) seconds,
# materials/s and the counts per run, and every failure with its error.
#   bash tests/bench/batch_corpus.sh [BUILD_DIR] [OUT]     (defaults: build, out/batch_corpus)
#   JOBS=2 TARGET=metallic_roughness override -j and --target; BAKE_ARGS="--res 256"
#   adds bake options (default: none, i.e. the bake's default resolution).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
OUT=${2:-out/batch_corpus}
JOBS=${JOBS:-2}
TARGET=${TARGET:-metallic_roughness}
BAKE_ARGS=${BAKE_ARGS:-}
BIN="$PWD/$BUILD/closure-lod"
[ -x "$BIN" ] || { echo "batch_corpus: no $BIN (build it first: ninja -C $BUILD closure-lod)" >&2; exit 2; }
[ -d ../shared/corpus ] || { echo "batch_corpus: no ../shared/corpus beside the checkout" >&2; exit 2; }
rm -rf "$OUT"
mkdir -p "$OUT/tree/main" "$OUT/tree/shared"
# The manifest names ../../shared/corpus/... relative to shaders/: keep that layout.
cp -r shaders "$OUT/tree/main/shaders"
cp -r ../shared/corpus "$OUT/tree/shared/corpus"
MANIFEST="$OUT/tree/main/shaders/manifest.txt"
RESULTS="$OUT/runs"
mkdir -p "$RESULTS"
export CLOSURE_LOD_NO_PROGRESS=1

printf 'batch_corpus: %s materials in %s, --target %s -j %s %s\n' "$(grep -cv '^\s*\(#\|$\)' "$MANIFEST")" \
  "$MANIFEST" "$TARGET" "$JOBS" "$BAKE_ARGS"
printf 'load: %s\n' "$(uptime | sed 's/.*load average: //')"
printf '%-12s %8s %8s %10s %7s %9s %8s %7s\n' run wall_s cpu_s mat/s total processed skipped failed

run() {  # run NAME: one batch run, timed; prints a row
    local name=$1 rc=0
    /usr/bin/time -f '%e %U %S' -o "$RESULTS/$name.time" \
      "$BIN" batch "$MANIFEST" --target "$TARGET" -o "$OUT/reports" --bake "$OUT/textures" -j "$JOBS" $BAKE_ARGS \
      >"$RESULTS/$name.out" 2>"$RESULTS/$name.err" || rc=$?
    if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then  # 1: some materials failed; anything else is the tool's
      echo "batch_corpus: $name: exit $rc" >&2; cat "$RESULTS/$name.err" >&2; exit 1
    fi
    # GNU time writes "Command exited with non-zero status N" first when the exit is not 0.
    read -r wall user sys < <(tail -1 "$RESULTS/$name.time")
    # "batch: N materials (...): P processed, S skipped unchanged, F failed, T s"
    local line total processed skipped failed
    line=$(grep '^batch: .* processed' "$RESULTS/$name.out")
    total=$(sed -E 's/^batch: ([0-9]+) materials.*/\1/' <<<"$line")
    processed=$(sed -E 's/.*: ([0-9]+) processed.*/\1/' <<<"$line")
    skipped=$(sed -E 's/.* ([0-9]+) skipped.*/\1/' <<<"$line")
    failed=$(sed -E 's/.* ([0-9]+) failed.*/\1/' <<<"$line")
    awk -v n="$name" -v w="$wall" -v u="$user" -v s="$sys" -v t="$total" -v p="$processed" -v k="$skipped" -v f="$failed" \
      'BEGIN { printf "%-12s %8.2f %8.2f %10.1f %7d %9d %8d %7d\n", n, w, u + s, (w > 0 ? t / w : 0), t, p, k, f }'
}

run cold
run incremental
# touch: a new mtime, the same bytes. Content hashes decide: nothing runs.
# (awk, not grep | head: head's early exit would be a pipefail.)
ONE="$OUT/tree/main/shaders/$(awk '!/^[[:space:]]*(#|$)/ && !/^\.\.\// { print; exit }' "$MANIFEST")"
touch "$ONE"
run touched
# edit: one input's bytes change (a comment): exactly that material runs.
printf '\n// edited by batch_corpus.sh\n' >> "$ONE"
run edited
echo "edited input: $ONE"

echo "failures (last run; a failed material runs again every time):"
jq -r '.materials[] | select(.status != "ok") | "  \(.name): \(.error | split("\n")[0])"' "$OUT/reports/summary.json"
echo "reports: $OUT/reports (summary.json, timings.json), textures: $OUT/textures"
du -sh "$OUT/textures" | sed 's/^/texture bytes on disk: /'
