/*
 * Rasters through GDAL's C API: DEMs and .prj files in. The only file of the
 * library that includes GDAL; writing GeoTIFF grids is the tools' part
 * (tools/geotiff_write.c), on the error handling here. GDAL's messages are
 * caught by an error handler pushed for the duration of each call (GDAL
 * keeps handlers per thread) and returned as the one-line error; GDAL itself
 * prints nothing.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gdal_utils.h>
#include <ogr_srs_api.h>

#include "io/geotiff.h"
#include "util.h"

static void CPL_STDCALL catch_error(CPLErr cls, CPLErrorNum num, const char *msg)
{
    (void)num;
    lf_gdal_errors *e = CPLGetErrorHandlerUserData();
    if (!e || cls < CE_Failure || e->failed)
        return;
    e->failed = true;
    snprintf(e->msg, sizeof e->msg, "%s", msg ? msg : "unknown GDAL error");
    for (char *p = e->msg; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
}

void lf_gdal_begin(lf_gdal_errors *e)
{
    static bool registered; /* GDALAllRegister is idempotent; this only skips the work */
    memset(e, 0, sizeof *e);
    if (!registered) {
        GDALAllRegister();
        registered = true;
    }
    CPLPushErrorHandlerEx(catch_error, e);
    /* No .aux.xml beside the files read or written. */
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO");
}

void lf_gdal_end(void)
{
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", NULL);
    CPLPopErrorHandler();
}

const char *lf_gdal_reason(const lf_gdal_errors *e, const char *fallback)
{
    return e->failed && e->msg[0] ? e->msg : fallback;
}

char *lf_gdal_to_malloc(char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *copy = malloc(n);
    if (copy)
        memcpy(copy, s, n);
    CPLFree(s);
    return copy;
}

/* srs as WKT2, malloc'd; NULL if srs is NULL or on failure. */
static char *srs_wkt(OGRSpatialReferenceH srs)
{
    if (!srs)
        return NULL;
    char *wkt = NULL;
    const char *const opts[] = {"FORMAT=WKT2_2019", NULL};
    if (OSRExportToWktEx(srs, &wkt, opts) != OGRERR_NONE || !wkt) {
        CPLFree(wkt);
        return NULL;
    }
    return lf_gdal_to_malloc(wkt);
}

/* The dataset's CRS as WKT2, malloc'd; NULL if it has none. */
static char *crs_wkt(GDALDatasetH ds)
{
    return srs_wkt(GDALGetSpatialRef(ds));
}

/* The error for a DEM in a geographic CRS, with the UTM zone of its centre. */
static lf_result geographic_error(const char *path, OGRSpatialReferenceH srs, int zone, bool north,
                                  char *err, size_t err_len)
{
    const char *name = OSRGetName(srs);
    return lf_fail(err, err_len, LF_ERROR_FORMAT,
                   "%s: CRS '%s' is geographic (cells in degrees, not metres): set [terrain] "
                   "reproject = utm to warp it to UTM zone %d%s, or reproject the DEM (e.g. "
                   "gdalwarp -t_srs EPSG:%d)", path, name ? name : "unnamed", zone, north ? "N" : "S",
                   (north ? 32600 : 32700) + zone);
}

/* The UTM zone (1..60) and hemisphere of the centre of ds, in its geographic CRS. */
static void utm_zone(GDALDatasetH ds, OGRSpatialReferenceH srs, int *zone, bool *north)
{
    double gt[6] = {0, 1, 0, 0, 0, -1};
    GDALGetGeoTransform(ds, gt);
    double x = gt[0] + 0.5 * GDALGetRasterXSize(ds) * gt[1];
    double y = gt[3] + 0.5 * GDALGetRasterYSize(ds) * gt[5];
    /* the axis order of the file's geotransform is longitude, latitude */
    OGRSpatialReferenceH wgs = OSRNewSpatialReference(NULL);
    OGRCoordinateTransformationH ct = NULL;
    if (wgs && OSRCopyGeogCSFrom(wgs, srs) == OGRERR_NONE) {
        OSRSetAxisMappingStrategy(wgs, OAMS_TRADITIONAL_GIS_ORDER);
        OGRSpatialReferenceH src = OSRClone(srs);
        OSRSetAxisMappingStrategy(src, OAMS_TRADITIONAL_GIS_ORDER);
        ct = OCTNewCoordinateTransformation(src, wgs);
        if (ct)
            OCTTransform(ct, 1, &x, &y, NULL);
        OSRDestroySpatialReference(src);
    }
    if (ct)
        OCTDestroyCoordinateTransformation(ct);
    if (wgs)
        OSRDestroySpatialReference(wgs);
    double lon = fmod(fmod(x + 180.0, 360.0) + 360.0, 360.0);
    int z = (int)floor(lon / 6.0) + 1;
    *zone = z < 1 ? 1 : z > 60 ? 60 : z;
    *north = y >= 0;
}

/* ds warped (bilinear) to the UTM zone of its centre on its own datum, as an
 * in-memory dataset, NODATA -9999 outside the source; NULL on failure. */
static GDALDatasetH warp_utm(GDALDatasetH ds, OGRSpatialReferenceH srs, int zone, bool north,
                             lf_gdal_errors *e)
{
    OGRSpatialReferenceH utm = OSRNewSpatialReference(NULL);
    char *wkt = NULL;
    GDALDatasetH out = NULL;
    if (utm && OSRCopyGeogCSFrom(utm, srs) == OGRERR_NONE &&
        OSRSetUTM(utm, zone, north) == OGRERR_NONE) {
        char name[160];
        const char *geog = OSRGetAttrValue(utm, "GEOGCS", 0);
        snprintf(name, sizeof name, "%s / UTM zone %d%s", geog ? geog : "unnamed", zone,
                 north ? "N" : "S");
        OSRSetProjCS(utm, name);
        wkt = srs_wkt(utm);
    }
    if (wkt) {
        char *argv[] = {"-of", "MEM", "-r", "bilinear", "-t_srs", wkt, "-dstnodata", "-9999", NULL};
        GDALWarpAppOptions *o = GDALWarpAppOptionsNew(argv, NULL);
        int usage_error = 0;
        if (o)
            out = GDALWarp("", NULL, 1, &ds, o, &usage_error);
        GDALWarpAppOptionsFree(o);
        if (!out && !e->failed) {
            e->failed = true;
            snprintf(e->msg, sizeof e->msg, "GDALWarp failed");
        }
    }
    free(wkt);
    if (utm)
        OSRDestroySpatialReference(utm);
    return out;
}

/* Opens path as a raster, between lf_gdal_begin(e) and lf_gdal_end: NULL,
 * with *r and err set, when the file cannot be opened or GDAL reads no
 * raster in it. */
static GDALDatasetH open_raster(const char *path, lf_gdal_errors *e, lf_result *r, char *err, size_t err_len)
{
    FILE *probe = fopen(path, "rb");
    if (!probe) {
        *r = lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    fclose(probe);
    GDALDatasetH ds = GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, NULL, NULL, NULL);
    if (!ds)
        *r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: not a raster GDAL can read: %s", path,
                     lf_gdal_reason(e, "format not recognised"));
    return ds;
}

lf_result lf_gdal_resample(const char *path, const lf_heightmap *onto, lf_heightmap *out, char *err, size_t err_len)
{
    memset(out, 0, sizeof *out);
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    lf_result r = LF_SUCCESS;
    GDALDatasetH warped = NULL;
    GDALDatasetH ds = open_raster(path, &e, &r, err, err_len);
    float *row = NULL;
    if (!ds)
        goto done;
    char *src_crs = crs_wkt(ds);
    const char *dst_crs = onto->crs && onto->crs[0] ? onto->crs : src_crs;
    char te[4][40], ts[2][16];
    snprintf(te[0], sizeof te[0], "%.17g", onto->xll);
    snprintf(te[1], sizeof te[1], "%.17g", onto->yll);
    snprintf(te[2], sizeof te[2], "%.17g", onto->xll + onto->nx * onto->cell_m);
    snprintf(te[3], sizeof te[3], "%.17g", onto->yll + onto->ny * onto->cell_m);
    snprintf(ts[0], sizeof ts[0], "%d", onto->nx);
    snprintf(ts[1], sizeof ts[1], "%d", onto->ny);
    /* The raster's cell in the terrain's CRS (GDALSuggestedWarpOutput):
     * no smaller than the terrain's, each terrain cell takes the value of the
     * raster cell under its centre (`near`: GDAL's `average` bleeds an edge
     * cell into the next terrain cells when it enlarges); smaller, the
     * area-weighted average of those it covers. */
    const char *method = "average";
    char *dst_opt = dst_crs ? malloc(strlen(dst_crs) + 9) : NULL;
    if (dst_opt)
        sprintf(dst_opt, "DST_SRS=%s", dst_crs);
    char *tr_opts[] = { dst_opt, NULL };
    void *tr = GDALCreateGenImgProjTransformer2(ds, NULL, tr_opts);
    free(dst_opt);
    double sgt[6];
    int spx = 0, sln = 0;
    if (tr && GDALSuggestedWarpOutput(ds, GDALGenImgProjTransform, tr, sgt, &spx, &sln) == CE_None &&
        sgt[1] >= onto->cell_m * (1 - 1e-9))
        method = "near";
    if (tr)
        GDALDestroyGenImgProjTransformer(tr);
    e.failed = false;
    char *argv[24] = {"-of", "MEM", "-r", (char *)method, "-te", te[0], te[1], te[2], te[3], "-ts", ts[0], ts[1],
                      "-dstnodata", "-9999", "-ot", "Float32"};
    int argc = 16;
    if (dst_crs) { /* one CRS known: the other is taken to be it */
        argv[argc++] = "-s_srs", argv[argc++] = (char *)(src_crs ? src_crs : dst_crs);
        argv[argc++] = "-t_srs", argv[argc++] = (char *)dst_crs;
    }
    argv[argc] = NULL;
    GDALWarpAppOptions *o = GDALWarpAppOptionsNew(argv, NULL);
    int usage_error = 0;
    if (o)
        warped = GDALWarp("", NULL, 1, &ds, o, &usage_error);
    GDALWarpAppOptionsFree(o);
    free(src_crs);
    if (!warped) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: cannot resample onto the terrain's grid: %s", path,
                    lf_gdal_reason(&e, "GDALWarp failed"));
        goto done;
    }
    int nx = onto->nx, ny = onto->ny;
    GDALRasterBandH band = GDALGetRasterBand(warped, 1);
    out->z = malloc((size_t)nx * (size_t)ny * sizeof *out->z);
    row = malloc((size_t)nx * sizeof *row);
    if (!out->z || !row) {
        r = lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", path);
        goto done;
    }
    for (int j = 0; j < ny; j++) { /* row 0 is north */
        if (GDALRasterIO(band, GF_Read, 0, j, nx, 1, row, nx, 1, GDT_Float32, 0, 0) != CE_None) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: cannot read the resampled row %d: %s", path, j,
                        lf_gdal_reason(&e, "read error"));
            goto done;
        }
        float *dst = out->z + (size_t)(ny - 1 - j) * (size_t)nx;
        for (int i = 0; i < nx; i++)
            dst[i] = row[i] == -9999.0f ? NAN : row[i];
    }
    out->nx = nx, out->ny = ny, out->cell_m = onto->cell_m, out->xll = onto->xll, out->yll = onto->yll;
done:
    free(row);
    if (warped)
        GDALClose(warped);
    if (ds)
        GDALClose(ds);
    lf_gdal_end();
    if (r)
        lf_heightmap_free(out);
    return r;
}

int lf_gdal_crs_is_geographic(const char *crs)
{
    if (!crs || !crs[0])
        return 0;
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    int r = -1;
    if (srs && OSRSetFromUserInput(srs, crs) == OGRERR_NONE)
        r = OSRIsGeographic(srs) ? 1 : 0;
    if (srs)
        OSRDestroySpatialReference(srs);
    lf_gdal_end();
    return r;
}

lf_result lf_gdal_read_prj(const char *path, char **wkt, char *err, size_t err_len)
{
    *wkt = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot open: %s", path, strerror(errno));
    char text[65536];
    size_t n = fread(text, 1, sizeof text - 1, f);
    bool bad = ferror(f) || !feof(f);
    fclose(f);
    if (bad)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: unreadable, or over 64 KiB", path);
    text[n] = '\0';
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    lf_result r = LF_SUCCESS;
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    if (!srs || OSRSetFromUserInput(srs, text) != OGRERR_NONE)
        r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: CRS not understood: %s", path,
                    lf_gdal_reason(&e, "not a WKT CRS"));
    else if (!(*wkt = srs_wkt(srs)))
        r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: CRS cannot be written as WKT", path);
    if (srs)
        OSRDestroySpatialReference(srs);
    lf_gdal_end();
    return r;
}

lf_result lf_gdal_read_dem(const char *path, double cell_m, int grid_min, int grid_max,
                           lf_reproject reproject, lf_heightmap *hm, char *err, size_t err_len)
{
    memset(hm, 0, sizeof *hm);
    lf_gdal_errors e;
    lf_gdal_begin(&e);
    lf_result r = LF_SUCCESS;
    double *row = NULL;
    GDALDatasetH ds = open_raster(path, &e, &r, err, err_len);
    if (!ds)
        goto done;
    OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
    if (srs && OSRIsGeographic(srs)) {
        int zone;
        bool north;
        utm_zone(ds, srs, &zone, &north);
        if (reproject != LF_REPROJECT_UTM) {
            r = geographic_error(path, srs, zone, north, err, err_len);
            goto done;
        }
        GDALDatasetH warped = warp_utm(ds, srs, zone, north, &e);
        if (!warped) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: [terrain] reproject = utm: cannot "
                        "warp to UTM zone %d%s: %s", path, zone, north ? "N" : "S",
                        lf_gdal_reason(&e, "GDALWarp failed"));
            goto done;
        }
        GDALClose(ds);
        ds = warped;
    }
    e.failed = false;
    int bands = GDALGetRasterCount(ds);
    if (bands != 1) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                    "%s: %d bands: a DEM must have exactly one band", path, bands);
        goto done;
    }
    int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds);
    if (nx < grid_min || ny < grid_min || nx > grid_max || ny > grid_max) {
        r = lf_fail(err, err_len, LF_ERROR_LIMIT,
                    "%s: grid %d x %d outside the supported %d..%d cells per side", path, nx,
                    ny, grid_min, grid_max);
        goto done;
    }
    double gt[6];
    double cell = cell_m, xll = 0, yll = 0;
    if (GDALGetGeoTransform(ds, gt) == CE_None) {
        if (gt[2] != 0 || gt[4] != 0 || !(gt[5] < 0) || !(gt[1] > 0)) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                        "%s: geotransform (%g, %g, %g, %g, %g, %g) is not north-up: rotated, "
                        "sheared or flipped rasters are not supported", path, gt[0], gt[1],
                        gt[2], gt[3], gt[4], gt[5]);
            goto done;
        }
        if (fabs(gt[1] + gt[5]) > 1e-9 * gt[1]) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                        "%s: cells of %g x %g: lavaflow needs square cells", path, gt[1],
                        -gt[5]);
            goto done;
        }
        cell = gt[1];
        xll = gt[0];
        yll = gt[3] + ny * gt[5];
    }
    e.failed = false; /* a missing geotransform is not an error */

    GDALRasterBandH band = GDALGetRasterBand(ds, 1);
    int has_nodata = 0, has_scale = 0, has_offset = 0;
    double nodata = GDALGetRasterNoDataValue(band, &has_nodata);
    double scale = GDALGetRasterScale(band, &has_scale);
    double offset = GDALGetRasterOffset(band, &has_offset);
    if (!has_scale || !(scale != 0) || !isfinite(scale))
        scale = 1;
    if (!has_offset || !isfinite(offset))
        offset = 0;
    hm->z = malloc((size_t)nx * (size_t)ny * sizeof *hm->z);
    row = malloc((size_t)nx * sizeof *row);
    if (!hm->z || !row) {
        r = lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory for %d x %d grid",
                    path, nx, ny);
        goto done;
    }
    for (int j = 0; j < ny; j++) { /* file row 0 is north */
        if (GDALRasterIO(band, GF_Read, 0, j, nx, 1, row, nx, 1, GDT_Float64, 0, 0) != CE_None ||
            e.failed) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: cannot read row %d: %s", path, j,
                        lf_gdal_reason(&e, "read error"));
            goto done;
        }
        float *dst = hm->z + (size_t)(ny - 1 - j) * (size_t)nx;
        for (int i = 0; i < nx; i++) {
            double v = row[i];
            if (isnan(v) || (has_nodata && v == nodata)) {
                dst[i] = NAN;
                continue;
            }
            v = offset + scale * v;
            if (!(fabs(v) <= FLT_MAX)) {
                r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                            "%s: row %d column %d: %g is outside the float range", path, j, i, v);
                goto done;
            }
            dst[i] = (float)v;
        }
    }
    hm->nx = nx;
    hm->ny = ny;
    hm->cell_m = cell;
    hm->xll = xll;
    hm->yll = yll;
    hm->crs = crs_wkt(ds);
done:
    free(row);
    if (ds)
        GDALClose(ds);
    lf_gdal_end();
    if (r)
        lf_heightmap_free(hm);
    return r;
}
