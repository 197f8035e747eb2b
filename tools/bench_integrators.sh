#!/bin/sh
# The explicit-against-implicit comparison (docs/BENCHMARKS.md, "Explicit
# against implicit"), in one sitting: the bench's constant-flux,
# constant-volume and pond cases (green, 1 m spacing, cfl 0.25, no heat) and
# the default scene, each with the three integrators. Writes
# OUT/integrators.csv, one row per run:
#
#   case,particles,sim_s,integrator,steps,implicit_steps,iterations,wall_s,cpu_s
#
# iterations: the implicit solver's iterations in all; cpu_s: user + system
# CPU seconds of the run's process, every thread (the bench's own count for
# its points, the shell's `times` for the default scene). tools/bench_tables.sh
# draws the table `integrators` from it (copy it to docs/bench/ first).
#
# Usage: tools/bench_integrators.sh [OUT]   (OUT defaults to out/integrators)
# Needs a build in build/ (tools/setup.sh). POSIX sh and awk only.
set -eu
cd "$(dirname "$0")/.."
out=${1:-out/integrators}
for exe in build/tools/lavaflow build/tools/lavaflow-bench; do
    [ -x "$exe" ] || { echo "bench_integrators: no $exe: build first (tools/setup.sh)" >&2; exit 1; }
done
mkdir -p "$out"
csv=$out/integrators.csv
tmp=$csv.tmp
trap 'rm -f "$tmp" "$tmp.times" "$tmp.c0" "$tmp.c1"' EXIT INT TERM

points=
for c in flux volume pond; do
    for i in explicit implicit auto; do
        points="$points --point $c,green,$i,1"
    done
done
# shellcheck disable=SC2086 # the points are words on purpose
build/tools/lavaflow-bench --no-stability --no-profile $points --out "$out/bench" > "$out/bench.log"
echo "case,particles,sim_s,integrator,steps,implicit_steps,iterations,wall_s,cpu_s" > "$tmp"
awk -F, '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    {
        printf "%s,%s,%s,%s,%s,%s,%.0f,%s,%s\n", $c["case"], $c["particles"], $c["sim_s"], $c["integrator"], $c["steps"],
               $c["implicit_steps"], $c["solver_iters"] * $c["steps"], $c["wall_s"], $c["cpu_s"]
    }' "$out/bench/bench.csv" >> "$tmp"

# the children's user and system seconds so far, from the shell's `times`
# (run in this shell: in a command substitution it would count the subshell's)
children_cpu() {
    times > "$tmp.times"
    awk 'NR == 2 {
        s = 0
        for (f = 1; f <= 2; f++) { split($f, a, "m"); sub("s", "", a[2]); s += 60 * a[1] + a[2] }
        printf "%.2f", s
    }' "$tmp.times"
}

for i in explicit implicit auto; do
    children_cpu > "$tmp.c0"
    build/tools/lavaflow run assets/default.ini --set numerics.integrator=$i --out "$out/default_$i" --quiet
    children_cpu > "$tmp.c1"
    c0=$(cat "$tmp.c0") c1=$(cat "$tmp.c1")
    awk -F, -v i=$i -v cpu="$(awk -v a="$c0" -v b="$c1" 'BEGIN { printf "%.2f", b - a }')" '
        NR == 1 { for (k = 1; k <= NF; k++) c[$k] = k; next }
        { last = $0 }
        END {
            n = split(last, f, ",")
            printf "default,%s,%s,%s,%s,%s,%s,%s,%s\n", f[c["particles"]], f[c["t_s"]], i, f[c["steps"]],
                   f[c["implicit_steps"]], f[c["implicit_iterations"]], f[c["wall_s"]], cpu
        }' "$out/default_$i/stats.csv" >> "$tmp"
done
mv "$tmp" "$csv"
echo "bench_integrators: wrote $csv"
