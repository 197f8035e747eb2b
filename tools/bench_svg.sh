#!/bin/sh
# Draws error against cost from lavaflow-bench's bench.csv as an SVG: one
# log-log panel per case, the front error (RMS over the case's times; the
# sheet's velocity, the pond's level and the thermal slab's temperature error) against
# wall seconds per simulated second, one colour per velocity model, circles
# for the explicit integrator and squares for the implicit one, larger marks
# for finer spacing, the cheapest-for-its-error points (Pareto front) joined
# by a dashed line. The imex panel also carries IMEX_SfloW2D's two points,
# measured elsewhere on the same kind of machine (docs/BENCHMARKS.md).
#
# Usage: tools/bench_svg.sh BENCH_CSV OUT_SVG
# lavaflow-bench runs it on its own output; tools/bench_tables.sh runs it on
# docs/bench/bench.csv. POSIX sh and awk only.
set -eu
if [ $# -ne 2 ]; then
    echo "usage: bench_svg.sh BENCH_CSV OUT_SVG" >&2
    exit 2
fi
[ -r "$1" ] || { echo "bench_svg: $1: cannot read" >&2; exit 1; }
tmp="$2.tmp.$$"
trap 'rm -f "$tmp"' EXIT INT TERM
awk -F, '
    function lg(x) { return log(x) / log(10) }
    function fl(x) { return x < 0 && int(x) != x ? int(x) - 1 : int(x) }
    function ce(x) { return x > 0 && int(x) != x ? int(x) + 1 : int(x) }
    function px(x) { return ox + ml + (x - x0) / (x1 - x0) * pw }
    function py(y) { return mt + (1 - (y - y0) / (y1 - y0)) * ph }
    function mark(x, y, m, g, s, title,  r) {
        r = 2.5 + 1.5 / s
        if (g == "implicit")
            printf "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" fill-opacity=\"0.75\"><title>%s</title></rect>\n",
                   px(x) - r, py(y) - r, 2 * r, 2 * r, colour[m], title
        else
            printf "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" fill=\"%s\" fill-opacity=\"0.75\"><title>%s</title></circle>\n",
                   px(x), py(y), r, colour[m], title
    }
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    {
        if ($c["front_err_rel"] !~ /^[0-9.eE+-]+$/ || $c["front_err_rel"] + 0 <= 0 || $c["wall_s"] + 0 <= 0) next
        n++
        cs[n] = $c["case"]; mo[n] = $c["model"]; ig[n] = $c["integrator"]; sp[n] = $c["spacing_m"] + 0
        x[n] = lg($c["wall_s"] / $c["sim_s"]); y[n] = lg($c["front_err_rel"])
        ctl = ($c["dt_s"] + 0 > 0) ? "dt " $c["dt_s"] " s" : "cfl " $c["cfl"]
        ti[n] = sprintf("%s %s s=%s m kernel %s %s: %.2f %% in %.3g s/s", mo[n], ig[n], $c["spacing_m"], $c["kernel_factor"], ctl,
                        100 * $c["front_err_rel"], $c["wall_s"] / $c["sim_s"])
        if (!(cs[n] in has)) has[cs[n]] = 1
    }
    END {
        ylab["sheet"] = "velocity error"; ylab["pond"] = "level error / depth (RMS over t)"
        ylab["thermal"] = "temperature error (RMS over t)"
        colour["local"] = "#1f77b4"; colour["green"] = "#d62728"; colour["green_series"] = "#ff7f0e"; colour["explicit"] = "#2ca02c"
        # IMEX_SfloW2D on the imex case: (wall or CPU s per simulated s, front error, label)
        peer_x[1] = lg(769 / 1000); peer_y[1] = lg(0.060); peer_l[1] = "IMEX 1 m (6.0 % at 1000 s)"
        peer_x[2] = lg(1088 / 60); peer_y[2] = lg(0.029); peer_l[2] = "IMEX 0.5 m (2.9 % at 60 s)"
        np = split("flux volume imex sheet thick pond thermal", order, " ")
        npan = 0
        for (k = 1; k <= np; k++) if (order[k] in has) pan[++npan] = order[k]
        W = 330; H = 300; ml = 55; mb = 45; mt = 28; pw = W - ml - 15; ph = H - mt - mb
        printf "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" font-family=\"sans-serif\" font-size=\"11\">\n", W * (npan > 0 ? npan : 1), H + 62
        printf "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
        for (q = 1; q <= npan; q++) {
            name = pan[q]; ox = (q - 1) * W
            lx0 = 1e9; lx1 = -1e9; ly0 = 1e9; ly1 = -1e9
            for (i = 1; i <= n; i++) if (cs[i] == name) {
                if (x[i] < lx0) lx0 = x[i]; if (x[i] > lx1) lx1 = x[i]
                if (y[i] < ly0) ly0 = y[i]; if (y[i] > ly1) ly1 = y[i]
            }
            if (name == "imex") for (k = 1; k <= 2; k++) {
                if (peer_x[k] < lx0) lx0 = peer_x[k]; if (peer_x[k] > lx1) lx1 = peer_x[k]
                if (peer_y[k] < ly0) ly0 = peer_y[k]; if (peer_y[k] > ly1) ly1 = peer_y[k]
            }
            x0 = fl(lx0); x1 = ce(lx1); if (x1 <= x0) x1 = x0 + 1
            y0 = fl(ly0); y1 = ce(ly1); if (y1 <= y0) y1 = y0 + 1
            printf "<text x=\"%d\" y=\"17\" font-size=\"13\" font-weight=\"bold\">%s</text>\n", ox + ml, name
            printf "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#888\"/>\n", ox + ml, mt, pw, ph
            for (t = x0; t <= x1; t++) {
                printf "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#ddd\"/>\n", px(t), mt, px(t), mt + ph
                printf "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%g</text>\n", px(t), mt + ph + 14, 10 ^ t
            }
            for (t = y0; t <= y1; t++) {
                printf "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", ox + ml, py(t), ox + ml + pw, py(t)
                printf "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%g %%</text>\n", ox + ml - 4, py(t) + 4, 100 * 10 ^ t
            }
            if (x0 < 0 && x1 > 0)
                printf "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#888\" stroke-dasharray=\"2,2\"/><text x=\"%.1f\" y=\"%d\" fill=\"#666\">real time</text>\n", px(0), mt, px(0), mt + ph, px(0) + 3, mt + 11
            printf "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">wall s per simulated s</text>\n", ox + ml + pw / 2, H - 10
            printf "<text transform=\"translate(%d,%d) rotate(-90)\" text-anchor=\"middle\">%s</text>\n", ox + 12, mt + ph / 2,
                   ylab[name] ? ylab[name] : "front error (RMS over t)"
            # the Pareto front: no other point of the panel is both cheaper and more accurate
            m = 0
            for (i = 1; i <= n; i++) if (cs[i] == name) {
                dom = 0
                for (j = 1; j <= n; j++)
                    if (j != i && cs[j] == name && x[j] <= x[i] && y[j] < y[i]) { dom = 1; break }
                if (!dom) pf[++m] = i
            }
            for (a = 1; a <= m; a++) for (b = a + 1; b <= m; b++) if (x[pf[b]] < x[pf[a]]) { t = pf[a]; pf[a] = pf[b]; pf[b] = t }
            if (m > 1) {
                printf "<polyline fill=\"none\" stroke=\"black\" stroke-dasharray=\"4,3\" points=\""
                for (a = 1; a <= m; a++) printf "%.1f,%.1f ", px(x[pf[a]]), py(y[pf[a]])
                printf "\"/>\n"
            }
            for (i = 1; i <= n; i++) if (cs[i] == name) mark(x[i], y[i], mo[i], ig[i], sp[i], ti[i])
            if (name == "imex") for (k = 1; k <= 2; k++) {
                printf "<path d=\"M %.1f %.1f l 6 6 l -6 6 l -6 -6 z\" fill=\"black\"><title>%s, measured elsewhere</title></path>\n",
                       px(peer_x[k]), py(peer_y[k]) - 6, peer_l[k]
                printf "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\" font-size=\"10\">%s</text>\n", px(peer_x[k]) - 8, py(peer_y[k]) + 4, peer_l[k]
            }
        }
        ly = H + 12
        split("local green green_series explicit", mods, " ")
        for (k = 1; k <= 4; k++)
            printf "<circle cx=\"%d\" cy=\"%d\" r=\"5\" fill=\"%s\"/><text x=\"%d\" y=\"%d\">%s</text>\n", 60 + 100 * (k - 1), ly, colour[mods[k]], 68 + 100 * (k - 1), ly + 4, mods[k]
        printf "<text x=\"460\" y=\"%d\">circle: explicit integrator; square: implicit; larger: finer spacing; dashed: Pareto front</text>\n", ly + 4
        printf "<path d=\"M 60 %d l 6 6 l -6 6 l -6 -6 z\" fill=\"black\"/><text x=\"70\" y=\"%d\">IMEX_SfloW2D on the imex case, measured elsewhere on the same kind of machine (2 cores, CPU): CPU or wall s per simulated s, front = equivalent radius of the area thicker than 1 cm</text>\n", ly + 14, ly + 24
        printf "</svg>\n"
    }' "$1" > "$tmp"
mv "$tmp" "$2"
trap - EXIT INT TERM
