/*
 * What the command-line runner (lavaflow.c) and the viewer (view.c) share:
 * the clock, the library log callback with its held-back error line, the
 * --size parser, the scene chain (load, validate, terrain, vent check) and
 * lavapipe's thread count. The bench uses the last.
 * Header-only (static inline), so each executable gets its own copy and no
 * build rule changes.
 */
#ifndef LAVAFLOW_TOOL_COMMON_H
#define LAVAFLOW_TOOL_COMMON_H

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

/* ---------------------------------------------------------------- the scene */

/* Vents outside a file terrain can only be caught once its extent is known:
 * the library's check against the grid built (lf_sim_create runs it too). */
static inline int tool_check_vents(const lf_scene *scene, const lf_heightmap *hm, const char *scene_path, char *err,
                                   size_t err_len)
{
    return lf_scene_validate_terrain(scene, hm, scene_path, err, err_len) != LF_SUCCESS;
}

/* Loads SCENE.ini with the --set overrides, validates it, builds its terrain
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
    if (r)
        return 1;
    return tool_check_vents(scene, terrain, scene_path, err, err_len);
}

#endif
