#!/usr/bin/env bash
# An incremental batch redoes a material whose texture changed, and only then:
# the texture a shader reads is one of its recorded dependencies.
#   bash tests/cli/batch_texture_deps.sh CLOSURE_LOD_BINARY
set -euo pipefail
BIN=$(realpath "$1")
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
mkdir in
oiiotool --pattern constant:color=0.2,0.4,0.6 8x8 3 -d float -o in/albedo.exr
printf 'surface tex()\n{\n    Ci = diffuse(N) * color(texture("albedo.exr", u, v));\n}\n' > in/tex.osl
run() { CLOSURE_LOD_NO_PROGRESS=1 "$BIN" batch in --target diffuse -o out -j 1 2>&1 | head -1; }
expect() {  # expect WHAT "processed" "skipped"
  local line; line=$(run)
  case "$line" in
    *"$2 processed, $3 skipped"*) echo "ok: $1" ;;
    *) echo "FAIL: $1: wanted $2 processed, $3 skipped; got: $line" >&2; exit 1 ;;
  esac
}
expect "cold run" 1 0
grep -q '"path": "in/albedo.exr"' out/tex.json || { echo "FAIL: the texture is not a recorded dependency" >&2; cat out/tex.json >&2; exit 1; }
expect "nothing changed" 0 1
oiiotool --pattern constant:color=0.9,0.1,0.1 8x8 3 -d float -o in/albedo.exr
expect "texture changed" 1 0
expect "nothing changed again" 0 1
