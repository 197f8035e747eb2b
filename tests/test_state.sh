#!/usr/bin/env bash
# Saved states through the CLI (docs/FORMATS.md, "Saved states"): a run with
# heat and solidification, a terrain edit and a vent change before t1 and
# another of each after it,
# saved at t1 and resumed to t2, writes the same bytes after t1 as the run
# that went on; a state is refused, in one line naming
# the file, when it comes from another scene, is truncated, corrupted, of
# another format version or not a state at all; a state continues under
# another run.end_s.
#   test_state.sh LAVAFLOW
set -u
LAVAFLOW="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"
export LAVAFLOW_VALIDATION=1

P="$(cd "$(dirname "$0")" && pwd)/data/plane.ini"
S="$T/plane_edits.ini"
{ cat "$P"; printf '%s\n' '[edit wall]' 'at_s = 25' 'shape = line' 'points_m = 45 10, 45 50' 'width_m = 3' \
    'op = raise' 'height_m = 1.5' 'falloff_m = 1' '[edit pit]' 'at_s = 45' 'shape = disc' 'points_m = 30 6' \
    'radius_m = 3' 'op = lower' 'height_m = 1' 'falloff_m = 1' \
    '[vent_change north]' 'at_s = 10' 'vent = 0' 'y_m = 33' '[vent_change stop]' 'at_s = 35' 'vent = 0' 'on = off'; } >"$S"
TH="--set effects.thermal=on --set effects.solidify=on --set lava.viscosity_model=exponential --set thermal.solidus_k=1405 --set thermal.convection_wm2k=200"
OT="--set run.output_times_s=20,30,40,60"
"$LAVAFLOW" run "$S" $TH $OT --save-at 30 --out "$T/a" --quiet 2>"$T/a.err"; rc1=$?
check "the straight run succeeds and saves" "[ $rc1 -eq 0 ] && [ -s $T/a/state_30.lfstate ] && [ ! -s $T/a.err ]"
"$LAVAFLOW" run "$S" $TH $OT --out "$T/n" --quiet 2>"$T/n.err"
check "saving does not change the run: its outputs equal a run without --save-at" \
    "[ $? -eq 0 ] && cmp -s $T/a/thickness_60.asc $T/n/thickness_60.asc && cmp -s $T/a/particles_60.csv $T/n/particles_60.csv && cmp -s $T/a/terrain_final.asc $T/n/terrain_final.asc"
"$LAVAFLOW" run "$S" $TH $OT --resume "$T/a/state_30.lfstate" --out "$T/b" --quiet 2>"$T/b.err"; rc2=$?
check "the resumed run succeeds" "[ $rc2 -eq 0 ] && [ ! -s $T/b.err ]"
check "lava solidified after the save (the deposit and terrain change)" \
    "awk -F, 'NR == 3 { s = \$6 } END { exit !(\$6 > s && \$6 > 0) }' $T/a/stats.csv"
# the edits against the unedited terrain (a 1 s run writes it): the wall's
# crest (45, 30) 1.5 m up (and what froze on it), the pit (30, 6), off the flow, 1 m down
"$LAVAFLOW" run "$P" $TH --set run.end_s=1 --set run.output_times_s=1 --out "$T/plain" --quiet
cell() { awk -v i="$2" -v j="$3" 'NR == 2 { ny = $2 } NR == 7 + (ny - 1 - j) { print $(i + 1) }' "$1"; }
check "the edit before the save and the one after are in the final terrain" \
    "awk -v w=\$(cell $T/a/terrain_final.asc 45 30) -v w0=\$(cell $T/plain/terrain_final.asc 45 30) \
         -v p=\$(cell $T/a/terrain_final.asc 30 6) -v p0=\$(cell $T/plain/terrain_final.asc 30 6) \
         'BEGIN { exit !(w - w0 > 1.45 && p0 - p > 0.99 && p0 - p < 1.01) }'"
check "the vent went off at 35 s: 2 m3/s for 35 s emitted, nothing after" \
    "awk -F, 'NR == 4 { e40 = \$5 } NR == 5 { e60 = \$5 } END { exit !(e40 == e60 && e60 > 68.5 && e60 < 71.5) }' $T/a/stats.csv"
for f in thickness_40.asc thickness_60.asc temperature_60.asc deposit_60.asc particles_40.csv particles_60.csv terrain_final.asc; do
    check "$f byte-identical after the resume" "cmp -s $T/a/$f $T/b/$f"
done
check "the resumed run writes nothing up to its time" "[ ! -e $T/b/thickness_20.asc ] && [ ! -e $T/b/thickness_30.asc ] && [ ! -e $T/b/state_30.lfstate ]"
check "stats.csv rows after the save agree but for wall_s" \
    "diff <(cut -d, -f1-9,11- $T/a/stats.csv | tail -2) <(cut -d, -f1-9,11- $T/b/stats.csv | tail -2) >/dev/null"
"$LAVAFLOW" run "$S" $TH --set run.end_s=50 --set run.output_times_s=50 --resume "$T/a/state_30.lfstate" --out "$T/c" --quiet 2>"$T/c.err"
check "a state continues under another run.end_s" "[ $? -eq 0 ] && [ -s $T/c/thickness_50.asc ]"

# refused: exit 1, one line naming the file, no output directory left behind
refused() { # name, file, expected text, extra args...
    local name="$1" file="$2" want="$3"
    shift 3
    rm -rf "$T/r"
    "$LAVAFLOW" run "$S" $TH $OT --resume "$file" --out "$T/r" --quiet "$@" 2>"$T/r.err"
    local rc=$?
    check "$name: refused in one line naming the file" \
        "[ $rc -eq 1 ] && [ \$(wc -l < $T/r.err) -eq 1 ] && grep -qF -- '$file' $T/r.err && grep -qF -- '$want' $T/r.err && [ ! -e $T/r ]"
}
A="$T/a/state_30.lfstate"
refused "another scene" "$A" "saved from another scene" --set lava.viscosity_pas=3100
refused "another edit" "$A" "saved from another scene" --set edit.pit.height_m=2
refused "another vent change" "$A" "saved from another scene" --set vent_change.stop.at_s=36
refused "another vent" "$A" "saved from another scene" --set vent.x_m=16
head -c 4000 "$A" >"$T/trunc.lfstate"
refused "a truncated state" "$T/trunc.lfstate" "checksum mismatch"
cp "$A" "$T/flip.lfstate"
printf '\x55' | dd of="$T/flip.lfstate" bs=1 seek=5000 conv=notrunc 2>/dev/null
refused "a corrupted byte" "$T/flip.lfstate" "checksum mismatch"
cp "$A" "$T/v1.lfstate"
printf '\x01' | dd of="$T/v1.lfstate" bs=1 seek=8 conv=notrunc 2>/dev/null
refused "an old format version" "$T/v1.lfstate" "state format version 1; this build reads version 4"
refused "not a state" "$P" "not a lavaflow state"
refused "a missing file" "$T/none.lfstate" "cannot open"
"$LAVAFLOW" run "$S" --save-at 61 --out "$T/late" --quiet 2>"$T/late.err"
check "--save-at after end_s is refused in one line" "[ $? -eq 1 ] && [ \$(wc -l < $T/late.err) -eq 1 ] && grep -q 'save-at 61' $T/late.err"
"$LAVAFLOW" run "$S" --save-at x --out "$T/bad" --quiet 2>"$T/bad.err"
check "--save-at x is a usage error" "[ $? -eq 2 ] && [ \$(wc -l < $T/bad.err) -eq 1 ]"

checks_done
