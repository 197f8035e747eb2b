#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time from the seed corpus.
#   run_fuzz.sh FUZZER SEED_DIR WORK_DIR [DICT]
# New inputs go to WORK_DIR/corpus (never into the source tree); a crash, leak,
# UB report or timeout leaves its input in WORK_DIR/ and fails the test.
# LAVAFLOW_FUZZ_SECONDS sets the time per target (default 20).
set -u
FUZZER="$1" SEEDS="$2" WORK="$3" DICT="${4:-}"
SECS="${LAVAFLOW_FUZZ_SECONDS:-20}"
name=$(basename "$FUZZER")
case "$SECS" in
'' | *[!0-9]* | 0) echo "$name: LAVAFLOW_FUZZ_SECONDS must be a positive whole number"; exit 1 ;;
esac
n_seeds=$(find "$SEEDS" -type f | wc -l)
if [ "$n_seeds" -eq 0 ]; then
    echo "$name: no seed inputs in $SEEDS"
    exit 1
fi
mkdir -p "$WORK/corpus"
rm -f "$WORK"/crash-* "$WORK"/leak-* "$WORK"/timeout-* "$WORK"/oom-* "$WORK"/slow-unit-*
# -rss_limit_mb: the loaders may allocate a full 16384 x 16384 grid (1 GiB)
# before they see the data is short; more than that is a finding.
args=(-max_total_time="$SECS" -timeout=10 -rss_limit_mb=3072 -malloc_limit_mb=2100
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$WORK/")
[ -n "$DICT" ] && args+=(-dict="$DICT")
# Every seed must load cleanly first (libFuzzer runs them before mutating).
ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}" \
UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}" \
    "$FUZZER" "${args[@]}" "$WORK/corpus" "$SEEDS" >"$WORK/log.txt" 2>&1
rc=$?
runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$WORK/log.txt" | tail -1)
cov=$(grep -o 'cov: [0-9]*' "$WORK/log.txt" | tail -1)
echo "$name: ${SECS}s, ${runs:-0} inputs run, $cov, $n_seeds seeds, corpus $(ls "$WORK/corpus" | wc -l), exit $rc"
if [ "$rc" -ne 0 ] || [ "${runs:-0}" -lt "$n_seeds" ]; then
    tail -n 60 "$WORK/log.txt"
    ls "$WORK"/crash-* "$WORK"/leak-* "$WORK"/timeout-* "$WORK"/oom-* 2>/dev/null
    exit 1
fi
