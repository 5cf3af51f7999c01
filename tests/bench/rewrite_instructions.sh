#!/usr/bin/env bash
# rewrite_instructions.sh BENCH_REWRITE [TARGET...]
# Warm instructions per rewrite_in_place call, by callgrind: the figure to compare two
# builds of the rewriter by, since this machine's wall clock swings by +-30 % (issue 3).
# For each target (default: all three) it runs bench_rewrite twice on the target's fixed
# manifest of the materials around the median (manifests/mid_TARGET.txt), differing only
# in --reps, collecting only inside rewrite_in_place. Each repetition calls
# rewrite_in_place three times per material (the wall-clock loop, the CPU-time loop and
# the copy+rewrite loop), so
#   per rewrite = (Ir(R2) - Ir(R1)) / (3 * (R2 - R1) * materials).
# PROGRAMS=interpreted counts the interpreter on the same programs instead of the
# compiled ones (compiled_rules.h). Needs valgrind. Prints one line per target.
set -euo pipefail
BIN=${1:?usage: rewrite_instructions.sh BENCH_REWRITE [TARGET...]}
shift
[ -x "$BIN" ] || { echo "rewrite_instructions.sh: $BIN is not an executable bench_rewrite" >&2; exit 2; }
command -v valgrind > /dev/null || { echo "rewrite_instructions.sh: needs valgrind (apt-get install valgrind)" >&2; exit 2; }
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(diffuse glossy_diffuse metallic_roughness)
HERE=$(cd "$(dirname "$0")" && pwd)
R1=3 R2=13
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for T in "${TARGETS[@]}"; do
  MAN=$HERE/manifests/mid_$T.txt
  [ -f "$MAN" ] || { echo "rewrite_instructions.sh: no manifest $MAN" >&2; exit 2; }
  N=$(grep -cv '^#' "$MAN")
  for R in $R1 $R2; do
    valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$R" --toggle-collect='*rewrite_in_place*' \
      "$BIN" --no-full --reps $R --target "$T" --programs "${PROGRAMS:-compiled}" "$MAN" > /dev/null 2> "$tmp/err.$R" ||
      { echo "rewrite_instructions.sh: bench_rewrite failed under callgrind:" >&2; tail -5 "$tmp/err.$R" >&2; exit 2; }
  done
  I1=$(awk '/^summary:/{print $2; exit}' "$tmp/cg.$R1")
  I2=$(awk '/^summary:/{print $2; exit}' "$tmp/cg.$R2")
  awk -v t="$T" -v n="$N" -v a="$I1" -v b="$I2" -v r1=$R1 -v r2=$R2 -v p="${PROGRAMS:-compiled}" \
    'BEGIN { printf "%-20s %d materials  %.1f instructions per rewrite (%s programs)\n", t, n, (b - a) / (3 * (r2 - r1) * n), p }'
done
