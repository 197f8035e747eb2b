/*
 * lavaflow render-map: a raster on the terrain's grid (an ensemble's
 * probability, exceedance or arrival map) over the terrain, with a legend,
 * into one PNG. By default a perspective view by the built-in renderer, the
 * terrain sun-lit with its shadows: the [0, 1] raster goes to the GPU as the
 * renderer's overlay image (lf_renderer_set_overlay) and is coloured by the
 * terrain shader. With
 * --plan a north-up plan map drawn on the CPU (tools/plan_map.c), with
 * coordinates, scale bar, north arrow, legend and vents; no Vulkan device is
 * used. Documented in docs/FORMATS.md, "render-map"; bad input is one line
 * and a non-zero exit before anything is written.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lavaflow/lavaflow.h"
#include "output.h"
#include "tool_common.h"
#include "plan_map.h"
#include "render_map.h"

#define MAP_MAX_SIDE 16384
#define LEGEND_CELLS 32 /* HUD bytes 128..159: the ramp from 0 to 1 */

static const char render_map_usage[] =
    "usage: lavaflow render-map SCENE.ini|DEM --map MAP --out FILE.png [--set SECTION.KEY=VALUE]...\n"
    "                           [--size WxH] [--camera YAW,PITCH[,ZOOM]] [--title TEXT] [--quiet]\n"
    "       lavaflow render-map SCENE.ini|DEM --map MAP --out FILE.png --plan [--range LO,HI]\n"
    "                           [--legend TEXT] [--contours P,P,...] [--vents FILE.csv] [--vent-map RASTER]\n"
    "                           [--layout FILE.txt] [--set ...] [--size WxH] [--title TEXT] [--quiet]\n"
    "\n"
    "Draws MAP (a raster on the terrain's grid, values in [0, 1] or NODATA, e.g. an\n"
    "ensemble's probability.asc or .tif) over the scene's terrain (or the DEM file's),\n"
    "sun-lit with its shadows, with a legend, and writes FILE.png (8-bit RGB). Cells\n"
    "above 0 are coloured from pale yellow (just above 0) through orange and red to dark\n"
    "crimson (1); cells at 0 or NODATA show the bare terrain.\n"
    "\n"
    "  --map MAP              the raster (.asc, or what the terrain loader reads)\n"
    "  --out FILE.png         the image, written atomically (its folder is created)\n"
    "  --set SECTION.KEY=VAL  override a key of SCENE.ini (e.g. terrain.source)\n"
    "  --size WxH             image size in pixels (default 1280x1024)\n"
    "  --camera YAW,PITCH[,ZOOM]  orbit angles in degrees (default -90,60: from the\n"
    "                         south, north up) and ZOOM x closer, towards the centre of\n"
    "                         the cells above 0\n"
    "  --title TEXT           the HUD's first line (default: MAP's file name)\n"
    "  --quiet                no progress line\n"
    "\n"
    "--plan draws a north-up plan map on the CPU instead (no Vulkan device): the terrain\n"
    "hill-shaded in grey, MAP's cells coloured by the viridis ramp, the DEM's coordinates (or\n"
    "terrain-local metres) on the frame, a north arrow, a scale bar, a legend with ticks and\n"
    "the vents or a vent map. MAP may then hold any values (e.g. arrival_p50's seconds).\n"
    "  --range LO,HI          the legend's range (default 0,1 for a map within [0, 1], whose\n"
    "                         cells at 0 show the terrain; else MAP's smallest to largest value,\n"
    "                         widened to the legend's ticks)\n"
    "  --legend TEXT          the legend's caption (default 'probability', or 'value')\n"
    "  --contours P,P,...     black lines around the cells at or above each level (as an\n"
    "                         ensemble's outlines.geojson at those levels)\n"
    "  --vents FILE.csv       mark the vents of an ensemble's members.csv (vent_x_m, vent_y_m)\n"
    "                         instead of SCENE.ini's\n"
    "  --vent-map RASTER      outline the cells of weight above 0 of a vent-opening map (e.g. the\n"
    "                         scene's [ensemble] vent_raster), resampled as the ensemble does\n"
    "  --layout FILE.txt      also write where the frame, legend, scale bar, north arrow,\n"
    "                         ticks and vents were drawn, in pixels\n";

typedef struct rm_state {
    const char *terrain_arg, *map_path, *out_path, *title;
    bool plan, range_set;
    double lo, hi;
    const char *legend, *vents_path, *vent_map_path, *layout_path;
    double contours[16];
    int n_contours;
    double *vents; /* the plan's vents: n_vents (x, y) pairs */
    int n_vents;
    const char **sets;
    int n_sets;
    bool quiet;
    uint32_t w, h;
    bool camera_set;
    double yaw, pitch, zoom;
    char err[2048];
    tool_log log;
    lf_scene scene;
    lf_heightmap terrain, map, vent_map;
    lf_outdir out, layout_out;
    lf_context *ctx;
    lf_sim *sim;
    lf_renderer *renderer;
    uint8_t *rgba;
} rm_state;

static int usage_error(const char *fmt, const char *arg)
{
    return tool_usage_error("lavaflow", "lavaflow render-map --help", fmt, arg);
}

static int lib_fail(rm_state *S, lf_result r, const char *what)
{
    tool_lib_error(&S->log, r, what, S->err, sizeof S->err);
    return 1;
}

static bool ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcmp(s + n - m, suffix);
}

/* The terrain: SCENE.ini with its overrides, or a DEM file as a scene's
 * terrain.source (then the --set keys, e.g. terrain.cell_m, follow it). */
static int load_terrain(rm_state *S)
{
    bool scene_file = ends_with(S->terrain_arg, ".ini");
    const char **sets = calloc((size_t)S->n_sets + 1, sizeof *sets);
    static char source[LF_PATH_MAX + 32];
    if (!sets) {
        snprintf(S->err, sizeof S->err, "out of memory");
        return 1;
    }
    int n = 0;
    if (!scene_file) {
        snprintf(source, sizeof source, "terrain.source=%s", S->terrain_arg);
        sets[n++] = source;
    }
    for (int k = 0; k < S->n_sets; k++)
        sets[n++] = S->sets[k];
    const char *path = scene_file ? S->terrain_arg : NULL;
    lf_result r = lf_scene_load(&S->scene, path, sets, n, S->err, sizeof S->err);
    if (!r)
        r = lf_scene_validate(&S->scene, path ? path : S->terrain_arg, S->err, sizeof S->err);
    if (!r)
        r = lf_terrain_build(&S->scene.terrain, &S->terrain, S->err, sizeof S->err);
    /* vents given in the DEM's CRS become terrain-local (the plan marks them) */
    if (!r && scene_file)
        r = lf_scene_georeference(&S->scene, &S->terrain, path, S->err, sizeof S->err);
    free(sets);
    return r ? 1 : 0;
}

/* A raster on the terrain's grid (tool_grid_mismatch): --map. */
static int load_grid(rm_state *S, const char *path, const char *option, lf_heightmap *out)
{
    lf_terrain_desc d = { .source = LF_TERRAIN_FILE };
    if (strlen(path) >= sizeof d.path) {
        snprintf(S->err, sizeof S->err, "%s: path too long", option);
        return 1;
    }
    snprintf(d.path, sizeof d.path, "%s", path);
    if (lf_terrain_build(&d, out, S->err, sizeof S->err))
        return 1;
    const lf_heightmap *t = &S->terrain, *m = out;
    int mismatch = tool_grid_mismatch(m, t);
    if (mismatch == 1) {
        snprintf(S->err, sizeof S->err, "%s: %d x %d cells of %g m, not the terrain's %d x %d cells of %g m", path, m->nx,
                 m->ny, m->cell_m, t->nx, t->ny, t->cell_m);
        return 1;
    }
    if (mismatch == 2) {
        snprintf(S->err, sizeof S->err, "%s: south-west corner %.10g %.10g, not the terrain's %.10g %.10g", path, m->xll,
                 m->yll, t->xll, t->yll);
        return 1;
    }
    return 0;
}

/* The first value of hm (in the file's order, north row first, so the
 * first named is the file's) that is not NODATA and fails ok, as its
 * column and row; false when none does. */
static bool first_bad(const lf_heightmap *hm, bool (*ok)(float), int *col, int *row, float *v)
{
    for (*row = 0; *row < hm->ny; ++*row)
        for (*col = 0; *col < hm->nx; ++*col) {
            *v = hm->z[(size_t)(hm->ny - 1 - *row) * hm->nx + *col];
            if (!isnan(*v) && !ok(*v))
                return true;
        }
    return false;
}

static bool is_unit(float v)
{
    return v >= 0.0f && v <= 1.0f;
}

static bool is_finite(float v)
{
    return isfinite(v);
}

static bool is_weight(float v)
{
    return v >= 0.0f && isfinite(v);
}

/* The map on the terrain's grid, every value in [0, 1] or NODATA (a plan
 * map: any finite value or NODATA); the vent map's weights >= 0 or NODATA. */
static int load_map(rm_state *S)
{
    int col, row;
    float v;
    if (load_grid(S, S->map_path, "--map", &S->map))
        return 1;
    if (first_bad(&S->map, S->plan ? is_finite : is_unit, &col, &row, &v)) {
        snprintf(S->err, sizeof S->err, "%s: value %g in column %d of row %d (north row 0) is %s", S->map_path,
                 (double)v, col, row, S->plan ? "not finite" : "outside [0, 1]");
        return 1;
    }
    if (!S->vent_map_path)
        return 0;
    if (tool_raster_onto_terrain(S->vent_map_path, &S->terrain, "--vent-map", &S->vent_map, S->err, sizeof S->err))
        return 1;
    if (first_bad(&S->vent_map, is_weight, &col, &row, &v)) {
        snprintf(S->err, sizeof S->err, "%s: weight %g in column %d of row %d (north row 0) is not >= 0",
                 S->vent_map_path, (double)v, col, row);
        return 1;
    }
    return 0;
}

/* The whole terrain from the south, or with --camera the given angles and
 * ZOOM times closer, towards the centre of the map's cells above 0. */
static void map_camera(const rm_state *S, lf_camera *cam)
{
    lf_camera_frame_terrain(S->sim, cam);
    cam->yaw_deg = S->camera_set ? S->yaw : -90;
    cam->pitch_deg = S->camera_set ? S->pitch : 60;
    double zoom = S->camera_set ? S->zoom : 1;
    if (zoom <= 1)
        return;
    const lf_heightmap *m = &S->map, *t = &S->terrain;
    double sx = 0, sy = 0, sz = 0, n = 0;
    for (int j = 0; j < m->ny; j++)
        for (int i = 0; i < m->nx; i++) {
            size_t c = (size_t)j * m->nx + i;
            if (m->z[c] > 0 && isfinite(t->z[c])) {
                sx += (i + 0.5) * t->cell_m, sy += (j + 0.5) * t->cell_m, sz += t->z[c], n++;
            }
        }
    double f = 1 - 1 / zoom;
    cam->distance_m /= zoom;
    if (n > 0) {
        cam->target_m[0] += f * (sx / n - cam->target_m[0]);
        cam->target_m[1] += f * (sy / n - cam->target_m[1]);
        cam->target_m[2] += f * (sz / n - cam->target_m[2]);
    }
}

/* Opens PATH through the output directory of its folder (od): whole or not
 * at all; *name gets its file name. */
static FILE *open_output(rm_state *S, lf_outdir *od, const char *path, const char **name)
{
    char dir[LF_PATH_MAX];
    const char *slash = strrchr(path, '/');
    *name = slash ? slash + 1 : path;
    if (slash)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path) > 0 ? (int)(slash - path) : 1, path);
    else
        snprintf(dir, sizeof dir, ".");
    if (lf_outdir_open(od, dir, S->err, sizeof S->err))
        return NULL;
    return lf_outdir_create(od, *name, false, S->err, sizeof S->err);
}

/* FILE.png from S->rgba. */
static int write_png(rm_state *S)
{
    const char *name;
    FILE *f = open_output(S, &S->out, S->out_path, &name);
    if (!f)
        return 1;
    if (lf_write_png_rgb(f, S->rgba, (int)S->w, (int)S->h)) {
        /* the caller's lf_outdir_abort removes the temporary file: FILE stays as it was */
        snprintf(S->err, sizeof S->err, "%s: PNG encoding failed", S->out_path);
        return 1;
    }
    if (lf_outdir_close(&S->out, f, name, S->err, sizeof S->err))
        return 1;
    lf_outdir_finish(&S->out, NULL);
    return 0;
}

/* --vents FILE.csv: the (vent_x_m, vent_y_m) of each row, each distinct
 * position once, in the order first met. */
static int load_vents_csv(rm_state *S)
{
    FILE *f = fopen(S->vents_path, "r");
    if (!f) {
        snprintf(S->err, sizeof S->err, "%s: cannot open: %s", S->vents_path, strerror(errno));
        return 1;
    }
    char line[4096];
    int ix = -1, iy = -1, ln = 0, rc = 0, cap = 0;
    while (!rc && fgets(line, sizeof line, f)) {
        ln++;
        line[strcspn(line, "\r\n")] = '\0';
        if (!line[0])
            continue;
        double x = NAN, y = NAN;
        int col = 0;
        for (char *tok = line, *next; tok; tok = next, col++) {
            next = strchr(tok, ',');
            if (next)
                *next++ = '\0';
            if (ln == 1) {
                ix = !strcmp(tok, "vent_x_m") ? col : ix;
                iy = !strcmp(tok, "vent_y_m") ? col : iy;
            } else if (col == ix || col == iy) {
                char *end;
                double v = strtod(tok, &end);
                if (end == tok || *end || !isfinite(v)) {
                    snprintf(S->err, sizeof S->err, "%s:%d: column %d: not a number: '%.40s'", S->vents_path, ln,
                             col + 1, tok);
                    rc = 1;
                    break;
                }
                *(col == ix ? &x : &y) = v;
            }
        }
        if (rc)
            break;
        if (ln == 1) {
            if (ix < 0 || iy < 0) {
                snprintf(S->err, sizeof S->err, "%s:1: no vent_x_m and vent_y_m columns (an ensemble's members.csv has them)",
                         S->vents_path);
                rc = 1;
            }
            continue;
        }
        if (isnan(x) || isnan(y)) {
            snprintf(S->err, sizeof S->err, "%s:%d: fewer columns than the header's", S->vents_path, ln);
            rc = 1;
            break;
        }
        bool seen = false;
        for (int k = 0; k < S->n_vents && !seen; k++)
            seen = S->vents[2 * k] == x && S->vents[2 * k + 1] == y;
        if (seen)
            continue;
        if (S->n_vents == cap) {
            cap = cap ? 2 * cap : 64;
            double *nv = realloc(S->vents, (size_t)cap * 2 * sizeof *nv);
            if (!nv) {
                snprintf(S->err, sizeof S->err, "out of memory");
                rc = 1;
                break;
            }
            S->vents = nv;
        }
        S->vents[2 * S->n_vents] = x, S->vents[2 * S->n_vents + 1] = y;
        S->n_vents++;
    }
    fclose(f);
    if (!rc && ln == 0) {
        snprintf(S->err, sizeof S->err, "%s: empty (an ensemble's members.csv has a header and a row per member)",
                 S->vents_path);
        rc = 1;
    }
    return rc;
}

/* --plan: the plan map on the CPU, and with --layout its layout. */
static int render_plan(rm_state *S)
{
    const lf_heightmap *t = &S->terrain, *m = &S->map;
    double lo = S->lo, hi = S->hi, step = 0;
    bool skip_zero = false;
    if (!S->range_set) {
        double mn = INFINITY, mx = -INFINITY;
        for (size_t c = 0; c < (size_t)m->nx * m->ny; c++)
            if (!isnan(m->z[c]) && !isnan(t->z[c]))
                mn = fmin(mn, m->z[c]), mx = fmax(mx, m->z[c]);
        if (!(mn <= mx) || (mn >= 0 && mx <= 1)) {
            lo = 0, hi = 1, skip_zero = true;
        } else { /* the values' range, widened to the legend's ticks so that both ends are labelled */
            step = plan_nice_step(mx > mn ? mx - mn : 1, 5);
            lo = floor(mn / step) * step, hi = ceil(mx / step) * step;
            hi = hi > lo ? hi : lo + step;
        }
    }
    if (S->vents_path) {
        if (load_vents_csv(S))
            return 1;
    } else if (ends_with(S->terrain_arg, ".ini") && S->scene.n_vents > 0) {
        S->vents = malloc((size_t)S->scene.n_vents * 2 * sizeof *S->vents);
        if (!S->vents) {
            snprintf(S->err, sizeof S->err, "out of memory");
            return 1;
        }
        for (int k = 0; k < S->scene.n_vents; k++)
            S->vents[2 * k] = S->scene.vents[k].x_m, S->vents[2 * k + 1] = S->scene.vents[k].y_m;
        S->n_vents = S->scene.n_vents;
    }
    const char *base = strrchr(S->map_path, '/');
    base = base ? base + 1 : S->map_path;
    char title[201], legend[201];
    tool_hud_text(title, sizeof title, S->title ? S->title : base);
    tool_hud_text(legend, sizeof legend, S->legend ? S->legend : skip_zero ? "probability" : "value");
    plan_desc d = { .terrain = t, .map = m->z, .lo = lo, .hi = hi, .legend_step = step, .skip_zero = skip_zero,
                    .vent_map = S->vent_map_path ? S->vent_map.z : NULL,
                    .contours = S->contours, .n_contours = S->n_contours, .vents = S->vents,
                    .n_vents = S->n_vents, .title = title, .legend = legend, .w = (int)S->w, .h = (int)S->h };
    plan_layout lay;
    int rc = plan_map_draw(&d, S->rgba, &lay, S->err, sizeof S->err);
    /* --layout is opened (as a temporary file) and written before the PNG is
     * committed, so a layout that cannot be written leaves no PNG; it is
     * renamed into place after the PNG (a failure leaves main's
     * lf_outdir_abort to remove it). */
    const char *layout_name = NULL;
    FILE *layout = NULL;
    if (!rc && S->layout_path) {
        layout = open_output(S, &S->layout_out, S->layout_path, &layout_name);
        rc = !layout;
        if (layout)
            plan_layout_write(&lay, layout);
    }
    if (!rc)
        rc = write_png(S);
    if (!rc && layout) {
        rc = lf_outdir_close(&S->layout_out, layout, layout_name, S->err, sizeof S->err) != LF_SUCCESS;
        if (!rc)
            lf_outdir_finish(&S->layout_out, NULL);
    }
    plan_layout_free(&lay);
    if (!rc && !S->quiet)
        fprintf(stderr, "lavaflow: drew %s over %d x %d cells of %g m into %s (%ux%u, plan, %.4g m per pixel)\n",
                S->map_path, t->nx, t->ny, t->cell_m, S->out_path, S->w, S->h, lay.m_per_px);
    return rc;
}

static int render_map(rm_state *S)
{
    if (load_terrain(S) || load_map(S))
        return 1;
    S->rgba = malloc((size_t)S->w * S->h * 4);
    if (!S->rgba) {
        snprintf(S->err, sizeof S->err, "--size %ux%u: out of memory", S->w, S->h);
        return 1;
    }
    if (S->plan)
        return render_plan(S);
    /* the terrain alone: no vent emits, nothing is simulated */
    S->scene.n_vents = 0;
    tool_lavapipe_threads();
    lf_context_desc cd = { .log = tool_log_cb, .log_user = &S->log, .log_level = LF_LOG_WARN };
    tool_context_env(&cd);
    lf_result r = lf_context_create(&cd,
                                    &S->ctx);
    if (r)
        return lib_fail(S, r, "Vulkan");
    tool_flush_pending(&S->log);
    if ((r = lf_sim_create(S->ctx, &(lf_sim_desc){ .scene = &S->scene, .terrain = &S->terrain }, &S->sim)))
        return lib_fail(S, r, "creating the simulation");
    if ((r = lf_renderer_create(&(lf_renderer_desc){ .sim = S->sim }, &S->renderer)))
        return lib_fail(S, r, "creating the renderer");
    if ((r = lf_renderer_set_overlay(S->renderer, S->map.z, (uint32_t)S->map.nx, (uint32_t)S->map.ny)))
        return lib_fail(S, r, S->map_path);
    tool_flush_pending(&S->log);

    const char *base = strrchr(S->map_path, '/');
    base = base ? base + 1 : S->map_path;
    char hud[512];
    char title[201];
    tool_hud_text(title, sizeof title, S->title ? S->title : base);
    int n = snprintf(hud, sizeof hud, "%s\n0 ", title);
    for (int k = 0; k < LEGEND_CELLS && n + 1 < (int)sizeof hud; k++)
        hud[n++] = (char)(128 + k);
    snprintf(hud + n, sizeof hud - (size_t)n, " 1");
    lf_camera cam;
    map_camera(S, &cam);
    if ((r = lf_renderer_snapshot(S->renderer, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_THICKNESS, .hud = hud },
                                  S->w, S->h, S->rgba)))
        return lib_fail(S, r, "rendering the map");
    tool_flush_pending(&S->log);

    if (write_png(S))
        return 1;
    if (!S->quiet)
        fprintf(stderr, "lavaflow: drew %s over %d x %d cells of %g m into %s (%ux%u) on %s\n", S->map_path, S->terrain.nx,
                S->terrain.ny, S->terrain.cell_m, S->out_path, S->w, S->h, lf_context_device_name(S->ctx));
    return 0;
}

int lavaflow_render_map(int argc, char **argv)
{
    static rm_state S; /* large (the scene): off the stack */
    S.log.prefix = "lavaflow";
    S.sets = calloc((size_t)argc, sizeof *S.sets);
    if (!S.sets) {
        fputs("lavaflow: out of memory\n", stderr);
        return 1;
    }
    int status = 0;
    for (int i = 2; i < argc && !status; i++) {
        const char *a = argv[i], *v = NULL;
        int m;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(render_map_usage, stdout);
            free(S.sets);
            return 0;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            S.quiet = true;
        } else if (!strcmp(a, "--plan")) {
            S.plan = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--range", &v)) != 0) {
            char *end = NULL;
            S.lo = m < 0 ? NAN : strtod(v, &end);
            S.hi = end && *end == ',' ? strtod(end + 1, &end) : NAN;
            if (m < 0 || !end || *end || !isfinite(S.lo) || !isfinite(S.hi) || !(S.hi > S.lo))
                status = usage_error("--range needs LO,HI with LO < HI, not '%s'", m < 0 ? "" : v);
            S.range_set = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--legend", &v)) != 0) {
            if (m < 0)
                status = usage_error("%s needs a text", "--legend");
            S.legend = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--vents", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs a CSV file (an ensemble's members.csv)", "--vents");
            S.vents_path = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--contours", &v)) != 0) {
            S.n_contours = m < 0 ? -1 : tool_parse_levels(v, S.contours, 16);
            if (S.n_contours < 0)
                status = usage_error("--contours needs LEVEL,LEVEL,... (at most 16, increasing), not '%s'",
                                     m < 0 ? "" : v);
        } else if ((m = tool_option_value(argc, argv, &i, "--vent-map", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs a raster of vent-opening weights", "--vent-map");
            S.vent_map_path = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--layout", &v)) != 0) {
            if (m < 0 || !v[0] || ends_with(v, "/"))
                status = usage_error("--layout needs a FILE, not '%s'", m < 0 ? "" : v);
            S.layout_path = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--map", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs a raster file", "--map");
            S.map_path = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--out", &v)) != 0) {
            if (m < 0 || !ends_with(v, ".png") || ends_with(v, "/.png"))
                status = usage_error("--out needs a FILE.png, not '%s'", m < 0 ? "" : v);
            S.out_path = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--set", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs SECTION.KEY=VALUE", "--set");
            else
                S.sets[S.n_sets++] = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--size", &v)) != 0) {
            if (m < 0 || !tool_parse_size(v, 1, MAP_MAX_SIDE, &S.w, &S.h))
                status = usage_error("--size needs WxH, each 1..16384 pixels, not '%s'", m < 0 ? "" : v);
        } else if ((m = tool_option_value(argc, argv, &i, "--title", &v)) != 0) {
            if (m < 0)
                status = usage_error("%s needs a text", "--title");
            S.title = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--camera", &v)) != 0) {
            if (m < 0 || !tool_parse_camera(v, &S.yaw, &S.pitch, &S.zoom))
                status = usage_error("--camera needs YAW,PITCH[,ZOOM] (degrees; 0 < PITCH < 90; ZOOM 1..1000), not '%s'",
                                     m < 0 ? "" : v);
            S.camera_set = true;
        } else if (a[0] == '-' && a[1]) {
            status = usage_error("unknown option '%s'", a);
        } else if (!S.terrain_arg) {
            S.terrain_arg = a;
        } else {
            status = usage_error("unexpected argument '%s'", a);
        }
    }
    if (!status && !S.terrain_arg)
        status = usage_error("%s", "render-map: missing SCENE.ini or DEM");
    if (!status && !S.map_path)
        status = usage_error("%s", "render-map: missing --map MAP");
    if (!status && !S.out_path)
        status = usage_error("%s", "render-map: missing --out FILE.png");
    if (!status && !S.plan && (S.range_set || S.legend || S.vents_path || S.vent_map_path || S.layout_path || S.n_contours))
        status = usage_error("%s", "render-map: --range, --legend, --contours, --vents, --vent-map and --layout need --plan");
    if (!status && S.plan && S.camera_set)
        status = usage_error("%s", "render-map: --camera is the perspective view's, not --plan's");
    if (status) {
        free(S.sets);
        return status;
    }
    if (!S.w)
        S.w = 1280, S.h = 1024; /* from 1000 pixels of height the HUD is twice the size */
    status = render_map(&S);
    S.log.silent = status != 0;
    lf_outdir_abort(&S.out); /* no-op after lf_outdir_finish; removes a folder it created if still empty */
    lf_renderer_destroy(&S.renderer);
    lf_sim_destroy(&S.sim);
    lf_context_destroy(&S.ctx);
    lf_heightmap_free(&S.map);
    lf_heightmap_free(&S.vent_map);
    lf_heightmap_free(&S.terrain);
    free(S.rgba);
    free(S.vents);
    lf_outdir_abort(&S.layout_out);
    if (status)
        fprintf(stderr, "lavaflow: %s\n", S.err[0] ? S.err : "failed");
    free(S.sets);
    return status;
}
