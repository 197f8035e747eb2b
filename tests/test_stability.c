/* Hard cases stay numerically stable: each case is a
 * small scene run on lavapipe with the public API, checked at a few times
 * against bounds that hold whatever the velocity model or effects:
 *   - no NaN or Inf in any particle field or any gridded field;
 *   - the ledger closes: emitted = lava + solidified + outflow (1e-4 rel.),
 *     and every particle lies on the terrain (the ones that left are outflow);
 *   - thickness under the volume bound (or a tighter one the case argues),
 *     speed under the lubrication bound (and, explicit model, the dam-break
 *     bound), temperature inside the vents' / ambient range, kernel radius
 *     inside [l_min, l_cap] (make_bounds, speed_bound below);
 *   - the step never collapses: min dt >= MIN_DT_FLOOR, never exceeds
 *     numerics.max_dt_s, and a case takes at most STEP_BUDGET steps;
 *   - no validation-layer message; lf_sim_create refuses what the device
 *     cannot hold with LF_ERROR_LIMIT and one log line (case "limits").
 * Every model x effect runs every case; where the explicit model cannot
 * finish one in CI time it runs it shorter or refuses it, and says why.
 * docs/STABILITY.md lists the cases, the bounds and the measured minimum dt.
 * local_implicit is local with numerics.integrator = implicit.
 *   usage: test_stability local|green|green_series|explicit|local_implicit
 *                         isothermal|thermal|solidify [CASE...]   */
#include <stdint.h>
#include <string.h>
#include <time.h>
#include "ref/ref.h"
#include "lf_kernels.h"
#include "testsim.h"

#define MIN_DT_FLOOR 1e-6 /* s; the solver's own floor is 1e-9 s (velocity.comp) */
/* Steps a case may take: every case needs at most ~5000 (the explicit model
 * runs its stiff cases to shorter times, see spec), so more is a time-step
 * regression and fails. */
#define STEP_BUDGET 8000
#define G_ACC 9.81

/* Expectations a case adds to the common checks. */
enum {
    E_OUTFLOW = 1,  /* some lava left the domain */
    E_CAPPED = 2,   /* the particle cap stopped emission */
    E_EMPTY = 4,    /* no particle is ever emitted */
    E_ONE = 8,      /* exactly one particle is emitted */
    E_LONG = 16,    /* an end time 300 x max_dt away: no step exceeds max_dt */
    E_NO_OUT = 32,  /* nothing may leave the domain */
};

static lf_velocity_model model; /* the run's velocity model and effects (argv) */
static bool implicit;           /* model local_implicit: local with numerics.integrator = implicit */
static int effect;              /* 0 isothermal, 1 thermal, 2 thermal + solidify */
static FILE *csv;               /* LAVAFLOW_STABILITY_CSV: one row per case, for tools/bench_tables.sh */
static const char *csv_model, *csv_effect;

/* Appends one case's row. The twelve runs of the suite may share the file:
 * each row is one line-buffered write to a file opened for appending. */
static void csv_row(const char *name, const char *outcome, double min_dt, unsigned long long steps, double t, double t_end,
                    double wall)
{
    if (csv)
        fprintf(csv, "%s,%s,%s,%s,%.4g,%llu,%.6g,%.6g,%.2f\n", csv_model, csv_effect, name, outcome, min_dt, steps, t, t_end,
                wall);
}

typedef struct spec spec;
struct spec {
    run R;
    double t_end;
    unsigned expect;
    double h_phys;     /* > 0: a tighter, case-specific thickness bound (m) */
    const char *h_why; /* its argument, printed */
    void (*post)(spec *, const lf_stats *, uint32_t n); /* case-specific checks at the end */
    bool cut; /* for post: the run stopped before t_end */
    /* The explicit model's step is bound by l / sqrt(g h) and, where a
     * particle has neighbours, by its explicit lateral viscosity 0.15 l^2 / nu
     * (x cfl); its basal drag 3 nu u / h^2 is integrated implicitly in advect,
     * so no drag bound 2 h^2 / (3 nu) applies (docs/STABILITY.md). Where a
     * case would take far more than ~4000 explicit steps it runs to
     * t_explicit instead (> 0), or is refused (< 0); why says which bound,
     * with the dt measured (figures "measured with the explicit drag" are of
     * that drag bound, which the end times were chosen with). */
    double t_explicit;
    const char *why_explicit;
    const char *why_implicit; /* set: local_implicit refuses the case, for this reason */
};

/* ---------------------------------------------------------------- logging */

static char last_error[1024];
static void stab_log(void *u, lf_log_level l, const char *m)
{
    (void)u;
    fprintf(stderr, "lavaflow: %s\n", m);
    if (l == LF_LOG_ERROR)
        snprintf(last_error, sizeof last_error, "%s", m);
}

/* ---------------------------------------------------------------- terrains */

/* A flat nx x ny grid whose scene terrain matches it (vents are checked
 * against the scene's size), one default vent in the middle with no lava. */
static void grid(spec *S, int nx, int ny, double cell)
{
    run *R = &S->R;
    flat(R, nx, ny, cell);
    R->sc.terrain.source = LF_TERRAIN_FLAT;
    R->sc.terrain.size_m[0] = nx * cell;
    R->sc.terrain.size_m[1] = ny * cell;
    R->sc.terrain.cell_m = cell;
    R->sc.numerics.max_particles = 4000;
}

static float *zat(run *R, int i, int j) { return &R->hm.z[(size_t)j * R->hm.nx + i]; }
static double cx(const run *R, int i) { return (i + 0.5) * R->hm.cell_m; }

/* Adds a plane falling towards +x at deg degrees. */
static void tilt(run *R, double deg)
{
    double w = R->hm.nx * R->hm.cell_m;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            *zat(R, i, j) += (float)(tan(deg * M_PI / 180) * (w - cx(R, i)));
}

static lf_vent_desc release(double x, double y, double r, double vol)
{
    return (lf_vent_desc){ .x_m = x, .y_m = y, .radius_m = r, .volume_m3 = vol, .stop_s = INFINITY, .temperature_k = 1420 };
}

static lf_vent_desc effusion(double x, double y, double r, double rate)
{
    return (lf_vent_desc){ .x_m = x, .y_m = y, .radius_m = r, .rate_m3s = rate, .stop_s = INFINITY, .temperature_k = 1420 };
}

static void vents1(run *R, lf_vent_desc v)
{
    R->sc.n_vents = 1;
    R->sc.vents[0] = v;
}

/* 1.5 x the height V / (pi r^2) of the first vent's release cylinder: the
 * largest thickness a spreading release reaches (the lubrication equation
 * keeps its maximum), with 1.5 for the SPH estimate. */
static double release_bound(const run *R)
{
    const lf_vent_desc *v = &R->sc.vents[0];
    return 1.5 * v->volume_m3 / (M_PI * v->radius_m * v->radius_m);
}

/* ---------------------------------------------------------------- cases */

/* The thin film spread: isothermal, lava goes beyond the release radius
 * (Huppert: 11.7 m at 1000 s). With heat the 5 cm film freezes within about
 * 100 s (radiation, b = 0.04 / K), so only the common checks apply. */
static void spread_out(spec *S, const lf_stats *s, uint32_t n)
{
    (void)n;
    double f = front(&S->R, 30, 30, 0);
    printf("    front %.2f m from the centre (released within 8 m), %.3g m3 solidified\n", f, s->solidified_m3);
    if (!S->R.sc.effects.thermal && !S->cut)
        REQUIRE(f > 9);
}

/* A thin release spreading on flat ground: h -> 0 at the front; h stays
 * under release_bound. */
static void c_thin_film(spec *S)
{
    grid(S, 60, 60, 1.0);
    S->R.sc.numerics.particle_spacing_m = 0.5;
    S->R.sc.lava.viscosity_pas = 10;
    vents1(&S->R, release(30, 30, 8, 10)); /* h0 = 5 cm */
    S->t_end = 1000;
    S->t_explicit = effect ? 10 : 100;
    S->why_explicit = effect ? "dt 0.01 s falling to 4e-4 s by 33 s as cooling raised mu (measured with the explicit drag)"
                             : "dt 0.01-0.03 s on the 5 cm film (measured with the explicit drag)";
    S->post = spread_out;
    S->h_phys = release_bound(&S->R);
    S->h_why = "1.5 x the release height V / (pi R^2)";
    S->expect = E_NO_OUT;
}

/* Viscosity 1 Pa s: a thin release on a 2 degree plane, seconds of flow. */
static void c_visc_1(spec *S)
{
    grid(S, 60, 40, 1.0);
    tilt(&S->R, 2);
    S->R.sc.numerics.particle_spacing_m = 0.5;
    S->R.sc.lava.viscosity_pas = 1;
    vents1(&S->R, release(15, 20, 4, 2.5)); /* h0 = 5 cm */
    S->t_end = 4;
    S->h_phys = release_bound(&S->R);
    S->h_why = "1.5 x the release height (a plane keeps the maximum principle)";
}

/* Viscosity 1e8 Pa s: a thick pile on a 10 degree plane barely moves. */
static void c_visc_1e8(spec *S)
{
    grid(S, 40, 40, 1.0);
    tilt(&S->R, 10);
    S->R.sc.lava.viscosity_pas = 1e8;
    vents1(&S->R, release(20, 20, 6, 200)); /* h0 = 1.8 m */
    S->t_end = 600;
    S->t_explicit = 0.01;
    S->why_explicit = "dt 3e-6 s, nu = 3.7e4 m2/s (measured with the explicit drag bound 2 h^2 / (3 nu))";
    S->h_phys = release_bound(&S->R);
    S->h_why = "1.5 x the release height";
    S->expect = E_NO_OUT;
}

/* Lava went over the edge: some of it lies below the cliff. */
static void fell(spec *S, const lf_stats *s, uint32_t n)
{
    double below = 0;
    for (uint32_t i = 0; i < n; i++)
        below += S->R.p[i].x_m > 40.5 ? S->R.p[i].volume_m3 : 0;
    printf("    %.3g m3 below the cliff, %.3g m3 solidified\n", below, s->solidified_m3);
    REQUIRE(below + s->solidified_m3 > 0);
}

/* A 50 m vertical cliff one cell wide (|grad B| = 50): a release at its top
 * edge falls onto a 1 % slope below. */
static void c_cliff(spec *S)
{
    grid(S, 80, 30, 1.0);
    run *R = &S->R;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            *zat(R, i, j) = (float)(i < 40 ? 50.4 + 0.01 * (40 - cx(R, i)) : 0.01 * (80 - cx(R, i)));
    R->sc.lava.viscosity_pas = 1e3;
    vents1(R, release(37.5, 15, 2.5, 20));
    S->t_end = 40;
    S->t_explicit = 20;
    S->why_explicit = "dt 5e-4 s on the thin sheet left on the shelf (measured with the explicit drag)";
    S->post = fell;
}

/* A narrow V channel (45 degree sides, 3 degree fall along it), fed at its
 * head: the flow is confined to a trough a few cells wide. */
static void c_v_channel(spec *S)
{
    grid(S, 100, 21, 1.0);
    run *R = &S->R;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            *zat(R, i, j) = (float)fabs((j + 0.5) - 10.5);
    tilt(R, 3);
    R->sc.numerics.particle_spacing_m = 0.5;
    R->sc.lava.viscosity_pas = 1000;
    vents1(R, effusion(10, 10.5, 1.5, 1));
    S->t_end = 60;
    S->t_explicit = 0.8;
    S->why_explicit = "dt 3e-5-2e-3 s on the fresh effusion particles (measured with the explicit drag)";
}

/* Effusion into a closed conical pit (10 m radius, 4 m deep; holds 419 m3):
 * the 40 m3 poured pool 1.8 m deep at the centre and never reach the rim. */
static void c_pit(spec *S)
{
    grid(S, 60, 60, 1.0);
    run *R = &S->R;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++) {
            double r = hypot(cx(R, i) - 30, cx(R, j) - 30);
            *zat(R, i, j) = (float)(r < 10 ? -4 * (1 - r / 10) : 0);
        }
    R->sc.numerics.particle_spacing_m = 0.5;
    R->sc.lava.viscosity_pas = 1e4;
    lf_vent_desc v = effusion(30, 30, 2, 1);
    v.stop_s = 40;
    vents1(R, v);
    S->t_end = 120;
    S->t_explicit = -1;
    S->why_explicit = "with the explicit drag a lone fresh effusion particle (h = V W(0, l_cap) = 8.7 mm, mu = 1e4 Pa s) "
                      "had dt 3.4e-6 s, the first born at 0.25 s: the 120 s fill would be ~3e7 steps";
    S->h_phys = 4.0;
    S->h_why = "the pit depth: 40 m3 fill the pit to 1.8 m, a pile over the vent stays below the rim";
    S->expect = E_NO_OUT;
}

/* A vent centred on the west edge: half its disc is off the terrain (emit
 * clamps to the edge) and lava spreads out through it. */
static void c_vent_edge(spec *S)
{
    grid(S, 60, 60, 1.0);
    S->R.sc.lava.viscosity_pas = 1000;
    vents1(&S->R, effusion(0, 30, 4, 1));
    S->t_end = 60;
    S->t_explicit = 1.1;
    S->why_explicit = "dt 3.4e-5 s on lone 8.7 mm particles, the first born at 1 s (measured with the explicit drag)";
}

/* A flow down a 10 degree plane that runs off the east edge. */
static void c_outflow(spec *S)
{
    grid(S, 60, 30, 1.0);
    tilt(&S->R, 10);
    S->R.sc.lava.viscosity_pas = 100;
    vents1(&S->R, effusion(48, 15, 3, 1));
    S->t_end = 60;
    S->expect = E_OUTFLOW;
}

/* An end time 300 x max_dt_s away: the step stays capped at max_dt, the
 * batches chain without read-back, and the clock lands on the target. */
static void c_long_end(spec *S)
{
    grid(S, 30, 30, 1.0);
    S->R.sc.lava.viscosity_pas = 1e6;
    vents1(&S->R, release(15, 15, 3, 10));
    S->t_end = 3000;
    S->t_explicit = -1;
    S->why_explicit = "the case is steps capped at max_dt = 10 s; explicit steps are bound by l / sqrt(g h) < 0.3 s "
                      "and, at 1e6 Pa s, were bound by the explicit drag to 1.4e-5 s: 3000 s would be ~2e8 steps";
    S->h_phys = release_bound(&S->R);
    S->h_why = "1.5 x the release height";
    S->expect = E_LONG | E_NO_OUT;
}

/* The particle cap (300) reached while the vent still erupts 5 m3/s. */
static void c_cap(spec *S)
{
    grid(S, 60, 60, 1.0);
    S->R.sc.lava.viscosity_pas = 1000;
    S->R.sc.numerics.max_particles = 300;
    vents1(&S->R, effusion(30, 30, 4, 5));
    S->t_end = 100;
    S->t_explicit = 70;
    S->why_explicit = "dt 0.01-0.03 s; the cap is reached at 60 s";
    S->expect = E_CAPPED;
}

/* A DEM with NODATA holes (NAN): a 10 x 10 block in the flow's path, a
 * scatter of single cells, the whole south row and a corner block. */
static void c_nodata(spec *S)
{
    grid(S, 60, 40, 1.0);
    run *R = &S->R;
    tilt(R, 5);
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            if ((i >= 25 && i < 35 && j >= 15 && j < 25) || (i * 7 + j * 13) % 37 == 0 || j == 0 || (i > 54 && j > 34))
                *zat(R, i, j) = NAN;
    R->sc.lava.viscosity_pas = 300;
    vents1(R, effusion(12, 20, 3, 1));
    S->t_end = 80;
    S->t_explicit = 1.5;
    S->why_explicit = "dt 1e-4-3e-4 s on the lone fresh particles, the first born at 1 s (measured with the explicit drag)";
}

/* One vent at 2200 K and one at 200 K (below the 300 K ambient). The hot
 * one is first, so it sets the exponential model's reference temperature. */
static void c_temps(spec *S)
{
    grid(S, 60, 40, 1.0);
    run *R = &S->R;
    R->sc.lava.viscosity_pas = 1000;
    R->sc.n_vents = 2;
    R->sc.vents[0] = release(20, 20, 4, 20);
    R->sc.vents[0].temperature_k = 2200;
    R->sc.vents[1] = release(40, 20, 4, 20);
    R->sc.vents[1].temperature_k = 200;
    S->t_end = 100;
    S->t_explicit = effect ? -1 : 40;
    S->why_explicit = effect ? "the 200 K lava sits at the viscosity cap (1e9 Pa s): the explicit viscous bound "
                               "0.15 l^2 / nu (x cfl) is 4e-7 s, below the floor; the drag is implicit, the lateral "
                               "viscosity is not"
                             : "dt 0.004-0.01 s on the thinning releases";
}

/* A lone particle's kernel grows to the cap (the idle steps that end a batch
 * keep the kernel-radius reduction; a reset there would clamp every read-back
 * and the first step after each lf_sim_advance_to to l_ref): each thickness
 * pass with no neighbour gives h = (1 - eps) V W(0, l) = 7 (1 - eps) h / (4 pi)
 * for l = eta sqrt(V / h) (eps = 0.0716 at eta = 2, 0 without
 * thickness_correction), so l grows by at least sqrt(4 pi / 7) = 1.34 a pass, and the
 * neighbour grid's top level is the largest radius wanted (ARCHITECTURE.md,
 * "The neighbour grid's levels"), until l_cap. With solidify the particle
 * freezes (before 2 t_end / 3) and there is no kernel left to check: then
 * all of it must be deposit. */
static void alone(spec *S, const lf_stats *s, uint32_t n)
{
    const lf_numerics_desc *nu = &S->R.sc.numerics;
    double l_cap = nu->kernel_growth_max * nu->kernel_radius_factor * nu->particle_spacing_m;
    if (S->R.sc.effects.solidify && n == 0) {
        printf("    lone particle: solidified (%.3g of %.3g m3), no kernel to check\n", s->solidified_m3, s->emitted_m3);
        REQUIRE_REL(s->solidified_m3, s->emitted_m3, 1e-4);
        return;
    }
    REQUIRE(n == 1);
    if (n != 1)
        return;
    printf("    lone particle: kernel %.3g m (cap %.3g m), h %.3g m after %llu steps\n", S->R.p[0].kernel_m, l_cap,
           S->R.p[0].thickness_m, (unsigned long long)s->steps);
    REQUIRE_REL(S->R.p[0].kernel_m, l_cap, 1e-5);
}

/* A single particle on a 5 degree plane. */
static void c_single(spec *S)
{
    grid(S, 30, 30, 1.0);
    tilt(&S->R, 5);
    vents1(&S->R, release(10, 15, 0.3, 1));
    S->t_end = 100;
    S->t_explicit = 30;
    S->why_explicit = "dt 0.03-0.5 s, the gravity-wave bound l / sqrt(g h), growing with the kernel";
    S->expect = E_ONE;
    S->post = alone;
}

/* No vent at all. */
static void c_zero(spec *S)
{
    grid(S, 30, 30, 1.0);
    S->R.sc.n_vents = 0;
    S->t_end = 100;
    S->expect = E_EMPTY;
}

/* Vents that never emit: one starting after the run, one with start = stop. */
static void c_never(spec *S)
{
    grid(S, 30, 30, 1.0);
    run *R = &S->R;
    R->sc.n_vents = 2;
    R->sc.vents[0] = effusion(15, 15, 3, 1);
    R->sc.vents[0].start_s = 1e6;
    R->sc.vents[1] = effusion(10, 10, 3, 1);
    R->sc.vents[1].start_s = R->sc.vents[1].stop_s = 5;
    S->t_end = 100;
    S->expect = E_EMPTY;
}

/* Every particle starts inside one 1 m terrain cell: a 64-particle release
 * of radius 0.45 m, and an effusion from a 1 cm vent at the same point. */
static void c_one_cell(spec *S)
{
    grid(S, 40, 40, 1.0);
    run *R = &S->R;
    R->sc.numerics.particle_spacing_m = 0.1;
    R->sc.lava.viscosity_pas = 1e5;
    R->sc.n_vents = 2;
    R->sc.vents[0] = release(20.5, 20.5, 0.45, 10);
    R->sc.vents[1] = effusion(20.5, 20.5, 0.01, 0.05);
    S->t_end = 20;
    S->t_explicit = 0.15;
    S->why_explicit = "dt 1e-4 s while the cluster bursts, then 2e-6 s once the 1 cm vent emits (0.2 s), measured "
                      "with the explicit drag; a viscous bound above 0.036 l^2 / nu breaks the dam-break speed bound here";
    S->why_implicit = "the velocity solve does not converge while the one cell's particles burst apart: dt halves to 2e-7 s "
                      "by 13 s and the largest thickness reaches 6.2 m (local explicit: 2.2 m); measured";
    S->expect = E_NO_OUT;
}

typedef struct scase {
    const char *name;
    void (*setup)(spec *);
} scase;

static const scase cases[] = {
    { "thin_film", c_thin_film }, { "visc_1", c_visc_1 },       { "visc_1e8", c_visc_1e8 }, { "cliff", c_cliff },
    { "v_channel", c_v_channel }, { "pit", c_pit },             { "vent_edge", c_vent_edge }, { "outflow", c_outflow },
    { "long_end", c_long_end },   { "cap", c_cap },             { "nodata", c_nodata },     { "temps", c_temps },
    { "single", c_single },       { "zero", c_zero },           { "never", c_never },       { "one_cell", c_one_cell },
};

/* ---------------------------------------------------------------- bounds */

typedef struct bounds {
    double l_min, l_cap; /* kernel radius clamps (params.c lf_sim_setup_params) */
    double own;          /* the share of V W(0, l) a particle's own term keeps: 1 - eps with thickness_correction */
    double T_lo, T_hi;   /* temperature range */
    double mu_min;       /* smallest viscosity any particle can have */
    double slope_max;    /* steepest |grad B| on the corner-staggered grid (terrain_bounds) */
    double relief;       /* highest minus lowest terrain (terrain_bounds) */
    double h_run;        /* largest thickness read so far, from t = 0 */
    double max_dt;
} bounds;

/* |grad B| at every cell corner, by the C reference of terrain_gradient.comp. */
static double steepest(const float *z, int nx, int ny, double cell)
{
    SimParams prm = { .tnx = (uint32_t)nx, .tny = (uint32_t)ny, .tcell = (float)cell };
    size_t nc = (size_t)(nx + 1) * (ny + 1);
    float *tg = malloc(nc * 2 * sizeof(float));
    lf_ref_terrain_gradient(&prm, z, tg);
    double worst = 0;
    for (size_t k = 0; k < nc; k++)
        worst = fmax(worst, hypot(tg[2 * k], tg[2 * k + 1]));
    free(tg);
    return worst;
}

static double relief(const float *z, int n)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < n; k++)
        lo = fmin(lo, z[k]), hi = fmax(hi, z[k]);
    return hi - lo;
}

static double visc_at(const lf_scene *sc, double T)
{
    const lf_lava_desc *lv = &sc->lava;
    double mu = lv->viscosity_pas;
    if (lv->viscosity_model == LF_VISCOSITY_EXPONENTIAL) {
        double t0 = lv->viscosity_ref_k > 0 ? lv->viscosity_ref_k : (sc->n_vents ? sc->vents[0].temperature_k : 1420);
        mu *= exp(fmin(lv->viscosity_b_per_k * (t0 - T), 80));
    }
    return fmin(mu, lv->viscosity_max_pas);
}

/* The bounds that follow from the scene; the terrain's come from
 * terrain_bounds, h_run from the first read-back. */
static bounds make_bounds(const lf_scene *sc)
{
    bounds b = { 0 };
    double eta = sc->numerics.kernel_radius_factor, s = sc->numerics.particle_spacing_m;
    b.l_min = 0.1 * eta * s;
    b.l_cap = sc->numerics.kernel_growth_max * eta * s;
    b.own = sc->numerics.thickness_correction ? 1 - lf_wendland_self_eps(eta) : 1;
    /* Without heat a particle keeps its vent's temperature; with it, heat.comp
     * clamps each update to the range of its neighbours, the air and the
     * ground, so the range of the sources is never left. */
    b.T_lo = INFINITY;
    b.T_hi = -INFINITY;
    for (int v = 0; v < sc->n_vents; v++) {
        b.T_lo = fmin(b.T_lo, sc->vents[v].temperature_k);
        b.T_hi = fmax(b.T_hi, sc->vents[v].temperature_k);
    }
    if (sc->effects.thermal || !sc->n_vents) {
        b.T_lo = fmin(b.T_lo, fmin(sc->thermal.ambient_k, sc->thermal.ground_k));
        b.T_hi = fmax(b.T_hi, fmax(sc->thermal.ambient_k, sc->thermal.ground_k));
    }
    /* mu(T) falls with T (or is constant): its minimum is at T_hi. */
    b.mu_min = visc_at(sc, b.T_hi);
    b.max_dt = sc->numerics.max_dt_s;
    return b;
}

/* Reads the simulation's terrain (NODATA filled, deposit added) and raises
 * b's slope and relief to cover it; returns the heights (the caller frees). */
static float *terrain_bounds(run *R, bounds *b)
{
    int nx = R->hm.nx, ny = R->hm.ny;
    float *z = malloc(sizeof(float) * nx * ny);
    REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_TERRAIN, z) == LF_SUCCESS);
    b->slope_max = fmax(b->slope_max, steepest(z, nx, ny, R->hm.cell_m));
    b->relief = fmax(b->relief, relief(z, nx * ny));
    return z;
}

/* Inside the temperature range, to float rounding. */
static bool in_T(const bounds *b, double T)
{
    return T >= b->T_lo * (1 - 1e-6) && T <= b->T_hi * (1 + 1e-6);
}

/* Speed bound. For the lubrication law u = rho g h^2 |grad S| / (3 mu)
 * (local; the terminal velocity of the explicit model's drag balance, which
 * its implicit drag update u <- (u + dt a) / (1 + 3 nu dt / h^2) approaches
 * without overshooting; and the Green's
 * model's Shepard-weighted mean of b_j = beta h_j^3 rho g grad S_j / (3 mu),
 * divided by beta h_i, at the thickest particle) with:
 *   h       the largest thickness read back,
 *   |grad S| <= |grad B|max + |grad h|max, and |grad h| <= 5 h / l: the
 *           spiky gradient kernel integrates to int |grad W| dA = 5 / l, so
 *           a neighbourhood no thicker than h anywhere (one-sided, at a
 *           front) gives at most 5 h_max / l_lo, l_lo the smallest kernel
 *           radius read back,
 *   mu      the smallest viscosity reachable (mu_min above).
 * Margin: u is the last step's, h and l are re-evaluated after its advect
 * by the read-back's two thickness passes. Where the kernel is still
 * growing (an isolated particle: h = V W(0, l) with l = eta sqrt(V / h)
 * gives h' = 7 h / (4 pi) a pass) h falls by up to (4 pi / 7)^2 = 3.2
 * between the two, so h^2 by up to 10.4; the margin is 10.4 x 1.25.
 * The explicit model is inertial as well: started from rest, shallow water
 * accelerates no parcel beyond the dam-break front speed 2 sqrt(g H) (Ritter,
 * H the thickest lava so far) plus the free fall sqrt(2 g dB) down the
 * terrain's relief dB; margin 2 on that one. */
#define U_MARGIN 13.0
#define U_MARGIN_INERTIAL 2.0
static double speed_bound(const lf_scene *sc, const bounds *b, double h_max, double l_lo)
{
    double grad = b->slope_max + 5 * h_max / l_lo;
    double u = U_MARGIN * sc->lava.density_kgm3 * G_ACC * h_max * h_max * grad / (3 * b->mu_min);
    if (sc->numerics.velocity_model == LF_VELOCITY_EXPLICIT)
        u = fmin(u, U_MARGIN_INERTIAL * (2 * sqrt(G_ACC * b->h_run) + sqrt(2 * G_ACC * b->relief)));
    return u;
}

/* ---------------------------------------------------------------- checks */

typedef struct summary {
    double t;   /* time of the last check */
    bool cut;   /* stopped before t_end (explicit step budget) */
    double min_dt, h_max, u_max;
    uint32_t n, n_max; /* particles at the last check, and the most at any */
    uint64_t steps;
    lf_stats last;
} summary;

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static bool finite_particle(const lf_particle *p)
{
    return isfinite(p->x_m) && isfinite(p->y_m) && isfinite(p->volume_m3) && isfinite(p->thickness_m) &&
           isfinite(p->temperature_k) && isfinite(p->u_ms) && isfinite(p->v_ms) && isfinite(p->kernel_m);
}

/* Every check at one time; returns the number of failed checks. */
static int check_now(spec *S, bounds *b, double t, summary *sum)
{
    run *R = &S->R;
    const lf_scene *sc = &R->sc;
    int before = lf_test_failures;
    lf_stats s;
    uint32_t np = 0;
    REQUIRE(lf_sim_read(R->sim, &s, R->p, sc->numerics.max_particles, &np) == LF_SUCCESS);
    REQUIRE(np == s.particles);
    REQUIRE(np <= sc->numerics.max_particles);

    /* particles */
    double w = R->hm.nx * R->hm.cell_m, hgt = R->hm.ny * R->hm.cell_m;
    double h_max = 0, u_max = 0, l_lo = INFINITY, vsum = 0;
    int bad_nan = 0, bad_pos = 0, bad_T = 0, bad_l = 0, bad_vent = 0;
    for (uint32_t i = 0; i < np; i++) {
        const lf_particle *p = &R->p[i];
        if (!finite_particle(p)) {
            if (bad_nan++ < 3)
                fprintf(stderr, "  particle %u (id %u): x %g y %g V %g h %g T %g u %g v %g l %g\n", i, p->id, p->x_m, p->y_m,
                        p->volume_m3, p->thickness_m, p->temperature_k, p->u_ms, p->v_ms, p->kernel_m);
            continue;
        }
        bad_pos += !(p->x_m >= 0 && p->x_m < w && p->y_m >= 0 && p->y_m < hgt);
        bad_T += !in_T(b, p->temperature_k);
        /* h includes the particle's own (1 - eps) V W(0, l) >= (1 - eps) 7 V / (pi l_cap^2):
         * a thin film's h never reaches 0 (l = eta sqrt(V / h) stays finite) */
        bad_l += !(p->kernel_m >= b->l_min * (1 - 1e-6) && p->kernel_m <= b->l_cap * (1 + 1e-6) && p->volume_m3 > 0 &&
                   p->thickness_m >= b->own * 7 * p->volume_m3 / (M_PI * b->l_cap * b->l_cap) * (1 - 1e-5));
        bad_vent += !(p->vent < (uint32_t)sc->n_vents);
        h_max = fmax(h_max, p->thickness_m);
        u_max = fmax(u_max, hypot(p->u_ms, p->v_ms));
        l_lo = fmin(l_lo, p->kernel_m);
        vsum += p->volume_m3;
    }
    REQUIRE(bad_nan == 0);
    REQUIRE(bad_pos == 0);
    REQUIRE(bad_T == 0);
    REQUIRE(bad_l == 0);
    REQUIRE(bad_vent == 0);
    /* ids are unique: no particle duplicated by the sort or the compaction */
    uint32_t *ids = malloc(sizeof(uint32_t) * (np ? np : 1));
    for (uint32_t i = 0; i < np; i++)
        ids[i] = R->p[i].id;
    qsort(ids, np, sizeof *ids, cmp_u32);
    int dup = 0;
    for (uint32_t i = 1; i < np; i++)
        dup += ids[i] == ids[i - 1];
    free(ids);
    REQUIRE(dup == 0);

    /* ledger */
    REQUIRE_REL(s.lava_m3, vsum, 1e-6);
    REQUIRE_REL(s.emitted_m3, s.lava_m3 + s.solidified_m3 + s.outflow_m3, 1e-4);
    REQUIRE(s.outflow_m3 >= 0 && s.solidified_m3 >= 0 && s.capped_m3 >= 0);
    if (!sc->effects.solidify)
        REQUIRE(s.solidified_m3 == 0);
    if (S->expect & E_NO_OUT)
        REQUIRE(s.outflow_m3 == 0);
    if (!(S->expect & E_CAPPED))
        REQUIRE(s.capped_m3 == 0);

    /* bounds: the volume bound h <= V W(0, l_min) = 7 V / (pi l_min^2) holds
     * for any arrangement (every l_ij >= l_min); the physical one per case */
    double h_bound = fmax(s.lava_m3, 1e-30) * 7 / (M_PI * b->l_min * b->l_min);
    if (S->h_phys > 0)
        h_bound = fmin(h_bound, S->h_phys);
    REQUIRE(h_max <= h_bound);
    b->h_run = fmax(b->h_run, h_max);
    double u_bound = np ? speed_bound(sc, b, h_max, l_lo) : 0;
    REQUIRE(u_max <= u_bound || np == 0);
    REQUIRE_FEQ(s.max_thickness_m, h_max, 1e-6 * h_max);

    /* time step */
    /* step_begin.comp stops within 1e-6 max(t, 1) s of the target; t is a float */
    REQUIRE(fabs(s.t_s - t) <= 1e-6 * fmax(t, 1) + 2.4e-7 * t);
    REQUIRE(s.steps > 0);
    REQUIRE(s.min_dt_s >= MIN_DT_FLOOR);
    REQUIRE(s.min_dt_s <= b->max_dt * (1 + 1e-6));
    REQUIRE(s.last_dt_s <= b->max_dt * (1 + 1e-6));
    if (S->expect & E_LONG)
        REQUIRE((double)s.steps >= t / b->max_dt * (1 - 1e-6));

    /* fields */
    size_t nt = (size_t)R->hm.nx * R->hm.ny;
    float *T = malloc(nt * sizeof(float)), *z = malloc(nt * sizeof(float)), *dep = malloc(nt * sizeof(float));
    REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_THICKNESS, R->field) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_TEMPERATURE, T) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_TERRAIN, z) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_DEPOSIT, dep) == LF_SUCCESS);
    int bad_h = 0, bad_fT = 0, bad_z = 0, bad_d = 0;
    double dsum = 0;
    for (size_t k = 0; k < nt; k++) {
        float h = R->field[k];
        bad_h += !(isfinite(h) && h >= 0 && h <= h_bound);
        if (h > 0)
            bad_fT += !(isfinite(T[k]) && in_T(b, T[k]));
        bad_z += !isfinite(z[k]);
        bad_d += !(isfinite(dep[k]) && dep[k] >= 0);
        dsum += dep[k];
    }
    dsum *= R->hm.cell_m * R->hm.cell_m;
    REQUIRE(bad_h == 0);
    REQUIRE(bad_fT == 0);
    REQUIRE(bad_z == 0);
    REQUIRE(bad_d == 0);
    if (sc->effects.solidify && s.solidified_m3 > 0)
        REQUIRE_REL(dsum, s.solidified_m3, 1e-4);
    else
        REQUIRE(dsum == 0);
    free(T);
    free(z);
    free(dep);

    printf("    t=%8.4g s  n=%5u  steps=%6llu  min dt %.3g s  h %.3g m (bound %.3g)  u %.3g m/s (bound %.3g)  "
           "emitted %.4g = lava %.4g + solid %.4g + out %.4g m3, capped %.4g\n",
           t, np, (unsigned long long)s.steps, s.min_dt_s, h_max, h_bound, u_max, u_bound, s.emitted_m3, s.lava_m3,
           s.solidified_m3, s.outflow_m3, s.capped_m3);
    sum->min_dt = s.steps ? s.min_dt_s : sum->min_dt;
    sum->h_max = fmax(sum->h_max, h_max);
    sum->u_max = fmax(sum->u_max, u_max);
    sum->n = np;
    sum->n_max = np > sum->n_max ? np : sum->n_max;
    sum->steps = s.steps;
    sum->last = s;
    return lf_test_failures - before;
}

/* ---------------------------------------------------------------- driver */

static void apply_effect(lf_scene *sc)
{
    sc->numerics.integrator = implicit ? LF_INTEGRATOR_IMPLICIT : LF_INTEGRATOR_EXPLICIT;
    if (effect >= 1) {
        sc->effects.thermal = true;
        /* heat changes the flow only through a temperature-dependent viscosity */
        if (sc->lava.viscosity_model == LF_VISCOSITY_DEFAULT || sc->lava.viscosity_model == LF_VISCOSITY_CONSTANT)
            sc->lava.viscosity_model = LF_VISCOSITY_EXPONENTIAL;
    }
    sc->effects.solidify = effect >= 2;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void run_case(lf_context *ctx, const scase *c)
{
    spec S;
    memset(&S, 0, sizeof S);
    c->setup(&S);
    run *R = &S.R;
    apply_effect(&R->sc);
    int fails = lf_test_failures;
    uint32_t vmsg = lf_context_validation_messages(ctx);
    double t0 = now_s();
    printf("%s:\n", c->name);
    if (S.h_phys > 0)
        printf("    thickness bound %.3g m: %s\n", S.h_phys, S.h_why);
    double t_run = S.t_end;
    if (model == LF_VELOCITY_EXPLICIT && S.t_explicit < 0) {
        printf("  %s: REFUSED for the explicit model: %s\n", c->name, S.why_explicit);
        csv_row(c->name, "refused", NAN, 0, 0, S.t_end, 0);
        run_end(R);
        return;
    }
    if (implicit && S.why_implicit) {
        printf("  %s: REFUSED for local_implicit: %s\n", c->name, S.why_implicit);
        csv_row(c->name, "refused", NAN, 0, 0, S.t_end, 0);
        run_end(R);
        return;
    }
    if (model == LF_VELOCITY_EXPLICIT && S.t_explicit > 0) {
        t_run = S.t_explicit;
        printf("    explicit model: to %.4g s, not %.4g s: %s\n", t_run, S.t_end, S.why_explicit);
    }
    bool ok = run_start(R, ctx, model);
    REQUIRE(ok);
    summary sum = { .min_dt = INFINITY };
    if (ok) {
        bounds b = make_bounds(&R->sc);
        /* NODATA cells are not heights: the slope comes from the filled
         * terrain the simulation uses */
        float *z = terrain_bounds(R, &b);
        if (c->setup == c_nodata) {
            /* filling by neighbour averaging stays inside the valid range */
            double lo = INFINITY, hi = -INFINITY, flo = INFINITY, fhi = -INFINITY;
            for (int k = 0; k < R->hm.nx * R->hm.ny; k++) {
                if (isfinite(R->hm.z[k]))
                    lo = fmin(lo, R->hm.z[k]), hi = fmax(hi, R->hm.z[k]);
                flo = fmin(flo, z[k]), fhi = fmax(fhi, z[k]);
            }
            REQUIRE(flo >= lo && fhi <= hi);
        }
        free(z);
        /* the thickest lava is often the initial release: the explicit
         * model's inertial bound needs it */
        lf_stats s0;
        REQUIRE(lf_sim_read(R->sim, &s0, NULL, 0, NULL) == LF_SUCCESS);
        b.h_run = s0.max_thickness_m;
        /* checks at t_run / 3, 2 t_run / 3 and t_run */
        for (int ck = 1; ck <= 3; ck++) {
            double t = t_run * ck / 3;
            lf_result r = lf_sim_advance_to(R->sim, t);
            REQUIRE(r == LF_SUCCESS);
            if (r != LF_SUCCESS)
                break;
            /* slope of the current terrain (a deposit changes it) */
            if (R->sc.effects.solidify)
                free(terrain_bounds(R, &b));
            sum.t = t;
            if (check_now(&S, &b, t, &sum))
                break;
        }
        sum.cut = t_run < S.t_end;
        REQUIRE(sum.steps <= STEP_BUDGET);
        const lf_stats *s = &sum.last;
        if (S.expect & E_OUTFLOW)
            REQUIRE(s->outflow_m3 > 0);
        if (S.expect & E_CAPPED) {
            /* what the vent asked for is either emitted or capped, to within
             * the fractional particle carried to the next step */
            double sp = R->sc.numerics.particle_spacing_m;
            double asked = R->sc.vents[0].rate_m3s * sum.t, v0 = sp * sp * R->sc.numerics.particle_height_m;
            REQUIRE(s->capped_m3 > 0);
            REQUIRE_FEQ(s->emitted_m3 + s->capped_m3, asked, v0);
        }
        if (S.expect & E_EMPTY)
            REQUIRE(s->emitted_m3 == 0 && sum.n == 0);
        if (S.expect & E_ONE) {
            REQUIRE_REL(s->emitted_m3, R->sc.vents[0].volume_m3, 1e-6);
            /* one particle, at every check that has lava; with solidify it
             * may have frozen since, leaving none */
            REQUIRE(sum.n_max == 1);
            REQUIRE(sum.n == 1 || (R->sc.effects.solidify && sum.n == 0));
        }
        S.cut = sum.cut;
        if (S.post)
            S.post(&S, s, sum.n);
    }
    run_end(R);
    REQUIRE(lf_context_validation_messages(ctx) == vmsg);
    printf("  %s: %s%s  min dt %.3g s  max h %.3g m  max u %.3g m/s  %llu steps to t = %.4g s  %.2f s wall\n", c->name,
           lf_test_failures == fails ? "ok" : "FAILED", sum.cut ? " (cut short)" : "", sum.min_dt, sum.h_max, sum.u_max,
           (unsigned long long)sum.steps, sum.t, now_s() - t0);
    csv_row(c->name, lf_test_failures == fails ? "ok" : "FAILED", sum.min_dt, (unsigned long long)sum.steps, sum.t, S.t_end,
            now_s() - t0);
}

/* Requests the device cannot hold fail in lf_sim_create with LF_ERROR_LIMIT
 * (or FORMAT) and one log line, and leave no simulation behind. */
static void expect_refused(lf_context *ctx, const lf_scene *sc, const lf_heightmap *hm, lf_result want, const char *what,
                           const char *needle)
{
    lf_sim *sim = (lf_sim *)&sim; /* must come back NULL */
    last_error[0] = 0;
    lf_result r = lf_sim_create(ctx, &(lf_sim_desc){ .scene = sc, .terrain = hm }, &sim);
    printf("    %s: %s, \"%s\"\n", what, lf_result_string(r), last_error);
    REQUIRE(r == want);
    REQUIRE(sim == NULL);
    REQUIRE(strstr(last_error, needle) != NULL);
    lf_sim_destroy(&sim);
}

static void case_limits(lf_context *ctx)
{
    printf("limits:\n");
    int fails = lf_test_failures;
    uint32_t vmsg = lf_context_validation_messages(ctx);
    spec S;
    grid(&S, 40, 40, 1.0);
    lf_scene *sc = &S.R.sc;
    apply_effect(sc);
    sc->numerics.velocity_model = model;
    vents1(&S.R, effusion(20, 20, 3, 1));
    /* particle buffers: 52 bytes a particle, past any maxStorageBufferRange
     * (a 32-bit range); nothing is allocated on the host */
    static const uint32_t huge[] = { 100000000u, 1000000000u, 4294967295u };
    for (int k = 0; k < 3; k++) {
        sc->numerics.max_particles = huge[k];
        char what[64];
        snprintf(what, sizeof what, "max_particles %u", huge[k]);
        expect_refused(ctx, sc, &S.R.hm, LF_ERROR_LIMIT, what, "maxStorageBufferRange");
    }
    sc->numerics.max_particles = 4000;
    /* a neighbour grid of more than 64M cells: 0.01 m spacing on 400 m */
    lf_scene big = *sc;
    big.terrain.size_m[0] = big.terrain.size_m[1] = 400;
    big.numerics.particle_spacing_m = 0.01;
    lf_heightmap hm400 = { .nx = 400, .ny = 400, .cell_m = 1, .z = calloc(400 * 400, sizeof(float)) };
    expect_refused(ctx, &big, &hm400, LF_ERROR_LIMIT, "spacing 0.01 m on 400 m", "64M cells");
    free(hm400.z);
    /* 16 vents that are each a release and an effusion: 32 GPU vents */
    lf_scene many = *sc;
    many.n_vents = 16;
    for (int v = 0; v < 16; v++) {
        many.vents[v] = effusion(5 + 2 * v, 20, 1, 0.1);
        many.vents[v].volume_m3 = 1;
    }
    expect_refused(ctx, &many, &S.R.hm, LF_ERROR_LIMIT, "16 vents x (release + effusion)", "too many vents");
    /* a terrain that is NODATA everywhere */
    for (int k = 0; k < S.R.hm.nx * S.R.hm.ny; k++)
        S.R.hm.z[k] = NAN;
    expect_refused(ctx, sc, &S.R.hm, LF_ERROR_FORMAT, "all-NODATA terrain", "NODATA");
    free(S.R.hm.z);
    REQUIRE(lf_context_validation_messages(ctx) == vmsg);
    csv_row("limits", lf_test_failures == fails ? "ok" : "FAILED", NAN, 0, 0, 0, 0);
}

static const char *model_names[] = { "local", "green", "green_series", "explicit", "local_implicit" };
static const lf_velocity_model model_ids[] = { LF_VELOCITY_LOCAL, LF_VELOCITY_GREEN, LF_VELOCITY_GREEN_SERIES,
                                               LF_VELOCITY_EXPLICIT, LF_VELOCITY_LOCAL };
static const char *effect_names[] = { "isothermal", "thermal", "solidify" };

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    int mi = -1;
    effect = -1;
    for (int k = 0; k < 5; k++)
        if (argc > 1 && !strcmp(argv[1], model_names[k]))
            mi = k;
    for (int k = 0; k < 3; k++)
        if (argc > 2 && !strcmp(argv[2], effect_names[k]))
            effect = k;
    /* every CASE named must exist: a misspelt one would run nothing and pass */
    for (int a = 3; a < argc && mi >= 0 && effect >= 0; a++) {
        bool known = !strcmp(argv[a], "limits");
        for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++)
            known |= !strcmp(argv[a], cases[k].name);
        if (!known) {
            fprintf(stderr, "test_stability: no case '%s'\n", argv[a]);
            mi = -1;
        }
    }
    if (mi < 0 || effect < 0) {
        fprintf(stderr, "usage: test_stability local|green|green_series|explicit|local_implicit isothermal|thermal|solidify [CASE...]\n");
        return 2;
    }
    model = model_ids[mi];
    implicit = mi == 4;
    csv_model = model_names[mi], csv_effect = effect_names[effect];
    if (!test_csv_open("LAVAFLOW_STABILITY_CSV", "test_stability",
                       "model,effect,case,outcome,min_dt_s,steps,t_s,t_end_s,wall_s", &csv))
        return 2;
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = stab_log, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    printf("stability: velocity model %s, effects %s, device %s\n", model_names[mi], effect_names[effect],
           lf_context_device_name(ctx));
    double t0 = now_s();
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        bool want = argc <= 3;
        for (int a = 3; a < argc; a++)
            want |= !strcmp(argv[a], cases[k].name);
        if (want)
            run_case(ctx, &cases[k]);
    }
    bool want_limits = argc <= 3;
    for (int a = 3; a < argc; a++)
        want_limits |= !strcmp(argv[a], "limits");
    if (want_limits)
        case_limits(ctx);
    printf("stability %s %s: %.1f s wall\n", model_names[mi], effect_names[effect], now_s() - t0);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    if (csv)
        fclose(csv);
    return TEST_SUMMARY();
}
