#!/bin/sh
# Regenerates the result tables of the docs from the CSV files the tools
# write, so no number in them is copied by hand. Each table lives between a
# pair of marker comments in its document:
#
#   <!-- table:NAME begin -->
#   ... (rewritten by this script) ...
#   <!-- table:NAME end -->
#
# Tables and their sources (CSV_DIR defaults to docs/bench):
#
#   default-scene   docs/BENCHMARKS.md  CSV_DIR/default_stats.csv
#                   (out/default/stats.csv of tools/run_default.sh)
#   validation-worst
#                   docs/BENCHMARKS.md  CSV_DIR/validation.csv
#                   (LAVAFLOW_VALIDATION_CSV=FILE meson test --suite validation)
#   scaling         docs/BENCHMARKS.md  CSV_DIR/scaling.csv
#                   (lavaflow-bench --scaling --out DIR)
#   bench-order, bench-target
#                   docs/BENCHMARKS.md  CSV_DIR/bench.csv      (lavaflow-bench --quick --out DIR)
#                   and docs/bench/error_vs_cost.svg, drawn by tools/bench_svg.sh
#   (the full sweep) docs/bench/error_vs_cost_full.svg, drawn by tools/bench_svg.sh
#                   from CSV_DIR/bench_full.csv (lavaflow-bench --out DIR, its bench.csv)
#   stability-map   docs/BENCHMARKS.md  CSV_DIR/stability.csv  (lavaflow-bench --out DIR)
#   integrators     docs/BENCHMARKS.md  CSV_DIR/integrators.csv (tools/bench_integrators.sh)
#   stability-suite docs/STABILITY.md   CSV_DIR/stability_suite.csv
#                   (LAVAFLOW_STABILITY_CSV=FILE meson test --suite stability)
#
# The test suites' runs append to their CSV in parallel, so it may repeat its
# header line; remove the file before a run.
#
# Usage: tools/bench_tables.sh [CSV_DIR]
# A table whose CSV is missing or empty is left as it is. POSIX sh and awk only.
set -eu
cd "$(dirname "$0")/.."
csv_dir=${1:-docs/bench}
tmp=${TMPDIR:-/tmp}/bench_tables.$$
trap 'rm -f "$tmp" "$tmp.md"' EXIT INT TERM

# splice DOC NAME: replace the lines between NAME's markers in DOC with $tmp.
splice() {
    awk -v name="$2" -v body="$tmp" '
        $0 == "<!-- table:" name " begin -->" {
            print; while ((getline line < body) > 0) print line; skip = 1; found = 1; next
        }
        $0 == "<!-- table:" name " end -->" { skip = 0; ended = 1 }
        !skip { print }
        END {
            if (!found || !ended) {
                printf "bench_tables: %s: no <!-- table:%s begin/end --> markers\n", FILENAME, name > "/dev/stderr"
                exit 1
            }
        }' "$1" > "$tmp.md"
    cat "$tmp.md" > "$1"
}

# has_rows CSV: the file exists and holds a line that is not its header.
has_rows() {
    [ -f "$1" ] && awk 'NR == 1 { h = $0; next } $0 != h { found = 1; exit } END { exit !found }' "$1"
}

# The default scene's ledger and wall clock at each output time.
if has_rows "$csv_dir/default_stats.csv"; then
    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        NR == 2 {
            print "| t (s) | steps | particles | lava (m³) | solidified (m³) | outflow (m³) | simulation wall (s) |"
            print "|---|---|---|---|---|---|---|"
        }
        {
            printf "| %g | %s | %s | %.0f | %.0f | %.0f | %.2f |\n", $c["t_s"], $c["steps"], $c["particles"],
                   $c["lava_m3"], $c["solidified_m3"], $c["outflow_m3"], $c["wall_s"]
        }' "$csv_dir/default_stats.csv" > "$tmp"
    splice docs/BENCHMARKS.md default-scene
fi

# The validation suite: each case's worst error over its times (the bowl's:
# its level less the volume-implied one, over the depth) with the steps to its
# last time, per model and integrator (columns local, green, then the
# implicit ones where the CSV has them). The awk also formats the per-time
# tables flux, volume, sheet and slope (validation NAME); BENCHMARKS.md keeps
# only the summary, the CSV every time.
validation() {
    awk -F, -v which="$1" '
        function pct(e,  s) { s = sprintf("%.2f %%", 100 * e); sub(/^-/, "−", s); return s }
        $1 == "case" { for (i = 1; i <= NF; i++) c[$i] = i; next }
        {
            cs = $c["case"]; m = $c["model"]; t = $c["t_s"]
            if ($c["integrator"] == "implicit") { m = m " implicit"; imp = 1 }
            k = cs SUBSEP m SUBSEP t
            if (!((cs, t) in seen)) { seen[cs, t] = 1; nt[cs]++; ts[cs, nt[cs]] = t }
            err[k] = $c["error_rel"]; val[k] = $c["value"]; steps[k] = $c["steps"]
            e = err[k] < 0 ? -err[k] : err[k]
            if (!((cs, m) in worst) || e > worst[cs, m]) worst[cs, m] = e
        }
        function cell(k) { return (k in err) ? pct(err[k]) : "—" }
        function st(k) { return (k in steps) ? steps[k] : "—" }
        function head(first, nfirst,  q, s, d) {
            s = "| " first; d = nfirst == 2 ? "|---|---" : "|---"
            for (q = 1; q <= ncol; q++) { s = s " | " col[q]; d = d "|---" }
            print s " |"; print d "|"
        }
        END {
            ncol = split(imp ? "local,green,local implicit,green implicit" : "local,green", col, ",")
            if (which == "flux") {
                head("t (s)")
                for (r = 1; r <= nt["flux"]; r++) {
                    t = ts["flux", r]; s = "| " t
                    for (q = 1; q <= ncol; q++) s = s " | " cell("flux" SUBSEP col[q] SUBSEP t)
                    print s " |"
                }
                s = "| steps to " t " s"
                for (q = 1; q <= ncol; q++) s = s " | " st("flux" SUBSEP col[q] SUBSEP t)
                print s " |"
            } else if (which == "volume" || which == "slope") {
                head("case | t (s)", 2)
                n = which == "slope" ? split("slope_length slope_width", cases, " ") : split("volume planar", cases, " ")
                for (p = 1; p <= n; p++) {
                    cs = cases[p]
                    for (r = 1; r <= nt[cs]; r++) {
                        t = ts[cs, r]; s = "| " cs " | " t
                        for (q = 1; q <= ncol; q++) s = s " | " cell(cs SUBSEP col[q] SUBSEP t) " (" st(cs SUBSEP col[q] SUBSEP t) ")"
                        print s " |"
                    }
                }
            } else if (which == "sheet") {
                head("t (s)")
                for (r = 1; r <= nt["sheet"]; r++) {
                    t = ts["sheet", r]; s = "| " t
                    for (q = 1; q <= ncol; q++) {
                        k = "sheet" SUBSEP col[q] SUBSEP t
                        s = s " | " ((k in val) ? sprintf("%.4f", val[k]) : "—")
                    }
                    print s " |"
                }
                s = "| worst error"
                for (q = 1; q <= ncol; q++) s = s " | " ((("sheet", col[q]) in worst) ? pct(worst["sheet", col[q]]) : "—")
                print s " |"
            } else {
                head("case | to (s)", 2)
                n = split("flux volume planar sheet slope_length slope_width bowl", cases, " ")
                for (p = 1; p <= n; p++)
                    if (nt[cases[p]]) {
                        cs = cases[p]; t = ts[cs, nt[cs]]; s = "| " cs " | " t
                        for (q = 1; q <= ncol; q++)
                            s = s " | " (((cs, col[q]) in worst) ? pct(worst[cs, col[q]]) " (" st(cs SUBSEP col[q] SUBSEP t) ")" : "—")
                        print s " |"
                    }
            }
        }' "$csv_dir/validation.csv" > "$tmp"
    splice docs/BENCHMARKS.md "validation-$1"
}
if has_rows "$csv_dir/validation.csv"; then
    validation worst
fi

# Throughput against the particle count, as lavaflow-bench --scaling prints it.
if has_rows "$csv_dir/scaling.csv"; then
    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        NR == 2 {
            print "| particles | steps/s | particle-steps/s | ms/step (wall) | GPU ms/step | sort | thickness+gradient | velocity | CPU reference ms/step | GPU speed-up |"
            print "|---|---|---|---|---|---|---|---|---|---|"
        }
        {
            ms = $c["ms_per_step_wall"]
            printf "| %s | %.1f | %.3g | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.2fx |\n", $c["particles"], 1e3 / ms,
                   $c["particles"] * 1e3 / ms, ms, $c["gpu_ms_per_step"], $c["sort_ms"], $c["thickness_gradient_ms"],
                   $c["velocity_ms"], $c["cpu_ref_ms_per_step"], $c["speedup"]
        }' "$csv_dir/scaling.csv" > "$tmp"
    splice docs/BENCHMARKS.md scaling
fi

# The error-against-cost sweep (lavaflow-bench --out DIR): the observed order
# per case, model and integrator (the least-squares slope of log front error
# against log spacing at kernel factor 2, cfl 0.25); the cheapest measured
# point under each target error, one row per setting with the targets it is
# the cheapest for; and the picture, drawn by tools/bench_svg.sh. Every point
# stays in the CSV itself (docs/bench/bench.csv, bench_full.csv).
# bench_section CSV: the tables bench-order and bench-target from the quick
# sweep's CSV; the full sweep is summarised in prose and kept as its CSV and
# picture.
bench_section() {
    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["kernel_factor"] == 2 && $c["cfl"] == 0.25 && $c["dt_s"] + 0 == 0 && $c["front_err_rel"] + 0 > 0 {
            k = $c["case"] SUBSEP $c["model"] SUBSEP $c["integrator"]
            if (!(k in cnt)) { keys[++nk] = k; kc[nk] = $c["case"]; km[nk] = $c["model"]; ki[nk] = $c["integrator"] }
            x = log($c["spacing_m"]); y = log($c["front_err_rel"]); s = $c["spacing_m"] + 0
            cnt[k]++; sx[k] += x; sy[k] += y; sxx[k] += x * x; sxy[k] += x * y
            if (!(k in s0) || s > s0[k]) { s0[k] = s; e0[k] = $c["front_err_rel"] }
            if (!(k in s1) || s < s1[k]) { s1[k] = s; e1[k] = $c["front_err_rel"] }
            tv = $c["thickness_err_rel"] ~ /^[-+0-9.eE]+$/ ? sprintf("%.1f", 100 * $c["thickness_err_rel"]) : "—"
            th[k] = th[k] (th[k] == "" ? "" : ", ") tv
            sps[k] = sps[k] (sps[k] == "" ? "" : ", ") $c["spacing_m"]
            fes[k] = fes[k] (fes[k] == "" ? "" : ", ") sprintf("%.2f", 100 * $c["front_err_rel"])
        }
        END {
            print "| case | model | integrator | spacings (m) | front err (%) | thickness err (%) | coarsest / finest front err | observed order |"
            print "|---|---|---|---|---|---|---|---|"
            for (q = 1; q <= nk; q++) {
                k = keys[q]; n = cnt[k]
                if (n < 2) continue
                p = (n * sxy[k] - sx[k] * sy[k]) / (n * sxx[k] - sx[k] * sx[k])
                printf "| %s | %s | %s | %s | %s | %s | %.1f× | %.2f |\n", kc[q], km[q], ki[q], sps[k], fes[k], th[k], e0[k] / e1[k], p
            }
        }' "$1" > "$tmp"
    splice docs/BENCHMARKS.md bench-order

    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["front_err_rel"] ~ /^[-+0-9.eE]+$/ && $c["gpu_ms_per_sim_s"] ~ /^[-+0-9.eE]+$/ {
            n++; cs[n] = $c["case"]; fe[n] = $c["front_err_rel"] + 0; gpu[n] = $c["gpu_ms_per_sim_s"] + 0; wall[n] = $c["wall_s"] + 0
            # the peer case is compared with IMEX_SfloW2D at its own 1 cm threshold
            if (cs[n] == "imex" && ("front_err_peer_rel" in c) && $c["front_err_peer_rel"] ~ /^[-+0-9.eE]+$/) fe[n] = $c["front_err_peer_rel"] + 0
            ctl = $c["dt_s"] + 0 > 0 ? "dt " $c["dt_s"] " s" : "cfl " $c["cfl"]
            set[n] = sprintf("%s %s, %s m, kernel %s, %s", $c["model"], $c["integrator"], $c["spacing_m"], $c["kernel_factor"], ctl)
            sim[n] = $c["sim_s"]
            if (!(cs[n] in seen)) { seen[cs[n]] = 1; order[++nc] = cs[n] }
        }
        END {
            print "| case | targets | cheapest measured setting | its error | GPU ms / sim s | wall s (for the simulated s) |"
            print "|---|---|---|---|---|---|"
            nt = split("0.10 0.05 0.02 0.01", tg, " ")
            for (q = 1; q <= nc; q++) {
                name = order[q]
                for (k = 1; k <= nt; k++) {
                    best[k] = 0
                    for (i = 1; i <= n; i++)
                        if (cs[i] == name && fe[i] <= tg[k] && (!best[k] || gpu[i] < gpu[best[k]])) best[k] = i
                }
                # one row per setting: the consecutive targets it is the cheapest for
                for (k = 1; k <= nt; k = j) {
                    b = best[k]; lab = sprintf("%d", 100 * tg[k])
                    for (j = k + 1; j <= nt && best[j] == b; j++) lab = lab sprintf(", %d", 100 * tg[j])
                    if (b)
                        printf "| %s | %s %% | %s | %.2f %% | %.1f | %.2f (%s s) |\n", name, lab, set[b], 100 * fe[b],
                               gpu[b], wall[b], sim[b]
                    else
                        printf "| %s | %s %% | none measured | — | — | — |\n", name, lab
                }
                if (name == "imex") {
                    print "| imex | peer | IMEX_SfloW2D, 1 m grid (measured elsewhere) | +5.5 % at 60 s, +6.0 % at 1000 s | — (CPU) | 769 s CPU (1000 s), 14 922 steps |"
                    print "| imex | peer | IMEX_SfloW2D, 0.5 m grid (measured elsewhere) | +2.9 % at 60 s | — (CPU) | 1088 s wall (60 s) |"
                }
            }
        }' "$1" > "$tmp"
    splice docs/BENCHMARKS.md bench-target

}
if has_rows "$csv_dir/bench.csv"; then
    bench_section "$csv_dir/bench.csv"
    sh tools/bench_svg.sh "$csv_dir/bench.csv" docs/bench/error_vs_cost.svg
fi
# The full sweep (lavaflow-bench --out DIR, its bench.csv kept as bench_full.csv).
if has_rows "$csv_dir/bench_full.csv"; then
    sh tools/bench_svg.sh "$csv_dir/bench_full.csv" docs/bench/error_vs_cost_full.svg
fi

# The stability map: one row per model, integrator and layer thickness, one
# column per viscosity, in the order of the CSV; the mean step that ran at
# the largest stable fixed dt (its ratio to the diffusive bound), * where
# refused solves were redone at half the step, < 1e-4 where no dt in the
# bisection range was stable, ≥ 1e4 where its largest was, — where the CSV
# has no such cell.
# Explicit against implicit: each case's three integrators, in one sitting.
if has_rows "$csv_dir/integrators.csv"; then
    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        NR == 2 {
            print "| case | integrator | steps | implicit steps | iterations / implicit step | wall s | CPU s |"
            print "|---|---|---|---|---|---|---|"
        }
        {
            name = $c["case"] == "default" ? "`assets/default.ini`" : $c["case"]
            cell = $c["case"] == last ? "" : sprintf("%s (%s particles, %g s)", name, $c["particles"], $c["sim_s"])
            last = $c["case"]
            its = $c["implicit_steps"] > 0 ? sprintf("%.1f", $c["iterations"] / $c["implicit_steps"]) : "–"
            printf "| %s | %s | %s | %s | %s | %.2f | %.2f |\n", cell, $c["integrator"], $c["steps"], $c["implicit_steps"], its,
                   $c["wall_s"], $c["cpu_s"]
        }' "$csv_dir/integrators.csv" > "$tmp"
    splice docs/BENCHMARKS.md integrators
fi

if has_rows "$csv_dir/stability.csv"; then
    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        {
            ig = ("integrator" in c) ? $c["integrator"] : "explicit"
            row = $c["model"] SUBSEP ig SUBSEP $c["thickness_m"]; mu = $c["viscosity_pas"]
            if (!(row in seen_row)) { seen_row[row] = 1; rows[++nr] = row; rm[nr] = $c["model"]; ri[nr] = ig; rh[nr] = $c["thickness_m"] }
            if (!(mu in seen_mu)) { seen_mu[mu] = 1; mus[++nm] = mu }
            req = $c["largest_stable_dt_s"] + 0
            dt = ("dt_taken_s" in c) ? $c["dt_taken_s"] + 0 : req
            star = ("refused" in c) && $c["refused"] + 0 > 0 ? "*" : ""
            cell[row, mu] = req >= 1e4 ? sprintf("≥ 1e4 (%.2g)", $c["ratio"]) : req > 0 ? sprintf("%.3g (%.2g)%s", dt, $c["ratio"], star) : "< 1e-4"
        }
        END {
            printf "| model | integrator | H m |"; for (k = 1; k <= nm; k++) printf " mu = %s |", mus[k]
            printf "\n|---|---|---|"; for (k = 1; k <= nm; k++) printf "---|"
            printf "\n"
            for (r = 1; r <= nr; r++) {
                printf "| %s | %s | %s |", rm[r], ri[r], rh[r]
                for (k = 1; k <= nm; k++) printf " %s |", ((rows[r], mus[k]) in cell) ? cell[rows[r], mus[k]] : "—"
                printf "\n"
            }
        }' "$csv_dir/stability.csv" > "$tmp"
    splice docs/BENCHMARKS.md stability-map
fi

# The stability suite's outcome matrix: one row per case, one column per
# velocity model (and local with the implicit integrator) and effect set; the run's minimum dt (s), * where the
# explicit model ran the case to a shorter end time, "refused" where it does
# not run it, FAIL where a check failed.
if has_rows "$csv_dir/stability_suite.csv"; then
    awk -F, '
        $1 == "model" { for (i = 1; i <= NF; i++) c[$i] = i; next }
        {
            k = $c["model"] SUBSEP $c["effect"] SUBSEP $c["case"]
            if (!($c["case"] in seen)) { seen[$c["case"]] = 1; cases[++nc] = $c["case"] }
            out[k] = $c["outcome"]; dt[k] = $c["min_dt_s"]; t[k] = $c["t_s"]; te[k] = $c["t_end_s"]
        }
        END {
            nmod = split("local green green_series explicit local_implicit", mods, " ")
            split("local green series explicit implicit", mlab, " ")
            neff = split("isothermal thermal solidify", effs, " ")
            split("iso th sol", elab, " ")
            printf "| case |"
            for (m = 1; m <= nmod; m++) for (e = 1; e <= neff; e++) printf " %s %s |", mlab[m], elab[e]
            printf "\n|---|"
            for (m = 1; m <= nmod * neff; m++) printf "---|"
            printf "\n"
            for (r = 1; r <= nc; r++) {
                printf "| %s |", cases[r]
                for (m = 1; m <= nmod; m++) for (e = 1; e <= neff; e++) {
                    k = mods[m] SUBSEP effs[e] SUBSEP cases[r]
                    if (!(k in out)) cell = "—"
                    else if (out[k] == "refused") cell = "refused"
                    else {
                        cell = (dt[k] ~ /[nN][aA][nN]|inf/) ? "" : sprintf("%.2g", dt[k])
                        if (te[k] > 0 && t[k] < te[k] * (1 - 1e-6)) cell = cell "*"
                        if (cell == "") cell = out[k]
                        if (out[k] != "ok") cell = "**FAIL** " cell
                    }
                    printf " %s |", cell
                }
                printf "\n"
            }
        }' "$csv_dir/stability_suite.csv" > "$tmp"
    splice docs/STABILITY.md stability-suite
fi
