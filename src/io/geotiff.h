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
 * outside grid_min..grid_max cells per side are refused. A geographic CRS
 * (OSRIsGeographic) is refused naming it, unless reproject is
 * LF_REPROJECT_UTM: then the raster is warped (bilinear, in memory) to the
 * UTM zone of its centre on its own datum and that is read. */
lf_result lf_gdal_read_dem(const char *path, double cell_m, int grid_min, int grid_max,
                           lf_reproject reproject, lf_heightmap *hm, char *err, size_t err_len);

/* Whether crs (WKT, "EPSG:n", anything OSRSetFromUserInput takes) is
 * geographic: 1, 0 (projected, or NULL / ""), -1 if GDAL cannot parse it. */
int lf_gdal_crs_is_geographic(const char *crs);

/* crs as ESRI WKT (OSRMorphToESRI, OSRExportToWkt), the text of a .prj, into
 * *out (malloc'd); errors name `what`. */
lf_result lf_gdal_esri_wkt(const char *crs, const char *what, char **out, char *err, size_t err_len);

/* A .prj (ESRI or OGC WKT) as WKT2 into *wkt (malloc'd); errors name path. */
lf_result lf_gdal_read_prj(const char *path, char **wkt, char *err, size_t err_len);

/* Writes grid (row 0 south, NAN = nodata) to path as a Float32 GeoTIFF,
 * DEFLATE-compressed, north-up with the corner xll, yll and square cells of
 * cell_m, NODATA_value nodata, and the CRS crs (WKT or anything GDAL's
 * OSRSetFromUserInput takes, e.g. "EPSG:32610"; NULL or "" for none). Writes
 * only path (the caller renames it into place); errors name `what`. metadata
 * (NULL, or a NULL-terminated list of "KEY=VALUE" strings) become metadata
 * items of the dataset's default domain (GDALSetMetadataItem; gdalinfo lists
 * them under "Metadata:"). */
lf_result lf_gdal_write_tif(const char *path, const char *what, const float *grid, int nx,
                            int ny, double cell_m, double xll, double yll, double nodata,
                            const char *crs, const char *const *metadata, char *err,
                            size_t err_len);

#endif
