#!/usr/bin/env bash
# End-to-end checks of the headless CLI (CLI_CONTRACT.md): two identical runs
# write byte-identical outputs, stats.csv balances (emitted = lava + outflow),
# and bad input gives one line on stderr, a non-zero exit and no debris.
set -u
LAVAFLOW="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAILED: $1"; fail=1; fi; }

cat > "$T/s.ini" <<'INI'
[terrain]
source = plane
size_m = 80 60
cell_m = 1.0
slope_deg = 8
[vent]
x_m = 15
y_m = 30
radius_m = 3
rate_m3s = 2
[lava]
viscosity_pas = 3000
[run]
end_s = 60
output_times_s = 20, 60
INI
export LAVAFLOW_VALIDATION=1
"$LAVAFLOW" run "$T/s.ini" --out "$T/a" --quiet 2>"$T/a.err"; rc1=$?
"$LAVAFLOW" run "$T/s.ini" --out "$T/b" --quiet 2>"$T/b.err"; rc2=$?
check "runs succeed" "[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ]"
check "no validation messages" "! grep -qi validation $T/a.err"
for f in thickness_20.asc thickness_60.asc particles_20.csv particles_60.csv; do
    check "$f byte-identical across runs" "cmp -s $T/a/$f $T/b/$f"
done
check "particles were simulated" "[ \$(wc -l < $T/a/particles_60.csv) -gt 100 ]"
# the ledger: emitted = lava + solidified + outflow to 1e-4, and lava equals the particle sum
check "stats.csv balances" "awk -F, 'NR>1 { if ((\$5 - \$4 - \$6 - \$7) > 1e-4 * \$5 || (\$4 + \$6 + \$7 - \$5) > 1e-4 * \$5 || \$5 <= 0) bad=1 } END { exit bad }' $T/a/stats.csv"
check "lava_m3 equals the particle volumes" "[ \"\$(awk -F, 'NR>1 {s+=\$3} END {printf \"%.0f\", s}' $T/a/particles_60.csv)\" = \"\$(awk -F, 'END {printf \"%.0f\", \$4}' $T/a/stats.csv)\" ]"

# bad input: one line, non-zero, nothing left in the output folder
printf '[lava]\nviscosity_pas = abc\n' > "$T/bad.ini"
"$LAVAFLOW" run "$T/bad.ini" --out "$T/c" 2>"$T/c.err"; rc=$?
check "bad number exits non-zero" "[ $rc -ne 0 ]"
check "bad number: one line naming file, line and key" "[ \$(wc -l < $T/c.err) -eq 1 ] && grep -q 'bad.ini:2' $T/c.err && grep -q viscosity_pas $T/c.err"
check "bad number: no output left" "[ ! -e $T/c ] || [ -z \"\$(ls -A $T/c)\" ]"
printf '[lava]\nno_such_key = 1\n' > "$T/bad2.ini"
"$LAVAFLOW" run "$T/bad2.ini" --out "$T/d" 2>"$T/d.err"; rc=$?
check "unknown key rejected with its name" "[ $rc -ne 0 ] && grep -q no_such_key $T/d.err"
"$LAVAFLOW" run "$T/missing.ini" --out "$T/e" 2>"$T/e.err"; rc=$?
check "missing scene file rejected" "[ $rc -ne 0 ] && [ \$(wc -l < $T/e.err) -eq 1 ]"
exit $fail
