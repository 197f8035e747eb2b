/*
 * The plan map of `lavaflow render-map --plan`, drawn on the CPU: the
 * terrain seen from straight above, north up, at one scale both ways,
 * hill-shaded (grey), the map's cells coloured from the viridis ramp
 * (tools/viridis.h) and shaded with it; a black frame with the coordinates'
 * ticks and labels below it (eastings) and left of it (northings), in the
 * DEM's own coordinates where it has a georeference, else terrain-local
 * metres; on the right a north arrow, the legend (the ramp's bar, high
 * values at the top, with ticks and labels), the vent symbol's key and a
 * scale bar; the vents as white triangles outlined in black, a vent map's
 * cells of weight above 0 within a dashed black-and-white line, and the
 * contours: black lines along the edges of the cells at or above each
 * level (the cells outlines.geojson's polygons bound). Text is the
 * HUD's 5x8 font (shaders/common/lf_font5x8.h), doubled from 1000 pixels of
 * height as the HUD is.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plan_map.h"
#include "viridis.h"

static const uint32_t font5x8[190] = {
#include "lf_font5x8.h"
};

#define SUN_AZIMUTH_DEG 315.0 /* the light comes from the north-west... */
#define SUN_ALTITUDE_DEG 45.0 /* ...45 degrees up */

typedef struct img {
    uint8_t *p;
    int w, h;
} img;

static const uint8_t BLACK[3] = { 0, 0, 0 }, WHITE[3] = { 255, 255, 255 };

static void put(img *im, int x, int y, const uint8_t c[3])
{
    if (x < 0 || y < 0 || x >= im->w || y >= im->h)
        return;
    uint8_t *q = im->p + ((size_t)y * im->w + x) * 4;
    q[0] = c[0], q[1] = c[1], q[2] = c[2], q[3] = 255;
}

/* The pixels x0..x1, y0..y1 (inclusive). */
static void fill(img *im, int x0, int y0, int x1, int y1, const uint8_t c[3])
{
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++)
            put(im, x, y, c);
}

static int text_w(const char *s, int t)
{
    int n = (int)strlen(s);
    return n ? n * 6 * t - t : 0;
}

/* s with its top-left corner at (x, y), each font pixel t x t. */
static void text(img *im, int x, int y, const char *s, int t, const uint8_t c[3])
{
    for (; *s; s++, x += 6 * t) {
        unsigned ch = (unsigned char)*s;
        if (ch < 32 || ch > 126)
            ch = '?';
        for (int r = 0; r < 8; r++) {
            uint32_t bits = (font5x8[(ch - 32) * 2 + r / 4] >> (8 * (r % 4))) & 0xffu;
            for (int gx = 0; gx < 5; gx++)
                if (bits & (1u << gx))
                    fill(im, x + gx * t, y + r * t, x + gx * t + t - 1, y + r * t + t - 1, c);
        }
    }
}

/* A triangle pointing up: its tip at (cx, tip), its base row base, half as
 * wide as hw there. */
static void triangle(img *im, int cx, int tip, int base, int hw, const uint8_t c[3])
{
    for (int y = tip; y <= base; y++) {
        int half = base > tip ? (int)floor(hw * (double)(y - tip) / (base - tip) + 0.5) : hw;
        fill(im, cx - half, y, cx + half, y, c);
    }
}

double plan_nice_step(double span, int n)
{
    double raw = span / n, p = pow(10, floor(log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

/* The largest 1, 2 or 5 times a power of ten not above x. */
static double nice_floor(double x)
{
    double p = pow(10, floor(log10(x))), m = x / p;
    return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

/* The multiples of step from lo to hi (both included), at most
 * PLAN_MAX_TICKS, into v; their count. */
static int tick_values(double lo, double hi, double step, double *v)
{
    double k0 = ceil(lo / step - 1e-9);
    int n = 0;
    for (double k = k0; (k * step <= hi + 1e-9 * step) && n < PLAN_MAX_TICKS; k++)
        v[n++] = k == 0 ? 0 : k * step;
    return n;
}

/* v with the decimals a tick step of step needs. */
static void number(char *buf, size_t len, double v, double step)
{
    int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    if (fabs(v) < 0.5 * step)
        v = 0; /* no "-0" */
    snprintf(buf, len, "%.*f", dec, v);
}

/* The CRS's name: the first quoted string of its WKT, or "EPSG:n" as given. */
static void crs_name(const char *crs, char *buf, size_t len)
{
    const char *q = strchr(crs, '"'), *e = q ? strchr(q + 1, '"') : NULL;
    if (q && e)
        snprintf(buf, len, "%.*s", (int)(e - q - 1), q + 1);
    else
        snprintf(buf, len, "%.60s", crs);
}

/* Per cell, the Lambertian shade n . l under the sun (NAN where no height):
 * central differences, one-sided beside NODATA and at the edges. */
static float *hill_shade(const lf_heightmap *hm)
{
    int nx = hm->nx, ny = hm->ny;
    float *s = malloc((size_t)nx * ny * sizeof *s);
    if (!s)
        return NULL;
    double az = SUN_AZIMUTH_DEG * M_PI / 180, alt = SUN_ALTITUDE_DEG * M_PI / 180;
    double lx = cos(alt) * sin(az), ly = cos(alt) * cos(az), lz = sin(alt);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            size_t c = (size_t)j * nx + i;
            float z = hm->z[c];
            if (isnan(z)) {
                s[c] = NAN;
                continue;
            }
            double g[2];
            for (int a = 0; a < 2; a++) {
                int di = a == 0, dj = a == 1;
                int ia = i + di, ja = j + dj, ib = i - di, jb = j - dj;
                bool ha = ia < nx && ja < ny && !isnan(hm->z[(size_t)ja * nx + ia]);
                bool hb = ib >= 0 && jb >= 0 && !isnan(hm->z[(size_t)jb * nx + ib]);
                double za = ha ? hm->z[(size_t)ja * nx + ia] : z, zb = hb ? hm->z[(size_t)jb * nx + ib] : z;
                int span = ha + hb;
                g[a] = span ? (za - zb) / (span * hm->cell_m) : 0;
            }
            double nrm = sqrt(g[0] * g[0] + g[1] * g[1] + 1);
            double d = (-g[0] * lx - g[1] * ly + lz) / nrm;
            s[c] = (float)(d > 0 ? d : 0);
        }
    return s;
}

/* The shade at (x, y) metres: bilinear between the cell centres that have
 * one. */
static double shade_at(const float *s, const lf_heightmap *hm, double x, double y)
{
    double u = x / hm->cell_m - 0.5, v = y / hm->cell_m - 0.5;
    int i0 = (int)floor(u), j0 = (int)floor(v);
    double fu = u - i0, fv = v - j0, sum = 0, wsum = 0;
    for (int b = 0; b < 2; b++)
        for (int a = 0; a < 2; a++) {
            int i = i0 + a, j = j0 + b;
            if (i < 0 || j < 0 || i >= hm->nx || j >= hm->ny)
                continue;
            float q = s[(size_t)j * hm->nx + i];
            double w = (a ? fu : 1 - fu) * (b ? fv : 1 - fv);
            if (isnan(q) || w <= 0)
                continue;
            sum += w * q, wsum += w;
        }
    return wsum > 0 ? sum / wsum : s[(size_t)(j0 < 0 ? 0 : j0 >= hm->ny ? hm->ny - 1 : j0) * hm->nx +
                                     (i0 < 0 ? 0 : i0 >= hm->nx ? hm->nx - 1 : i0)];
}

static const uint8_t *ramp(double u)
{
    int k = u <= 0 ? 0 : (int)floor(256 * u);
    return lf_viridis[k > 255 ? 255 : k < 0 ? 0 : k];
}

/* The cell under pixel (px, py) of the frame, or -1 beyond the terrain. */
static long pixel_cell(const lf_heightmap *hm, const int frame[4], double mpp, int px, int py)
{
    if (px < frame[0] || px > frame[2] || py < frame[1] || py > frame[3])
        return -1;
    double x = (px - frame[0] + 0.5) * mpp, y = hm->ny * hm->cell_m - (py - frame[1] + 0.5) * mpp;
    if (x >= hm->nx * hm->cell_m || y < 0)
        return -1;
    int i = (int)(x / hm->cell_m), j = (int)(y / hm->cell_m);
    i = i >= hm->nx ? hm->nx - 1 : i, j = j >= hm->ny ? hm->ny - 1 : j;
    return (long)j * hm->nx + i;
}

/* A region of a grid: its cells at or above level, or with strict above it. */
typedef struct region {
    const float *grid;
    float level;
    bool strict;
} region;

static bool in_region(const region *r, long c)
{
    return c >= 0 && (r->strict ? r->grid[c] > r->level : r->grid[c] >= r->level); /* NAN: outside */
}

/* The outline of a region: its pixels within t of a pixel outside, black,
 * or dashed black and white along x + y. Their count. */
static int outline(img *im, const lf_heightmap *hm, const region *r, const int frame[4], double mpp, int t,
                   bool dashed)
{
    int n = 0;
    for (int py = frame[1]; py <= frame[3]; py++)
        for (int px = frame[0]; px <= frame[2]; px++) {
            if (!in_region(r, pixel_cell(hm, frame, mpp, px, py)))
                continue;
            bool edge = false;
            for (int k = 1; k <= t && !edge; k++)
                edge = !in_region(r, pixel_cell(hm, frame, mpp, px - k, py)) ||
                       !in_region(r, pixel_cell(hm, frame, mpp, px + k, py)) ||
                       !in_region(r, pixel_cell(hm, frame, mpp, px, py - k)) ||
                       !in_region(r, pixel_cell(hm, frame, mpp, px, py + k));
            if (edge) {
                put(im, px, py, dashed && (px + py) / (3 * t) % 2 ? WHITE : BLACK);
                n++;
            }
        }
    return n;
}

/* The vent map's key: a square in the outline's dashes, its top-left (x, y). */
static void vent_map_key(img *im, int x, int y, int t)
{
    int s = 10 * t;
    for (int py = y; py < y + s; py++)
        for (int px = x; px < x + s; px++)
            if (px < x + t || px >= x + s - t || py < y + t || py >= y + s - t)
                put(im, px, py, (px + py) / (3 * t) % 2 ? WHITE : BLACK);
}

/* The vent's mark: a triangle, white in a black outline, around (x, y). */
static void vent_mark(img *im, int x, int y, int t)
{
    triangle(im, x, y - 6 * t, y + 3 * t, 5 * t, BLACK);
    triangle(im, x, y - 4 * t, y + 2 * t, 3 * t, WHITE);
}

int plan_map_draw(const plan_desc *d, uint8_t *rgba, plan_layout *L, char *err, size_t err_len)
{
    const lf_heightmap *hm = d->terrain;
    img im = { rgba, d->w, d->h };
    *L = (plan_layout){ .w = d->w, .h = d->h };
    memset(rgba, 255, (size_t)d->w * d->h * 4);
    int t = d->h >= 1000 ? 2 : 1, pad = 8 * t, ch = 6 * t, lh = 8 * t;
    double ex = hm->nx * hm->cell_m, ey = hm->ny * hm->cell_m;
    L->georeferenced = hm->crs || hm->xll != 0 || hm->yll != 0;
    double ox = L->georeferenced ? hm->xll : 0, oy = L->georeferenced ? hm->yll : 0;
    L->origin[0] = ox, L->origin[1] = oy;

    /* the ticks' values, from the extent alone, so the margins can hold their labels */
    double se = plan_nice_step(ex, 5), sn = plan_nice_step(ey, 5), sl = d->legend_step > 0 ? d->legend_step : plan_nice_step(d->hi - d->lo, 5);
    char buf[128];
    int left_chars = 0, legend_chars = 0;
    L->n_ticks_n = tick_values(oy, oy + ey, sn, L->tick_n_v);
    L->n_ticks_e = tick_values(ox, ox + ex, se, L->tick_e_v);
    L->n_legend_ticks = tick_values(d->lo, d->hi, sl, L->legend_tick_v);
    for (int k = 0; k < L->n_ticks_n; k++) {
        number(buf, sizeof buf, L->tick_n_v[k], sn);
        left_chars = (int)strlen(buf) > left_chars ? (int)strlen(buf) : left_chars;
    }
    for (int k = 0; k < L->n_legend_ticks; k++) {
        number(buf, sizeof buf, L->legend_tick_v[k], sl);
        legend_chars = (int)strlen(buf) > legend_chars ? (int)strlen(buf) : legend_chars;
    }

    /* margins: the title and the northing caption above, the labels left and below, the panel right */
    int tick = 4 * t;
    int top = pad + lh + pad + lh + 4 * t;
    int left = pad + left_chars * ch + 2 * t + tick;
    int bottom = tick + 2 * t + lh + 4 * t + lh + pad;
    int panel = (int)strlen(d->legend) * ch;
    int need = 16 * t + 6 * t + legend_chars * ch;
    panel = panel > need ? panel : need;
    panel = panel > 12 * ch ? panel : 12 * ch;
    panel += 3 * pad;
    int aw = d->w - panel - left - 2 * t, ah = d->h - bottom - top - 2 * t;
    if (aw < 32 || ah < 32) {
        snprintf(err, err_len, "--size %dx%d: too small for the plan map (its frame would be %d x %d pixels)", d->w,
                 d->h, aw, ah);
        return 1;
    }
    double mpp = fmax(ex / aw, ey / ah);
    int fw = (int)ceil(ex / mpp - 1e-6), fh = (int)ceil(ey / mpp - 1e-6);
    int fx0 = left + t + (aw - fw) / 2, fy0 = top + t + (ah - fh) / 2, fx1 = fx0 + fw - 1, fy1 = fy0 + fh - 1;
    L->m_per_px = mpp;
    L->frame[0] = fx0, L->frame[1] = fy0, L->frame[2] = fx1, L->frame[3] = fy1;

    /* the terrain and the map */
    float *shade = hill_shade(hm);
    if (!shade) {
        snprintf(err, err_len, "out of memory");
        return 1;
    }
    double flat = sin(SUN_ALTITUDE_DEG * M_PI / 180); /* the shade of level ground */
    for (int py = fy0; py <= fy1; py++)
        for (int px = fx0; px <= fx1; px++) {
            long c = pixel_cell(hm, L->frame, mpp, px, py);
            if (c < 0 || isnan(hm->z[c]))
                continue;
            double x = (px - fx0 + 0.5) * mpp, y = ey - (py - fy0 + 0.5) * mpp;
            double rel = shade_at(shade, hm, x, y) / flat; /* 1 on level ground */
            float m = d->map[c];
            uint8_t col[3];
            if (!isnan(m) && !(d->skip_zero && m <= 0)) {
                const uint8_t *r = ramp((m - d->lo) / (d->hi - d->lo));
                double f = 0.6 + 0.4 * rel;
                for (int k = 0; k < 3; k++) {
                    double v = floor(r[k] * f + 0.5);
                    col[k] = (uint8_t)(v > 255 ? 255 : v);
                }
            } else {
                double g = floor(255 * fmin(1, 0.35 + 0.5 * rel) + 0.5);
                col[0] = col[1] = col[2] = (uint8_t)g;
            }
            put(&im, px, py, col);
        }
    free(shade);

    /* the frame, its ticks, labels and captions */
    fill(&im, fx0 - t, fy0 - t, fx1 + t, fy0 - 1, BLACK);
    fill(&im, fx0 - t, fy1 + 1, fx1 + t, fy1 + t, BLACK);
    fill(&im, fx0 - t, fy0, fx0 - 1, fy1, BLACK);
    fill(&im, fx1 + 1, fy0, fx1 + t, fy1, BLACK);
    int last_right = -(1 << 30);
    for (int k = 0; k < L->n_ticks_e; k++) {
        int px = (int)floor(fx0 + (L->tick_e_v[k] - ox) / mpp);
        px = px > fx1 ? fx1 : px;
        L->tick_e_x[k] = px;
        fill(&im, px - t / 2, fy1 + t + 1, px - t / 2 + t - 1, fy1 + t + tick, BLACK);
        number(buf, sizeof buf, L->tick_e_v[k], se);
        int w = text_w(buf, t), x = px - w / 2;
        if (x > last_right + 2 * ch) { /* labels that would touch the last one are left out */
            text(&im, x, fy1 + t + tick + 2 * t, buf, t, BLACK);
            last_right = x + w;
        }
    }
    for (int k = 0; k < L->n_ticks_n; k++) {
        int py = (int)floor(fy0 + (oy + ey - L->tick_n_v[k]) / mpp);
        py = py > fy1 ? fy1 : py;
        L->tick_n_y[k] = py;
        fill(&im, fx0 - t - tick, py - t / 2, fx0 - t - 1, py - t / 2 + t - 1, BLACK);
        number(buf, sizeof buf, L->tick_n_v[k], sn);
        text(&im, fx0 - t - tick - 2 * t - text_w(buf, t), py - lh / 2, buf, t, BLACK);
    }
    char cname[96] = "";
    if (hm->crs)
        crs_name(hm->crs, cname, sizeof cname);
    snprintf(buf, sizeof buf, L->georeferenced ? "E (m)%s%s" : "x (m), terrain-local", cname[0] ? ", " : "", cname);
    text(&im, fx0 + (fw - text_w(buf, t)) / 2, fy1 + t + tick + 2 * t + lh + 4 * t, buf, t, BLACK);
    text(&im, pad, fy0 - t - lh - 4 * t, L->georeferenced ? "N (m)" : "y (m)", t, BLACK);
    text(&im, pad, pad, d->title, t, BLACK);

    /* the contours, the vent map, then the vents over them */
    for (int k = 0; k < d->n_contours && k < PLAN_MAX_TICKS; k++) {
        region r = { d->map, (float)d->contours[k], false };
        L->contour_v[k] = d->contours[k];
        L->contour_px[k] = outline(&im, hm, &r, L->frame, mpp, t, false);
        L->n_contours++;
    }
    if (d->vent_map) {
        region r = { d->vent_map, 0, true };
        L->vent_map_px = outline(&im, hm, &r, L->frame, mpp, t, true);
    }

    int (*vents)[2] = d->n_vents ? malloc((size_t)d->n_vents * sizeof *vents) : NULL;
    if (d->n_vents && !vents) {
        snprintf(err, err_len, "out of memory");
        return 1;
    }
    L->vent = vents;
    for (int k = 0; k < d->n_vents; k++) {
        double x = d->vents[2 * k], y = d->vents[2 * k + 1];
        if (!(x >= 0 && x < ex && y >= 0 && y < ey))
            continue;
        int px = (int)floor(fx0 + x / mpp), py = (int)floor(fy0 + (ey - y) / mpp);
        vent_mark(&im, px, py, t);
        vents[L->n_vents][0] = px, vents[L->n_vents][1] = py;
        L->n_vents++;
    }

    /* the panel: north arrow, legend, the vents' key, scale bar */
    int qx = d->w - panel + 2 * pad;
    int hw = 6 * t, cx = qx + hw;
    text(&im, cx - text_w("N", t) / 2, fy0, "N", t, BLACK);
    int tip = fy0 + lh + 3 * t, base = tip + 20 * t;
    triangle(&im, cx, tip, base, hw, BLACK);
    L->north[0] = cx, L->north[1] = tip, L->north[2] = base, L->north[3] = hw;

    int ylt = base + 2 * lh;
    text(&im, qx, ylt, d->legend, t, BLACK);
    int by0 = ylt + lh + 8 * t, bx0 = qx + t, bx1 = bx0 + 16 * t - 1;
    int scale_h = 4 * t + 2 * t + lh, key_h = (d->n_vents ? 12 * t : 0) + (d->vent_map ? 14 * t : 0);
    int avail = fy1 - scale_h - 3 * lh - key_h - by0;
    int hb = fh / 2 < avail ? fh / 2 : avail;
    if (hb < 16) {
        snprintf(err, err_len, "--size %dx%d: too small for the plan map's legend (%d pixels high)", d->w, d->h, hb);
        free(vents);
        L->vent = NULL;
        return 1;
    }
    int by1 = by0 + hb - 1;
    fill(&im, bx0 - t, by0 - t, bx1 + t, by1 + t, BLACK);
    for (int r = 0; r < hb; r++)
        fill(&im, bx0, by0 + r, bx1, by0 + r, ramp(1 - (r + 0.5) / hb));
    L->legend[0] = bx0, L->legend[1] = by0, L->legend[2] = bx1, L->legend[3] = by1;
    for (int k = 0; k < L->n_legend_ticks; k++) {
        double v = L->legend_tick_v[k];
        int y = (int)floor(by0 + (d->hi - v) / (d->hi - d->lo) * hb);
        y = y > by1 ? by1 : y < by0 ? by0 : y;
        L->legend_tick_y[k] = y;
        fill(&im, bx1 + t + 1, y - t / 2, bx1 + 4 * t, y - t / 2 + t - 1, BLACK);
        number(buf, sizeof buf, v, sl);
        text(&im, bx1 + 6 * t, y - lh / 2, buf, t, BLACK);
    }
    int yk = by1 + 2 * lh + 6 * t;
    if (d->n_vents) {
        vent_mark(&im, qx + 5 * t, yk, t);
        text(&im, qx + 12 * t, yk - lh / 2, d->n_vents > 1 ? "vents" : "vent", t, BLACK);
        yk += 14 * t;
    }
    if (d->vent_map) {
        vent_map_key(&im, qx, yk - 5 * t, t);
        text(&im, qx + 12 * t, yk - lh / 2, "vent map", t, BLACK);
    }
    double len_m = nice_floor((panel - 3 * pad) * mpp);
    int len = (int)floor(len_m / mpp + 0.5);
    int sy = fy1 - 4 * t + 1;
    fill(&im, qx, sy, qx + len - 1, fy1, BLACK);
    L->scale[0] = qx, L->scale[1] = sy, L->scale[2] = qx + len - 1;
    L->scale_m = len_m;
    if (len_m >= 1000)
        snprintf(buf, sizeof buf, "%g km", len_m / 1000);
    else
        snprintf(buf, sizeof buf, "%g m", len_m);
    text(&im, qx, sy - 2 * t - lh, buf, t, BLACK);
    return 0;
}

void plan_layout_write(const plan_layout *l, FILE *f)
{
    fprintf(f, "image %d %d\n", l->w, l->h);
    fprintf(f, "frame %d %d %d %d\n", l->frame[0], l->frame[1], l->frame[2], l->frame[3]);
    fprintf(f, "m_per_px %.9g\n", l->m_per_px);
    fprintf(f, "origin_m %.9g %.9g %s\n", l->origin[0], l->origin[1], l->georeferenced ? "dem" : "local");
    fprintf(f, "legend %d %d %d %d\n", l->legend[0], l->legend[1], l->legend[2], l->legend[3]);
    for (int k = 0; k < l->n_legend_ticks; k++)
        fprintf(f, "legend_tick %d %.9g\n", l->legend_tick_y[k], l->legend_tick_v[k]);
    fprintf(f, "scale_bar %d %d %d %.9g\n", l->scale[0], l->scale[1], l->scale[2], l->scale_m);
    fprintf(f, "north_arrow %d %d %d %d\n", l->north[0], l->north[1], l->north[2], l->north[3]);
    for (int k = 0; k < l->n_ticks_e; k++)
        fprintf(f, "tick_e %d %.9g\n", l->tick_e_x[k], l->tick_e_v[k]);
    for (int k = 0; k < l->n_ticks_n; k++)
        fprintf(f, "tick_n %d %.9g\n", l->tick_n_y[k], l->tick_n_v[k]);
    for (int k = 0; k < l->n_vents; k++)
        fprintf(f, "vent %d %d\n", l->vent[k][0], l->vent[k][1]);
    fprintf(f, "vent_map_px %d\n", l->vent_map_px);
    for (int k = 0; k < l->n_contours; k++)
        fprintf(f, "contour %.9g %d\n", l->contour_v[k], l->contour_px[k]);
}

void plan_layout_free(plan_layout *l)
{
    free(l->vent);
    l->vent = NULL;
}
