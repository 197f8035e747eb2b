#!/bin/sh
# lavaflow-bench end to end on four cheap points at 2 m spacing: the
# constant-volume case, explicit and implicit; the pond, implicit; the
# thermal slab, explicit. The CSV carries the columns the docs' tables read;
# each volume row's front error is within 5 % of Huppert's closed form (RMS
# over 50 ... 500 s), the pond's mean level within 10 % of the depth of the
# level its volume implies (RMS over 100 ... 600 s), the slab's interior
# temperature within 1 % of the radiative closed form (RMS over
# 600 ... 6000 s); the implicit rows record solver iterations and the
# explicit ones none, the picture has a panel per case, and a malformed
# --point is refused in one line with exit status 2. About 30 s on lavapipe.
#
#   usage: test_bench.sh LAVAFLOW_BENCH
set -eu
bench=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/test_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM
"$bench" --point volume,local,explicit,2 --point volume,local,implicit,2 --point pond,local,implicit,2 \
         --point thermal,local,explicit,2 --no-stability --out "$work/out" > "$work/log"
csv=$work/out/bench.csv
for col in case model integrator spacing_m kernel_factor cfl dt_s particles steps sim_s gpu_ms_per_sim_s wall_s \
           front_err_rel thickness_err_rel solver_iters front_err_peer_rel; do
    head -1 "$csv" | tr ',' '\n' | grep -qx "$col" || { echo "test_bench: bench.csv has no column $col"; exit 1; }
done
awk -F, '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    {
        rows++; seen[$c["case"]]++
        bound = $c["case"] == "pond" ? 0.10 : $c["case"] == "thermal" ? 0.01 : 0.05
        if (!($c["front_err_rel"] + 0 >= 0 && $c["front_err_rel"] + 0 < bound) || $c["front_err_rel"] !~ /^[0-9.eE+-]+$/) {
            print "test_bench: " $c["case"] " " $c["integrator"] " error " $c["front_err_rel"] " is not within " 100 * bound " %"; bad = 1
        }
        if ($c["steps"] + 0 < 10 || $c["particles"] + 0 < 30) { print "test_bench: " $c["integrator"] ": nothing ran"; bad = 1 }
        if ($c["integrator"] == "implicit" && !($c["solver_iters"] + 0 > 0)) { print "test_bench: implicit row without solver iterations"; bad = 1 }
        if ($c["integrator"] == "explicit" && $c["solver_iters"] + 0 != 0) { print "test_bench: explicit row with solver iterations"; bad = 1 }
    }
    END {
        if (rows != 4 || seen["volume"] != 2 || seen["pond"] != 1 || seen["thermal"] != 1) {
            print "test_bench: expected 2 volume rows, a pond row and a thermal row, got " rows " rows"; bad = 1
        }
        exit bad
    }' "$csv"
for panel in volume pond thermal; do
    grep -q "font-weight=\"bold\">$panel<" "$work/out/error_vs_cost.svg" || { echo "test_bench: the picture has no $panel panel"; exit 1; }
done
tail -1 "$work/out/error_vs_cost.svg" | grep -q '</svg>' || { echo "test_bench: no picture"; exit 1; }
grep -q '<circle' "$work/out/error_vs_cost.svg" && grep -q '<rect x=' "$work/out/error_vs_cost.svg" ||
    { echo "test_bench: the picture lacks the explicit or the implicit point"; exit 1; }
status=0
"$bench" --point volume,local,sideways,2 > "$work/bad.out" 2> "$work/bad.err" || status=$?
[ "$status" -eq 2 ] && [ "$(wc -l < "$work/bad.err")" -eq 1 ] && grep -q -- '--point' "$work/bad.err" ||
    { echo "test_bench: a malformed --point gave status $status and: $(cat "$work/bad.err")"; exit 1; }
echo "test_bench: the four points within their closed forms' bounds; CSV columns, picture and the bad --point refusal as expected"
