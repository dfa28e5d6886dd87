#!/usr/bin/env bash
# System libraries that the gmsh and vtk wheels load (libGLU, X11 client libraries),
# EGL with Mesa's software renderer for the report's off-screen pyvista renders, make
# (the matrices are makefiles), Debian's chromium (the report test opens the page
# headless), and python3-venv where python3 cannot make a virtual environment.
# Installed with apt when missing; a clear message when we are not root.
set -euo pipefail
need=()
for pkg in libglu1-mesa libxcursor1 libxft2 libxinerama1 libxrender1 libgl1 \
           libegl1 libegl-mesa0 libgl1-mesa-dri make chromium; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
# Debian's python3 needs python3-venv for `python3 -m venv` (ensurepip)
if ! python3 -c "import ensurepip, venv" >/dev/null 2>&1; then
  need+=(python3-venv)
fi
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "spillbench setup: missing system packages: ${need[*]}" >&2
  echo "  run as root, or: sudo apt-get install -y ${need[*]}" >&2
  exit 1
fi
echo "spillbench setup: installing ${need[*]} with apt"
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
