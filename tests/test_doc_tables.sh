#!/bin/sh
# The generated tables in the docs match the CSV files they come from: runs
# tools/bench_tables.sh on a copy of docs/ and fails on any difference, so a
# table edited by hand, or a CSV updated without regenerating, is caught; so
# does the picture docs/bench/error_vs_cost.svg.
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
if ! cmp -s "$root/docs/bench/error_vs_cost.svg" "$work/docs/bench/error_vs_cost.svg"; then
    echo "test_doc_tables: docs/bench/error_vs_cost.svg differs from what tools/bench_svg.sh draws from docs/bench/bench.csv"
    status=1
fi
[ "$status" -eq 0 ] && echo "test_doc_tables: every generated table matches its CSV"
exit "$status"
