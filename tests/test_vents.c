/* Vent shapes and run ends on lavapipe, each case against an independent
 * expectation:
 *   fissure  a fissure vent (three points, a bend) given by scene keys: its
 *            volume ledger (emitted = rate x time to one particle, and =
 *            lava + solidified + outflow), every particle within width / 2
 *            of the polyline, the particles spread along its length
 *            uniformly (chi-squared over equal-length bins, and each
 *            segment's share its share of the length)
 *   usage: test_vents fissure */
#include <string.h>
#include "testsim.h"

/* Distance from (x, y) to the polyline pts[0..n), and the length along it
 * to the nearest point. */
static double polyline_distance(const double (*pts)[2], int n, double x, double y, double *along)
{
    double best = INFINITY, cum = 0;
    for (int k = 0; k + 1 < n; k++) {
        double ax = pts[k][0], ay = pts[k][1], ex = pts[k + 1][0] - ax, ey = pts[k + 1][1] - ay;
        double len = hypot(ex, ey), t = fmin(fmax(((x - ax) * ex + (y - ay) * ey) / (len * len), 0), 1);
        double d = hypot(x - ax - t * ex, y - ay - t * ey);
        if (d < best)
            best = d, *along = cum + t * len;
        cum += len;
    }
    return best;
}

static void case_fissure(lf_context *ctx)
{
    run R;
    flat(&R, 120, 120, 1.0);
    /* the keys as a scene file gives them, through the parser */
    static const char *const keys[] = {
        "terrain.source=flat", "terrain.size_m=120 120", "vent.shape=fissure",
        "vent.points_m=20 30, 60 70, 100 70", "vent.width_m=4", "vent.rate_m3s=10", "vent.stop_s=30",
        "lava.viscosity_pas=1e9", "numerics.particle_spacing_m=1", "numerics.particle_height_m=0.5",
        "numerics.max_particles=20000",
    };
    char err[256];
    REQUIRE(lf_scene_load(&R.sc, NULL, keys, (int)(sizeof keys / sizeof keys[0]), err, sizeof err) == LF_SUCCESS);
    const lf_vent_desc *v = &R.sc.vents[0];
    REQUIRE(R.sc.n_vents == 1 && v->shape == LF_VENT_FISSURE && v->n_points == 3);
    double pts[3][2] = { { 20, 30 }, { 60, 70 }, { 100, 70 } }, l1 = hypot(40, 40), l2 = 40, L = l1 + l2;
    /* the centre is the length-weighted centroid of the segments' midpoints */
    REQUIRE_FEQ(v->x_m, (l1 * 40 + l2 * 80) / L, 1e-9);
    REQUIRE_FEQ(v->y_m, (l1 * 50 + l2 * 70) / L, 1e-9);
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    const double t_end = 30, rate = 10, v0 = 0.5;
    REQUIRE(lf_sim_advance_to(R.sim, t_end) == LF_SUCCESS);
    lf_stats s;
    uint32_t np = 0;
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    printf("  emitted %.3f m3 of rate x time %.3f m3, %u particles\n", s.emitted_m3, rate * t_end, np);
    REQUIRE(fabs(s.emitted_m3 - rate * t_end) <= v0 * (1 + 1e-6));
    REQUIRE_REL(s.emitted_m3, s.lava_m3 + s.solidified_m3 + s.outflow_m3, 1e-5);
    REQUIRE(np == (uint32_t)llround(s.emitted_m3 / v0));
    enum { BINS = 8 };
    int bin[BINS] = { 0 }, seg1 = 0, outside = 0;
    double worst = 0;
    for (uint32_t i = 0; i < np; i++) {
        double along = 0, d = polyline_distance(pts, 3, R.p[i].x_m, R.p[i].y_m, &along);
        worst = fmax(worst, d);
        outside += d > 2.0 + 0.01; /* width / 2, and what 30 s at 1e9 Pa s moves a particle */
        int b = (int)(along / L * BINS);
        bin[b < BINS ? b : BINS - 1]++;
        seg1 += along < l1;
    }
    double chi2 = 0, want = (double)np / BINS;
    for (int b = 0; b < BINS; b++)
        chi2 += (bin[b] - want) * (bin[b] - want) / want;
    printf("  farthest particle %.3f m from the polyline (half width 2 m), %d beyond; chi2 over %d equal-length bins %.2f; "
           "first segment %d of %u (its share of the length %.3f)\n",
           worst, outside, BINS, chi2, seg1, np, l1 / L);
    REQUIRE(np > 500 && outside == 0);
    REQUIRE(chi2 < 18.48); /* chi-squared, 7 degrees of freedom, p = 0.01 */
    REQUIRE_FEQ((double)seg1 / np, l1 / L, 0.03);
    run_end(&R);
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "fissure";
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    printf("vents case %s\n", which);
    if (!strcmp(which, "fissure"))
        case_fissure(ctx);
    else
        REQUIRE(!"unknown case");
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
