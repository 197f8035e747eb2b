#!/usr/bin/env bash
# Installs the Debian packages lavaflow needs (only those missing), then
# configures and builds into ./build. Used by run_default.sh, test.sh and CI.
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS="meson ninja-build pkg-config gcc libvulkan-dev libvulkan1 vulkan-validationlayers glslang-tools
      libvulkan-volk-dev libsdl2-dev libstb-dev mesa-vulkan-drivers"
missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "setup: installing$missing"
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi
[ -f build/build.ninja ] || meson setup build --buildtype=debugoptimized >/dev/null
ninja -C build >/dev/null
