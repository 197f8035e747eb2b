/* Heat, rheology and solidification on lavapipe, each case against
 * an independent expectation:
 *   slab    a static slab cooling by radiation alone into 0 K follows
 *           theta0 (1 + 3 k theta0^3 t)^(-1/3), k = eps sigma / (rho c_p h)
 *   cooling Huppert's constant-volume front: recovered with a vanishing
 *           temperature dependence; with cooling on the front falls behind
 *           the isothermal one, more so over time
 *   pit     lava poured into a pit freezes into a deposit of the poured volume,
 *           and the terrain rises by exactly the deposit
 *   divert  a second flow is diverted by the deposit of the first
 * Every case checks the ledger emitted = lava + solidified + outflow.
 *   usage: test_thermal slab|cooling|pit|divert */
#include <string.h>
#include "testsim.h"

static void ledger(const lf_stats *s)
{
    REQUIRE_REL(s->emitted_m3, s->lava_m3 + s->solidified_m3 + s->outflow_m3, 1e-4);
}

static void thermal_on(lf_scene *sc)
{
    sc->effects.thermal = true;
    sc->lava.viscosity_model = LF_VISCOSITY_EXPONENTIAL;
}

static void case_slab(lf_context *ctx)
{
    run R;
    flat(&R, 80, 80, 1.0);
    R.sc.effects.thermal = true;
    R.sc.lava.viscosity_pas = 1e9; /* it must not spread */
    R.sc.thermal = (lf_thermal_desc){ .ambient_k = 0, .ground_k = 0, .specific_heat_jkgk = 1150, .emissivity = 0.95, .solidus_k = 100 };
    R.sc.vents[0].radius_m = 30;
    R.sc.vents[0].volume_m3 = M_PI * 900 * 1.0;
    R.sc.vents[0].temperature_k = 1400;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    const double rho_cp = R.sc.lava.density_kgm3 * 1150, es = 0.95 * 5.670374419e-8, T0 = 1400;
    static const double t[] = { 500, 2000, 6000 };
    for (int k = 0; k < 3; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
        double worst = 0, mean_T = 0;
        int n = 0;
        for (uint32_t i = 0; i < np; i++) {
            const lf_particle *p = &R.p[i];
            if (hypot(p->x_m - 40, p->y_m - 40) > 15)
                continue;
            double kk = es / (rho_cp * p->thickness_m);
            double want = T0 * pow(1 + 3 * kk * T0 * T0 * T0 * t[k], -1.0 / 3);
            worst = fmax(worst, fabs(p->temperature_k / want - 1));
            mean_T += p->temperature_k;
            n++;
        }
        printf("  t = %5.0f s  interior mean T %.2f K  worst error vs closed form %.4f %% (%d particles)\n", t[k],
               mean_T / n, 100 * worst, n);
        REQUIRE(n > 300);
        REQUIRE(worst < 0.005);
        REQUIRE(mean_T / n < T0 - 20); /* it did cool */
        ledger(&s);
    }
    run_end(&R);
}

/* Constant-volume spreading, as validation_volume, three ways. */
static void volume_run(lf_context *ctx, int mode, const double *t, int nt, double *fronts)
{
    run R;
    flat(&R, 80, 80, 1.0);
    R.sc.vents[0].volume_m3 = 400;
    R.sc.vents[0].radius_m = 7;
    R.sc.numerics.particle_spacing_m = 0.5;
    if (mode > 0) {
        thermal_on(&R.sc);
        R.sc.lava.viscosity_b_per_k = mode == 1 ? 1e-9 : 0.04;
    }
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    for (int k = 0; k < nt; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np;
        REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, &np) == LF_SUCCESS);
        REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
        fronts[k] = front(&R, 40, 40, 0);
        ledger(&s);
    }
    run_end(&R);
}

static void case_cooling(lf_context *ctx)
{
    static const double t[] = { 50, 100, 200, 500 };
    double iso[4], flat_law[4], cool[4];
    volume_run(ctx, 0, t, 4, iso);
    volume_run(ctx, 1, t, 4, flat_law);
    volume_run(ctx, 2, t, 4, cool);
    double betap = 2700 * 9.81 / (3 * 1000.0);
    for (int k = 0; k < 4; k++) {
        double huppert = 0.894 * pow(betap * 400.0 * 400 * 400 * t[k], 0.125);
        printf("  t = %4.0f s  Huppert %.3f m  isothermal %.3f  thermal, b -> 0: %.3f  cooling: %.3f (ratio %.4f)\n", t[k],
               huppert, iso[k], flat_law[k], cool[k], cool[k] / iso[k]);
        REQUIRE_REL(flat_law[k], huppert, 0.05);
        REQUIRE_REL(flat_law[k], iso[k], 0.01);
        REQUIRE(cool[k] <= iso[k]);
        if (k > 0)
            REQUIRE(cool[k] / iso[k] < cool[k - 1] / iso[k - 1]);
    }
    REQUIRE(cool[3] / iso[3] < 0.97); /* the effect is real, not rounding */
}

/* A conical pit, 10 m in radius and 4 m deep, in a flat plain. */
static void pit_terrain(run *R)
{
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++) {
            double r = hypot(i + 0.5 - 30, j + 0.5 - 30);
            R->hm.z[j * R->hm.nx + i] = r < 10 ? (float)(-4 * (1 - r / 10)) : 0.0f;
        }
}

static void case_pit(lf_context *ctx)
{
    run R;
    flat(&R, 60, 60, 1.0);
    pit_terrain(&R);
    thermal_on(&R.sc);
    R.sc.effects.solidify = true;
    R.sc.lava.viscosity_pas = 1e5;
    R.sc.thermal.solidus_k = 1415;
    R.sc.vents[0].rate_m3s = 1;
    R.sc.vents[0].stop_s = 60;
    R.sc.vents[0].temperature_k = 1420;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    lf_stats s = { 0 };
    uint32_t np = 1;
    for (double t = 100; t <= 3000 && np > 0; t += 100) {
        REQUIRE(lf_sim_advance_to(R.sim, t) == LF_SUCCESS);
        REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, &np) == LF_SUCCESS);
        ledger(&s);
        printf("  t = %4.0f s  lava %6.2f m3  solidified %6.2f m3  (%llu steps)\n", t, s.lava_m3, s.solidified_m3,
               (unsigned long long)s.steps);
    }
    REQUIRE(np == 0);
    REQUIRE_FEQ(s.emitted_m3, 60, 1.0);
    REQUIRE_REL(s.solidified_m3, s.emitted_m3, 1e-6);
    size_t nt = (size_t)R.hm.nx * R.hm.ny;
    float *dep = malloc(nt * 4), *z = malloc(nt * 4);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_DEPOSIT, dep) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TERRAIN, z) == LF_SUCCESS);
    double vol = 0, inside = 0, zdiff = 0;
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++) {
            size_t k = (size_t)j * R.hm.nx + i;
            vol += dep[k];
            inside += hypot(i + 0.5 - 30, j + 0.5 - 30) < 11 ? dep[k] : 0;
            zdiff = fmax(zdiff, fabs(z[k] - (R.hm.z[k] + dep[k])));
        }
    printf("pit: poured %.4f m3, deposit %.4f m3, %.2f %% of it inside the pit\n", s.emitted_m3, vol, 100 * inside / vol);
    REQUIRE_REL(vol, s.emitted_m3, 1e-4);
    REQUIRE(inside / vol > 0.99);
    REQUIRE(zdiff < 1e-4);
    free(dep);
    free(z);
    run_end(&R);
}

/* A flow down a 5 degree plane, with or without the frozen mound of an
 * earlier vent in its path. Returns how many of its particles stand on the
 * mound's site. */
static int divert_run(lf_context *ctx, bool mound, double *ymax)
{
    run R;
    flat(&R, 120, 60, 1.0);
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++)
            R.hm.z[j * R.hm.nx + i] = (float)(tan(5 * M_PI / 180) * (120 - (i + 0.5)));
    R.sc.effects.thermal = R.sc.effects.solidify = true;
    R.sc.lava.viscosity_pas = 500;
    lf_vent_desc flow = { .x_m = 30, .y_m = 30, .radius_m = 3, .rate_m3s = 2, .start_s = 10, .stop_s = INFINITY, .temperature_k = 1420 };
    lf_vent_desc wall = { .x_m = 70, .y_m = 30, .radius_m = 6, .volume_m3 = 1500, .stop_s = INFINITY, .temperature_k = 1000 };
    R.sc.n_vents = mound ? 2 : 1;
    R.sc.vents[0] = mound ? wall : flow;
    R.sc.vents[1] = flow;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    REQUIRE(lf_sim_advance_to(R.sim, 250) == LF_SUCCESS);
    lf_stats s;
    uint32_t np = 0;
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    ledger(&s);
    if (mound)
        REQUIRE_REL(s.solidified_m3, 1500, 1e-5);
    int on_site = 0;
    double xmax = 0;
    *ymax = 0;
    for (uint32_t i = 0; i < np; i++) {
        const lf_particle *p = &R.p[i];
        REQUIRE(p->vent == (uint32_t)(mound ? 1 : 0)); /* only the flow is liquid */
        on_site += hypot(p->x_m - 70, p->y_m - 30) < 6;
        *ymax = fmax(*ymax, fabs(p->y_m - 30));
        xmax = fmax(xmax, p->x_m);
    }
    printf("  %s: %u particles, %d on the mound's site, widest %.1f m from the axis, front x %.1f m, solidified %.1f m3\n",
           mound ? "with the mound" : "open plane", np, on_site, *ymax, xmax, s.solidified_m3);
    run_end(&R);
    return on_site;
}

static void case_divert(lf_context *ctx)
{
    double w_open, w_mound;
    int open = divert_run(ctx, false, &w_open), blocked = divert_run(ctx, true, &w_mound);
    REQUIRE(open > 20);
    REQUIRE(blocked * 10 < open);
    REQUIRE(w_mound > w_open); /* it spreads sideways around the mound */
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "slab";
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    printf("thermal case %s\n", which);
    if (!strcmp(which, "slab"))
        case_slab(ctx);
    else if (!strcmp(which, "cooling"))
        case_cooling(ctx);
    else if (!strcmp(which, "pit"))
        case_pit(ctx);
    else if (!strcmp(which, "divert"))
        case_divert(ctx);
    else
        REQUIRE(!"unknown case");
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
