/*
 * lavaflow-bench: what accuracy costs in time.
 *
 *   lavaflow-bench [--quick] [--out DIR] [--no-stability] [--no-sweep] [--no-profile] [--only CASE]
 *                  [--point CASE,MODEL,INTEGRATOR,SPACING[,KERNEL[,CFL[,DT]]]]...
 *
 * Sweeps reference cases that have closed forms (docs/METHOD.md §9) over the
 * velocity model, integrator, particle spacing, kernel radius factor and
 * time-step control (CFL factor, or a fixed dt), and records for every point
 * the error against the closed form over a decade of times, the GPU time per
 * simulated second (timestamp queries, split per pass), the wall time, the
 * particle count, the steps and the implicit solver's iterations per step.
 * Then a stability map: the largest fixed dt that stays stable, per model
 * and integrator, over viscosities 10..1e6 Pa s at two thicknesses. Writes
 * DIR/bench.csv, DIR/passes.csv, DIR/stability.csv and DIR/error_vs_cost.svg
 * (drawn by tools/bench_svg.sh), and prints the tables as Markdown.
 *
 * LAVAFLOW_BENCH_ROWS=0,1,... runs those rows of the stability map only (0
 * local explicit, 1 local implicit, 2 green explicit, 3 green implicit,
 * 4 green_series, 5 explicit); LAVAFLOW_BENCH_PROBE=DT probes that one dt
 * in each cell instead of bisecting; LAVAFLOW_BENCH_DEBUG=1 prints every
 * sample and stability probe.
 *
 *   lavaflow-bench --perf N | --scaling [--out DIR] | --edits | --interact
 *
 * Throughput of a uniform layer against the C reference of the same step;
 * with --out, also DIR/scaling.csv (tools/bench_tables.sh reads it).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "lavaflow/lavaflow.h"
#include "ref/ref.h"
#include "sim/sim_internal.h"
#include "tool_common.h"
#include "cases.h"

static const char *const model_name[] = { "", "local", "green", "green_series", "explicit" };
static const char *const integ_name[] = { "", "explicit", "implicit", "auto" };

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The process's CPU time, every thread's (lavapipe's included): on a shared
 * machine it moves less with the other users' load than the wall clock. */
static double cpu_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Set while the stability map probes a dt: a stalled or refused run there is
 * an outcome (unstable), not an error to print. */
static bool probing;

static void log_cb(void *u, lf_log_level l, const char *m)
{
    if (l == LF_LOG_ERROR && !probing)
        fprintf(stderr, "lavaflow-bench: %s\n", m);
}

/* The context and simulation settings the environment asks for (tool_context_env). */
static lf_result bench_context(lf_context **ctx)
{
    lf_context_desc cd = { .log = log_cb };
    tool_context_env(&cd);
    return lf_context_create(&cd, ctx);
}

static bool full_barriers(void)
{
    return tool_env_true("LAVAFLOW_FULL_BARRIERS");
}

/* ---------------------------------------------------------------- cases */

/* The accuracy sweep's cases (docs/BENCHMARKS.md, "What accuracy costs"):
 *   flux    Huppert (1982) axisymmetric constant flux
 *   volume  Huppert axisymmetric constant volume, from a column
 *   imex    the same law on the case IMEX_SfloW2D was run on (V = 1e4 m3,
 *           r0 = 20 m, mu = 1e4 Pa s, rho = 2700 kg/m3, to 1000 s)
 *   sheet   the steady sheet on a 6 degree slope (interior velocity)
 *   thick   constant volume from a column thicker than the kernel (k l < 1),
 *           where green departs from the local law and from Huppert
 *   pond    a vent filling a closed paraboloid bowl (radius 30 m, depth
 *           10 m): the mean surface b + h over the inner pool against the
 *           level the volume implies, and its rms about that mean
 *   thermal a stationary 1 m slab cooling by radiation alone into 0 K,
 *           against theta0 (1 + 3 k theta0^3 t)^(-1/3), k = eps sigma / (rho c_p h0)
 *           at the slab's own thickness h0
 * The front of the axisymmetric cases is one measure throughout: the
 * equivalent-area radius sqrt(A / pi) of the region thicker than h_c, against
 * the same radius of the closed form's profile. h_c is 10 % of the
 * similarity thickness scale H(t) (flux, volume, thick) or 1 cm (imex, as
 * the IMEX_SfloW2D figures were measured).
 * The terrain's cells (and so the gridded thickness every measure but the
 * sheet's and the slab's reads) are min(1 m, spacing): the grid refines with
 * the particles, so the measured error is the solver's, not a texel's. */
typedef enum { CASE_FLUX, CASE_VOLUME, CASE_IMEX, CASE_SHEET, CASE_THICK, CASE_POND, CASE_THERMAL, CASE_COUNT } case_id;
static const char *const case_name[] = { "flux", "volume", "imex", "sheet", "thick", "pond", "thermal" };

typedef struct point {
    case_id c;
    lf_velocity_model model;
    lf_integrator integ;
    double spacing, kernel, cfl, fixed_dt;
    /* results */
    uint32_t particles;
    uint64_t steps, iters, retries, imp_steps;
    double sim_s, gpu_ms, wall_s, cpu_s, front_err, front_first, front_last, thick_err, volume_err;
    double peer_err; /* imex: the RMS front error at PEER_HC (NaN elsewhere) */
    bool ok;
} point;

typedef struct bench {
    lf_context *ctx;
    FILE *passes;
    FILE *perf_csv; /* --perf / --scaling with --out: DIR/scaling.csv, a row per size */
    bool no_profile; /* --no-profile: points without timestamp queries (no GPU ms), for wall and CPU times */
    int n_points;
} bench;

typedef struct setup {
    lf_scene sc;
    lf_heightmap hm;
    double times[8];
    int n_times;
} setup;

/* The pond (tests/cases.h, case_pond_scene): sampled once the pool is at
 * rest, its level the same from 250 s on (docs/METHOD.md §2, "a shore") */
#define POND_TIMES { 250, 400, 600 }

/* Defaults, one vent and a flat side x side m terrain of cells of `cell` m
 * (hm->z to free). */
static void flat_scene_cell(int side, double cell, uint32_t max_particles, lf_vent_desc vent, lf_scene *sc, lf_heightmap *hm)
{
    lf_scene_defaults(sc);
    int n = (int)lround(side / cell);
    *hm = (lf_heightmap){ .nx = n, .ny = n, .cell_m = cell };
    hm->z = calloc((size_t)n * n, sizeof(float));
    sc->terrain.size_m[0] = sc->terrain.size_m[1] = side;
    sc->numerics.max_particles = max_particles;
    sc->n_vents = 1;
    sc->vents[0] = vent;
}

/* the same on 1 m cells */
static void flat_scene(int side, uint32_t max_particles, lf_vent_desc vent, lf_scene *sc, lf_heightmap *hm)
{
    flat_scene_cell(side, 1.0, max_particles, vent, sc, hm);
}

static void base_scene(setup *S, int side, const point *pt)
{
    flat_scene_cell(side, fmin(1.0, pt->spacing), 400000,
               (lf_vent_desc){ .x_m = side / 2.0, .y_m = side / 2.0, .radius_m = 3, .stop_s = INFINITY, .temperature_k = 1420 },
               &S->sc, &S->hm);
    S->sc.numerics.velocity_model = pt->model;
    S->sc.numerics.integrator = pt->integ;
    S->sc.numerics.particle_spacing_m = pt->spacing;
    S->sc.numerics.kernel_radius_factor = pt->kernel;
    S->sc.numerics.cfl = pt->cfl;
    S->sc.numerics.fixed_dt_s = pt->fixed_dt;
    const char *ratio = getenv("LAVAFLOW_BENCH_AUTO_RATIO"); /* auto's switch point, for measuring it */
    if (ratio && *ratio)
        S->sc.numerics.auto_switch_ratio = atof(ratio);
}

static double betap(const lf_scene *sc) { return case_betap(sc->lava.density_kgm3, sc->lava.viscosity_pas); }

/* The closed form of an axisymmetric case at time t: the front r_N, the
 * thickness scale H and the profile h(r). */
static double case_front(const point *pt, const lf_scene *sc, double t)
{
    if (pt->c == CASE_FLUX) {
        return case_huppert_flux_front(case_flux_eta(), betap(sc), sc->vents[0].rate_m3s, t);
    }
    return case_huppert_volume_front(betap(sc), sc->vents[0].volume_m3, t);
}

static double case_scale(const point *pt, const lf_scene *sc, double t)
{
    double rN = case_front(pt, sc, t);
    if (pt->c == CASE_FLUX)
        return case_huppert_flux_scale(rN, betap(sc), t);
    return case_huppert_volume_scale(rN, betap(sc), t);
}

static double case_profile(const point *pt, const lf_scene *sc, double t, double r)
{
    double xi = r / case_front(pt, sc, t);
    if (xi >= 1)
        return 0;
    return case_scale(pt, sc, t) * (pt->c == CASE_FLUX ? case_flux_F(xi) : case_huppert_volume_profile(xi));
}

/* The front threshold h_c: 10 % of the similarity scale H(t). (The peer
 * case's figures also read 1 cm: PEER_HC.) */
#define PEER_HC 0.01
static double case_threshold(const point *pt, const lf_scene *sc, double t)
{
    return 0.1 * case_scale(pt, sc, t);
}

/* The closed form's radius of the region thicker than h. */
static double case_front_at(const point *pt, const lf_scene *sc, double t, double h)
{
    if (pt->c == CASE_FLUX)
        return case_flux_radius_above(case_flux_eta(), betap(sc), sc->vents[0].rate_m3s, t, h);
    return case_volume_radius_above(betap(sc), sc->vents[0].volume_m3, t, h);
}

/* Interior thickness profile: ring means of the field and of the closed form
 * (or of ref, where not NULL) over the same texels, rings of width 0.1 r_N centred on xi = 0.3 ... 0.8;
 * adds the squared relative errors to *d2 and counts them. */
static void profile_error(const point *pt, const lf_scene *sc, const lf_heightmap *hm, const float *f, double x0, double y0, double t,
                          const case_release *ref, double *d2, int *n)
{
    double rN = case_front(pt, sc, t);
    for (int k = 0; k < 6; k++) {
        double xi = 0.3 + 0.1 * k, got = 0, want = 0;
        for (int j = 0; j < hm->ny; j++)
            for (int i = 0; i < hm->nx; i++) {
                double r = hypot((i + 0.5) * hm->cell_m - x0, (j + 0.5) * hm->cell_m - y0);
                if (r >= (xi - 0.05) * rN && r < (xi + 0.05) * rN) {
                    got += f[(size_t)j * hm->nx + i];
                    want += ref ? case_release_h(ref, r) : case_profile(pt, sc, t, r);
                }
            }
        if (want > 0) {
            *d2 += (got / want - 1) * (got / want - 1);
            (*n)++;
        }
    }
}

/* Writes the point's per-pass rows to passes.csv; returns the total GPU ms. */
static double record_passes(bench *B, const point *pt, lf_sim *sim)
{
    lf_pass_report p[48];
    uint32_t n = lf_sim_passes(sim, p, 48);
    double total = 0;
    for (uint32_t i = 0; i < n && i < 48; i++) {
        total += p[i].gpu_ms;
        fprintf(B->passes, "%d,%s,%s,%s,%g,%g,%g,%g,%s,%llu,%.6g,%.6g\n", B->n_points, case_name[pt->c], model_name[pt->model],
                integ_name[pt->integ], pt->spacing, pt->kernel, pt->cfl, pt->fixed_dt, p[i].name, (unsigned long long)p[i].dispatches,
                p[i].gpu_ms, pt->sim_s > 0 ? p[i].gpu_ms / pt->sim_s : 0);
    }
    return total;
}

/* ---------------------------------------------------------------- the cases' set-ups and measures */

/* What a case's measure reads at one sample time t. */
typedef struct sample {
    const point *pt;
    const setup *S;
    const float *field;     /* the gridded thickness */
    const lf_particle *pp;  /* the particles, np of them */
    uint32_t np;
    const lf_stats *st;
    double x0, y0, t;       /* the vent's centre, the time */
    int k;                  /* the sample's index in the case's times */
    double *peer;           /* imex: gets the front error at PEER_HC */
} sample;

/* r_N = 0.89 t^(1/2) m: 5.6 m (5.6 vent radii) at 40 s, 17.8 m at 400 s */
static void scene_flux(setup *S)
{
    case_flux_scene(&S->sc);
    S->sc.vents[0].radius_m = 1.0;
}

/* 400 m3 from a column 7 m in radius (2.6 m deep): r_N = 18.1 m at 50 s, 24.1 m at 500 s */
static void scene_volume(setup *S)
{
    case_volume_scene(&S->sc);
}

/* r_N = 46 m at 60 s, 66 m at 1000 s */
static void scene_imex(setup *S)
{
    case_imex_scene(&S->sc);
}

/* a 2 m sheet 22 m in radius on a 6 degree slope falling towards +x */
static void scene_sheet(setup *S)
{
    case_sheet_terrain(&S->hm);
    case_sheet_scene(&S->sc);
}

/* a column 8 m deep on a 2 m kernel */
static void scene_thick(setup *S)
{
    case_thick_scene(&S->sc);
}

/* CASE_POND_V m3 poured at the bowl's bottom over CASE_POND_POUR s: a pool
 * about 2 m deep and 14 m in radius */
static void scene_pond(setup *S)
{
    case_pond_terrain(&S->hm);
    case_pond_scene(&S->sc);
}

/* a 1 m slab 30 m in radius that cannot spread (1e9 Pa s), cooling by
 * radiation alone into 0 K: 1400 K -> 1362 K at 600 s, 1139 K at 6000 s */
static void scene_thermal(setup *S)
{
    case_slab_scene(&S->sc);
}

/* The peer case's reference: the axisymmetric lubrication equation from the
 * release's column, solved in 1D (tests/cases.h, case_release) on cells of
 * RELEASE_DR at steps of RELEASE_REL_DT times the time reached, once per
 * process (a case's scene does not depend on the point): at each of the
 * case's times the radius above h_c and above PEER_HC, and the profile.
 * The similarity solution, which the release only approaches, agrees with
 * it to 0.02 % above h_c but not at 1 cm, within 1e-6 r_N of the front
 * (docs/METHOD.md §9). */
static bool cases_release(case_id c) { return c == CASE_IMEX; }
#define RELEASE_DR 0.0125
#define RELEASE_REL_DT 1e-3
typedef struct release_ref {
    bool done, ok;
    case_release at[8]; /* the state at each time (h, dr, n) */
    double radius[8], radius_peer[8]; /* above h_c, above PEER_HC */
} release_ref;
static release_ref release_refs[CASE_COUNT];

static const release_ref *release_reference(const point *pt, const setup *S)
{
    release_ref *q = &release_refs[pt->c];
    if (q->done)
        return q->ok ? q : NULL;
    q->done = true;
    const lf_vent_desc *v = &S->sc.vents[0];
    case_release R;
    q->ok = case_release_init(&R, betap(&S->sc), v->volume_m3, v->radius_m, 0.5 * S->sc.terrain.size_m[0], RELEASE_DR, RELEASE_REL_DT) == 0;
    for (int k = 0; q->ok && k < S->n_times; k++) {
        q->ok = case_release_advance(&R, S->times[k]) == 0;
        q->radius[k] = case_release_radius_above(&R, case_threshold(pt, &S->sc, S->times[k]));
        q->radius_peer[k] = case_release_radius_above(&R, PEER_HC);
        q->at[k] = R;
        q->at[k].work = NULL;
        q->at[k].h = malloc(sizeof(double) * (size_t)R.n);
        q->ok = q->ok && q->at[k].h;
        if (q->ok)
            memcpy(q->at[k].h, R.h, sizeof(double) * (size_t)R.n);
    }
    case_release_free(&R);
    if (!q->ok)
        fprintf(stderr, "lavaflow-bench: %s: the 1D release reference failed\n", case_name[pt->c]);
    return q->ok ? q : NULL;
}

/* The axisymmetric cases: the equivalent-area radius of the region thicker
 * than h_c against the reference's (the closed form's, or the peer case's
 * 1D release); the ring profile as the thickness error. */
static double measure_front(const sample *m, double *d2, int *nd)
{
    double hc = case_threshold(m->pt, &m->S->sc, m->t);
    const release_ref *q = cases_release(m->pt->c) ? release_reference(m->pt, m->S) : NULL;
    if (cases_release(m->pt->c) && !q)
        return NAN;
    double want = q ? q->radius[m->k] : case_front_at(m->pt, &m->S->sc, m->t, hc);
    double err = case_equivalent_radius(&m->S->hm, m->field, hc) / want - 1;
    if (q && m->peer)
        *m->peer = case_equivalent_radius(&m->S->hm, m->field, PEER_HC) / q->radius_peer[m->k] - 1;
    profile_error(m->pt, &m->S->sc, &m->S->hm, m->field, m->x0, m->y0, m->t, q ? &q->at[m->k] : NULL, d2, nd);
    return err;
}

/* The sheet's reference: the ratio case_sheet_reference gives at the
 * case's times (the lubrication PDE from the same disc, on cells of
 * SHEET_REF_DX), solved once per process. */
#define SHEET_REF_DX 0.25

static double sheet_reference(const setup *S, int k)
{
    static double ratio[8];
    static int state; /* 0 not yet, 1 done, -1 failed */
    if (!state) {
        const lf_vent_desc *v = &S->sc.vents[0];
        state = case_sheet_reference(S->sc.lava.density_kgm3, S->sc.lava.viscosity_pas, CASE_SHEET_THETA, v->volume_m3 / (M_PI * v->radius_m * v->radius_m),
                                     v->radius_m, CASE_SHEET_R_IN, SHEET_REF_DX, S->n_times, S->times, ratio)
                    ? -1
                    : 1;
        if (state < 0)
            fprintf(stderr, "lavaflow-bench: sheet: the finite-volume reference failed\n");
    }
    return state > 0 ? ratio[k] : NAN;
}

/* mean u within CASE_SHEET_R_IN of the centroid against rho g h^2 sin(theta) /
 * (3 mu) at each particle's h, over the same ratio of the lubrication PDE's
 * solution (sheet_reference: the heightmap's slope is tan(theta), and the
 * sheet's edges slump inwards) */
static double measure_sheet(const sample *m, double *d2, int *nd)
{
    (void)d2, (void)nd;
    return case_sheet_ratio(m->pp, m->np, m->S->sc.lava.density_kgm3, m->S->sc.lava.viscosity_pas) / sheet_reference(m->S, m->k) - 1;
}

/* the level the volume in implies, V = pi R^2 H^2 / (2 D), against the mean
 * of b + h over the inner 70 % of the pool's radius; the rms of b + h about
 * that mean is the profile error (its flatness; the range, max - min, is
 * the extreme of the texels' scatter) */
static double measure_pond(const sample *m, double *d2, int *nd)
{
    double rms = case_pond_grid_rms(&m->S->hm, m->field, m->x0, m->y0, m->st->emitted_m3);
    *d2 += rms * rms, (*nd)++;
    return case_pond_level_error(&m->S->hm, m->field, m->x0, m->y0, m->st->emitted_m3, NULL);
}

/* the interior (r < 15 m) mean temperature against the closed form at the
 * slab's thickness h0 = 1 m: the exact radiation update (docs/METHOD.md
 * section 5) at the particles' own h, so what it measures is the SPH
 * thickness that sets k; the interior mean thickness against h0 is the
 * profile error */
static double measure_thermal(const sample *m, double *d2, int *nd)
{
    const double h0 = 1.0, T0 = 1400, k = case_slab_k(m->S->sc.lava.density_kgm3, 1150, 0.95, h0);
    double sT = 0, sh = 0;
    int n = 0;
    for (uint32_t i = 0; i < m->np; i++)
        if (hypot(m->pp[i].x_m - m->x0, m->pp[i].y_m - m->y0) < 15)
            sT += m->pp[i].temperature_k, sh += m->pp[i].thickness_m, n++;
    double want = case_slab_temperature(T0, k, m->t);
    double err = n ? sT / n / want - 1 : 1;
    double dh = n ? sh / n / h0 - 1 : 1;
    *d2 += dh * dh, (*nd)++;
    return err;
}

/* A case of the sweep: base_scene's flat side x side m terrain and its
 * vent, changed by `scene`; sampled at `times`; `measure` gives the
 * front (or the case's own) error at a sample and adds the thickness
 * error's squares to *d2, counted in *nd. */
typedef struct case_desc {
    int side;
    double times[8]; /* to the first 0 */
    void (*scene)(setup *S);
    double (*measure)(const sample *m, double *d2, int *nd);
    bool field_volume; /* the gridded field's own volume against the particles' (field_volume_err_rel) */
} case_desc;

static const case_desc cases[CASE_COUNT] = {
    [CASE_FLUX] = { 48, { 40, 80, 160, 280, 400 }, scene_flux, measure_front, true },
    [CASE_VOLUME] = { 64, { 50, 100, 200, 350, 500 }, scene_volume, measure_front, true },
    [CASE_IMEX] = { 160, { 60, 120, 250, 500, 1000 }, scene_imex, measure_front, true },
    [CASE_SHEET] = { 100, { 1, 2, 5 }, scene_sheet, measure_sheet, false },
    [CASE_THICK] = { 96, { 20, 40, 80, 140, 200 }, scene_thick, measure_front, true },
    [CASE_POND] = { 80, POND_TIMES, scene_pond, measure_pond, true },
    [CASE_THERMAL] = { 80, { 600, 1000, 2000, 4000, 6000 }, scene_thermal, measure_thermal, true },
};

static void run_point(bench *B, point *pt)
{
    const case_desc *cd = &cases[pt->c];
    setup S;
    memset(&S, 0, sizeof S);
    base_scene(&S, cd->side, pt);
    cd->scene(&S);
    while (S.n_times < (int)LF_ARRAY_LEN(cd->times) && cd->times[S.n_times] > 0)
        S.times[S.n_times] = cd->times[S.n_times], S.n_times++;
    S.sc.lava.viscosity_max_pas = fmax(S.sc.lava.viscosity_max_pas, S.sc.lava.viscosity_pas);
    double x0 = S.sc.vents[0].x_m, y0 = S.sc.vents[0].y_m;
    size_t nt = (size_t)S.hm.nx * S.hm.ny;
    float *field = malloc(nt * sizeof(float));
    lf_particle *pp = malloc(sizeof(lf_particle) * S.sc.numerics.max_particles);
    lf_sim *sim = NULL;
    pt->ok = field && pp &&
             lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &S.sc, .terrain = &S.hm, .profile = !B->no_profile, .full_barriers = full_barriers() },
                           &sim) == LF_SUCCESS;
    if (cases_release(pt->c)) /* once per case, before the clocks start */
        release_reference(pt, &S);
    if (pt->c == CASE_SHEET)
        sheet_reference(&S, 0);
    double t0 = now_s(), c0 = cpu_now_s(), e2 = 0, d2 = 0, p2 = 0;
    int ne = 0, nd = 0;
    for (int k = 0; pt->ok && k < S.n_times; k++) {
        double t = S.times[k];
        uint32_t np = 0;
        lf_stats st;
        pt->ok = lf_sim_advance_to(sim, t) == LF_SUCCESS && lf_sim_read(sim, &st, pp, S.sc.numerics.max_particles, &np) == LF_SUCCESS &&
                 lf_sim_read_thickness(sim, field) == LF_SUCCESS;
        if (!pt->ok)
            break;
        pt->particles = np;
        pt->steps = st.steps;
        pt->iters = st.implicit_iterations;
        pt->retries = st.implicit_retries;
        pt->imp_steps = st.implicit_steps;
        double peer = NAN;
        sample m = { .pt = pt, .S = &S, .field = field, .pp = pp, .np = np, .st = &st, .x0 = x0, .y0 = y0, .t = t, .k = k, .peer = &peer };
        double err = cd->measure(&m, &d2, &nd);
        p2 += peer * peer;
        if (cd->field_volume) {
            double fv = 0;
            for (size_t q = 0; q < nt; q++)
                fv += field[q] * S.hm.cell_m * S.hm.cell_m;
            pt->volume_err = st.lava_m3 > 0 ? fv / st.lava_m3 - 1 : NAN;
        }
        if (getenv("LAVAFLOW_BENCH_DEBUG"))
            fprintf(stderr, "  %s %s %s s=%g t=%g steps %llu front err %+.4f (at 1 cm %+.4f)\n", case_name[pt->c], model_name[pt->model],
                    integ_name[pt->integ], pt->spacing, t, (unsigned long long)st.steps, err, peer);
        if (k == 0)
            pt->front_first = err;
        pt->front_last = err;
        e2 += err * err;
        ne++;
    }
    pt->wall_s = now_s() - t0;
    pt->cpu_s = cpu_now_s() - c0;
    pt->sim_s = S.times[S.n_times - 1];
    pt->front_err = pt->ok && ne ? sqrt(e2 / ne) : NAN;
    pt->peer_err = pt->ok && ne ? sqrt(p2 / ne) : NAN;
    pt->thick_err = pt->ok && nd ? sqrt(d2 / nd) : NAN;
    if (!pt->ok || !cd->field_volume)
        pt->volume_err = NAN;
    pt->gpu_ms = pt->ok && !B->no_profile ? record_passes(B, pt, sim) : NAN;
    B->n_points++;
    lf_sim_destroy(&sim);
    free(S.hm.z);
    free(field);
    free(pp);
}

/* ---------------------------------------------------------------- stability map */

/* Particle-scale roughness of the interior (r < 10 m): the RMS relative
 * deviation of each particle's thickness from the mean of its neighbours
 * within its kernel radius, so that a smooth slump (which at large steps
 * reaches the centre) is not roughness; *hmax gets the largest thickness. */
static double roughness(const lf_particle *p, uint32_t n, double *hmax)
{
    double s2 = 0;
    int k = 0;
    *hmax = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (!isfinite(p[i].thickness_m) || !isfinite(p[i].u_ms) || !isfinite(p[i].x_m) || !isfinite(p[i].y_m))
            return INFINITY;
        *hmax = fmax(*hmax, p[i].thickness_m);
    }
    for (uint32_t i = 0; i < n; i++) {
        if (hypot(p[i].x_m - 24, p[i].y_m - 24) >= 10)
            continue;
        double s = 0;
        int m = 0;
        for (uint32_t j = 0; j < n; j++)
            if (j != i && fabs(p[j].x_m - p[i].x_m) < p[i].kernel_m &&
                hypot(p[j].x_m - p[i].x_m, p[j].y_m - p[i].y_m) < p[i].kernel_m)
                s += p[j].thickness_m, m++;
        if (m) {
            double d = p[i].thickness_m / (s / m) - 1;
            s2 += d * d, k++;
        }
    }
    return k >= 20 ? sqrt(s2 / k) : INFINITY;
}

/* A uniform layer of thickness H and radius 18 m on flat ground, run for 40
 * steps at a fixed dt. Stable when every particle stays finite, no particle
 * grows thicker than 5 % above the initial maximum (a slumping layer never
 * does), and the interior's particle-scale roughness does not grow beyond
 * twice the initial one plus 5 %: an unstable step turns particle-scale
 * noise into spikes and scatters the particles. With the implicit
 * integrator a step whose solve was refused (and redone at half dt) also
 * counts as unstable at that dt: that dt did not run. */
static bool stable_at(bench *B, lf_velocity_model m, lf_integrator g, double mu, double H, double dt, double *taken, uint32_t *refused)
{
    lf_scene sc;
    lf_heightmap hm;
    flat_scene(48, 4000,
               (lf_vent_desc){ .x_m = 24, .y_m = 24, .radius_m = 18, .volume_m3 = M_PI * 324 * H, .stop_s = INFINITY, .temperature_k = 1420 },
               &sc, &hm);
    sc.numerics.velocity_model = m;
    sc.numerics.integrator = g;
    sc.numerics.fixed_dt_s = dt;
    sc.lava.viscosity_pas = mu;
    sc.lava.viscosity_max_pas = fmax(mu, 1e9);
    lf_sim *sim = NULL;
    lf_particle *p = malloc(sizeof *p * 4000);
    probing = true;
    bool ok = p && lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm, .full_barriers = full_barriers() }, &sim) == LF_SUCCESS;
    uint32_t np = 0;
    double r0 = INFINITY, r1 = INFINITY, h0 = 0, h1 = INFINITY;
    if (ok && lf_sim_advance_to(sim, dt) == LF_SUCCESS && lf_sim_read(sim, NULL, p, 4000, &np) == LF_SUCCESS)
        r0 = roughness(p, np, &h0);
    lf_stats st = { 0 };
    if (ok && lf_sim_advance_to(sim, 40 * dt) == LF_SUCCESS && lf_sim_read(sim, &st, p, 4000, &np) == LF_SUCCESS)
        r1 = roughness(p, np, &h1);
    probing = false;
    bool stable = isfinite(r0) && isfinite(r1) && r1 <= 2 * r0 + 0.05 && h0 <= 1.2 * H && h1 <= 1.2 * H;
    *taken = st.steps ? 40 * dt / (double)st.steps : 0;
    *refused = st.implicit_retries;
    if (getenv("LAVAFLOW_BENCH_DEBUG"))
        fprintf(stderr, "  probe %s %s mu=%g H=%g dt=%g: roughness %.3g -> %.3g, max h %.3g -> %.3g, steps %llu, refused %u: %s\n",
                model_name[m], integ_name[g], mu, H, dt, r0, r1, h0, h1, (unsigned long long)st.steps, st.implicit_retries,
                stable ? "stable" : "unstable");
    lf_sim_destroy(&sim);
    free(hm.z);
    free(p);
    return stable;
}

/* Bisection in log dt over [1e-4, 1e4] s: the largest fixed dt found
 * stable; *taken and *refused as stable_at gives them there. */
static double largest_stable_dt(bench *B, lf_velocity_model m, lf_integrator g, double mu, double H, int iters, double *taken,
                                uint32_t *refused)
{
    double t = 0;
    uint32_t r = 0;
    *taken = 0, *refused = 0;
    if (getenv("LAVAFLOW_BENCH_PROBE")) { /* one probe: LAVAFLOW_BENCH_PROBE=dt */
        double dt = atof(getenv("LAVAFLOW_BENCH_PROBE"));
        return stable_at(B, m, g, mu, H, dt, taken, refused) ? dt : 0;
    }
    double lo = log10(1e-4), hi = log10(1e4);
    if (stable_at(B, m, g, mu, H, pow(10, hi), taken, refused))
        return pow(10, hi);
    if (!stable_at(B, m, g, mu, H, pow(10, lo), taken, refused)) {
        *taken = 0, *refused = 0;
        return 0;
    }
    for (int k = 0; k < iters; k++) {
        double mid = 0.5 * (lo + hi);
        if (stable_at(B, m, g, mu, H, pow(10, mid), &t, &r))
            lo = mid, *taken = t, *refused = r;
        else
            hi = mid;
    }
    return pow(10, lo);
}

/* ---------------------------------------------------------------- throughput */

/* --perf N: a uniform 1 m layer of N particles (spacing 1 m) on a flat
 * terrain, isothermal, green; `steps` GPU steps at a fixed dt, timed by
 * wall clock and per pass; then the project's C reference of the same step
 * (sort, thickness x2, gradient, velocity, advect), single-threaded, on the
 * same particles. Prints one Markdown row. */
/* Whether the reported pass is one of the sort's (src/sim/passes.def). */
static bool is_sort_pass(const char *name)
{
    for (int id = 0; id < LF_PASS_COUNT; id++)
        if (!strcmp(lf_pass_table[id].name, name))
            return (lf_pass_table[id].seq & LF_SEQ_SORT) != 0;
    return false;
}

static void perf(bench *B, uint32_t n, int steps, bool header)
{
    double r = sqrt(n / M_PI);
    int side = (int)ceil(2 * r + 12);
    lf_scene sc;
    lf_heightmap hm;
    flat_scene(side, n + 16,
               (lf_vent_desc){ .x_m = side / 2.0, .y_m = side / 2.0, .radius_m = r, .volume_m3 = n, .stop_s = INFINITY, .temperature_k = 1420 },
               &sc, &hm);
    sc.numerics.fixed_dt_s = 0.01;
    sc.numerics.integrator = LF_INTEGRATOR_EXPLICIT; /* the step the C reference runs */
    sc.lava.viscosity_pas = 1e4;
    lf_sim *sim = NULL;
    if (lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm, .profile = true, .full_barriers = full_barriers() }, &sim) != LF_SUCCESS) {
        fprintf(stderr, "lavaflow-bench: --perf %u: cannot create the simulation\n", n);
        free(hm.z);
        return;
    }
    lf_sim_advance_to(sim, 0.16); /* warm up: 16 steps, then measure */
    lf_sim_profile_reset(sim);
    double t0 = now_s();
    lf_sim_advance_to(sim, 0.16 + steps * 0.01);
    double wall = now_s() - t0;
    lf_stats st;
    uint32_t np = 0;
    lf_sim_read(sim, &st, NULL, 0, &np);
    lf_pass_report pr[32];
    uint32_t npass = lf_sim_passes(sim, pr, 32);
    double gpu = 0, sort = 0, thick = 0, vel = 0;
    for (uint32_t i = 0; i < npass && i < 32; i++) {
        gpu += pr[i].gpu_ms;
        if (is_sort_pass(pr[i].name))
            sort += pr[i].gpu_ms;
        if (!strcmp(pr[i].name, "thickness") || !strcmp(pr[i].name, "gradient"))
            thick += pr[i].gpu_ms;
        if (!strcmp(pr[i].name, "velocity"))
            vel += pr[i].gpu_ms;
    }
    uint64_t measured = pr[0].dispatches; /* step_begin: one per active step */

    /* the C reference of the same step, on the particles the GPU holds now */
    SimParams prm = sim->params;
    Particle *in = malloc(sizeof(Particle) * np), *out = malloc(sizeof(Particle) * np);
    lf_sim_download(sim, LF_B_P_IN, 0, (VkDeviceSize)np * sizeof(Particle), in);
    lf_ref ref = { .prm = &prm, .terrain = hm.z };
    /* the kernel-radius histogram the GPU's last step left, so the
     * reference lays out the same grid levels from its first step */
    memcpy(ref.st.lhist, sim->state.lhist, sizeof ref.st.lhist);
    ref.st.lmax_bits = sim->state.lmax_bits;
    ref.tgrad = malloc(sizeof(float) * 2 * (side + 1) * (side + 1));
    ref.cell_start = malloc(sizeof(uint32_t) * (prm.ncells_max + 2));
    uint32_t *idx = malloc(sizeof(uint32_t) * np);
    ref.aux = malloc(8 * (size_t)np), ref.grad = malloc(16 * (size_t)np), ref.vel = malloc(16 * (size_t)np);
    lf_ref_terrain_gradient(&prm, hm.z, ref.tgrad);
    int ref_steps = n > 100000 ? 1 : 3;
    double c0 = now_s();
    for (int k = 0; k < ref_steps; k++) {
        float box[4];
        lf_ref_box(in, np, box);
        lf_ref_grid_size(&prm, box, &ref.st);
        ref.count = lf_ref_sort(&prm, &ref.st, in, np, out, ref.cell_start, idx);
        ref.p = out;
        lf_ref_thickness(&ref, 0);
        lf_ref_thickness(&ref, 1);
        lf_ref_gradient(&ref);
        lf_ref_velocity(&ref);
        lf_ref_advect(&ref, 0.01f);
        Particle *t = in;
        in = out;
        out = t;
    }
    double cpu = (now_s() - c0) / ref_steps;
    double per_step = wall / (double)measured;
    if (header) {
        printf("| particles | steps/s | particle-steps/s | ms/step (wall) | GPU ms/step | sort | thickness+gradient | velocity | CPU reference ms/step | GPU speed-up |\n");
        printf("|---|---|---|---|---|---|---|---|---|---|\n");
    }
    printf("| %u | %.1f | %.3g | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.2fx |\n", np, 1 / per_step, np / per_step, 1e3 * per_step,
           gpu / measured, sort / measured, thick / measured, vel / measured, 1e3 * cpu, cpu / per_step);
    if (B->perf_csv) {
        fprintf(B->perf_csv, "%u,%llu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", np, (unsigned long long)measured, 1e3 * per_step,
                gpu / measured, sort / measured, thick / measured, vel / measured, 1e3 * cpu, cpu / per_step);
        fflush(B->perf_csv);
    }
    fflush(stdout);
    free(in), free(out), free(ref.tgrad), free(ref.cell_start), free(idx), free(ref.aux), free(ref.grad), free(ref.vel);
    lf_sim_destroy(&sim);
    free(hm.z);
}

/* ---------------------------------------------------------------- effects */

/* --effects: what a scene pays for, in one run. The same small
 * flow (a 10 m3/s vent at (40, 40) m, 1000 Pa s, green, 1 m spacing) on flat
 * terrains of 128, 256 and 512 m (1x, 4x and 16x the area), isothermal; then
 * the 128 m flow with thermal and with thermal + solidify. GPU ms per step
 * from the timestamp profile over the steps from 30 to 60 s. */
typedef struct effects_row {
    lf_pass_report pr[32];
    uint32_t npass, particles;
    uint64_t steps;
    double gpu_ms, wall_ms; /* per step */
} effects_row;

static bool effects_point(bench *B, int side, bool thermal, bool solidify, effects_row *r)
{
    lf_scene sc;
    lf_heightmap hm;
    flat_scene(side, 20000,
               (lf_vent_desc){ .x_m = 40, .y_m = 40, .radius_m = 4, .rate_m3s = 10, .stop_s = INFINITY, .temperature_k = 1420 }, &sc,
               &hm);
    sc.lava.viscosity_pas = 1000;
    sc.numerics.integrator = LF_INTEGRATOR_EXPLICIT; /* the effects' cost on the core step, as in BENCHMARKS.md */
    sc.effects.thermal = thermal;
    sc.effects.solidify = solidify;
    sc.thermal.solidus_k = 1410; /* some of it freezes within the minute */
    lf_sim *sim = NULL;
    bool ok = lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm, .profile = true, .full_barriers = full_barriers() }, &sim) == LF_SUCCESS &&
              lf_sim_profiling(sim) && lf_sim_advance_to(sim, 30) == LF_SUCCESS;
    if (ok) {
        lf_sim_profile_reset(sim);
        double t0 = now_s();
        ok = lf_sim_advance_to(sim, 60) == LF_SUCCESS;
        double wall = now_s() - t0;
        r->npass = lf_sim_passes(sim, r->pr, 32);
        r->steps = r->pr[0].dispatches; /* step_begin: one per active step */
        r->gpu_ms = 0;
        for (uint32_t i = 0; i < r->npass && i < 32; i++)
            r->gpu_ms += r->pr[i].gpu_ms;
        r->gpu_ms /= (double)r->steps;
        r->wall_ms = 1e3 * wall / (double)r->steps;
        lf_sim_read(sim, NULL, NULL, 0, &r->particles);
    }
    if (!ok)
        fprintf(stderr, "lavaflow-bench --effects: the %d m point failed (no timestamps on this device?)\n", side);
    lf_sim_destroy(&sim);
    free(hm.z);
    return ok;
}

static double pass_ms(const effects_row *r, const char *name)
{
    for (uint32_t i = 0; i < r->npass && i < 32; i++)
        if (!strcmp(r->pr[i].name, name))
            return r->pr[i].gpu_ms / (double)r->steps;
    return 0;
}

static int effects(bench *B)
{
    static effects_row t[3], again[3], e[3];
    static const int sides[3] = { 128, 256, 512 };
    /* in the order 128, 256, 512, 512, 256, 128 and averaged, so a drift of
     * the shared machine's speed during the run does not favour any size */
    for (int k = 0; k < 6; k++) {
        int i = k < 3 ? k : 5 - k;
        if (!effects_point(B, sides[i], false, false, k < 3 ? &t[i] : &again[i]))
            return 1;
    }
    printf("Terrain size (isothermal, the same flow; each the mean of two runs in the order 128, 256, 512, 512, 256, 128):\n\n");
    printf("| terrain | area | particles | steps | GPU ms/step (runs) | mean | vs 128 m | wall ms/step |\n|---|---|---|---|---|---|---|---|\n");
    double base = 0.5 * (t[0].gpu_ms + again[0].gpu_ms);
    for (int k = 0; k < 3; k++) {
        double mean = 0.5 * (t[k].gpu_ms + again[k].gpu_ms);
        printf("| %d m | %dx | %u | %llu | %.3f, %.3f | %.3f | %.2fx | %.3f |\n", sides[k], 1 << (2 * k), t[k].particles,
               (unsigned long long)t[k].steps, t[k].gpu_ms, again[k].gpu_ms, mean, mean / base,
               0.5 * (t[k].wall_ms + again[k].wall_ms));
    }
    fflush(stdout);
    e[0] = t[0];
    if (!effects_point(B, 128, true, false, &e[1]) || !effects_point(B, 128, true, true, &e[2]))
        return 1;
    printf("\nEffects (128 m terrain, GPU ms per step by pass):\n\n");
    printf("| pass | isothermal | thermal | thermal + solidify |\n|---|---|---|---|\n");
    const effects_row *all = &e[2]; /* its pass list holds every pass of the others */
    for (uint32_t i = 0; i < all->npass && i < 32; i++) {
        const char *n = all->pr[i].name;
        printf("| %s | %.4f | %.4f | %.4f |\n", n, pass_ms(&e[0], n), pass_ms(&e[1], n), pass_ms(&e[2], n));
    }
    printf("| **total** | **%.3f** | **%.3f** | **%.3f** |\n", e[0].gpu_ms, e[1].gpu_ms, e[2].gpu_ms);
    printf("| steps, particles | %llu, %u | %llu, %u | %llu, %u |\n", (unsigned long long)e[0].steps, e[0].particles,
           (unsigned long long)e[1].steps, e[1].particles, (unsigned long long)e[2].steps, e[2].particles);
    return 0;
}

/* ---------------------------------------------------------------- edits */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The GPU time of one recorded call (--edits, --interact): a timestamp pair
 * around each of TIMED_REPS recordings in one command buffer, submitted and
 * waited for; the median in ms, or -1 if the submission failed. qp holds
 * 2 TIMED_REPS timestamps (timestamp_pool). */
enum { TIMED_REPS = 15 };
typedef void (*record_fn)(lf_sim *sim, VkCommandBuffer cmd, const void *arg);

static VkQueryPool timestamp_pool(lf_context *ctx)
{
    VkQueryPool qp = VK_NULL_HANDLE;
    VkQueryPoolCreateInfo qi = { .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO, .queryType = VK_QUERY_TYPE_TIMESTAMP,
                                 .queryCount = 2 * TIMED_REPS };
    ctx->vk.vkCreateQueryPool(ctx->device, &qi, NULL, &qp);
    return qp;
}

static double timed_median_ms(lf_sim *sim, VkQueryPool qp, record_fn record, const void *arg)
{
    lf_context *ctx = sim->ctx;
    VkCommandBuffer cmd;
    if (lf_cmd_begin(ctx, &cmd))
        return -1;
    ctx->vk.vkCmdResetQueryPool(cmd, qp, 0, 2 * TIMED_REPS);
    for (int i = 0; i < TIMED_REPS; i++) {
        ctx->vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, qp, (uint32_t)(2 * i));
        record(sim, cmd, arg);
        ctx->vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, qp, (uint32_t)(2 * i + 1));
    }
    if (lf_cmd_submit_wait(ctx, cmd))
        return -1;
    uint64_t ts[2 * TIMED_REPS];
    ctx->vk.vkGetQueryPoolResults(ctx->device, qp, 0, 2 * TIMED_REPS, sizeof ts, ts, sizeof ts[0],
                                  VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
    double ms[TIMED_REPS];
    for (int i = 0; i < TIMED_REPS; i++)
        ms[i] = 1e-6 * (double)(ts[2 * i + 1] - ts[2 * i]) * ctx->props.limits.timestampPeriod;
    qsort(ms, TIMED_REPS, sizeof ms[0], cmp_double);
    return ms[TIMED_REPS / 2];
}

static bool have_timestamps(const lf_context *ctx, const char *mode)
{
    if (!ctx->timestamps)
        fprintf(stderr, "lavaflow-bench %s: this device has no timestamps\n", mode);
    return ctx->timestamps;
}

static void record_edit(lf_sim *sim, VkCommandBuffer cmd, const void *edit)
{
    lf_sim_record_terrain_edit(sim, cmd, edit);
}

/* A query batch; after_step: as after a recorded step (the query records the refresh). */
typedef struct query_arg {
    const double *xy;
    uint32_t n;
    bool after_step;
} query_arg;

static void record_query(lf_sim *sim, VkCommandBuffer cmd, const void *arg)
{
    const query_arg *q = arg;
    if (q->after_step)
        sim->field_fresh = false;
    lf_sim_record_query(sim, cmd, q->xy, q->n, 0);
}

/* --edits: the GPU time of a terrain edit (lf_sim_record_terrain_edit:
 * edit_plan, terrain_edit, terrain_gradient) against its area, a timestamp
 * pair around each recorded edit, the median of `reps`, on two map sizes. */
static int edits(bench *B)
{
    lf_context *ctx = B->ctx;
    if (!have_timestamps(ctx, "--edits"))
        return 1;
    static const int sides[] = { 256, 2048 };
    static const double radii[] = { 2, 8, 32, 128, 512 };
    printf("| map (texels) | disc radius (m) | edited box (texels) | GPU ms per edit (median of %d) | ns per box texel |\n", TIMED_REPS);
    printf("|---|---|---|---|---|\n");
    for (size_t m = 0; m < LF_ARRAY_LEN(sides); m++) {
        int side = sides[m];
        lf_scene sc;
        lf_heightmap hm;
        flat_scene(side, 1024, (lf_vent_desc){ .x_m = side / 2.0, .y_m = side / 2.0, .radius_m = 2, .volume_m3 = 4,
                                               .stop_s = INFINITY, .temperature_k = 1420 },
                   &sc, &hm);
        sc.numerics.particle_spacing_m = 1.0;
        lf_sim *sim = NULL;
        if (lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &sim) != LF_SUCCESS) {
            fprintf(stderr, "lavaflow-bench --edits: cannot create the %d m map\n", side);
            free(hm.z);
            return 1;
        }
        VkQueryPool qp = timestamp_pool(ctx);
        for (size_t k = 0; k < LF_ARRAY_LEN(radii); k++) {
            double r = radii[k];
            if (2 * r > side)
                continue;
            lf_terrain_edit e = { .shape = LF_EDIT_DISC, .op = LF_EDIT_RAISE, .n_points = 1,
                                  .points_m = { { side / 2.0, side / 2.0 } }, .radius_m = r, .height_m = 0.01, .falloff_m = 0 };
            LfEdit g;
            const char *why;
            lf_sim_edit_gpu(&sim->params, &e, &g, &why);
            double texels = (double)(g.box[2] - g.box[0] + 1) * (g.box[3] - g.box[1] + 1);
            double ms = timed_median_ms(sim, qp, record_edit, &e);
            if (ms < 0)
                break;
            printf("| %d x %d | %g | %.0f | %.3f | %.2f |\n", side, side, r, texels, ms, 1e6 * ms / texels);
        }
        ctx->vk.vkDestroyQueryPool(ctx->device, qp, NULL);
        lf_sim_destroy(&sim);
        free(hm.z);
    }
    return 0;
}

/* ---------------------------------------------------------------- interaction */

/* --interact: at about 20,000 particles (a 20,000 m3 release at 1 m spacing
 * on a flat 256 m map, advanced 5 s), the GPU time of a point query batch of
 * 1, 64 and 4096 points (timestamps around lf_sim_record_query; the median
 * of `reps`), alone (the field already refreshed) and with the output
 * refresh it records after a step; then the size of a saved state and the
 * wall time of lf_sim_save_memory and lf_sim_load_memory (medians). */
static int interact(bench *B)
{
    lf_context *ctx = B->ctx;
    if (!have_timestamps(ctx, "--interact"))
        return 1;
    lf_scene sc;
    lf_heightmap hm;
    flat_scene(256, 40000, (lf_vent_desc){ .x_m = 128, .y_m = 128, .radius_m = 80, .volume_m3 = 20000, .stop_s = INFINITY,
                                           .temperature_k = 1420 },
               &sc, &hm);
    sc.numerics.particle_spacing_m = 1.0;
    lf_sim *sim = NULL, *other = NULL;
    lf_stats st;
    if (lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &sim) != LF_SUCCESS ||
        lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &other) != LF_SUCCESS ||
        lf_sim_advance_to(sim, 5.0) != LF_SUCCESS || lf_sim_read(sim, &st, NULL, 0, NULL) != LF_SUCCESS) {
        fprintf(stderr, "lavaflow-bench --interact: the scene failed\n");
        lf_sim_destroy(&sim);
        lf_sim_destroy(&other);
        free(hm.z);
        return 1;
    }
    printf("%u particles at t = %g s\n\n", st.particles, st.t_s);
    VkQueryPool qp = timestamp_pool(ctx);
    static double xy[2 * LF_MAX_QUERY_POINTS];
    for (int q = 0; q < LF_MAX_QUERY_POINTS; q++)
        xy[2 * q] = 28 + 200.0 * (q % 64) / 64, xy[2 * q + 1] = 28 + 200.0 * (q / 64) / 64;
    static const uint32_t counts[] = { 1, 64, LF_MAX_QUERY_POINTS };
    printf("| points | GPU ms, the field already refreshed | GPU ms, with the output refresh (after a step) |\n|---|---|---|\n");
    for (size_t c = 0; c < LF_ARRAY_LEN(counts); c++) {
        double ms[2];
        for (int with_refresh = 0; with_refresh < 2; with_refresh++)
            ms[with_refresh] = timed_median_ms(sim, qp, record_query, &(query_arg){ xy, counts[c], with_refresh != 0 });
        printf("| %u | %.3f | %.3f |\n", counts[c], ms[0], ms[1]);
    }
    ctx->vk.vkDestroyQueryPool(ctx->device, qp, NULL);
    size_t size = 0;
    lf_sim_save_memory(sim, NULL, 0, &size);
    void *buf = malloc(size);
    double save[TIMED_REPS], load[TIMED_REPS];
    int ok = buf != NULL;
    for (int i = 0; ok && i < TIMED_REPS; i++) {
        double t0 = now_s();
        ok = lf_sim_save_memory(sim, buf, size, &size) == LF_SUCCESS;
        double t1 = now_s();
        ok = ok && lf_sim_load_memory(other, buf, size) == LF_SUCCESS;
        save[i] = 1e3 * (t1 - t0), load[i] = 1e3 * (now_s() - t1);
    }
    qsort(save, TIMED_REPS, sizeof save[0], cmp_double);
    qsort(load, TIMED_REPS, sizeof load[0], cmp_double);
    if (ok)
        printf("\n| particles | state bytes | bytes per particle | save ms (wall) | load ms (wall) |\n|---|---|---|---|---|\n"
               "| %u | %zu | %.0f | %.1f | %.1f |\n",
               st.particles, size, (double)size / st.particles, save[TIMED_REPS / 2], load[TIMED_REPS / 2]);
    free(buf);
    lf_sim_destroy(&sim);
    lf_sim_destroy(&other);
    free(hm.z);
    return ok ? 0 : 1;
}

/* ---------------------------------------------------------------- sweeps */

#define MAX_POINTS 320
#define LOC LF_VELOCITY_LOCAL
#define GRN LF_VELOCITY_GREEN
#define SER LF_VELOCITY_GREEN_SERIES
#define EXM LF_VELOCITY_EXPLICIT
#define EXP LF_INTEGRATOR_EXPLICIT
#define IMP LF_INTEGRATOR_IMPLICIT
#define ADD(CS, M, G, S, K, CFL, DT) (pts[n++] = (point){ .c = (CS), .model = (M), .integ = (G), .spacing = (S), .kernel = (K), .cfl = (CFL), .fixed_dt = (DT) })

/* --quick: every model and both integrators; the spacing halved twice or
 * more on the convergence cases where that is cheap (the flux case's
 * implicit runs and green once), the floors' checks
 * (kernel factor, CFL) once, the peer case at three spacings, the thick
 * column at one, the pond at four (implicit: 2, 1, 0.7, 0.5 m) and the thermal
 * slab at two. */
static int quick_sweep(point *pts)
{
    int n = 0;
    static const double sp[] = { 2.0, 1.4, 1.0, 0.7, 0.5 };
    for (int k = 0; k < 4; k++)
        ADD(CASE_FLUX, LOC, EXP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 3; k++)
        ADD(CASE_FLUX, GRN, EXP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 3; k++) {
        ADD(CASE_FLUX, SER, EXP, sp[k], 2, 0.25, 0);
        ADD(CASE_FLUX, EXM, EXP, sp[k], 2, 0.25, 0);
    }
    for (int k = 0; k < 3; k++)
        ADD(CASE_FLUX, LOC, IMP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 3; k += 2)
        ADD(CASE_FLUX, GRN, IMP, sp[k], 2, 0.25, 0);
    ADD(CASE_FLUX, LOC, EXP, 1.0, 2.5, 0.25, 0);
    ADD(CASE_FLUX, LOC, EXP, 1.0, 2, 0.1, 0);
    for (int k = 0; k < 5; k++)
        ADD(CASE_VOLUME, LOC, EXP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 5; k += 2)
        ADD(CASE_VOLUME, GRN, EXP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 5; k += 2)
        ADD(CASE_VOLUME, LOC, IMP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 5; k += 2)
        ADD(CASE_VOLUME, GRN, IMP, sp[k], 2, 0.25, 0);
    for (int k = 0; k < 5; k += 2) {
        ADD(CASE_VOLUME, SER, EXP, sp[k], 2, 0.25, 0);
        ADD(CASE_VOLUME, EXM, EXP, sp[k], 2, 0.25, 0);
    }
    ADD(CASE_VOLUME, LOC, EXP, 0.7, 2.5, 0.25, 0);
    ADD(CASE_VOLUME, LOC, IMP, 1.0, 2, 0.1, 0);
    ADD(CASE_VOLUME, LOC, IMP, 1.0, 2, 0.25, 4.0);
    for (int k = 0; k < 3; k++)
        ADD(CASE_IMEX, LOC, EXP, sp[k], 2, 0.25, 0);
    /* green over the spacings implicit: explicit it falls 2x only by 0.7 m
     * (0.72, 0.46, 0.40, 0.24 % at 2, 1.4, 1, 0.7 m), whose point costs more
     * than the rest of the case */
    for (int k = 0; k < 3; k++) {
        ADD(CASE_IMEX, LOC, IMP, sp[k], 2, 0.25, 0);
        ADD(CASE_IMEX, GRN, IMP, sp[k], 2, 0.25, 0);
    }
    ADD(CASE_IMEX, GRN, EXP, 2.0, 2, 0.25, 0);
    for (int k = 0; k < 4; k++) {
        ADD(CASE_SHEET, LOC, EXP, sp[k], 2, 0.25, 0);
        ADD(CASE_SHEET, LOC, IMP, sp[k], 2, 0.25, 0);
    }
    for (int k = 0; k < 5; k++) {
        ADD(CASE_THICK, LOC, EXP, sp[k], 2, 0.25, 0);
        ADD(CASE_THICK, GRN, IMP, sp[k], 2, 0.25, 0);
    }
    /* the pond: explicit at 2 m only (5000 steps there; the explicit step
     * falls as h^-3 in the 2 m pool) */
    for (int k = 0; k < 5; k += k ? 1 : 2)
        ADD(CASE_POND, LOC, IMP, sp[k], 2, 0.25, 0);
    ADD(CASE_POND, LOC, EXP, 2.0, 2, 0.25, 0);
    for (int k = 0; k < 3; k += 2)
        ADD(CASE_THERMAL, LOC, EXP, sp[k], 2, 0.25, 0);
    ADD(CASE_THERMAL, GRN, IMP, 2.0, 2, 0.25, 0);
    return n;
}

/* The full sweep: model x integrator x spacing on the convergence cases,
 * kernel factor and time-step control (CFL; a fixed dt for implicit) around
 * the defaults, the peer case over five spacings, the sheet, the thick
 * column, the pond and the thermal slab. */
static int full_sweep(point *pts)
{
    int n = 0;
    static const double sp[] = { 2.0, 1.4, 1.0, 0.7, 0.5, 0.35 };
    for (int c = CASE_FLUX; c <= CASE_VOLUME; c++) {
        int ns = c == CASE_FLUX ? 4 : 6; /* flux: 0.5 m costs a minute per point on llvmpipe */
        double s1 = c == CASE_FLUX ? 1.4 : 0.7; /* where the other axes are varied */
        for (int m = LOC; m <= EXM; m++)
            for (int k = 0; k < (m == EXM ? ns - 1 : ns); k++)
                ADD(c, m, EXP, sp[k], 2, 0.25, 0);
        for (int m = LOC; m <= GRN; m++)
            for (int k = 0; k < ns - 1; k++)
                ADD(c, m, IMP, sp[k], 2, 0.25, 0);
        for (int m = LOC; m <= GRN; m++) {
            bool all = m == LOC || c == CASE_VOLUME; /* green on flux: the cheaper half */
            if (all)
                ADD(c, m, EXP, s1, 1.5, 0.25, 0);
            ADD(c, m, EXP, s1, 2.5, 0.25, 0);
            if (all)
                ADD(c, m, EXP, s1, 3, 0.25, 0);
            if (all)
                ADD(c, m, EXP, s1, 2, 0.1, 0);
            ADD(c, m, EXP, s1, 2, 0.5, 0);
            if (all)
                ADD(c, m, IMP, s1, 2.5, 0.25, 0);
            if (all)
                ADD(c, m, IMP, s1, 2, 0.1, 0);
            ADD(c, m, IMP, s1, 2, 0.5, 0);
            ADD(c, m, IMP, s1, 2, 0.25, 1.0);
            if (all)
                ADD(c, m, IMP, s1, 2, 0.25, 4.0);
        }
    }
    ADD(CASE_FLUX, LOC, EXP, 0.5, 2, 0.25, 0);
    for (int m = LOC; m <= GRN; m++)
        for (int k = 0; k < 4; k++) {
            ADD(CASE_IMEX, m, EXP, sp[k], 2, 0.25, 0);
            ADD(CASE_IMEX, m, IMP, sp[k], 2, 0.25, 0);
        }
    ADD(CASE_IMEX, LOC, EXP, 0.5, 2, 0.25, 0);
    ADD(CASE_IMEX, LOC, IMP, 1.0, 2, 0.25, 10.0);
    for (int m = LOC; m <= EXM; m++)
        ADD(CASE_SHEET, m, EXP, 1.0, 2, 0.25, 0);
    for (int m = LOC; m <= GRN; m++) {
        ADD(CASE_SHEET, m, IMP, 1.0, 2, 0.25, 0);
        for (int k = 2; k < 4; k++) {
            ADD(CASE_THICK, m, EXP, sp[k], 2, 0.25, 0);
            ADD(CASE_THICK, m, IMP, sp[k], 2, 0.25, 0);
        }
    }
    /* the pond: implicit over six spacings (its level's error falls to
     * about 0.1 % at 0.35 m), explicit at the two coarsest (its step falls
     * as h^-3 in the pool: 5000 steps at 2 m) */
    for (int m = LOC; m <= GRN; m++) {
        for (int k = 0; k < 6; k++)
            ADD(CASE_POND, m, IMP, sp[k], 2, 0.25, 0);
        for (int k = 0; k < 2; k++)
            ADD(CASE_POND, m, EXP, sp[k], 2, 0.25, 0);
    }
    for (int m = LOC; m <= GRN; m++) {
        for (int k = 0; k < 4; k++)
            ADD(CASE_THERMAL, m, EXP, sp[k], 2, 0.25, 0);
        for (int k = 0; k < 3; k += 2)
            ADD(CASE_THERMAL, m, IMP, sp[k], 2, 0.25, 0);
    }
    return n;
}

/* The observed order of each model and integrator on the convergence cases:
 * the least-squares slope of log(front error) against log(spacing) over the
 * points at the default kernel factor and step control. */
static void print_orders(const point *pts, int n)
{
    printf("\nObserved order (slope of log front error against log spacing, kernel 2, cfl 0.25):\n\n");
    printf("| case | model | integrator | spacings | front err, coarsest -> finest | order |\n|---|---|---|---|---|---|\n");
    for (int c = CASE_FLUX; c <= CASE_IMEX; c++)
        for (int m = LOC; m <= EXM; m++)
            for (int g = EXP; g <= IMP; g++) {
                double e0 = NAN, e1 = NAN, s0 = 0, s1 = INFINITY, sp[16], er[16];
                int k = 0;
                for (int i = 0; i < n; i++) {
                    const point *p = &pts[i];
                    if (p->c != (case_id)c || p->model != (lf_velocity_model)m || p->integ != (lf_integrator)g || p->kernel != 2 ||
                        p->cfl != 0.25 || p->fixed_dt > 0 || !p->ok || !(p->front_err > 0) || k == 16)
                        continue;
                    sp[k] = p->spacing, er[k] = p->front_err, k++;
                    if (p->spacing > s0)
                        s0 = p->spacing, e0 = p->front_err;
                    if (p->spacing < s1)
                        s1 = p->spacing, e1 = p->front_err;
                }
                if (k < 2)
                    continue;
                double order = case_observed_order(k, sp, er);
                printf("| %s | %s | %s | %d | %.2f %% -> %.2f %% | %.2f |\n", case_name[c], model_name[m], integ_name[g], k, 100 * e0,
                       100 * e1, order);
            }
}

/* The picture: tools/bench_svg.sh draws it from DIR/bench.csv (the same
 * script that draws docs/bench/error_vs_cost.svg). */
static void write_picture(const char *out)
{
    char cmd[4000];
    snprintf(cmd, sizeof cmd, "sh '%s/tools/bench_svg.sh' '%s/bench.csv' '%s/error_vs_cost.svg'", LAVAFLOW_SOURCE_ROOT, out, out);
    if (strchr(out, '\'') || system(cmd) != 0)
        fprintf(stderr, "lavaflow-bench: %s/error_vs_cost.svg: tools/bench_svg.sh failed\n", out);
}

/* --point CASE,MODEL,INTEGRATOR,SPACING[,KERNEL[,CFL[,DT]]]: one point of
 * one's own choosing. */
static bool parse_point(const char *arg, point *p)
{
    char buf[256], *save = NULL;
    snprintf(buf, sizeof buf, "%s", arg);
    *p = (point){ .kernel = 2, .cfl = 0.25 };
    int k = 0;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save), k++) {
        char *end;
        bool found = false;
        if (k == 0)
            for (int c = 0; c < CASE_COUNT; c++)
                if (!strcmp(tok, case_name[c]))
                    p->c = (case_id)c, found = true;
        if (k == 1)
            for (int m = LOC; m <= EXM; m++)
                if (!strcmp(tok, model_name[m]))
                    p->model = (lf_velocity_model)m, found = true;
        if (k == 2)
            for (int g = EXP; g <= LF_INTEGRATOR_AUTO; g++)
                if (!strcmp(tok, integ_name[g]))
                    p->integ = (lf_integrator)g, found = true;
        if (k >= 3 && k <= 6) {
            double v = strtod(tok, &end);
            if (*end || !(v >= 0) || (k < 6 && !(v > 0)))
                return false;
            *(k == 3 ? &p->spacing : k == 4 ? &p->kernel : k == 5 ? &p->cfl : &p->fixed_dt) = v;
            found = true;
        }
        if (!found)
            return false;
    }
    return k >= 4 && k <= 7;
}

/* mkdir -p DIR; the writes that follow report what went wrong. */
static void make_dirs(const char *dir)
{
    char p[1200];
    snprintf(p, sizeof p, "%s", dir);
    for (char *c = p + 1; *c; c++)
        if (*c == '/') {
            *c = '\0';
            mkdir(p, 0777);
            *c = '/';
        }
    mkdir(p, 0777);
}

int main(int argc, char **argv)
{
    tool_lavapipe_threads(); /* before any lf_context_create */
    bool quick = false, stability = true, sweep = true, no_profile = false;
    const char *only = NULL;
    static point given[16];
    int n_given = 0;
    long perf_n = 0;
    bool scaling = false, effects_only = false, edits_only = false, interact_only = false;
    const char *out = "out/bench";
    bool out_given = false;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick"))
            quick = true;
        else if (!strcmp(argv[i], "--no-stability"))
            stability = false;
        else if (!strcmp(argv[i], "--no-sweep"))
            sweep = false;
        else if (!strcmp(argv[i], "--no-profile"))
            no_profile = true;
        else if (!strcmp(argv[i], "--point") && i + 1 < argc) {
            if (n_given == 16 || !parse_point(argv[++i], &given[n_given])) {
                fprintf(stderr, "lavaflow-bench: --point: expected CASE,MODEL,INTEGRATOR,SPACING[,KERNEL[,CFL[,DT]]] "
                                "(at most 16), got '%s'\n", argv[i]);
                return 2;
            }
            n_given++;
        } else if (!strcmp(argv[i], "--only") && i + 1 < argc) {
            only = argv[++i];
            bool known = false;
            for (int c = 0; c < CASE_COUNT; c++)
                known |= !strcmp(case_name[c], only);
            if (!known) {
                fprintf(stderr, "lavaflow-bench: --only: no case '%s' (flux, volume, imex, sheet, thick, pond, thermal)\n", only);
                return 2;
            }
        }
        else if (!strcmp(argv[i], "--out") && i + 1 < argc)
            out = argv[++i], out_given = true;
        else if (!strcmp(argv[i], "--perf") && i + 1 < argc) {
            char *end;
            perf_n = strtol(argv[++i], &end, 10);
            if (*end || perf_n < 1 || perf_n > 16000000) {
                fprintf(stderr, "lavaflow-bench: --perf: expected a particle count in 1..16000000, got '%s'\n", argv[i]);
                return 2;
            }
        } else if (!strcmp(argv[i], "--scaling"))
            scaling = true;
        else if (!strcmp(argv[i], "--effects"))
            effects_only = true;
        else if (!strcmp(argv[i], "--edits"))
            edits_only = true;
        else if (!strcmp(argv[i], "--interact"))
            interact_only = true;
        else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            puts("usage: lavaflow-bench [--quick] [--out DIR] [--no-stability] [--no-sweep] [--no-profile] [--only CASE]\n"
                 "                      [--point CASE,MODEL,INTEGRATOR,SPACING[,KERNEL[,CFL[,DT]]]]...\n"
                 "       lavaflow-bench --perf N | --scaling | --effects | --edits | --interact\n"
                 "--perf N: particle-steps per second and ms per pass for N particles, and the\n"
                 "single-threaded C reference of the same step; --scaling: 8k..512k.\n"
                 "--effects: per-step GPU cost of one flow on 1x/4x/16x terrains and with each effect.\n"
                 "--edits: GPU time of a terrain edit against its area, on two map sizes.\n"
                 "--interact: GPU time of a point query of 1, 64 and 4096 points; a saved state's size and\n"
                 "its save and load times, at 20k particles.\n"
                 "Error against cost over models, integrators, spacing, kernel factor and step control,\n"
                 "and a stability map.\n"
                 "Writes DIR/bench.csv, DIR/passes.csv, DIR/stability.csv, DIR/error_vs_cost.svg;\n"
                 "--perf and --scaling write DIR/scaling.csv when --out is given.");
            return 0;
        } else {
            fprintf(stderr, "lavaflow-bench: unknown argument '%s' (see --help)\n", argv[i]);
            return 2;
        }
    }
    if (edits_only || interact_only) {
        bench P = { 0 };
        if (bench_context(&P.ctx) != LF_SUCCESS) {
            fprintf(stderr, "lavaflow-bench: no Vulkan device\n");
            return 1;
        }
        printf("lavaflow-bench %s on %s\n\n", edits_only ? "--edits" : "--interact", lf_context_device_name(P.ctx));
        int rc = edits_only ? edits(&P) : interact(&P);
        lf_context_destroy(&P.ctx);
        return rc;
    }
    if (effects_only) {
        bench P = { 0 };
        if (bench_context(&P.ctx) != LF_SUCCESS) {
            fprintf(stderr, "lavaflow-bench: no Vulkan device\n");
            return 1;
        }
        printf("lavaflow-bench --effects on %s\n\n", lf_context_device_name(P.ctx));
        int rc = effects(&P);
        lf_context_destroy(&P.ctx);
        return rc;
    }
    if (perf_n || scaling) {
        bench P = { 0 };
        if (bench_context(&P.ctx) != LF_SUCCESS) {
            fprintf(stderr, "lavaflow-bench: no Vulkan device\n");
            return 1;
        }
        if (out_given) {
            char path[1300];
            make_dirs(out);
            snprintf(path, sizeof path, "%s/scaling.csv", out);
            P.perf_csv = fopen(path, "w");
            if (!P.perf_csv) {
                fprintf(stderr, "lavaflow-bench: %s: cannot write\n", path);
                lf_context_destroy(&P.ctx);
                return 1;
            }
            fprintf(P.perf_csv, "particles,steps,ms_per_step_wall,gpu_ms_per_step,sort_ms,thickness_gradient_ms,velocity_ms,"
                                "cpu_ref_ms_per_step,speedup\n");
        }
        printf("lavaflow-bench --perf on %s: isothermal, green, 1 m spacing, 1 m layer\n\n", lf_context_device_name(P.ctx));
        if (perf_n)
            perf(&P, (uint32_t)perf_n, 32, true);
        else
            for (uint32_t n = 8192, k = 0; n <= 524288; n *= 2, k++)
                perf(&P, n, n > 200000 ? 8 : 32, k == 0);
        if (P.perf_csv)
            fclose(P.perf_csv);
        lf_context_destroy(&P.ctx);
        return 0;
    }
    make_dirs(out);
    bench B = { .no_profile = no_profile };
    if (bench_context(&B.ctx) != LF_SUCCESS) {
        fprintf(stderr, "lavaflow-bench: no Vulkan device\n");
        return 1;
    }
    char path[1300];
    snprintf(path, sizeof path, "%s/passes.csv", out);
    B.passes = fopen(path, "w");
    snprintf(path, sizeof path, "%s/bench.csv", out);
    FILE *csv = fopen(path, "w");
    if (!B.passes || !csv) {
        fprintf(stderr, "lavaflow-bench: %s: cannot write\n", out);
        return 1;
    }
    fprintf(B.passes, "point,case,model,integrator,spacing_m,kernel_factor,cfl,dt_s,pass,dispatches,gpu_ms,gpu_ms_per_sim_s\n");
    fprintf(csv, "case,model,integrator,spacing_m,kernel_factor,cfl,dt_s,particles,steps,sim_s,gpu_ms_per_sim_s,wall_s,front_err_rel,"
                 "front_err_first,front_err_last,thickness_err_rel,field_volume_err_rel,solver_iters,retries,implicit_steps,cpu_s,front_err_peer_rel\n");

    static point pts[MAX_POINTS];
    int n = !sweep ? 0 : n_given ? n_given : quick ? quick_sweep(pts) : full_sweep(pts);
    if (n_given)
        memcpy(pts, given, sizeof(point) * (size_t)n_given);
    if (only) { /* --only CASE: that case's points of the sweep */
        int m = 0;
        for (int i = 0; i < n; i++)
            if (!strcmp(case_name[pts[i].c], only))
                pts[m++] = pts[i];
        n = m;
    }
    double t_all = now_s();
    printf("lavaflow-bench on %s, %d points%s\n\n", lf_context_device_name(B.ctx), n, quick ? " (--quick)" : "");
    printf("| case | model | integrator | spacing m | kernel | dt control | particles | steps | implicit steps | iters/step | GPU ms / sim s | "
           "wall s | CPU s | front err | thickness err |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; i++) {
        point *p = &pts[i];
        run_point(&B, p);
        double iters = p->steps ? (double)p->iters / (double)p->steps : 0;
        fprintf(csv, "%s,%s,%s,%g,%g,%g,%g,%u,%llu,%g,%.6g,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%llu,%llu,%.4f,%.6g\n", case_name[p->c],
                model_name[p->model], integ_name[p->integ], p->spacing, p->kernel, p->cfl, p->fixed_dt, p->particles,
                (unsigned long long)p->steps, p->sim_s, p->ok ? p->gpu_ms / p->sim_s : NAN, p->wall_s, p->front_err, p->front_first,
                p->front_last, p->thick_err, p->volume_err, iters,
                (unsigned long long)p->retries, (unsigned long long)p->imp_steps, p->cpu_s, p->peer_err);
        fflush(csv);
        char thick[32] = "n/a", ctl[32]; /* the sheet has no thickness profile to compare */
        if (p->c != CASE_SHEET)
            snprintf(thick, sizeof thick, "%.2f %%", 100 * p->thick_err);
        if (p->fixed_dt > 0)
            snprintf(ctl, sizeof ctl, "dt = %g s", p->fixed_dt);
        else
            snprintf(ctl, sizeof ctl, "cfl %g", p->cfl);
        printf("| %s | %s | %s | %g | %g | %s | %u | %llu | %llu | %.1f | %.1f | %.2f | %.2f | %.2f %% | %s |\n", case_name[p->c],
               model_name[p->model], integ_name[p->integ], p->spacing, p->kernel, ctl, p->particles, (unsigned long long)p->steps,
               (unsigned long long)p->imp_steps, iters, p->ok ? p->gpu_ms / p->sim_s : NAN, p->wall_s, p->cpu_s, 100 * p->front_err, thick);
        fflush(stdout);
    }
    fclose(csv);
    fclose(B.passes);
    if (n) {
        print_orders(pts, n);
        printf("\nsweep wall time %.1f s\n", now_s() - t_all);
        write_picture(out);
    }

    if (stability) {
        snprintf(path, sizeof path, "%s/stability.csv", out);
        FILE *sf = fopen(path, "w");
        if (!sf) {
            fprintf(stderr, "lavaflow-bench: %s: cannot write\n", path);
            return 1;
        }
        fprintf(sf, "model,integrator,viscosity_pas,thickness_m,largest_stable_dt_s,dt_taken_s,refused,diffusive_bound_s,ratio\n");
        static const double mu_full[] = { 10, 1e2, 1e3, 1e4, 1e5, 1e6 }, mu_quick[] = { 10, 1e3, 1e6 };
        static const double Hs[] = { 0.5, 5.0 };
        const double *mus = quick ? mu_quick : mu_full;
        int nmu = quick ? 3 : 6;
        printf("\nStability map: largest stable fixed dt (s) over 40 steps of a uniform layer (bisection in log dt,\n"
               "1e-4..1e4 s), as the mean step that ran; * where refused solves were redone at half the step; in\n"
               "brackets dt / (l^2 / D), the explicit diffusive bound, D = rho g H^3 / 3 mu, l = 2 m\n\n");
        printf("| model | integrator | H m |");
        for (int k = 0; k < nmu; k++)
            printf(" mu = %g |", mus[k]);
        printf("\n|---|---|---|");
        for (int k = 0; k < nmu; k++)
            printf("---|");
        printf("\n");
        /* rows: local and green, explicit then implicit; then the other
         * models; --quick: local explicit only */
        static const struct { lf_velocity_model m; lf_integrator g; } rows[] = {
            { LF_VELOCITY_LOCAL, LF_INTEGRATOR_EXPLICIT },        { LF_VELOCITY_LOCAL, LF_INTEGRATOR_IMPLICIT },
            { LF_VELOCITY_GREEN, LF_INTEGRATOR_EXPLICIT },        { LF_VELOCITY_GREEN, LF_INTEGRATOR_IMPLICIT },
            { LF_VELOCITY_GREEN_SERIES, LF_INTEGRATOR_EXPLICIT }, { LF_VELOCITY_EXPLICIT, LF_INTEGRATOR_EXPLICIT },
        };
        const char *rows_env = getenv("LAVAFLOW_BENCH_ROWS"); /* e.g. "1,3": those rows only */
        for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
            if (quick && (rows[r].m != LF_VELOCITY_LOCAL || rows[r].g == IMP)) /* implicit probes: seconds each */
                continue;
            if (rows_env) {
                char key[8];
                snprintf(key, sizeof key, "%zu", r);
                bool listed = false;
                for (const char *c = rows_env; *c; c++)
                    if ((c == rows_env || c[-1] == ',') && !strncmp(c, key, strlen(key)) && (c[strlen(key)] == ',' || !c[strlen(key)]))
                        listed = true;
                if (!listed)
                    continue;
            }
            for (int h = 0; h < 2; h++) {
                printf("| %s | %s | %g |", model_name[rows[r].m], integ_name[rows[r].g], Hs[h]);
                for (int k = 0; k < nmu; k++) {
                    double taken;
                    uint32_t refused;
                    double dt = largest_stable_dt(&B, rows[r].m, rows[r].g, mus[k], Hs[h], rows[r].g == IMP ? 6 : quick ? 5 : 8,
                                                  &taken, &refused);
                    double D = 2700 * 9.81 * pow(Hs[h], 3) / (3 * mus[k]), bound = 4.0 / D;
                    fprintf(sf, "%s,%s,%g,%g,%.4g,%.4g,%u,%.4g,%.4g\n", model_name[rows[r].m], integ_name[rows[r].g], mus[k], Hs[h],
                            dt, taken, refused, bound, taken / bound);
                    fflush(sf);
                    if (dt >= 1e4)
                        printf(" >= 1e4 (%.2g) |", taken / bound);
                    else if (dt > 0)
                        printf(" %.3g (%.2g)%s |", taken, taken / bound, refused ? "*" : "");
                    else
                        printf(" < 1e-4 |");
                    fflush(stdout);
                }
                printf("\n");
            }
        }
        fclose(sf);
    }
    printf("\ntotal wall time %.1f s; outputs in %s\n", now_s() - t_all, out);
    lf_context_destroy(&B.ctx);
    return 0;
}
