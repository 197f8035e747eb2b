#!/usr/bin/env bash
# End-to-end checks of the headless CLI (docs/FORMATS.md): two identical runs
# write byte-identical outputs, stats.csv balances (emitted = lava + outflow),
# and bad input gives one line on stderr, a non-zero exit and no debris.
set -u
LAVAFLOW="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"

# the shared test scene (80 m x 60 m plane, one vent, end_s = 60) with outputs at 20 and 60 s
S="$(cd "$(dirname "$0")" && pwd)/data/plane.ini"
OT="--set run.output_times_s=20,60"
export LAVAFLOW_VALIDATION=1
"$LAVAFLOW" run "$S" $OT --out "$T/a" --quiet 2>"$T/a.err"; rc1=$?
"$LAVAFLOW" run "$S" $OT --out "$T/b" --quiet 2>"$T/b.err"; rc2=$?
check "runs succeed" "[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ]"
check "no validation messages" "! grep -qi validation $T/a.err"
for f in thickness_20.asc thickness_60.asc particles_20.csv particles_60.csv; do
    check "$f byte-identical across runs" "cmp -s $T/a/$f $T/b/$f"
done
check "particles were simulated" "[ \$(wc -l < $T/a/particles_60.csv) -gt 100 ]"
# the ledger: emitted = lava + solidified + outflow to 1e-4, and lava equals the particle sum
check "stats.csv balances" "awk -F, 'NR>1 { if ((\$5 - \$4 - \$6 - \$7) > 1e-4 * \$5 || (\$4 + \$6 + \$7 - \$5) > 1e-4 * \$5 || \$5 <= 0) bad=1 } END { exit bad }' $T/a/stats.csv"
check "lava_m3 equals the particle volumes" "[ \"\$(awk -F, 'NR>1 {s+=\$3} END {printf \"%.0f\", s}' $T/a/particles_60.csv)\" = \"\$(awk -F, 'END {printf \"%.0f\", \$4}' $T/a/stats.csv)\" ]"

# [initial] thickness: a 5 x 4 grid of 2 m cells at (10, 20) m on the plane,
# with NODATA and 0 cells (81 m3 in all);
# the vent starts after the run, so the emitted volume is the grid's integral
# and every particle the initial lava's, at its temperature
printf 'ncols 5\nnrows 4\nxllcorner 10\nyllcorner 20\ncellsize 2\nNODATA_value -9999\n0.5 1 1.5 2 -9999\n0 1 1 1 1\n2 2 2 2 2\n0.25 0.25 0.25 0.25 0.25\n' >"$T/init.asc"
IV=$(awk 'NR>6 { for (i = 1; i <= NF; i++) if ($i > 0) v += 4 * $i } END { print v }' "$T/init.asc")
"$LAVAFLOW" run "$S" --set run.end_s=20 --set run.output_times_s=20 --set vent.start_s=100 --set "initial.thickness=$T/init.asc" \
    --set initial.temperature_k=1390 --out "$T/init" --quiet 2>"$T/init.err"; rc=$?
check "initial thickness run succeeds" "[ $rc -eq 0 ]"
check "initial lava holds the grid's integral ($IV m3)" "awk -F, -v v=$IV 'NR>1 { d = \$5 - v; if (d > 1e-6 * v || -d > 1e-6 * v || \$4 - \$5 > 1e-6 * v) bad=1 } END { exit bad || NR < 2 }' $T/init/stats.csv"
check "initial particles are the initial lava's, at its temperature" "awk -F, 'NR>1 { n++; if (\$9 != 4294967295 || \$5 > 1390.001) bad=1 } END { exit bad || n < 10 }' $T/init/particles_20.csv"

# a restart from a mapped flow: run a's thickness at 60 s as the initial
# thickness holds that grid's integral, and the lava volume of run a at 60 s
"$LAVAFLOW" run "$S" --set run.end_s=1 --set run.output_times_s=1 --set vent.start_s=100 \
    --set "initial.thickness=$T/a/thickness_60.asc" --out "$T/restart" --quiet 2>"$T/restart.err"; rc=$?
RV=$(awk 'NR==5 { c = $2 } NR>6 { for (i = 1; i <= NF; i++) if ($i > 0) v += $i } END { printf "%.6f", v * c * c }' "$T/a/thickness_60.asc")
check "restart from thickness_60.asc succeeds" "[ $rc -eq 0 ]"
check "restart holds the map's integral ($RV m3) and run a's lava" "awk -F, -v v=$RV -v a=\$(awk -F, 'END {print \$4}' $T/a/stats.csv) 'NR>1 { d = \$5 - v; e = v - a; if (d > 1e-6 * v || -d > 1e-6 * v || e > 1e-4 * a || -e > 1e-4 * a) bad=1 } END { exit bad || NR < 2 }' $T/restart/stats.csv"

# thermal outputs: the grids exist, the deposit sums to solidified_m3, the
# ledger closes with solidification, and terrain_final.png loads back as
# terrain_final.asc to within half a grey level
TH="--set effects.thermal=on --set effects.solidify=on --set lava.viscosity_model=exponential --set thermal.solidus_k=1405 --set thermal.convection_wm2k=200"
"$LAVAFLOW" run "$S" $OT --out "$T/th" --quiet $TH 2>"$T/th.err"; rc=$?
check "thermal run succeeds" "[ $rc -eq 0 ]"
for f in temperature_20.asc temperature_60.asc deposit_60.asc terrain_final.asc terrain_final.png terrain_final.json; do
    check "thermal output $f written" "[ -s $T/th/$f ]"
done
check "lava solidified" "awk -F, 'END { exit !(\$6 > 1) }' $T/th/stats.csv"
check "ledger with solidification" "awk -F, 'NR>1 { d = \$5 - \$4 - \$6 - \$7; if (d > 1e-4 * \$5 || -d > 1e-4 * \$5) bad=1 } END { exit bad }' $T/th/stats.csv"
check "deposit_60.asc sums to solidified_m3" "awk -v s=\$(awk -F, 'END {print \$6}' $T/th/stats.csv) 'NR>6 { for (i = 1; i <= NF; i++) d += \$i } END { exit !(d - s < 1e-3 * s && s - d < 1e-3 * s) }' $T/th/deposit_60.asc"
check "temperature is NODATA off the lava and cooled on it" "awk 'NR>6 { for (i = 1; i <= NF; i++) if (\$i != -9999) { n++; if (\$i > 1420.01 || \$i < 300) bad=1 } } END { exit bad || n < 10 }' $T/th/temperature_60.asc"
"$LAVAFLOW" run "$S" $OT --out "$T/rt" --quiet $TH --set terrain.source="$T/th/terrain_final.png" \
    --set run.end_s=0 --set run.output_times_s=0 --set vent.rate_m3s=0 2>"$T/rt.err"; rc=$?
check "terrain_final.png loads back" "[ $rc -eq 0 ]"
check "terrain_final.png matches terrain_final.asc" "paste -d' ' <(tail -n +7 $T/th/terrain_final.asc | tr ' ' '\n') <(tail -n +7 $T/rt/terrain_final.asc | tr ' ' '\n') | awk 'NF == 2 { n++; d = \$1 - \$2; if (d > 0.0051 || -d > 0.0051) bad=1 } END { exit bad || n != 4800 }'"

# bad input: one line, non-zero, nothing left in the output folder
printf '[lava]\nviscosity_pas = abc\n' > "$T/bad.ini"
"$LAVAFLOW" run "$T/bad.ini" --out "$T/c" 2>"$T/c.err"; rc=$?
check "bad number exits non-zero" "[ $rc -ne 0 ]"
check "bad number: one line naming file, line and key" "[ \$(wc -l < $T/c.err) -eq 1 ] && grep -q 'bad.ini:2' $T/c.err && grep -q viscosity_pas $T/c.err"
check "bad number: no output left" "[ ! -e $T/c ] || [ -z \"\$(ls -A $T/c)\" ]"
printf '[lava]\nno_such_key = 1\n' > "$T/bad2.ini"
"$LAVAFLOW" run "$T/bad2.ini" --out "$T/d" 2>"$T/d.err"; rc=$?
check "unknown key rejected with its name" "[ $rc -ne 0 ] && grep -q no_such_key $T/d.err"
"$LAVAFLOW" run "$T/missing.ini" --out "$T/e" 2>"$T/e.err"; rc=$?
check "missing scene file rejected" "[ $rc -ne 0 ] && [ \$(wc -l < $T/e.err) -eq 1 ]"
# headless frames (--frames): PNGs every --frame-every seconds that decode, a
# bad --size refused before anything is written, --video through ffmpeg
# (encoded for real and read back with ffprobe)
"$LAVAFLOW" run "$S" $OT --out "$T/fo" --quiet --frames "$T/fr" --frame-every 30 --size 64x48 2>"$T/fr.err"; rc=$?
check "--frames run succeeds" "[ $rc -eq 0 ]"
check "--frames writes frames at 0, 30, 60 s" "[ \$(ls $T/fr | grep -c '^frame_0000[0-2].png$') -eq 3 ] && [ \$(ls -A $T/fr | wc -l) -eq 3 ]"
check "frames are 64x48 PNGs" "(for f in $T/fr/*.png; do [ \"\$(od -An -tx1 -j12 -N13 \$f | tr -d ' \n')\" = 49484452000000400000003008 ] || exit 1; done)"
command -v python3 >/dev/null && check "frames decode" "python3 -c 'import sys, zlib, struct
for p in sys.argv[1:]:
    d = open(p, \"rb\").read(); i = 8; z = b\"\"
    while i < len(d):
        n, t = struct.unpack(\">I4s\", d[i:i + 8]); z += d[i + 8:i + 8 + n] if t == b\"IDAT\" else b\"\"; i += 12 + n
    assert len(zlib.decompress(z)) == 48 * (1 + 64 * 3)' $T/fr/*.png"
"$LAVAFLOW" run "$S" $OT --out "$T/fa" --quiet --frames "$T/fa/f" --frame-every 30 --size 64x48 --camera auto 2>"$T/fa.err"; rc=$?
check "--camera auto writes the frames" "[ $rc -eq 0 ] && [ \$(ls $T/fa/f | grep -c '^frame_0000[0-2].png$') -eq 3 ]"
"$LAVAFLOW" run "$S" $OT --out "$T/fd" --frames "$T/fd" --camera automatic 2>"$T/fd.err"; rc=$?
check "--camera automatic refused in one line naming the flag" "[ $rc -ne 0 ] && [ \$(wc -l < $T/fd.err) -eq 1 ] && grep -q -- --camera $T/fd.err && [ ! -e $T/fd ]"
"$LAVAFLOW" run "$S" $OT --out "$T/ft" --frames "$T/ft" --time dusk 2>"$T/ft.err"; rc=$?
check "--time dusk refused in one line naming the flag" "[ $rc -ne 0 ] && [ \$(wc -l < $T/ft.err) -eq 1 ] && grep -q -- --time $T/ft.err && [ ! -e $T/ft ]"
check "--frames leaves the outputs as they were" "[ -s $T/fo/thickness_60.asc ] && [ -s $T/fo/stats.csv ]"
"$LAVAFLOW" run "$S" $OT --out "$T/fb" --frames "$T/fb" --size 0x5 2>"$T/fb.err"; rc=$?
check "--size 0x5 refused in one line naming the flag" "[ $rc -ne 0 ] && [ \$(wc -l < $T/fb.err) -eq 1 ] && grep -q -- --size $T/fb.err"
check "--size 0x5: nothing written" "[ ! -e $T/fb ]"
"$LAVAFLOW" run "$S" $OT --out "$T/fc" --frames "$T/fc/f" --frame-every -1 2>"$T/fc.err"; rc=$?
check "--frame-every -1 refused" "[ $rc -ne 0 ] && [ \$(wc -l < $T/fc.err) -eq 1 ] && grep -q -- --frame-every $T/fc.err && [ ! -e $T/fc ]"
# --video with Debian's ffmpeg (tools/setup.sh installs it): frames at 0, 20,
# 40 and 60 s, read back with ffprobe as 4 H.264 frames of 64 x 48
"$LAVAFLOW" run "$S" $OT --out "$T/fv" --quiet --frames "$T/fv" --frame-every 20 --size 64x48 --video "$T/fv.mp4" 2>"$T/fv.err"; rc=$?
check "--video encodes the frames" "[ $rc -eq 0 ] && [ -s $T/fv.mp4 ] && [ ! -e $T/fv.mp4.partial ] && [ -s $T/fv/frame_00003.png ] && [ -s $T/fv/stats.csv ]"
probe=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=codec_name,width,height,nb_read_frames -of csv=p=0 "$T/fv.mp4" 2>&1)
check "--video: ffprobe reads 4 H.264 frames of 64x48 (got '$probe')" "[ \"$probe\" = h264,64,48,4 ]"
PATH=/nonexistent "$LAVAFLOW" run "$S" $OT --out "$T/fw" --frames "$T/fw" --video "$T/fw.mp4" 2>"$T/fw.err"; rc=$?
check "--video without ffmpeg: one line, exit 1, nothing written" "[ $rc -eq 1 ] && [ \$(wc -l < $T/fw.err) -eq 1 ] && grep -q ffmpeg $T/fw.err && [ ! -e $T/fw ]"
checks_done
