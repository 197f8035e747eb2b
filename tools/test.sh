#!/usr/bin/env bash
# The test command: set up, build, run every test suite (unit, gpu,
# validation) on the available Vulkan device (lavapipe on CI) with the
# validation layers on; then build ./build-san (clang, AddressSanitizer +
# UndefinedBehaviorSanitizer, libFuzzer) and run the 'unit' suite (io and
# bad_input among it), the 'san' suite (the ensemble and GeoTIFF CLI tests)
# and the bounded fuzz runs (suite 'fuzz', LAVAFLOW_FUZZ_SECONDS each,
# default 20) there. Prints "N passed, N failed, N skipped" over both builds.
#   tools/test.sh [MESON TEST ARGS]   the arguments go to the ./build run only
#   LAVAFLOW_SANITIZE=0               skips the build-san part
set -uo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh || { echo "0 passed, 1 failed"; exit 1; }

ok=0 fail=0 skip=0 rc_all=0
# Adds the counts of a meson test summary to the totals.
tally() {
    local f="$1" n
    for n in Ok Fail Timeout Skipped; do
        local v
        v=$(sed -n "s/^$n: *\([0-9]*\).*/\1/p" "$f" | tail -1)
        case $n in
        Ok) ok=$((ok + ${v:-0})) ;;
        Fail | Timeout) fail=$((fail + ${v:-0})) ;;
        Skipped) skip=$((skip + ${v:-0})) ;;
        esac
    done
}

meson test -C build --print-errorlogs --num-processes 2 "$@" | tee build/test-summary.txt
rc=${PIPESTATUS[0]}
[ "$rc" -eq 0 ] || rc_all=1
before=$ok
tally build/test-summary.txt
[ $((ok - before)) -eq 0 ] && { echo "build: no test ran"; fail=$((fail + 1)); rc_all=1; }

if [ "${LAVAFLOW_SANITIZE:-1}" != 0 ]; then
    t0=$(date +%s)
    # -fno-sanitize-recover: any UB report fails the test. The UBSan ignore list
    # goes in by absolute path, so a build-san made in another checkout, or with
    # other options, is made again.
    san_opts=(--buildtype=debugoptimized -Db_sanitize=address,undefined -Db_lundef=false
              -Dfuzz=true -Dviewer=disabled
              "-Dc_args=-fno-sanitize-recover=all -fno-omit-frame-pointer -fsanitize-ignorelist=$PWD/tests/fuzz/ubsan-stb.ignore")
    [ "$(cat build-san/setup-options 2>/dev/null)" = "${san_opts[*]}" ] || rm -rf build-san
    if [ ! -f build-san/build.ninja ]; then
        CC=clang-14 meson setup build-san "${san_opts[@]}" >build/build-san.log 2>&1 &&
            echo "${san_opts[*]}" >build-san/setup-options ||
            { cat build/build-san.log; rm -rf build-san; }
    fi
    if [ -f build-san/build.ninja ] && ninja -C build-san >build/build-san.log 2>&1; then
        echo "build-san (clang-14, ASan + UBSan + libFuzzer): built in $(($(date +%s) - t0)) s"
        export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1}"
        export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
        t0=$(date +%s)
        meson test -C build-san --no-rebuild --print-errorlogs --num-processes 2 --timeout-multiplier 3 \
            --suite unit --suite fuzz --suite san \
            | tee build-san/test-summary.txt
        [ "${PIPESTATUS[0]}" -eq 0 ] || rc_all=1
        grep -h '^fuzz_[a-z]*: .* inputs run' build-san/meson-logs/testlog.txt
        echo "build-san: unit, san and fuzz suites ran in $(($(date +%s) - t0)) s"
        before=$ok
        tally build-san/test-summary.txt
        [ $((ok - before)) -eq 0 ] && { echo "build-san: no test ran"; fail=$((fail + 1)); rc_all=1; }
    else
        tail -n 40 build/build-san.log
        echo "build-san: the sanitizer build failed"
        fail=$((fail + 1))
        rc_all=1
    fi
fi

echo "${ok} passed, ${fail} failed, ${skip} skipped"
[ "$rc_all" -eq 0 ] && [ "$fail" -eq 0 ]
