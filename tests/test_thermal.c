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
 *   channel with the crust on, a steady channel flow's core temperature
 *           drop per km is within 5 % of a 1D reference integrated along it
 * Every case checks the ledger emitted = lava + solidified + outflow.
 *   usage: test_thermal slab|cooling|pit|divert|channel */
#include <string.h>
#include "testsim.h"
#include "cases.h"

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
    case_slab_scene(&R.sc); /* 1e9 Pa s: it must not spread */
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    const double T0 = 1400;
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
            double kk = case_slab_k(R.sc.lava.density_kgm3, 1150, 0.95, p->thickness_m);
            double want = case_slab_temperature(T0, kk, t[k]);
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
    case_volume_scene(&R.sc);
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
    double betap = case_betap(2700, 1000.0);
    for (int k = 0; k < 4; k++) {
        double huppert = case_huppert_volume_front(betap, 400.0, t[k]);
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

/* The cooling channel: a steady flow down a uniform channel with the crust
 * on, against a 1D reference integrated on the CPU in distance x.
 *
 * Geometry: a flat-floored channel of width W_CH on a slope S, walls of slope
 * 2 either side, vents in a line across its head. The local (lubrication)
 * law with mu(T): a steady uniform flow carries the Jeffreys flux per unit
 * width q_w = rho g S h^3 / (3 mu(T)), so h(T) = (3 mu(T) q_w / (rho g S))^(1/3)
 * and u = q_w / h. Along the channel (a well-mixed core, the crust model's
 * losses of docs/METHOD.md §5, written here again in double):
 *   dT/dx = -(q_top(T, tau, h) + q_base(tau, h)) / (rho c_p q_w),  dtau/dx = 1 / u
 * q_top = G (T - s), G = k / min(sqrt(pi kappa tau), h/2), s the root of
 * eps sigma (s^4 - Ta^4) + lam (s - Ta) = G (T - s); q_base through the basal
 * layer in series with the ground's. q_w is the flux per unit width the
 * channel's middle carries, measured (within 30 % of Q / width). The
 * simulated core temperature's gradient along the channel, fitted over the particles of its middle half
 * between X1 and X2, is within 5 % of the reference's fitted over the same
 * positions, and so is the drop per km extrapolated from it. */
#define CH_S 0.05     /* slope */
#define CH_W 30.0     /* channel floor width, m */
#define CH_WALL 2.0   /* wall slope */
#define CH_Q 60.0     /* effusion, m^3/s */
#define CH_MU 1766.0  /* Pa s at the vent: u ~ 1 m/s at h ~ 2 m */
#define CH_T0 1400.0
#define CH_XV 12.0    /* the vents' line */
#define CH_X1 70.0    /* the fit's range */
#define CH_X2 185.0

typedef struct chan_ref {
    double rho, g, rho_cp, es, lam, kl, kg, Ta, Tg, mu0, b, qw;
} chan_ref;

static double chan_h(const chan_ref *c, double T)
{
    double mu = c->mu0 * exp(c->b * (CH_T0 - T));
    return cbrt(3 * mu * c->qw / (c->rho * c->g * CH_S));
}

static double chan_loss(const chan_ref *c, double T, double tau, double h)
{
    double kappa = c->kl / c->rho_cp, d = fmax(fmin(sqrt(M_PI * kappa * tau), 0.5 * h), 1e-6), G = c->kl / d;
    double lo = c->Ta, hi = T; /* bisection: the balance is monotone in s */
    for (int k = 0; k < 200; k++) {
        double s = 0.5 * (lo + hi);
        double f = c->es * (pow(s, 4) - pow(c->Ta, 4)) + c->lam * (s - c->Ta) - G * (T - s);
        if (f > 0)
            hi = s;
        else
            lo = s;
    }
    double s = 0.5 * (lo + hi);
    double db = d, dg = fmax(sqrt(M_PI * (c->kg / c->rho_cp) * tau), 1e-12);
    return G * (T - s) + (T - c->Tg) / (db / c->kl + dg / c->kg);
}

static void chan_rhs(const chan_ref *c, const double y[2], double f[2])
{
    double h = chan_h(c, y[0]), u = c->qw / h;
    f[0] = -chan_loss(c, y[0], y[1], h) / (c->rho_cp * c->qw);
    f[1] = 1 / u;
}

/* T at x (>= CH_XV) by RK4 from the vents, steps of dx */
static double chan_T(const chan_ref *c, double x)
{
    double y[2] = { CH_T0, 0 }, dx = 0.01;
    int n = (int)ceil((x - CH_XV) / dx);
    dx = (x - CH_XV) / n;
    for (int i = 0; i < n; i++) {
        double k1[2], k2[2], k3[2], k4[2], t[2];
        chan_rhs(c, y, k1);
        for (int m = 0; m < 2; m++) t[m] = y[m] + 0.5 * dx * k1[m];
        chan_rhs(c, t, k2);
        for (int m = 0; m < 2; m++) t[m] = y[m] + 0.5 * dx * k2[m];
        chan_rhs(c, t, k3);
        for (int m = 0; m < 2; m++) t[m] = y[m] + dx * k3[m];
        chan_rhs(c, t, k4);
        for (int m = 0; m < 2; m++) y[m] += dx / 6 * (k1[m] + 2 * k2[m] + 2 * k3[m] + k4[m]);
    }
    return y[0];
}

/* least-squares slope of y against x */
static double fit_slope(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++)
        sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static void case_channel(lf_context *ctx)
{
    const double cell = 3.0, L = 201, Wd = 48, yc = Wd / 2;
    run R;
    flat(&R, (int)(L / cell), (int)(Wd / cell), cell);
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++) {
            double x = (i + 0.5) * cell, y = (j + 0.5) * cell;
            R.hm.z[j * R.hm.nx + i] = (float)(CH_S * (L - x) + CH_WALL * fmax(fabs(y - yc) - 0.5 * CH_W, 0));
        }
    thermal_on(&R.sc);
    R.sc.thermal.crust = true;
    R.sc.lava.viscosity_pas = CH_MU;
    R.sc.numerics.particle_spacing_m = cell;
    R.sc.numerics.max_particles = 20000;
    R.sc.numerics.cfl = 0.4;
    R.sc.n_vents = 4;
    for (int v = 0; v < 4; v++)
        R.sc.vents[v] = (lf_vent_desc){ .x_m = CH_XV, .y_m = yc + 7.5 * (v - 1.5), .radius_m = 4, .rate_m3s = CH_Q / 4,
                                        .stop_s = INFINITY, .temperature_k = CH_T0 };
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    const lf_thermal_desc *th = &R.sc.thermal;
    chan_ref c = { .rho = R.sc.lava.density_kgm3, .g = 9.81, .es = th->emissivity * 5.670374419e-8,
                   .lam = th->convection_wm2k, .kl = th->lava_conductivity_wmk, .kg = th->ground_conductivity_wmk,
                   .Ta = th->ambient_k, .Tg = th->ground_k, .mu0 = CH_MU, .b = R.sc.lava.viscosity_b_per_k };
    c.rho_cp = c.rho * th->specific_heat_jkgk;
    /* the mean flux per unit width: a bank of slope m under a flat surface adds h / (4 m) to the width */
    double h0 = cbrt(3 * CH_MU * (CH_Q / CH_W) / (c.rho * c.g * CH_S)), qw_mean = CH_Q / (CH_W + 2 * h0 / (4 * CH_WALL));
    static const double t[] = { 300, 400 };
    double slope_sim[2] = { 0 }, slope_ref = 0;
    for (int k = 0; k < 2; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
        ledger(&s);
        double *xs = malloc(np * sizeof(double)), *Ts = malloc(np * sizeof(double)), *Tr = malloc(np * sizeof(double));
        double hs = 0, us = 0;
        int n = 0;
        for (uint32_t i = 0; i < np; i++) {
            const lf_particle *p = &R.p[i];
            if (p->x_m < CH_X1 || p->x_m > CH_X2 || fabs(p->y_m - yc) > 0.25 * CH_W)
                continue;
            xs[n] = p->x_m, Ts[n] = p->temperature_k, hs += p->thickness_m, us += p->u_ms;
            n++;
        }
        REQUIRE(n > 100);
        /* the flux per unit width the channel's middle carries, measured: the
         * reference's input (the flow's share across the channel is the SPH
         * thickness's business, item 2 of issue 28, not the heat law's) */
        c.qw = hs / n * (us / n);
        /* the reference at the same positions: T on a 1 m table, interpolated */
        int nt = (int)(CH_X2 - CH_X1) + 2;
        double *tab = malloc(nt * sizeof(double));
        for (int m = 0; m < nt; m++)
            tab[m] = chan_T(&c, CH_X1 + m);
        for (int i = 0; i < n; i++) {
            double f = xs[i] - CH_X1;
            int m = (int)f;
            m = m > nt - 2 ? nt - 2 : m;
            Tr[i] = tab[m] + (f - m) * (tab[m + 1] - tab[m]);
        }
        slope_sim[k] = fit_slope(xs, Ts, n);
        slope_ref = fit_slope(xs, Tr, n);
        double xm = 0.5 * (CH_X1 + CH_X2), hr = chan_h(&c, chan_T(&c, xm));
        printf("  t = %3.0f s: %u particles, %d in the fit; mean h %.3f m, u %.3f m/s: flux %.3f m2/s, %.1f %% of Q / width\n",
               t[k], np, n, hs / n, us / n, c.qw, 100 * c.qw / qw_mean);
        printf("    Jeffreys with mu(T) at that flux, mid-channel: h %.3f m, u %.3f m/s\n", hr, c.qw / hr);
        REQUIRE(c.qw > 0.7 * qw_mean && c.qw < 1.3 * qw_mean);
        printf("    T(x = %.0f m) ref %.2f K; drop per km: simulated %.2f K, reference %.2f K, error %.2f %%\n", xm,
               chan_T(&c, xm), -1000 * slope_sim[k], -1000 * slope_ref, 100 * (slope_sim[k] / slope_ref - 1));
        free(xs), free(Ts), free(Tr), free(tab);
    }
    REQUIRE(slope_ref < 0);
    REQUIRE_REL(slope_sim[1], slope_ref, 0.05);
    REQUIRE_REL(slope_sim[0], slope_sim[1], 0.05); /* steady */
    run_end(&R);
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
    else if (!strcmp(which, "channel"))
        case_channel(ctx);
    else
        REQUIRE(!"unknown case");
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
