/*
 * GeoTIFF grids and .prj files out, through GDAL (the tools' side of
 * src/io/geotiff.h; built only with GDAL, LF_HAVE_GDAL). tools/output.c
 * calls these.
 */
#ifndef LF_TOOLS_GEOTIFF_WRITE_H
#define LF_TOOLS_GEOTIFF_WRITE_H

#include <stddef.h>
#include "lavaflow/lavaflow.h"

/* crs as ESRI WKT (OSRMorphToESRI, OSRExportToWkt), the text of a .prj, into
 * *out (malloc'd); errors name `what`. */
lf_result lf_gdal_esri_wkt(const char *crs, const char *what, char **out, char *err, size_t err_len);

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
