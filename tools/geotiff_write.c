/*
 * GeoTIFF grids and the ESRI WKT of .prj files, written through GDAL's C API
 * with the library's GDAL error handling (src/io/geotiff.h): the tools'
 * output, not the library's.
 */
#include <math.h>
#include <stdlib.h>

#include <cpl_conv.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include "geotiff_write.h"
#include "io/geotiff.h"
#include "util.h"

lf_result lf_gdal_esri_wkt(const char *crs, const char *what, char **out, char *err, size_t err_len)
{
    *out = NULL;
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    lf_result r = LF_SUCCESS;
    char *wkt = NULL;
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    if (!srs || OSRSetFromUserInput(srs, crs) != OGRERR_NONE || OSRMorphToESRI(srs) != OGRERR_NONE ||
        OSRExportToWkt(srs, &wkt) != OGRERR_NONE || !wkt) {
        r = lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: CRS not expressible as ESRI WKT: %s",
                    what, lf_gdal_reason(&e, "bad definition"));
        CPLFree(wkt);
        wkt = NULL;
    }
    if (srs)
        OSRDestroySpatialReference(srs);
    lf_gdal_end();
    if (!r) {
        *out = lf_gdal_to_malloc(wkt);
        if (!*out)
            r = lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", what);
    }
    return r;
}

lf_result lf_gdal_write_tif(const char *path, const char *what, const float *grid, int nx,
                            int ny, double cell_m, double xll, double yll, double nodata,
                            const char *crs, const char *const *metadata, char *err,
                            size_t err_len)
{
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    lf_result r = LF_SUCCESS;
    float *row = NULL;
    char **opts = NULL;
    GDALDatasetH ds = NULL;
    OGRSpatialReferenceH srs = NULL;
    GDALDriverH drv = GDALGetDriverByName("GTiff");
    if (!drv) {
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: this GDAL has no GTiff driver", what);
        goto done;
    }
    if (crs && crs[0]) {
        srs = OSRNewSpatialReference(NULL);
        if (!srs || OSRSetFromUserInput(srs, crs) != OGRERR_NONE) {
            r = lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: CRS not understood: %s",
                        what, lf_gdal_reason(&e, "bad definition"));
            goto done;
        }
    }
    opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
    opts = CSLSetNameValue(opts, "PREDICTOR", "3"); /* floating-point predictor */
    ds = GDALCreate(drv, path, nx, ny, 1, GDT_Float32, opts);
    if (!ds) {
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot create: %s", what,
                    lf_gdal_reason(&e, "GDALCreate failed"));
        goto done;
    }
    double gt[6] = {xll, cell_m, 0, yll + ny * cell_m, 0, -cell_m};
    GDALSetGeoTransform(ds, gt);
    if (srs)
        GDALSetSpatialRef(ds, srs);
    for (size_t m = 0; metadata && metadata[m]; m++) {
        const char *eq = strchr(metadata[m], '=');
        char key[128];
        if (!eq || eq == metadata[m] || (size_t)(eq - metadata[m]) >= sizeof key) {
            r = lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: bad metadata item '%s'", what,
                        metadata[m]);
            goto done;
        }
        memcpy(key, metadata[m], (size_t)(eq - metadata[m]));
        key[eq - metadata[m]] = '\0';
        GDALSetMetadataItem(ds, key, eq + 1, NULL);
    }
    GDALRasterBandH band = GDALGetRasterBand(ds, 1);
    GDALSetRasterNoDataValue(band, nodata);
    row = malloc((size_t)nx * sizeof *row);
    if (!row) {
        r = lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", what);
        goto done;
    }
    for (int j = 0; j < ny && !e.failed; j++) { /* file row 0 is north */
        const float *src = grid + (size_t)(ny - 1 - j) * (size_t)nx;
        for (int i = 0; i < nx; i++)
            row[i] = isfinite(src[i]) ? src[i] : (float)nodata;
        if (GDALRasterIO(band, GF_Write, 0, j, nx, 1, row, nx, 1, GDT_Float32, 0, 0) != CE_None)
            break;
    }
    GDALClose(ds); /* flushes: a full disk shows up here */
    ds = NULL;
    if (e.failed)
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: write error: %s", what,
                    lf_gdal_reason(&e, "GDAL failed"));
done:
    if (ds)
        GDALClose(ds);
    if (srs)
        OSRDestroySpatialReference(srs);
    CSLDestroy(opts);
    free(row);
    lf_gdal_end();
    return r;
}

lf_result lf_gdal_write_outlines(const char *path, const char *what, const float *p, int nx, int ny,
                                 double cell_m, double xll, double yll, const char *crs,
                                 const double *levels, int n_levels, char *err, size_t err_len)
{
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    lf_result r = LF_SUCCESS;
    GDALDatasetH mask = NULL, mem = NULL, out = NULL;
    OGRSpatialReferenceH srs = NULL;
    unsigned char *row = NULL;
    GDALDriverH raster_drv = GDALGetDriverByName("MEM");
    GDALDriverH vector_drv = GDALGetDriverByName("Memory");
    GDALDriverH json_drv = GDALGetDriverByName("GeoJSON");
    if (!raster_drv || !vector_drv || !json_drv) {
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: this GDAL lacks the MEM, Memory or GeoJSON driver", what);
        goto done;
    }
    if (crs && crs[0]) {
        srs = OSRNewSpatialReference(NULL);
        if (!srs || OSRSetFromUserInput(srs, crs) != OGRERR_NONE) {
            r = lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: CRS not understood: %s", what,
                        lf_gdal_reason(&e, "bad definition"));
            goto done;
        }
        OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER); /* x = easting, y = northing */
        OSRAutoIdentifyEPSG(srs); /* so the GeoJSON names the code (a CRS without one goes unrecorded) */
    }
    mask = GDALCreate(raster_drv, "", nx, ny, 1, GDT_Byte, NULL);
    mem = GDALCreate(vector_drv, "", 0, 0, 0, GDT_Unknown, NULL);
    out = GDALCreate(json_drv, path, 0, 0, 0, GDT_Unknown, NULL);
    row = malloc((size_t)nx);
    if (!mask || !mem || !out || !row) {
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot create: %s", what,
                    lf_gdal_reason(&e, row ? "GDALCreate failed" : "out of memory"));
        goto done;
    }
    double gt[6] = {xll, cell_m, 0, yll + ny * cell_m, 0, -cell_m};
    GDALSetGeoTransform(mask, gt);
    if (srs)
        GDALSetSpatialRef(mask, srs);
    OGRLayerH layer = GDALDatasetCreateLayer(out, "outlines", srs, wkbPolygon, NULL);
    OGRFieldDefnH fl = OGR_Fld_Create("level", OFTReal), fa = OGR_Fld_Create("area_m2", OFTReal);
    if (!layer || OGR_L_CreateField(layer, fl, TRUE) != OGRERR_NONE ||
        OGR_L_CreateField(layer, fa, TRUE) != OGRERR_NONE) {
        OGR_Fld_Destroy(fl);
        OGR_Fld_Destroy(fa);
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot create the layer: %s", what,
                    lf_gdal_reason(&e, "OGR failed"));
        goto done;
    }
    OGR_Fld_Destroy(fl);
    OGR_Fld_Destroy(fa);
    GDALRasterBandH band = GDALGetRasterBand(mask, 1);
    for (int l = 0; l < n_levels && !r; l++) {
        float level = (float)levels[l];
        for (int j = 0; j < ny && !e.failed; j++) { /* file row 0 is north */
            const float *src = p + (size_t)(ny - 1 - j) * (size_t)nx;
            for (int i = 0; i < nx; i++)
                row[i] = !isnan(src[i]) && src[i] >= level;
            if (GDALRasterIO(band, GF_Write, 0, j, nx, 1, row, nx, 1, GDT_Byte, 0, 0) != CE_None)
                break;
        }
        /* the cells at 1, masked by themselves: only those are traced */
        char lname[32];
        snprintf(lname, sizeof lname, "level%d", l);
        OGRLayerH ml = GDALDatasetCreateLayer(mem, lname, srs, wkbPolygon, NULL);
        OGRFieldDefnH fd = OGR_Fld_Create("dn", OFTInteger);
        bool ok = !e.failed && ml && OGR_L_CreateField(ml, fd, TRUE) == OGRERR_NONE &&
                  GDALPolygonize(band, band, ml, 0, NULL, NULL, NULL) == CE_None;
        OGR_Fld_Destroy(fd);
        if (ok)
            OGR_L_ResetReading(ml);
        OGRFeatureH f;
        while (ok && (f = OGR_L_GetNextFeature(ml)) != NULL) {
            OGRGeometryH g = OGR_F_GetGeometryRef(f);
            OGRFeatureH o = OGR_F_Create(OGR_L_GetLayerDefn(layer));
            OGR_F_SetFieldDouble(o, 0, levels[l]);
            OGR_F_SetFieldDouble(o, 1, g ? OGR_G_Area(g) : 0);
            ok = g && OGR_F_SetGeometry(o, g) == OGRERR_NONE && OGR_L_CreateFeature(layer, o) == OGRERR_NONE;
            OGR_F_Destroy(o);
            OGR_F_Destroy(f);
        }
        if (!ok)
            r = lf_fail(err, err_len, LF_ERROR_IO, "%s: outlining P >= %g: %s", what, levels[l],
                        lf_gdal_reason(&e, "GDALPolygonize failed"));
    }
    GDALClose(out); /* flushes: a full disk shows up here */
    out = NULL;
    if (!r && e.failed)
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: write error: %s", what, lf_gdal_reason(&e, "GDAL failed"));
done:
    if (out)
        GDALClose(out);
    if (mem)
        GDALClose(mem);
    if (mask)
        GDALClose(mask);
    if (srs)
        OSRDestroySpatialReference(srs);
    free(row);
    lf_gdal_end();
    return r;
}
