/* Validation against the closed forms of docs/METHOD.md §9, for the local
 * and the Green's velocity models. Each case prints its error over time;
 * fronts are read from the gridded thickness lf_sim_read_thickness returns
 * (the same grid the CLI writes as thickness_T.asc), so this checks the
 * field a user sees, not the particles alone.
 * With `implicit` each case runs the implicit integrator at its own steps,
 * within the same bounds, and prints its iterations.
 * `column`: a thick column's collapse at 100x the diffusive bound (implicit).
 * `slope`: a point source on an inclined plane against the finite-volume
 *   lubrication reference of tests/ref_film.c (particle spacing:
 *   LAVAFLOW_VALIDATION_SPACING, else 0.5 m).
 * `pile`: a Bingham pile slumped to rest against the plastic shape
 *   h^2 = 2 H (R - r) (particle spacing: LAVAFLOW_VALIDATION_SPACING, else
 *   0.5 m); `pile_converge` at 1, 0.5 and 0.25 m; `dam`: the planar dam
 *   break's rest length (spacing: as pile, else 0.25 m).
 * `converge_volume`, `converge_flux`: the constant-volume and constant-flux
 *   fronts at three spacings (the grid refined with them), as lavaflow-bench
 *   measures them; the error must fall with the spacing at an asserted
 *   observed order; `converge_imex` the same for the peer case's front
 *   against the 1D lubrication release of tests/cases.h, `converge_thick`
 *   for the thick column's; `converge_sheet` the finite sheet's velocity
 *   against the lubrication PDE's (tests/ref_film.c).
 * `pond`: the bench's pond at 2, 1, 0.7 m, its level within 1 % of the
 *   depth and its surface flat once settled.
 *   usage: test_validation [sheet|flux|volume|planar|column|slope|bowl|pile|pile_converge|dam|converge_volume|converge_flux|converge_imex|converge_thick|converge_sheet|pond]
 *          [local|green] [explicit|implicit]   */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "lavaflow/lavaflow.h"
#include "testutil.h"
#include "testsim.h"
#include "ref_film.h"
#include "cases.h"

static FILE *csv; /* LAVAFLOW_VALIDATION_CSV: one row per check time, for tools/bench_tables.sh */
static const char *csv_case, *csv_model;
static lf_integrator integrator = LF_INTEGRATOR_EXPLICIT;

/* Appends one check time's row: the measured value (front in m, or the
 * sheet's velocity ratio), its closed form, and the relative error. The
 * suite's runs may share the file: each row is one line-buffered write to a
 * file opened for appending. */
static void csv_row(double t, double value, double closed, uint32_t particles, unsigned long long steps)
{
    if (csv)
        fprintf(csv, "%s,%s,%s,%g,%.6g,%.6g,%.6g,%u,%llu\n", csv_case, csv_model,
                integrator == LF_INTEGRATOR_IMPLICIT ? "implicit" : "explicit", t, value, closed, value / closed - 1, particles,
                steps);
}

static double betap(const run *R) { return case_betap(R->sc.lava.density_kgm3, R->sc.lava.viscosity_pas); }

/* The larger of worst and |err|, where a NaN, once in, stays: fmax would
 * drop it and let a broken case pass. */
static double worse(double worst, double err)
{
    double e = fabs(err);
    return isnan(worst) || e <= worst ? worst : e; /* a NaN e compares false: taken */
}

/* Front error at the given times: prints each, then the worst |error|, which
 * must be finite and under tol; ends the run. */
static void front_case(run *R, const char *name, const double *times, int n, double (*closed)(const run *, double),
                       int axis, double tol)
{
    double worst = 0;
    const lf_vent_desc *v = &R->sc.vents[0];
    for (int k = 0; k < n; k++) {
        REQUIRE(lf_sim_advance_to(R->sim, times[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R->sim, &s, NULL, 0, &np) == LF_SUCCESS);
        REQUIRE(lf_sim_read_thickness(R->sim, R->field) == LF_SUCCESS);
        double f = front(R, v->x_m, v->y_m, axis), want = closed(R, times[k]);
        double err = f / want - 1;
        printf("  t = %7.1f s  front %7.3f m  closed form %7.3f m  error %+6.2f %%  (%u particles, %llu steps",
               times[k], f, want, 100 * err, np, (unsigned long long)s.steps);
        if (integrator == LF_INTEGRATOR_IMPLICIT)
            printf(", %.1f iterations per step, %u retries", s.steps ? (double)s.implicit_iterations / s.steps : 0.0, s.implicit_retries);
        printf(")\n");
        csv_row(times[k], f, want, np, (unsigned long long)s.steps);
        REQUIRE_REL(s.emitted_m3, s.lava_m3 + s.outflow_m3, 1e-4);
        worst = worse(worst, err);
    }
    printf("%s: worst front error %.2f %%\n", name, 100 * worst);
    REQUIRE(worst < tol); /* false for NaN too */
    run_end(R);
}

static double flux_closed(const run *R, double t)
{
    double Q = R->sc.vents[0].rate_m3s;
    return case_huppert_flux_front(CASE_HUPPERT_FLUX_ETA, betap(R), Q, t);
}

static double volume_closed(const run *R, double t)
{
    double V = R->sc.vents[0].volume_m3;
    return case_huppert_volume_front(betap(R), V, t);
}

static double planar_area; /* area per unit width of the half-current */
static double planar_closed(const run *R, double t)
{
    return case_planar_front(betap(R), planar_area, t);
}

static void case_flux(lf_context *ctx, lf_velocity_model m)
{
    run R;
    flat(&R, 100, 100, 1.0);
    case_flux_scene(&R.sc);
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    static const double t[] = { 100, 200, 400, 700, 1000 };
    front_case(&R, "constant flux", t, 5, flux_closed, 0, 0.05);
}

static void case_volume(lf_context *ctx, lf_velocity_model m)
{
    run R;
    flat(&R, 80, 80, 1.0);
    case_volume_scene(&R.sc);
    R.sc.numerics.particle_spacing_m = 0.5;
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    static const double t[] = { 50, 100, 200, 500 };
    front_case(&R, "constant volume", t, 4, volume_closed, 0, 0.05);
}

/* Convergence with spacing: the case at spacings s[0] > s[1] > s[2] on a
 * side x side m terrain of cells min(1 m, s), so that the gridded thickness
 * refines with the particles. At each time the front is the equivalent-area
 * radius of the gridded thickness above h_c = 10 % of the similarity scale
 * H(t), against the closed form's radius above h_c, the peer release's
 * front against the 1D lubrication release (the bench's measures,
 * tools/bench.c); a spacing's error is the RMS over the times. The finest
 * error must be under max_fine, at most half the coarsest, and the
 * least-squares order (slope of log error against log spacing) at least
 * min_order. Its rows stay out of LAVAFLOW_VALIDATION_CSV, whose table is
 * one spacing a case. */
typedef enum { CONV_VOLUME, CONV_FLUX, CONV_IMEX, CONV_THICK } conv_case;

/* The peer case's reference: the 1D lubrication release (tests/cases.h,
 * case_release) from the same column, on cells of 0.025 m at steps of 1e-3
 * of the time (within 0.01 % of its converged front above h_c, as
 * tests/test_ref_release.c measures), its radius above h_c(t) at each time,
 * solved once. */
static double imex_ref_radius(const run *R, const double *times, int nt, int q)
{
    static double r[8];
    static bool done;
    const lf_vent_desc *v = &R->sc.vents[0];
    if (!done) {
        case_release ref;
        double bp = betap(R);
        REQUIRE(nt <= 8 && case_release_init(&ref, bp, v->volume_m3, v->radius_m, 0.5 * R->hm.nx * R->hm.cell_m, 0.025, 1e-3) == 0);
        for (int k = 0; k < nt && k < 8; k++) {
            REQUIRE(case_release_advance(&ref, times[k]) == 0);
            double rN = case_huppert_volume_front(bp, v->volume_m3, times[k]);
            r[k] = case_release_radius_above(&ref, 0.1 * case_huppert_volume_scale(rN, bp, times[k]));
        }
        case_release_free(&ref);
        done = true;
    }
    return r[q];
}

static void converge_case(lf_context *ctx, lf_velocity_model m, conv_case c, const double s[3], int side, const double *times, int nt,
                          double max_fine, double min_order)
{
    static const char *const name[] = { "constant volume", "constant flux", "peer release", "thick column" };
    bool flux = c == CONV_FLUX;
    double err[3];
    for (int k = 0; k < 3; k++) {
        run R;
        double cell = fmin(1.0, s[k]);
        flat(&R, (int)lround(side / cell), (int)lround(side / cell), cell);
        if (flux) {
            case_flux_scene(&R.sc);
            R.sc.vents[0].radius_m = 1.0;
        } else if (c == CONV_IMEX) {
            case_imex_scene(&R.sc);
        } else if (c == CONV_THICK) {
            case_thick_scene(&R.sc);
        } else {
            case_volume_scene(&R.sc);
        }
        R.sc.numerics.particle_spacing_m = s[k];
        R.sc.numerics.integrator = integrator;
        R.sc.numerics.max_particles = 40000;
        REQUIRE(run_start(&R, ctx, m));
        if (!R.sim)
            return;
        const lf_vent_desc *v = &R.sc.vents[0];
        double e2 = 0;
        for (int q = 0; q < nt; q++) {
            double t = times[q], bp = betap(&R);
            REQUIRE(lf_sim_advance_to(R.sim, t) == LF_SUCCESS);
            lf_stats st;
            uint32_t np = 0;
            REQUIRE(lf_sim_read(R.sim, &st, NULL, 0, &np) == LF_SUCCESS);
            REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
            REQUIRE_REL(st.emitted_m3, st.lava_m3 + st.outflow_m3, 1e-4);
            double rN = flux ? case_huppert_flux_front(case_flux_eta(), bp, v->rate_m3s, t) : case_huppert_volume_front(bp, v->volume_m3, t);
            double H = flux ? case_huppert_flux_scale(rN, bp, t) : case_huppert_volume_scale(rN, bp, t), hc = 0.1 * H;
            double want = flux ? case_flux_radius_above(case_flux_eta(), bp, v->rate_m3s, t, hc)
                          : c == CONV_IMEX ? imex_ref_radius(&R, times, nt, q)
                                           : case_volume_radius_above(bp, v->volume_m3, t, hc);
            double got = case_equivalent_radius(&R.hm, R.field, hc), e = got / want - 1;
            printf("  spacing %.2g m  t = %5.0f s  front %7.3f m  closed form %7.3f m  error %+6.2f %%  (%u particles, %llu steps)\n", s[k], t,
                   got, want, 100 * e, np, (unsigned long long)st.steps);
            e2 += e * e;
        }
        err[k] = sqrt(e2 / nt);
        run_end(&R);
    }
    double order = case_observed_order(3, s, err);
    printf("%s: RMS error %.2f %%, %.2f %%, %.2f %% at %g, %g, %g m; %.1fx coarsest to finest; observed order %.2f\n", name[c], 100 * err[0], 100 * err[1], 100 * err[2], s[0], s[1], s[2], err[0] / err[2], order);
    REQUIRE(err[2] < max_fine); /* false for NaN too */
    REQUIRE(err[2] <= 0.5 * err[0]);
    REQUIRE(order >= min_order);
}

/* The bench's constant-volume case (tools/bench.c: 64 m, times 50-500 s)
 * at 2, 1 and 0.5 m: measured (BENCHMARKS.md, "Convergence with spacing")
 * 0.9 % falling to 0.2 % at an order of about 1 explicit, 1.7 % to 0.4 %
 * by 1 m implicit. */
static void converge_volume(lf_context *ctx, lf_velocity_model m)
{
    static const double s[3] = { 2, 1, 0.5 }, t[] = { 50, 100, 200, 350, 500 };
    converge_case(ctx, m, CONV_VOLUME, s, 64, t, 5, 0.005, 0.7);
}

/* The bench's constant-flux case (48 m, a 1 m vent, times 40-400 s) at 2,
 * 1.4 and 1 m: measured 3.5-3.9 % falling to 0.6-0.7 % explicit (order
 * above 2). Implicit, backward Euler's first-order error at the advective
 * step, which shrinks with the kernel, adds to it. */
static void converge_flux(lf_context *ctx, lf_velocity_model m)
{
    static const double s[3] = { 2, 1.4, 1 }, t[] = { 40, 80, 160, 280, 400 };
    bool imp = integrator == LF_INTEGRATOR_IMPLICIT;
    converge_case(ctx, m, CONV_FLUX, s, 48, t, 5, imp ? 0.05 : 0.01, imp ? 0.7 : 1.5);
}

/* The particle spacing of the Bingham cases, the slope and the pond: LAVAFLOW_VALIDATION_SPACING
 * where set (the bench's sweep), else def. */
static double case_spacing(double def)
{
    const char *e = getenv("LAVAFLOW_VALIDATION_SPACING");
    double s = e && *e ? atof(e) : def;
    return s > 0 ? s : def;
}

/* The bench's pond (tests/cases.h: 600 m3 poured into a paraboloid bowl
 * over 60 s, mu = 1e4 Pa s) at 2, 1 and 0.7 m, once it has settled (250,
 * 400, 600 s): the level (the gridded b + h's mean over the inner 70 % of
 * the pool) within 1 % of the depth of the volume's at every time, and flat
 * there: the gridded surface's rms about its mean and the particles' own
 * (b(x_i) + h_i) within POND_RMS_MAX of the depth (docs/METHOD.md §2, "a
 * shore"). Nothing leaves the bowl. LAVAFLOW_VALIDATION_SPACING: that one
 * spacing instead (a measurement; the bounds as at 0.7 m). */
#define POND_RMS_MAX 0.025
static void case_pond(lf_context *ctx, lf_velocity_model m)
{
    static const double t[] = { 250, 400, 600 };
    double s[3] = { 2, 1, 0.7 }, worst = 0, worst_grid = 0, worst_part = 0;
    int ns = 3;
    if (case_spacing(0) > 0)
        s[0] = case_spacing(0), ns = 1;
    for (int k = 0; k < ns; k++) {
        run R;
        double cell = fmin(1.0, s[k]);
        flat(&R, (int)lround(80 / cell), (int)lround(80 / cell), cell);
        case_pond_terrain(&R.hm);
        case_pond_scene(&R.sc);
        R.sc.numerics.particle_spacing_m = s[k];
        R.sc.numerics.integrator = integrator;
        R.sc.numerics.max_particles = 40000;
        REQUIRE(run_start(&R, ctx, m));
        if (!R.sim)
            return;
        const lf_vent_desc *v = &R.sc.vents[0];
        for (int q = 0; q < 3; q++) {
            REQUIRE(lf_sim_advance_to(R.sim, t[q]) == LF_SUCCESS);
            lf_stats st;
            uint32_t np = 0;
            REQUIRE(lf_sim_read(R.sim, &st, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
            REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
            REQUIRE_REL(st.emitted_m3, st.lava_m3, 1e-4);
            REQUIRE(st.outflow_m3 == 0);
            double spread, e = case_pond_level_error(&R.hm, R.field, v->x_m, v->y_m, st.emitted_m3, &spread);
            double rg = case_pond_grid_rms(&R.hm, R.field, v->x_m, v->y_m, st.emitted_m3);
            double rq = case_pond_particle_rms(R.p, np, v->x_m, v->y_m, st.emitted_m3);
            printf("  spacing %.2g m  t = %5.0f s  level error %+6.2f %%  rms %.2f %% (grid), %.2f %% (particles)  range %.1f %% of the depth"
                   "  largest speed %.2e m/s  (%u particles, %llu steps)\n",
                   s[k], t[q], 100 * e, 100 * rg, 100 * rq, 100 * spread, st.max_speed_ms, np, (unsigned long long)st.steps);
            worst = worse(worst, e), worst_grid = worse(worst_grid, rg), worst_part = worse(worst_part, rq);
        }
        run_end(&R);
    }
    printf("pond: worst level error %.2f %%, worst rms %.2f %% (grid), %.2f %% (particles) of the depth\n", 100 * worst, 100 * worst_grid,
           100 * worst_part);
    REQUIRE(worst <= 0.01); /* false for NaN too */
    REQUIRE(worst_grid <= POND_RMS_MAX);
    REQUIRE(worst_part <= POND_RMS_MAX);
}

/* The bench's peer case (tests/cases.h: 1e4 m3 from a column 20 m in radius,
 * mu = 1e4 Pa s; 160 m, times 60-1000 s) at 2, 1.4 and 1 m, its front above
 * 10 % of H(t) against the 1D lubrication release from the same column:
 * measured 0.65 %, 0.40 %, 0.17 % explicit (order 2.0), 0.65 %, 0.37 %,
 * 0.24 % implicit (order 1.5; BENCHMARKS.md, "Convergence with spacing"). */
static void converge_imex(lf_context *ctx, lf_velocity_model m)
{
    static const double s[3] = { 2, 1.4, 1 }, t[] = { 60, 120, 250, 500, 1000 };
    bool imp = integrator == LF_INTEGRATOR_IMPLICIT;
    converge_case(ctx, m, CONV_IMEX, s, 160, t, 5, 0.004, imp ? 0.9 : 1.2);
}

/* The bench's thick column (tests/cases.h: 8 m deep, 8 m in radius, mu =
 * 1000 Pa s; 96 m, times 20-200 s) at 2, 1 and 0.5 m against Huppert's
 * constant-volume front (within 0.011 % of the 1D release there): measured
 * 1.16 %, 0.18 %, 0.20 % local explicit (order 1.3; at 0.7 m 0.40 %: below
 * 1 m it stays at 0.2-0.5 %), 2.12 %, 0.47 %, 0.14 % green implicit (order
 * 2.0). */
static void converge_thick(lf_context *ctx, lf_velocity_model m)
{
    static const double s[3] = { 2, 1, 0.5 }, t[] = { 20, 40, 80, 140, 200 };
    converge_case(ctx, m, CONV_THICK, s, 96, t, 5, 0.004, 1.0);
}

/* The bench's finite sheet (tests/cases.h: a disc 22 m in radius, 2 m deep,
 * on a 6 degree plane, mu = 1e4 Pa s; times 1, 2, 5 s) at 2, 1.4 and 1 m:
 * the particles' mean velocity within 14 m of their centroid over the
 * law's at their h, against the same ratio of the lubrication PDE from the
 * same disc (case_sheet_reference, on 0.5 m cells: within 0.03 % of 0.25 m
 * ones). Measured 1.01 %, 0.35 %, 0.28 % explicit (order 1.85); implicit
 * does not converge (1.6-2.8 %), so this runs explicit. */
static void converge_sheet(lf_context *ctx, lf_velocity_model m)
{
    static const double s[3] = { 2, 1.4, 1 }, t[3] = { 1, 2, 5 };
    double ratio[3], err[3];
    REQUIRE(case_sheet_reference(2700, 1e4, CASE_SHEET_THETA, CASE_SHEET_H0, CASE_SHEET_R0, CASE_SHEET_R_IN, 0.5, 3, t, ratio) == 0);
    for (int k = 0; k < 3; k++) {
        run R;
        double cell = fmin(1.0, s[k]);
        flat(&R, (int)lround(100 / cell), (int)lround(100 / cell), cell);
        case_sheet_terrain(&R.hm);
        case_sheet_scene(&R.sc);
        R.sc.numerics.particle_spacing_m = s[k];
        R.sc.numerics.integrator = integrator;
        R.sc.numerics.max_particles = 40000;
        REQUIRE(R.sc.lava.density_kgm3 == 2700); /* the reference's */
        REQUIRE(run_start(&R, ctx, m));
        if (!R.sim)
            return;
        double e2 = 0;
        for (int q = 0; q < 3; q++) {
            lf_stats st;
            uint32_t np = 0;
            REQUIRE(lf_sim_advance_to(R.sim, t[q]) == LF_SUCCESS);
            REQUIRE(lf_sim_read(R.sim, &st, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
            double got = case_sheet_ratio(R.p, np, R.sc.lava.density_kgm3, R.sc.lava.viscosity_pas), e = got / ratio[q] - 1;
            printf("  spacing %.2g m  t = %g s  velocity over the law %.4f  reference %.4f  error %+6.2f %%  (%u particles, %llu steps)\n", s[k],
                   t[q], got, ratio[q], 100 * e, np, (unsigned long long)st.steps);
            e2 += e * e;
        }
        err[k] = sqrt(e2 / 3);
        run_end(&R);
    }
    double order = case_observed_order(3, s, err);
    printf("sheet: RMS error %.2f %%, %.2f %%, %.2f %% at 2, 1.4, 1 m; %.1fx coarsest to finest; observed order %.2f\n", 100 * err[0],
           100 * err[1], 100 * err[2], err[0] / err[2], order);
    REQUIRE(err[2] < 0.005); /* false for NaN too */
    REQUIRE(err[2] <= 0.5 * err[0]);
    REQUIRE(order >= 1.5);
}

/* A straight channel along x, 10 m wide, with walls rising 3 m per metre. */
static void case_planar(lf_context *ctx, lf_velocity_model m)
{
    run R;
    flat(&R, 160, 24, 1.0);
    double w = 10, yc = 12;
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++) {
            double d = fabs((j + 0.5) - yc) - w / 2;
            R.hm.z[j * R.hm.nx + i] = d > 0 ? (float)(3 * d) : 0;
        }
    R.sc.vents[0] = (lf_vent_desc){ .x_m = 80, .y_m = yc, .radius_m = 4.5, .volume_m3 = 300, .stop_s = INFINITY, .temperature_k = 1420 };
    planar_area = 300 / (2 * w);
    R.sc.numerics.particle_spacing_m = 0.5;
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    static const double t[] = { 100, 200, 500, 1000 };
    front_case(&R, "planar constant volume", t, 4, planar_closed, 1, 0.06);
}

/* A wide sheet on a 6 degree plane: interior particles move at
 * rho g h^2 sin(theta) / (3 mu), evaluated at each particle's own h. */
static void case_sheet(lf_context *ctx, lf_velocity_model m)
{
    run R;
    flat(&R, 120, 120, 1.0);
    double slope = 6 * M_PI / 180;
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++)
            R.hm.z[j * R.hm.nx + i] = (float)(tan(slope) * (120 - (i + 0.5)));
    R.sc.vents[0] = (lf_vent_desc){ .x_m = 40, .y_m = 60, .radius_m = 25, .volume_m3 = M_PI * 625 * 2.0, .stop_s = INFINITY, .temperature_k = 1420 };
    R.sc.lava.viscosity_pas = 1e4;
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    static const double t[] = { 1, 2, 5 };
    double worst = 0;
    for (int k = 0; k < 3; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
        uint32_t np = 0;
        lf_stats st = { 0 };
        REQUIRE(lf_sim_read(R.sim, &st, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
        double cx = 0, cy = 0;
        for (uint32_t i = 0; i < np; i++) {
            cx += R.p[i].x_m / np;
            cy += R.p[i].y_m / np;
        }
        double ratio = 0, vy = 0;
        int n = 0;
        for (uint32_t i = 0; i < np; i++) {
            const lf_particle *p = &R.p[i];
            if (hypot(p->x_m - cx, p->y_m - cy) > 8)
                continue;
            double want = case_sheet_speed(R.sc.lava.density_kgm3, R.sc.lava.viscosity_pas, p->thickness_m, sin(slope));
            ratio += p->u_ms;
            vy += want;
            n++;
        }
        ratio /= vy;
        printf("  t = %5.1f s  interior mean u / closed form = %.4f (%d particles)\n", t[k], ratio, n);
        csv_row(t[k], ratio, 1, (uint32_t)n, (unsigned long long)st.steps);
        REQUIRE(n > 50);
        REQUIRE(isfinite(ratio));
        worst = worse(worst, ratio - 1);
    }
    printf("slope sheet: worst velocity error %.2f %%\n", 100 * worst);
    REQUIRE(worst < 0.05); /* false for NaN too */
    run_end(&R);
}

/* A point source on a 5 degree plane against the finite-volume lubrication
 * reference of tests/ref_film.c (the local law's equation, solved on a grid
 * of its own): the downslope length from the vent and the cross-slope width
 * of the region where h > SLOPE_THR, each within 3 %. The lava's extent is
 * read from the gridded thickness (0.25 m texels, point values at their
 * centres: each edge is half a texel beyond the last texel above the
 * threshold); the reference's inside its last cell (ref_film_extent). */
#define SLOPE_THR 0.02
/* Printed by the slope case, to tell where its error comes from: the mean
 * outward thickness gradient over three bands of the flow (0: the nose, the
 * last 3 m within 3 m of the axis; 1: the flanks' outer 1.5 m, between 3 m
 * below the vent and 8 m above the nose; 2: the interior, 4 m inside the
 * flanks), of the particles (the spiky summation sum_j V_j gradW_ij that the
 * solver uses; the same with the kernel-gradient correction L_i^-1,
 * L_i = sum_j A_j (x_j - x_i) (x) gradW_ij, Bonet & Lok 1999; the corrected
 * difference form L_i^-1 sum_j A_j (h_j - h_i) gradW_ij) and of the
 * reference's cells (centred differences), each band placed by that flow's
 * own extent. */
static int slope_band(double x, double y, double xv, double yv, double x_hi, double half_w)
{
    double d = fabs(y - yv);
    if (x > x_hi - 3 && d < 3)
        return 0;
    if (d > half_w - 1.5 && x > xv + 3 && x < x_hi - 8)
        return 1;
    if (d < half_w - 4 && x > xv + 5 && x < x_hi - 5)
        return 2;
    return -1;
}

static void slope_gradients(const lf_particle *p, uint32_t n, const ref_film *f, double xv, double yv)
{
    double ph[2] = { -INFINITY, 0 }, plo = INFINITY;
    for (uint32_t i = 0; i < n; i++)
        ph[0] = fmax(ph[0], p[i].x_m), ph[1] = fmax(ph[1], p[i].y_m), plo = fmin(plo, p[i].y_m);
    double sum[3][4] = { { 0 } };
    int cnt[3] = { 0 }, cells[3] = { 0 };
    for (uint32_t i = 0; i < n; i++) {
        int b = slope_band(p[i].x_m, p[i].y_m, xv, yv, ph[0], 0.5 * (ph[1] - plo));
        if (b < 0)
            continue;
        double g[2] = { 0, 0 }, e[2] = { 0, 0 }, L[3] = { 0, 0, 0 };
        for (uint32_t j = 0; j < n; j++) {
            double dx = p[i].x_m - p[j].x_m, dy = p[i].y_m - p[j].y_m, r = hypot(dx, dy);
            double l = 0.5 * (p[i].kernel_m + p[j].kernel_m);
            if (j == i || r >= l || r == 0)
                continue;
            double k = -30 / (M_PI * pow(l, 5)) * (l - r) * (l - r) / r; /* spiky dW/dr / r: gradW_ij = k (x_i - x_j) */
            double A = p[j].volume_m3 / p[j].thickness_m;
            g[0] += p[j].volume_m3 * k * dx, g[1] += p[j].volume_m3 * k * dy;
            e[0] += A * (p[j].thickness_m - p[i].thickness_m) * k * dx, e[1] += A * (p[j].thickness_m - p[i].thickness_m) * k * dy;
            L[0] -= A * k * dx * dx, L[1] -= A * k * dx * dy, L[2] -= A * k * dy * dy;
        }
        double det = L[0] * L[2] - L[1] * L[1];
        double c[2] = { g[0], g[1] }, d[2] = { e[0], e[1] };
        if (det >= 0.1) { /* else the plain sums */
            c[0] = (L[2] * g[0] - L[1] * g[1]) / det, c[1] = (L[0] * g[1] - L[1] * g[0]) / det;
            d[0] = (L[2] * e[0] - L[1] * e[1]) / det, d[1] = (L[0] * e[1] - L[1] * e[0]) / det;
        }
        int ax = b == 0 ? 0 : 1;
        double sg = b == 0 || p[i].y_m > yv ? 1 : -1;
        sum[b][0] += sg * g[ax], sum[b][1] += sg * c[ax], sum[b][3] += sg * d[ax];
        cnt[b]++;
    }
    double xl, xh, yl, yh, dx = f->d.dx;
    ref_film_extent(f, SLOPE_THR, &xl, &xh, &yl, &yh);
    for (int j = 1; j + 1 < f->d.ny; j++)
        for (int i = 1; i + 1 < f->d.nx; i++) {
            const double *h = f->h + (size_t)j * f->d.nx + i;
            double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
            int b = *h > SLOPE_THR ? slope_band(x, y, xv, yv, xh, 0.5 * (yh - yl)) : -1;
            if (b >= 0) {
                sum[b][2] += b == 0 ? (h[1] - h[-1]) / (2 * dx) : (y > yv ? 1 : -1) * (h[f->d.nx] - h[-f->d.nx]) / (2 * dx);
                cells[b]++;
            }
        }
    static const char *const band[3] = { "nose", "flanks", "interior" };
    printf("             outward dh/dn, band means (particles, cells): ");
    for (int b = 0; b < 3; b++)
        printf("%s%s %+.3f, corrected %+.3f, corrected difference %+.3f, reference %+.3f (%d, %d)", b ? "; " : "", band[b],
               sum[b][0] / cnt[b], sum[b][1] / cnt[b], sum[b][3] / cnt[b], sum[b][2] / cells[b], cnt[b], cells[b]);
    printf("\n");
}

/* Printed by the slope case: the rms downslope and cross-slope distance from
 * the vent of the volume, sum V (x - xv)^2 / sum V over the particles and
 * the integral of h (x - xv)^2 over the reference's cells, which no edge or
 * threshold definition moves; and the particles' own extents. Returns the
 * downslope one's relative error. */
static double slope_moments(const lf_particle *p, uint32_t n, const ref_film *f, double xv, double yv)
{
    double pm[3] = { 0 }, rm[3] = { 0 }, dx = f->d.dx, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (uint32_t i = 0; i < n; i++) {
        double x = p[i].x_m - xv, y = p[i].y_m - yv;
        pm[0] += p[i].volume_m3, pm[1] += p[i].volume_m3 * x * x, pm[2] += p[i].volume_m3 * y * y;
        x1 = fmax(x1, x), y0 = fmin(y0, y), y1 = fmax(y1, y);
    }
    for (int j = 0; j < f->d.ny; j++)
        for (int i = 0; i < f->d.nx; i++) {
            double v = f->h[(size_t)j * f->d.nx + i] * dx * dx, x = (i + 0.5) * dx - xv, y = (j + 0.5) * dx - yv;
            rm[0] += v, rm[1] += v * x * x, rm[2] += v * y * y;
        }
    double a = sqrt(pm[1] / pm[0]), b = sqrt(rm[1] / rm[0]), c = sqrt(pm[2] / pm[0]), d = sqrt(rm[2] / rm[0]);
    printf("             rms distance of the volume: downslope %.3f m, reference %.3f m (%+.2f %%); cross-slope %.3f m, "
           "reference %.3f m (%+.2f %%); particles' extent: length %.3f m, width %.3f m\n",
           a, b, 100 * (a / b - 1), c, d, 100 * (c / d - 1), x1, y1 - y0);
    return a / b - 1;
}

static void case_slope(lf_context *ctx, lf_velocity_model m)
{
    const double W = 100, H = 80, cell = 0.25, deg = 5, xv = 30, yv = 40, rv = 3, Q = 1, mu = 1000, dx_ref = 0.25;
    run R;
    flat(&R, (int)(W / cell), (int)(H / cell), cell);
    double tn = tan(deg * M_PI / 180);
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++)
            R.hm.z[j * R.hm.nx + i] = (float)(tn * (W - (i + 0.5) * cell));
    R.sc.vents[0] = (lf_vent_desc){ .x_m = xv, .y_m = yv, .radius_m = rv, .rate_m3s = Q, .stop_s = INFINITY, .temperature_k = 1420 };
    R.sc.lava.viscosity_pas = mu;
    R.sc.numerics.particle_spacing_m = case_spacing(0.5);
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    ref_film f;
    REQUIRE(ref_film_init(&f, &(ref_film_desc){ .nx = (int)(W / dx_ref), .ny = (int)(H / dx_ref), .dx = dx_ref, .tan_slope = tn,
                                                 .beta = betap(&R), .q = Q, .xs = xv, .ys = yv, .rs = rv, .cfl = 0.9 }) == 0);
    static const double t[] = { 150, 300 };
    double worst = 0, worst_rms = 0;
    for (int k = 0; k < 2; k++) {
        REQUIRE(ref_film_advance(&f, t[k]) == 0); /* the reference stays inside its domain */
        double xl, xh, yl, yh;
        ref_film_extent(&f, SLOPE_THR, &xl, &xh, &yl, &yh);
        double Lr = xh - xv, Wr = yh - yl;
        REQUIRE_REL(ref_film_volume(&f), Q * t[k], 1e-12);

        REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
        REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
        /* [0]: h > SLOPE_THR, [1]: any lava (printed only) */
        double x1[2] = { -INFINITY, -INFINITY }, y0[2] = { INFINITY, INFINITY }, y1[2] = { -INFINITY, -INFINITY };
        for (int j = 0; j < R.hm.ny; j++)
            for (int i = 0; i < R.hm.nx; i++)
                for (int a = 0; a < 2; a++)
                    if (R.field[j * R.hm.nx + i] > (a ? 0 : SLOPE_THR)) {
                        double x = (i + 0.5) * cell, y = (j + 0.5) * cell;
                        x1[a] = fmax(x1[a], x), y0[a] = fmin(y0[a], y), y1[a] = fmax(y1[a], y);
                    }
        double L = x1[0] + cell / 2 - xv, Wd = y1[0] - y0[0] + cell;
        double eL = L / Lr - 1, eW = Wd / Wr - 1;
        printf("  t = %5.0f s  length %7.3f m  reference %7.3f m  error %+6.2f %%   width %7.3f m  reference %7.3f m  error %+6.2f %%"
               "  (%u particles, %llu steps",
               t[k], L, Lr, 100 * eL, Wd, Wr, 100 * eW, np, (unsigned long long)s.steps);
        if (integrator == LF_INTEGRATOR_IMPLICIT)
            printf(", %.1f iterations per step, %u retries", s.steps ? (double)s.implicit_iterations / s.steps : 0.0, s.implicit_retries);
        printf("; reference %llu steps)\n", (unsigned long long)f.steps);
        printf("             any lava: length %7.3f m, width %7.3f m\n", x1[1] + cell / 2 - xv, y1[1] - y0[1] + cell);
        worst_rms = worse(worst_rms, slope_moments(R.p, np, &f, xv, yv));
        slope_gradients(R.p, np, &f, xv, yv);
        csv_case = "slope_length";
        csv_row(t[k], L, Lr, np, (unsigned long long)s.steps);
        csv_case = "slope_width";
        csv_row(t[k], Wd, Wr, np, (unsigned long long)s.steps);
        csv_case = "slope";
        REQUIRE_REL(s.emitted_m3, s.lava_m3 + s.outflow_m3, 1e-4);
        REQUIRE(s.outflow_m3 == 0);
        worst = worse(worse(worst, eL), eW);
    }
    printf("slope point source: worst length or width error %.2f %%, worst rms downslope distance error %.2f %%\n", 100 * worst,
           100 * worst_rms);
    REQUIRE(worst < 0.03); /* false for NaN too */
    /* The volume's rms downslope distance, which no texel or threshold
     * quantises: explicit within 1 % (a vent whose births drifted 0.4 m
     * upslope lagged -2.3 %, docs/BENCHMARKS.md "Validation"); implicit
     * within 2.5 %, its own time error at its steps being about +1-1.7 %. */
    REQUIRE(worst_rms < (integrator == LF_INTEGRATOR_IMPLICIT ? 0.025 : 0.01));
    ref_film_free(&f);
    run_end(&R);
}

/* A 5 m column of radius 6 m collapsing at a fixed dt of 100x the explicit
 * diffusive bound cfl l^2 / D (D = rho g h^3 / 3 mu at the column's
 * thickness): the steps are taken at that dt (a solve that does not converge
 * at the sharp edge at the start is redone at half of it), the largest
 * thickness never rises, and the volume stays. The implicit integrator's
 * case (the explicit one cannot take such a step). */
static void case_column(lf_context *ctx, lf_velocity_model m)
{
    run R;
    flat(&R, 60, 60, 1.0);
    double H = 5, r0 = 6;
    R.sc.vents[0].radius_m = r0;
    R.sc.vents[0].volume_m3 = M_PI * r0 * r0 * H;
    R.sc.numerics.particle_spacing_m = 0.5;
    R.sc.lava.viscosity_pas = 1e4;
    double l = R.sc.numerics.kernel_radius_factor * R.sc.numerics.particle_spacing_m;
    double D = R.sc.lava.density_kgm3 * 9.81 * H * H * H / (3 * R.sc.lava.viscosity_pas);
    double bound = R.sc.numerics.cfl * l * l / D, dt = 100 * bound;
    R.sc.numerics.fixed_dt_s = dt;
    R.sc.numerics.implicit_max_iterations = LF_MAX_IMPLICIT_ITERATIONS; /* the column's sharp edge, at the start */
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    lf_stats s;
    REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, NULL) == LF_SUCCESS);
    double h0 = s.max_thickness_m, hprev = h0, rise = 0, vol0 = s.lava_m3;
    for (int k = 1; k <= 8; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, 5 * k * dt) == LF_SUCCESS);
        REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, NULL) == LF_SUCCESS);
        rise = isnan(s.max_thickness_m) ? NAN : fmax(rise, s.max_thickness_m - hprev);
        hprev = s.max_thickness_m;
    }
    printf("column: H %.1f m, diffusive bound %.3g s, dt %.3g s: %llu steps to %.2f s, %u refused, %.1f iterations per step, "
           "max h %.3f -> %.3f m, largest rise %.2e m, volume %.6g -> %.6g m3\n",
           H, bound, dt, (unsigned long long)s.steps, s.t_s, s.implicit_retries,
           s.steps ? (double)s.implicit_iterations / s.steps : 0.0, h0, s.max_thickness_m, rise, vol0, s.lava_m3);
    /* at 100x the bound but for the few solves that do not converge at the
     * column's sharp edge: each is redone at half the step, and the next
     * sample is then reached in up to three more, shorter steps */
    REQUIRE(s.implicit_retries <= 3 && s.steps <= 40 + 4 * s.implicit_retries);
    REQUIRE(rise <= 1e-4 * h0);                         /* false for NaN */
    REQUIRE(s.max_thickness_m < h0);
    REQUIRE_REL(s.lava_m3, vol0, 1e-6);
    run_end(&R);
}

/* A pool: 600 m3 released into a paraboloid bowl (radius 30 m, depth 10 m,
 * b = D (r / R)^2 - D), then 300 m3 more poured into it through a vent at
 * the bottom over 100 s, settling to 400 s at mu = 1000 Pa s. The surface
 * must come to the level the volume implies, V = pi R^2 H^2 / (2 D), be flat
 * over the pool, conserve the volume, and take a bounded number of steps. */
static void case_bowl(lf_context *ctx, lf_velocity_model m)
{
    const double Rb = 30, Db = 10, V0 = 600, Q = 3, t_pour = 100, t_end = 400;
    run R;
    flat(&R, 80, 80, 1.0);
    double xc = 40, yc = 40;
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++) {
            double r = hypot(i + 0.5 - xc, j + 0.5 - yc);
            R.hm.z[j * R.hm.nx + i] = (float)(r < Rb ? Db * (r / Rb) * (r / Rb) - Db : 0);
        }
    R.sc.n_vents = 2;
    R.sc.vents[0] = (lf_vent_desc){ .x_m = xc, .y_m = yc, .radius_m = 8, .volume_m3 = V0, .stop_s = INFINITY, .temperature_k = 1420 };
    R.sc.vents[1] = (lf_vent_desc){ .x_m = xc, .y_m = yc, .radius_m = 3, .rate_m3s = Q, .stop_s = t_pour, .temperature_k = 1420 };
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    REQUIRE(lf_sim_advance_to(R.sim, t_end) == LF_SUCCESS);
    lf_stats s;
    uint32_t n = 0;
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &n) == LF_SUCCESS);
    REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
    /* the volume in: the release and the poured particles (whole ones: the fraction is carried) */
    double V = s.emitted_m3, H = sqrt(2 * V * Db / (M_PI * Rb * Rb)), rp = Rb * sqrt(H / Db), level = H - Db;
    /* the surface b + h over the inner 70 % of the pool's radius: its mean,
     * its rms about the mean, the mean of the inner half (r < 0.35 rp) less
     * that of the ring around it (a dome or a dish), and its range */
    double lo = INFINITY, hi = -INFINITY, sum = 0, sum2 = 0, in_sum = 0;
    int cells = 0, in_cells = 0;
    for (int j = 0; j < R.hm.ny; j++)
        for (int i = 0; i < R.hm.nx; i++) {
            double r = hypot(i + 0.5 - xc, j + 0.5 - yc);
            if (r > 0.7 * rp)
                continue;
            double S = R.hm.z[j * R.hm.nx + i] + R.field[j * R.hm.nx + i];
            lo = fmin(lo, S), hi = fmax(hi, S), sum += S, sum2 += S * S, cells++;
            if (r < 0.35 * rp)
                in_sum += S, in_cells++;
        }
    double mean = sum / cells, rms = sqrt(fmax(sum2 / cells - mean * mean, 0));
    double dome = in_sum / in_cells - (sum - in_sum) / (cells - in_cells);
    printf("bowl: %.0f m3, level %.3f m (volume-implied %.3f m, depth %.3f m): mean %+.1f %% of the depth, rms %.3f m (%.1f %%), "
           "inner less outer %+.3f m (%+.1f %%), range %.3f m (%.1f %%), %llu steps, %u refused, volume %.6g of %.6g m3\n",
           V, mean, level, H, 100 * (mean - level) / H, rms, 100 * rms / H, dome, 100 * dome / H, hi - lo, 100 * (hi - lo) / H,
           (unsigned long long)s.steps, s.implicit_retries, s.lava_m3, s.emitted_m3);
    if (csv)
        csv_row(t_end, mean + Db, H, n, (unsigned long long)s.steps); /* the pool's depth (mean surface over the floor) against the implied one */
    REQUIRE(fabs(mean - level) <= 0.05 * H); /* the level the volume implies */
    /* flat: the cell-to-cell scatter is the particles' discreteness (they
     * are about a cell apart, on a bed sloping up to 0.23 there), so the
     * shape is bounded by its rms and its dome, not by one cell's extreme;
     * the rms is that scatter's, 1.6-2.2 % of the depth here from one build
     * to the next (the kernel factor sets it, docs/METHOD.md §2), so 2.5 %
     * as for the pond */
    REQUIRE(rms <= 0.025 * H);
    REQUIRE(fabs(dome) <= 0.05 * H);
    /* bounded (docs/BENCHMARKS.md: an explicit 2000 m3 fill at 10 m3/s took 38,821 steps for its first 100 s) */
    REQUIRE(s.steps <= 500 && s.implicit_retries <= s.steps / 2);
    REQUIRE_REL(s.lava_m3, s.emitted_m3, 1e-4); /* nothing lost */
    double v0 = R.sc.numerics.particle_spacing_m * R.sc.numerics.particle_spacing_m * R.sc.numerics.particle_height_m;
    REQUIRE(fabs(s.emitted_m3 - (V0 + Q * t_pour)) <= v0 * (1 + 1e-4)); /* all poured, to one particle */
    run_end(&R);
}

/* A Bingham pile: a column 4 m in radius, tall enough that it yields
 * throughout, slumps on a flat bed to the plastic rest shape
 * h^2 = 2 H (R - r), H = tau_y / (rho g) (tests/cases.h). The volume is
 * that of the rest shape with R = 10 m, H = 0.25 m. Measured from the
 * particles: the rms radius of the volume, sum V r^2 / sum V, which no edge
 * or threshold definition moves; the centre thickness from the gridded
 * thickness, the mean over the texels within 0.5 m of the centre, against
 * the closed form's mean over the same texels. With `implicit` (local and
 * green) it runs in seconds; explicit takes some 10^5 steps. */
static void pile_run(lf_context *ctx, lf_velocity_model m, double spacing, double *rms_err, double *centre_err)
{
    const double Hy = 0.25, Rw = 10, r0 = 4, cell = 0.25;
    run R;
    flat(&R, (int)(40 / cell), (int)(40 / cell), cell);
    double xc = 20, yc = 20;
    double V = 8 * M_PI / 15 * sqrt(2 * Hy) * pow(Rw, 2.5);
    R.sc.vents[0] = (lf_vent_desc){ .x_m = xc, .y_m = yc, .radius_m = r0, .volume_m3 = V, .stop_s = INFINITY, .temperature_k = 1420 };
    R.sc.lava.viscosity_pas = 1000;
    R.sc.lava.yield_strength_pa = Hy * R.sc.lava.density_kgm3 * 9.81;
    R.sc.numerics.particle_spacing_m = spacing;
    R.sc.numerics.integrator = integrator;
    REQUIRE(run_start(&R, ctx, m));
    double H = case_bingham_scale(R.sc.lava.yield_strength_pa, R.sc.lava.density_kgm3);
    double Rr = case_bingham_pile_radius(H, V), want_rms = case_bingham_pile_rms(Rr), want_c = NAN;
    printf("pile: %.1f m3, H %.3f m, spacing %g m: rest radius %.3f m, rms radius %.3f m, apex %.3f m\n", V, H,
           R.sc.numerics.particle_spacing_m, Rr, want_rms, case_bingham_pile_centre(H, Rr));
    static const double t[] = { 20, 50, 100, 200, 400, 800 };
    double e_rms = NAN, e_c = NAN;
    for (int k = 0; k < 6; k++) {
        REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
        REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
        double sv = 0, sr2 = 0, hp = 0;
        for (uint32_t i = 0; i < np; i++) {
            double dx = R.p[i].x_m - xc, dy = R.p[i].y_m - yc;
            sv += R.p[i].volume_m3, sr2 += R.p[i].volume_m3 * (dx * dx + dy * dy);
            hp = fmax(hp, R.p[i].thickness_m);
        }
        double hc = 0;
        int nc = 0;
        want_c = 0;
        for (int j = 0; j < R.hm.ny; j++)
            for (int i = 0; i < R.hm.nx; i++) {
                double r = hypot((i + 0.5) * cell - xc, (j + 0.5) * cell - yc);
                if (r < 0.5)
                    hc += R.field[j * R.hm.nx + i], want_c += case_bingham_pile_centre(H, Rr - r), nc++;
            }
        hc /= nc, want_c /= nc;
        double rms = sqrt(sr2 / sv);
        e_rms = rms / want_rms - 1, e_c = hc / want_c - 1;
        printf("  t = %5.0f s  rms radius %.3f m (%+.2f %%)  centre %.3f m (closed form %.3f m, %+.2f %%)  max particle h %.3f m  front %.3f m  max speed %.3g m/s"
               "  (%u particles, %llu steps)\n",
               t[k], rms, 100 * e_rms, hc, want_c, 100 * e_c, hp, front(&R, xc, yc, 0), s.max_speed_ms, np, (unsigned long long)s.steps);
        REQUIRE_REL(s.lava_m3, V, 1e-4);
    }
    csv_case = "pile_rms";
    csv_row(t[5], (1 + e_rms) * want_rms, want_rms, 0, 0);
    csv_case = "pile_centre";
    csv_row(t[5], (1 + e_c) * want_c, want_c, 0, 0);
    csv_case = "pile";
    printf("pile: rms radius error %+.2f %%, centre thickness error %+.2f %%\n", 100 * e_rms, 100 * e_c);
    *rms_err = e_rms, *centre_err = e_c;
    run_end(&R);
}

/* The pile at 0.5 m (or LAVAFLOW_VALIDATION_SPACING): rms radius within 1 %,
 * centre thickness within 3 %. */
static void case_pile(lf_context *ctx, lf_velocity_model m)
{
    double e_rms, e_c;
    pile_run(ctx, m, case_spacing(0.5), &e_rms, &e_c);
    REQUIRE(fabs(e_rms) < 0.01); /* false for NaN too */
    REQUIRE(fabs(e_c) < 0.03);
}

/* The pile at 1, 0.5 and 0.25 m: both errors smaller at 0.25 m than at
 * 1 m by at least 2x, and within 1 % and 3 % there. */
static void case_pile_converge(lf_context *ctx, lf_velocity_model m)
{
    static const double sp[3] = { 1, 0.5, 0.25 };
    double e_rms[3], e_c[3];
    for (int k = 0; k < 3; k++)
        pile_run(ctx, m, sp[k], &e_rms[k], &e_c[k]);
    printf("pile convergence: rms radius %+.2f, %+.2f, %+.2f %%; centre %+.2f, %+.2f, %+.2f %% at 1, 0.5, 0.25 m\n",
           100 * e_rms[0], 100 * e_rms[1], 100 * e_rms[2], 100 * e_c[0], 100 * e_c[1], 100 * e_c[2]);
    REQUIRE(fabs(e_rms[2]) <= 0.5 * fabs(e_rms[0]) && fabs(e_rms[2]) < 0.01);
    REQUIRE(fabs(e_c[2]) <= 0.5 * fabs(e_c[0]) && fabs(e_c[2]) < 0.03);
}

/* The planar Bingham dam break: a block H0 = 2 m high, 2 L0 long in x and
 * 24 m wide in y, seeded from an initial thickness grid
 * (lf_sim_desc.initial_thickness), slumps on a flat bed to rest at
 * L = L0 + H0^2 / (6 H) (a plateau stays, L0 = 8 m) or
 * (3 H0 L0 / (2 sqrt(2 H)))^(2/3) (none, L0 = 3 m), H = 0.25 m
 * (tests/cases.h). Measured over the middle 12 m in y, away from the
 * block's ends: the rms distance from the centre line of the volume,
 * sqrt(sum V x^2 / sum V), against the rest profile's, and the front, the
 * farthest texel with lava there (printed). The volume seeded is the grid's. */
static void case_dam(lf_context *ctx, lf_velocity_model m)
{
    const double Hy = 0.25, H0 = 2, Wy = 24, cell = case_spacing(0.25), L0s[2] = { 8, 3 };
    double worst = 0;
    for (int b = 0; b < 2; b++) {
        double L0 = L0s[b];
        run R;
        flat(&R, (int)(48 / cell), (int)((Wy + 16) / cell), cell);
        double xc = 24, yc = (Wy + 16) / 2;
        R.sc.n_vents = 0;
        R.sc.lava.viscosity_pas = 1000;
        R.sc.lava.yield_strength_pa = Hy * R.sc.lava.density_kgm3 * 9.81;
        R.sc.numerics.particle_spacing_m = cell;
        R.sc.numerics.integrator = integrator;
        R.sc.numerics.velocity_model = m;
        lf_heightmap h0 = { .nx = R.hm.nx, .ny = R.hm.ny, .cell_m = cell };
        h0.z = calloc((size_t)h0.nx * h0.ny, sizeof(float));
        double V = 0;
        for (int j = 0; j < h0.ny; j++)
            for (int i = 0; i < h0.nx; i++) {
                double x = (i + 0.5) * cell - xc, y = (j + 0.5) * cell - yc;
                bool in = fabs(x) < L0 && fabs(y) < Wy / 2;
                h0.z[(size_t)j * h0.nx + i] = in ? (float)H0 : (j % 3 ? 0.0f : NAN); /* NODATA: no lava */
                V += in ? H0 * cell * cell : 0;
            }
        R.ctx = ctx;
        R.field = malloc(sizeof(float) * R.hm.nx * R.hm.ny);
        R.p = malloc(sizeof(lf_particle) * R.sc.numerics.max_particles);
        REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){ .scene = &R.sc, .terrain = &R.hm, .initial_thickness = &h0 }, &R.sim) ==
                LF_SUCCESS);
        free(h0.z);
        if (!R.sim) {
            run_end(&R);
            return;
        }
        double H = case_bingham_scale(R.sc.lava.yield_strength_pa, R.sc.lava.density_kgm3);
        double L = case_bingham_dam_length(H, H0, L0), m0 = 0, m2 = 0;
        for (int k = 0; k < 200000; k++) {
            double x = (k + 0.5) * L / 200000, hh = case_bingham_dam_profile(H, H0, L, x);
            m0 += hh, m2 += hh * x * x;
        }
        double want = sqrt(m2 / m0);
        printf("dam break: block %g m high, %g m long: rest length %.3f m (%s), rms distance %.3f m\n", H0, 2 * L0, L,
               H0 * H0 <= 3 * H * L0 ? "a plateau stays" : "no plateau", want);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE_REL(s.lava_m3, V, 1e-6); /* the grid's integral, seeded */
        static const double t[] = { 50, 200, 800 };
        double err = NAN;
        for (int k = 0; k < 3; k++) {
            REQUIRE(lf_sim_advance_to(R.sim, t[k]) == LF_SUCCESS);
            REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
            REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
            double sv = 0, sx2 = 0, fr = 0;
            for (uint32_t i = 0; i < np; i++)
                if (fabs(R.p[i].y_m - yc) < Wy / 4) {
                    double x = R.p[i].x_m - xc;
                    sv += R.p[i].volume_m3, sx2 += R.p[i].volume_m3 * x * x;
                    REQUIRE(R.p[i].vent == LF_VENT_INITIAL);
                }
            for (int j = 0; j < R.hm.ny; j++)
                for (int i = 0; i < R.hm.nx; i++)
                    if (fabs((j + 0.5) * cell - yc) < Wy / 4 && R.field[j * R.hm.nx + i] > 0)
                        fr = fmax(fr, fabs((i + 0.5) * cell - xc) + 0.5 * cell);
            double rms = sqrt(sx2 / sv);
            err = rms / want - 1;
            printf("  t = %5.0f s  rms distance %.3f m (%+.2f %%)  front %.3f m (rest length %+.2f %%)  max speed %.3g m/s  (%u "
                   "particles, %llu steps)\n",
                   t[k], rms, 100 * err, fr, 100 * (fr / L - 1), s.max_speed_ms, np, (unsigned long long)s.steps);
            REQUIRE_REL(s.lava_m3, V, 1e-6);
        }
        csv_case = b ? "dam_tall" : "dam_plateau";
        csv_row(t[2], (1 + err) * want, want, np, (unsigned long long)s.steps);
        worst = worse(worst, err);
        run_end(&R);
    }
    csv_case = "dam";
    printf("dam break: worst rms distance error %.2f %%\n", 100 * worst);
    REQUIRE(worst < 0.02); /* false for NaN too */
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "flux";
    lf_velocity_model m = argc > 2 && strcmp(argv[2], "local") == 0 ? LF_VELOCITY_LOCAL : LF_VELOCITY_GREEN;
    if (argc > 3 && strcmp(argv[3], "implicit") == 0)
        integrator = LF_INTEGRATOR_IMPLICIT;
    /* a misspelt model or integrator would run green or explicit and pass as the one named */
    if (argc > 4 || (argc > 2 && strcmp(argv[2], "local") && strcmp(argv[2], "green")) ||
        (argc > 3 && strcmp(argv[3], "implicit") && strcmp(argv[3], "explicit"))) {
        fprintf(stderr, "usage: test_validation [CASE [local|green [explicit|implicit]]]\n");
        return 2;
    }
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    printf("%s, model %s, %s\n", which, m == LF_VELOCITY_LOCAL ? "local" : "green",
           integrator == LF_INTEGRATOR_IMPLICIT ? "implicit" : "explicit");
    csv_case = which, csv_model = m == LF_VELOCITY_LOCAL ? "local" : "green";
    if (!test_csv_open("LAVAFLOW_VALIDATION_CSV", "test_validation",
                       "case,model,integrator,t_s,value,closed_form,error_rel,particles,steps", &csv))
        return 2;
    if (strcmp(which, "flux") == 0)
        case_flux(ctx, m);
    else if (strcmp(which, "volume") == 0)
        case_volume(ctx, m);
    else if (strcmp(which, "planar") == 0)
        case_planar(ctx, m);
    else if (strcmp(which, "sheet") == 0)
        case_sheet(ctx, m);
    else if (strcmp(which, "column") == 0)
        case_column(ctx, m);
    else if (strcmp(which, "slope") == 0)
        case_slope(ctx, m);
    else if (strcmp(which, "bowl") == 0)
        case_bowl(ctx, m);
    else if (strcmp(which, "pile") == 0)
        case_pile(ctx, m);
    else if (strcmp(which, "pile_converge") == 0)
        case_pile_converge(ctx, m);
    else if (strcmp(which, "dam") == 0)
        case_dam(ctx, m);
    else if (strcmp(which, "converge_volume") == 0)
        converge_volume(ctx, m);
    else if (strcmp(which, "converge_flux") == 0)
        converge_flux(ctx, m);
    else if (strcmp(which, "converge_imex") == 0)
        converge_imex(ctx, m);
    else if (strcmp(which, "converge_thick") == 0)
        converge_thick(ctx, m);
    else if (strcmp(which, "converge_sheet") == 0)
        converge_sheet(ctx, m);
    else if (strcmp(which, "pond") == 0)
        case_pond(ctx, m);
    else
        REQUIRE(!"unknown case");
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    if (csv)
        fclose(csv);
    return TEST_SUMMARY();
}
