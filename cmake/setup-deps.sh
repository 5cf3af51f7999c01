#!/usr/bin/env bash
# Installs the Debian 12 packages closure-lod builds against. Idempotent: it only
# calls apt-get when something is missing, and says what is missing when it cannot.
set -euo pipefail
PKGS=(cmake ninja-build g++ pkg-config
      libopenimageio-dev openimageio-tools libopencolorio-dev libopenexr-dev
      libembree-dev catch2 nlohmann-json3-dev libcli11-dev libpugixml-dev
      libtbb-dev libfmt-dev libtinyobjloader-dev libxxhash-dev
      fonts-dejavu-core)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-deps: all ${#PKGS[@]} packages present"
  exit 0
fi
echo "setup-deps: missing: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "setup-deps: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
else SUDO=""; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
