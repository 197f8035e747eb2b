/*
 * GeoTIFF through GDAL: the grid writer (lf_grid_write) read back with GDAL's
 * own API (values exact in float32, geotransform, CRS by OSRIsSame, NODATA),
 * the GDAL DEM loader (lf_terrain_build) on rasters GDAL writes, and its
 * refusals (truncated file, rotated, non-square, several bands).
 *
 *   test_geotiff [ST_HELENS.png]       the checks above, and the St Helens
 *                                      DEM's sidecar CRS (epsg) in a GeoTIFF
 *   test_geotiff --make-dem PATH [nonsquare]
 *                                      writes the CLI test's DEM with GDAL
 *   test_geotiff --check-grid OUT REF  OUT has REF's size, geotransform and
 *                                      CRS, is Float32 with NODATA -9999, and
 *                                      is nodata (at least) where REF is
 *   test_geotiff --same-values A B TOL A and B (any rasters GDAL reads) agree
 *                                      within TOL, nodata where the other is
 */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include "output.h"
#include "lavaflow/lavaflow.h"
#include "testutil.h"

#define NODATA (-9999.0)

static OGRSpatialReferenceH epsg(int code)
{
    OGRSpatialReferenceH s = OSRNewSpatialReference(NULL);
    OSRImportFromEPSG(s, code);
    return s;
}

static bool same_crs(OGRSpatialReferenceH a, OGRSpatialReferenceH b)
{
    return a && b && OSRIsSame(a, b);
}

/* A raster written by GDAL itself, independent of lavaflow's writer. */
static bool gdal_write(const char *path, int nx, int ny, int bands, const double gt[6],
                       int epsg_code, const float *north_first, bool with_nodata)
{
    GDALDriverH drv = GDALGetDriverByName("GTiff");
    GDALDatasetH ds = drv ? GDALCreate(drv, path, nx, ny, bands, GDT_Float32, NULL) : NULL;
    if (!ds)
        return false;
    GDALSetGeoTransform(ds, (double *)gt);
    if (epsg_code) {
        OGRSpatialReferenceH s = epsg(epsg_code);
        GDALSetSpatialRef(ds, s);
        OSRDestroySpatialReference(s);
    }
    bool ok = true;
    for (int b = 1; b <= bands; b++) {
        GDALRasterBandH band = GDALGetRasterBand(ds, b);
        if (with_nodata)
            GDALSetRasterNoDataValue(band, NODATA);
        ok = ok && GDALRasterIO(band, GF_Write, 0, 0, nx, ny, (void *)north_first, nx, ny,
                                GDT_Float32, 0, 0) == CE_None;
    }
    GDALClose(ds);
    return ok;
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return -1;
    for (struct dirent *e; (e = readdir(d));)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

static bool one_line(const char *s)
{
    return s[0] && !strchr(s, '\n');
}

/* lf_grid_write's GeoTIFF, read back with GDAL. */
static void test_write(const char *dir)
{
    enum { NX = 7, NY = 5 };
    float z[NX * NY]; /* row 0 south */
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++)
            z[j * NX + i] = (float)(1000.0 + 0.1 * i - 3.7 * j + 1e-4 * i * j);
    z[2 * NX + 3] = NAN;  /* nodata */
    z[0] = -1.5e-7f;      /* float32 values come back bit for bit */
    z[NX * NY - 1] = 3.4e38f;

    char *wkt = NULL;
    OGRSpatialReferenceH utm10 = epsg(32610);
    OSRExportToWkt(utm10, &wkt);
    lf_georef g = {.xll = 557820.0, .yll = 5108010.0, .cell_m = 30.0, .crs = wkt};
    lf_outdir od;
    char err[512] = "";
    REQUIRE(lf_outdir_open(&od, dir, err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_grid_write(&od, "g.tif", z, NX, NY, &g, err, sizeof err) == LF_SUCCESS);
    lf_georef g_epsg = g;
    g_epsg.crs = "EPSG:32610";
    REQUIRE(lf_grid_write(&od, "e.TIFF", z, NX, NY, &g_epsg, err, sizeof err) == LF_SUCCESS);
    lf_georef g_none = g;
    g_none.crs = NULL;
    REQUIRE(lf_grid_write(&od, "n.tif", z, NX, NY, &g_none, err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_grid_write(&od, "a.asc", z, NX, NY, &g, err, sizeof err) == LF_SUCCESS);
    /* A name written twice is refused, as for every output. */
    err[0] = '\0';
    REQUIRE(lf_grid_write(&od, "g.tif", z, NX, NY, &g, err, sizeof err) != LF_SUCCESS);
    REQUIRE(strstr(err, "g.tif") && one_line(err));
    /* A CRS GDAL does not understand: an error, and no file. */
    lf_georef g_bad = g;
    g_bad.crs = "not a CRS";
    err[0] = '\0';
    REQUIRE(lf_grid_write(&od, "bad.tif", z, NX, NY, &g_bad, err, sizeof err) != LF_SUCCESS);
    REQUIRE(strstr(err, "bad.tif") && strstr(err, "CRS") && one_line(err));
    if (err[0])
        fprintf(stderr, "(expected) %s\n", err);
    int n_files = 0;
    lf_outdir_finish(&od, &n_files);
    REQUIRE(n_files == 5);
    REQUIRE(count_entries(dir) == 5); /* a.prj too; no temporary file, no .aux.xml, no bad.tif */

    /* a.asc's CRS in a.prj, as ESRI WKT that GDAL reads back beside the .asc */
    {
        char path[1024];
        snprintf(path, sizeof path, "%s/a.asc", dir);
        GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
        REQUIRE(ds != NULL);
        if (ds) {
            REQUIRE(same_crs(GDALGetSpatialRef(ds), utm10));
            GDALClose(ds);
        }
        snprintf(path, sizeof path, "%s/a.prj", dir);
        FILE *f = fopen(path, "r");
        char head[8] = "";
        REQUIRE(f && fread(head, 1, 7, f) == 7 && !strcmp(head, "PROJCS["));
        if (f)
            fclose(f);
    }

    const char *names[] = {"g.tif", "e.TIFF", "n.tif"};
    for (int f = 0; f < 3; f++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, names[f]);
        GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
        REQUIRE(ds != NULL);
        if (!ds)
            continue;
        REQUIRE(!strcmp(GDALGetDriverShortName(GDALGetDatasetDriver(ds)), "GTiff"));
        REQUIRE(GDALGetRasterXSize(ds) == NX && GDALGetRasterYSize(ds) == NY);
        REQUIRE(GDALGetRasterCount(ds) == 1);
        double gt[6];
        REQUIRE(GDALGetGeoTransform(ds, gt) == CE_None);
        /* The north-west corner is yll + ny cell: exact in binary for these numbers. */
        REQUIRE(gt[0] == 557820.0 && gt[1] == 30.0 && gt[2] == 0.0);
        REQUIRE(gt[3] == 5108010.0 + NY * 30.0 && gt[4] == 0.0 && gt[5] == -30.0);
        OGRSpatialReferenceH srs = GDALGetSpatialRef(ds);
        if (f < 2)
            REQUIRE(same_crs(srs, utm10));
        else
            REQUIRE(srs == NULL);
        GDALRasterBandH band = GDALGetRasterBand(ds, 1);
        REQUIRE(GDALGetRasterDataType(band) == GDT_Float32);
        int has = 0;
        double nd = GDALGetRasterNoDataValue(band, &has);
        REQUIRE(has && nd == NODATA);
        const char *comp = GDALGetMetadataItem(ds, "COMPRESSION", "IMAGE_STRUCTURE");
        REQUIRE(comp && !strcmp(comp, "DEFLATE"));
        float back[NX * NY];
        REQUIRE(GDALRasterIO(band, GF_Read, 0, 0, NX, NY, back, NX, NY, GDT_Float32, 0, 0) ==
                CE_None);
        int bad = 0;
        for (int j = 0; j < NY; j++) /* GDAL row 0 is north */
            for (int i = 0; i < NX; i++) {
                float want = z[(NY - 1 - j) * NX + i], got = back[j * NX + i];
                if (isnan(want) ? got != (float)NODATA : memcmp(&want, &got, sizeof got))
                    bad++;
            }
        REQUIRE(bad == 0);
        GDALClose(ds);
    }

    /* The loader reads the writer's file back: the grid, corner, cell, CRS. */
    char path[1024];
    snprintf(path, sizeof path, "%s/g.tif", dir);
    lf_terrain_desc td = {.source = LF_TERRAIN_FILE};
    snprintf(td.path, sizeof td.path, "%s", path);
    lf_heightmap hm;
    REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) == LF_SUCCESS);
    REQUIRE(hm.nx == NX && hm.ny == NY && hm.cell_m == 30.0);
    REQUIRE(hm.xll == 557820.0 && hm.yll == 5108010.0);
    REQUIRE(hm.png_unit_m == 0);
    int bad = 0;
    for (int k = 0; hm.z && k < NX * NY; k++)
        if (isnan(z[k]) ? !isnan(hm.z[k]) : memcmp(&z[k], &hm.z[k], sizeof z[k]))
            bad++;
    REQUIRE(bad == 0);
    REQUIRE(hm.crs != NULL);
    if (hm.crs) {
        OGRSpatialReferenceH back = OSRNewSpatialReference(NULL);
        REQUIRE(OSRSetFromUserInput(back, hm.crs) == OGRERR_NONE);
        REQUIRE(same_crs(back, utm10));
        OSRDestroySpatialReference(back);
    }
    lf_heightmap_free(&hm);
    REQUIRE(hm.crs == NULL && hm.z == NULL);
    /* No CRS in the file: none in the heightmap. */
    snprintf(td.path, sizeof td.path, "%s/n.tif", dir);
    REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) == LF_SUCCESS);
    REQUIRE(hm.crs == NULL && hm.nx == NX);
    lf_heightmap_free(&hm);

    CPLFree(wkt);
    OSRDestroySpatialReference(utm10);
}

/* DEMs the loader reads, and those it refuses in one line naming the file. */
static void test_read(const char *dir)
{
    enum { NX = 6, NY = 4 };
    float north_first[NX * NY];
    for (int k = 0; k < NX * NY; k++)
        north_first[k] = (float)(100 + k);
    north_first[1] = (float)NODATA;
    char path[1024], err[512];
    lf_terrain_desc td = {.source = LF_TERRAIN_FILE};
    lf_heightmap hm;

    /* St Helens' NAD27 / UTM 10N, with NODATA. */
    const double gt[6] = {557820, 30, 0, 5108010 + NY * 30, 0, -30};
    snprintf(path, sizeof path, "%s/dem.tif", dir);
    REQUIRE(gdal_write(path, NX, NY, 1, gt, 26710, north_first, true));
    snprintf(td.path, sizeof td.path, "%s", path);
    REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) == LF_SUCCESS);
    REQUIRE(hm.nx == NX && hm.ny == NY && hm.cell_m == 30 && hm.xll == 557820 &&
            hm.yll == 5108010);
    /* row 0 south: the file's last row */
    REQUIRE(hm.z && hm.z[0] == north_first[(NY - 1) * NX]);
    REQUIRE(hm.z && isnan(hm.z[(NY - 1) * NX + 1]));
    REQUIRE(hm.z && hm.z[(NY - 1) * NX + 2] == 102.0f);
    OGRSpatialReferenceH nad27 = epsg(26710), back = OSRNewSpatialReference(NULL);
    REQUIRE(hm.crs && OSRSetFromUserInput(back, hm.crs) == OGRERR_NONE && same_crs(back, nad27));
    /* ... and written out again with it. */
    lf_outdir od;
    char out[1024];
    snprintf(out, sizeof out, "%s/out", dir);
    REQUIRE(lf_outdir_open(&od, out, err, sizeof err) == LF_SUCCESS);
    lf_georef g = lf_heightmap_georef(&hm);
    REQUIRE(lf_grid_write(&od, "t.tif", hm.z, hm.nx, hm.ny, &g, err, sizeof err) == LF_SUCCESS);
    lf_outdir_finish(&od, NULL);
    snprintf(out, sizeof out, "%s/out/t.tif", dir);
    GDALDatasetH ds = GDALOpen(out, GA_ReadOnly);
    REQUIRE(ds && same_crs(GDALGetSpatialRef(ds), nad27));
    double gt2[6] = {0};
    REQUIRE(ds && GDALGetGeoTransform(ds, gt2) == CE_None && !memcmp(gt, gt2, sizeof gt));
    if (ds)
        GDALClose(ds);
    OSRDestroySpatialReference(nad27);
    OSRDestroySpatialReference(back);
    lf_heightmap_free(&hm);

    /* The failures: one line, naming the file, nothing allocated. */
    struct {
        const char *name, *expect;
        double gt[6];
        int bands;
    } bad[] = {
        {"rot.tif", "not north-up", {0, 2, 0.5, 100, 0.5, -2}, 1},
        {"flip.tif", "not north-up", {0, 2, 0, 0, 0, 2}, 1},
        {"rect.tif", "square cells", {0, 2, 0, 100, 0, -3}, 1},
        {"two.tif", "2 bands", {0, 2, 0, 100, 0, -2}, 2},
    };
    for (size_t c = 0; c < sizeof bad / sizeof bad[0]; c++) {
        snprintf(path, sizeof path, "%s/%s", dir, bad[c].name);
        REQUIRE(gdal_write(path, NX, NY, bad[c].bands, bad[c].gt, 0, north_first, false));
        snprintf(td.path, sizeof td.path, "%s", path);
        err[0] = '\0';
        REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) == LF_ERROR_FORMAT);
        REQUIRE(strstr(err, bad[c].name) && strstr(err, bad[c].expect) && one_line(err));
        REQUIRE(hm.z == NULL && hm.crs == NULL);
        fprintf(stderr, "(expected) %s\n", err);
    }
    /* Truncated: the header survives, the pixels do not. */
    snprintf(path, sizeof path, "%s/big.tif", dir);
    enum { BX = 64, BY = 64 };
    static float big[BX * BY];
    for (int k = 0; k < BX * BY; k++)
        big[k] = (float)k;
    REQUIRE(gdal_write(path, BX, BY, 1, gt, 26710, big, true));
    FILE *f = fopen(path, "r+b");
    REQUIRE(f && ftruncate(fileno(f), 4000) == 0);
    if (f)
        fclose(f);
    snprintf(td.path, sizeof td.path, "%s", path);
    err[0] = '\0';
    REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) != LF_SUCCESS);
    REQUIRE(strstr(err, "big.tif") && one_line(err));
    REQUIRE(hm.z == NULL && hm.crs == NULL);
    fprintf(stderr, "(expected) %s\n", err);
    /* Not a raster at all. */
    snprintf(path, sizeof path, "%s/text.tif", dir);
    f = fopen(path, "w");
    REQUIRE(f != NULL);
    if (f) {
        fputs("not an image\n", f);
        fclose(f);
    }
    snprintf(td.path, sizeof td.path, "%s", path);
    err[0] = '\0';
    REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) == LF_ERROR_FORMAT);
    REQUIRE(strstr(err, "text.tif") && one_line(err));
    fprintf(stderr, "(expected) %s\n", err);
    /* No files appeared beside the inputs (no .aux.xml). */
    char aux[1100];
    snprintf(aux, sizeof aux, "%s/dem.tif.aux.xml", dir);
    REQUIRE(access(aux, F_OK) != 0);
}

/* A PNG sidecar's "epsg" reaches the GeoTIFF outputs: St Helens' NAD27 / UTM 10N. */
static void test_sidecar_crs(const char *png, const char *dir)
{
    lf_terrain_desc td = {.source = LF_TERRAIN_FILE};
    snprintf(td.path, sizeof td.path, "%s", png);
    lf_heightmap hm;
    char err[512];
    REQUIRE(lf_terrain_build(&td, &hm, err, sizeof err) == LF_SUCCESS);
    REQUIRE(hm.crs && !strcmp(hm.crs, "EPSG:26710"));
    REQUIRE(hm.xll == 557820.0 && hm.yll == 5108010.0 && hm.cell_m == 30.0);
    lf_outdir od;
    REQUIRE(lf_outdir_open(&od, dir, err, sizeof err) == LF_SUCCESS);
    lf_georef g = lf_heightmap_georef(&hm);
    REQUIRE(lf_grid_write(&od, "sh.tif", hm.z, hm.nx, hm.ny, &g, err, sizeof err) == LF_SUCCESS);
    lf_outdir_finish(&od, NULL);
    char path[1024];
    snprintf(path, sizeof path, "%s/sh.tif", dir);
    GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
    OGRSpatialReferenceH nad27 = epsg(26710);
    REQUIRE(ds && same_crs(GDALGetSpatialRef(ds), nad27));
    double gt[6] = {0};
    REQUIRE(ds && GDALGetGeoTransform(ds, gt) == CE_None);
    REQUIRE(gt[0] == 557820.0 && gt[3] == 5108010.0 + 30.0 * hm.ny && gt[1] == 30 && gt[5] == -30);
    if (ds)
        GDALClose(ds);
    OSRDestroySpatialReference(nad27);
    lf_heightmap_free(&hm);
}

/* The CLI test's DEM: 40 x 30 cells of 2 m, a slope down to the east, one
 * NODATA cell in a corner, WGS 84 / UTM 10N. */
static int make_dem(const char *path, bool nonsquare)
{
    enum { NX = 40, NY = 30 };
    static float z[NX * NY];
    for (int j = 0; j < NY; j++) /* row 0 north */
        for (int i = 0; i < NX; i++)
            z[j * NX + i] = (float)(50.0 - 0.1 * i + 0.05 * j);
    z[0] = (float)NODATA;
    const double gt[6] = {500000, 2, 0, 4100000 + NY * 2, 0, nonsquare ? -2.5 : -2};
    return gdal_write(path, NX, NY, 1, gt, 32610, z, true) ? 0 : 1;
}

static GDALDatasetH open_or_say(const char *path)
{
    GDALDatasetH ds = GDALOpen(path, GA_ReadOnly);
    if (!ds)
        fprintf(stderr, "%s: GDAL cannot open it\n", path);
    return ds;
}

static float *read_band(GDALDatasetH ds, int *has_nodata, double *nodata)
{
    int nx = GDALGetRasterXSize(ds), ny = GDALGetRasterYSize(ds);
    GDALRasterBandH b = GDALGetRasterBand(ds, 1);
    *nodata = GDALGetRasterNoDataValue(b, has_nodata);
    float *v = malloc((size_t)nx * ny * sizeof *v);
    if (v && GDALRasterIO(b, GF_Read, 0, 0, nx, ny, v, nx, ny, GDT_Float32, 0, 0) != CE_None) {
        free(v);
        v = NULL;
    }
    return v;
}

static int check_grid(const char *out, const char *ref)
{
    GDALDatasetH a = open_or_say(out), b = open_or_say(ref);
    if (!a || !b)
        return 1;
    int nx = GDALGetRasterXSize(b), ny = GDALGetRasterYSize(b);
    REQUIRE(GDALGetRasterXSize(a) == nx && GDALGetRasterYSize(a) == ny);
    REQUIRE(GDALGetRasterCount(a) == 1);
    double ga[6], gb[6];
    REQUIRE(GDALGetGeoTransform(a, ga) == CE_None && GDALGetGeoTransform(b, gb) == CE_None);
    for (int k = 0; k < 6; k++)
        REQUIRE_FEQ(ga[k], gb[k], 1e-9 * fmax(1, fabs(gb[k])));
    REQUIRE(same_crs(GDALGetSpatialRef(a), GDALGetSpatialRef(b)));
    REQUIRE(GDALGetRasterDataType(GDALGetRasterBand(a, 1)) == GDT_Float32);
    int ha, hb;
    double na, nb;
    float *va = read_band(a, &ha, &na), *vb = read_band(b, &hb, &nb);
    REQUIRE(ha && na == NODATA && va && vb);
    if (va && vb && GDALGetRasterXSize(a) == nx && GDALGetRasterYSize(a) == ny) {
        int n_ref_nodata = 0, mismatched = 0;
        for (size_t k = 0; k < (size_t)nx * ny; k++) {
            bool ref_nd = hb && vb[k] == (float)nb;
            n_ref_nodata += ref_nd;
            if (ref_nd && va[k] != (float)na)
                mismatched++;
        }
        REQUIRE(n_ref_nodata > 0); /* the check means something */
        REQUIRE(mismatched == 0);
    }
    free(va);
    free(vb);
    GDALClose(a);
    GDALClose(b);
    fprintf(stderr, "%s: %s\n", out, lf_test_failures ? "differs" : "CRS, geotransform and nodata as the DEM's");
    return TEST_SUMMARY();
}

static int same_values(const char *pa, const char *pb, double tol)
{
    GDALDatasetH a = open_or_say(pa), b = open_or_say(pb);
    if (!a || !b)
        return 1;
    int nx = GDALGetRasterXSize(a), ny = GDALGetRasterYSize(a);
    REQUIRE(GDALGetRasterXSize(b) == nx && GDALGetRasterYSize(b) == ny);
    int ha, hb;
    double na, nb;
    float *va = read_band(a, &ha, &na), *vb = read_band(b, &hb, &nb);
    REQUIRE(va && vb);
    double worst = 0, sum = 0;
    if (va && vb && GDALGetRasterXSize(b) == nx && GDALGetRasterYSize(b) == ny) {
        int mismatched = 0;
        for (size_t k = 0; k < (size_t)nx * ny; k++) {
            bool nda = ha && va[k] == (float)na, ndb = hb && vb[k] == (float)nb;
            if (nda != ndb) {
                mismatched++;
                continue;
            }
            if (!nda) {
                worst = fmax(worst, fabs((double)va[k] - vb[k]));
                sum += fabs((double)va[k]);
            }
        }
        REQUIRE(mismatched == 0);
        REQUIRE(worst <= tol);
        REQUIRE(sum > 0); /* not two empty grids */
    }
    free(va);
    free(vb);
    GDALClose(a);
    GDALClose(b);
    fprintf(stderr, "%s vs %s: largest difference %g (sum of |values| %g)\n", pa, pb, worst, sum);
    return TEST_SUMMARY();
}

int main(int argc, char **argv)
{
    GDALAllRegister();
    CPLSetConfigOption("GDAL_PAM_ENABLED", "NO");
    if (argc >= 3 && !strcmp(argv[1], "--make-dem"))
        return make_dem(argv[2], argc > 3 && !strcmp(argv[3], "nonsquare"));
    if (argc == 4 && !strcmp(argv[1], "--check-grid"))
        return check_grid(argv[2], argv[3]);
    if (argc == 5 && !strcmp(argv[1], "--same-values"))
        return same_values(argv[2], argv[3], atof(argv[4]));
    if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
        fprintf(stderr, "usage: test_geotiff [ST_HELENS.png | --make-dem PATH [nonsquare] | "
                        "--check-grid OUT REF | --same-values A B TOL]\n");
        return 2;
    }
    REQUIRE(lf_have_gdal());
    char dir[256];
    if (!test_mkdtemp(dir, sizeof dir, "lf_geotiff"))
        return 1;
    char w[320], r[320];
    snprintf(w, sizeof w, "%s/write", dir);
    snprintf(r, sizeof r, "%s/read", dir);
    test_write(w);
    lf_outdir od;
    char err[256];
    if (lf_outdir_open(&od, r, err, sizeof err) == LF_SUCCESS)
        lf_outdir_finish(&od, NULL);
    test_read(r);
    if (argc == 2) {
        char sh[320];
        snprintf(sh, sizeof sh, "%s/sidecar", dir);
        test_sidecar_crs(argv[1], sh);
    }
    char cmd[320];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
    return TEST_SUMMARY();
}
