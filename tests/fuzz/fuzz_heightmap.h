/*
 * The body shared by the PNG and ASC harnesses: the input becomes a file with
 * the loader's extension, lf_terrain_build loads it, and the result is checked
 * against the lf_heightmap contract (or the error is one line, with nothing
 * allocated).
 */
#ifndef LF_FUZZ_HEIGHTMAP_H
#define LF_FUZZ_HEIGHTMAP_H

#include <math.h>
#include "lavaflow/lavaflow.h"
#include "fuzz_input.h"

static void fuzz_heightmap(const uint8_t *data, size_t size, const char *name, bool nan_ok)
{
    static lf_terrain_desc desc; /* 1 KiB path: keep it off the stack */
    if (!desc.path[0]) {
        desc.source = LF_TERRAIN_FILE;
        snprintf(desc.path, sizeof desc.path, "%s", fuzz_input_path(name));
    }
    fuzz_input_write(data, size);

    lf_heightmap hm;
    char err[2048];
    lf_result r = lf_terrain_build(&desc, &hm, err, sizeof err);
    if (r != LF_SUCCESS) {
        fuzz_check_error_line(err, data, size);
        if (hm.z) {
            fprintf(stderr, "fuzz: failed load left a grid allocated\n");
            abort();
        }
        return;
    }
    if (hm.nx < 2 || hm.ny < 2 || hm.nx > 16384 || hm.ny > 16384 || !hm.z ||
        !(hm.cell_m > 0) || !isfinite(hm.cell_m)) {
        fprintf(stderr, "fuzz: bad heightmap %d x %d, cell %g\n", hm.nx, hm.ny, hm.cell_m);
        abort();
    }
    /* Reads every cell: ASan catches a grid shorter than nx * ny. */
    for (size_t k = 0, n = (size_t)hm.nx * (size_t)hm.ny; k < n; k++)
        if (isinf(hm.z[k]) || (isnan(hm.z[k]) && !nan_ok)) {
            fprintf(stderr, "fuzz: height %g at cell %zu\n", hm.z[k], k);
            abort();
        }
    lf_heightmap_free(&hm);
}

#endif
