#!/usr/bin/env bash
# OpenFOAM v1912 from Debian's `openfoam` package (interFoam, gmshToFoam, setFields,
# decomposePar, postProcess in /usr/bin; etc files in /usr/share/openfoam; Open MPI).
# Idempotent: installs with apt only when the package is missing, then checks that
# interFoam runs. A clear message, and exit 1, when it is missing and we are not root.
set -euo pipefail
pkg=openfoam

installed() {
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"
}

if ! installed; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "spillbench setup: OpenFOAM (Debian package '$pkg', v1912) is not installed" >&2
    echo "  run this script as root, or: sudo apt-get install -y $pkg" >&2
    exit 1
  fi
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "spillbench setup: apt-get not found: install OpenFOAM v1912 by hand" >&2
    exit 1
  fi
  echo "spillbench setup: installing $pkg (OpenFOAM v1912) with apt"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$pkg"
fi

# The utilities find their etc files through WM_PROJECT_DIR; the packaged bashrc is
# not needed (and noisy).
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
for prog in interFoam gmshToFoam setFields decomposePar postProcess mpirun; do
  if ! command -v "$prog" >/dev/null 2>&1; then
    echo "spillbench setup: '$prog' not on PATH after installing $pkg" >&2
    exit 1
  fi
done
if ! interFoam -help >/dev/null 2>&1; then
  echo "spillbench setup: 'interFoam -help' failed (WM_PROJECT_DIR=$WM_PROJECT_DIR):" >&2
  interFoam -help >&2 || true
  exit 1
fi
echo "spillbench setup: OpenFOAM ready ($(command -v interFoam))"
