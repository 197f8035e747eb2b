/*
 * Output files (the tools', tools/meson.build's lf_tools): an output directory
 * whose every file appears whole or not at all, and the writers for the grids
 * (ESRI ASCII, GeoTIFF through GDAL) and CSV tables of docs/FORMATS.md.
 */
#ifndef LF_IO_OUTPUT_H
#define LF_IO_OUTPUT_H

#include <signal.h>
#include <stdio.h>
#include "lavaflow/lavaflow.h"

#define LF_NODATA_VALUE (-9999.0)
#define LF_OUTDIR_MAX_CREATED 32

/* Each file is written to DIR/.NAME.tmp.PID and renamed to DIR/NAME when it
 * is closed (rename is atomic within one filesystem), so a reader, or a run
 * cut short, never sees half a file. One file is open at a time. */
typedef struct lf_outdir {
    char dir[LF_PATH_MAX];
    FILE *open;                     /* the file from lf_outdir_create not yet closed, or NULL */
    char tmp[LF_PATH_MAX + 320];    /* its temporary path */
    volatile sig_atomic_t tmp_open; /* tmp names a file that exists: a signal handler may unlink it */
    int n_files, cap_files;
    char **files;                   /* names (no directory) of the files written so far */
    int n_created;                  /* directories lf_outdir_open created, for abort */
    char *created[LF_OUTDIR_MAX_CREATED];
} lf_outdir;

/* Creates DIR (and parents) if needed. */
lf_result lf_outdir_open(lf_outdir *od, const char *dir, char *err, size_t err_len);

/* Opens NAME (a plain file name) for writing, as a temporary file in DIR.
 * Returns NULL with err filled on failure, including a name already written
 * in this run unless `rewrite` is set, or another file still open. */
FILE *lf_outdir_create(lf_outdir *od, const char *name, bool rewrite, char *err, size_t err_len);

/* Closes a file from lf_outdir_create and renames it into place, replacing a
 * file of that name; on a write error (e.g. a full disk) the temporary file
 * is removed and DIR/NAME is left as it was. */
lf_result lf_outdir_close(lf_outdir *od, FILE *f, const char *name, char *err, size_t err_len);

/* For writers that open files by name themselves (GDAL): returns the
 * temporary path for NAME, to be written and then passed to lf_outdir_commit,
 * with lf_outdir_create's checks; NULL with err filled on failure. */
const char *lf_outdir_reserve(lf_outdir *od, const char *name, bool rewrite, char *err,
                              size_t err_len);

/* Renames the reserved temporary file into place as NAME when ok, else (or if
 * that fails) removes it. */
lf_result lf_outdir_commit(lf_outdir *od, const char *name, bool ok, char *err, size_t err_len);

/* Async-signal-safe: removes the open file's temporary file, if any. */
void lf_outdir_unlink_tmp(lf_outdir *od);

/* Frees od after a run; *n_files (may be NULL) gets the number of distinct
 * files written. */
void lf_outdir_finish(lf_outdir *od, int *n_files);

/* After a failure: closes and removes an open temporary file, removes the
 * directories that lf_outdir_open created if they are still empty, and frees
 * od. Files already renamed into place stay. Safe on a zeroed or finished od. */
void lf_outdir_abort(lf_outdir *od);

/* Where a grid output lies: its south-west corner and square cell (the
 * terrain's), and its CRS (lf_heightmap.crs: WKT, "EPSG:n", or NULL); and
 * metadata, NULL or a NULL-terminated list of "KEY=VALUE" strings that a
 * GeoTIFF records as metadata items (an .asc has no place for them). */
typedef struct lf_georef {
    double xll, yll, cell_m;
    const char *crs;
    const char *const *metadata;
} lf_georef;

/* The georeference of grids on hm's cells. */
lf_georef lf_heightmap_georef(const lf_heightmap *hm);

/* Whether NAME is written as a GeoTIFF (it ends in .tif or .tiff). */
bool lf_grid_name_is_tif(const char *name);

/* Writes a grid (row 0 south, NAN = NODATA, written as LF_NODATA_VALUE) to
 * DIR/NAME, whole or not at all: a Float32 GeoTIFF with g's geotransform and
 * CRS when NAME ends in .tif or .tiff (a build without GDAL refuses it), else
 * an ESRI ASCII grid (lf_write_asc), with g's CRS, where it has one and the
 * build has GDAL, in NAME.prj (ESRI WKT) beside it, written first. NAME must
 * not have been written before in this run. */
lf_result lf_grid_write(lf_outdir *od, const char *name, const float *z, int nx, int ny,
                        const lf_georef *g, char *err, size_t err_len);

/* NAME (.geojson) in od: the iso-probability outlines of the map p (nx * ny,
 * row 0 south) at levels, with g's georeference and CRS, through GDAL
 * (lf_gdal_write_outlines); a build without GDAL refuses. */
lf_result lf_outlines_write(lf_outdir *od, const char *name, const float *p, int nx, int ny,
                            const lf_georef *g, const lf_level_list *levels, char *err, size_t err_len);

/* ESRI ASCII grid: ncols, nrows, xllcorner, yllcorner, cellsize, NODATA_value,
 * then ny rows north to south, values %.6g; NAN cells are written as nodata.
 * grid row 0 is the south edge, as in lf_heightmap. */
lf_result lf_write_asc(FILE *f, const float *grid, int nx, int ny, double cell, double xll,
                       double yll, double nodata);

/* A heightfield as a 16-bit greyscale PNG with the loader's conventions:
 * row 0 north, elevation = offset_m + unit_m * grey; values are rounded and
 * clamped to 0..65535, NAN cells are written as grey 0. */
lf_result lf_write_png16(FILE *f, const float *grid, int nx, int ny, double unit_m, double offset_m);

/* One PNG chunk: its length, type, data (len bytes, NULL for none) and CRC. */
void lf_png_chunk(FILE *f, const char *type, const unsigned char *data, uint32_t len);

/* An opaque w x h RGBA8 image (a renderer snapshot) as an 8-bit RGB PNG into
 * f; rgba is packed to RGB in place. LF_ERROR_IO if encoding or writing failed. */
lf_result lf_write_png_rgb(FILE *f, uint8_t *rgba, int w, int h);

/* stats.csv: the header line, and one row per output time (%.9g). */
lf_result lf_write_stats_header(FILE *f);
lf_result lf_write_stats_row(FILE *f, const lf_stats *s, double wall_s);

/* particles_T.csv: header and one row per particle. */
lf_result lf_write_particles_csv(FILE *f, const lf_particle *p, uint32_t n);

#endif
