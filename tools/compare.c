/*
 * lavaflow compare A B: the overlap of two inundation rasters (two runs'
 * thickness or inundated grids, or a run and a mapped outline rasterised
 * onto a grid), as hazard studies score a simulated flow against a mapped
 * one: the areas, the Jaccard index |A ∩ B| / |A ∪ B| and the fitness
 * 2 |A ∩ B| / (|A| + |B|) (the Sørensen-Dice coefficient). A cell is
 * inundated where its value exceeds --threshold; NODATA is not inundated.
 * B is sampled onto A's grid at A's cell centres (nearest cell of B, in the
 * rasters' shared coordinates), so the grids may differ in cell size and
 * extent; rasters in different CRSs are refused. Documented in
 * docs/FORMATS.md, "compare".
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lavaflow/lavaflow.h"
#include "tool_common.h"
#include "compare.h"


static const char compare_usage[] =
    "usage: lavaflow compare A B [--threshold M]\n"
    "\n"
    "Prints the inundated areas of rasters A and B (.asc, .png with its sidecar, or with\n"
    "GDAL a GeoTIFF), their overlap, the Jaccard index |A and B| / |A or B| and the\n"
    "fitness 2 |A and B| / (|A| + |B|). A cell is inundated where its value is above\n"
    "M (default 0); NODATA is not. B is sampled onto A's cells (nearest cell of B in\n"
    "the rasters' coordinates: the grids may differ); rasters in different CRSs are\n"
    "refused.\n";

static int usage(const char *fmt, const char *arg)
{
    return tool_usage_error("lavaflow: compare", "lavaflow compare --help", fmt, arg);
}

static int load(const char *path, lf_heightmap *hm, char *err, size_t len)
{
    lf_terrain_desc d = { .source = LF_TERRAIN_FILE, .cell_m = 0, .elevation_unit_m = 1 };
    snprintf(d.path, sizeof d.path, "%s", path);
    return lf_terrain_build(&d, hm, err, len) == LF_SUCCESS ? 0 : 1;
}

/* B's value at (x, y) in the rasters' coordinates, NAN outside it. */
static float sample(const lf_heightmap *b, double x, double y)
{
    double fi = (x - b->xll) / b->cell_m, fj = (y - b->yll) / b->cell_m;
    if (!(fi >= 0 && fj >= 0 && fi < b->nx && fj < b->ny))
        return NAN;
    return b->z[(size_t)fj * b->nx + (size_t)fi];
}

int lavaflow_compare(int argc, char **argv)
{
    const char *paths[2] = { NULL, NULL };
    double threshold = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *v;
        int m;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(compare_usage, stdout);
            return 0;
        } else if ((m = tool_option_value(argc, argv, &i, "--threshold", &v)) != 0) {
            char *end = NULL;
            threshold = m < 0 ? NAN : strtod(v, &end);
            if (m < 0 || end == v || *end || !isfinite(threshold))
                return usage("--threshold needs a number, not '%s'", m < 0 ? "" : v);
        } else if (a[0] == '-' && a[1]) {
            return usage("unknown option '%s'", a);
        } else if (!paths[0]) {
            paths[0] = a;
        } else if (!paths[1]) {
            paths[1] = a;
        } else {
            return usage("unexpected argument '%s'", a);
        }
    }
    if (!paths[1])
        return usage("%s", "needs two rasters, A and B");
    lf_heightmap r[2] = { { 0 }, { 0 } };
    char err[1024];
    int rc = 1;
    for (int k = 0; k < 2; k++)
        if (load(paths[k], &r[k], err, sizeof err)) {
            fprintf(stderr, "lavaflow: compare: %s\n", err);
            goto done;
        }
    if (r[0].crs && r[1].crs && strcmp(r[0].crs, r[1].crs)) {
        fprintf(stderr, "lavaflow: compare: %s: its CRS differs from %s's: warp it onto A's first (e.g. gdalwarp)\n", paths[1],
                paths[0]);
        goto done;
    }
    const lf_heightmap *a = &r[0], *b = &r[1];
    double cell_a = a->cell_m * a->cell_m;
    uint64_t na = 0, nb = 0, both = 0, b_outside = 0;
    for (int j = 0; j < a->ny; j++)
        for (int i = 0; i < a->nx; i++) {
            float va = a->z[(size_t)j * a->nx + i];
            float vb = sample(b, a->xll + (i + 0.5) * a->cell_m, a->yll + (j + 0.5) * a->cell_m);
            bool ia = va > threshold, ib = vb > threshold;
            na += ia, nb += ib, both += ia && ib;
        }
    /* B's inundated cells that A's grid does not reach are part of B's area too */
    for (int j = 0; j < b->ny; j++)
        for (int i = 0; i < b->nx; i++) {
            double x = b->xll + (i + 0.5) * b->cell_m, y = b->yll + (j + 0.5) * b->cell_m;
            bool inside = x >= a->xll && y >= a->yll && x < a->xll + a->nx * a->cell_m && y < a->yll + a->ny * a->cell_m;
            b_outside += !inside && b->z[(size_t)j * b->nx + i] > threshold;
        }
    double area_a = na * cell_a, area_b = nb * cell_a + b_outside * b->cell_m * b->cell_m, area_both = both * cell_a;
    double uni = area_a + area_b - area_both;
    printf("A: %s: %.6g m2 inundated (%llu cells of %g m)\n", paths[0], area_a, (unsigned long long)na, a->cell_m);
    printf("B: %s: %.6g m2 inundated\n", paths[1], area_b);
    printf("both: %.6g m2, A only: %.6g m2, B only: %.6g m2\n", area_both, area_a - area_both, area_b - area_both);
    printf("jaccard: %.6f\n", uni > 0 ? area_both / uni : 0.0);
    printf("fitness: %.6f\n", area_a + area_b > 0 ? 2 * area_both / (area_a + area_b) : 0.0);
    rc = 0;
done:
    lf_heightmap_free(&r[0]);
    lf_heightmap_free(&r[1]);
    return rc;
}
