#!/usr/bin/env bash
# A scene whose inline material cannot compile (a missing texture) is an error located in
# the expression, followed by a note at the object's material in the scene file; exit 2,
# and no image is written.
#   bash tests/cli/render_material_error.sh CLOSURE_LOD_BINARY
set -euo pipefail
BIN=$(realpath "$1")
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
cat > s.json <<'JSON'
{
  "camera": {"eye": [0, 0, 4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_x": 30},
  "film": {"width": 8, "height": 8, "spp": 1},
  "environment": {"type": "constant", "radiance": [1, 1, 1]},
  "objects": [
    {"name": "ball", "sphere": {"center": [0, 0, 0], "radius": 1},
     "material": {"expression": "texture(\"missing.exr\", u, v) * diffuse(N)"}}
  ]
}
JSON
set +e
CLOSURE_LOD_NO_PROGRESS=1 "$BIN" render s.json -o out.exr 2> err.txt
rc=$?
set -e
fail() { echo "FAIL: $1" >&2; cat err.txt >&2; exit 1; }
[ "$rc" -eq 2 ] || fail "exit code $rc, wanted 2"
grep -q "<expr>:1:9: error: cannot open texture 'missing.exr'" err.txt || fail "no error located in the expression"
grep -q "^s.json:7:33: note: in the material of object 'ball'" err.txt || fail "no note at the scene's material"
[ ! -e out.exr ] || fail "out.exr was written"
[ -z "$(ls -A | grep -v -e '^s.json$' -e '^err.txt$')" ] || fail "files left behind: $(ls)"
echo "ok: a material error is located in the expression and in the scene file, exit 2, nothing written"
