/*
 * The lava's look in the built-in renderer, headless on lavapipe with
 * validation on, on a thermal + solidify effusion flowing down a plane
 * whose downhill direction is the diagonal (azimuth 45 degrees):
 *
 * - Edge: seen from straight above, the lava-coloured pixels next to a
 *   non-lava one lie within 0.15 of a cell on average (each within half a
 *   cell, at most 5 % beyond 0.3) of the 0.5 contour of the
 *   lava's coverage computed on the CPU from the particles lf_sim_read reads
 *   back (render_test.h's particle_cover: their kernels' sum, 0 up to the
 *   1 cm draw threshold of thickness): the edge follows the particles below
 *   the cell (tests/test_edge.c checks a straight one on a coarse grid);
 *   0.3: 0.15 of a cell, and a pixel (1/7 of a cell), as the lava's
 *   antialiased, translucent rim blends with the ground's colour, which
 *   moves the pixel where is_lava flips.
 * - Glow: the lava's pixels are those the no_glow frame changed from the
 *   frame rendered before the flow. With the glow on (the default), the
 *   terrain 4 to 12 pixels from them is brighter than before the flow, and
 *   no pixel is darker than with no_glow; over 60 pixels away both frames
 *   are the terrain as it was before the flow.
 *   The thickness view has no glow: no_glow changes nothing there.
 * - Heat haze (lf_render_desc.heat_haze = 4 px): the glow frame changes
 *   within 30 pixels of the lava and nowhere over 60 pixels away, the
 *   same twice; -1 and 17 pixels are refused.
 * - Lava light: at night (LF_TIME_NIGHT), without the glow, the ground 1
 *   to 3 cells from the lava is brighter than before the flow (by over 3
 *   of 255 in luminance on average), and no texel beyond the lava light's reach (its
 *   blur's radius, the block and the bilinear fetch) changes at all.
 * - Deposits fade with age: after the vent stops and the margins freeze,
 *   the pixels at texels with a fresh deposit and no lava glow (most of them
 *   lava-coloured, red over green by 40 levels); four e-folding times of
 *   lf_deposit_temperature later the same pixels are cold rock: not
 *   lava-coloured, darker than before the flow (mean luminance below 75 %
 *   of it).
 */
#include <stdint.h>
#include <string.h>
#include "sim/sim_internal.h"
#include "render_test.h"
#include "lf_light.h" /* LF_LAVA_LIGHT_RADIUS, LF_DEPOSIT_COOL_S */

static int imin(int a, int b) { return a < b ? a : b; }
static int imax(int a, int b) { return a > b ? a : b; }

static double luminance(const uint8_t *p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

/* Distance from (x, y) to the 0.5 contour of the particles' coverage
 * (particle_cover, edge texels of cell / LF_EDGE_FACTOR), searched on a grid
 * of cell / 32 within 1.5 cells (crossings located linearly along the grid
 * lines); 1.5 cells when none is that close. */
static double contour_distance(const lf_particle *p, uint32_t np, double cell, double x, double y)
{
    const int n = 96;
    const double s = 3.0 * cell / n;
    static double g[97][97];
    static lf_particle near[4096];
    uint32_t nn = 0; /* the particles whose kernels may reach the search box */
    for (uint32_t k = 0; k < np && nn < 4096; k++) {
        double r = fmax(p[k].kernel_m, 1.5 * cell / LF_EDGE_FACTOR) + 1.5 * cell;
        if (fabs(p[k].x_m - x) < r && fabs(p[k].y_m - y) < r)
            near[nn++] = p[k];
    }
    for (int b = 0; b <= n; b++)
        for (int a = 0; a <= n; a++)
            g[b][a] = particle_cover(near, nn, cell / LF_EDGE_FACTOR, x - 1.5 * cell + a * s, y - 1.5 * cell + b * s) - 0.5;
    double best = 1.5 * cell;
    for (int b = 0; b <= n; b++)
        for (int a = 0; a <= n; a++) {
            double px = x - 1.5 * cell + a * s, py = y - 1.5 * cell + b * s;
            if (a < n && (g[b][a] > 0) != (g[b][a + 1] > 0)) {
                double f = g[b][a] / (g[b][a] - g[b][a + 1]);
                best = fmin(best, hypot(px + f * s - x, py - y));
            }
            if (b < n && (g[b][a] > 0) != (g[b + 1][a] > 0)) {
                double f = g[b][a] / (g[b][a] - g[b + 1][a]);
                best = fmin(best, hypot(px - x, py + f * s - y));
            }
        }
    return best;
}

int main(void)
{
    lf_context *ctx = render_test_context();
    if (!ctx)
        return TEST_SUMMARY();

    static lf_scene sc;
    const char *ov[] = { "terrain.source=plane", "terrain.size_m=48 48", "terrain.cell_m=1", "terrain.slope_deg=6",
                         "terrain.downhill_azimuth_deg=45", "vent.x_m=16", "vent.y_m=16", "vent.radius_m=2.5",
                         "vent.rate_m3s=2", "vent.stop_s=15", "lava.viscosity_pas=1000", "effects.thermal=on",
                         "effects.solidify=on", "thermal.solidus_k=1405", "numerics.max_particles=6000" };
    lf_heightmap hm;
    lf_sim *sim = render_test_sim(ctx, &sc, &hm, ov, (int)(sizeof ov / sizeof ov[0]), "look");
    lf_renderer *r = NULL;
    if (sim)
        REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = sim }, &r) == LF_SUCCESS);
    if (!r) {
        lf_sim_destroy(&sim);
        lf_context_destroy(&ctx);
        return TEST_SUMMARY();
    }
    int nx = hm.nx, ny = hm.ny;
    double cell = hm.cell_m;
    float *thick = malloc(sizeof(float) * nx * ny), *dep = malloc(sizeof(float) * nx * ny);
    float *terr = malloc(sizeof(float) * nx * ny);
    static uint8_t before[W * H * 4], img[W * H * 4];

    /* straight down over the lava's side of the plane, about 7 pixels a cell */
    lf_camera cam = { .target_m = { 22, 22, 0 }, .yaw_deg = -90, .pitch_deg = 89.9, .distance_m = 42, .fov_y_deg = 45 };
    cam.target_m[2] = hm.z[22 * nx + 22];
    float m[16];
    lf_camera_matrix(&cam, (double)W / H, m);
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE }, W, H, before) ==
            LF_SUCCESS);
    write_ppm("look_before", before);
    static uint8_t before_night[W * H * 4];
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE, .time = LF_TIME_NIGHT }, W, H,
                                 before_night) == LF_SUCCESS);

    /* the edge, while the vent still feeds the flow */
    REQUIRE(lf_sim_advance_to(sim, 12.0) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick) == LF_SUCCESS);
    uint32_t np = 0;
    lf_particle *parts = malloc(sizeof(lf_particle) * sc.numerics.max_particles);
    REQUIRE(lf_sim_read(sim, NULL, parts, sc.numerics.max_particles, &np) == LF_SUCCESS);
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_THICKNESS }, W, H, img) ==
            LF_SUCCESS);
    write_ppm("look_edge", img);
    int edge = 0, far_edge = 0;
    double worst = 0, sum = 0;
    for (int y = 1; y + 1 < H; y++)
        for (int x = 1; x + 1 < W; x++) {
            const uint8_t *p = img + 4 * (y * W + x);
            if (!is_lava(p))
                continue;
            bool border = !is_lava(p - 4) || !is_lava(p + 4) || !is_lava(p - 4 * W) || !is_lava(p + 4 * W);
            if (!border)
                continue;
            double wx, wy;
            if (!lf_renderer_pick(r, &cam, W, H, x + 0.5, y + 0.5, &wx, &wy))
                continue;
            double d = contour_distance(parts, np, cell, wx, wy) / cell;
            edge++;
            sum += d;
            worst = fmax(worst, d);
            far_edge += d >= 0.3;
        }
    fprintf(stderr, "edge: %d edge pixels, distance to the particles' coverage's 0.5 contour: mean %.3f, worst %.3f cells; "
                    "%d at 0.3 of a cell or more\n", edge, edge ? sum / edge : 0.0, worst, far_edge);
    REQUIRE(edge > 100);
    /* within 0.15 of a cell on average and half a cell everywhere, and at
     * most 5 % of the edge beyond 0.3 of a cell (measured: mean 0.106, and
     * 6 of 160 pixels, along one stretch of the edge, at 0.31-0.39) */
    REQUIRE(edge && sum / edge <= 0.15);
    REQUIRE(worst < 0.5);
    REQUIRE(far_edge <= edge / 20);
    free(parts);

    /* the glow, on the same frame */
    static uint8_t off[W * H * 4];
    static int dist[W * H];
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE }, W, H, img) ==
            LF_SUCCESS);
    write_ppm("look_glow", img);
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE, .no_glow = true }, W, H,
                                 off) == LF_SUCCESS);
    write_ppm("look_no_glow", off);
    /* pixel distance (4-neighbour) to the nearest pixel the lava changed in the no-glow frame */
    int lava_px = 0;
    for (int k = 0; k < W * H; k++) {
        const uint8_t *o = off + 4 * k, *b = before + 4 * k;
        bool changed = abs(o[0] - b[0]) > 1 || abs(o[1] - b[1]) > 1 || abs(o[2] - b[2]) > 1;
        dist[k] = changed ? 0 : W + H;
        lava_px += changed;
    }
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int k = y * W + x;
            if (x > 0 && dist[k - 1] + 1 < dist[k])
                dist[k] = dist[k - 1] + 1;
            if (y > 0 && dist[k - W] + 1 < dist[k])
                dist[k] = dist[k - W] + 1;
        }
    for (int y = H - 1; y >= 0; y--)
        for (int x = W - 1; x >= 0; x--) {
            int k = y * W + x;
            if (x + 1 < W && dist[k + 1] + 1 < dist[k])
                dist[k] = dist[k + 1] + 1;
            if (y + 1 < H && dist[k + W] + 1 < dist[k])
                dist[k] = dist[k + W] + 1;
        }
    int ring = 0, far = 0, far_changed = 0, darker = 0;
    double glow_sum = 0;
    for (int k = 0; k < W * H; k++) {
        const uint8_t *a = img + 4 * k, *o = off + 4 * k, *b = before + 4 * k;
        for (int c = 0; c < 3; c++)
            darker += a[c] + 1 < o[c];
        if (dist[k] >= 4 && dist[k] <= 12) {
            ring++;
            glow_sum += (a[0] + a[1] + a[2]) - (b[0] + b[1] + b[2]);
        } else if (dist[k] > 60) {
            far++;
            for (int c = 0; c < 3; c++)
                if (abs(a[c] - b[c]) > 1 || abs(o[c] - b[c]) > 1) {
                    far_changed++;
                    break;
                }
        }
    }
    double glow = ring ? glow_sum / (3.0 * ring) : 0;
    fprintf(stderr, "glow: %d lava pixels; the ring 4-12 px around them (%d px) is %.1f levels brighter than before the "
                    "flow with the glow; %d channel values darker with the glow than without; %d of %d pixels over 60 px "
                    "away changed\n",
            lava_px, ring, glow, darker, far_changed, far);
    REQUIRE(lava_px > 300);
    REQUIRE(ring > 500);
    REQUIRE(glow > 0.5); /* the far pixels do not change at all, so any mean rise is the glow's light */
    REQUIRE(darker == 0);
    REQUIRE(far > 1000);
    REQUIRE(far_changed == 0);

    /* the heat haze: the glow frame displaced near the lava only, the same twice; out of range refused */
    {
        static uint8_t hz[W * H * 4], hz2[W * H * 4];
        lf_render_desc hd = { .camera = cam, .view = LF_VIEW_TEMPERATURE, .heat_haze = 4 };
        REQUIRE(lf_renderer_snapshot(r, &hd, W, H, hz) == LF_SUCCESS);
        REQUIRE(lf_renderer_snapshot(r, &hd, W, H, hz2) == LF_SUCCESS);
        write_ppm("look_haze", hz);
        int near_moved = 0, far_moved = 0;
        for (int k = 0; k < W * H; k++) {
            bool moved = memcmp(hz + 4 * k, img + 4 * k, 3) != 0;
            near_moved += moved && dist[k] <= 30;
            far_moved += moved && dist[k] > 60;
        }
        fprintf(stderr, "heat haze 4 px: %d pixels within 30 px of the lava differ from the glow frame, %d over 60 px away\n",
                near_moved, far_moved);
        REQUIRE(near_moved > 200);
        REQUIRE(far_moved == 0);
        REQUIRE(memcmp(hz, hz2, sizeof hz) == 0);
        hd.heat_haze = -1;
        REQUIRE(lf_renderer_snapshot(r, &hd, W, H, hz) == LF_ERROR_INVALID_ARGUMENT);
        hd.heat_haze = 17;
        REQUIRE(lf_renderer_snapshot(r, &hd, W, H, hz) == LF_ERROR_INVALID_ARGUMENT);
    }
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_THICKNESS, .no_glow = true }, W, H,
                                 off) == LF_SUCCESS);
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_THICKNESS }, W, H, img) ==
            LF_SUCCESS);
    REQUIRE(memcmp(off, img, sizeof img) == 0);

    /* the lava lights the ground at night: no glow (no bloom), the ground within 1 to 3 cells of the lava */
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE, .no_glow = true,
                                                      .time = LF_TIME_NIGHT }, W, H, img) == LF_SUCCESS);
    write_ppm("look_night", img);
    /* the light's reach: the blur's radius in blocks (one texel each on this terrain), the block and the bilinear fetch */
    const int reach = LF_LAVA_LIGHT_RADIUS + 2;
    int near_n = 0, far_n = 0, far_changed_n = 0;
    double near_gain = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            if (thick[j * nx + i] > 0)
                continue;
            int d = nx + ny; /* Chebyshev distance in cells to the nearest texel with lava */
            for (int b = j - reach - 1; b <= j + reach + 1; b++)
                for (int a = i - reach - 1; a <= i + reach + 1; a++)
                    if (a >= 0 && b >= 0 && a < nx && b < ny && thick[b * nx + a] > 0.03f)
                        d = imin(d, imax(abs(a - i), abs(b - j)));
            double px, py;
            if (!project(m, (i + 0.5) * cell, (j + 0.5) * cell, hm.z[j * nx + i], &px, &py))
                continue;
            const uint8_t *a = pixel(img, px, py), *b = pixel(before_night, px, py);
            if (!a)
                continue;
            if (d >= 1 && d <= 3) {
                near_n++;
                near_gain += luminance(a) - luminance(b);
            } else if (d > reach + 1) {
                far_n++;
                far_changed_n += abs(a[0] - b[0]) > 1 || abs(a[1] - b[1]) > 1 || abs(a[2] - b[2]) > 1;
            }
        }
    if (near_n)
        near_gain /= near_n;
    fprintf(stderr, "night: the ground 1-3 cells from the lava (%d texels) is %.1f levels brighter than before the flow "
                    "(no glow); %d of %d texels beyond the lava light's reach (%d cells) changed\n",
            near_n, near_gain, far_changed_n, far_n, reach + 1);
    REQUIRE(near_n > 30);
    REQUIRE(near_gain > 3);
    REQUIRE(far_n > 100);
    REQUIRE(far_changed_n == 0);

    /* fresh rock: the vent has stopped, the margins have frozen; the renderer
     * dates the deposits it sees grow (this frame), so they are fresh here */
    REQUIRE(lf_sim_advance_to(sim, 60.0) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(sim, LF_FIELD_DEPOSIT, dep) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(sim, LF_FIELD_TERRAIN, terr) == LF_SUCCESS);
    static uint8_t fresh[W * H * 4];
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE, .no_glow = true }, W, H,
                                 fresh) == LF_SUCCESS);
    write_ppm("look_deposit_fresh", fresh);
    /* cooled rock: the same surface 4 e-folding times of lf_deposit_temperature
     * later (the simulation's clock moved on, its fields kept: the renderer's
     * fade alone), the colour of the rock itself */
    const float t_old = (float)(60.0 + 4 * LF_DEPOSIT_COOL_S);
    lf_sim_upload(sim, LF_B_STATE, offsetof(SimState, t), sizeof t_old, &t_old);
    sim->surface_fresh = true; /* the renderer draws the surface as it is, with no rebuild */
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_TEMPERATURE, .no_glow = true }, W, H,
                                 img) == LF_SUCCESS);
    write_ppm("look_deposit", img);
    int n = 0, red = 0, red_fresh = 0;
    double lum_before = 0, lum_after = 0, rgb_b[3] = { 0 }, rgb_a[3] = { 0 }, rgb_f[3] = { 0 };
    for (int j = 1; j + 1 < ny; j++)
        for (int i = 1; i + 1 < nx; i++) {
            /* a deposit of at least 2 cm here and around, and no lava within a cell */
            bool ok = true;
            for (int dj = -1; ok && dj <= 1; dj++)
                for (int di = -1; ok && di <= 1; di++) {
                    int k = (j + dj) * nx + i + di;
                    ok = dep[k] >= 0.02f && !(thick[k] > 0);
                }
            double px, py;
            if (!ok || !project(m, (i + 0.5) * cell, (j + 0.5) * cell, terr[j * nx + i], &px, &py))
                continue;
            const uint8_t *a = pixel(img, px, py), *b = pixel(before, px, py), *f = pixel(fresh, px, py);
            if (!a)
                continue;
            n++;
            red += is_lava(a);
            red_fresh += is_lava(f);
            for (int c = 0; c < 3; c++)
                rgb_f[c] += f[c];
            lum_after += luminance(a);
            lum_before += luminance(b);
            for (int c = 0; c < 3; c++)
                rgb_a[c] += a[c], rgb_b[c] += b[c];
        }
    if (n) {
        lum_after /= n, lum_before /= n;
        for (int c = 0; c < 3; c++)
            rgb_a[c] /= n, rgb_b[c] /= n, rgb_f[c] /= n;
    }
    fprintf(stderr, "deposit: %d texels with rock and no lava: mean colour before the flow %.0f %.0f %.0f "
                    "(luminance %.1f); fresh (t = 60 s) %.0f %.0f %.0f, %d lava-coloured; at %.0f s %.0f %.0f %.0f "
                    "(luminance %.1f), %d lava-coloured\n",
            n, rgb_b[0], rgb_b[1], rgb_b[2], lum_before, rgb_f[0], rgb_f[1], rgb_f[2], red_fresh, t_old, rgb_a[0], rgb_a[1],
            rgb_a[2], lum_after, red);
    REQUIRE(n >= 20);
    /* fresh rock glows: red above green by 40 levels and more than the old rock's */
    REQUIRE(rgb_f[0] - rgb_f[1] > 40);
    REQUIRE(rgb_f[0] - rgb_f[1] > rgb_a[0] - rgb_a[1] + 30);
    REQUIRE(2 * red_fresh > n);
    REQUIRE(lum_after < 0.75 * lum_before);
    REQUIRE(red == 0);

    free(thick);
    free(dep);
    free(terr);
    lf_renderer_destroy(&r);
    lf_sim_destroy(&sim);
    lf_heightmap_free(&hm);
    render_test_end(&ctx);
    return TEST_SUMMARY();
}
