/*
 * Rasters through GDAL (internal): a single-band DEM of any format GDAL
 * reads, and Float32 GeoTIFF grids with their CRS and geotransform. Built
 * only with GDAL (LF_HAVE_GDAL); terrain.c and output.c call these.
 */
#ifndef LF_IO_GEOTIFF_H
#define LF_IO_GEOTIFF_H

#include <stddef.h>
#include "lavaflow/lavaflow.h"

/* Reads band 1 of path into *hm (row 0 south; NODATA and NaN cells as NAN),
 * with the geotransform's corner and cell (north-up with square cells, else
 * an error naming the file) and the CRS as WKT in hm->crs (NULL if none). A
 * file without a geotransform gets cell_m (> 0) and the corner 0, 0. Grids
 * outside grid_min..grid_max cells per side are refused. */
lf_result lf_gdal_read_dem(const char *path, double cell_m, int grid_min, int grid_max,
                           lf_heightmap *hm, char *err, size_t err_len);

/* Writes grid (row 0 south, NAN = nodata) to path as a Float32 GeoTIFF,
 * DEFLATE-compressed, north-up with the corner xll, yll and square cells of
 * cell_m, NODATA_value nodata, and the CRS crs (WKT or anything GDAL's
 * OSRSetFromUserInput takes, e.g. "EPSG:32610"; NULL or "" for none). Writes
 * only path (the caller renames it into place); errors name `what`. */
lf_result lf_gdal_write_tif(const char *path, const char *what, const float *grid, int nx,
                            int ny, double cell_m, double xll, double yll, double nodata,
                            const char *crs, char *err, size_t err_len);

#endif
