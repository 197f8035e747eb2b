/*
 * libFuzzer harness for the scene INI parser (lf_scene_load) and the sanity
 * checks (lf_scene_validate). The input up to the first NUL byte is the scene
 * file; each NUL-separated piece after it is one --set override (at most 8).
 * Beyond "no crash, leak or UB": every failure must come with a one-line error,
 * and a scene that validates must hold what validation promises.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lavaflow/lavaflow.h"
#include "fuzz_input.h"

#define MAX_OVERRIDES 8

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *nul = memchr(data, 0, size);
    size_t file_len = nul ? (size_t)(nul - data) : size;
    const char *path = fuzz_input_path("scene.ini");
    fuzz_input_write(data, file_len);

    /* The overrides, NUL-terminated copies (a --set value cannot hold a newline
     * the shell did not put there, so those are left out). */
    char *copy = NULL;
    const char *ov[MAX_OVERRIDES];
    int n_ov = 0;
    if (nul) {
        size_t rest = size - file_len - 1;
        copy = malloc(rest + 1);
        if (!copy)
            return 0;
        memcpy(copy, nul + 1, rest);
        copy[rest] = '\0';
        for (char *s = copy; s < copy + rest && n_ov < MAX_OVERRIDES; s += strlen(s) + 1)
            if (!strchr(s, '\n'))
                ov[n_ov++] = s;
    }

    static lf_scene scene; /* large: keep it off the stack */
    char err[2048];
    lf_result r = lf_scene_load(&scene, path, ov, n_ov, err, sizeof err);
    if (r == LF_SUCCESS) {
        r = lf_scene_validate(&scene, path, err, sizeof err);
        if (r == LF_SUCCESS) {
            /* What validation promises the simulator. */
            if (scene.n_vents < 0 || scene.n_vents > LF_MAX_VENTS ||
                !(scene.lava.viscosity_pas > 0) || !isfinite(scene.lava.viscosity_pas) ||
                !(scene.numerics.cfl > 0 && scene.numerics.cfl <= 1) ||
                !(scene.run.end_s >= 0) || scene.numerics.max_particles < 1) {
                fprintf(stderr, "fuzz: lf_scene_validate accepted an invalid scene\n");
                abort();
            }
            for (int i = 0; i < scene.n_vents; i++)
                if (!(scene.vents[i].radius_m > 0) || !isfinite(scene.vents[i].x_m) ||
                    scene.vents[i].n_rate_points > LF_MAX_RATE_POINTS) {
                    fprintf(stderr, "fuzz: lf_scene_validate accepted a bad vent\n");
                    abort();
                }
        } else {
            fuzz_check_error_line(err, data, size);
        }
    } else {
        fuzz_check_error_line(err, data, size);
    }
    free(copy);
    return 0;
}
