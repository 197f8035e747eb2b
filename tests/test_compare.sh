#!/usr/bin/env bash
# lavaflow compare against hand-computed overlaps (docs/FORMATS.md, "compare"):
# A 4 cells, B 4 cells sharing 2 (one B cell NODATA): Jaccard 2/6, fitness 4/8;
# the same B at half the cell size gives the same; a B shifted 2 m east and
# reaching past A: 12 m2, 2 shared, Jaccard 2/14, fitness 4/16; a threshold
# that only one of A's values passes; NODATA not inundated at any threshold; bad input
# is one line and exit 1 or 2.
#   test_compare.sh LAVAFLOW
set -u
LAVAFLOW="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/checks.sh"
grid() { # file ncols nrows xll cell rows...
    local f="$1" nc="$2" nr="$3" x="$4" c="$5"
    shift 5
    printf 'ncols %s\nnrows %s\nxllcorner %s\nyllcorner 0\ncellsize %s\nNODATA_value -9999\n' "$nc" "$nr" "$x" "$c" >"$f"
    printf '%s\n' "$@" >>"$f"
}
grid "$T/a.asc" 4 3 0 1 "0 1 1 0" "0 2 1 0" "0 0 0 0"
grid "$T/b.asc" 4 3 0 1 "0 0 1 1" "0 0 1 1" "0 0 0 -9999"
grid "$T/b2.asc" 8 6 0 0.5 "0 0 0 0 1 1 1 1" "0 0 0 0 1 1 1 1" "0 0 0 0 1 1 1 1" "0 0 0 0 1 1 1 1" \
    "0 0 0 0 0 0 0 0" "0 0 0 0 0 0 -9999 -9999"
grid "$T/c.asc" 4 3 2 1 "1 1 1 1" "1 1 1 1" "1 1 1 1"
value() { sed -n "s/^$2: \([0-9.]*\).*/\1/p" "$1"; }
run() { "$LAVAFLOW" compare "$@" >"$T/out" 2>"$T/err"; }
run "$T/a.asc" "$T/b.asc"
check "A and B: Jaccard 1/3, fitness 1/2, 2 m2 shared" \
    "[ \"\$(value $T/out jaccard)\" = 0.333333 ] && [ \"\$(value $T/out fitness)\" = 0.500000 ] && grep -q '^both: 2 m2, A only: 2 m2, B only: 2 m2' $T/out"
run "$T/a.asc" "$T/b2.asc"
check "B at half the cell size: the same" "[ \"\$(value $T/out jaccard)\" = 0.333333 ] && [ \"\$(value $T/out fitness)\" = 0.500000 ]"
run "$T/a.asc" "$T/c.asc"
check "B shifted and past A's edge: 12 m2, Jaccard 1/7, fitness 1/4" \
    "grep -q '^B: .*12 m2 inundated' $T/out && [ \"\$(value $T/out jaccard)\" = 0.142857 ] && [ \"\$(value $T/out fitness)\" = 0.250000 ]"
run "$T/a.asc" "$T/b.asc" --threshold 1.5
check "--threshold 1.5: A's one cell above it, none of B's: Jaccard 0" \
    "grep -q '^A: .*: 1 m2 inundated' $T/out && grep -q '^B: .*: 0 m2 inundated' $T/out && [ \"\$(value $T/out jaccard)\" = 0.000000 ]"
run "$T/a.asc" "$T/b.asc" --threshold -10000
check "--threshold -10000: every cell but B's NODATA one: 12 and 11 m2, Jaccard 11/12" \
    "grep -q '^A: .*: 12 m2 inundated' $T/out && grep -q '^B: .*: 11 m2 inundated' $T/out && [ \"\$(value $T/out jaccard)\" = 0.916667 ]"
one_line() { [ "$(wc -l <"$T/err")" -eq 1 ] && [ ! -s "$T/out" ]; }
run "$T/a.asc"
check "one raster: usage error" "[ $? -eq 2 ] && one_line"
run "$T/a.asc" "$T/missing.asc"
check "a missing raster: one line naming it" "[ $? -eq 1 ] && one_line && grep -q missing.asc $T/err"
run "$T/a.asc" "$T/b.asc" --threshold x
check "a bad threshold: usage error" "[ $? -eq 2 ] && one_line"
checks_done
