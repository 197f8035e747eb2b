#!/usr/bin/env bash
# Installs the Debian packages lavaflow needs (only those missing), then
# configures and builds into ./build. Used by run_default.sh, test.sh and CI.
# clang-14 and libclang-rt-14-dev (its ASan/UBSan runtimes and libFuzzer,
# libclang_rt.fuzzer) are for the sanitizer and fuzz build that test.sh makes.
# libgdal-dev: GeoTIFF terrains and outputs (meson's gdal feature finds it);
# gdal-bin: gdalinfo, with which test_ensemble reads the maps back.
# slurm-wlm and munge: test_slurm starts a one-node Slurm cluster of its own
# (munged, slurmctld, slurmd, with their own key, config and ports) to run
# tools/slurm/'s job array for real; the packages' own services stay unused.
# Without recommends, like the sanitizer packages (slurm-wlm's pull in a mail
# server and documentation).
# ffmpeg (without recommends too): lavaflow run --video encodes with it, and
# test_cli reads the video back with its ffprobe.
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS="meson ninja-build pkg-config gcc libvulkan-dev libvulkan1 vulkan-validationlayers glslang-tools
      libvulkan-volk-dev libsdl2-dev libstb-dev mesa-vulkan-drivers xvfb xauth libgdal-dev gdal-bin"
NOREC_PKGS="clang-14 libclang-rt-14-dev slurm-wlm munge ffmpeg"
missing() {
    local p out=""
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || out="$out $p"
    done
    echo "$out"
}
missing_main=$(missing $PKGS)
missing_norec=$(missing $NOREC_PKGS)
if [ -n "$missing_main$missing_norec" ]; then
    echo "setup: installing$missing_main$missing_norec"
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO=sudo
    $SUDO apt-get update -qq
    [ -z "$missing_main" ] ||
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing_main >/dev/null
    # Without the recommended llvm-14-dev (hundreds of MB the build does not use)
    # or slurm-wlm's recommends.
    [ -z "$missing_norec" ] ||
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing_norec >/dev/null
fi
[ -f build/build.ninja ] || meson setup build --buildtype=debugoptimized -Dgdal=enabled >/dev/null
ninja -C build >/dev/null
