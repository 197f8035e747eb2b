#!/usr/bin/env bash
# Bad input through the CLI: each case must give exactly one
# line on stderr ("lavaflow: ...") naming the file, line or key at fault, exit
# status 1, and leave nothing in the --out folder. No case reaches the GPU.
#   test_bad_input.sh LAVAFLOW MKPNG
set -u
LAVAFLOW="$1"
MKPNG="$2"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
unset LAVAFLOW_VALIDATION
# No case may reach the GPU: one that passed every check by mistake fails here
# on the device instead of running a simulation.
export LAVAFLOW_DEVICE=no-such-device
n_ok=0
n_fail=0
case_no=0

fail_case() {
    echo "FAILED: $1: $2"
    sed 's/^/    stderr: /' "$T/err" | head -n 8
    n_fail=$((n_fail + 1))
}

# expect_failure NAME 'PATTERN[|PATTERN...]' OUT ARGS...: runs `lavaflow ARGS`,
# which must exit 1 with one 'lavaflow: ' line on stderr holding every
# |-separated PATTERN (fixed strings), print nothing on stdout and leave no OUT.
expect_failure() {
    local name="$1" patterns="$2" out="$3"
    shift 3
    "$LAVAFLOW" "$@" >"$T/stdout" 2>"$T/err"
    local rc=$?
    if [ "$rc" -ne 1 ]; then fail_case "$name" "exit status $rc, expected 1"; return; fi
    if [ "$(wc -l <"$T/err")" -ne 1 ]; then fail_case "$name" "expected one line on stderr"; return; fi
    if ! grep -q '^lavaflow: ' "$T/err"; then fail_case "$name" "line does not start 'lavaflow: '"; return; fi
    if grep -qF '(null)' "$T/err"; then fail_case "$name" "a NULL string in the message"; return; fi
    if [ -s "$T/stdout" ]; then fail_case "$name" "wrote to stdout"; return; fi
    local IFS='|' p
    for p in $patterns; do
        if ! grep -qF -- "$p" "$T/err"; then fail_case "$name" "message lacks '$p'"; return; fi
    done
    if [ -e "$out" ]; then fail_case "$name" "left $out behind"; return; fi
    echo "ok: $name: $(cut -c1-150 "$T/err")"
    n_ok=$((n_ok + 1))
}

# expect_error NAME 'PATTERN[|PATTERN...]' ARGS...: `lavaflow run ARGS --out DIR`
# as expect_failure.
expect_error() {
    local name="$1" patterns="$2"
    shift 2
    case_no=$((case_no + 1))
    expect_failure "$name" "$patterns" "$T/out$case_no" run "$@" --out "$T/out$case_no"
}

check() {
    if eval "$2"; then echo "ok: $1"; n_ok=$((n_ok + 1)); else echo "FAILED: $1"; n_fail=$((n_fail + 1)); fi
}

# ------------------------------------------------------------------ scene files
S="$T/s.ini"
cat >"$S" <<'INI'
[terrain]
source = flat
size_m = 40
[vent]
x_m = 20
y_m = 20
INI
# scene_error NAME FILE PATTERNS CONTENT: CONTENT (a printf format) as $T/FILE.
scene_error() {
    printf "$4" >"$T/$2"
    expect_error "$1" "$3" "$T/$2"
}

scene_error "unknown key" unknown_key.ini "unknown_key.ini:3|[lava] no_such_key|unknown key" '[lava]\nviscosity_pas = 10\nno_such_key = 1\n'
scene_error "bad number" bad_number.ini "bad_number.ini:2|viscosity_pas|not a number: '1e3x'" '[lava]\nviscosity_pas = 1e3x\n'
scene_error "NaN in the file" nan_number.ini "nan_number.ini:3|viscosity_pas|finite" '[lava]\n\nviscosity_pas = nan\n'
scene_error "infinity in the file" inf_number.ini "inf_number.ini:2|cfl|finite" '[numerics]\ncfl = inf\n'
scene_error "duplicate section" dup_section.ini "dup_section.ini:5|[lava]|duplicate section (first at line 1)" '[lava]\nviscosity_pas = 10\n[run]\nend_s = 5\n[lava]\ndensity_kgm3 = 2600\n'
scene_error "duplicate [terrain]" dup_terrain.ini "dup_terrain.ini:3|[terrain]|duplicate section" '[terrain]\nsource = flat\n[terrain]\n'
scene_error "duplicate key" dup_key.ini "dup_key.ini:3|end_s|duplicate key (first at line 2)" '[run]\nend_s = 5\nend_s = 6\n'
scene_error "duplicate vent name" dup_vent.ini "dup_vent.ini:3|[vent a]|duplicate vent name" '[vent a]\nx_m = 1\n[vent a]\nx_m = 2\n'
# [vent] is repeatable: two plain [vent] sections parse, and the error is the
# bad key after them (line 7), not the second [vent] (line 4).
scene_error "a second [vent] is accepted" two_vents.ini "two_vents.ini:7|z_m|unknown key" '[vent]\nx_m = 1\ny_m = 1\n[vent]\nx_m = 2\ny_m = 2\nz_m = 3\n'
scene_error "unknown section" unknown_section.ini "unknown_section.ini:1|[magma]|unknown section" '[magma]\nx = 1\n'
scene_error "unclosed section header" unclosed.ini "unclosed.ini:1|expected ']'" '[lava\n'
scene_error "key outside a section" no_section.ini "no_section.ini:1|viscosity_pas|outside any section" 'viscosity_pas = 10\n'
scene_error "line without =" no_equals.ini "no_equals.ini:2|key = value" '[lava]\nviscosity_pas 10\n'
scene_error "empty value" empty_value.ini "empty_value.ini:2|viscosity_pas|missing value" '[lava]\nviscosity_pas =\n'
scene_error "unknown model name" bad_enum.ini "bad_enum.ini:2|velocity_model|'fast'" '[numerics]\nvelocity_model = fast\n'
scene_error "unknown terrain source" bad_source.ini "bad_source.ini:2|source|vulcano" '[terrain]\nsource = vulcano\n'
scene_error "rate table too long" too_many_points.ini "too_many_points.ini:2|rate_table|more than 32" "[vent]\nrate_table = $(seq -s, 0 40 | sed 's/\([0-9]*\)/\1:1/g')\n"
scene_error "rate table times decrease" bad_table.ini "bad_table.ini:2|rate_table|times must increase" '[vent]\nrate_table = 0:1, 10:2, 5:0\n'
# [edit NAME] sections (terrain edits)
scene_error "edit: unknown shape" edit_shape.ini "edit_shape.ini:3|[edit w] shape|'star'" '[edit w]\nat_s = 1\nshape = star\n'
scene_error "edit: unknown op" edit_op.ini "edit_op.ini:2|[edit w] op|'dig'" '[edit w]\nop = dig\n'
scene_error "edit: a point is not x y" edit_pt.ini "edit_pt.ini:2|points_m|expected 'x y'" '[edit w]\npoints_m = 1 2 3\n'
scene_error "edit: a bad coordinate" edit_num.ini "edit_num.ini:2|points_m|not a number: '2q'" '[edit w]\npoints_m = 1 2q\n'
scene_error "edit: too many points" edit_many.ini "edit_many.ini:2|points_m|more than 16" "[edit w]\npoints_m = $(seq -s, 0 20 | sed 's/\([0-9]*\)/\1 1/g')\n"
scene_error "edit: a line of one point" edit_line.ini "[edit w]|points_m|a line needs 2 to 16 points" '[terrain]\nsource = flat\nsize_m = 40\n[vent]\nx_m = 20\ny_m = 20\n[edit w]\nshape = line\npoints_m = 1 1\n'
scene_error "edit: a disc without its centre" edit_disc.ini "[edit w]|points_m|exactly one point" '[terrain]\nsource = flat\nsize_m = 40\n[vent]\nx_m = 20\ny_m = 20\n[edit w]\nshape = disc\n'
scene_error "edit: negative radius" edit_radius.ini "[edit w]|radius_m|-1" '[terrain]\nsource = flat\nsize_m = 40\n[vent]\nx_m = 20\ny_m = 20\n[edit w]\npoints_m = 3 3\nradius_m = -1\n'
scene_error "edit: negative time" edit_time.ini "[edit w]|at_s|-5" '[terrain]\nsource = flat\nsize_m = 40\n[vent]\nx_m = 20\ny_m = 20\n[edit w]\npoints_m = 3 3\nat_s = -5\n'
scene_error "edit: duplicate name" edit_dup.ini "edit_dup.ini:3|[edit a]|duplicate edit name" '[edit a]\nat_s = 1\n[edit a]\n'
scene_error "edit: a vent key" edit_key.ini "edit_key.ini:2|[edit a] rate_m3s|unknown key" '[edit a]\nrate_m3s = 1\n'
scene_error "NUL byte in a line" nul.ini "nul.ini:2|NUL byte" '[lava]\nviscosity_pas = 5\0junk\n[run]\n'
head -c 5000 /dev/zero | tr '\0' 'x' | sed 's/^/[lava]\nviscosity_pas = /' >"$T/long_line.ini"
expect_error "line too long" "long_line.ini:2|longer than" "$T/long_line.ini"
expect_error "missing scene file" "missing.ini|cannot open" "$T/missing.ini"
expect_error "scene path is a directory" "$T" "$T"
printf '\x89PNG\r\n\x1a\n\0\0\0\rIHDR' >"$T/binary.ini"
expect_error "binary scene file" "binary.ini:1" "$T/binary.ini"

# ------------------------------------------------------------------ heightmaps
"$MKPNG" "$T/good16.png" 12 7 grey 16 && "$MKPNG" "$T/good8.png" 16 9 grey 8 &&
"$MKPNG" "$T/rgb_grey.png" 6 5 rgb 8 && "$MKPNG" "$T/colour.png" 6 5 rgb-colour 8 &&
"$MKPNG" "$T/bits1.png" 16 9 grey 1 && "$MKPNG" "$T/bits4.png" 16 9 grey 4 ||
    { echo "FAILED: mkpng could not write the test PNGs"; exit 1; }
F="$T/file.ini"
printf '[terrain]\nsource = good16.png\n[vent]\nx_m = 3\ny_m = 3\n' >"$F"
on() { echo "terrain.source=$T/$1"; }
size=$(wc -c <"$T/good8.png")

# The controls: valid files load (the CLI then rejects a vent placed outside
# them, which it can only do once it knows their size).
expect_error "control: 16-bit grey PNG loads (12 x 7 m)" "[vent] x_m: must be inside the terrain [0, 12] m of the heightmap (got 100)" \
    "$F" --set vent.x_m=100
expect_error "control: 8-bit grey PNG loads" "[vent] x_m: must be inside the terrain [0, 16] m of the heightmap" "$F" --set "$(on good8.png)" --set vent.x_m=100
expect_error "control: grey RGB PNG loads" "[vent] x_m: must be inside the terrain [0, 6] m of the heightmap" "$F" --set "$(on rgb_grey.png)" --set vent.x_m=100

head -c $((size / 2)) "$T/good8.png" >"$T/trunc.png"
expect_error "truncated PNG" "trunc.png: not a valid PNG" "$F" --set "$(on trunc.png)"
head -c 40 "$T/good8.png" >"$T/trunc_hdr.png"
expect_error "PNG cut inside the header" "trunc_hdr.png: not a valid PNG" "$F" --set "$(on trunc_hdr.png)"
{ head -c 41 "$T/good8.png"; head -c $((size - 53)) /dev/zero | tr '\0' 'Z'; tail -c 12 "$T/good8.png"; } >"$T/corrupt.png"
expect_error "corrupt PNG data" "corrupt.png: not a valid PNG" "$F" --set "$(on corrupt.png)"
printf 'P5\n4 4\n255\n' >"$T/notpng.png"
expect_error "not a PNG" "notpng.png: not a valid PNG: no PNG signature" "$F" --set "$(on notpng.png)"
: >"$T/empty.png"
expect_error "empty PNG" "empty.png: not a valid PNG" "$F" --set "$(on empty.png)"
expect_error "colour PNG" "colour.png: colour image" "$F" --set "$(on colour.png)"
expect_error "1-bit PNG" "bits1.png: unsupported PNG bit depth 1" "$F" --set "$(on bits1.png)"
expect_error "4-bit PNG" "bits4.png: unsupported PNG bit depth 4" "$F" --set "$(on bits4.png)"
expect_error "missing PNG" "nosuch.png: cannot open" "$F" --set "$(on nosuch.png)"
# IHDR claiming 16384 x 16384 RGBA at 16 bits (stb_image does not check CRCs):
# 2 GiB of scanlines, more than stb_image can size in an int.
cp "$T/good8.png" "$T/huge.png"
printf '\0\0\100\0\0\0\100\0\020\006' | dd of="$T/huge.png" bs=1 seek=16 conv=notrunc 2>/dev/null
expect_error "PNG too large to decode" "huge.png: 16384 x 16384 pixels of 4 channels at 16 bits: too large" "$F" --set "$(on huge.png)"
"$MKPNG" "$T/one.png" 1 1 grey 8
expect_error "1 x 1 PNG" "one.png: grid 1 x 1" "$F" --set "$(on one.png)"
cp "$T/good8.png" "$T/side.png"
printf '{"cell_size_m": -2}' >"$T/side.json"
expect_error "bad PNG sidecar" "side.json|cell_size_m" "$F" --set "$(on side.png)"

# asc_error NAME FILE PATTERNS CONTENT: CONTENT (a printf format) as $T/FILE.
asc_error() {
    printf "$4" >"$T/$2"
    expect_error "$1" "$3" "$F" --set "$(on "$2")"
}
H='ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n'
A="$T/ok.asc"
printf 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\nNODATA_value -9999\n1 2 3\n4 5 6\n' >"$A"
expect_error "control: ASC loads (30 x 20 m)" "[vent] x_m: must be inside the terrain [0, 30] m of the heightmap" "$F" --set "$(on ok.asc)" --set vent.x_m=100
head -c $(($(wc -c <"$A") - 3)) "$A" >"$T/short.asc"
expect_error "truncated ASC (too few values)" "short.asc:8: truncated: expected 6 values, got 5" "$F" --set "$(on short.asc)"
asc_error "ASC header only" nodata.asc "nodata.asc|truncated: expected 6 values, got 0" "$H"
asc_error "ASC with too many values" long.asc "long.asc:7|more than ncols x nrows" "${H}1 2 3\n4 5 6 7\n"
asc_error "ASC bad value" word.asc "word.asc:7: not a number: 'five'" "${H}1 2 3\n4 five 6\n"
asc_error "ASC value beyond float range" huge.asc "huge.asc:7: 1e39: outside the float range" "${H}1 2 3\n4 1e39 6\n"
asc_error "ASC unknown header key" hdr.asc "hdr.asc:2: unknown header key 'rows'" 'ncols 3\nrows 2\n'
asc_error "ASC bad header number" hdr2.asc "hdr2.asc:2: nrows: expected a number" 'ncols 3\nnrows two\n'
asc_error "ASC missing ncols" hdr3.asc "hdr3.asc|missing header key ncols" 'nrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3 4 5 6\n'
asc_error "ASC zero cellsize" cell0.asc "cell0.asc: cellsize must be > 0" 'ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 0\n1 2 3\n4 5 6\n'
asc_error "ASC grid too large" wide.asc "wide.asc: grid 100000 x 2" 'ncols 100000\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n'
# GeoTIFF: read through GDAL where the build has it, else refused by name.
# (test_geotiff and test_geotiff_cli check the GDAL side in full.)
printf 'II*\0not a tiff' >"$T/bad.tif"
if "$LAVAFLOW" --version | grep -qx 'gdal: yes'; then
    expect_error "unreadable GeoTIFF" "bad.tif: not a raster GDAL can read" "$F" --set "$(on bad.tif)"
    printf 'not a raster' >"$T/dem.img"
    expect_error "another GDAL extension goes to GDAL" "dem.img: not a raster GDAL can read" "$F" --set "$(on dem.img)"
else
    expect_error "GeoTIFF without GDAL" "bad.tif: GeoTIFF needs a build with GDAL (meson -Dgdal=enabled)" "$F" --set "$(on bad.tif)"
    expect_error "grid_format = tif without GDAL" "[run] grid_format: tif needs a build with GDAL" "$F" --set run.grid_format=tif
    expect_error "another extension without GDAL" "unknown terrain source" "$F" --set "$(on dem.img)"
fi
expect_error "bad grid_format" "grid_format|expected asc or tif, got 'png'" "$F" --set run.grid_format=png
: >"$T/empty.asc"
expect_error "empty ASC" "empty.asc|missing header key ncols" "$F" --set "$(on empty.asc)"
expect_error "missing ASC" "nosuch.asc: cannot open" "$F" --set "$(on nosuch.asc)"
# [initial] thickness on the 30 x 20 m ok.asc terrain: values >= 0 or NODATA,
# lava only on the terrain, some lava, a file that reads.
printf "${H}NODATA_value -9999\n1 -0.5 -9999\n0 2 0\n" >"$T/ineg.asc"
expect_error "initial thickness below 0" "ineg.asc: [initial] thickness: -0.5 m at column 2, row 1|is not >= 0" "$F" \
    --set "$(on ok.asc)" --set "initial.thickness=$T/ineg.asc"
printf 'ncols 3\nnrows 2\nxllcorner 10\nyllcorner 0\ncellsize 10\n0 0 1\n0 0 0\n' >"$T/ioff.asc"
expect_error "initial thickness off the terrain" "ioff.asc: [initial] thickness: 1 m at column 3, row 1|lies outside the terrain" "$F" \
    --set "$(on ok.asc)" --set "initial.thickness=$T/ioff.asc"
printf "${H}NODATA_value -9999\n0 -9999 0\n0 0 0\n" >"$T/izero.asc"
expect_error "initial thickness without lava" "izero.asc: [initial] thickness: no cell holds lava" "$F" \
    --set "$(on ok.asc)" --set "initial.thickness=$T/izero.asc"
expect_error "initial thickness missing" "[initial] thickness: |nosuch.asc: cannot open" "$F" --set "initial.thickness=$T/nosuch.asc"

# ------------------------------------------------------------------ vents in the terrain's CRS
# easting_m / northing_m and [ensemble] coordinates = crs: one pair or the
# other, both of the pair, a terrain with a georeference (geo.asc: its
# south-west corner at 1000 E, 2000 N, 30 x 20 m), and inside it.
scene_error "vent: x_m and easting_m" vent_both.ini "vent_both.ini:3|[vent] easting_m|the vent also has x_m|not both" '[vent]\nx_m = 1\neasting_m = 5\nnorthing_m = 5\n'
scene_error "vent: easting_m without northing_m" vent_half.ini "vent_half.ini|[vent] northing_m: missing" '[vent]\neasting_m = 5\n'
expect_error "--set vent.easting_m on a vent with x_m" "--set vent.easting_m|the vent also has x_m" "$S" --set vent.easting_m=5 --set vent.northing_m=5
scene_error "vent: easting_m on a flat terrain" vent_flat.ini "vent_flat.ini|[vent] easting_m|flat, plane or volcano terrain has no georeference" '[terrain]\nsource = flat\nsize_m = 40\n[vent]\neasting_m = 10\nnorthing_m = 10\n'
printf 'ncols 3\nnrows 2\nxllcorner 1000\nyllcorner 2000\ncellsize 10\n1 2 3\n4 5 6\n' >"$T/geo.asc"
G="$T/geo.ini"
printf '[terrain]\nsource = geo.asc\n[vent]\neasting_m = 1010\nnorthing_m = 2010\n' >"$G"
expect_error "vent: easting_m outside the terrain" "geo.ini|[vent] easting_m|must be inside the terrain, easting [1000, 1030] m in its CRS (got 1100)" "$G" --set vent.easting_m=1100
expect_error "vent: northing_m outside the terrain" "geo.ini|[vent] northing_m|northing [2000, 2020] m in its CRS (got 1990)" "$G" --set vent.northing_m=1990
expect_error "vent: easting_m on an .asc at 0 0 without a .prj" "geo.ini|[vent] easting_m|the terrain has no georeference" "$G" --set "$(on ok.asc)"
expect_failure "ensemble: a candidate outside the terrain in its CRS" "geo.ini|[ensemble] vents|candidate 2|easting [1000, 1030]" "$T/ens_crs" \
    ensemble "$G" --set ensemble.coordinates=crs --set "ensemble.vents=1010:2010, 1050:2010" --out "$T/ens_crs"
expect_failure "ensemble: a grid outside the terrain in its CRS" "geo.ini|[ensemble] grid_min_m|northing [2000, 2020]" "$T/ens_crs" \
    ensemble "$G" --set ensemble.coordinates=crs --set "ensemble.grid_min_m=1000 1000" --set "ensemble.grid_max_m=1020 2020" --set "ensemble.grid_n=2 2" --out "$T/ens_crs"
expect_failure "ensemble: coordinates = crs without a georeference" "[ensemble] coordinates|no georeference" "$T/ens_crs" \
    ensemble "$F" --set "$(on ok.asc)" --set ensemble.coordinates=crs --out "$T/ens_crs"
expect_error "ensemble: unknown coordinates" "--set ensemble.coordinates|expected local or crs, got 'utm'" "$G" --set ensemble.coordinates=utm

# ------------------------------------------------------------------ fissure vents
# shape = fissure: a polyline of 2 to 8 points inside the terrain (points_m
# local, points_crs_m in its CRS), no centre of its own, no t = 0 volume.
FI='[terrain]\nsource = flat\nsize_m = 40\n[vent]\nshape = fissure\nrate_m3s = 1\n'
scene_error "fissure: one point" fis1.ini "fis1.ini|[vent] points_m|a fissure needs 2 to 8 points" "${FI}points_m = 10 10\n"
scene_error "fissure: no polyline" fis0.ini "fis0.ini|[vent] points_m|a fissure needs 2 to 8 points" "$FI"
scene_error "fissure: a point outside the terrain" fisout.ini "fisout.ini|[vent] points_m|point 2 must be inside the terrain" "${FI}points_m = 10 10, 50 10\n"
scene_error "fissure: a zero-length segment" fiszero.ini "fiszero.ini|[vent] points_m|a segment of zero length" "${FI}points_m = 10 10, 10 10\n"
scene_error "fissure: a centre of its own" fisx.ini "fisx.ini|[vent] x_m|a fissure's position is its polyline" "${FI}points_m = 10 10, 20 10\nx_m = 5\n"
scene_error "fissure: a t = 0 volume" fisvol.ini "fisvol.ini|[vent] volume_m3|a fissure releases nothing at t = 0" "${FI}points_m = 10 10, 20 10\nvolume_m3 = 5\n"
scene_error "fissure: points in the CRS of a flat terrain" fiscrs.ini "fiscrs.ini|[vent] points_crs_m|no georeference" "${FI}points_crs_m = 10 10, 20 10\n"
scene_error "a disc with a polyline" fisdisc.ini "fisdisc.ini|[vent] points_m|only a fissure (shape = fissure)" '[terrain]\nsource = flat\nsize_m = 40\n[vent]\npoints_m = 10 10, 20 10\n'
scene_error "fissure: 9 points" fis9.ini "fis9.ini:7|[vent] points_m|more than 8 points" "${FI}points_m = 1 1, 2 2, 3 3, 4 4, 5 5, 6 6, 7 7, 8 8, 9 9\n"
printf '[terrain]\nsource = geo.asc\n[vent]\nshape = fissure\nrate_m3s = 1\npoints_crs_m = 1010 2010, 1040 2010\n' >"$T/geofis.ini"
expect_error "fissure: points_crs_m outside the terrain" "geofis.ini|[vent] points_crs_m|point 2 must be inside the terrain, easting [1000, 1030]" "$T/geofis.ini"
expect_error "fissure: an unknown shape" "--set vent.shape|expected disc or fissure, got 'line'" "$F" --set vent.shape=line

# ------------------------------------------------------------------ physical parameters
for kv in lava.viscosity_pas=-1 lava.viscosity_pas=0 lava.viscosity_pas=1e300 \
          lava.density_kgm3=0 lava.density_kgm3=-2700 lava.yield_strength_pa=-1 \
          lava.viscosity_max_pas=1 lava.viscosity_b_per_k=-0.1 \
          thermal.emissivity=2 thermal.emissivity=-0.5 thermal.ambient_k=-1 \
          thermal.specific_heat_jkgk=0 thermal.solidus_k=-1 \
          numerics.cfl=0 numerics.cfl=1.5 numerics.cfl=-1 numerics.particle_spacing_m=0 \
          numerics.particle_spacing_m=-1 numerics.particle_spacing_m=1e6 \
          numerics.kernel_radius_factor=0 numerics.kernel_growth_max=0.5 \
          numerics.max_dt_s=0 numerics.max_particles=0 numerics.shape_factor=1e9 \
          vent.radius_m=0 vent.radius_m=-3 vent.rate_m3s=-2 vent.volume_m3=-1 \
          vent.temperature_k=-10 vent.temperature_k=1e6 vent.x_m=-1 vent.stop_s=-1 \
          terrain.cell_m=0 terrain.cell_m=-1 terrain.size_m=0 terrain.size_m=1e9 \
          run.end_s=-5 run.output_every_s=-1 run.output_every_s=1e-9; do
    key=${kv%%=*}
    expect_error "--set $kv" "s.ini|${key##*.}" "$S" --set "$kv"
done
# Values the parser itself refuses: it names the --set key.
for kv in lava.viscosity_pas=nan lava.viscosity_pas=inf lava.viscosity_pas=-inf \
          numerics.cfl=NaN numerics.max_particles=1.5 numerics.max_particles=-1 \
          numerics.max_particles=1e10 effects.thermal=maybe lava.viscosity_pas= \
          lava.no_such_key=1 nosection.x=1 lava.viscosity_pas; do
    key=${kv%%=*}
    expect_error "--set $kv (parser)" "--set $key" "$S" --set "$kv"
done
expect_error "solidify without thermal" "s.ini|solidify|thermal" "$S" --set effects.solidify=on
expect_error "plane slope of 90 degrees" "s.ini|slope_deg" "$S" --set terrain.source=plane --set terrain.slope_deg=90

# ------------------------------------------------------------------ render-map
# map_error NAME 'PATTERNS' MAP: `lavaflow render-map` of MAP over a 40 x 40
# flat terrain must fail in one line naming MAP, exit 1, and write no image
# (nor the folder it would go in).
M="$T/m.ini"
printf '[terrain]\nsource = flat\nsize_m = 40\ncell_m = 1\n' >"$M"
map_error() {
    case_no=$((case_no + 1))
    expect_failure "$1" "$2" "$T/map$case_no" render-map "$M" --map "$3" --out "$T/map$case_no/m.png"
}
# map_asc FILE NCOLS NROWS V0 V: an ESRI grid of V everywhere but V0 in the first (north-west) cell.
map_asc() {
    { printf 'ncols %d\nnrows %d\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value -9999\n' "$2" "$3"
      awk -v nx="$2" -v ny="$3" -v a="$4" -v v="$5" 'BEGIN { for (j = 0; j < ny; j++) { r = ""; for (i = 0; i < nx; i++) r = r (i || j ? v : a) " "; print r } }'
    } >"$T/$1"
}
map_error "render-map: missing map" "nosuch_map.asc: cannot open" "$T/nosuch_map.asc"
map_asc small.asc 3 2 0 0.5
map_error "render-map: map of another size" "small.asc: 3 x 2 cells of 1 m, not the terrain's 40 x 40 cells of 1 m" "$T/small.asc"
map_asc above.asc 40 40 1.5 0.25
map_error "render-map: value above 1" "above.asc: value 1.5 in column 0 of row 0|outside [0, 1]" "$T/above.asc"
map_asc below.asc 40 40 0.5 -0.01
map_error "render-map: value below 0" "below.asc: value -0.01 in column 1 of row 0|outside [0, 1]" "$T/below.asc"
map_error "render-map: a broken map file" "word.asc:7: not a number: 'five'" "$T/word.asc"
# NODATA is no value, not a bad one: that map passes every check and fails only at the missing device.
map_asc nodata.asc 40 40 -9999 1
"$LAVAFLOW" render-map "$M" --map "$T/nodata.asc" --out "$T/nd/m.png" >"$T/stdout" 2>"$T/err"; rc=$?
check "render-map: NODATA cells are accepted (the run gets as far as the device)" \
    "[ $rc -eq 1 ] && [ \$(wc -l <'$T/err') -eq 1 ] && ! grep -q 'nodata.asc' '$T/err' && [ ! -e '$T/nd' ]"
# --plan draws on the CPU: its errors come before any output, with no device needed.
printf 'member,vent_x,vent_y\n0,1,2\n' >"$T/novents.csv"
case_no=$((case_no + 1))
expect_failure "render-map --plan: --vents without its columns" "novents.csv:1: no vent_x_m and vent_y_m columns" \
    "$T/map$case_no" render-map "$M" --map "$T/nodata.asc" --out "$T/map$case_no/m.png" --plan --vents "$T/novents.csv"
map_asc negweight.asc 40 40 -1 0.5
case_no=$((case_no + 1))
expect_failure "render-map --plan: a negative vent-map weight" "negweight.asc: weight -1 in column 0 of row 0 (north row 0) is not >= 0" \
    "$T/map$case_no" render-map "$M" --map "$T/nodata.asc" --out "$T/map$case_no/m.png" --plan --vent-map "$T/negweight.asc"
case_no=$((case_no + 1))
expect_failure "render-map --plan: an image too small" "--size 120x90: too small for the plan map" \
    "$T/map$case_no" render-map "$M" --map "$T/nodata.asc" --out "$T/map$case_no/m.png" --plan --size 120x90
# A --layout that cannot be written (its folder is a file) leaves no PNG.
echo file >"$T/layout_dir"
case_no=$((case_no + 1))
expect_failure "render-map --plan: a bad --layout writes no PNG" "layout_dir" \
    "$T/map$case_no" render-map "$M" --map "$T/nodata.asc" --out "$T/map$case_no/m.png" --plan --layout "$T/layout_dir/l.txt"
for args in "--out $T/u1/m.png" "--map $T/nodata.asc" "--map $T/nodata.asc --out $T/u2/m.jpg" \
            "--map $T/nodata.asc --out $T/u3/m.png --camera 0,95" "--map $T/nodata.asc --out $T/u4/m.png --size 0x5" \
            "--map $T/nodata.asc --out $T/u1/m.png --range 0,1" "--map $T/nodata.asc --out $T/u2/m.png --plan --range 1,0" \
            "--map $T/nodata.asc --out $T/u3/m.png --plan --camera 0,45" \
            "--map $T/nodata.asc --out $T/u4/m.png --plan --contours 0.5,0.2"; do
    # shellcheck disable=SC2086
    "$LAVAFLOW" render-map "$M" $args >"$T/stdout" 2>"$T/err"; rc=$?
    check "render-map usage error ($args): exit 2, one line, nothing written" \
        "[ $rc -eq 2 ] && [ \$(wc -l <'$T/err') -eq 1 ] && [ ! -e '$T/u1' ] && [ ! -e '$T/u2' ] && [ ! -e '$T/u3' ] && [ ! -e '$T/u4' ]"
done

# ------------------------------------------------------------------ the output folder
# A folder that already holds files keeps exactly those.
mkdir -p "$T/keep"
echo precious >"$T/keep/notes.txt"
"$LAVAFLOW" run "$T/bad_number.ini" --out "$T/keep" 2>"$T/err"
check "failed run leaves an existing --out folder as it was" \
    "[ \"\$(ls -A '$T/keep')\" = notes.txt ] && grep -qx precious '$T/keep/notes.txt'"
# --out naming a file: refused, and the file is untouched.
echo data >"$T/a_file"
"$LAVAFLOW" run "$S" --out "$T/a_file" --quiet 2>"$T/err"; rc=$?
check "--out naming a file is refused in one line" \
    "[ $rc -eq 1 ] && [ \$(wc -l <'$T/err') -eq 1 ] && grep -q 'a_file: not a directory' '$T/err' && grep -qx data '$T/a_file'"
# A failure after the output folder was made (no Vulkan device by that name):
# the staged folder and the parents it created are removed again.
"$LAVAFLOW" run "$S" --out "$T/new/deep/out" --quiet 2>"$T/err"; rc=$?
check "a failure after staging leaves no folders behind" \
    "[ $rc -eq 1 ] && [ \$(wc -l <'$T/err') -eq 1 ] && [ ! -e '$T/new' ]"
[ "$rc" -eq 1 ] || sed 's/^/    stderr: /' "$T/err" | head -n 8

echo "bad input: $n_ok passed, $n_fail failed"
[ "$n_fail" -eq 0 ] && [ "$n_ok" -gt 0 ]
