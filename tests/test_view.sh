#!/usr/bin/env bash
# The SDL2 viewer under Xvfb: a scripted --autotest run resizes the
# window twice, minimises and restores it, clicks the centre (moving the vent),
# toggles every view, pause and step, and must exit 0 with the swapchain
# recreated at least twice, the vent inside the terrain and no validation
# messages. A --script run raises a wall that must hold the lava back against
# a control run, and its saved state must load. Bad input (scripts included)
# gives one line on stderr and exit status 1.
#   test_view.sh LAVAFLOW_VIEW
set -u
VIEW="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")" # absolute: the script runs cd into the temporary folder
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"
show() { sed "s/^/    $1: /" "$2" | head -n 20; }

# the shared test scene, an 80 m x 60 m plane: the summary's vent must land inside it
S="$(cd "$(dirname "$0")" && pwd)/data/plane.ini"

command -v xvfb-run >/dev/null || { echo "FAILED: xvfb-run not installed (tools/setup.sh installs xvfb and xauth)"; exit 1; }
export LAVAFLOW_VALIDATION=1
# one software display for this test; SDL must not pick a Wayland one
unset WAYLAND_DISPLAY
export SDL_VIDEODRIVER=x11
start=$(date +%s)
timeout 120 xvfb-run -a -s "-screen 0 1280x720x24" "$VIEW" "$S" --autotest 40 --validation --size 320x240 \
    >"$T/out" 2>"$T/err"; rc=$?
echo "autotest: exit $rc in $(( $(date +%s) - start )) s"
show stdout "$T/out"
show stderr "$T/err"
line=$(grep '^autotest: [0-9]* frames' "$T/out" | tail -n 1)
check "autotest exits 0" "[ $rc -eq 0 ]"
check "summary line printed" "[ -n \"\$line\" ]"
rec=$(echo "$line" | sed -n 's/.* \([0-9][0-9]*\) swapchain recreations.*/\1/p')
check "swapchain recreated at least twice (${rec:-?})" "[ \"\${rec:-0}\" -ge 2 ]"
# --size 320x240: the script resizes to 3/4 of that and to 64 x 48 more
check "the swapchain followed the resizes (240x180, 384x288)" \
    "grep -q '^swapchain recreated: 240x180' $T/out && grep -q '^swapchain recreated: 384x288' $T/out"
check "0 validation messages" "echo \"\$line\" | grep -q ', 0 validation messages' && ! grep -qi 'validation:' $T/err"
check "frames skipped while minimised" "echo \"\$line\" | grep -q ' [1-9][0-9]* frames not drawn'"
xy=$(echo "$line" | sed -n 's/.*vent moved to (\([-0-9.]*\), \([-0-9.]*\)).*/\1 \2/p')
check "vent moved inside the 80 x 60 m terrain (${xy:-none})" \
    "[ -n \"\$xy\" ] && echo \$xy | awk '{ exit !(\$1 > 0 && \$1 < 80 && \$2 > 0 && \$2 < 60) }'"
check "the click reported where the vent went" "grep -q '^vent 0 .*moved to (' $T/out"

# the same script on a thermal scene: the temperature view with the glow
# (float images, bloom, tone map into the swapchain image) through the resizes
timeout 120 xvfb-run -a -s "-screen 0 1280x720x24" "$VIEW" "$S" --autotest 40 --validation --size 320x240 \
    --set effects.thermal=on --set lava.viscosity_model=exponential --set thermal.solidus_k=1305 >"$T/gout" 2>"$T/gerr"; rc=$?
gline=$(grep '^autotest: [0-9]* frames' "$T/gout" | tail -n 1)
check "thermal autotest (the glow) exits 0 with 0 validation messages" \
    "[ $rc -eq 0 ] && echo \"\$gline\" | grep -q ', 0 validation messages' && ! grep -qi 'validation:' $T/gerr"

# The sandbox, scripted (--script): lava flows east down the 8-degree plane
# (viscosity lowered so that it runs 20 m in 30 s); the script raises a 4 m
# wall across the whole slope at x = 28 m at t = 2 s, before the lava gets
# there, and dumps the thickness grid at t = 30 s. Beyond the wall and its
# falloff band (x >= 31 m) there must be no lava, where a control run
# without the wall has some. Then the saved state, loaded into a fresh
# viewer, dumps the same grid byte for byte.
SB="--set lava.viscosity_pas=100 --validation --size 320x240 --time-scale 30"
cat > "$T/wall.txt" <<'EOS'
# t action args: a wall from (28, 0.5) to (28, 59.5) m, 4 m high
2 wall 28 0.5 28 59.5 4
30 dump wall.asc
30 save wall.lfstate
30 quit
EOS
printf '30 dump control.asc\n30 quit\n' > "$T/control.txt"
printf '0 load wall.lfstate\n0 dump loaded.asc\n0 quit\n' > "$T/load.txt"
for run in wall control load; do
    (cd "$T" && timeout 120 xvfb-run -a -s "-screen 0 1280x720x24" "$VIEW" "$S" $SB --script "$run.txt" \
        >"$T/$run.out" 2>"$T/$run.err"); rc=$?
    sline=$(grep '^script: [0-9]* of' "$T/$run.out" | tail -n 1)
    check "script $run exits 0, every action run, 0 validation messages" \
        "[ $rc -eq 0 ] && echo \"\$sline\" | grep -q ', 0 validation messages' && ! grep -qi 'validation:' $T/$run.err &&
         echo \"\$sline\" | awk '{ exit !(\$2 == \$4) }'"
    [ $rc -eq 0 ] || { show stdout "$T/$run.out"; show stderr "$T/$run.err"; }
done
# lava volume (sum of thickness) in the columns at x >= 31 m (column 31 on, 1 m cells)
beyond() { awk 'NR > 6 { for (i = 32; i <= NF; i++) s += $i } END { printf "%.6f", s + 0 }' "$1" 2>/dev/null; }
upto() { awk 'NR > 6 { for (i = 1; i <= 31 && i <= NF; i++) s += $i } END { printf "%.6f", s + 0 }' "$1" 2>/dev/null; }
wb=$(beyond "$T/wall.asc"); cb=$(beyond "$T/control.asc"); wu=$(upto "$T/wall.asc")
check "the control run's lava passes x = 31 m (${cb:-none} m of thickness summed there)" \
    "awk -v c=\"\${cb:-0}\" 'BEGIN { exit !(c > 1) }'"
check "the wall holds it: none beyond x = 31 m (${wb:-none}), lava before the wall (${wu:-none})" \
    "[ -n \"\$wb\" ] && awk -v w=\"\$wb\" -v u=\"\${wu:-0}\" 'BEGIN { exit !(w == 0 && u > 1) }'"
check "the saved state loads into a fresh viewer: the same grid, byte for byte" \
    "[ -s $T/loaded.asc ] && cmp -s $T/wall.asc $T/loaded.asc"

# bad input: exit 1 and exactly one line on stderr naming the culprit
expect_error() {
    local name="$1" pattern="$2"
    shift 2
    "$@" >"$T/o" 2>"$T/e"; local r=$?
    if [ $r -eq 1 ] && [ "$(wc -l < "$T/e")" -eq 1 ] && grep -qF -- "$pattern" "$T/e"; then
        echo "ok: $name"
    else
        echo "FAILED: $name (exit $r, want 1 and one line containing '$pattern')"
        show stderr "$T/e"
        fail=1
    fi
}
expect_error "missing scene file" "$T/nope.ini" "$VIEW" "$T/nope.ini"
expect_error "unknown option" "--bogus" "$VIEW" "$S" --bogus
expect_error "bad --size" "--size" "$VIEW" "$S" --size 12
expect_error "bad --set key" "no_such_key" "$VIEW" "$S" --set lava.no_such_key=1
printf '1 wall 10 10 20 20 2\n2 wal 1 2 3 4 5\n' > "$T/bad1.txt"
expect_error "script: unknown action (file and line)" "bad1.txt:2: unknown action 'wal'" "$VIEW" "$S" --script "$T/bad1.txt"
printf '5 quit\n1 dump x.asc\n' > "$T/bad2.txt"
expect_error "script: times must not decrease" "bad2.txt:2: times must not decrease" "$VIEW" "$S" --script "$T/bad2.txt"
printf '# ok\n1 wall 10 10 200 20 2\n' > "$T/bad3.txt"
expect_error "script: a wall outside the terrain" "bad3.txt:2: wall: the ends must be inside" "$VIEW" "$S" --script "$T/bad3.txt"
printf '1 vent 0 10 x\n' > "$T/bad4.txt"
expect_error "script: not a number" "bad4.txt:1: vent: not a number: 'x'" "$VIEW" "$S" --script "$T/bad4.txt"
expect_error "script: missing file" "$T/nope.txt: cannot open" "$VIEW" "$S" --script "$T/nope.txt"
# a state that is not one, loaded by the script: one line naming the script's line, exit 1
echo "not a state" > "$T/junk.lfstate"
printf '0 load junk.lfstate\n1 quit\n' > "$T/bad5.txt"
(cd "$T" && SDL_VIDEODRIVER=x11 timeout 60 xvfb-run -a -s "-screen 0 1280x720x24" "$VIEW" "$S" --size 320x240 --script bad5.txt \
    >"$T/o5" 2>"$T/e5"); r=$?
check "script: a bad state is refused with one line naming the script line, exit 1" \
    "[ $r -eq 1 ] && [ \$(wc -l < $T/e5) -eq 1 ] && grep -q 'bad5.txt:1: junk.lfstate' $T/e5"
[ $r -eq 1 ] || show stderr "$T/e5"
expect_error "no display" "cannot open a window" env -u DISPLAY "$VIEW" "$S"
expect_error "no display, no driver chosen" "no display" env -u DISPLAY -u SDL_VIDEODRIVER "$VIEW" "$S"
checks_done
