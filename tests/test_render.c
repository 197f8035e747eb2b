/*
 * The built-in renderer, headless on lavapipe with validation on: a frame
 * shows lava-coloured pixels where the thickness grid has lava and none
 * elsewhere. The expectation is the grid itself projected through
 * lf_camera_matrix with the same camera (not a golden image): pixels at the
 * projected centres of texels well inside the lava must be lava-coloured, and
 * no pixel farther than a projected cell (plus a few pixels) from every lava
 * texel may be. The particle view is checked the same way against the
 * particles read back, the HUD by its pixels, picking by a round trip. A map
 * overlay (left half 1, right half 0, a block without values) over a flat
 * terrain seen from above is checked pixel by pixel against the colours the
 * documented ramp, opacity and hill shading give on the CPU, and the HUD's
 * legend cells against the ramp's end colours.
 */
#include <stdint.h>
#include <string.h>
#include "render_test.h"
#include "render_light.h"

/* Particle discs are saturated blue (the sky is paler, b = 204). */
static bool is_particle(const uint8_t *p) { return p[2] >= 230 && p[0] < 160; }

/* Marks pixels within radius of (px, py). */
static void stamp(uint8_t *mask, double px, double py, double radius)
{
    int x0 = (int)floor(px - radius), x1 = (int)ceil(px + radius);
    int y0 = (int)floor(py - radius), y1 = (int)ceil(py + radius);
    for (int y = y0 < 0 ? 0 : y0; y <= y1 && y < H; y++)
        for (int x = x0 < 0 ? 0 : x0; x <= x1 && x < W; x++)
            if ((x + 0.5 - px) * (x + 0.5 - px) + (y + 0.5 - py) * (y + 0.5 - py) <= radius * radius)
                mask[y * W + x] = 1;
}

/* The lava check for one view: returns the number of misplaced pixels. */
static void check_lava(lf_renderer *r, const lf_camera *cam, lf_view view, const float *thick, const float *terr,
                       int nx, int ny, double cell, const char *name)
{
    static uint8_t img[W * H * 4], near[W * H];
    REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = *cam, .view = view }, W, H, img) == LF_SUCCESS);
    float m[16];
    lf_camera_matrix(cam, (double)W / H, m);
    /* the projected size of a cell, for the margin */
    double cell_px = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            if (thick[j * nx + i] > 0) {
                double x = (i + 0.5) * cell, y = (j + 0.5) * cell, z = terr[j * nx + i] + thick[j * nx + i];
                double ax, ay, bx, by, cx, cy;
                if (project(m, x, y, z, &ax, &ay) && project(m, x + cell, y, z, &bx, &by) &&
                    project(m, x, y + cell, z, &cx, &cy))
                    cell_px = fmax(cell_px, fmax(hypot(bx - ax, by - ay), hypot(cx - ax, cy - ay)));
            }
    double margin = cell_px + 3;
    memset(near, 0, sizeof near);
    int inside = 0, inside_ok = 0, lava_texels = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            float h = thick[j * nx + i];
            if (!(h > 0))
                continue;
            lava_texels++;
            double px, py;
            if (!project(m, (i + 0.5) * cell, (j + 0.5) * cell, terr[j * nx + i] + h, &px, &py))
                continue;
            stamp(near, px, py, margin);
            /* well inside: every texel within two cells carries more than the draw threshold */
            bool deep = i >= 2 && j >= 2 && i < nx - 2 && j < ny - 2;
            for (int dj = -2; deep && dj <= 2; dj++)
                for (int di = -2; deep && di <= 2; di++)
                    deep = thick[(j + dj) * nx + i + di] > 0.03f;
            const uint8_t *p = pixel(img, px, py);
            if (deep && p) {
                inside++;
                inside_ok += is_lava(p);
            }
        }
    int lava_px = 0, stray = 0, stray_far = 0;
    for (int k = 0; k < W * H; k++)
        if (is_lava(img + 4 * k)) {
            lava_px++;
            if (!near[k])
                stray++;
        }
    (void)stray_far;
    fprintf(stderr, "%s: %d lava texels, cell %.1f px, margin %.1f px: %d/%d pixels inside the lava are lava-coloured, "
                    "%d lava-coloured pixels, %d of them away from every lava texel\n",
            name, lava_texels, cell_px, margin, inside_ok, inside, lava_px, stray);
    REQUIRE(lava_texels > 100);
    REQUIRE(inside > 50);
    REQUIRE(inside_ok == inside);
    REQUIRE(stray == 0);
    write_ppm(name, img);
}

/* The documented overlay (docs/FORMATS.md, "render-map"): ramp ends, opacity. */
static const double RAMP0[3] = { 1.00, 0.95, 0.60 }, RAMP1[3] = { 0.50, 0.00, 0.15 };
static const double OPACITY = 0.85;

static bool near_rgb(const uint8_t *p, const double want[3], double shade)
{
    for (int k = 0; k < 3; k++)
        if (fabs(p[k] - want[k] * shade * 255.0) > 2.0)
            return false;
    return true;
}

/* The display colour the renderer's documented light gives flat ground at
 * (x, y, 0) seen from eye at a pixel footprint of foot m: the material of
 * flat low ground (lf_terrain_albedo at slope 0, curvature 0, elevation 0, unscorched)
 * with its detail noise, under the map's ramp colour (as an albedo) at
 * opacity `over`, lit by the day's sun (no shadow on flat ground) and sky
 * (no occlusion), through the haze and the tone map (render_light.h). */
static void flat_ground(double x, double y, const double eye[3], double foot, const double ramp[3], double over, double out[3])
{
    float detail = lf_terrain_detail((float)x, (float)y, (float)foot);
    double alb[3], rad[3], dist, p[3] = { x, y, 0 };
    for (int c = 0; c < 3; c++)
        alb[c] = (1 - over) * lf_terrain_albedo(0, 0, 0, detail, 0, c) + over * lf_srgb_decode((float)ramp[c]);
    day_flat_radiance(alb, p, eye, 1, 1, LF_TERRAIN_ROUGHNESS, rad, &dist);
    day_display(rad, dist, out);
}

static void check_overlay(lf_context *ctx)
{
    static lf_scene sc;
    const char *ov[] = { "terrain.source=flat", "terrain.size_m=40 30", "terrain.cell_m=1", "vent.x_m=5", "vent.y_m=5",
                         "vent.rate_m3s=0" };
    lf_heightmap hm;
    lf_sim *sim = render_test_sim(ctx, &sc, &hm, ov, (int)(sizeof ov / sizeof ov[0]), NULL);
    lf_renderer *r = NULL;
    if (sim)
        REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = sim }, &r) == LF_SUCCESS);
    if (!r) {
        lf_sim_destroy(&sim);
        lf_heightmap_free(&hm);
        return;
    }
    int nx = hm.nx, ny = hm.ny;
    float *map = malloc(sizeof(float) * nx * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            map[j * nx + i] = i < nx / 2 ? (j >= 2 * ny / 3 && i < nx / 4 ? NAN : 1.0f) : 0.0f;
    /* refused: another size, a value outside [0, 1]; nothing changes */
    REQUIRE(lf_renderer_set_overlay(r, map, nx - 1, ny) == LF_ERROR_INVALID_ARGUMENT);
    map[7] = 1.5f;
    REQUIRE(lf_renderer_set_overlay(r, map, nx, ny) == LF_ERROR_INVALID_ARGUMENT);
    map[7] = 1.0f;
    REQUIRE(lf_renderer_set_overlay(r, map, nx, ny) == LF_SUCCESS);

    lf_camera cam = { .target_m = { 20, 15, 0 }, .yaw_deg = -90, .pitch_deg = 89.9, .distance_m = 40, .fov_y_deg = 45 };
    float m[16];
    lf_camera_matrix(&cam, (double)W / H, m);
    static uint8_t img[W * H * 4];
    /* straight above the target (pitch 89.9: to 0.07 m); a pixel's footprint */
    const double eye[3] = { 20, 15, 40 }, foot = sqrt(2.0) * 2 * 40 * tan(22.5 * M_PI / 180) / H;
    for (int pass = 0; pass < 2; pass++) {
        REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_THICKNESS }, W, H, img) ==
                LF_SUCCESS);
        int n_map = 0, n_bare = 0, bad = 0;
        for (int j = 1; j + 1 < ny; j++)
            for (int i = 1; i + 1 < nx; i++) {
                if (abs(2 * i + 1 - nx) < 4 || (i < nx / 2 && abs(3 * j - 2 * ny) < 4) || (j >= 2 * ny / 3 && abs(4 * i + 2 - nx) < 5))
                    continue; /* within a cell of an edge of the map or of the block without values */
                double px, py, wx, wy;
                if (!project(m, i + 0.5, j + 0.5, 0, &px, &py) || !pixel(img, px, py))
                    continue;
                /* the terrain point at the pixel's centre */
                REQUIRE(lf_renderer_pick(r, &cam, W, H, floor(px) + 0.5, floor(py) + 0.5, &wx, &wy));
                float v = map[j * nx + i];
                bool drawn = pass == 0 && v > 0;
                double want[3];
                flat_ground(wx, wy, eye, foot, RAMP1, drawn ? OPACITY : 0, want);
                const uint8_t *q = pixel(img, px, py);
                if (!near_rgb(q, want, 1.0 / 255)) {
                    if (bad++ < 5)
                        fprintf(stderr, "overlay pass %d: cell %d,%d value %g: pixel %d %d %d, expected %.1f %.1f %.1f\n", pass, i,
                                j, v, q[0], q[1], q[2], want[0], want[1], want[2]);
                }
                drawn ? n_map++ : n_bare++;
            }
        fprintf(stderr, "overlay pass %d: %d map pixels, %d bare pixels, %d wrong\n", pass, n_map, n_bare, bad);
        REQUIRE(bad == 0);
        REQUIRE(n_bare > 300);
        REQUIRE(pass == 1 || n_map > 300);
        if (pass == 0) {
            /* the legend: HUD cells 128 and 159 are the ramp's two ends, whole cells of 6 x 10 pixels */
            REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .hud = "\x80\x9f" }, W, H, img) == LF_SUCCESS);
            int ends = 0;
            for (int y = 12; y < 22; y++)
                for (int x = 12; x < 24; x++)
                    ends += near_rgb(img + 4 * (y * W + x), x < 18 ? RAMP0 : RAMP1, 1.0);
            fprintf(stderr, "legend: %d of 120 pixels at the ramp's ends\n", ends);
            REQUIRE(ends == 120);
            REQUIRE(lf_renderer_set_overlay(r, NULL, 0, 0) == LF_SUCCESS); /* removed: the terrain everywhere */
        }
    }
    free(map);
    lf_renderer_destroy(&r);
    lf_sim_destroy(&sim);
    lf_heightmap_free(&hm);
}

int main(void)
{
    lf_context *ctx = render_test_context();
    if (!ctx)
        return TEST_SUMMARY();

    REQUIRE(lf_renderer_create(NULL, NULL) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_renderer_set_overlay(NULL, NULL, 0, 0) == LF_ERROR_INVALID_ARGUMENT);
    check_overlay(ctx);

    /* an effusion on a gentle east-facing slope, off centre: the frame is not
     * symmetric, so a flipped or mirrored projection fails */
    static lf_scene sc;
    const char *ov[] = { "terrain.source=plane", "terrain.size_m=80 60", "terrain.cell_m=1", "terrain.slope_deg=3",
                         "vent.x_m=22", "vent.y_m=34", "vent.radius_m=3", "vent.rate_m3s=3",
                         "lava.viscosity_pas=1000", "numerics.max_particles=20000" };
    lf_heightmap hm;
    lf_sim *sim = render_test_sim(ctx, &sc, &hm, ov, (int)(sizeof ov / sizeof ov[0]), "render");
    if (!sim) {
        lf_context_destroy(&ctx);
        return TEST_SUMMARY();
    }
    lf_renderer *r = NULL;
    REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = sim }, &r) == LF_SUCCESS);
    REQUIRE(lf_sim_advance_to(sim, 40.0) == LF_SUCCESS);

    int nx = hm.nx, ny = hm.ny;
    double cell = hm.cell_m;
    float *thick = malloc(sizeof(float) * nx * ny), *terr = malloc(sizeof(float) * nx * ny);
    REQUIRE(lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(sim, LF_FIELD_TERRAIN, terr) == LF_SUCCESS);

    lf_camera cam;
    lf_camera_frame_terrain(sim, &cam);
    cam.pitch_deg = 62;
    cam.yaw_deg = -70;
    if (r) {
        check_lava(r, &cam, LF_VIEW_AUTO, thick, terr, nx, ny, cell, "thickness");
        check_lava(r, &cam, LF_VIEW_TEMPERATURE, thick, terr, nx, ny, cell, "temperature");
        lf_camera low = cam;
        low.pitch_deg = 35;
        low.yaw_deg = 150;
        low.distance_m *= 0.8;
        check_lava(r, &low, LF_VIEW_THICKNESS, thick, terr, nx, ny, cell, "thickness_low");

        /* particles: a disc at every particle, nothing blue far from them */
        static uint8_t img[W * H * 4], near[W * H];
        REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .view = LF_VIEW_PARTICLES }, W, H, img) ==
                LF_SUCCESS);
        uint32_t n = 0;
        lf_particle *p = malloc(sizeof(lf_particle) * sc.numerics.max_particles);
        REQUIRE(lf_sim_read(sim, NULL, p, sc.numerics.max_particles, &n) == LF_SUCCESS);
        float m[16];
        lf_camera_matrix(&cam, (double)W / H, m);
        double rad_px = 0;
        for (uint32_t k = 0; k < n; k++) {
            double rad = fmax(0.3 * p[k].kernel_m, 0.5 * cell), ax, ay, bx, by;
            int i = (int)(p[k].x_m / cell), j = (int)(p[k].y_m / cell);
            double z = terr[(j < ny ? j : ny - 1) * nx + (i < nx ? i : nx - 1)] + p[k].thickness_m;
            if (project(m, p[k].x_m, p[k].y_m, z, &ax, &ay) && project(m, p[k].x_m + rad, p[k].y_m, z, &bx, &by))
                rad_px = fmax(rad_px, hypot(bx - ax, by - ay));
        }
        memset(near, 0, sizeof near);
        int hit = 0;
        for (uint32_t k = 0; k < n; k++) {
            int i = (int)(p[k].x_m / cell), j = (int)(p[k].y_m / cell);
            double z = terr[(j < ny ? j : ny - 1) * nx + (i < nx ? i : nx - 1)] + p[k].thickness_m, px, py;
            if (!project(m, p[k].x_m, p[k].y_m, z, &px, &py))
                continue;
            stamp(near, px, py, rad_px + 3);
            const uint8_t *q = pixel(img, px, py);
            hit += q && is_particle(q);
        }
        int blue = 0, stray = 0;
        for (int k = 0; k < W * H; k++)
            if (is_particle(img + 4 * k)) {
                blue++;
                stray += !near[k];
            }
        fprintf(stderr, "particles: %u particles, disc %.1f px: %d centres particle-coloured, %d particle pixels, "
                        "%d away from every particle\n", n, rad_px, hit, blue, stray);
        REQUIRE(n > 100);
        REQUIRE(hit >= 0.8 * n);
        REQUIRE(stray == 0);
        free(p);
        write_ppm("particles", img);

        /* the HUD: white glyph pixels and the dark box in the top-left corner, none outside it */
        REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam, .hud = "t = 40 s\nHUD test" }, W, H, img) ==
                LF_SUCCESS);
        int white = 0, dark = 0, white_out = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                const uint8_t *q = img + 4 * (y * W + x);
                bool in_box = x >= 8 && x < 8 + 6 * 8 + 8 && y >= 8 && y < 8 + 2 * 10 + 8;
                if (q[0] > 230 && q[1] > 230 && q[2] > 200)
                    in_box ? white++ : white_out++;
                if (in_box && q[0] < 90 && q[1] < 90 && q[2] < 110)
                    dark++;
            }
        fprintf(stderr, "hud: %d glyph pixels, %d box pixels, %d white pixels outside the box\n", white, dark, white_out);
        REQUIRE(white > 40);
        REQUIRE(dark > 200);
        REQUIRE(white_out == 0);

        /* picking: the pixel of a known terrain point maps back to it */
        double px, py, x, y;
        int ti = 60, tj = 20;
        REQUIRE(project(m, (ti + 0.5) * cell, (tj + 0.5) * cell, hm.z[tj * nx + ti], &px, &py));
        REQUIRE(lf_renderer_pick(r, &cam, W, H, px, py, &x, &y));
        REQUIRE_FEQ(x, (ti + 0.5) * cell, 0.05 * cell);
        REQUIRE_FEQ(y, (tj + 0.5) * cell, 0.05 * cell);
        REQUIRE(!lf_renderer_pick(r, &cam, W, H, W / 2.0, -10.0 * H, &x, &y)); /* far above the horizon */
        REQUIRE(lf_renderer_snapshot(r, &(lf_render_desc){ .camera = cam }, 0, H, img) == LF_ERROR_INVALID_ARGUMENT);
    }
    lf_renderer_destroy(&r);
    REQUIRE(r == NULL);
    lf_renderer_destroy(&r);
    free(thick);
    free(terr);
    lf_sim_destroy(&sim);
    lf_heightmap_free(&hm);
    render_test_end(&ctx);
    return TEST_SUMMARY();
}
