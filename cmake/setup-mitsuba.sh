#!/usr/bin/env bash
# Optional, for the same-run speed comparison with Mitsuba 3 (tests/bench/vs_mitsuba.py):
# installs Mitsuba 3.9.1, the version that rendered ../shared/reference, into a Python
# venv. Nothing of closure-lod's build or tests needs it, so CI does not call it.
#   bash cmake/setup-mitsuba.sh            # venv in ${CL_MITSUBA_VENV:-$HOME/.cache/closure-lod/mitsuba}
# Dr.Jit's LLVM backend loads libLLVM at run time. Debian 12's default libLLVM 14/15 cannot
# select the `fminimum` that Dr.Jit 1.5 emits ("LLVM ERROR: Cannot select"), so this installs
# libllvm19 from bookworm and vs_mitsuba.py points DRJIT_LIBLLVM_PATH at it.
set -euo pipefail
venv=${CL_MITSUBA_VENV:-$HOME/.cache/closure-lod/mitsuba}
pkgs=(libllvm19 python3-venv)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=""; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if [ ! -x "$venv/bin/python" ]; then
  mkdir -p "$(dirname "$venv")"
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q mitsuba==3.9.1 numpy
"$venv/bin/python" -c "import mitsuba as mi; mi.set_variant('llvm_ad_rgb'); print('setup-mitsuba: Mitsuba', mi.__version__, 'llvm_ad_rgb in $venv')"
