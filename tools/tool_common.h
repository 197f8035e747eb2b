/*
 * What the tools share (the runner lavaflow.c and its subcommands, the
 * viewer view.c, the bench): the clock, the library log callback with its
 * held-back error line, the option parsers (tool_option_value, --size,
 * --camera, --time (tool_parse_time), tool_parse_levels for --contours and
 * --outline-levels, HUD text), the scene chain (load, validate, terrain,
 * vent check), the camera framing a box or the lava itself (tool_lava_box,
 * tool_camera_frame_box, tool_camera_frame_lava) and lavapipe's thread
 * count.
 * Header-only (static inline), so each executable gets its own copy and no
 * build rule changes.
 */
#ifndef LAVAFLOW_TOOL_COMMON_H
#define LAVAFLOW_TOOL_COMMON_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "lavaflow/lavaflow.h"

static inline double tool_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* lavapipe runs compute on LP_NUM_THREADS threads and defaults to one on a
 * 2-core machine (measured: 32k particles, 85 ms per step with 1, 47 ms with
 * 2). Unless the user chose, use every online core, at most 32; other
 * drivers ignore the variable. The library leaves the environment alone, so
 * this is the tool's call, made before lavapipe starts (lf_context_create). */
static inline void tool_lavapipe_threads(void)
{
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (!getenv("LP_NUM_THREADS") && ncpu > 1) {
        char v[16];
        snprintf(v, sizeof v, "%ld", ncpu > 32 ? 32 : ncpu);
        setenv("LP_NUM_THREADS", v, 0);
    }
}

/* The library reads no environment variable; the tools map theirs onto its
 * desc fields: tool_context_env sets LAVAFLOW_DEVICE (lf_context_desc.device:
 * an index or name substring) and LAVAFLOW_VALIDATION=1
 * (lf_context_desc.validation); the run command and the bench, whose tables
 * measure it, map LAVAFLOW_FULL_BARRIERS=1 onto lf_sim_desc.full_barriers. */
static inline bool tool_env_true(const char *name)
{
    const char *v = getenv(name);
    return v && *v && strcmp(v, "0") != 0;
}

static inline void tool_context_env(lf_context_desc *cd)
{
    cd->validation = cd->validation || tool_env_true("LAVAFLOW_VALIDATION");
    if (!cd->device)
        cd->device = getenv("LAVAFLOW_DEVICE");
}

/* A usage error of a lavaflow subcommand: "PREFIX: MESSAGE (see HELP)" on
 * one line of stderr; returns the usage exit status, 2. */
static inline int tool_usage_error(const char *prefix, const char *help, const char *fmt, const char *arg)
{
    fprintf(stderr, "%s: ", prefix);
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (see %s)\n", help);
    return 2;
}

/* ---------------------------------------------------------------- logging */

/* The library's error messages are held back: if the call then fails, the
 * message becomes the one error line (tool_lib_error); if it succeeds,
 * tool_flush_pending shows it as a warning. Warnings are shown at once. */
typedef struct tool_log {
    const char *prefix;      /* "lavaflow" or "lavaflow-view": each line starts "PREFIX: " */
    char pending[1024];
    bool silent;             /* after a failure: the error line must stay the last line */
    bool validation_at_once; /* "validation..." messages are counted and shown at once, not held */
    uint32_t validation;     /* those messages seen, including any at shutdown */
} tool_log;

static inline void tool_flush_pending(tool_log *ls)
{
    if (ls->pending[0])
        fprintf(stderr, "%s: warning: %s\n", ls->prefix, ls->pending);
    ls->pending[0] = '\0';
}

/* The lf_log_fn for lf_context_desc.log, with a tool_log as its user pointer. */
static inline void tool_log_cb(void *user, lf_log_level level, const char *msg)
{
    tool_log *ls = user;
    if (ls->silent)
        return;
    if (ls->validation_at_once && !strncmp(msg, "validation", 10)) {
        ls->validation++;
        fprintf(stderr, "%s: %s\n", ls->prefix, msg);
    } else if (level == LF_LOG_ERROR) {
        tool_flush_pending(ls);
        snprintf(ls->pending, sizeof ls->pending, "%s", msg);
    } else if (level == LF_LOG_WARN) {
        fprintf(stderr, "%s: warning: %s\n", ls->prefix, msg);
    }
}

/* A failed library call as the error message "WHAT: <held message or the
 * result's name>" (just the message when what is NULL) into err; the held
 * message is used up. */
static inline void tool_lib_error(tool_log *ls, lf_result r, const char *what, char *err, size_t err_len)
{
    const char *msg = ls->pending[0] ? ls->pending : lf_result_string(r);
    if (what)
        snprintf(err, err_len, "%s: %s", what, msg);
    else
        snprintf(err, err_len, "%s", msg);
    ls->pending[0] = '\0';
}

/* ---------------------------------------------------------------- options */

/* Matches "--name VALUE" and "--name=VALUE" at argv[*i]: 1 with *value set
 * (*i advanced past a separate VALUE), 0 for another option, -1 when VALUE
 * is missing. */
static inline int tool_option_value(int argc, char **argv, int *i, const char *name, const char **value)
{
    size_t n = strlen(name);
    const char *a = argv[*i];
    if (strncmp(a, name, n))
        return 0;
    if (a[n] == '=') {
        *value = a + n + 1;
        return 1;
    }
    if (a[n] != '\0')
        return 0;
    if (*i + 1 >= argc)
        return -1;
    *value = argv[++*i];
    return 1;
}

/* "WxH" (or "WXH"), decimal digits only, each in [lo, hi]. */
static inline bool tool_parse_size(const char *v, unsigned long lo, unsigned long hi, uint32_t *w, uint32_t *h)
{
    char *end = NULL;
    if (!(v[0] >= '0' && v[0] <= '9'))
        return false;
    unsigned long a = strtoul(v, &end, 10);
    if ((*end != 'x' && *end != 'X') || !(end[1] >= '0' && end[1] <= '9'))
        return false;
    unsigned long b = strtoul(end + 1, &end, 10);
    if (*end || a < lo || b < lo || a > hi || b > hi)
        return false;
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return true;
}

/* Copies a user's text (a file name, a title) into a HUD string of n bytes,
 * bytes outside printable ASCII as '?': in a HUD string 128..159 draw the
 * map ramp's cells (lf_renderer_set_overlay). */
static inline void tool_hud_text(char *out, size_t n, const char *text)
{
    size_t k = 0;
    for (; text[k] && k + 1 < n; k++)
        out[k] = text[k] >= 32 && text[k] <= 126 ? text[k] : '?';
    if (n)
        out[k] = 0;
}

/* "YAW,PITCH[,ZOOM]" (degrees; 0 < PITCH < 90; ZOOM 1..1000, default 1):
 * the --camera value of the tools that render. */
static inline bool tool_parse_camera(const char *v, double *yaw, double *pitch, double *zoom)
{
    char *end = NULL;
    double y = strtod(v, &end), p = 0, z = 1;
    bool ok = end != v && *end == ',';
    if (ok) {
        const char *q = end + 1;
        p = strtod(q, &end);
        ok = end != q && (*end == ',' || !*end);
    }
    if (ok && *end == ',') {
        const char *q = end + 1;
        z = strtod(q, &end);
        ok = end != q && !*end;
    }
    if (!ok || !isfinite(y) || !(p > 0 && p < 90) || !(z >= 1 && z <= 1000))
        return false;
    *yaw = y, *pitch = p, *zoom = z;
    return true;
}

/* src/util.h's, declared here since the viewer, which includes this header,
 * sees only the public include path: whether next may follow prev in a list
 * of levels, the scene's [ensemble] lists' rule. */
bool lf_level_follows(double prev, double next);

/* "day" or "night" (NULL: neither): the --time value of the tools that
 * render, into *t; false for anything else. */
static inline bool tool_parse_time(const char *v, lf_time_of_day *t)
{
    if (v && !strcmp(v, "day"))
        *t = LF_TIME_DAY;
    else if (v && !strcmp(v, "night"))
        *t = LF_TIME_NIGHT;
    else
        return false;
    return true;
}

/* "L,L,...": at most max finite levels, each following the last as
 * lf_level_follows says (greater, and differing in its %g, the form maps and
 * features are labelled with), into v; their count, or -1 (the --contours
 * and --outline-levels lists). */
static inline int tool_parse_levels(const char *s, double *v, int max)
{
    for (int n = 0;;) {
        char *end;
        double x = strtod(s, &end);
        if (end == s || !isfinite(x) || n == max)
            return -1;
        if (n && !lf_level_follows(v[n - 1], x))
            return -1;
        v[n++] = x;
        if (*end == '\0')
            return n;
        if (*end != ',')
            return -1;
        s = end + 1;
    }
}

/* ---------------------------------------------------------------- the scene */

/* Whether raster m lies on terrain t's grid: 0 when it does, 1 when its
 * size or cell differ, 2 when its south-west corner does (by more than a
 * hundredth of a cell: corners written as %.10g text), where both are
 * georeferenced (a corner other than 0 0, or a CRS); a raster without a
 * georeference is taken as on the terrain's grid. */
static inline int tool_grid_mismatch(const lf_heightmap *m, const lf_heightmap *t)
{
    if (m->nx != t->nx || m->ny != t->ny || fabs(m->cell_m - t->cell_m) > 1e-9 * t->cell_m)
        return 1;
    bool m_geo = m->xll != 0 || m->yll != 0 || m->crs, t_geo = t->xll != 0 || t->yll != 0 || t->crs;
    double tol = 0.01 * t->cell_m;
    return m_geo && t_geo && (fabs(m->xll - t->xll) > tol || fabs(m->yll - t->yll) > tol) ? 2 : 0;
}

/* A raster of weights for the terrain hm (a vent-opening map: [ensemble]
 * vent_raster, render-map --vent-map) onto hm's grid: read as it is when it
 * is on that grid (tool_grid_mismatch), else (a build with GDAL)
 * resampled onto it by lf_raster_resample, which also takes what
 * lf_terrain_build refuses (a geographic CRS). what names the key or option
 * in the errors. 0 on success; out is freed with lf_heightmap_free either way. */
static inline int tool_raster_onto_terrain(const char *path, const lf_heightmap *hm, const char *what, lf_heightmap *out,
                                           char *err, size_t err_len)
{
    lf_terrain_desc d = { .source = LF_TERRAIN_FILE };
    *out = (lf_heightmap){ 0 };
    if (strlen(path) >= sizeof d.path) {
        snprintf(err, err_len, "%s: path too long", what);
        return 1;
    }
    snprintf(d.path, sizeof d.path, "%s", path);
    if (lf_terrain_build(&d, out, err, err_len)) {
        lf_heightmap_free(out);
        if (!lf_have_gdal())
            return 1;
        char err2[512];
        return lf_raster_resample(path, hm, out, err2, sizeof err2) ? 1 : 0;
    }
    if (!tool_grid_mismatch(out, hm))
        return 0;
    if (!lf_have_gdal()) {
        snprintf(err, err_len, "%s: %s: %d x %d cells of %g m, not the terrain's %d x %d cells of %g m (a build with GDAL "
                 "resamples it)", path, what, out->nx, out->ny, out->cell_m, hm->nx, hm->ny, hm->cell_m);
        lf_heightmap_free(out);
        return 1;
    }
    lf_heightmap_free(out);
    return lf_raster_resample(path, hm, out, err, err_len) ? 1 : 0;
}

/* Vents outside a file terrain can only be caught once its extent is known:
 * the library's check against the grid built (lf_sim_create runs it too). */
static inline int tool_check_vents(const lf_scene *scene, const lf_heightmap *hm, const char *scene_path, char *err,
                                   size_t err_len)
{
    return lf_scene_validate_terrain(scene, hm, scene_path, err, err_len) != LF_SUCCESS;
}

/* Loads SCENE.ini with the --set overrides, validates it, builds its terrain,
 * makes the positions given in its CRS terrain-local (lf_scene_georeference)
 * and checks the vents against it. 0, or 1 with the one-line message in err
 * (terrain may then hold a grid: lf_heightmap_free it either way). */
static inline int tool_load_scene(const char *scene_path, const char *const *sets, int n_sets, lf_scene *scene,
                                  lf_heightmap *terrain, char *err, size_t err_len)
{
    lf_result r = lf_scene_load(scene, scene_path, sets, n_sets, err, err_len);
    if (!r)
        r = lf_scene_validate(scene, scene_path, err, err_len);
    if (!r)
        r = lf_terrain_build(&scene->terrain, terrain, err, err_len);
    /* vents given in the DEM's CRS become terrain-local once its corner is known */
    if (!r)
        r = lf_scene_georeference(scene, terrain, scene_path, err, err_len);
    if (r)
        return 1;
    return tool_check_vents(scene, terrain, scene_path, err, err_len);
}

/* ---------------------------------------------------------------- framing the lava */

/* Grows box (x0, y0, x1, y1 in terrain-local metres; x0 > x1 when empty) to
 * hold every texel with lava, read into thick (nx * ny floats); the read's
 * result. */
static inline lf_result tool_lava_box(lf_sim *sim, const lf_heightmap *hm, float *thick, double box[4])
{
    lf_result r = lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick);
    if (r != LF_SUCCESS)
        return r;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++)
            if (thick[(size_t)j * hm->nx + i] > 0) {
                double x = i * hm->cell_m, y = j * hm->cell_m;
                if (box[0] > box[2]) {
                    box[0] = x, box[1] = y, box[2] = x + hm->cell_m, box[3] = y + hm->cell_m;
                    continue;
                }
                box[0] = x < box[0] ? x : box[0];
                box[1] = y < box[1] ? y : box[1];
                box[2] = x + hm->cell_m > box[2] ? x + hm->cell_m : box[2];
                box[3] = y + hm->cell_m > box[3] ? y + hm->cell_m : box[3];
            }
    return LF_SUCCESS;
}

/* Points cam (keeping its yaw, pitch and field of view) at box, padded by a
 * quarter of its size and at least 10 cells, so the box's bounding sphere
 * fills most of the view; an empty box frames 20 cells around the first
 * vent. */
static inline void tool_camera_frame_box(const lf_scene *scene, const lf_heightmap *hm, const double box_in[4],
                                         lf_camera *cam)
{
    double b[4] = { box_in[0], box_in[1], box_in[2], box_in[3] };
    if (b[0] > b[2]) {
        double vx = scene->n_vents ? scene->vents[0].x_m : 0.5 * hm->nx * hm->cell_m;
        double vy = scene->n_vents ? scene->vents[0].y_m : 0.5 * hm->ny * hm->cell_m;
        b[0] = vx, b[1] = vy, b[2] = vx, b[3] = vy;
    }
    double pad_x = 0.25 * (b[2] - b[0]), pad_y = 0.25 * (b[3] - b[1]), pad_min = 10 * hm->cell_m;
    pad_x = pad_x > pad_min ? pad_x : pad_min;
    pad_y = pad_y > pad_min ? pad_y : pad_min;
    b[0] -= pad_x, b[2] += pad_x, b[1] -= pad_y, b[3] += pad_y;
    double cx = 0.5 * (b[0] + b[2]), cy = 0.5 * (b[1] + b[3]);
    /* the highest terrain in the box, so a flank in front does not hide the lava */
    float zmax = -INFINITY, zmin = INFINITY;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            double x = (i + 0.5) * hm->cell_m, y = (j + 0.5) * hm->cell_m;
            float z = hm->z[(size_t)j * hm->nx + i];
            if (x < b[0] || x > b[2] || y < b[1] || y > b[3] || !isfinite(z))
                continue;
            zmax = z > zmax ? z : zmax;
            zmin = z < zmin ? z : zmin;
        }
    if (!(zmax >= zmin))
        zmin = zmax = 0;
    double dx = b[2] - b[0], dy = b[3] - b[1], dz = zmax - zmin;
    double fov = cam->fov_y_deg > 0 ? cam->fov_y_deg : 45;
    cam->target_m[0] = cx;
    cam->target_m[1] = cy;
    cam->target_m[2] = 0.5 * (zmin + zmax);
    cam->distance_m = 0.5 * sqrt(dx * dx + dy * dy + dz * dz) / sin(0.5 * fov * 3.14159265358979323846 / 180);
}

#define TOOL_AUTO_FILL 0.6 /* --camera auto: the lava's extent over the frame's */

/* Aims cam (keeping its pitch and field of view) at the lava of thick
 * (nx * ny floats, > 0 where there is lava) and the box of the lava seen
 * so far (tool_lava_box; x0 > x1: none), for a view of aspect width /
 * height: across the lava's long axis (the principal axis of its texels,
 * weighted by thickness; of the two sides, the one nearer cam's yaw), a
 * lava within 1.5 : 1 of round from cam's own yaw; the target at the
 * middle of the lava's extent, the eye as near as lets the extent along
 * the axis fill TOOL_AUTO_FILL of the width and its depth, foreshortened
 * by the pitch, with its height range, that of the height. Without lava:
 * tool_camera_frame_box. */
static inline void tool_camera_frame_lava(const lf_scene *scene, const lf_heightmap *hm, const float *thick, const double box[4],
                                          double aspect, lf_camera *cam)
{
    double c = hm->cell_m, w = 0, mx = 0, my = 0;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            float h = thick[(size_t)j * hm->nx + i];
            if (h > 0)
                w += h, mx += h * (i + 0.5) * c, my += h * (j + 0.5) * c;
        }
    if (!(w > 0)) {
        tool_camera_frame_box(scene, hm, box, cam);
        return;
    }
    mx /= w, my /= w;
    double sxx = 0, syy = 0, sxy = 0;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            float h = thick[(size_t)j * hm->nx + i];
            if (h > 0) {
                double dx = (i + 0.5) * c - mx, dy = (j + 0.5) * c - my;
                sxx += h * dx * dx, syy += h * dy * dy, sxy += h * dx * dy;
            }
        }
    const double pi = 3.14159265358979323846, deg = pi / 180;
    double tr = sxx + syy, det = sxx * syy - sxy * sxy, disc = sqrt(fmax(0.25 * tr * tr - det, 0));
    double l1 = 0.5 * tr + disc, l2 = fmax(0.5 * tr - disc, 1e-12);
    double yaw = cam->yaw_deg;
    if (l1 > 1.5 * 1.5 * l2) {
        /* look across the axis, from the side nearer the current yaw */
        double axis = 0.5 * atan2(2 * sxy, sxx - syy) / deg;
        double a = axis + 90, b = axis - 90;
        double da = fabs(remainder(a - yaw, 360)), db = fabs(remainder(b - yaw, 360));
        yaw = da <= db ? a : b;
    }
    /* the extent along the screen's horizontal (u) and into it (v), with the box seen so far */
    double ux = -sin(yaw * deg), uy = cos(yaw * deg), vx = -uy, vy = ux;
    double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
    float z0 = INFINITY, z1 = -INFINITY;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            size_t k = (size_t)j * hm->nx + i;
            if (!(thick[k] > 0))
                continue;
            for (int q = 0; q < 4; q++) {
                double x = (i + (q & 1)) * c, y = (j + (q >> 1)) * c, u = x * ux + y * uy, v = x * vx + y * vy;
                u0 = fmin(u0, u), u1 = fmax(u1, u), v0 = fmin(v0, v), v1 = fmax(v1, v);
            }
            float zt = isfinite(hm->z[k]) ? hm->z[k] : 0;
            z0 = fminf(z0, zt), z1 = fmaxf(z1, zt + thick[k]);
        }
    for (int q = 0; box[0] <= box[2] && q < 4; q++) {
        double x = box[(q & 1) ? 2 : 0], y = box[(q >> 1) ? 3 : 1], u = x * ux + y * uy, v = x * vx + y * vy;
        u0 = fmin(u0, u), u1 = fmax(u1, u), v0 = fmin(v0, v), v1 = fmax(v1, v);
    }
    double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
    double fov = cam->fov_y_deg > 0 ? cam->fov_y_deg : 45, t = tan(0.5 * fov * deg);
    double pitch = cam->pitch_deg * deg;
    double half_w = 0.5 * (u1 - u0) / TOOL_AUTO_FILL, half_h = 0.5 * ((v1 - v0) * sin(pitch) + (z1 - z0) * cos(pitch)) / TOOL_AUTO_FILL;
    double d = fmax(half_w / (t * aspect), half_h / t);
    cam->yaw_deg = remainder(yaw, 360);
    cam->target_m[0] = um * ux + vm * vx;
    cam->target_m[1] = um * uy + vm * vy;
    cam->target_m[2] = 0.5 * (z0 + z1);
    cam->distance_m = fmax(d, 3 * c);
}

#endif
