/* Vent shapes and run ends on lavapipe, each case against an independent
 * expectation:
 *   fissure  a fissure vent (three points, a bend) given by scene keys: its
 *            volume ledger (emitted = rate x time to one particle, and =
 *            lava + solidified + outflow), every particle within width / 2
 *            of the polyline, the particles spread along its length
 *            uniformly (chi-squared over equal-length bins, and each
 *            segment's share its share of the length)
 *   still    [run] stop_when_still on a cooling flow (30 m3 on flat ground,
 *            exponential viscosity, heat on): the run stops before end_s,
 *            not before the vent stops plus the duration, and where a run
 *            without the option, sampled every 10 s on the CPU from its
 *            particles, has had its largest speed below the threshold for the
 *            duration (within the sampling and a step); the lava it leaves
 *            covers what that run's covers 800 s later (it had stopped)
 *   usage: test_vents fissure|still */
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

/* Cells with lava thicker than 5 cm. */
static int covered(run *R)
{
    REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_THICKNESS, R->field) == LF_SUCCESS);
    int n = 0;
    for (int c = 0; c < R->hm.nx * R->hm.ny; c++)
        n += R->field[c] > 0.05f;
    return n;
}

static void case_still(lf_context *ctx)
{
    static const char *const keys[] = {
        "terrain.source=flat", "terrain.size_m=60 60", "vent.x_m=30", "vent.y_m=30", "vent.radius_m=3", "vent.rate_m3s=1",
        "vent.stop_s=30", "vent.temperature_k=1400", "lava.viscosity_model=exponential", "lava.viscosity_pas=1000",
        "effects.thermal=on", "numerics.particle_spacing_m=1", "numerics.particle_height_m=0.5",
        "numerics.velocity_model=local", "numerics.integrator=explicit", "run.end_s=3600",
    };
    const double speed = 1e-3, still = 60, vent_stop = 30, end_s = 3600;
    run A, B;
    char err[256];
    flat(&A, 60, 60, 1.0);
    flat(&B, 60, 60, 1.0);
    REQUIRE(lf_scene_load(&B.sc, NULL, keys, (int)(sizeof keys / sizeof keys[0]), err, sizeof err) == LF_SUCCESS);
    A.sc = B.sc;
    A.sc.run.stop_when_still[0] = speed, A.sc.run.stop_when_still[1] = still;
    REQUIRE(run_start(&A, ctx, LF_VELOCITY_LOCAL) && run_start(&B, ctx, LF_VELOCITY_LOCAL));
    /* Both advanced to the same times, every 10 s, so they take the same
     * steps until A stops; B's largest speed read back there (lf_stats, from
     * its particles on the CPU) is a sample of the speeds A's GPU reduces
     * each step. */
    lf_stats sa = { 0 }, sb;
    double last_fast = 0, quiet_end = -1;
    for (double t = 10; t <= end_s && (!sa.stopped || t <= sa.t_s + still); t += 10) {
        if (!sa.stopped) {
            REQUIRE(lf_sim_advance_to(A.sim, t) == LF_SUCCESS);
            REQUIRE(lf_sim_read(A.sim, &sa, NULL, 0, NULL) == LF_SUCCESS);
        }
        REQUIRE(lf_sim_advance_to(B.sim, t) == LF_SUCCESS);
        REQUIRE(lf_sim_read(B.sim, &sb, NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE(!sb.stopped);
        if (sb.max_speed_ms >= speed || t <= vent_stop)
            last_fast = t, quiet_end = -1;
        else if (quiet_end < 0 && t - last_fast >= still)
            quiet_end = t;
    }
    REQUIRE(lf_sim_advance_to(A.sim, end_s) == LF_SUCCESS); /* stopped: returns at once */
    uint32_t np = 0;
    REQUIRE(lf_sim_read(A.sim, &sa, A.p, A.sc.numerics.max_particles, &np) == LF_SUCCESS);
    printf("  stop_when_still %g m/s %g s: stopped at t = %.1f s (end_s %g), largest speed then %.3g m/s, %u particles\n", speed,
           still, sa.t_s, end_s, sa.max_speed_ms, np);
    printf("  without it, sampled every 10 s: last speed above %g m/s at %.0f s, still for %g s by %.0f s\n", speed,
           last_fast, still, quiet_end);
    REQUIRE(sa.stopped && sa.t_s < end_s && sa.t_s >= vent_stop + still && np > 0);
    REQUIRE(sa.max_speed_ms < speed);
    REQUIRE_REL(sa.emitted_m3, sa.lava_m3 + sa.solidified_m3 + sa.outflow_m3, 1e-5);
    /* not before the last fast sample + the duration; by the first still window the samples show, within a step */
    REQUIRE(quiet_end > 0 && sa.t_s >= last_fast + still && sa.t_s <= quiet_end + 10);
    int cover_a = covered(&A);
    REQUIRE(lf_sim_advance_to(B.sim, sa.t_s + 800) == LF_SUCCESS);
    int cover_b = covered(&B);
    printf("  cells under more than 5 cm: %d where it stopped, %d in the run without the option 800 s later\n", cover_a, cover_b);
    REQUIRE(cover_a > 100 && abs(cover_a - cover_b) <= 0.05 * cover_b);
    run_end(&A);
    run_end(&B);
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
    else if (!strcmp(which, "still"))
        case_still(ctx);
    else
        REQUIRE(!"unknown case");
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
