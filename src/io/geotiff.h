/*
 * Rasters through GDAL (internal): a single-band DEM of any format GDAL
 * reads, a .prj's CRS, and the error handling that the tools' GeoTIFF
 * writer (tools/geotiff_write.h) shares. Built only with GDAL
 * (LF_HAVE_GDAL); terrain.c calls these.
 */
#ifndef LF_IO_GEOTIFF_H
#define LF_IO_GEOTIFF_H

#include <stdbool.h>
#include <stddef.h>
#include "lavaflow/lavaflow.h"

/* GDAL's messages during one call: lf_gdal_begin (registers the drivers
 * once, pushes a handler that keeps the first failure on one line, no
 * .aux.xml files) and lf_gdal_end around it; lf_gdal_reason gives that
 * message, or fallback without one. */
typedef struct lf_gdal_errors {
    bool failed;
    char msg[256]; /* the first failure's message, on one line */
} lf_gdal_errors;

void lf_gdal_begin(lf_gdal_errors *e);
void lf_gdal_end(void);
const char *lf_gdal_reason(const lf_gdal_errors *e, const char *fallback);

/* A copy of a CPL-allocated string, malloc'd (NULL stays NULL); frees s. */
char *lf_gdal_to_malloc(char *s);

/* Reads band 1 of path into *hm (row 0 south; NODATA and NaN cells as NAN),
 * with the geotransform's corner and cell (north-up with square cells, else
 * an error naming the file) and the CRS as WKT in hm->crs (NULL if none). A
 * file without a geotransform gets cell_m (> 0) and the corner 0, 0. Grids
 * outside grid_min..grid_max cells per side are refused. A geographic CRS
 * (OSRIsGeographic) is refused naming it, unless reproject is
 * LF_REPROJECT_UTM: then the raster is warped (bilinear, in memory) to the
 * UTM zone of its centre on its own datum and that is read. */
lf_result lf_gdal_read_dem(const char *path, double cell_m, int grid_min, int grid_max,
                           lf_reproject reproject, lf_heightmap *hm, char *err, size_t err_len);

/* Band 1 of path warped (GDALWarp, `average`: area-weighted where cells
 * shrink, the covering cell's value where they grow) onto onto's grid: its
 * corner, cell and size, and with both CRSs known, from the raster's CRS to
 * onto's (one known: taken as the other). Cells the raster does not cover,
 * and its NODATA, are NAN. out gets onto's grid and georeference. */
lf_result lf_gdal_resample(const char *path, const lf_heightmap *onto, lf_heightmap *out, char *err, size_t err_len);

/* Whether crs (WKT, "EPSG:n", anything OSRSetFromUserInput takes) is
 * geographic: 1, 0 (projected, or NULL / ""), -1 if GDAL cannot parse it. */
int lf_gdal_crs_is_geographic(const char *crs);

/* A .prj (ESRI or OGC WKT) as WKT2 into *wkt (malloc'd); errors name path. */
lf_result lf_gdal_read_prj(const char *path, char **wkt, char *err, size_t err_len);

#endif
