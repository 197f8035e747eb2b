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

/* Writes to path a GeoJSON FeatureCollection of iso-probability outlines:
 * for each of the n_levels levels, the polygons (GDALPolygonize, cells
 * 4-connected, holes kept) bounding the cells where p >= level, compared as
 * 32-bit floats (p: nx * ny, row 0 south, NAN for none), each a feature with
 * the properties "level" and "area_m2" (OGR_G_Area), in the coordinates of
 * the grid north-up from the corner xll, yll in cells of cell_m, with the
 * CRS crs (WKT or "EPSG:n"; NULL or "" for none) as the layer's, GDAL's
 * GeoJSON writer recording its EPSG code where it finds one. Writes only
 * path; errors name `what`. */
lf_result lf_gdal_write_outlines(const char *path, const char *what, const float *p, int nx, int ny,
                                 double cell_m, double xll, double yll, const char *crs,
                                 const double *levels, int n_levels, char *err, size_t err_len);

#endif
