#!/usr/bin/env bash
# A texture that fails to decode while baking (a truncated EXR) is a clear error with
# the shader location and exit 1, not a crash, and leaves no output file behind.
#   bash tests/cli/truncated_texture.sh CLOSURE_LOD_BINARY
set -euo pipefail
BIN=$(realpath "$1")
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
oiiotool --pattern noise:type=uniform 256x256 3 -d float -o whole.exr
head -c 30000 whole.exr > cut.exr
printf 'surface m()\n{\n    color c = texture("cut.exr", u, v);\n    Ci = c * diffuse(N);\n}\n' > m.osl
set +e
CLOSURE_LOD_NO_PROGRESS=1 "$BIN" simplify m.osl --target diffuse --bake out -o out.osl 2> err.txt
rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "FAIL: exit code $rc, wanted 1" >&2; cat err.txt >&2; exit 1; }
grep -q '^m.osl:3:15: error: .*cut.exr' err.txt || { echo "FAIL: no located error" >&2; cat err.txt >&2; exit 1; }
[ ! -e out.osl ] || { echo "FAIL: out.osl was written" >&2; exit 1; }
[ -z "$(ls -A out 2>/dev/null)" ] || { echo "FAIL: files left in out/" >&2; ls out >&2; exit 1; }
echo "ok: truncated texture is a located error, exit 1, nothing written"
