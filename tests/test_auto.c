/* numerics.integrator = auto: each step is explicit or implicit by the rule
 * of imp_begin (docs/METHOD.md §8, "auto"), and what it chose is recorded
 * (lf_stats.implicit_steps). The rule compares the explicit bound
 * E = cfl min(l / |u|, l^2 / D) with auto_switch_ratio times the implicit
 * candidate I (after an explicit step, the advective bound cfl l / |u|), so
 * E / I = min(1, l |grad S| / h) (u = D grad S / h) for the local model:
 *   sheet  a thin flow on a 0.3 slope, l |grad S| / h of order 1 everywhere:
 *          every step explicit, and the run is the explicit integrator's,
 *          step for step (same steps, same particles);
 *   pond   a release into a bowl: once it has slumped into a pool whose
 *          surface is flat (l |grad S| / h -> 0), every step implicit;
 *   fill   the bowl's case poured from its rim: a thin stream down the side
 *          first (explicit), a pool after (implicit): both counts non-zero,
 *          the stream's steps explicit, and the pool's implicit.
 *   usage: test_auto [sheet|pond|fill] */
#include <string.h>
#include "testsim.h"

static void bowl(run *R, double xc, double yc, double Rb, double Db)
{
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++) {
            double r = hypot(i + 0.5 - xc, j + 0.5 - yc);
            R->hm.z[j * R->hm.nx + i] = (float)(r < Rb ? Db * (r / Rb) * (r / Rb) - Db : 0);
        }
}

/* The scene of a case (the integrator set by the caller). */
static void scene(run *R, const char *which)
{
    flat(R, 80, 80, 1.0);
    R->sc.numerics.velocity_model = LF_VELOCITY_LOCAL;
    if (!strcmp(which, "sheet")) {
        for (int j = 0; j < R->hm.ny; j++)
            for (int i = 0; i < R->hm.nx; i++)
                R->hm.z[j * R->hm.nx + i] = (float)(0.3 * (R->hm.nx - i));
        R->sc.vents[0] = (lf_vent_desc){ .x_m = 15, .y_m = 40, .radius_m = 2, .rate_m3s = 2, .stop_s = INFINITY, .temperature_k = 1420 };
    } else if (!strcmp(which, "pond")) {
        bowl(R, 40, 40, 30, 10);
        R->sc.vents[0] = (lf_vent_desc){ .x_m = 40, .y_m = 40, .radius_m = 8, .volume_m3 = 600, .stop_s = INFINITY, .temperature_k = 1420 };
    } else {
        bowl(R, 40, 40, 30, 10);
        R->sc.vents[0] = (lf_vent_desc){ .x_m = 40, .y_m = 66, .radius_m = 2, .rate_m3s = 5, .stop_s = INFINITY, .temperature_k = 1420 };
    }
}

/* Runs the case to t_s with the integrator; stats and particles out. */
static bool run_case(lf_context *ctx, const char *which, lf_integrator g, double t_s, lf_stats *s, lf_particle **p, uint32_t *n)
{
    run R;
    scene(&R, which);
    R.sc.numerics.integrator = g;
    bool ok = run_start(&R, ctx, LF_VELOCITY_LOCAL) && lf_sim_advance_to(R.sim, t_s) == LF_SUCCESS &&
              lf_sim_read(R.sim, s, R.p, R.sc.numerics.max_particles, n) == LF_SUCCESS;
    REQUIRE(ok);
    *p = R.p;
    R.p = NULL;
    run_end(&R);
    return ok;
}

static void print(const char *what, const lf_stats *s)
{
    printf("  %-9s %6llu steps, %6llu implicit, %5u particles, %llu iterations, %u refused\n", what, (unsigned long long)s->steps,
           (unsigned long long)s->implicit_steps, s->particles, (unsigned long long)s->implicit_iterations, s->implicit_retries);
}

/* auto against the explicit integrator, which the bounds imply for every step. */
static void sheet(lf_context *ctx)
{
    lf_stats a, f;
    lf_particle *pa = NULL, *pf = NULL;
    uint32_t na = 0, nf = 0;
    if (!run_case(ctx, "sheet", LF_INTEGRATOR_AUTO, 60, &a, &pa, &na) || !run_case(ctx, "sheet", LF_INTEGRATOR_EXPLICIT, 60, &f, &pf, &nf))
        goto done;
    printf("sheet to 60 s:\n");
    print("auto", &a);
    print("explicit", &f);
    REQUIRE(a.steps >= 20 && na >= 100); /* something ran */
    REQUIRE(a.implicit_steps == 0 && a.implicit_iterations == 0);
    REQUIRE(a.steps == f.steps && na == nf);
    uint32_t differ = 0;
    for (uint32_t i = 0; i < na && i < nf; i++)
        differ += pa[i].x_m != pf[i].x_m || pa[i].y_m != pf[i].y_m || pa[i].thickness_m != pf[i].thickness_m;
    printf("  %u of %u particles differ\n", differ, na);
    REQUIRE(differ == 0);
done:
    free(pa), free(pf);
}

/* The pool, once the release has slumped: every step implicit. */
static void pond(lf_context *ctx)
{
    run R;
    scene(&R, "pond");
    R.sc.numerics.integrator = LF_INTEGRATOR_AUTO;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    lf_stats s0, s1;
    REQUIRE(lf_sim_advance_to(R.sim, 20) == LF_SUCCESS && lf_sim_read(R.sim, &s0, NULL, 0, NULL) == LF_SUCCESS);
    REQUIRE(lf_sim_advance_to(R.sim, 200) == LF_SUCCESS && lf_sim_read(R.sim, &s1, NULL, 0, NULL) == LF_SUCCESS);
    print("t=20 s", &s0);
    print("t=200 s", &s1);
    REQUIRE(s1.steps - s0.steps >= 10); /* something ran */
    REQUIRE(s1.implicit_steps - s0.implicit_steps == s1.steps - s0.steps);
    run_end(&R);
}

/* The fill: a stream down the bowl's side, then the pool at its bottom. */
static void fill(lf_context *ctx)
{
    run R;
    scene(&R, "fill");
    R.sc.numerics.integrator = LF_INTEGRATOR_AUTO;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    static const double times[] = { 10, 30, 60, 120, 180 };
    lf_stats s[5];
    for (int k = 0; k < 5; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, times[k]) == LF_SUCCESS);
        REQUIRE(lf_sim_read(R.sim, &s[k], NULL, 0, NULL) == LF_SUCCESS);
        char what[32];
        snprintf(what, sizeof what, "t=%g s", times[k]);
        print(what, &s[k]);
    }
    /* the stream: explicit; the pool's last two minutes: mostly implicit */
    REQUIRE(s[0].steps > 0 && s[0].implicit_steps == 0);
    uint64_t late = s[4].steps - s[3].steps, late_imp = s[4].implicit_steps - s[3].implicit_steps;
    REQUIRE(late > 0 && 2 * late_imp > late);
    REQUIRE(s[4].implicit_steps < s[4].steps); /* both ways */
    run_end(&R);
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "sheet";
    if (argc > 2 || (strcmp(which, "sheet") && strcmp(which, "pond") && strcmp(which, "fill"))) {
        fprintf(stderr, "usage: test_auto [sheet|pond|fill]\n");
        return 2;
    }
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    if (!strcmp(which, "sheet"))
        sheet(ctx);
    else if (!strcmp(which, "pond"))
        pond(ctx);
    else
        fill(ctx);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
