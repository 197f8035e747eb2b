/* Helpers shared by the scene-level GPU tests (validation, thermal): a
 * simulation on a synthetic terrain, read back through the public API. */
#ifndef LF_TESTSIM_H
#define LF_TESTSIM_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "lavaflow/lavaflow.h"
#include "testutil.h"

static inline void log_cb(void *u, lf_log_level l, const char *m) { fprintf(stderr, "lavaflow: %s\n", m); }

typedef struct run {
    lf_context *ctx;
    lf_sim *sim;
    lf_heightmap hm;
    lf_scene sc;
    float *field;
    lf_particle *p;
} run;

static inline int run_start(run *R, lf_context *ctx, lf_velocity_model model)
{
    R->ctx = ctx;
    R->sc.numerics.velocity_model = model;
    R->field = malloc(sizeof(float) * R->hm.nx * R->hm.ny);
    R->p = malloc(sizeof(lf_particle) * R->sc.numerics.max_particles);
    return lf_sim_create(ctx, &(lf_sim_desc){ .scene = &R->sc, .terrain = &R->hm }, &R->sim) == LF_SUCCESS;
}

static inline void run_end(run *R)
{
    lf_sim_destroy(&R->sim);
    free(R->hm.z);
    free(R->field);
    free(R->p);
}

static inline void flat(run *R, int nx, int ny, double cell)
{
    lf_scene_defaults(&R->sc);
    R->hm = (lf_heightmap){ .nx = nx, .ny = ny, .cell_m = cell };
    R->hm.z = calloc((size_t)nx * ny, sizeof(float));
    R->sc.numerics.max_particles = 20000;
    R->sc.lava.viscosity_pas = 1000;
    R->sc.n_vents = 1;
    R->sc.vents[0] = (lf_vent_desc){ .x_m = nx * cell / 2, .y_m = ny * cell / 2, .radius_m = 3, .stop_s = INFINITY, .temperature_k = 1420 };
}

/* Largest distance from (x0, y0) of a texel with lava, measured along axis
 * (0: radial, 1: |x - x0| only). */
static inline double front(const run *R, double x0, double y0, int axis)
{
    double rmax = 0, c = R->hm.cell_m;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            if (R->field[j * R->hm.nx + i] > 0) {
                double dx = (i + 0.5) * c - x0, dy = (j + 0.5) * c - y0;
                double r = axis ? fabs(dx) : hypot(dx, dy);
                if (r > rmax)
                    rmax = r;
            }
    return rmax;
}

/* The CSV that environment variable `env` names, opened for appending and
 * line buffered, with `header` (one line, no newline) written first when the
 * file is empty: a header per run that finds it so, readers skip repeats.
 * *csv is NULL where the variable is unset or empty. Returns false, saying
 * so as `who`, where the file cannot be opened. */
static inline bool test_csv_open(const char *env, const char *who, const char *header, FILE **csv)
{
    const char *path = getenv(env);
    *csv = NULL;
    if (!path || !*path)
        return true;
    *csv = fopen(path, "a");
    if (!*csv) {
        fprintf(stderr, "%s: %s: cannot open for appending\n", who, path);
        return false;
    }
    setvbuf(*csv, NULL, _IOLBF, 0);
    if (fseek(*csv, 0, SEEK_END) == 0 && ftell(*csv) == 0)
        fprintf(*csv, "%s\n", header);
    return true;
}

#endif
