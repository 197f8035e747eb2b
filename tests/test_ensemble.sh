#!/usr/bin/env bash
# lavaflow ensemble (docs/FORMATS.md, "Ensembles") on a 40 m x 100 m V
# channel sloping south, the vents sampled near its top: 20 members.
#  - probability.asc equals (members whose inundated.asc is 1) / 20, recounted
#    here from the member rasters, cell by cell, and lies in [0, 1];
#  - arrival_p50.asc is the median over the arriving members' arrival_s.asc,
#    and along the channel axis it does not decrease downhill by more than
#    the arrival resolution (hazard.interval_s);
#  - an ensemble stopped by SIGTERM part-way exits 143 with one line, leaves
#    no map and no temporary file, and run again resumes: its maps are
#    byte-identical to those of an uninterrupted ensemble with the same seed;
#  - --jobs 2 (two worker processes) gives the same maps; --concurrent 3
#    (three members at a time on one Vulkan context) the same member rasters;
#  - --chunk: a bad K/C, or more chunks than members, is refused;
#  - render-map draws the probability map over the terrain (map-coloured
#    pixels where cells are above 0, none for an all-zero map, the legend);
#  - the streaming merge equals the in-memory one (--merge-reference, the
#    merge before it streamed) byte for byte, every map; p_thickness_gt_X and
#    p_arrival_le_T equal (members beyond the level) / 20, recounted here by
#    awk from the member rasters; probability_stderr is sqrt(p (1 - p) / 20);
#    maps.txt records the members merged and requested, the seed and hash;
#  - a partial --merge (a member's marker removed) says so on its line and in
#    maps.txt, and (GeoTIFF) in the maps' metadata, read back by gdalinfo;
#  - --merge rebuilds the same maps; a resumed DIR made with another seed is
#    refused with one line; bad ensemble keys are refused before any run;
#  - --members 4 over 20 complete members merges members 0 to 3 only, and so
#    does a later --merge (DIR/ensemble.txt), unless given --members 20;
#  - resumed with another end_s or threshold_m, every member is recomputed
#    (its scene.hash differs), with one line, giving a fresh ensemble's maps;
#  - a DEM with a CRS (a UTM GeoTIFF) and grid_format = tif: the maps carry
#    its CRS (the merge once freed it twice);
#  - [ensemble] outline_levels: outlines.geojson's polygons (GDALPolygonize)
#    at each level have the area of the cells of probability at or above it,
#    their vertices on the cells' corners, in the DEM's CRS (read by ogrinfo);
#  - a single `lavaflow run` with hazard outputs writes arrival_s, whose
#    cells with a time are those of inundated = 1 and of max_thickness_m above
#    the threshold, at sample times;
#  - with [run] grid_format = tif the member rasters and maps are GeoTIFFs
#    that --merge reads back (a build without GDAL refuses the scene);
#  - with a vent-probability raster every member's vent lies in a cell of
#    non-zero weight; a raster of another size is resampled (GDAL) or
#    refused; a vent map on a grid of its own (GDAL): 4000 vents of a dry run
#    against its weights by a chi-squared test;
#  - a fissure turned and scaled per member (fissure_azimuth_deg,
#    fissure_length_m): each member's lava spans its own sampled length;
#    the keys with a disc vent are refused;
#  - a rate_table scaled per member (its peak the rate drawn, its times
#    stretched to the duration drawn): each member's emitted volume is the
#    scaled curve's integral; a table of zeros is refused;
#  - terrain_sigma_m: the same maps from the same seed, the unperturbed
#    members' parameters but other maps, recomputed under another sigma;
#  - [run] stop_when_still: cooling members end before end_s (members.csv
#    end_s);
#  - [ensemble] coordinates = crs: the grid, or its points listed, in the
#    DEM's CRS (the channel moved to 1000 E, 5000 N) give the local form's
#    members: resumed over them, none is run or recomputed.
#   test_ensemble.sh LAVAFLOW
set -u
LAVAFLOW="$1"
T=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"
export LAVAFLOW_VALIDATION=1

# The channel (tests/data/channel_ensemble.ini): z = 0.15 y + 0.3 |x - 20|, 2 m cells, its axis at x = 20 m
# (between columns 9 and 10): tests/data/channel.asc, shared with test_slurm.sh
# and tools/bench_ensemble.sh.
cp "$(dirname "$0")/data/channel.asc" "$T/channel.asc"
cp "$(dirname "$0")/data/channel_ensemble.ini" "$T/ens.ini"
S="$T/ens.ini"

# lavaflow run with [hazard] outputs = on: the three fields, consistent with each other
timeout -s KILL 60 "$LAVAFLOW" run "$S" --out "$T/run" --quiet --set hazard.outputs=on 2>"$T/run.err"
rc=$?
check "run with hazard outputs: exit 0 and the three hazard grids (rc $rc)" \
    '[ $rc = 0 ] && [ -f "$T/run/arrival_s.asc" ] && [ -f "$T/run/max_thickness_m.asc" ] && [ -f "$T/run/inundated.asc" ]'
python3 - "$T/run" 0.05 10 120 <<'EOF' || fail=1
import sys
d, thr, res, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
g = lambda n: [l.split() for l in open('%s/%s.asc' % (d, n)).read().splitlines()[6:]]
a, h, i = g('arrival_s'), g('max_thickness_m'), g('inundated')
bad = n = 0
for r in range(len(a)):
    for c in range(len(a[0])):
        arrived = a[r][c] != '-9999'
        n += arrived
        t = float(a[r][c])
        # (the grids hold %.6g: a thickness at the threshold may print as it)
        bad += (i[r][c] == '1') != arrived or (float(h[r][c]) >= thr if arrived else float(h[r][c]) <= thr) is False
        bad += arrived and not (0 <= t <= end and (t % res == 0 or t == end))
print('%s: run: inundated = arrived = max thickness above %g m, arrivals on the %g s samples; %d cells arrived, %d bad'
      % ('ok' if bad == 0 and n > 0 else 'FAILED', thr, res, n, bad))
sys.exit(bad != 0 or n == 0)
EOF

# A: uninterrupted, with exceedance and arrival levels (the [ensemble] keys
# choose maps only: the members, and so B's and J's below, are the same)
LEVELS=(--set "ensemble.exceed_thickness_m=0.05, 0.3, 0.6" --set "ensemble.arrival_within_s=30, 60")
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/A" "${LEVELS[@]}" 2>"$T/A.err"
rc=$?
check "ensemble exits 0 (rc $rc)" '[ $rc = 0 ]'
check "a progress line per member, with the rate and the ETA" \
    '[ "$(grep -c "members [0-9]*/20 done.*members/min, ETA" "$T/A.err")" = 20 ]'
check "20 member folders, each complete" '[ "$(ls "$T/A/members"/*/member.csv | wc -l)" = 20 ]'
check "members.csv: a header and 20 rows in member order" \
    '[ "$(tail -n +2 "$T/A/members.csv" | cut -d, -f1 | tr "\n" " ")" = "$(seq 0 19 | tr "\n" " ")" ]'

python3 - "$T/A" 20 10 <<'EOF' || fail=1
import os, sys
d, n, res = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
def grid(p):
    return [l.split() for l in open(p).read().splitlines()[6:]]
prob, p50 = grid(d + '/probability.asc'), grid(d + '/arrival_p50.asc')
members = sorted(os.listdir(d + '/members'))
inund = [grid('%s/members/%s/inundated.asc' % (d, m)) for m in members]
arr = [grid('%s/members/%s/arrival_s.asc' % (d, m)) for m in members]
bad = inside = some = 0
for j in range(len(prob)):
    for i in range(len(prob[0])):
        count = sum(g[j][i] == '1' for g in inund)
        p = float(prob[j][i])
        inside += 0 <= p <= 1
        bad += prob[j][i] != '%.6g' % (count / n)
        some += 0 < count < n
        a = sorted(float(g[j][i]) for g in arr if g[j][i] != '-9999')
        want = (a[len(a) // 2] if len(a) % 2 else (a[len(a) // 2 - 1] + a[len(a) // 2]) / 2) if a else -9999
        bad += abs(float(p50[j][i]) - want) > 1e-6 * max(1, abs(want))
cells = len(prob) * len(prob[0])
print('%s: probability = inundating members / %d and arrival_p50 = their median, %d of %d cells differ'
      % ('ok' if bad == 0 else 'FAILED', n, bad, cells))
print('%s: probabilities in [0, 1]; %d cells strictly between 0 and 1' % ('ok' if inside == cells and some > 0 else 'FAILED', some))
# the axis, from below the lowest vent (y = 90 m: row 5 from the north) to the channel's foot
axis = [max(float(p50[j][9]), float(p50[j][10])) for j in range(8, len(p50))]
drops = [(j, axis[j], axis[j + 1]) for j in range(len(axis) - 1) if axis[j + 1] < axis[j] - res or axis[j + 1] < 0]
print('%s: arrival_p50 along the axis does not decrease downhill by more than %g s (%g s to %g s), drops %s'
      % ('ok' if not drops and axis[-1] > axis[0] + 3 * res else 'FAILED', res, axis[0], axis[-1], drops))
sys.exit(1 if bad or inside != cells or some == 0 or drops or not axis[-1] > axis[0] + 3 * res else 0)
EOF

# the streaming merge against the in-memory reference, every map byte for byte
MAPS="probability probability_stderr arrival_p50 p_thickness_gt_0.05 p_thickness_gt_0.3 p_thickness_gt_0.6 p_arrival_le_30 p_arrival_le_60"
mkdir -p "$T/stream"
for m in $MAPS; do cp "$T/A/$m.asc" "$T/stream/" 2>/dev/null; done
timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/A" --merge-reference --quiet
rc=$?
same=0
for m in $MAPS; do cmp -s "$T/stream/$m.asc" "$T/A/$m.asc" && same=$((same + 1)); done
check "the streaming merge equals the in-memory merge, byte for byte ($same of 8 maps; rc $rc)" '[ $rc = 0 ] && [ $same = 8 ]'
# the level maps against a brute-force count over the 20 members' rasters
# (awk compares the text values as numbers, the merge their 32-bit floats:
# the same order for the 6 digits an .asc holds)
brute() { # MAP OP X RASTER...: "BAD CELLS SOME": cells differing from count(OP X) / n with %.6g, cells, cells in (0, 1)
    local map=$1 op=$2 x=$3
    shift 3
    awk -v op="$op" -v x="$x" -v n="$#" '
        FNR <= 6 { next }
        FILENAME == ARGV[ARGC - 1] {
            for (i = 1; i <= NF; i++) { bad += $i != sprintf("%.6g", c[FNR, i] / n); some += $i > 0 && $i < 1 }
            cells += NF; next }
        { for (i = 1; i <= NF; i++) c[FNR, i] += op == "gt" ? $i + 0 > x + 0 : ($i != "-9999" && $i + 0 <= x + 0) }
        END { print bad + 0, cells + 0, some + 0 }' "$@" "$map"
}
lv_ok=1 lv_text=
for x in 0.05 0.3 0.6; do
    read -r bad cells some < <(brute "$T/A/p_thickness_gt_$x.asc" gt $x "$T/A/members"/*/max_thickness_m.asc)
    lv_text="$lv_text thickness > $x: $bad of $cells differ, $some in (0, 1);"
    [ "$bad" = 0 ] && [ "$cells" = 1000 ] && [ "$some" -gt 0 ] || lv_ok=0
done
for t in 30 60; do
    read -r bad cells some < <(brute "$T/A/p_arrival_le_$t.asc" le $t "$T/A/members"/*/arrival_s.asc)
    lv_text="$lv_text arrival <= $t: $bad of $cells differ, $some in (0, 1);"
    [ "$bad" = 0 ] && [ "$cells" = 1000 ] && [ "$some" -gt 0 ] || lv_ok=0
done
check "the exceedance and arrival maps = members beyond the level / 20, recounted by awk:$lv_text" '[ $lv_ok = 1 ]'
se_bad=$(awk -v n=20 'FNR <= 6 { next }
    FILENAME == ARGV[ARGC - 1] { for (i = 1; i <= NF; i++) { p = c[FNR, i] / n; d = $i - sqrt(p * (1 - p) / n); bad += d > 1e-6 || d < -1e-6 }; next }
    { for (i = 1; i <= NF; i++) c[FNR, i] += $i == "1" }
    END { print bad + 0 }' "$T/A/members"/*/inundated.asc "$T/A/probability_stderr.asc")
check "probability_stderr = sqrt(p (1 - p) / 20) from the members' inundated rasters ($se_bad cells differ)" '[ "$se_bad" = 0 ]'
check "maps.txt: 20 of 20 members, the seed and the scene hash of ensemble.txt" \
    '[ "$(head -n 4 "$T/A/maps.txt")" = "$(printf "members_merged 20\nmembers_requested 20\nseed 7\n%s" "$(grep scene_hash "$T/A/ensemble.txt")")" ]'

# --merge rebuilds the same maps
cp "$T/A/probability.asc" "$T/p.asc"
cp "$T/A/arrival_p50.asc" "$T/a.asc"
timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/A" --quiet
rc=$?
check "--merge exits 0 and rebuilds the same maps" \
    '[ $rc = 0 ] && cmp -s "$T/p.asc" "$T/A/probability.asc" && cmp -s "$T/a.asc" "$T/A/arrival_p50.asc"'

# render-map: the probability map over the channel, from above, as one PNG;
# an all-zero map of the same grid draws no map pixel (the ramp's colours
# have red above green; the terrain and sky never do), both draw the legend
awk 'NR <= 6 { print; next } { for (i = 1; i <= NF; i++) $i = 0; print }' "$T/A/probability.asc" >"$T/zero.asc"
# In the sanitizer build (tools/test.sh) render-map's exit reports 112 bytes
# that lavapipe (an unloaded module, not lavaflow's code) leaves allocated:
# leak checks off for these two runs only; ASan's other checks stay on.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
timeout -s KILL 60 "$LAVAFLOW" render-map "$S" --map "$T/A/probability.asc" --out "$T/map/p.png" --size 320x240 --camera -90,89.9 --quiet
rc1=$?
timeout -s KILL 60 "$LAVAFLOW" render-map "$S" --map "$T/zero.asc" --out "$T/map/z.png" --size 320x240 --camera -90,89.9 --quiet
rc2=$?
export ASAN_OPTIONS="${ASAN_OPTIONS%:detect_leaks=0}"
[ -n "$ASAN_OPTIONS" ] && [ "$ASAN_OPTIONS" != detect_leaks=0 ] || unset ASAN_OPTIONS
check "render-map draws both maps (rc $rc1, $rc2)" '[ $rc1 = 0 ] && [ $rc2 = 0 ] && [ -s "$T/map/p.png" ] && [ -s "$T/map/z.png" ]'
python3 - "$T/map/p.png" "$T/map/z.png" "$T/A/probability.asc" <<'EOF' || fail=1
import struct, sys, zlib
def png(path):
    d = open(path, 'rb').read()
    w, h = struct.unpack('>II', d[16:24])
    p, z = 8, b''
    while p < len(d):
        n, = struct.unpack('>I', d[p:p + 4])
        if d[p + 4:p + 8] == b'IDAT':
            z += d[p + 8:p + 8 + n]
        p += 12 + n
    raw, rows, prev, o = zlib.decompress(z), [], bytearray(w * 3), 0
    for y in range(h):
        f, line = raw[o], bytearray(raw[o + 1:o + 1 + w * 3])
        o += 1 + w * 3
        for i in range(w * 3):
            a, b, c = (line[i - 3] if i >= 3 else 0), prev[i], (prev[i - 3] if i >= 3 else 0)
            pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
            line[i] = (line[i] + [0, a, b, (a + b) >> 1, a if pa <= pb and pa <= pc else (b if pb <= pc else c)][f]) & 255
        rows.append(line)
        prev = line
    return w, h, rows
def count(path):
    w, h, rows = png(path)
    legend = mapped = 0
    for y in range(h):
        for x in range(w):
            r, g = rows[y][3 * x], rows[y][3 * x + 1]
            if r > g + 8:
                if x < 240 and y < 40:
                    legend += 1
                else:
                    mapped += 1
    return legend, mapped
cells = sum(1 for l in open(sys.argv[3]).read().splitlines()[6:] for v in l.split() if float(v) > 0)
(lp, mp), (lz, mz) = count(sys.argv[1]), count(sys.argv[2])
ok = cells > 0 and mp > cells and mz == 0 and lp >= 32 * 60 and lz >= 32 * 60
print('%s: render-map: %d map pixels over %d cells above 0, %d for the all-zero map; legend %d and %d pixels'
      % ('ok' if ok else 'FAILED', mp, cells, mz, lp, lz))
sys.exit(0 if ok else 1)
EOF

# --members 4 over A's 20 complete members: the merge takes members 0 to 3
# only (it once took every complete folder), recounted here from their
# rasters; --merge A then merges the 4 that A/ensemble.txt records, and
# --merge A --members 20 gives back the 20-member maps
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/A" --members 4 2>"$T/A4.err"
rc=$?
check "--members 4 over 20 complete members: exit 0, merged 4 (rc $rc)" \
    '[ $rc = 0 ] && grep -q "merged 4 members into" "$T/A4.err" && [ "$(head -n 1 "$T/A/ensemble.txt")" = "members 4" ]'
check "--members 4: members.csv holds members 0 to 3" \
    '[ "$(tail -n +2 "$T/A/members.csv" | cut -d, -f1 | tr "\n" " ")" = "0 1 2 3 " ]'
python3 - "$T/A" 4 <<'EOF' || fail=1
import sys
d, n = sys.argv[1], int(sys.argv[2])
grid = lambda p: [l.split() for l in open(p).read().splitlines()[6:]]
prob = grid(d + '/probability.asc')
inund = [grid('%s/members/%04d/inundated.asc' % (d, k)) for k in range(n)]
bad = sum(prob[j][i] != '%.6g' % (sum(g[j][i] == '1' for g in inund) / n)
          for j in range(len(prob)) for i in range(len(prob[0])))
print('%s: --members %d: probability = inundating members 0 to %d / %d, %d cells differ'
      % ('ok' if bad == 0 else 'FAILED', n, n - 1, n, bad))
sys.exit(bad != 0)
EOF
timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/A" 2>"$T/A4m.err"
rc=$?
check "--merge after --members 4: the 4 members that ensemble.txt records (rc $rc)" \
    '[ $rc = 0 ] && grep -q "merged 4 members into" "$T/A4m.err" && [ "$(tail -n +2 "$T/A/members.csv" | wc -l)" = 4 ]'
timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/A" --members 20 --quiet
rc=$?
check "--merge --members 20: the 20-member maps again, byte for byte (rc $rc)" \
    '[ $rc = 0 ] && cmp -s "$T/p.asc" "$T/A/probability.asc" && cmp -s "$T/a.asc" "$T/A/arrival_p50.asc"'

# B: SIGTERM once five members are complete, then resumed
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/B" 2>"$T/B1.err" &
pid=$!
for _ in $(seq 1200); do
    [ -f "$T/B/members/0004/member.csv" ] && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.05
done
kill -TERM "$pid"
wait "$pid"
rc=$?
pid=
check "SIGTERM: exit 143 (rc $rc)" '[ $rc = 143 ]'
check "SIGTERM: one line naming the signal and the complete members" \
    'tail -n 1 "$T/B1.err" | grep -q "^lavaflow: interrupted by SIGTERM .* members complete in"'
check "SIGTERM: no map written, no temporary file" \
    '[ ! -e "$T/B/probability.asc" ] && [ -z "$(find "$T/B" -name ".*.tmp.*")" ]'
done_before=$(ls "$T/B/members"/*/member.csv | wc -l)
check "SIGTERM: stopped part-way ($done_before of 20 complete)" '[ "$done_before" -ge 5 ] && [ "$done_before" -lt 20 ]'
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/B" 2>"$T/B2.err"
rc=$?
check "resumed: exit 0, the complete members skipped" \
    '[ $rc = 0 ] && grep -q "members 20/20 done ($done_before resumed)" "$T/B2.err"'
check "resumed: maps byte-identical to the uninterrupted ensemble's (same seed)" \
    'cmp -s "$T/A/probability.asc" "$T/B/probability.asc" && cmp -s "$T/A/arrival_p50.asc" "$T/B/arrival_p50.asc"'
check "resumed: members.csv equal but for the wall time" \
    'cmp -s <(cut -d, -f1-11 "$T/A/members.csv") <(cut -d, -f1-11 "$T/B/members.csv")'

# --jobs 2: the members in two worker processes give the same maps
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/J" --jobs 2 2>"$T/J.err"
rc=$?
check "--jobs 2: exit 0, a progress line per member (rc $rc)" \
    '[ $rc = 0 ] && [ "$(grep -c "members [0-9]*/20 done" "$T/J.err")" = 20 ]'
check "--jobs 2: maps byte-identical to one process's" \
    'cmp -s "$T/A/probability.asc" "$T/J/probability.asc" && cmp -s "$T/A/arrival_p50.asc" "$T/J/arrival_p50.asc"'

# --concurrent 3: the first 7 members, three at a time in lockstep on one
# context (groups of 3, 3 and 1), give the same member rasters as A's
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/K" --members 7 --concurrent 3 2>"$T/K.err"
rc=$?
check "--concurrent 3: exit 0, a progress line per member (rc $rc)" \
    '[ $rc = 0 ] && [ "$(grep -c "members [0-9]*/7 done" "$T/K.err")" = 7 ]'
same=0
for k in 0000 0001 0002 0003 0004 0005 0006; do
    for f in arrival_s max_thickness_m inundated; do
        cmp -s "$T/A/members/$k/$f.asc" "$T/K/members/$k/$f.asc" && same=$((same + 1))
    done
done
check "--concurrent 3: the 7 members' rasters byte-identical to one member at a time ($same of 21 files)" \
    '[ $same = 21 ] && cmp -s <(head -n 8 "$T/A/members.csv" | cut -d, -f1-11) <(cut -d, -f1-11 "$T/K/members.csv")'

# Resumed with another end_s: every member of K was computed with another
# scene (scene.hash), so all 7 are recomputed, with one line saying so, and
# the maps are those of a fresh ensemble with the new end_s (not K's old ones)
cp "$T/K/probability.asc" "$T/K_old.asc"
E60="--members 7 --set run.end_s=60 --set run.output_times_s=60"
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/K" $E60 2>"$T/K60.err"
rc=$?
check "resumed with another end_s: exit 0, one line naming the 7 stale members (rc $rc)" \
    '[ $rc = 0 ] && [ "$(grep -c "computed with another scene" "$T/K60.err")" = 1 ] && grep -q "^lavaflow: 7 members in .* (members 0, 1, 2, 3, 4, 5, 6): recomputing$" "$T/K60.err"'
check "resumed with another end_s: all 7 members run again (none resumed)" \
    'grep -q "members 7/7 done (0 resumed)" "$T/K60.err"'
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/F" $E60 --quiet 2>"$T/F.err"
rc=$?
check "resumed with another end_s: the maps of a fresh ensemble with it, not the old ones (rc $rc)" \
    '[ $rc = 0 ] && cmp -s "$T/F/probability.asc" "$T/K/probability.asc" && cmp -s "$T/F/arrival_p50.asc" "$T/K/arrival_p50.asc" && ! cmp -s "$T/K_old.asc" "$T/K/probability.asc"'
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/K" $E60 --set hazard.threshold_m=0.2 --quiet 2>"$T/K02.err"
rc=$?
check "resumed with another threshold_m: the 7 members recomputed (rc $rc)" \
    '[ $rc = 0 ] && grep -q "^lavaflow: 7 members in .*: recomputing$" "$T/K02.err"'
timeout -s KILL 120 "$LAVAFLOW" ensemble "$S" --out "$T/K" $E60 --set hazard.threshold_m=0.2 2>"$T/K02b.err"
rc=$?
check "resumed with the same scene: nothing recomputed, nothing run (rc $rc)" \
    '[ $rc = 0 ] && ! grep -q "recomputing\|members [0-9]*/7 done" "$T/K02b.err" && grep -q "merged 7 members" "$T/K02b.err"'

# refusals: one line, exit 1
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/A" --seed 8 2>"$T/seed.err"
rc=$?
check "another seed over a finished DIR: refused (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/seed.err")" = 1 ] && grep -q "made with other parameters" "$T/seed.err"'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --members 0 2>"$T/m.err"
rc=$?
check "--members 0: refused naming the key (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/m.err")" = 1 ] && grep -q "\[ensemble\] members" "$T/m.err" && [ ! -e "$T/C" ]'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.rate_m3s=gamma 1 2" 2>"$T/d.err"
rc=$?
check "an unknown distribution: refused naming the file, line and key (rc $rc)" \
    '[ $rc = 1 ] && grep -q "ensemble.rate_m3s.*uniform A B or lognormal" "$T/d.err" && [ ! -e "$T/C" ]'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.vents=500:10" 2>"$T/v.err"
rc=$?
check "a vent outside the terrain: refused (rc $rc)" \
    '[ $rc = 1 ] && grep -q "\[ensemble\] vents: must be inside the terrain" "$T/v.err" && [ ! -e "$T/C" ]'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --chunk 2/2 2>"$T/k.err"
rc=$?
check "--chunk 2/2: a usage error (rc $rc)" '[ $rc = 2 ] && grep -q "^lavaflow: --chunk needs K/C" "$T/k.err" && [ ! -e "$T/C" ]'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --members 3 --chunk 0/4 2>"$T/k.err"
rc=$?
check "--chunk 0/4 of 3 members: refused before anything is written (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/k.err")" = 1 ] && grep -q "more chunks than the 3 members" "$T/k.err" && [ ! -e "$T/C" ]'
# a partial merge: member 5's marker gone, --merge takes the other 19 and says so
cp -R "$T/A" "$T/P"
rm "$T/P/members/0005/member.csv"
timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/P" --members 20 --quiet 2>"$T/P.err"
rc=$?
check "a partial merge: exit 0, one line '19 of the 20 requested (incomplete: 5)' even with --quiet (rc $rc)" \
    '[ $rc = 0 ] && [ "$(wc -l <"$T/P.err")" = 1 ] && grep -q "^lavaflow: merged 19 members into .*: a partial map, 19 of the 20 requested (incomplete: 5)$" "$T/P.err"'
check "a partial merge: maps.txt records 19 of 20 and the incomplete member" \
    'grep -qx "members_merged 19" "$T/P/maps.txt" && grep -qx "members_requested 20" "$T/P/maps.txt" && grep -qx "incomplete 5" "$T/P/maps.txt"'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.exceed_thickness_m=1, 0.5" 2>"$T/l.err"
rc=$?
check "exceed_thickness_m decreasing: refused naming the key (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/l.err")" = 1 ] && grep -q "ensemble.exceed_thickness_m.*must increase" "$T/l.err" && [ ! -e "$T/C" ]'
for o in "0.5,1.5" "0.5,0.5" "0" "0.5,"; do
    timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/A" --outline-levels "$o" 2>"$T/l.err"
    rc=$?
    check "--merge --outline-levels $o: a usage error, nothing merged (rc $rc)" \
        '[ $rc = 2 ] && [ "$(wc -l <"$T/l.err")" = 1 ] && grep -q "outline-levels needs P,P" "$T/l.err" && [ ! -e "$T/A/outlines.geojson" ]'
done
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.outline_levels=0.5, 1.5" 2>"$T/l.err"
rc=$?
check "outline_levels above 1: refused naming the key (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/l.err")" = 1 ] && grep -q "\[ensemble\] outline_levels: must be in (0, 1\]" "$T/l.err" && [ ! -e "$T/C" ]'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.arrival_within_s=-5" 2>"$T/l.err"
rc=$?
check "arrival_within_s negative: refused naming the key (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/l.err")" = 1 ] && grep -q "\[ensemble\] arrival_within_s: must be >= 0" "$T/l.err" && [ ! -e "$T/C" ]'
# a vent raster: weight in two cells only, (9, 44) and (10, 44): x 18..22 m, y 88..90 m
python3 - "$T/vents.asc" <<'EOF'
import sys
rows = [' '.join('3' if (i, j) == (10, 44) else '1' if (i, j) == (9, 44) else '0' for i in range(20))
        for j in range(49, -1, -1)]
open(sys.argv[1], 'w').write('ncols 20\nnrows 50\nxllcorner 0\nyllcorner 0\ncellsize 2\nNODATA_value -9999\n'
                             + '\n'.join(rows) + '\n')
EOF
R="--set ensemble.grid_n=0 --set ensemble.vent_raster=$T/vents.asc --set run.end_s=20 --set run.output_times_s=20"
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/R" --members 6 --quiet $R 2>"$T/r.err"
rc=$?
check "vent raster: exit 0 (rc $rc)" '[ $rc = 0 ]'
check "vent raster: every vent in a cell of non-zero weight" \
    '[ "$(awk -F, "NR > 1 && \$2 >= 18 && \$2 <= 22 && \$3 >= 88 && \$3 <= 90" "$T/R/members.csv" | wc -l)" = 6 ]'
# a vent raster of another size: refused without GDAL; with GDAL resampled
# onto the terrain's grid (19 x 50 cells at corner 0 0: the weights at
# columns 8 and 9, x 16..20 m), a dry run's vents all in those cells
sed -e 's/ncols 20/ncols 19/' -e 's/^0 //' "$T/vents.asc" >"$T/small.asc"
if "$LAVAFLOW" --version | grep -q "gdal: yes"; then
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --dry-run --members 50 --set ensemble.grid_n=0 --set "ensemble.vent_raster=$T/small.asc" >"$T/s.csv" 2>"$T/s.err"
    rc=$?
    check "a vent raster of another size, resampled: every vent in a cell of non-zero weight (rc $rc)" \
        '[ $rc = 0 ] && [ "$(awk -F, "NR > 1 && \$2 >= 16 && \$2 <= 20 && \$3 >= 88 && \$3 <= 90" "$T/s.csv" | wc -l)" = 50 ]'
else
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set ensemble.grid_n=0 --set "ensemble.vent_raster=$T/small.asc" 2>"$T/s.err"
    rc=$?
    check "a vent raster of another size without GDAL: refused naming it (rc $rc)" \
        '[ $rc = 1 ] && grep -q "small.asc: \[ensemble\] vent_raster: 19 x 50 cells" "$T/s.err" && [ ! -e "$T/C" ]'
fi
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.vent_raster=$T/vents.asc" 2>"$T/g.err"
rc=$?
check "a vent raster with grid candidates: refused (rc $rc)" \
    '[ $rc = 1 ] && grep -q "\[ensemble\] vent_raster: replaces vents and grid_n" "$T/g.err" && [ ! -e "$T/C" ]'
# a fissure (tests/data/channel_ensemble.ini's vent as a 4 m north-south line
# at the channel's top), turned east-west and of a sampled length per member,
# at 1e6 Pa s so the lava stays where it emerged: each member's inundated
# cells span its own length east-west (within a cell of 2 m and a kernel
# radius each end), centred on the vent, in the rows of y = 88..92 m
sed -e '/^x_m\|^y_m\|^radius_m/d' -e 's/^\[vent\]$/[vent]\nshape = fissure\npoints_m = 20 88, 20 92\nwidth_m = 2/' "$S" >"$T/fissure.ini"
timeout -s KILL 60 "$LAVAFLOW" ensemble "$T/fissure.ini" --out "$T/FI" --members 4 --quiet --set ensemble.grid_n=0 \
    --set ensemble.fissure_azimuth_deg=90 --set "ensemble.fissure_length_m=uniform 6 16" --set ensemble.viscosity_pas=1e6 \
    --set run.end_s=10 --set run.output_times_s=10 2>"$T/fi.err"
rc=$?
check "a fissure, turned and scaled per member: exit 0 (rc $rc)" '[ $rc = 0 ]'
python3 - "$T/FI" <<'EOF' || fail=1
import sys
d = sys.argv[1]
rows = [l.strip().split(',') for l in open(d + '/members.csv')][1:]
bad = []
for r in rows:
    k, az, length = int(r[0]), float(r[6]), float(r[7])
    g = [l.split() for l in open('%s/members/%04d/inundated.asc' % (d, k)).read().splitlines()[6:]]
    xs = [i for row in g for i, v in enumerate(row) if v == '1']
    ys = [100 - 2 * (j + 0.5) for j, row in enumerate(g) for v in row if v == '1']
    x0, x1 = 2 * min(xs), 2 * (max(xs) + 1)
    ok = az == 90 and 6 <= length <= 16 and abs((x1 - x0) - length) <= 2 + 4 and abs(0.5 * (x0 + x1) - 20) <= 2 \
        and min(ys) >= 86 and max(ys) <= 94
    print('  member %d: length %.2f m, inundated x %g..%g m, y %g..%g m' % (k, length, x0, x1, min(ys), max(ys)))
    if not ok:
        bad.append(k)
lengths = sorted(float(r[7]) for r in rows)
print('%s: each member\'s lava spans its fissure\'s sampled length east-west, centred on the vent (bad: %s)'
      % ('ok' if not bad and len(rows) == 4 and lengths[-1] - lengths[0] > 3 else 'FAILED', bad))
sys.exit(1 if bad or len(rows) != 4 else 0)
EOF
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "ensemble.fissure_length_m=uniform 6 16" 2>"$T/fd.err"
rc=$?
check "fissure_length_m with a disc vent: refused naming the key (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/fd.err")" = 1 ] && grep -q "\[ensemble\] fissure_length_m: the first vent is not a fissure" "$T/fd.err" && [ ! -e "$T/C" ]'
# a rate curve in an ensemble: the first vent's rate_table (0 to 2 m3/s over
# 20 s, back to 0 at 60 s) scaled per member to the peak (rate_m3s) and
# stretched to the duration drawn: each member's emitted volume is the scaled
# curve's integral, recomputed here from the table, within one particle
# (2 m spacing x 1 m: 4 m3)
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/RC" --members 4 --quiet --set ensemble.grid_n=0 \
    --set "vent.rate_table=0:0, 20:2, 60:0" --set "ensemble.duration_s=uniform 30 80" 2>"$T/rc.err"
rc=$?
check "a rate curve scaled per member: exit 0 (rc $rc)" '[ $rc = 0 ]'
python3 - "$T/RC/members.csv" <<'EOF' || fail=1
import sys
rows = [l.strip().split(',') for l in open(sys.argv[1])][1:]
table = [(0, 0), (20, 2), (60, 0)]
bad = []
for r in rows:
    peak, dur, vol = float(r[3]), float(r[4]), float(r[8])
    pts = [(t * dur / 60, q * peak / 2) for t, q in table]  # stretched about start_s = 0, scaled to the peak
    want = sum(0.5 * (q0 + q1) * (t1 - t0) for (t0, q0), (t1, q1) in zip(pts, pts[1:]))
    print('  member %s: peak %.3f m3/s, duration %.2f s: emitted %g m3, the curve\'s integral %.3f m3' % (r[0], peak, dur, vol, want))
    if not (1 <= peak <= 3 and 30 <= dur <= 80 and want - 4 <= vol <= want + 1e-6):
        bad.append(r[0])
print('%s: each member emits its scaled rate curve\'s integral (bad: %s)' % ('ok' if not bad and len(rows) == 4 else 'FAILED', bad))
sys.exit(1 if bad or len(rows) != 4 else 0)
EOF
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/C" --set "vent.rate_table=0:0, 20:0" 2>"$T/rz.err"
rc=$?
check "a rate curve of zeros with rate_m3s sampled: refused naming the key (rc $rc)" \
    '[ $rc = 1 ] && [ "$(wc -l <"$T/rz.err")" = 1 ] && grep -q "\[ensemble\] rate_m3s: scales the first vent.s rate_table" "$T/rz.err" && [ ! -e "$T/C" ]'
# DEM uncertainty: terrain_sigma_m perturbs each member's terrain by its own
# correlated field (its statistics: test_io's perturb): the same seed gives
# byte-identical maps in a fresh DIR, the members' parameters are those of
# the unperturbed ensemble but their maps are not, and resumed with another
# sigma every member is recomputed (its scene.hash holds the perturbation)
DU="--members 3 --quiet --set run.end_s=30 --set run.output_times_s=30"
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/D1" $DU --set ensemble.terrain_sigma_m=0.5 --set ensemble.terrain_correlation_m=10 2>"$T/d1.err"
rc1=$?
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/D2" $DU --set ensemble.terrain_sigma_m=0.5 --set ensemble.terrain_correlation_m=10 2>"$T/d2.err"
rc2=$?
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/D0" $DU 2>"$T/d0.err"
rc0=$?
check "terrain_sigma_m: exit 0, the same maps from the same seed (rc $rc1, $rc2, $rc0)" \
    '[ $rc1 = 0 ] && [ $rc2 = 0 ] && [ $rc0 = 0 ] && cmp -s "$T/D1/probability.asc" "$T/D2/probability.asc" && cmp -s "$T/D1/members/0002/max_thickness_m.asc" "$T/D2/members/0002/max_thickness_m.asc"'
check "terrain_sigma_m: the unperturbed members' parameters, other maps" \
    'cmp -s <(cut -d, -f1-8 "$T/D1/members.csv") <(cut -d, -f1-8 "$T/D0/members.csv") && ! cmp -s "$T/D1/members/0000/max_thickness_m.asc" "$T/D0/members/0000/max_thickness_m.asc"'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/D1" $DU --set ensemble.terrain_sigma_m=0.6 --set ensemble.terrain_correlation_m=10 2>"$T/d3.err"
rc=$?
check "terrain_sigma_m: resumed with another sigma, the 3 members recomputed (rc $rc)" \
    '[ $rc = 0 ] && grep -q "^lavaflow: 3 members in .*: recomputing$" "$T/d3.err"'
# [run] stop_when_still in an ensemble: cooling members (heat on, the vent
# stopped at 20 s) end before end_s = 600, once still for 20 s after the vent
# stopped; members.csv says when (its runs against a run without the option:
# test_vents still)
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/ST" --members 3 --quiet --set ensemble.grid_n=0 --set vent.stop_s=20 \
    --set effects.thermal=on --set lava.viscosity_model=exponential --set "run.stop_when_still=0.01 20" \
    --set run.end_s=600 --set run.output_times_s=600 2>"$T/st.err"
rc=$?
check "stop_when_still: members end when their lava stops, after the vent and the 20 s, before end_s (rc $rc)" \
    '[ $rc = 0 ] && [ -f "$T/ST/probability.asc" ] && [ "$(awk -F, "NR > 1 && \$11 >= 40 && \$11 < 600" "$T/ST/members.csv" | wc -l)" = 3 ]'
# [run] grid_format = tif: member rasters and maps as GeoTIFFs (a build with
# GDAL), or the scene refused in one line (a build without)
G="--members 4 --quiet --set run.grid_format=tif --set run.end_s=30 --set run.output_times_s=30 --set ensemble.exceed_thickness_m=0.1"
# check_outlines DIR P...: DIR/outlines.geojson against DIR/probability.tif (as
# ASCII through gdal_translate): it holds levels P... only, and at each the area of
# its polygons (outer rings less holes, by the shoelace formula) and their
# area_m2 equal the cells with P >= p times the cell's area (the polygons
# follow the cells' edges: no tolerance beyond rounding), and every vertex
# lies on the cells' corners.
check_outlines() {
    gdal_translate -q -of AAIGrid "$1/probability.tif" "$T/outline_check.asc" &&
    python3 - "$1/outlines.geojson" "$T/outline_check.asc" "${@:2}" <<'EOF'
import json, sys
gj = json.load(open(sys.argv[1]))
levels = [float(a) for a in sys.argv[3:]]
lines = open(sys.argv[2]).read().splitlines()
hdr = {}
while lines and lines[0].split()[0][0].isalpha():
    k, v = lines.pop(0).split()[:2]
    hdr[k.lower()] = float(v)
cell, xll, yll = hdr['cellsize'], hdr['xllcorner'], hdr['yllcorner']
nodata = hdr.get('nodata_value')
vals = [float(v) for l in lines for v in l.split()]
def shoelace(r):
    return abs(sum(r[k][0] * r[k + 1][1] - r[k + 1][0] * r[k][1] for k in range(len(r) - 1))) / 2
bad = []
if sorted(set(f['properties']['level'] for f in gj['features'])) != levels:
    bad.append('levels %s, not %s' % (sorted(set(f['properties']['level'] for f in gj['features'])), levels))
for level in levels:
    want = cell * cell * sum(1 for v in vals if v != nodata and v >= level)
    feats = [f for f in gj['features'] if f['properties']['level'] == level]
    got = prop = 0.0
    for f in feats:
        g = f['geometry']
        polys = g['coordinates'] if g['type'] == 'MultiPolygon' else [g['coordinates']]
        for poly in polys:
            got += shoelace(poly[0]) - sum(shoelace(h) for h in poly[1:])
            for ring in poly:
                for x, y in ring:
                    u, w = (x - xll) / cell, (y - yll) / cell
                    if abs(u - round(u)) > 1e-6 or abs(w - round(w)) > 1e-6:
                        bad.append('vertex %g %g off the cell corners' % (x, y))
        prop += f['properties']['area_m2']
    print('level %g: %d polygons, %g m2 (area_m2 %g); cells with P >= %g: %g m2' % (level, len(feats), got, prop, level, want))
    if abs(got - want) > 1e-6 * max(1, want) or abs(prop - want) > 1e-6 * max(1, want) or (want > 0) != (len(feats) > 0):
        bad.append('level %g: outline area %g, cells %g' % (level, got, want))
if bad:
    print('outlines:', bad[:5])
sys.exit(1 if bad or not gj['features'] else 0)
EOF
}
if "$LAVAFLOW" --version | grep -q "gdal: yes"; then
    G="$G --set ensemble.outline_levels=0.25,0.5,1"
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/G" $G 2>"$T/G.err"
    rc=$?
    check "grid_format = tif: exit 0, maps and member rasters as .tif (rc $rc)" \
        '[ $rc = 0 ] && [ "$(head -c 2 "$T/G/probability.tif")" = II ] && [ -f "$T/G/arrival_p50.tif" ] && [ -f "$T/G/members/0003/inundated.tif" ] && [ ! -e "$T/G/probability.asc" ]'
    check "outline_levels: outlines.geojson's polygons at P >= 0.25, 0.5, 1 cover the cells at or above each level (ogrinfo reads it)" \
        'check_outlines "$T/G" 0.25 0.5 1 && ogrinfo -ro -so -al "$T/G/outlines.geojson" | grep -q "Geometry: Polygon"'
    check "grid_format = tif: the maps carry the terrain's geotransform (gdalinfo, from tools/setup.sh's gdal-bin)" \
        'gdalinfo "$T/G/probability.tif" | grep -q "Origin = (0.0*,100.0*)" && gdalinfo "$T/G/probability.tif" | grep -q "Pixel Size = (2.0*,-2.0*)"'
    cp "$T/G/probability.tif" "$T/G.tif"
    timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/G" --quiet
    rc=$?
    check "grid_format = tif: --merge reads the .tif members back, the same map (rc $rc)" \
        '[ $rc = 0 ] && cmp -s "$T/G.tif" "$T/G/probability.tif"'
    timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/G" --outline-levels 0.5,0.75 --quiet
    rc=$?
    check "--merge --outline-levels 0.5,0.75: the outlines at those levels instead of the run's (rc $rc)" \
        '[ $rc = 0 ] && check_outlines "$T/G" 0.5 0.75 && grep -qx "outline_levels 0.25, 0.5, 1" "$T/G/ensemble.txt"'
    ghash=$(sed -n 's/^scene_hash //p' "$T/G/ensemble.txt")
    meta() { gdalinfo "$1" | grep -c "^  LAVAFLOW_\(MEMBERS_MERGED=$2\|MEMBERS_REQUESTED=4\|SEED=7\|SCENE_HASH=$ghash\)$"; }
    check "grid_format = tif: every map's metadata holds 4 of 4 members, the seed and the scene hash $ghash (gdalinfo)" \
        '[ ${#ghash} = 16 ] && [ "$(meta "$T/G/probability.tif" 4)" = 4 ] && [ "$(meta "$T/G/probability_stderr.tif" 4)" = 4 ] && [ "$(meta "$T/G/p_thickness_gt_0.1.tif" 4)" = 4 ] && gdalinfo "$T/G/p_thickness_gt_0.1.tif" | grep -q "LAVAFLOW_MAP=p_thickness_gt_0.1"'
    rm "$T/G/members/0001/member.csv"
    timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/G" --quiet 2>"$T/G2.err"
    rc=$?
    check "grid_format = tif, a partial merge: 3 of 4 in the line and the maps' metadata (rc $rc)" \
        '[ $rc = 0 ] && grep -q "3 of the 4 requested (incomplete: 1)" "$T/G2.err" && [ "$(meta "$T/G/probability.tif" 3)" = 4 ] && [ "$(meta "$T/G/arrival_p50.tif" 3)" = 4 ]'
    # the channel as a GeoTIFF in WGS 84 / UTM 10N (GDAL's own writer): the maps
    # carry its CRS and corner (the merge once freed the CRS twice and aborted)
    gdal_translate -q -a_srs EPSG:32610 -a_ullr 560000 5120100 560040 5120000 "$T/channel.asc" "$T/channel_utm.tif"
    # a vent-opening probability map on a grid and corner of its own (4 m
    # cells, 5 x 10 of them from 560008 E, 5120040 N, in the terrain's CRS),
    # resampled through GDAL onto the 2 m terrain: 4000 members drawn by a dry
    # run, counted per map cell from their eastings and northings, against the
    # map's weights by a chi-squared test (p = 0.001), none in a cell of weight 0
    python3 - "$T/vmap.asc" <<'EOF'
import sys
w = [[(i * 7 + j * 3) % 6 for i in range(5)] for j in range(10)]  # row 0 north; 0 to 5
open(sys.argv[1], 'w').write('ncols 5\nnrows 10\nxllcorner 0\nyllcorner 0\ncellsize 4\nNODATA_value -9999\n'
                             + '\n'.join(' '.join(str(v) for v in r) for r in w) + '\n')
EOF
    gdal_translate -q -a_srs EPSG:32610 -a_ullr 560008 5120080 560028 5120040 "$T/vmap.asc" "$T/vmap.tif"
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --dry-run --members 4000 --set "terrain.source=$T/channel_utm.tif" \
        --set ensemble.grid_n=0 --set "ensemble.vent_raster=$T/vmap.tif" >"$T/vmap.csv" 2>"$T/vmap.err"
    rc=$?
    check "a vent map on its own grid: the dry run exits 0 (rc $rc)" '[ $rc = 0 ] && [ "$(wc -l <"$T/vmap.csv")" = 4001 ]'
    python3 - "$T/vmap.asc" "$T/vmap.csv" <<'EOF' || fail=1
import math, sys
w = [[float(v) for v in l.split()] for l in open(sys.argv[1]).read().splitlines()[6:]]
rows = [l.strip().split(',') for l in open(sys.argv[2])][1:]
count = [[0] * 5 for _ in range(10)]
outside = 0
for r in rows:
    e, n = 560000 + float(r[1]), 5120000 + float(r[2])  # the terrain's corner: 560000 E, 5120000 N
    i, j = math.floor((e - 560008) / 4), math.floor((5120080 - n) / 4)
    if 0 <= i < 5 and 0 <= j < 10:
        count[j][i] += 1
    else:
        outside += 1
total, N = sum(map(sum, w)), len(rows)
chi2 = sum((count[j][i] - N * w[j][i] / total) ** 2 / (N * w[j][i] / total) for j in range(10) for i in range(5) if w[j][i] > 0)
k = sum(v > 0 for r in w for v in r)
in_zero = sum(count[j][i] for j in range(10) for i in range(5) if w[j][i] == 0)
# chi-squared critical value at p = 0.001 (Wilson-Hilferty)
dof = k - 1
crit = dof * (1 - 2 / (9 * dof) + 3.0902 * math.sqrt(2 / (9 * dof))) ** 3
ok = outside == 0 and in_zero == 0 and chi2 < crit
print('%s: vent map: %d vents, %d outside the map, %d in cells of weight 0; chi2 %.1f over %d cells (critical %.1f at p = 0.001)'
      % ('ok' if ok else 'FAILED', N, outside, in_zero, chi2, k, crit))
sys.exit(0 if ok else 1)
EOF
    # the same map warped to WGS 84 (degrees: lavaflow refuses it as a DEM): as a
    # vent map it is warped back onto the terrain's grid; its vents lie on the
    # map's footprint, but for the cells GDAL's two nearest-neighbour warps move
    gdalwarp -q -t_srs EPSG:4326 -r near "$T/vmap.tif" "$T/vmap_ll.tif"
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --dry-run --members 1000 --set "terrain.source=$T/channel_utm.tif" \
        --set ensemble.grid_n=0 --set "ensemble.vent_raster=$T/vmap_ll.tif" >"$T/vll.csv" 2>"$T/vll.err"
    rc=$?
    check "a vent map in a geographic CRS: warped onto the UTM terrain, 90 % of the vents on the map's footprint (rc $rc)" \
        '[ $rc = 0 ] && [ "$(awk -F, "NR > 1 && \$2 >= 8 && \$2 <= 28 && \$3 >= 40 && \$3 <= 80" "$T/vll.csv" | wc -l)" -ge 900 ]'
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/U" $G --members 2 --set "terrain.source=$T/channel_utm.tif" 2>"$T/U.err"
    rc=$?
    check "a DEM with a CRS and grid_format = tif: exit 0, nothing on stderr (rc $rc)" \
        '[ $rc = 0 ] && [ ! -s "$T/U.err" ] && [ -f "$T/U/probability.tif" ]'
    check "a DEM with a CRS: outlines.geojson in its CRS (EPSG:32610, read back by ogrinfo) and its coordinates" \
        'check_outlines "$T/U" 0.25 0.5 1 && grep -q "EPSG::32610" "$T/U/outlines.geojson" && ogrinfo -ro -so -al "$T/U/outlines.geojson" | grep -q "UTM zone 10N"'
    check "a DEM with a CRS: the maps carry its CRS and corner (gdalinfo)" \
        'gdalinfo "$T/U/probability.tif" | grep -q "UTM zone 10N" && gdalinfo "$T/U/arrival_p50.tif" | grep -q "UTM zone 10N" && gdalinfo "$T/U/probability.tif" | grep -q "Origin = (560000.0*,5120100.0*)"'
    timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/U" --quiet 2>"$T/U2.err"
    rc=$?
    check "a DEM with a CRS: --merge of its .tif members exits 0 (rc $rc)" '[ $rc = 0 ] && [ ! -s "$T/U2.err" ]'
else
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/G" $G 2>"$T/G.err"
    rc=$?
    check "grid_format = tif without GDAL: refused in one line (rc $rc)" \
        '[ $rc = 1 ] && grep -q "grid_format: tif needs a build with GDAL" "$T/G.err" && [ ! -e "$T/G" ]'
    timeout -s KILL 60 "$LAVAFLOW" ensemble --merge "$T/A" --outline-levels 0.5 2>"$T/G.err"
    rc=$?
    check "--merge --outline-levels without GDAL: a usage error (rc $rc)" \
        '[ $rc = 2 ] && grep -q "outline-levels: the outlines need a build with GDAL" "$T/G.err"'
    timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/G" --set ensemble.outline_levels=0.5 2>"$T/G.err"
    rc=$?
    check "outline_levels without GDAL: refused in one line (rc $rc)" \
        '[ $rc = 1 ] && grep -q "outline_levels: the outlines need a build with GDAL" "$T/G.err" && [ ! -e "$T/G" ]'
fi

# [ensemble] coordinates = crs: candidates in the DEM's CRS give the members
# of the terrain-local form. channel.asc moved to 1000 E, 5000 N (the same
# heights, so the same terrain hash and member scene hashes): over A's 20
# complete members the grid, and its six points as a list, in the CRS find
# every member complete with the same parameters and scene, and run none; the
# grid 4 m off is refused as other parameters (the check can fail).
cp "$T/channel.asc" "$T/channel0.asc"
sed -i -e 's/^xllcorner 0$/xllcorner 1000/' -e 's/^yllcorner 0$/yllcorner 5000/' "$T/channel.asc"
cp "$T/A/members.csv" "$T/A_members.csv"
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/A" --set ensemble.coordinates=crs \
    --set "ensemble.grid_min_m=1016 5090" --set "ensemble.grid_max_m=1024 5094" 2>"$T/crs.err"
rc=$?
check "coordinates = crs, the grid: A's 20 members resumed as they are, none run or recomputed (rc $rc)" \
    '[ $rc = 0 ] && ! grep -q "recomputing\|members [0-9]*/20 done" "$T/crs.err" && grep -q "merged 20 members" "$T/crs.err" && cmp -s "$T/A_members.csv" "$T/A/members.csv"'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/A" --set ensemble.coordinates=crs --set "ensemble.grid_n=0 0" \
    --set "ensemble.vents=1016:5090, 1020:5090, 1024:5090, 1016:5094, 1020:5094, 1024:5094" 2>"$T/crsl.err"
rc=$?
check "coordinates = crs, the grid's points as a list: the same 20 members, none run or recomputed (rc $rc)" \
    '[ $rc = 0 ] && ! grep -q "recomputing\|members [0-9]*/20 done" "$T/crsl.err" && grep -q "merged 20 members" "$T/crsl.err" && cmp -s "$T/A_members.csv" "$T/A/members.csv"'
timeout -s KILL 60 "$LAVAFLOW" ensemble "$S" --out "$T/A" --set ensemble.coordinates=crs \
    --set "ensemble.grid_min_m=1020 5090" --set "ensemble.grid_max_m=1028 5094" 2>"$T/crso.err"
rc=$?
check "coordinates = crs, the grid 4 m east: other members, refused over A (rc $rc)" \
    '[ $rc = 1 ] && grep -q "made with other parameters" "$T/crso.err"'
mv "$T/channel0.asc" "$T/channel.asc"
checks_done
