/*
 * The terrain's shadows in the built-in renderer, headless on lavapipe with
 * validation on: a flat terrain with a wall 5 m high, seen from straight
 * above under the day preset's sun (shaders/common/lf_light.h).
 *
 * - Every pixel of flat ground (no texel within a cell of its terrain point
 *   above 0, so the mesh and its normals are flat) is in shadow exactly where a CPU ray-march
 *   from its terrain point towards the sun (over the bilinear terrain,
 *   0.02 m steps) meets the terrain, to a pixel: a pixel classed otherwise
 *   than the march says has a neighbour within one pixel that the march
 *   classes as the pixel was drawn (it lies on the shadow's edge). The
 *   class is read from the pixel's colour with the tone map undone: the sun
 *   is warm and the sky blue (lf_light.h), so blue over red is the ground's
 *   albedo ratio (0.73 to 0.87 for every material) when lit and 1.8 times
 *   that in shadow; above 1.1 is shadow.
 * - A second wall raised by a terrain edit (lf_sim_terrain_edit) casts its
 *   shadow in the next frame, checked the same way against the terrain read
 *   back (the light image is recomputed around the tiles whose terrain
 *   moved, not over the whole terrain).
 * - Frames are byte-identical run to run: the same frame twice from one
 *   renderer, and from a second renderer made afresh.
 */
#include <stdint.h>
#include <string.h>
#include "render_test.h"
#include "render_light.h"

#define NX 64
#define NY 48

/* Bilinear terrain at (x, y) (m), texel centres at (i + 0.5) m, clamped to the border texels. */
static double terrain_at(const float *z, double x, double y)
{
    double fx = fmin(fmax(x - 0.5, 0), NX - 1), fy = fmin(fmax(y - 0.5, 0), NY - 1);
    int i = (int)fx, j = (int)fy, i1 = i + 1 < NX ? i + 1 : i, j1 = j + 1 < NY ? j + 1 : j;
    double u = fx - i, v = fy - j;
    return (1 - v) * ((1 - u) * z[j * NX + i] + u * z[j * NX + i1]) + v * ((1 - u) * z[j1 * NX + i] + u * z[j1 * NX + i1]);
}

/* The CPU's answer: does the terrain hide the sun's centre from (x, y)? */
static bool marched_shadow(const float *z, double x, double y)
{
    double l[3];
    day_sun(l);
    double h = hypot(l[0], l[1]), dx = l[0] / h, dy = l[1] / h, tn = l[2] / h, z0 = terrain_at(z, x, y);
    for (double t = 0.02; t < 100; t += 0.02) {
        double qx = x + t * dx, qy = y + t * dy;
        if (qx < 0 || qy < 0 || qx > NX || qy > NY)
            return false;
        if (terrain_at(z, qx, qy) > z0 + t * tn)
            return true;
    }
    return false;
}

/* Checks the frame's shadows on flat ground against the march over terrain z. */
static void check_shadows(lf_renderer *r, const lf_camera *cam, const float *z, const uint8_t *img, const char *name)
{
    static signed char cpu[W * H], gpu[W * H]; /* 1 shadow, 0 lit, -1 not flat ground */
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int k = y * W + x;
            double wx, wy;
            cpu[k] = gpu[k] = -1;
            if (!lf_renderer_pick(r, cam, W, H, x + 0.5, y + 0.5, &wx, &wy))
                continue;
            /* flat ground: the four texels around at 0 and their neighbours too (the
             * mesh's normals come from the neighbouring texels), away from the border */
            int i = (int)floor(wx - 0.5), j = (int)floor(wy - 0.5);
            bool flat_here = i >= 1 && j >= 1 && i + 3 < NX && j + 3 < NY;
            for (int b = j - 1; flat_here && b <= j + 2; b++)
                for (int a = i - 1; flat_here && a <= i + 2; a++)
                    flat_here = z[b * NX + a] == 0;
            if (!flat_here)
                continue;
            cpu[k] = marched_shadow(z, wx, wy);
            /* lit by the sun (warm) or only by the sky (blue): in radiance, blue over
             * red is the albedo's ratio (0.73 to 0.87 for every material) under the
             * sun and the sky together, 1.8 times it under the sky alone */
            double x[3];
            untonemap(img + 4 * k, x);
            gpu[k] = x[2] > 1.1 * x[0];
        }
    int shadow = 0, lit = 0, edge = 0, wrong = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int k = y * W + x;
            if (cpu[k] < 0)
                continue;
            cpu[k] ? shadow++ : lit++;
            if (gpu[k] == cpu[k])
                continue;
            bool near = false;
            for (int dy = -1; dy <= 1 && !near; dy++)
                for (int dx = -1; dx <= 1 && !near; dx++)
                    near = x + dx >= 0 && y + dy >= 0 && x + dx < W && y + dy < H && cpu[k + dy * W + dx] == gpu[k];
            if (near)
                edge++;
            else if (wrong++ < 5)
                fprintf(stderr, "%s: pixel %d,%d drawn %s, the march says %s\n", name, x, y, gpu[k] ? "shadowed" : "lit",
                        cpu[k] ? "shadowed" : "lit");
        }
    fprintf(stderr, "%s: %d flat-ground pixels in the marched shadow, %d lit; %d drawn otherwise within a pixel of the "
                    "shadow's edge, %d farther\n", name, shadow, lit, edge, wrong);
    REQUIRE(shadow > 300);
    REQUIRE(lit > 3000);
    REQUIRE(wrong == 0);
    write_ppm(name, img);
}

int main(void)
{
    lf_context *ctx = render_test_context();
    if (!ctx)
        return TEST_SUMMARY();
    run R;
    flat(&R, NX, NY, 1.0);
    R.sc.vents[0].rate_m3s = 0;
    for (int j = 8; j < 40; j++)
        for (int i = 20; i < 22; i++)
            R.hm.z[j * NX + i] = 5.0f; /* a wall 2 m thick, 32 m long, along y */
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    lf_renderer *r = NULL;
    REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = R.sim }, &r) == LF_SUCCESS);
    if (!r) {
        run_end(&R);
        render_test_end(&ctx);
        return TEST_SUMMARY();
    }
    lf_camera cam = { .target_m = { NX / 2.0, NY / 2.0, 0 }, .yaw_deg = -90, .pitch_deg = 89.9, .distance_m = 70, .fov_y_deg = 45 };
    lf_render_desc rd = { .camera = cam, .view = LF_VIEW_THICKNESS };
    static uint8_t img[W * H * 4];
    float *z = malloc(sizeof(float) * NX * NY);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TERRAIN, z) == LF_SUCCESS);
    REQUIRE(lf_renderer_snapshot(r, &rd, W, H, img) == LF_SUCCESS);
    check_shadows(r, &cam, z, img, "shadow_wall");

    /* byte for byte, the same frame again, and from a new renderer */
    render_test_stable(r, R.sim, &rd, img);

    /* a second wall from an edit: its shadow appears with the next frame */
    lf_terrain_edit e = { .shape = LF_EDIT_LINE, .op = LF_EDIT_RAISE, .n_points = 2,
                          .points_m = { { 44, 12 }, { 44, 36 } }, .width_m = 2, .height_m = 4 };
    REQUIRE(lf_sim_terrain_edit(R.sim, &e) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TERRAIN, z) == LF_SUCCESS);
    double zmax = 0;
    for (int j = 0; j < NY; j++)
        zmax = fmax(zmax, z[j * NX + 44]);
    REQUIRE(zmax > 3.5);
    REQUIRE(lf_renderer_snapshot(r, &rd, W, H, img) == LF_SUCCESS);
    check_shadows(r, &cam, z, img, "shadow_edit");

    /* MSAA (lf_render_desc.samples): the terrain's far border against the sky,
     * a straight slanted edge, from low down. In green (about 200 in the
     * sky, 120 or less on the ground), the single-sampled frame has in each
     * column only sky-like or ground-like pixels at the edge; the 4x frame
     * (the default) has edge pixels strictly between the two sides. */
    {
        lf_camera oc = { .target_m = { NX / 2.0, NY / 2.0, 0 }, .yaw_deg = -70, .pitch_deg = 40, .distance_m = 30, .fov_y_deg = 45 };
        static uint8_t one[W * H * 4], four[W * H * 4];
        lf_render_desc od = { .camera = oc, .view = LF_VIEW_THICKNESS, .samples = 1 };
        REQUIRE(lf_renderer_snapshot(r, &od, W, H, one) == LF_SUCCESS);
        od.samples = 0;
        REQUIRE(lf_renderer_snapshot(r, &od, W, H, four) == LF_SUCCESS);
        write_ppm("shadow_msaa_1x", one);
        write_ppm("shadow_msaa_4x", four);
        int columns = 0, mid1 = 0, mid4 = 0;
        for (int x = 2; x < W - 2; x++) {
            /* the edge in the 1x frame: the first pixel from the top nearer the ground's value than the sky's */
#define BR(img, y) ((int)(img)[4 * ((y) * W + x) + 1])
            int sky = BR(one, 0), y0 = -1;
            for (int y = 1; y < H && y0 < 0; y++)
                if (sky - BR(one, y) > 40)
                    y0 = y;
            if (y0 < 3 || y0 > H - 4)
                continue;
            columns++;
            /* the two sides, two pixels off the edge, and the pixels at it */
            int lo1 = BR(one, y0 + 2), hi1 = BR(one, y0 - 2), lo4 = BR(four, y0 + 2), hi4 = BR(four, y0 - 2);
            int m1 = (hi1 - lo1) / 6, m4 = (hi4 - lo4) / 6;
            bool in1 = false, in4 = false;
            for (int y = y0 - 1; y <= y0; y++) {
                in1 = in1 || (BR(one, y) > lo1 + m1 && BR(one, y) < hi1 - m1);
                in4 = in4 || (BR(four, y) > lo4 + m4 && BR(four, y) < hi4 - m4);
            }
#undef BR
            mid1 += in1;
            mid4 += in4;
        }
        size_t differ = 0;
        for (size_t k = 0; k < sizeof one; k++)
            differ += one[k] != four[k];
        fprintf(stderr, "msaa: %d columns cross the terrain's far edge; edge pixels between sky and ground in %d of them "
                        "at 1x, %d at 4x; %zu bytes differ\n", columns, mid1, mid4, differ);
        REQUIRE(columns > W / 2);
        REQUIRE(mid1 <= columns / 10);
        REQUIRE(mid4 >= columns / 2);
        /* and 4x is byte-stable too */
        REQUIRE(lf_renderer_snapshot(r, &od, W, H, one) == LF_SUCCESS);
        REQUIRE(memcmp(one, four, sizeof one) == 0);
    }

    free(z);
    lf_renderer_destroy(&r);
    run_end(&R);
    render_test_end(&ctx);
    return TEST_SUMMARY();
}
