#!/usr/bin/env bash
# The SDL2 viewer under Xvfb: a scripted --autotest run resizes the
# window twice, minimises and restores it, clicks the centre (moving the vent),
# toggles every view, pause and step, and must exit 0 with the swapchain
# recreated at least twice, the vent inside the terrain and no validation
# messages. Bad input gives one line on stderr and exit status 1.
#   test_view.sh LAVAFLOW_VIEW
set -u
VIEW="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAILED: $1"; fail=1; fi; }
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
expect_error "no display" "cannot open a window" env -u DISPLAY "$VIEW" "$S"
expect_error "no display, no driver chosen" "no display" env -u DISPLAY -u SDL_VIDEODRIVER "$VIEW" "$S"
exit $fail
