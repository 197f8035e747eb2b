#!/usr/bin/env bash
# GeoTIFF through the CLI: a GeoTIFF DEM (written by GDAL, in WGS 84 / UTM
# 10N) as terrain.source and run.grid_format = tif give GeoTIFF grids that
# GDAL opens with the DEM's CRS, geotransform and NODATA cells, holding the
# values of the same run's ESRI ASCII grids; a truncated or non-square DEM
# gives one line on stderr, exit status 1 and no output folder.
# The .asc grids have a .prj (ESRI WKT) GDAL reads as the DEM's CRS, and an
# .asc DEM's .prj is read. A geographic DEM is refused naming its CRS, or
# with reproject = utm warped onto the grid gdalwarp gives. A vent given by
# easting and northing in the DEM's CRS gives the run its x_m, y_m give. A
# GeoTIFF thickness map, or a window GDAL cuts from it, restarts the run's lava
# as [initial] thickness, placed by its georeference.
#   test_geotiff_cli.sh LAVAFLOW TEST_GEOTIFF
set -u
LAVAFLOW="$1"
GT="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"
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

# A restart from a GeoTIFF thickness map ([initial] thickness): the run's
# thickness_20.tif holds its lava (stats.csv lava_m3 at 20 s, to 1e-4), and a
# window cut from it by GDAL (its own corner, 4 m east and 14 m north of the
# DEM's) is placed by its georeference: the same particles, byte for byte
R1="--set effects.thermal=off --set effects.solidify=off --set vent.start_s=100 --set run.end_s=1 --set run.output_times_s=1"
"$LAVAFLOW" run "$T/s.ini" $R1 --set "initial.thickness=$T/tif/thickness_20.tif" --out "$T/re" --quiet 2>"$T/re.err"; rc=$?
check "restart from thickness_20.tif succeeds (rc $rc)" "[ $rc -eq 0 ]"
check "restart from thickness_20.tif holds the run's lava at 20 s" \
    "awk -F, -v a=\$(awk -F, 'END {print \$4}' $T/tif/stats.csv) 'NR>1 { d = \$5 - a; if (d > 1e-4 * a || -d > 1e-4 * a) bad=1 } END { exit bad || NR < 2 }' $T/re/stats.csv"
gdal_translate -q -srcwin 2 3 20 20 "$T/tif/thickness_20.tif" "$T/win.tif"
"$LAVAFLOW" run "$T/s.ini" $R1 --set "initial.thickness=$T/win.tif" --out "$T/rewin" --quiet 2>"$T/rewin.err"; rc=$?
check "restart from a window of it placed by its georeference: the same particles (rc $rc)" \
    "[ $rc -eq 0 ] && cmp -s $T/re/particles_1.csv $T/rewin/particles_1.csv"

# A vent given in the DEM's CRS (easting_m / northing_m; the DEM's south-west
# corner is at 500000 E, 4100000 N) lands where x_m = easting - xll, y_m =
# northing - yll put it: the same run, every output byte for byte but
# stats.csv's wall_s column
sed -e 's/^x_m = 16$/easting_m = 500016/' -e 's/^y_m = 30$/northing_m = 4100030/' "$T/s.ini" >"$T/s_en.ini"
"$LAVAFLOW" run "$T/s_en.ini" --out "$T/en" --quiet 2>"$T/en.err"; rc=$?
nowall() { cut -d, -f1-9,11- "$1"; }
check "vent by easting_m / northing_m: run succeeds (rc $rc)" "[ $rc -eq 0 ] && grep -q '^easting_m = 500016' $T/s_en.ini"
check "vent by easting_m / northing_m: the x_m / y_m run's outputs, byte for byte" \
    'diff -r -x stats.csv "$T/asc" "$T/en" >/dev/null && cmp -s <(nowall "$T/asc/stats.csv") <(nowall "$T/en/stats.csv")'

# .prj beside every .asc of a DEM with a CRS: ESRI WKT that GDAL reads back
# as the DEM's CRS (gdalinfo on the .asc); an .asc DEM with its .prj carries
# that CRS into GeoTIFF outputs
n_asc=$(ls "$T/asc/"*.asc | wc -l)
n_prj=0
for a in "$T/asc/"*.asc; do [ -s "${a%.asc}.prj" ] && n_prj=$((n_prj + 1)); done
check ".prj beside each of the $n_asc .asc grids ($n_prj)" '[ "$n_asc" -gt 0 ] && [ "$n_prj" = "$n_asc" ]'
check ".prj: ESRI WKT (PROJCS, GEOGCS)" 'grep -q "^PROJCS\[.*GEOGCS\[" "$T/asc/thickness_20.prj"'
check "gdalinfo reads thickness_20.asc with the DEM's CRS (UTM zone 10N, WGS 84)" \
    'gdalinfo "$T/asc/thickness_20.asc" | grep -q "UTM zone 10N" && gdalinfo "$T/asc/thickness_20.asc" | grep -q "WGS.84"'
cp "$T/asc/terrain_final.asc" "$T/prjdem.asc" && cp "$T/asc/terrain_final.prj" "$T/prjdem.prj"
"$LAVAFLOW" run "$T/s.ini" --set terrain.source="$T/prjdem.asc" --set run.grid_format=tif --out "$T/prjrun" --quiet 2>"$T/prj.err"; rc=$?
check "an .asc DEM with its .prj: run succeeds (rc $rc)" "[ $rc -eq 0 ]"
check "an .asc DEM with its .prj: GeoTIFF outputs with its CRS" \
    "'$GT' --check-grid $T/prjrun/thickness_20.tif $T/dem.tif"

# A geographic DEM (the test DEM's heights on 2e-5 degree cells in WGS 84) is
# refused naming the file and the CRS; with reproject = utm it is warped to
# UTM zone 10N: the grid, geotransform, CRS and heights that gdalwarp gives
size=$(gdalinfo "$T/dem.tif" | sed -n 's/^Size is \([0-9]*\), \([0-9]*\)/\1 \2/p')
read -r nx ny <<<"$size"
gdal_translate -q -a_srs EPSG:4326 -a_ullr -122.2 46.2 "$(python3 -c "print(-122.2 + $nx * 2e-5)")" \
    "$(python3 -c "print(46.2 - $ny * 2e-5)")" "$T/dem.tif" "$T/geo.tif"
gdalwarp -q -t_srs EPSG:32610 -r bilinear -dstnodata -9999 -ot Float32 "$T/geo.tif" "$T/geo_utm.tif"
"$LAVAFLOW" run "$T/s.ini" --set terrain.source="$T/geo.tif" --out "$T/geo" --quiet 2>"$T/geo.err"; rc=$?
check "geographic DEM: refused, one line naming the file, the CRS and reproject (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/geo.err")" = 1 ] && grep -q "geo.tif: CRS .WGS 84. is geographic.*reproject = utm.*UTM zone 10N" "$T/geo.err" && [ ! -e "$T/geo" ]'
echo "    $(cat "$T/geo.err")"
"$LAVAFLOW" run "$T/s.ini" --set terrain.source="$T/geo.tif" --set terrain.reproject=utm --set vent.rate_m3s=0 \
    --set run.grid_format=tif --out "$T/geou" --quiet 2>"$T/geou.err"; rc=$?
check "geographic DEM, reproject = utm: run succeeds (rc $rc)" "[ $rc -eq 0 ]"
check "reproject = utm: outputs on gdalwarp's UTM 10N grid (size, geotransform, CRS, nodata)" \
    "'$GT' --check-grid $T/geou/terrain_final.tif $T/geo_utm.tif"
check "reproject = utm: the terrain's heights (no lava: terrain_final) are gdalwarp's (bilinear)" \
    "'$GT' --same-values $T/geou/terrain_final.tif $T/geo_utm.tif 1e-3"
gdal_translate -q -of AAIGrid "$T/geo.tif" "$T/geo.asc"
"$LAVAFLOW" run "$T/s.ini" --set terrain.source="$T/geo.asc" --out "$T/geoa" --quiet 2>"$T/geoa.err"; rc=$?
check "a geographic .asc DEM (its .prj): refused in one line (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/geoa.err")" = 1 ] && grep -q "geo.asc: CRS .WGS 84. is geographic" "$T/geoa.err" && [ ! -e "$T/geoa" ]'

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
checks_done
