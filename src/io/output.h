/*
 * Output files (internal to the library and its tools): a staged output
 * directory, so a failed run leaves nothing half-written in DIR, and the
 * writers for the ESRI ASCII grids and CSV tables of docs/FORMATS.md.
 */
#ifndef LF_IO_OUTPUT_H
#define LF_IO_OUTPUT_H

#include <stdio.h>
#include "lavaflow/lavaflow.h"

#define LF_NODATA_VALUE (-9999.0)
#define LF_OUTDIR_MAX_CREATED 32

typedef struct lf_outdir {
    char dir[LF_PATH_MAX];
    char stage[LF_PATH_MAX + 64];  /* DIR/.lavaflow-partial-PID */
    int n_files, cap_files;
    char **files;                   /* names (no directory) of the staged files */
    int n_created;                  /* directories lf_outdir_open created, for abort */
    char *created[LF_OUTDIR_MAX_CREATED];
} lf_outdir;

/* Creates DIR (and parents) if needed, and an empty staging directory inside it. */
lf_result lf_outdir_open(lf_outdir *od, const char *dir, char *err, size_t err_len);

/* Creates NAME (a plain file name) in the staging directory, opened for writing.
 * Returns NULL with err filled on failure, including a name already staged. */
FILE *lf_outdir_create(lf_outdir *od, const char *name, char *err, size_t err_len);

/* Closes a file from lf_outdir_create, reporting write errors (e.g. a full disk). */
lf_result lf_outdir_close(lf_outdir *od, FILE *f, const char *name, char *err, size_t err_len);

/* Moves every staged file into DIR (replacing files of the same name), removes
 * the staging directory and frees od. *n_files (may be NULL) gets the count. */
lf_result lf_outdir_commit(lf_outdir *od, int *n_files, char *err, size_t err_len);

/* Deletes the staged files, the staging directory and any directory that
 * lf_outdir_open created, and frees od. Safe on a zeroed or committed od. */
void lf_outdir_abort(lf_outdir *od);

/* ESRI ASCII grid: ncols, nrows, xllcorner, yllcorner, cellsize, NODATA_value,
 * then ny rows north to south, values %.6g; NAN cells are written as nodata.
 * grid row 0 is the south edge, as in lf_heightmap. */
lf_result lf_write_asc(FILE *f, const float *grid, int nx, int ny, double cell, double xll,
                       double yll, double nodata);

/* A heightfield as a 16-bit greyscale PNG with the loader's conventions:
 * row 0 north, elevation = offset_m + unit_m * grey; values are rounded and
 * clamped to 0..65535, NAN cells are written as grey 0. */
lf_result lf_write_png16(FILE *f, const float *grid, int nx, int ny, double unit_m, double offset_m);

/* stats.csv: the header line, and one row per output time (%.9g). */
lf_result lf_write_stats_header(FILE *f);
lf_result lf_write_stats_row(FILE *f, const lf_stats *s, double wall_s);

/* particles_T.csv: header and one row per particle. */
lf_result lf_write_particles_csv(FILE *f, const lf_particle *p, uint32_t n);

#endif
