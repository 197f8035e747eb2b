/* The plan map of `lavaflow render-map --plan` (tools/plan_map.c): a
 * north-up map of a raster over the hill-shaded terrain, drawn on the CPU,
 * with coordinates on the frame, a scale bar, a north arrow, a legend and
 * the vents or the vent map; and the layout of what it drew, in pixels, for the sidecar
 * that --layout writes (docs/FORMATS.md, "render-map"). */
#ifndef LAVAFLOW_PLAN_MAP_H
#define LAVAFLOW_PLAN_MAP_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "lavaflow/lavaflow.h"

#define PLAN_MAX_TICKS 32

typedef struct plan_desc {
    const lf_heightmap *terrain; /* heights, grid, georeference and CRS */
    const float *map;            /* terrain->nx * ny values, row 0 south; NAN: no value */
    double lo, hi;               /* the legend's range: lo is the ramp's first colour, hi its last */
    double legend_step;          /* between the legend's ticks, or 0 for plan_nice_step(hi - lo, 5) */
    bool skip_zero;              /* cells at or below 0 show the terrain (a probability map) */
    const double *contours;      /* n_contours levels: the map's cells at or above each are outlined */
    int n_contours;
    const float *vent_map;       /* NULL, or nx * ny vent-opening weights (NAN: none): the cells
                                    above 0 are outlined */
    const double *vents;         /* n_vents (x, y) pairs, terrain-local metres */
    int n_vents;
    const char *title, *legend;  /* above the map; above the legend's bar */
    int w, h;                    /* the image, pixels */
} plan_desc;

/* Where plan_map_draw put things: pixel columns x from the left, rows y from
 * the top, each box from its first pixel to its last. */
typedef struct plan_layout {
    int w, h;
    int frame[4];        /* the map's pixels (inside the frame's line): x0, y0, x1, y1 */
    double m_per_px;     /* ground metres per pixel, both ways */
    double origin[2];    /* the coordinates of the terrain's south-west corner */
    bool georeferenced;  /* origin and ticks are the DEM's (else terrain-local metres) */
    int legend[4];       /* the ramp's bar: x0, y0 (value hi), x1, y1 (value lo) */
    int n_legend_ticks;
    int legend_tick_y[PLAN_MAX_TICKS];
    double legend_tick_v[PLAN_MAX_TICKS];
    int scale[3];        /* the scale bar: x0, y (its top row), x1 */
    double scale_m;      /* its labelled length */
    int north[4];        /* the north arrow: tip x, tip y, base y, half width at the base */
    int n_ticks_e, n_ticks_n;
    int tick_e_x[PLAN_MAX_TICKS], tick_n_y[PLAN_MAX_TICKS];
    double tick_e_v[PLAN_MAX_TICKS], tick_n_v[PLAN_MAX_TICKS];
    int vent_map_px;     /* pixels of the vent map's outline */
    int n_contours;      /* the contours drawn: their levels, and their lines' pixels */
    double contour_v[PLAN_MAX_TICKS];
    int contour_px[PLAN_MAX_TICKS];
    int n_vents;         /* the vents drawn (those on the terrain) */
    int (*vent)[2];      /* their marks' centres: n_vents (x, y), owned (plan_layout_free) */
} plan_layout;

/* A step of 1, 2 or 5 times a power of ten near span / n: the ticks' (the
 * legend's with n = 5). */
double plan_nice_step(double span, int n);

/* Draws the map into rgba (w * h * 4 bytes, opaque). 0, or 1 with err
 * filled (an image too small for the frame, out of memory). */
int plan_map_draw(const plan_desc *d, uint8_t *rgba, plan_layout *layout, char *err, size_t err_len);

/* The layout as lines "NAME VALUE...": the sidecar of --layout. */
void plan_layout_write(const plan_layout *l, FILE *f);

void plan_layout_free(plan_layout *l);

#endif
