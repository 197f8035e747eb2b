/*
 * `lavaflow render-map --plan` read back: the PNG decoded with stb_image and
 * checked at the places its --layout sidecar names, against expectations of
 * the test's own:
 *  - the frame: a black line around a box of the terrain's proportions, so
 *    one scale both ways, north up; the metres per pixel it implies;
 *  - the scale bar: a black run whose measured length in pixels is its
 *    labelled length over the metres per pixel (within a pixel), a length of
 *    1, 2 or 5 times a power of ten;
 *  - the legend: its bar's top and bottom rows the published viridis ends
 *    (#fde725, #440154), its rows a quarter, half and three quarters up the
 *    published #3b528b, #21918c, #5ec962 (within 3 levels: one table entry),
 *    lightness rising monotonically to the top (to within the table's 8-bit
 *    rounding: one level of one channel), a black tick at every
 *    labelled value (0 to 1 by 0.2);
 *  - the north arrow: a black triangle, its tip one pixel at the top and
 *    its widest row at the bottom, on white;
 *  - the map on level ground: a cell at 1 shows #fde725 and one at 0.5
 *    viridis(0.5) (#21918c), unshaded; a cell at 0 shows grey terrain;
 *  - the coordinate ticks: at multiples of one step, each where its easting
 *    (northing) falls on the frame given the DEM's corner;
 *  - the scene's vent: a white mark in a black outline where its
 *    terrain-local position falls; a vent map's cells above 0 within a
 *    dashed black-and-white line, the terrain inside and outside it;
 *  - --contours 0.5,1: one-pixel black lines along the edges of the cells at
 *    or above each level, as many pixels as the blocks' perimeters.
 * Then a DEM without a georeference gives terrain-local ticks from 0 and no
 * vent, and --range sets the legend's labelled range; a map beyond [0, 1]
 * without --range gets its values' range widened to the legend's ticks (13
 * to 87: 10 to 90 by 10). No device is used.
 *
 *   test_plan_map LAVAFLOW
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lavaflow/lavaflow.h"
#include "stb_image.h"
#include "testutil.h"

#define NX 60
#define NY 40
#define CELL 5.0
#define XLL 500000.0
#define YLL 4000000.0

typedef struct layout {
    int w, h, frame[4], legend[4], scale[3], north[4];
    double mpp, origin[2], scale_m;
    char origin_kind[16];
    int n_lt, n_te, n_tn, n_vents, vent_map_px, n_contours, contour_px[8];
    double contour_v[8];
    int lt_y[32], te_x[32], tn_y[32], vent[8][2];
    double lt_v[32], te_v[32], tn_v[32];
} layout;

typedef struct png {
    unsigned char *p;
    int w, h;
} png;

static const unsigned char *px(const png *im, int x, int y)
{
    static const unsigned char none[3] = { 1, 2, 3 };
    if (x < 0 || y < 0 || x >= im->w || y >= im->h)
        return none;
    return im->p + ((size_t)y * im->w + x) * 3;
}

static bool is_rgb(const unsigned char *c, int r, int g, int b, int tol)
{
    return abs(c[0] - r) <= tol && abs(c[1] - g) <= tol && abs(c[2] - b) <= tol;
}

static bool is_black(const unsigned char *c)
{
    return is_rgb(c, 0, 0, 0, 0);
}

static bool is_white(const unsigned char *c)
{
    return is_rgb(c, 255, 255, 255, 0);
}

static int read_layout(const char *path, layout *l)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return 1;
    memset(l, 0, sizeof *l);
    char line[256];
    while (fgets(line, sizeof line, f)) {
        int a, b, c, d;
        double v;
        if (sscanf(line, "image %d %d", &l->w, &l->h) == 2)
            continue;
        if (sscanf(line, "frame %d %d %d %d", &l->frame[0], &l->frame[1], &l->frame[2], &l->frame[3]) == 4)
            continue;
        if (sscanf(line, "m_per_px %lf", &l->mpp) == 1)
            continue;
        if (sscanf(line, "origin_m %lf %lf %15s", &l->origin[0], &l->origin[1], l->origin_kind) == 3)
            continue;
        if (sscanf(line, "legend_tick %d %lf", &a, &v) == 2 && l->n_lt < 32) {
            l->lt_y[l->n_lt] = a, l->lt_v[l->n_lt++] = v;
            continue;
        }
        if (sscanf(line, "legend %d %d %d %d", &l->legend[0], &l->legend[1], &l->legend[2], &l->legend[3]) == 4)
            continue;
        if (sscanf(line, "scale_bar %d %d %d %lf", &l->scale[0], &l->scale[1], &l->scale[2], &l->scale_m) == 4)
            continue;
        if (sscanf(line, "north_arrow %d %d %d %d", &a, &b, &c, &d) == 4) {
            l->north[0] = a, l->north[1] = b, l->north[2] = c, l->north[3] = d;
            continue;
        }
        if (sscanf(line, "tick_e %d %lf", &a, &v) == 2 && l->n_te < 32) {
            l->te_x[l->n_te] = a, l->te_v[l->n_te++] = v;
            continue;
        }
        if (sscanf(line, "tick_n %d %lf", &a, &v) == 2 && l->n_tn < 32) {
            l->tn_y[l->n_tn] = a, l->tn_v[l->n_tn++] = v;
            continue;
        }
        if (sscanf(line, "vent_map_px %d", &l->vent_map_px) == 1)
            continue;
        if (sscanf(line, "contour %lf %d", &v, &a) == 2 && l->n_contours < 8) {
            l->contour_v[l->n_contours] = v, l->contour_px[l->n_contours++] = a;
            continue;
        }
        if (sscanf(line, "vent %d %d", &a, &b) == 2 && l->n_vents < 8) {
            l->vent[l->n_vents][0] = a, l->vent[l->n_vents][1] = b;
            l->n_vents++;
        }
    }
    fclose(f);
    return 0;
}

static int read_png(const char *path, png *im)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 1;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = n > 0 ? malloc((size_t)n) : NULL;
    size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
    fclose(f);
    int comp;
    im->p = got == (size_t)n ? stbi_load_from_memory(buf, (int)n, &im->w, &im->h, &comp, 3) : NULL;
    free(buf);
    return im->p ? 0 : 1;
}

/* Level ground in the west (z = 100), a ridge running north-south in the east. */
static double height(int i, int j)
{
    (void)j;
    return i < 40 ? 100 : 100 + 40 * sin(M_PI * (i - 40) / 20.0);
}

static double map_value(int i, int j)
{
    if (i >= 4 && i < 14 && j >= 4 && j < 14)
        return 1.0;
    if (i >= 18 && i < 28 && j >= 22 && j < 32)
        return 0.5;
    return 0;
}

/* A vent-opening map: weight 2 on a block of level ground, 0 elsewhere. */
static double vent_weight(int i, int j)
{
    return i >= 32 && i < 38 && j >= 4 && j < 10 ? 2 : 0;
}

/* The same vent map on a grid of its own, cells twice as large with the same corner:
 * its block falls on whole cells of it. */
static double vent_weight_coarse(int i, int j)
{
    return vent_weight(2 * i, 2 * j);
}

/* An arrival-like map: 13 to 87, no value where map_value is 0. */
static double map_seconds(int i, int j)
{
    double v = map_value(i, j);
    return v > 0 ? 13 + 74 * (v - 0.5) / 0.5 : -9999;
}

static void write_asc_grid(const char *path, int nx, int ny, double cell, double xll, double yll,
                           double (*f)(int, int))
{
    FILE *o = fopen(path, "w");
    fprintf(o, "ncols %d\nnrows %d\nxllcorner %.1f\nyllcorner %.1f\ncellsize %g\nNODATA_value -9999\n", nx, ny, xll, yll,
            cell);
    for (int r = 0; r < ny; r++) {
        for (int i = 0; i < nx; i++)
            fprintf(o, "%s%.4f", i ? " " : "", f(i, ny - 1 - r));
        fputc('\n', o);
    }
    fclose(o);
}

static void write_asc(const char *path, double xll, double yll, double (*f)(int, int))
{
    write_asc_grid(path, NX, NY, CELL, xll, yll, f);
}

/* Whether two files hold the same bytes. */
static bool same_bytes(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    bool same = fa && fb;
    for (int ca = 0, cb = 0; same && ca != EOF; ) {
        ca = fgetc(fa);
        cb = fgetc(fb);
        same = ca == cb;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* A 1, 2 or 5 times a power of ten. */
static bool nice_value(double v)
{
    double p = pow(10, floor(log10(v) + 1e-12)), m = v / p;
    return fabs(m - 1) < 1e-9 || fabs(m - 2) < 1e-9 || fabs(m - 5) < 1e-9;
}

/* Relative luminance-like lightness of an sRGB colour (monotone in each channel). */
static double lightness(const unsigned char *c)
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

static void check_frame_and_scale(const png *im, const layout *l, double *mpp_out)
{
    int x0 = l->frame[0], y0 = l->frame[1], x1 = l->frame[2], y1 = l->frame[3];
    int fw = x1 - x0 + 1, fh = y1 - y0 + 1;
    bool line = true, inside = true;
    for (int y = y0; y <= y1; y++) {
        line = line && is_black(px(im, x0 - 1, y)) && is_black(px(im, x1 + 1, y));
        inside = inside && !is_black(px(im, x0, y)) && !is_black(px(im, x1, y));
    }
    for (int x = x0; x <= x1; x++)
        line = line && is_black(px(im, x, y0 - 1)) && is_black(px(im, x, y1 + 1));
    REQUIRE(line);   /* a black line around the box ... */
    REQUIRE(inside); /* ... whose edge pixels are the map's */
    /* one scale both ways: the box has the terrain's proportions, north up */
    double ex = NX * CELL, ey = NY * CELL;
    double mpp = ex / fw; /* measured: the terrain's width over the frame's */
    REQUIRE_FEQ(ey / mpp, fh, 1.0);
    REQUIRE_FEQ(l->mpp, mpp, mpp / fw);
    *mpp_out = mpp;

    /* the scale bar: a black run on its row, as long as its label says */
    int y = l->scale[1] + 1, x = l->scale[0];
    REQUIRE(!is_black(px(im, x - 1, y)));
    int run = 0;
    while (is_black(px(im, x + run, y)))
        run++;
    REQUIRE(run == l->scale[2] - l->scale[0] + 1);
    REQUIRE(nice_value(l->scale_m));
    REQUIRE_FEQ(run, l->scale_m / mpp, 1.0 + run / (double)fw);
    fprintf(stderr, "frame %d x %d px, %.4g m/px; scale bar %d px for %g m\n", fw, fh, mpp, run, l->scale_m);
}

static void check_legend(const png *im, const layout *l)
{
    int x0 = l->legend[0], y0 = l->legend[1], x1 = l->legend[2], y1 = l->legend[3], hb = y1 - y0 + 1;
    int xm = (x0 + x1) / 2;
    REQUIRE(hb >= 64);
    /* published viridis (matplotlib): 0, 0.25, 0.5, 0.75, 1 */
    static const int anchor[5][3] = { { 0x44, 0x01, 0x54 }, { 0x3b, 0x52, 0x8b }, { 0x21, 0x91, 0x8c },
                                      { 0x5e, 0xc9, 0x62 }, { 0xfd, 0xe7, 0x25 } };
    REQUIRE(is_rgb(px(im, xm, y0), anchor[4][0], anchor[4][1], anchor[4][2], 0));
    REQUIRE(is_rgb(px(im, xm, y1), anchor[0][0], anchor[0][1], anchor[0][2], 0));
    for (int a = 1; a < 4; a++) {
        /* the row whose centre's value is nearest a / 4: value 1 - (r + 0.5) / hb */
        int r = (int)floor((1 - a / 4.0) * hb);
        const unsigned char *c = px(im, xm, y0 + r);
        REQUIRE(is_rgb(c, anchor[a][0], anchor[a][1], anchor[a][2], 3));
        if (!is_rgb(c, anchor[a][0], anchor[a][1], anchor[a][2], 3))
            fprintf(stderr, "legend at %g: %d %d %d\n", a / 4.0, c[0], c[1], c[2]);
    }
    bool rows_uniform = true, monotone = true;
    for (int y = y0; y <= y1; y++) {
        for (int x = x0; x <= x1; x++)
            rows_uniform = rows_uniform && !memcmp(px(im, x, y), px(im, xm, y), 3);
        if (y > y0)
            monotone = monotone && lightness(px(im, xm, y)) <= lightness(px(im, xm, y - 1)) + 0.25; /* one level of rounding */
    }
    REQUIRE(rows_uniform);
    REQUIRE(monotone);
    /* the ticks: 0, 0.2, ..., 1, each where its value falls on the bar, each drawn */
    REQUIRE(l->n_lt == 6);
    for (int k = 0; k < l->n_lt; k++) {
        REQUIRE_FEQ(l->lt_v[k], 0.2 * k, 1e-9);
        int want = (int)floor(y0 + (1 - l->lt_v[k]) * hb);
        want = want > y1 ? y1 : want;
        REQUIRE(abs(l->lt_y[k] - want) <= 1);
        REQUIRE(is_black(px(im, x1 + 3, l->lt_y[k])));
    }
}

static void check_north(const png *im, const layout *l)
{
    int cx = l->north[0], tip = l->north[1], base = l->north[2], hw = l->north[3];
    REQUIRE(base - tip >= 10 && hw >= 3);
    REQUIRE(is_black(px(im, cx, tip)));
    REQUIRE(!is_black(px(im, cx - 1, tip)) && !is_black(px(im, cx + 1, tip)));
    REQUIRE(is_white(px(im, cx, tip - 1)));
    int prev = 0;
    bool widening = true;
    for (int y = tip; y <= base; y++) {
        int n = 0;
        for (int x = cx - hw - 2; x <= cx + hw + 2; x++)
            n += is_black(px(im, x, y));
        widening = widening && n >= prev;
        prev = n;
    }
    REQUIRE(widening);
    REQUIRE(prev == 2 * hw + 1);
    REQUIRE(is_white(px(im, cx - hw - 1, base)) && is_white(px(im, cx + hw + 1, base)));
}

/* The pixel holding terrain-local (x, y). */
static void ground_px(const layout *l, double mpp, double x, double y, int *pxo, int *pyo)
{
    *pxo = l->frame[0] + (int)floor(x / mpp);
    *pyo = l->frame[1] + (int)floor((NY * CELL - y) / mpp);
}

static void check_map(const png *im, const layout *l, double mpp)
{
    int x, y;
    ground_px(l, mpp, 8.5 * CELL, 8.5 * CELL, &x, &y); /* value 1 */
    REQUIRE(is_rgb(px(im, x, y), 0xfd, 0xe7, 0x25, 0));
    ground_px(l, mpp, 22.5 * CELL, 26.5 * CELL, &x, &y); /* value 0.5 */
    REQUIRE(is_rgb(px(im, x, y), 0x21, 0x91, 0x8c, 0));
    ground_px(l, mpp, 30.5 * CELL, 8.5 * CELL, &x, &y); /* value 0, level */
    const unsigned char *c = px(im, x, y);
    REQUIRE(c[0] == c[1] && c[1] == c[2] && c[0] > 100 && c[0] < 255);
    /* the ridge's sunward (west) flank is lighter than its lee */
    int xa, xb;
    ground_px(l, mpp, 44.5 * CELL, 20 * CELL, &xa, &y);
    ground_px(l, mpp, 55.5 * CELL, 20 * CELL, &xb, &y);
    REQUIRE(px(im, xa, y)[0] > c[0] && px(im, xb, y)[0] < c[0]);
}

static void check_ticks(const png *im, const layout *l, double mpp, double ox, double oy)
{
    REQUIRE(l->n_te >= 3 && l->n_tn >= 3);
    double se = l->te_v[1] - l->te_v[0], sn = l->tn_v[1] - l->tn_v[0];
    REQUIRE(nice_value(se) && nice_value(sn));
    for (int k = 0; k < l->n_te; k++) {
        REQUIRE_FEQ(fmod(l->te_v[k], se), 0, 1e-6);
        REQUIRE(l->te_v[k] >= ox && l->te_v[k] <= ox + NX * CELL);
        int want = l->frame[0] + (int)floor((l->te_v[k] - ox) / mpp);
        REQUIRE(abs(l->te_x[k] - want) <= 1);
        REQUIRE(is_black(px(im, l->te_x[k], l->frame[3] + 3)));
    }
    for (int k = 0; k < l->n_tn; k++) {
        REQUIRE_FEQ(fmod(l->tn_v[k], sn), 0, 1e-6);
        REQUIRE(l->tn_v[k] >= oy && l->tn_v[k] <= oy + NY * CELL);
        int want = l->frame[1] + (int)floor((oy + NY * CELL - l->tn_v[k]) / mpp);
        REQUIRE(abs(l->tn_y[k] - want) <= 1);
        REQUIRE(is_black(px(im, l->frame[0] - 3, l->tn_y[k])));
    }
}

static int run(const char *cmd)
{
    fprintf(stderr, "+ %s\n", cmd);
    return system(cmd);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_plan_map LAVAFLOW\n");
        return 2;
    }
    char dir[256];
    if (!test_mkdtemp(dir, sizeof dir, "lf-plan")) {
        fprintf(stderr, "test_plan_map: cannot make a temporary folder\n");
        return 1;
    }
    char path[512], cmd[2048];
    snprintf(path, sizeof path, "%s/terrain.asc", dir);
    write_asc(path, XLL, YLL, height);
    snprintf(path, sizeof path, "%s/map.asc", dir);
    write_asc(path, XLL, YLL, map_value); /* on the terrain's georeferenced grid, as an ensemble writes it */
    snprintf(path, sizeof path, "%s/scene.ini", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "[terrain]\nsource = terrain.asc\n[vent]\nx_m = 50\ny_m = 150\nradius_m = 3\nrate_m3s = 1\n"
               "[numerics]\nparticle_spacing_m = 2\n");
    fclose(f);

    snprintf(path, sizeof path, "%s/vents.asc", dir);
    write_asc(path, XLL, YLL, vent_weight);

    /* the scene's map, georeferenced, with a vent map */
    snprintf(cmd, sizeof cmd,
             "'%s' render-map '%s/scene.ini' --map '%s/map.asc' --out '%s/plan.png' --plan --layout '%s/plan.txt' "
             "--vent-map '%s/vents.asc' --contours 0.5,1 --size 800x600 --title 'test P' --quiet",
             argv[1], dir, dir, dir, dir, dir);
    REQUIRE(run(cmd) == 0);
    layout l;
    png im = { 0 };
    snprintf(path, sizeof path, "%s/plan.txt", dir);
    REQUIRE(read_layout(path, &l) == 0);
    snprintf(path, sizeof path, "%s/plan.png", dir);
    REQUIRE(read_png(path, &im) == 0);
    if (im.p) {
        double mpp = 0;
        REQUIRE(im.w == 800 && im.h == 600 && l.w == 800 && l.h == 600);
        REQUIRE(!strcmp(l.origin_kind, "dem") && l.origin[0] == XLL && l.origin[1] == YLL);
        check_frame_and_scale(&im, &l, &mpp);
        check_legend(&im, &l);
        check_north(&im, &l);
        check_map(&im, &l, mpp);
        check_ticks(&im, &l, mpp, XLL, YLL);
        REQUIRE(l.n_vents == 1);
        int x, y;
        ground_px(&l, mpp, 50, 150, &x, &y);
        REQUIRE(abs(l.vent[0][0] - x) <= 1 && abs(l.vent[0][1] - y) <= 1);
        REQUIRE(is_white(px(&im, l.vent[0][0], l.vent[0][1])));
        REQUIRE(is_black(px(&im, l.vent[0][0], l.vent[0][1] + 3))); /* the outline's base */
        /* the vent map's block (x 160..190 m, y 20..50 m): dashed black and white along its
         * edge, inside; grey terrain just outside and at its centre */
        int xe = l.frame[0] + (int)ceil(32 * CELL / mpp - 0.5), ye = l.frame[1] + (int)floor((NY * CELL - 35) / mpp);
        const unsigned char *e = px(&im, xe, ye), *o = px(&im, xe - 1, ye);
        ground_px(&l, mpp, 35 * CELL, 7 * CELL, &x, &y);
        const unsigned char *mid = px(&im, x, y);
        REQUIRE(l.vent_map_px > 0);
        REQUIRE(is_black(e) || is_white(e));
        REQUIRE(o[0] == o[1] && o[1] == o[2] && o[0] > 100 && o[0] < 255);
        REQUIRE(mid[0] == mid[1] && mid[1] == mid[2] && mid[0] > 100 && mid[0] < 255);
        /* the contours: at 1 block A's edge (a 50 m square), at 0.5 blocks A and B's, each a
         * line of one pixel around a square of 50 m / mpp pixels a side */
        double side = 10 * CELL / mpp;
        REQUIRE(l.n_contours == 2 && l.contour_v[0] == 0.5 && l.contour_v[1] == 1);
        REQUIRE_FEQ(l.contour_px[1], 4 * side - 4, 8);
        REQUIRE_FEQ(l.contour_px[0], 2 * (4 * side - 4), 16);
        int xa = l.frame[0] + (int)ceil(4 * CELL / mpp - 0.5), xb = l.frame[0] + (int)ceil(18 * CELL / mpp - 0.5);
        ground_px(&l, mpp, 8.5 * CELL, 8.5 * CELL, &x, &y);
        REQUIRE(is_black(px(&im, xa, y)) && !is_black(px(&im, xa - 1, y)) && !is_black(px(&im, xa + 1, y)));
        ground_px(&l, mpp, 22.5 * CELL, 26.5 * CELL, &x, &y);
        REQUIRE(is_black(px(&im, xb, y)) && !is_black(px(&im, xb - 1, y)) && !is_black(px(&im, xb + 1, y)));
        stbi_image_free(im.p);
        im.p = NULL;
    }

    /* the vent map on a grid of its own (a build with GDAL): resampled onto the terrain's,
     * each terrain cell the weight of the coarse cell under it, so the same plan, byte for byte */
    if (lf_have_gdal()) {
        snprintf(path, sizeof path, "%s/vents_coarse.asc", dir);
        write_asc_grid(path, NX / 2, NY / 2, 2 * CELL, XLL, YLL, vent_weight_coarse);
        snprintf(cmd, sizeof cmd,
                 "'%s' render-map '%s/scene.ini' --map '%s/map.asc' --out '%s/plan_coarse.png' --plan "
                 "--vent-map '%s/vents_coarse.asc' --contours 0.5,1 --size 800x600 --title 'test P' --quiet",
                 argv[1], dir, dir, dir, dir);
        REQUIRE(run(cmd) == 0);
        char a[512], b[512];
        snprintf(a, sizeof a, "%s/plan.png", dir);
        snprintf(b, sizeof b, "%s/plan_coarse.png", dir);
        REQUIRE(same_bytes(a, b));
    }

    /* a map georeferenced elsewhere (its corner a cell off the terrain's): refused in one
     * line naming it, no PNG */
    snprintf(path, sizeof path, "%s/shifted.asc", dir);
    write_asc(path, XLL + CELL, YLL, map_value);
    snprintf(cmd, sizeof cmd,
             "'%s' render-map '%s/scene.ini' --map '%s/shifted.asc' --out '%s/shifted.png' --plan --quiet 2>'%s/shifted.err'"
             " && exit 1; [ $(wc -l < '%s/shifted.err') -eq 1 ] && grep -q 'shifted.asc: south-west corner' '%s/shifted.err'"
             " && [ ! -e '%s/shifted.png' ]",
             argv[1], dir, dir, dir, dir, dir, dir, dir);
    REQUIRE(run(cmd) == 0);

    /* the DEM alone, without its georeference: terrain-local ticks, no vent; --range */
    snprintf(path, sizeof path, "%s/local.asc", dir);
    write_asc(path, 0, 0, height);
    snprintf(cmd, sizeof cmd,
             "'%s' render-map '%s/local.asc' --map '%s/map.asc' --out '%s/local.png' --plan --layout '%s/local.txt' "
             "--size 800x600 --range 0,2 --legend 'P x 2' --quiet",
             argv[1], dir, dir, dir, dir);
    REQUIRE(run(cmd) == 0);
    snprintf(path, sizeof path, "%s/local.txt", dir);
    REQUIRE(read_layout(path, &l) == 0);
    snprintf(path, sizeof path, "%s/local.png", dir);
    REQUIRE(read_png(path, &im) == 0);
    if (im.p) {
        double mpp = 0;
        REQUIRE(!strcmp(l.origin_kind, "local") && l.origin[0] == 0 && l.origin[1] == 0);
        REQUIRE(l.n_vents == 0);
        check_frame_and_scale(&im, &l, &mpp);
        check_ticks(&im, &l, mpp, 0, 0);
        REQUIRE(l.n_lt >= 3 && l.lt_v[0] == 0 && fabs(l.lt_v[l.n_lt - 1] - 2) < 1e-9);
        /* a cell at 1 is half-way up a 0..2 ramp: viridis(0.5); at 0 it is drawn too (a range was given) */
        int x, y;
        ground_px(&l, mpp, 8.5 * CELL, 8.5 * CELL, &x, &y);
        REQUIRE(is_rgb(px(&im, x, y), 0x21, 0x91, 0x8c, 0));
        ground_px(&l, mpp, 30.5 * CELL, 8.5 * CELL, &x, &y);
        REQUIRE(is_rgb(px(&im, x, y), 0x44, 0x01, 0x54, 0));
        stbi_image_free(im.p);
    }
    /* values beyond [0, 1], no --range: the legend spans them, widened to its ticks (13..87 -> 10..90) */
    snprintf(path, sizeof path, "%s/seconds.asc", dir);
    write_asc(path, 0, 0, map_seconds);
    snprintf(cmd, sizeof cmd,
             "'%s' render-map '%s/local.asc' --map '%s/seconds.asc' --out '%s/s.png' --plan --layout '%s/s.txt' "
             "--size 800x600 --quiet",
             argv[1], dir, dir, dir, dir);
    REQUIRE(run(cmd) == 0);
    snprintf(path, sizeof path, "%s/s.txt", dir);
    REQUIRE(read_layout(path, &l) == 0);
    REQUIRE(l.n_lt == 9 && l.lt_v[0] == 10 && l.lt_v[l.n_lt - 1] == 90);
    REQUIRE(l.lt_y[0] == l.legend[3] && l.lt_y[l.n_lt - 1] == l.legend[1]); /* both ends labelled */
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    REQUIRE(run(cmd) == 0);
    return TEST_SUMMARY();
}
