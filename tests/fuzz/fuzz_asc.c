/* libFuzzer harness for the ESRI ASCII grid loader, through lf_terrain_build. */
#define _GNU_SOURCE
#include <stdbool.h>
#include "fuzz_heightmap.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_heightmap(data, size, "in.asc", true); /* NODATA cells are NaN */
    return 0;
}
