#!/bin/sh
# The tables of the docs say what their sources say.
#
# 1. The generated tables match the CSV files they come from: runs
#    tools/bench_tables.sh on a copy of docs/ and fails on any difference, so a
#    table edited by hand, or a CSV updated without regenerating, is caught; so
#    are the pictures docs/bench/error_vs_cost.svg and error_vs_cost_full.svg.
# 2. docs/ARCHITECTURE.md's pass table (the table under "A step, on the GPU"
#    whose header starts "| pass |") names exactly the passes of
#    src/sim/passes.def: every row of passes.def (a line starting
#    "LF_PASS(ID, name,", as shaders/meson.build reads them) appears as a
#    `name` in the table's first column, and the table names no pass that is
#    not a row.
#
#   usage: test_doc_tables.sh SOURCE_ROOT
set -eu
root=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/doc_tables.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM
mkdir -p "$work/tools" "$work/docs"
cp "$root/tools/bench_tables.sh" "$root/tools/bench_svg.sh" "$work/tools/"
cp -R "$root/docs/." "$work/docs/"
sh "$work/tools/bench_tables.sh"
status=0
for f in "$root/docs/"*.md; do
    if ! cmp -s "$f" "$work/docs/$(basename "$f")"; then
        echo "test_doc_tables: docs/$(basename "$f") differs from what tools/bench_tables.sh generates:"
        diff -u "$f" "$work/docs/$(basename "$f")" | head -40
        status=1
    fi
done
for svg in error_vs_cost:bench error_vs_cost_full:bench_full; do
    pic=${svg%%:*} csv=${svg#*:}
    if [ -f "$root/docs/bench/$csv.csv" ] && ! cmp -s "$root/docs/bench/$pic.svg" "$work/docs/bench/$pic.svg"; then
        echo "test_doc_tables: docs/bench/$pic.svg differs from what tools/bench_svg.sh draws from docs/bench/$csv.csv"
        status=1
    fi
done
[ "$status" -eq 0 ] && echo "test_doc_tables: every generated table matches its CSV"

# The pass table against passes.def, both ways.
sed -n 's/^LF_PASS([A-Z0-9_]*, *\([a-z0-9_]*\),.*/\1/p' "$root/src/sim/passes.def" | sort > "$work/rows"
awk '
    /^## / { in_step = ($0 == "## A step, on the GPU") }
    in_step && /^\| pass \|/ { table = 1; next }
    table && !/^\|/ { exit }
    table && !/^\|---/ {
        split($0, col, "|"); s = col[2]
        while (match(s, /`[a-z0-9_]+`/)) { print substr(s, RSTART + 1, RLENGTH - 2); s = substr(s, RSTART + RLENGTH) }
    }' "$root/docs/ARCHITECTURE.md" | sort > "$work/table"
if [ ! -s "$work/rows" ] || [ ! -s "$work/table" ]; then
    echo "test_doc_tables: found no passes in src/sim/passes.def or no pass table in docs/ARCHITECTURE.md"
    status=1
else
    missing=$(comm -23 "$work/rows" "$work/table")
    extra=$(comm -13 "$work/rows" "$work/table")
    dup=$(uniq -d "$work/table")
    for p in $missing; do echo "test_doc_tables: pass $p is a row of src/sim/passes.def but not in docs/ARCHITECTURE.md's pass table"; status=1; done
    for p in $extra; do echo "test_doc_tables: docs/ARCHITECTURE.md's pass table names $p, which is not a row of src/sim/passes.def"; status=1; done
    for p in $dup; do echo "test_doc_tables: docs/ARCHITECTURE.md's pass table names $p twice"; status=1; done
    [ -z "$missing$extra$dup" ] && echo "test_doc_tables: the pass table names the $(wc -l < "$work/rows" | tr -d ' ') rows of src/sim/passes.def"
fi
exit "$status"
