/*
 * The lava's edge below the terrain's cell in the built-in renderer,
 * headless on lavapipe with validation on: a still sheet 1 m thick on flat
 * ground, on a coarse grid (8 m cells, particles 2 m apart, seeded from an
 * initial thickness grid of 1 m cells), whose north edge is a straight line
 * at 20 degrees to the grid's x axis, seen from straight above in the
 * thickness view.
 *
 * - In each pixel column that crosses the edge away from the sheet's ends,
 *   the edge is where the column's longest run of lava-coloured pixels (the
 *   sheet, not the blob of a lone particle beside it) gives way to the ground (picked
 *   back to terrain-local metres, lf_renderer_pick). Those points lie on a
 *   straight line: the largest distance from their least-squares line is
 *   under a quarter of a cell (the particles' own steps, 2 m at most, are
 *   smoothed by their kernels), and the line runs at 20 degrees to within
 *   one.
 * - Against that, the edge the surface image alone gives (the 0.5 contour
 *   of its coverage interpolated bilinearly between the texel centres, from
 *   the thickness lf_sim_read_thickness reads back, on the CPU) steps by the
 *   grid: it deviates from its own line by over a third of a cell, so the
 *   case tells the two apart.
 * - Frames are byte-identical run to run: the same frame twice from one
 *   renderer, and from a second renderer made afresh.
 */
#include <stdint.h>
#include <string.h>
#include "render_test.h"

#define NX 24
#define NY 20
#define CELL 8.0
#define ANGLE_DEG 20.0
#define X0 24.0 /* the sheet: x in [X0, X1], y from Y0 to the edge y_edge(x) */
#define X1 168.0
#define Y0 24.0

static double y_edge(double x) { return 56.0 + tan(ANGLE_DEG * M_PI / 180.0) * (x - X0); }

/* The line fitted to n points (least squares, y on x): slope, and the largest |residual| */
static double fit_line(const double *x, const double *y, int n, double *slope)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < n; k++)
        sx += x[k], sy += y[k], sxx += x[k] * x[k], sxy += x[k] * y[k];
    double b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n, worst = 0;
    for (int k = 0; k < n; k++)
        worst = fmax(worst, fabs(y[k] - a - b * x[k]) / sqrt(1 + b * b));
    *slope = b;
    return worst;
}

/* The surface image's coverage at (x, y): cover() per texel, bilinear between the texel centres, clamped at the borders */
static double grid_cover(const float *t, double x, double y)
{
    double fx = x / CELL - 0.5, fy = y / CELL - 0.5;
    int i = (int)floor(fx), j = (int)floor(fy);
    double u = fx - i, v = fy - j;
#define T_(a, b) cover(t[((b) < 0 ? 0 : (b) >= NY ? NY - 1 : (b)) * NX + ((a) < 0 ? 0 : (a) >= NX ? NX - 1 : (a))])
    double r = (1 - v) * ((1 - u) * T_(i, j) + u * T_(i + 1, j)) + v * ((1 - u) * T_(i, j + 1) + u * T_(i + 1, j + 1));
#undef T_
    return r;
}

int main(void)
{
    lf_context *ctx = render_test_context();
    if (!ctx)
        return TEST_SUMMARY();
    run R;
    flat(&R, NX, NY, CELL);
    R.sc.n_vents = 0;
    R.sc.lava.viscosity_pas = 1e8; /* it stays where it was seeded over the test's second */
    R.sc.numerics.particle_spacing_m = 2.0;
    lf_heightmap h0 = { .nx = (int)(NX * CELL), .ny = (int)(NY * CELL), .cell_m = 1.0 };
    h0.z = calloc((size_t)h0.nx * h0.ny, sizeof(float));
    for (int j = 0; j < h0.ny; j++)
        for (int i = 0; i < h0.nx; i++) {
            double x = i + 0.5, y = j + 0.5;
            h0.z[(size_t)j * h0.nx + i] = x >= X0 && x <= X1 && y >= Y0 && y <= y_edge(x) ? 1.0f : 0.0f;
        }
    R.ctx = ctx;
    R.field = malloc(sizeof(float) * NX * NY);
    R.p = malloc(sizeof(lf_particle) * R.sc.numerics.max_particles);
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){ .scene = &R.sc, .terrain = &R.hm, .initial_thickness = &h0 }, &R.sim) ==
            LF_SUCCESS);
    free(h0.z);
    lf_renderer *r = NULL;
    if (R.sim) {
        REQUIRE(lf_sim_advance_to(R.sim, 1.0) == LF_SUCCESS);
        REQUIRE(lf_renderer_create(&(lf_renderer_desc){ .sim = R.sim }, &r) == LF_SUCCESS);
    }
    if (!r) {
        if (R.sim)
            run_end(&R);
        render_test_end(&ctx);
        return TEST_SUMMARY();
    }
    REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);

    /* straight down over the sheet's edge, about 1.7 pixels a metre */
    lf_camera cam = { .target_m = { 96, 80, 0 }, .yaw_deg = -90, .pitch_deg = 89.9, .distance_m = 140, .fov_y_deg = 45 };
    lf_render_desc rd = { .camera = cam, .view = LF_VIEW_THICKNESS };
    static uint8_t img[W * H * 4];
    REQUIRE(lf_renderer_snapshot(r, &rd, W, H, img) == LF_SUCCESS);
    write_ppm("edge_sheet", img);

    /* the drawn edge per pixel column, and the surface image's at the same x */
    static double ex[W], ey[W], gx[W], gy[W];
    int n = 0, ng = 0;
    for (int x = 0; x < W; x++) {
        /* the column's longest run of lava pixels (the sheet, not a lone particle's blob beside it) */
        int best = 0, top = -1, run0 = -1;
        for (int y = 0; y <= H; y++) {
            bool in = y < H && is_lava(img + 4 * (y * W + x));
            if (in && run0 < 0)
                run0 = y;
            if (!in && run0 >= 0) {
                if (y - run0 > best)
                    best = y - run0, top = run0;
                run0 = -1;
            }
        }
        for (int y = top; y == top && top > 0; y++) {
            double wx, wy;
            if (!lf_renderer_pick(r, &cam, W, H, x + 0.5, y, &wx, &wy))
                continue;
            if (wx < X0 + 2 * CELL || wx > X1 - 2 * CELL || fabs(wy - y_edge(wx)) > 2 * CELL)
                continue; /* the sheet's other edges */
            ex[n] = wx, ey[n] = wy, n++;
            /* the surface image's edge: the 0.5 contour along this x, bisected in the 2 cells around */
            double lo = wy - 2 * CELL, hi = wy + 2 * CELL;
            if (grid_cover(R.field, wx, lo) >= 0.5 && grid_cover(R.field, wx, hi) < 0.5) {
                for (int it = 0; it < 40; it++) {
                    double m = 0.5 * (lo + hi);
                    *(grid_cover(R.field, wx, m) >= 0.5 ? &lo : &hi) = m;
                }
                gx[ng] = wx, gy[ng] = lo, ng++;
            }
        }
    }
    double slope = 0, gslope = 0;
    double worst = n > 10 ? fit_line(ex, ey, n, &slope) : INFINITY, gworst = ng > 10 ? fit_line(gx, gy, ng, &gslope) : 0;
    double angle = atan(slope) * 180 / M_PI;
    fprintf(stderr, "edge: %d columns; drawn: at %.2f degrees, worst %.3f cells from its line; surface image alone: %d columns, "
                    "worst %.3f cells\n", n, angle, worst / CELL, ng, gworst / CELL);
    REQUIRE(n > W / 2);
    REQUIRE(worst < 0.25 * CELL);
    REQUIRE(fabs(angle - ANGLE_DEG) < 1.0);
    REQUIRE(ng > W / 2);
    REQUIRE(gworst > CELL / 3);

    /* byte for byte, the same frame again, and from a new renderer */
    render_test_stable(r, R.sim, &rd, img);
    lf_renderer_destroy(&r);
    run_end(&R);
    render_test_end(&ctx);
    return TEST_SUMMARY();
}
