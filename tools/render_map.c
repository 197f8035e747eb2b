/*
 * lavaflow render-map: a [0, 1] raster (an ensemble's probability.asc/.tif,
 * or any map on the terrain's grid) drawn by the built-in renderer over the
 * hill-shaded terrain, with a legend, into one PNG. The raster goes to the
 * GPU as the renderer's overlay image (lf_renderer_set_overlay) and is
 * coloured by the terrain shader. Documented in docs/FORMATS.md,
 * "render-map"; bad input is one line and a non-zero exit before anything is
 * written.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lavaflow/lavaflow.h"
#include "output.h"
#include "tool_common.h"
#include "render_map.h"

#define MAP_MAX_SIDE 16384
#define LEGEND_CELLS 32 /* HUD bytes 128..159: the ramp from 0 to 1 */

static const char render_map_usage[] =
    "usage: lavaflow render-map SCENE.ini|DEM --map MAP --out FILE.png [--set SECTION.KEY=VALUE]...\n"
    "                           [--size WxH] [--camera YAW,PITCH[,ZOOM]] [--title TEXT] [--quiet]\n"
    "\n"
    "Draws MAP (a raster on the terrain's grid, values in [0, 1] or NODATA, e.g. an\n"
    "ensemble's probability.asc or .tif) over the scene's terrain (or the DEM file's),\n"
    "hill-shaded, with a legend, and writes FILE.png (8-bit RGB). Cells above 0 are\n"
    "coloured from pale yellow (just above 0) through orange and red to dark crimson (1);\n"
    "cells at 0 or NODATA show the bare terrain.\n"
    "\n"
    "  --map MAP              the raster (.asc, or what the terrain loader reads)\n"
    "  --out FILE.png         the image, written atomically (its folder is created)\n"
    "  --set SECTION.KEY=VAL  override a key of SCENE.ini (e.g. terrain.source)\n"
    "  --size WxH             image size in pixels (default 1280x1024)\n"
    "  --camera YAW,PITCH[,ZOOM]  orbit angles in degrees (default -90,60: from the\n"
    "                         south, north up) and ZOOM x closer, towards the centre of\n"
    "                         the cells above 0\n"
    "  --title TEXT           the HUD's first line (default: MAP's file name)\n"
    "  --quiet                no progress line\n";

typedef struct rm_state {
    const char *terrain_arg, *map_path, *out_path, *title;
    const char **sets;
    int n_sets;
    bool quiet;
    uint32_t w, h;
    bool camera_set;
    double yaw, pitch, zoom;
    char err[2048];
    tool_log log;
    lf_scene scene;
    lf_heightmap terrain, map;
    lf_outdir out;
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
    free(sets);
    return r ? 1 : 0;
}

/* The map on the terrain's grid, every value in [0, 1] or NODATA. */
static int load_map(rm_state *S)
{
    lf_terrain_desc d = { .source = LF_TERRAIN_FILE };
    if (strlen(S->map_path) >= sizeof d.path) {
        snprintf(S->err, sizeof S->err, "--map: path too long");
        return 1;
    }
    snprintf(d.path, sizeof d.path, "%s", S->map_path);
    if (lf_terrain_build(&d, &S->map, S->err, sizeof S->err))
        return 1;
    const lf_heightmap *t = &S->terrain, *m = &S->map;
    if (m->nx != t->nx || m->ny != t->ny || fabs(m->cell_m - t->cell_m) > 1e-9 * t->cell_m) {
        snprintf(S->err, sizeof S->err, "%s: %d x %d cells of %g m, not the terrain's %d x %d cells of %g m", S->map_path,
                 m->nx, m->ny, m->cell_m, t->nx, t->ny, t->cell_m);
        return 1;
    }
    /* in the file's order (north row first), so the first bad value named is the file's */
    for (int row = 0; row < m->ny; row++)
        for (int col = 0; col < m->nx; col++) {
            float v = m->z[(size_t)(m->ny - 1 - row) * m->nx + col];
            if (!isnan(v) && !(v >= 0.0f && v <= 1.0f)) {
                snprintf(S->err, sizeof S->err, "%s: value %g in column %d of row %d (north row 0) is outside [0, 1]",
                         S->map_path, (double)v, col, row);
                return 1;
            }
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

static int render_map(rm_state *S)
{
    if (load_terrain(S) || load_map(S))
        return 1;
    S->rgba = malloc((size_t)S->w * S->h * 4);
    if (!S->rgba) {
        snprintf(S->err, sizeof S->err, "--size %ux%u: out of memory", S->w, S->h);
        return 1;
    }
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

    /* FILE.png through the output directory of its folder: whole or not at all */
    char dir[LF_PATH_MAX];
    const char *slash = strrchr(S->out_path, '/');
    const char *name = slash ? slash + 1 : S->out_path;
    if (slash)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - S->out_path) > 0 ? (int)(slash - S->out_path) : 1, S->out_path);
    else
        snprintf(dir, sizeof dir, ".");
    if (lf_outdir_open(&S->out, dir, S->err, sizeof S->err))
        return 1;
    FILE *f = lf_outdir_create(&S->out, name, false, S->err, sizeof S->err);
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
    lf_heightmap_free(&S.terrain);
    free(S.rgba);
    if (status)
        fprintf(stderr, "lavaflow: %s\n", S.err[0] ? S.err : "failed");
    free(S.sets);
    return status;
}
