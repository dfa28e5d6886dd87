#!/usr/bin/env bash
# System libraries that the gmsh and vtk wheels load (libGLU, X11 client libraries).
# Installed with apt when missing; a clear message when we are not root.
set -euo pipefail
need=()
for pkg in libglu1-mesa libxcursor1 libxft2 libxinerama1 libxrender1 libgl1; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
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
