#!/usr/bin/env bash
# Members per minute of lavaflow ensemble, one member at a time against
# several at once: the V-channel ensemble of tests/test_ensemble.sh (20
# members, or LAVAFLOW_BENCH_MEMBERS) run with each set of options in turn,
# ROUNDS rounds interleaved (so a change in the machine's load hits every
# set alike), then the median rate
# of each set (from its last progress line: members run / wall time of the
# members, context creation included) and its ratio to the first set's.
# Also checks that every set gave byte-identical maps.
#   tools/bench_ensemble.sh [LAVAFLOW] [ROUNDS]     (defaults build/tools/lavaflow, 3)
#   LAVAFLOW_BENCH_SETS='--concurrent 1;--concurrent 4'   the sets, ';'-separated
#   LAVAFLOW_BENCH_MEMBERS=N                                members (default 20)
set -euo pipefail
LAVAFLOW=${1:-build/tools/lavaflow}
ROUNDS=${2:-3}
IFS=';' read -r -a sets <<<"${LAVAFLOW_BENCH_SETS:---concurrent 1;--concurrent 2;--concurrent 4;--concurrent 8;--jobs 2;--jobs 2 --concurrent 4}"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cp "$(dirname "$0")/../tests/data/channel.asc" "$T/channel.asc"
sed -e "s/^members = 20/members = ${LAVAFLOW_BENCH_MEMBERS:-20}/" "$(dirname "$0")/../tests/data/channel_ensemble.ini" >"$T/ens.ini"
for r in $(seq "$ROUNDS"); do
    for i in "${!sets[@]}"; do
        rm -rf "$T/out"
        # shellcheck disable=SC2086
        "$LAVAFLOW" ensemble "$T/ens.ini" --out "$T/out" ${sets[$i]} 2>"$T/err"
        rate=$(grep -o '[0-9.]* members/min' "$T/err" | tail -n 1 | cut -d' ' -f1)
        echo "$rate" >>"$T/rates.$i"
        if [ "$r" = 1 ]; then
            cp "$T/out/probability.asc" "$T/p.$i"
            cmp -s "$T/p.0" "$T/p.$i" || { echo "bench_ensemble: '${sets[$i]}' gave other maps" >&2; exit 1; }
        fi
        echo "round $r: ${sets[$i]}: $rate members/min" >&2
    done
done
med0=
printf '| options | members/min (median of %s) | ratio |\n|---|---|---|\n' "$ROUNDS"
for i in "${!sets[@]}"; do
    med=$(sort -g "$T/rates.$i" | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}')
    [ -z "$med0" ] && med0=$med
    awk -v o="${sets[$i]}" -v m="$med" -v m0="$med0" 'BEGIN {printf "| `%s` | %s | %.2f |\n", o, m, m / m0}' </dev/null
done
