/*
 * The crust moves with the flow in the built-in renderer, end to end on
 * lavapipe with validation on: a uniform sheet of crusting lava (1 m thick,
 * 60 K above the solidus) with a uniform velocity is written into the
 * surface and flow images by the surface pass itself (from uploaded field
 * and velocity grids), and rendered from straight above at two simulated
 * times (the clock in the simulation's state, which the lava shader reads).
 *
 * - With u = (1.5, 1.0) m/s, t = 1.6 s and 2.4 s (either side of a quarter
 *   of the flow map's period, no layer wrapping between): the normalised
 *   cross-correlation of the two frames' luminance peaks within one
 *   projected texel of u dt, projected with the renderer's own camera
 *   matrix; u dt is more than a texel, so a pattern fixed in the terrain's
 *   frame would fail.
 * - With u = 0 the two frames are identical, byte for byte.
 */
#include <stdint.h>
#include <string.h>
#include "sim/sim_internal.h"
#include "testsim.h"
#include "render_light.h"

#define W 256
#define H 256
#define N 64          /* texels per side, 1 m cells */
#define MAX_SHIFT 16  /* searched shifts, pixels each way */
#define SOLIDUS_K 1300.0

static void project_z(const float m[16], double x, double y, double z, double *px, double *py)
{
    double cx = m[0] * x + m[4] * y + m[8] * z + m[12], cy = m[1] * x + m[5] * y + m[9] * z + m[13];
    double cw = m[3] * x + m[7] * y + m[11] * z + m[15];
    *px = (cx / cw + 1) * 0.5 * W;
    *py = (cy / cw + 1) * 0.5 * H;
}

static void project(const float m[16], double x, double y, double *px, double *py) { project_z(m, x, y, 0, px, py); }

/* The surface pass over every tile, from a uniform sheet moving at (ux, uy). */
static void write_sheet(lf_sim *sim, float ux, float uy, float T)
{
    size_t nt = (size_t)N * N;
    float *field = malloc(nt * 8), *flow = malloc(nt * 8);
    uint32_t ntile = lf_sim_tiles(&sim->params), *list = malloc(ntile * 4);
    REQUIRE(field && flow && list);
    if (!field || !flow || !list)
        return;
    for (size_t k = 0; k < nt; k++) {
        field[2 * k] = 1.0f, field[2 * k + 1] = T;
        flow[2 * k] = ux, flow[2 * k + 1] = uy;
    }
    for (uint32_t k = 0; k < ntile; k++)
        list[k] = k;
    uint32_t d[3] = { ntile, 1, 1 };
    lf_sim_upload(sim, LF_B_FIELD, 0, nt * 8, field);
    lf_sim_upload(sim, LF_B_FLOW, 0, nt * 8, flow);
    lf_sim_upload(sim, LF_B_TILE_LIST, 0, ntile * 4, list);
    lf_sim_upload(sim, LF_B_DISPATCH, (VkDeviceSize)LF_DISPATCH_TILES * 12, 12, d);
    VkCommandBuffer cmd;
    REQUIRE(lf_cmd_begin(sim->ctx, &cmd) == LF_SUCCESS);
    sim->ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, sim->layout, 1, 1, &sim->surface_set, 0, NULL);
    lf_sim_record(sim, cmd, sim->parity, &(lf_pass_call){ LF_PASS_SURFACE, 0 }, 1, LF_MODE_REFRESH);
    REQUIRE(lf_cmd_submit_wait(sim->ctx, cmd) == LF_SUCCESS);
    sim->surface_fresh = true; /* the renderer draws these images as they are, with no rebuild */
    free(field);
    free(flow);
    free(list);
}

static void snapshot_at(lf_sim *sim, lf_renderer *r, const lf_camera *cam, float t, uint8_t *rgba)
{
    lf_sim_upload(sim, LF_B_STATE, offsetof(SimState, t), sizeof t, &t);
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = *cam, .view = LF_VIEW_TEMPERATURE, .no_glow = true }, W, H,
                                 rgba) == LF_SUCCESS);
}

static void luminance(const uint8_t *p, double *l)
{
    for (int k = 0; k < W * H; k++)
        l[k] = 0.2126 * p[4 * k] + 0.7152 * p[4 * k + 1] + 0.0722 * p[4 * k + 2];
}

int main(void)
{
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    run R;
    flat(&R, N, N, 1.0);
    R.sc.effects.thermal = true;
    R.sc.thermal.solidus_k = SOLIDUS_K;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    lf_surface_info si;
    lf_renderer *r = NULL;
    REQUIRE(lf_sim_surface(R.sim, &si) == LF_SUCCESS);
    REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = R.sim }, &r) == LF_SUCCESS);
    uint8_t *a = malloc(W * H * 4), *b = malloc(W * H * 4);
    double *la = malloc(sizeof(double) * W * H), *lb = malloc(sizeof(double) * W * H);
    REQUIRE(a && b && la && lb && r);
    if (!a || !b || !la || !lb || !r)
        return TEST_SUMMARY();
    lf_camera cam = { .target_m = { N / 2.0, N / 2.0, 0 }, .yaw_deg = -90, .pitch_deg = 89.9, .distance_m = 70, .fov_y_deg = 45 };
    float m[16];
    lf_camera_matrix(&cam, (double)W / H, m);
    const double T = LF_CRUST_FLOW_PERIOD_S;
    const float t1 = (float)(0.2 * T), t2 = (float)(0.3 * T), ux = 1.5f, uy = 1.0f;

    /* a uniform flow */
    write_sheet(R.sim, ux, uy, (float)(SOLIDUS_K + 60.0));
    snapshot_at(R.sim, r, &cam, t1, a);
    snapshot_at(R.sim, r, &cam, t2, b);
    luminance(a, la);
    luminance(b, lb);
    double x0, y0, x1, y1, cx, cy;
    project(m, N / 2.0, N / 2.0, &x0, &y0);
    project(m, N / 2.0 + ux * (t2 - t1), N / 2.0 + uy * (t2 - t1), &x1, &y1);
    project(m, N / 2.0 + 1.0, N / 2.0, &cx, &cy);
    double texel_px = hypot(cx - x0, cy - y0);
    double mean = 0, var = 0;
    for (int k = 0; k < W * H; k++)
        mean += la[k] / (W * H);
    for (int k = 0; k < W * H; k++)
        var += (la[k] - mean) * (la[k] - mean) / (W * H);
    int sx = 0, sy = 0;
    double c = test_best_shift(la, lb, W, H, MAX_SHIFT + 40, MAX_SHIFT, &sx, &sy);
    double err = hypot(sx - (x1 - x0), sy - (y1 - y0));
    printf("uniform flow (%.1f, %.1f) m/s over %.2f s: peak at (%d, %d) px, u dt projects to (%.2f, %.2f) px "
           "(a texel: %.2f px), error %.2f px, peak %.3f, luminance sd %.1f\n",
           ux, uy, t2 - t1, sx, sy, x1 - x0, y1 - y0, texel_px, err, c, sqrt(var));
    REQUIRE(sqrt(var) > 5);            /* the frame shows plates and cracks */
    REQUIRE(hypot(x1 - x0, y1 - y0) > texel_px);
    REQUIRE(err <= texel_px);
    REQUIRE(c > 0.7);

    /* no flow: the frame does not change with time */
    write_sheet(R.sim, 0, 0, (float)(SOLIDUS_K + 60.0));
    snapshot_at(R.sim, r, &cam, t1, a);
    snapshot_at(R.sim, r, &cam, t2, b);
    size_t diff = 0;
    for (int k = 0; k < W * H * 4; k++)
        diff += a[k] != b[k];
    printf("no flow: %zu of %d bytes differ between t = %.1f s and %.1f s\n", diff, W * H * 4, t1, t2);
    REQUIRE(diff == 0);

    /* cold crust: the basalt's albedo seen through the renderer. A sheet
     * 300 K below the solidus (crust fraction 1, its cracks' melt too cool
     * to show) under the day light of lf_light.h; at the pixels the shared
     * lf_crust_plates puts well inside a plate (cover and rim value 1), the
     * albedo recovered from the pixel (the tone map undone, the specular
     * and the sky's reflection of lf_lit taken off, divided by the sun's and
     * the sky's light, over the plate cover) lies in [LF_BASALT_ALBEDO_MIN,
     * LF_BASALT_ALBEDO_MAX] and within 0.01 of lf_crust_albedo there */
    write_sheet(R.sim, 0, 0, (float)(SOLIDUS_K - 300.0));
    snapshot_at(R.sim, r, &cam, t1, a);
    const double haze[3] = { LF_DAY_HAZE_R, LF_DAY_HAZE_G, LF_DAY_HAZE_B };
    double eye[3] = { N / 2.0, N / 2.0, 70.0 }; /* pitch 89.9: straight above the target, to 0.1 m */
    double px_m = 1.0 / texel_px, aa = px_m * sqrt(2.0) / LF_CRUST_PLATE_M;
    /* and back: the terrain point at a pixel's centre (the sheet's plane parallels the image's: an affine map) */
    double ox, oy, exx, exy, eyx, eyy;
    project_z(m, 0, 0, 1.0, &ox, &oy); /* the sheet's surface: 1 m over the flat terrain */
    project_z(m, 1, 0, 1.0, &exx, &exy);
    project_z(m, 0, 1, 1.0, &eyx, &eyy);
    double det = (exx - ox) * (eyy - oy) - (eyx - ox) * (exy - oy);
    int n_in = 0, n_out = 0, n_off = 0;
    double alo = 1, ahi = 0, worst = 0;
    for (int y = 4; y < H - 4; y++)
        for (int x = 4; x < W - 4; x++) {
            double qx = x + 0.5 - ox, qy = y + 0.5 - oy;
            double wx = (qx * (eyy - oy) - qy * (eyx - ox)) / det, wy = ((exx - ox) * qy - (exy - oy) * qx) / det;
            /* well inside a plate: there and a pixel away each way (the cover of
             * an octave below the pixel is its mean share, under 1) */
            float cool, gx, gy, cover = 1.0f, low = 1.0f;
            for (int k = 0; k < 5; k++) {
                double dx = k == 1 ? px_m : k == 2 ? -px_m : 0, dy = k == 3 ? px_m : k == 4 ? -px_m : 0;
                float c = lf_crust_plates((float)(wx + dx), (float)(wy + dy), 0, 0, t1, (float)LF_CRUST_PLATE_M, 1.0f, (float)aa,
                                          &cool, &gx, &gy);
                if (k == 0)
                    cover = c;
                low = fminf(low, c);
                if (cool < 0.999f)
                    low = 0;
            }
            if (low < 0.95f)
                continue;
            /* the pixel's radiance against that of albedo 0 and 1 (lf_lit is affine in the albedo) */
            double xs[3], r0[3], r1[3], dist;
            const double p[3] = { wx, wy, 1.0 }, zero[3] = { 0, 0, 0 }, one[3] = { 1, 1, 1 };
            day_flat_radiance(zero, p, eye, 1, 1, LF_CRUST_ROUGHNESS, r0, &dist);
            day_flat_radiance(one, p, eye, 1, 1, LF_CRUST_ROUGHNESS, r1, &dist);
            double fog = exp(-LF_DAY_EXTINCTION * dist);
            untonemap(a + 4 * (y * W + x), xs);
            double al = 0;
            for (int c = 0; c < 3; c++)
                al += ((xs[c] - haze[c] * (1 - fog)) / fog - r0[c]) / (r1[c] - r0[c]) / 3; /* exposure 1 */
            al /= cover; /* the rest is the cracks: black (their sheen is LF_MELT_SHEEN of it, left in) */
            double want = lf_crust_albedo((float)wx, (float)wy, 0, 0, t1);
            n_in++;
            alo = fmin(alo, al), ahi = fmax(ahi, al);
            n_out += al < LF_BASALT_ALBEDO_MIN - 0.005 || al > LF_BASALT_ALBEDO_MAX + 0.005;
            n_off += fabs(al - want) > 0.01;
            worst = fmax(worst, fabs(al - want));
        }
    printf("cold crust: %d pixels inside plates, albedo from the pixels %.4f to %.4f (range %.2f to %.2f; %d outside by more "
           "than 0.005), worst %.4f from lf_crust_albedo (%d beyond 0.01)\n",
           n_in, alo, ahi, LF_BASALT_ALBEDO_MIN, LF_BASALT_ALBEDO_MAX, n_out, worst, n_off);
    REQUIRE(n_in > 500);
    REQUIRE(n_out == 0);
    REQUIRE(n_off == 0);
    REQUIRE(ahi - alo > 0.02);

    free(a);
    free(b);
    free(la);
    free(lb);
    lf_renderer_destroy(&r);
    run_end(&R);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
