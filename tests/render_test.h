/* Helpers shared by the built-in renderer's frame tests (test_render.c,
 * test_look.c, test_edge.c, test_shadow.c): the frame they render, the lava colour, projection through
 * lf_camera_matrix, pixel look-up, frame dumps, and the context and scene
 * set-up and teardown with the validation layers on. */
#ifndef LF_RENDER_TEST_H
#define LF_RENDER_TEST_H

#include <stdint.h>
#include "testsim.h"
#include "lf_kernels.h" /* lf_wendland */
#include "lf_shared.h" /* LF_LAVA_THRESHOLD_M, LF_LAVA_FULL_M, LF_EDGE_FACTOR */

#define W 320
#define H 240

/* Lava colours are red-dominant; the terrain palette never has red above green. */
static inline bool is_lava(const uint8_t *p) { return p[0] > 60 && p[0] >= p[1] + 20 && p[0] >= p[2] + 50; }

/* World (x, y, z) to pixel (px, py) through the camera matrix m; false behind the camera. */
static inline bool project(const float m[16], double x, double y, double z, double *px, double *py)
{
    double cx = m[0] * x + m[4] * y + m[8] * z + m[12];
    double cy = m[1] * x + m[5] * y + m[9] * z + m[13];
    double cw = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (cw <= 0)
        return false;
    *px = (cx / cw + 1) * 0.5 * W;
    *py = (cy / cw + 1) * 0.5 * H;
    return true;
}

/* The RGBA pixel holding (px, py), or NULL off the frame. */
static inline const uint8_t *pixel(const uint8_t *img, double px, double py)
{
    int x = (int)floor(px), y = (int)floor(py);
    if (x < 0 || y < 0 || x >= W || y >= H)
        return NULL;
    return img + 4 * ((size_t)y * W + x);
}

/* With LF_TEST_PPM=DIR set, writes the frame to DIR/NAME.ppm (to look at). */
static inline void write_ppm(const char *name, const uint8_t *img)
{
    if (!getenv("LF_TEST_PPM"))
        return;
    char path[512];
    snprintf(path, sizeof path, "%s/%s.ppm", getenv("LF_TEST_PPM"), name);
    FILE *f = fopen(path, "wb");
    if (!f)
        return;
    fprintf(f, "P6\n%d %d\n255\n", W, H);
    for (int k = 0; k < W * H; k++)
        fwrite(img + 4 * k, 1, 3, f);
    fclose(f);
}

/* A texel's lava coverage: 0 up to the draw threshold, 1 from LF_LAVA_FULL_M. */
static inline double cover(double h) { return h <= LF_LAVA_THRESHOLD_M ? 0 : h >= LF_LAVA_FULL_M ? 1 : (h - LF_LAVA_THRESHOLD_M) / (LF_LAVA_FULL_M - LF_LAVA_THRESHOLD_M); }

/* The lava's coverage at (x, y) from the particles p[0..n), as the renderer
 * defines it (lava_at in shaders/render/render_common.glsl, without its
 * sampling on the edge image): c = sum A W and h = sum V W / c, A = V / h_j,
 * W the Wendland kernel of radius max(l_j, 1.5 edge texels); the coverage
 * clamp(2 c - 0.5, 0, 1) cover(h), whose 0.5 contour is the edge. */
static inline double particle_cover(const lf_particle *p, uint32_t n, double edge_cell, double x, double y)
{
    double c = 0, v = 0, rmin = 1.5 * edge_cell;
    for (uint32_t k = 0; k < n; k++) {
        double r = fmax(p[k].kernel_m, rmin), dx = x - p[k].x_m, dy = y - p[k].y_m;
        if (fabs(dx) >= r || fabs(dy) >= r || !(p[k].thickness_m > 0))
            continue;
        double w = lf_wendland((float)hypot(dx, dy), (float)r);
        c += p[k].volume_m3 / p[k].thickness_m * w;
        v += p[k].volume_m3 * w;
    }
    if (c <= 1e-6)
        return 0;
    return fmin(fmax(2 * c - 0.5, 0), 1) * cover(v / c);
}

/* A context with the validation layers on, or NULL after a failed check
 * (no device is a failure, not a skip). */
static inline lf_context *render_test_context(void)
{
    lf_context *ctx = NULL;
    lf_result res = lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx);
    if (res == LF_ERROR_NO_DEVICE)
        fprintf(stderr, "no Vulkan device (lavapipe: mesa-vulkan-drivers): a failure, not a skip\n");
    REQUIRE(res == LF_SUCCESS);
    return res == LF_SUCCESS ? ctx : NULL;
}

/* The scene of the n --set overrides ov (validated as `name` unless NULL),
 * its terrain in *hm, and a simulation of it (NULL after a failed check). */
static inline lf_sim *render_test_sim(lf_context *ctx, lf_scene *sc, lf_heightmap *hm, const char *const *ov, int n,
                                      const char *name)
{
    char err[512];
    REQUIRE(lf_scene_load(sc, NULL, ov, n, err, sizeof err) == LF_SUCCESS);
    if (name)
        REQUIRE(lf_scene_validate(sc, name, err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_terrain_build(&sc->terrain, hm, err, sizeof err) == LF_SUCCESS);
    lf_sim *sim = NULL;
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){ .scene = sc, .terrain = hm }, &sim) == LF_SUCCESS);
    return sim;
}

/* The frame img (W x H, rd's view of sim) rendered again by r and by a new
 * renderer of sim: both byte for byte the same. */
static inline void render_test_stable(lf_renderer *r, lf_sim *sim, const lf_render_desc *rd, const uint8_t *img)
{
    static uint8_t again[W * H * 4];
    lf_renderer *r2 = NULL;
    size_t diff = 0, diff2 = 0;
    REQUIRE(lf_renderer_snapshot(r, rd, W, H, again) == LF_SUCCESS);
    for (size_t k = 0; k < sizeof again; k++)
        diff += img[k] != again[k];
    REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = sim }, &r2) == LF_SUCCESS);
    if (r2) {
        REQUIRE(lf_renderer_snapshot(r2, rd, W, H, again) == LF_SUCCESS);
        for (size_t k = 0; k < sizeof again; k++)
            diff2 += img[k] != again[k];
    }
    fprintf(stderr, "stability: %zu bytes differ on the same renderer, %zu on a new one, of %zu\n", diff, diff2, sizeof again);
    REQUIRE(diff == 0);
    REQUIRE(diff2 == 0);
    lf_renderer_destroy(&r2);
}

/* The test's last check: no validation message over its whole run. Destroys *ctx. */
static inline void render_test_end(lf_context **ctx)
{
    uint32_t msgs = lf_context_validation_messages(*ctx);
    fprintf(stderr, "validation messages: %u\n", msgs);
    REQUIRE(msgs == 0);
    lf_context_destroy(ctx);
}

#endif
