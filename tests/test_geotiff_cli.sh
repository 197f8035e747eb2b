#!/usr/bin/env bash
# GeoTIFF through the CLI: a GeoTIFF DEM (written by GDAL, in WGS 84 / UTM
# 10N) as terrain.source and run.grid_format = tif give GeoTIFF grids that
# GDAL opens with the DEM's CRS, geotransform and NODATA cells, holding the
# values of the same run's ESRI ASCII grids; a truncated or non-square DEM
# gives one line on stderr, exit status 1 and no output folder.
#   test_geotiff_cli.sh LAVAFLOW TEST_GEOTIFF
set -u
LAVAFLOW="$1"
GT="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAILED: $1"; fail=1; fi; }
export LAVAFLOW_VALIDATION=1

"$GT" --make-dem "$T/dem.tif" && "$GT" --make-dem "$T/rect.tif" nonsquare ||
    { echo "FAILED: could not write the test DEMs"; exit 1; }
cat >"$T/s.ini" <<'INI'
[terrain]
source = dem.tif
[vent]
x_m = 16
y_m = 30
radius_m = 3
rate_m3s = 1
[effects]
thermal = on
solidify = on
[lava]
viscosity_model = exponential
[thermal]
solidus_k = 1405
convection_wm2k = 200
[run]
end_s = 20
output_times_s = 10, 20
INI

"$LAVAFLOW" run "$T/s.ini" --set run.grid_format=tif --out "$T/tif" --quiet 2>"$T/tif.err"; rc=$?
check "GeoTIFF run succeeds" "[ $rc -eq 0 ]"
[ "$rc" -eq 0 ] || sed 's/^/    stderr: /' "$T/tif.err" | head -n 8
check "no validation messages" "! grep -qi validation $T/tif.err"
check "no .asc grids with grid_format = tif" "! ls $T/tif/*.asc >/dev/null 2>&1"
check "no temporary or sidecar files left" "[ -z \"\$(ls -A $T/tif | grep -E '^\\.|aux\\.xml')\" ]"
"$LAVAFLOW" run "$T/s.ini" --out "$T/asc" --quiet 2>"$T/asc.err"; rc=$?
check "ESRI ASCII run (the default) succeeds" "[ $rc -eq 0 ] && [ -s $T/asc/thickness_20.asc ] && ! ls $T/asc/*.tif >/dev/null 2>&1"
for g in thickness_10 thickness_20 temperature_20 deposit_20 terrain_final; do
    check "$g.tif: the DEM's CRS, geotransform and NODATA" "'$GT' --check-grid $T/tif/$g.tif $T/dem.tif"
done
# %.6g in the .asc: 6 significant digits of values below 60 m (terrain) or 1500 K
# (temperature: NODATA off the lava, as in the .asc)
check "thickness_20.tif holds thickness_20.asc's values" "'$GT' --same-values $T/tif/thickness_20.tif $T/asc/thickness_20.asc 1e-5"
check "terrain_final.tif holds terrain_final.asc's values" "'$GT' --same-values $T/tif/terrain_final.tif $T/asc/terrain_final.asc 1e-4"
check "temperature_20.tif holds temperature_20.asc's values" "'$GT' --same-values $T/tif/temperature_20.tif $T/asc/temperature_20.asc 0.01"

# expect_error NAME PATTERN ARGS...: one line, exit status 1, no output folder
expect_error() {
    local name="$1" pattern="$2"
    shift 2
    local out="$T/bad_$RANDOM"
    "$LAVAFLOW" run "$@" --out "$out" --quiet >"$T/stdout" 2>"$T/err"; local rc=$?
    check "$name: exit status 1" "[ $rc -eq 1 ]"
    check "$name: one line naming the file" "[ \$(wc -l <$T/err) -eq 1 ] && grep -qF -- '$pattern' $T/err"
    check "$name: no output folder" "[ ! -e $out ]"
    echo "    $(cat "$T/err")"
}
head -c 2000 "$T/dem.tif" >"$T/trunc.tif"
expect_error "truncated GeoTIFF" "trunc.tif" "$T/s.ini" --set terrain.source="$T/trunc.tif"
expect_error "non-square cells" "rect.tif: cells of 2 x 2.5" "$T/s.ini" --set terrain.source="$T/rect.tif"
exit $fail
