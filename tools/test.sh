#!/usr/bin/env bash
# The test command: set up, build, run every test suite (unit, gpu,
# validation) on the available Vulkan device (lavapipe on CI) with the
# validation layers on, and print "N passed, N failed".
set -uo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh || { echo "0 passed, 1 failed"; exit 1; }
meson test -C build --print-errorlogs --num-processes 2 "$@" | tee build/test-summary.txt
rc=${PIPESTATUS[0]}
ok=$(sed -n 's/^Ok: *\([0-9]*\).*/\1/p' build/test-summary.txt | tail -1)
fail=$(sed -n 's/^Fail: *\([0-9]*\).*/\1/p' build/test-summary.txt | tail -1)
to=$(sed -n 's/^Timeout: *\([0-9]*\).*/\1/p' build/test-summary.txt | tail -1)
skip=$(sed -n 's/^Skipped: *\([0-9]*\).*/\1/p' build/test-summary.txt | tail -1)
fail=$(( ${fail:-0} + ${to:-0} ))
[ "${ok:-0}" -eq 0 ] && [ "$rc" -eq 0 ] && { echo "0 passed, 1 failed (no test ran)"; exit 1; }
echo "${ok:-0} passed, ${fail} failed, ${skip:-0} skipped"
[ "$rc" -eq 0 ] && [ "$fail" -eq 0 ]
