/*
 * lavaflow-bench: what accuracy costs in time.
 *
 *   lavaflow-bench [--quick] [--out DIR] [--no-stability]
 *
 * Sweeps reference cases that have closed forms (docs/METHOD.md §9) over the
 * velocity model, particle spacing, kernel radius factor and CFL factor, and
 * records for every point the error against the closed form, the GPU time
 * per simulated second (timestamp queries, split per pass), the wall time,
 * the particle count and the steps. Then a stability map: the largest fixed
 * dt that stays stable, per model, over viscosities 10..1e6 Pa s at two
 * thicknesses. Writes DIR/bench.csv, DIR/passes.csv, DIR/stability.csv and
 * DIR/error_vs_cost.svg, and prints the tables as Markdown.
 *
 *   lavaflow-bench --perf N | --scaling [--out DIR]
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

static const char *const model_name[] = { "", "local", "green", "green_series", "explicit" };
static const char *const model_colour[] = { "", "#1f77b4", "#d62728", "#ff7f0e", "#2ca02c" };

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void log_cb(void *u, lf_log_level l, const char *m)
{
    if (l == LF_LOG_ERROR)
        fprintf(stderr, "lavaflow-bench: %s\n", m);
}

/* ---------------------------------------------------------------- cases */

typedef enum { CASE_FLUX, CASE_SHEET, CASE_THICK, CASE_COUNT } case_id;
static const char *const case_name[] = { "flux", "sheet", "thick" };

typedef struct point {
    case_id c;
    lf_velocity_model model;
    double spacing, kernel, cfl;
    /* results */
    uint32_t particles;
    uint64_t steps;
    double sim_s, gpu_ms, wall_s, front_err, thick_err;
    bool ok;
} point;

typedef struct bench {
    lf_context *ctx;
    FILE *passes;
    FILE *perf_csv; /* --perf / --scaling with --out: DIR/scaling.csv, a row per size */
    int n_points;
} bench;

typedef struct setup {
    lf_scene sc;
    lf_heightmap hm;
    double times[8];
    int n_times;
} setup;

/* Defaults, one vent and a flat side x side terrain of 1 m cells (hm->z to free). */
static void flat_scene(int side, uint32_t max_particles, lf_vent_desc vent, lf_scene *sc, lf_heightmap *hm)
{
    lf_scene_defaults(sc);
    *hm = (lf_heightmap){ .nx = side, .ny = side, .cell_m = 1.0 };
    hm->z = calloc((size_t)side * side, sizeof(float));
    sc->terrain.size_m[0] = sc->terrain.size_m[1] = side;
    sc->numerics.max_particles = max_particles;
    sc->n_vents = 1;
    sc->vents[0] = vent;
}

static void base_scene(setup *S, int side, const point *pt)
{
    flat_scene(side, 200000,
               (lf_vent_desc){ .x_m = side / 2.0, .y_m = side / 2.0, .radius_m = 3, .stop_s = INFINITY, .temperature_k = 1420 },
               &S->sc, &S->hm);
    S->sc.numerics.velocity_model = pt->model;
    S->sc.numerics.particle_spacing_m = pt->spacing;
    S->sc.numerics.kernel_radius_factor = pt->kernel;
    S->sc.numerics.cfl = pt->cfl;
}

static double betap(const lf_scene *sc) { return sc->lava.density_kgm3 * 9.81 / (3 * sc->lava.viscosity_pas); }

/* Huppert (1982) constant flux: front and the similarity profile F. */
static double flux_front(const lf_scene *sc, double t)
{
    double Q = sc->vents[0].rate_m3s;
    return 0.715 * pow(betap(sc) * Q * Q * Q, 0.125) * sqrt(t);
}
/* F(xi) of docs/METHOD.md §9; xi < 0.3 lies inside the finite vent and is left out. */
static const double flux_xi[] = { 0.3, 0.5, 0.7 };
static const double flux_F[] = { 1.133, 0.966, 0.790 };

static double volume_front(const lf_scene *sc, double t)
{
    double V = sc->vents[0].volume_m3;
    return 0.894 * pow(betap(sc) * V * V * V * t, 0.125);
}

/* The front of an axisymmetric current: along 180 rays from (x0, y0), the
 * farthest point whose texel holds lava, averaged over the rays. One ray is
 * quantised to the texels it crosses; the mean over directions is not, so
 * sub-cell errors stay visible. */
static double field_front(const lf_heightmap *hm, const float *f, double x0, double y0)
{
    double sum = 0, step = 0.1 * hm->cell_m;
    for (int a = 0; a < 180; a++) {
        double c = cos(2 * M_PI * a / 180), s = sin(2 * M_PI * a / 180), last = 0;
        for (double r = 0; r < hm->nx * hm->cell_m; r += step) {
            int i = (int)floor((x0 + r * c) / hm->cell_m), j = (int)floor((y0 + r * s) / hm->cell_m);
            if (i < 0 || j < 0 || i >= hm->nx || j >= hm->ny)
                break;
            if (f[(size_t)j * hm->nx + i] > 0)
                last = r;
        }
        sum += last;
    }
    return sum / 180;
}

/* Mean thickness in a ring r in [r0, r1). */
static double ring_mean(const lf_heightmap *hm, const float *f, double x0, double y0, double r0, double r1)
{
    double s = 0;
    int n = 0;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            double r = hypot(i + 0.5 - x0, j + 0.5 - y0);
            if (r >= r0 && r < r1) {
                s += f[(size_t)j * hm->nx + i];
                n++;
            }
        }
    return n ? s / n : 0;
}

/* Writes the point's per-pass rows to passes.csv; returns the total GPU ms. */
static double record_passes(bench *B, const point *pt, lf_sim *sim)
{
    lf_pass_report p[32];
    uint32_t n = lf_sim_passes(sim, p, 32);
    double total = 0;
    for (uint32_t i = 0; i < n && i < 32; i++) {
        total += p[i].gpu_ms;
        fprintf(B->passes, "%d,%s,%s,%g,%g,%g,%s,%llu,%.6g,%.6g\n", B->n_points, case_name[pt->c], model_name[pt->model],
                pt->spacing, pt->kernel, pt->cfl, p[i].name, (unsigned long long)p[i].dispatches, p[i].gpu_ms,
                pt->sim_s > 0 ? p[i].gpu_ms / pt->sim_s : 0);
    }
    return total;
}

static void run_point(bench *B, point *pt)
{
    setup S;
    memset(&S, 0, sizeof S);
    double x0, y0;
    if (pt->c == CASE_FLUX) {
        base_scene(&S, 64, pt);
        S.sc.vents[0].rate_m3s = 1.0;
        S.sc.vents[0].radius_m = 1.5;
        S.sc.lava.viscosity_pas = 1500;
        static const double t[] = { 20, 40, 80, 140, 200 };
        memcpy(S.times, t, sizeof t);
        S.n_times = 5;
    } else if (pt->c == CASE_THICK) {
        /* a column 8 m deep on a 2 m kernel: thick (k l < 1), where the
         * Green's kernel departs from the local law and from Huppert */
        base_scene(&S, 96, pt);
        S.sc.vents[0].radius_m = 8;
        S.sc.vents[0].volume_m3 = M_PI * 64 * 8;
        S.sc.lava.viscosity_pas = 1000;
        static const double t[] = { 20, 40, 80, 140, 200 };
        memcpy(S.times, t, sizeof t);
        S.n_times = 5;
    } else {
        base_scene(&S, 100, pt);
        for (int j = 0; j < S.hm.ny; j++)
            for (int i = 0; i < S.hm.nx; i++)
                S.hm.z[(size_t)j * S.hm.nx + i] = (float)(tan(6 * M_PI / 180) * (100 - (i + 0.5)));
        S.sc.vents[0] = (lf_vent_desc){ .x_m = 35, .y_m = 50, .radius_m = 22, .volume_m3 = M_PI * 484 * 2.0, .stop_s = INFINITY, .temperature_k = 1420 };
        S.sc.lava.viscosity_pas = 1e4;
        static const double t[] = { 1, 2, 5 };
        memcpy(S.times, t, sizeof t);
        S.n_times = 3;
    }
    x0 = S.sc.vents[0].x_m;
    y0 = S.sc.vents[0].y_m;
    size_t nt = (size_t)S.hm.nx * S.hm.ny;
    float *field = malloc(nt * sizeof(float));
    lf_particle *pp = malloc(sizeof(lf_particle) * S.sc.numerics.max_particles);
    lf_sim *sim = NULL;
    pt->ok = field && pp &&
             lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &S.sc, .terrain = &S.hm, .profile = true }, &sim) == LF_SUCCESS;
    double t0 = now_s(), e2 = 0;
    int ne = 0;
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
        double err;
        if (pt->c == CASE_SHEET) {
            /* interior mean u against rho g h^2 sin(theta) / (3 mu) at each particle's h */
            double cx = 0, cy = 0, got = 0, want = 0, s = sin(6 * M_PI / 180);
            for (uint32_t i = 0; i < np; i++)
                cx += pp[i].x_m / np, cy += pp[i].y_m / np;
            for (uint32_t i = 0; i < np; i++)
                if (hypot(pp[i].x_m - cx, pp[i].y_m - cy) < 8) {
                    got += pp[i].u_ms;
                    want += S.sc.lava.density_kgm3 * 9.81 * pp[i].thickness_m * pp[i].thickness_m * s / (3 * S.sc.lava.viscosity_pas);
                }
            err = want > 0 ? got / want - 1 : 1;
        } else {
            double want = pt->c == CASE_FLUX ? flux_front(&S.sc, t) : volume_front(&S.sc, t);
            err = field_front(&S.hm, field, x0, y0) / want - 1;
        }
        if (getenv("LAVAFLOW_BENCH_DEBUG"))
            fprintf(stderr, "  %s %s t=%g err %+.4f\n", case_name[pt->c], model_name[pt->model], t, err);
        e2 += err * err;
        ne++;
    }
    pt->wall_s = now_s() - t0;
    pt->sim_s = S.times[S.n_times - 1];
    pt->front_err = ne ? sqrt(e2 / ne) : NAN;
    pt->thick_err = NAN;
    if (pt->ok && pt->c != CASE_SHEET) {
        /* thickness profile at the last time, ring means against the closed form */
        double t = pt->sim_s, d2 = 0;
        int n = 0;
        double rN = pt->c == CASE_FLUX ? flux_front(&S.sc, t) : volume_front(&S.sc, t);
        for (int k = 0; k < (pt->c == CASE_FLUX ? 3 : 6); k++) {
            double xi = pt->c == CASE_FLUX ? flux_xi[k] : 0.1 + 0.15 * k, want;
            if (pt->c == CASE_FLUX)
                want = pow(rN * rN / (betap(&S.sc) * t), 1.0 / 3) * flux_F[k];
            else
                want = pow(3 * rN * rN / (16 * betap(&S.sc) * t), 1.0 / 3) * pow(1 - xi * xi, 1.0 / 3);
            double got = ring_mean(&S.hm, field, x0, y0, (xi - 0.05) * rN, (xi + 0.05) * rN);
            d2 += (got / want - 1) * (got / want - 1);
            n++;
        }
        pt->thick_err = sqrt(d2 / n);
    }
    pt->gpu_ms = pt->ok ? record_passes(B, pt, sim) : 0;
    B->n_points++;
    lf_sim_destroy(&sim);
    free(S.hm.z);
    free(field);
    free(pp);
}

/* ---------------------------------------------------------------- stability map */

/* Particle-scale roughness of the interior (r < 10 m): the RMS relative
 * deviation of particle thickness from its mean; and the interior count. */
static double roughness(const lf_particle *p, uint32_t n, int *count)
{
    double s = 0, s2 = 0;
    int k = 0;
    for (uint32_t i = 0; i < n; i++)
        if (hypot(p[i].x_m - 24, p[i].y_m - 24) < 10) {
            double h = p[i].thickness_m;
            if (!isfinite(h) || !isfinite(p[i].u_ms))
                return INFINITY;
            s += h, s2 += h * h, k++;
        }
    *count = k;
    if (!k)
        return INFINITY;
    double m = s / k;
    return sqrt(fmax(s2 / k - m * m, 0)) / m;
}

/* A uniform layer of thickness H and radius 18 m on flat ground, run for 40
 * steps at a fixed dt. Stable when the interior (10 m around the centre,
 * where the layer is flat and at rest) keeps its particles and its thickness
 * roughness does not grow beyond twice the initial one plus 5 %: an unstable
 * step turns particle-scale noise into spikes and scatters the particles;
 * the edge slumps either way and is not judged. */
static bool stable_at(bench *B, lf_velocity_model m, double mu, double H, double dt)
{
    lf_scene sc;
    lf_heightmap hm;
    flat_scene(48, 4000,
               (lf_vent_desc){ .x_m = 24, .y_m = 24, .radius_m = 18, .volume_m3 = M_PI * 324 * H, .stop_s = INFINITY, .temperature_k = 1420 },
               &sc, &hm);
    sc.numerics.velocity_model = m;
    sc.numerics.fixed_dt_s = dt;
    sc.lava.viscosity_pas = mu;
    sc.lava.viscosity_max_pas = fmax(mu, 1e9);
    lf_sim *sim = NULL;
    lf_particle *p = malloc(sizeof *p * 4000);
    bool ok = p && lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &sim) == LF_SUCCESS;
    uint32_t np = 0;
    int n0 = 0, n1 = 0;
    double r0 = INFINITY, r1 = INFINITY;
    if (ok && lf_sim_advance_to(sim, dt) == LF_SUCCESS && lf_sim_read(sim, NULL, p, 4000, &np) == LF_SUCCESS)
        r0 = roughness(p, np, &n0);
    if (ok && lf_sim_advance_to(sim, 40 * dt) == LF_SUCCESS && lf_sim_read(sim, NULL, p, 4000, &np) == LF_SUCCESS)
        r1 = roughness(p, np, &n1);
    int n_expected = (int)(M_PI * 100); /* particles within 10 m at unit spacing */
    bool stable = isfinite(r0) && isfinite(r1) && r1 <= 2 * r0 + 0.05 && n0 >= 0.8 * n_expected && n1 >= 0.8 * n_expected;
    lf_sim_destroy(&sim);
    free(hm.z);
    free(p);
    return stable;
}

/* Bisection in log dt over [1e-4, 1e4] s. */
static double largest_stable_dt(bench *B, lf_velocity_model m, double mu, double H, int iters)
{
    double lo = log10(1e-4), hi = log10(1e4);
    if (stable_at(B, m, mu, H, pow(10, hi)))
        return pow(10, hi);
    if (!stable_at(B, m, mu, H, pow(10, lo)))
        return 0;
    for (int k = 0; k < iters; k++) {
        double mid = 0.5 * (lo + hi);
        if (stable_at(B, m, mu, H, pow(10, mid)))
            lo = mid;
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
    sc.lava.viscosity_pas = 1e4;
    lf_sim *sim = NULL;
    if (lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm, .profile = true }, &sim) != LF_SUCCESS) {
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
    sc.effects.thermal = thermal;
    sc.effects.solidify = solidify;
    sc.thermal.solidus_k = 1410; /* some of it freezes within the minute */
    lf_sim *sim = NULL;
    bool ok = lf_sim_create(B->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm, .profile = true }, &sim) == LF_SUCCESS &&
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

/* ---------------------------------------------------------------- outputs */

/* Error against cost, one panel per case, log-log, the Pareto front drawn. */
static void write_svg(const char *path, const point *pts, int n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return;
    const int W = 360, H = 300, ml = 60, mb = 45, mt = 30;
    fprintf(f, "<svg xmlns='http://www.w3.org/2000/svg' width='%d' height='%d' font-family='sans-serif' font-size='11'>\n",
            W * CASE_COUNT, H + 40);
    fprintf(f, "<rect width='100%%' height='100%%' fill='white'/>\n");
    for (int c = 0; c < CASE_COUNT; c++) {
        double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
        for (int i = 0; i < n; i++)
            if (pts[i].c == (case_id)c && pts[i].ok && pts[i].gpu_ms > 0 && pts[i].front_err > 0) {
                double x = log10(pts[i].gpu_ms / pts[i].sim_s), y = log10(pts[i].front_err);
                x0 = fmin(x0, x), x1 = fmax(x1, x), y0 = fmin(y0, y), y1 = fmax(y1, y);
            }
        if (x0 > x1)
            continue;
        x0 = floor(x0 * 2) / 2, x1 = ceil(x1 * 2) / 2 + (x1 - x0 < 0.5 ? 0.5 : 0);
        y0 = floor(y0 * 2) / 2, y1 = ceil(y1 * 2) / 2 + (y1 - y0 < 0.5 ? 0.5 : 0);
        int ox = c * W;
#define PX(x) (ox + ml + ((x) - x0) / (x1 - x0) * (W - ml - 15))
#define PY(y) (mt + (1 - ((y) - y0) / (y1 - y0)) * (H - mt - mb))
        fprintf(f, "<text x='%d' y='18' font-size='13' font-weight='bold'>%s</text>\n", ox + ml, case_name[c]);
        fprintf(f, "<rect x='%d' y='%d' width='%d' height='%d' fill='none' stroke='#888'/>\n", ox + ml, mt, W - ml - 15, H - mt - mb);
        for (double x = x0; x <= x1 + 1e-9; x += 0.5)
            fprintf(f, "<text x='%.1f' y='%d' text-anchor='middle'>%.3g</text>\n", PX(x), H - mb + 14, pow(10, x));
        for (double y = y0; y <= y1 + 1e-9; y += 0.5)
            fprintf(f, "<text x='%d' y='%.1f' text-anchor='end'>%.2g</text>\n", ox + ml - 4, PY(y) + 4, pow(10, y));
        fprintf(f, "<text x='%d' y='%d' text-anchor='middle'>GPU ms per simulated s</text>\n", ox + ml + (W - ml) / 2, H - 8);
        fprintf(f, "<text transform='translate(%d,%d) rotate(-90)' text-anchor='middle'>rel. error (RMS over t)</text>\n", ox + 14,
                mt + (H - mt - mb) / 2);
        /* Pareto front: no other point is both cheaper and more accurate */
        int order[256], m = 0;
        for (int i = 0; i < n && m < 256; i++)
            if (pts[i].c == (case_id)c && pts[i].ok && pts[i].gpu_ms > 0 && pts[i].front_err > 0) {
                bool dominated = false;
                for (int j = 0; j < n; j++)
                    if (j != i && pts[j].c == (case_id)c && pts[j].ok && pts[j].gpu_ms > 0 &&
                        pts[j].gpu_ms / pts[j].sim_s <= pts[i].gpu_ms / pts[i].sim_s && pts[j].front_err < pts[i].front_err)
                        dominated = true;
                if (!dominated)
                    order[m++] = i;
            }
        for (int a = 0; a < m; a++) /* sort by cost */
            for (int b = a + 1; b < m; b++)
                if (pts[order[b]].gpu_ms / pts[order[b]].sim_s < pts[order[a]].gpu_ms / pts[order[a]].sim_s) {
                    int t = order[a];
                    order[a] = order[b];
                    order[b] = t;
                }
        fprintf(f, "<polyline fill='none' stroke='black' stroke-dasharray='4,3' points='");
        for (int a = 0; a < m; a++)
            fprintf(f, "%.1f,%.1f ", PX(log10(pts[order[a]].gpu_ms / pts[order[a]].sim_s)), PY(log10(pts[order[a]].front_err)));
        fprintf(f, "'/>\n");
        for (int i = 0; i < n; i++)
            if (pts[i].c == (case_id)c && pts[i].ok && pts[i].gpu_ms > 0 && pts[i].front_err > 0)
                fprintf(f, "<circle cx='%.1f' cy='%.1f' r='%.1f' fill='%s' fill-opacity='0.8'><title>%s s=%g eta=%g cfl=%g</title></circle>\n",
                        PX(log10(pts[i].gpu_ms / pts[i].sim_s)), PY(log10(pts[i].front_err)), 2 + 4 / pts[i].spacing / 2,
                        model_colour[pts[i].model], model_name[pts[i].model], pts[i].spacing, pts[i].kernel, pts[i].cfl);
#undef PX
#undef PY
    }
    for (int m = 1; m <= 4; m++)
        fprintf(f, "<circle cx='%d' cy='%d' r='5' fill='%s'/><text x='%d' y='%d'>%s</text>\n", 70 + 110 * (m - 1), H + 25,
                model_colour[m], 78 + 110 * (m - 1), H + 29, model_name[m]);
    fprintf(f, "<text x='%d' y='%d'>dashed: Pareto front; larger dots: finer spacing</text>\n", 70 + 440, H + 29);
    fprintf(f, "</svg>\n");
    fclose(f);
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
    bool quick = false, stability = true;
    long perf_n = 0;
    bool scaling = false, effects_only = false;
    const char *out = "out/bench";
    bool out_given = false;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick"))
            quick = true;
        else if (!strcmp(argv[i], "--no-stability"))
            stability = false;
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
        else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            puts("usage: lavaflow-bench [--quick] [--out DIR] [--no-stability]\n"
                 "       lavaflow-bench --perf N | --scaling | --effects\n"
                 "--perf N: particle-steps per second and ms per pass for N particles, and the\n"
                 "single-threaded C reference of the same step; --scaling: 8k..512k.\n"
                 "--effects: per-step GPU cost of one flow on 1x/4x/16x terrains and with each effect.\n"
                 "Error against cost over models, spacing, kernel factor and CFL, and a stability map.\n"
                 "Writes DIR/bench.csv, DIR/passes.csv, DIR/stability.csv, DIR/error_vs_cost.svg;\n"
                 "--perf and --scaling write DIR/scaling.csv when --out is given.");
            return 0;
        } else {
            fprintf(stderr, "lavaflow-bench: unknown argument '%s' (see --help)\n", argv[i]);
            return 2;
        }
    }
    if (effects_only) {
        bench P = { 0 };
        if (lf_context_create(&(lf_context_desc){ .log = log_cb }, &P.ctx) != LF_SUCCESS) {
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
        if (lf_context_create(&(lf_context_desc){ .log = log_cb }, &P.ctx) != LF_SUCCESS) {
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
    bench B = { 0 };
    if (lf_context_create(&(lf_context_desc){ .log = log_cb }, &B.ctx) != LF_SUCCESS) {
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
    fprintf(B.passes, "point,case,model,spacing_m,kernel_factor,cfl,pass,dispatches,gpu_ms,gpu_ms_per_sim_s\n");
    fprintf(csv, "case,model,spacing_m,kernel_factor,cfl,particles,steps,sim_s,gpu_ms_per_sim_s,wall_s,front_err_rel,thickness_err_rel\n");

    /* the sweep: every model on every case; spacing on the flux case; kernel
     * factor and CFL around the defaults (2, 0.25) */
    point pts[256];
    int n = 0;
    static const double sp_full[] = { 1.0, 0.7, 0.5 }, sp_quick[] = { 1.0, 0.7 };
    static const double k_full[] = { 1.5, 2.5 }, cfl_full[] = { 0.1, 0.5 };
    for (int m = LF_VELOCITY_LOCAL; m <= LF_VELOCITY_EXPLICIT; m++) {
        int nsp = quick && m == LF_VELOCITY_EXPLICIT ? 1 : quick ? 2 : 3; /* explicit: 20x the steps */
        for (int k = 0; k < nsp; k++)
            pts[n++] = (point){ CASE_FLUX, (lf_velocity_model)m, quick ? sp_quick[k] : sp_full[k], 2.0, 0.25 };
        pts[n++] = (point){ CASE_THICK, (lf_velocity_model)m, 1.0, 2.0, 0.25 };
        pts[n++] = (point){ CASE_SHEET, (lf_velocity_model)m, 1.0, 2.0, 0.25 };
        if (!quick) {
            pts[n++] = (point){ CASE_THICK, (lf_velocity_model)m, 0.7, 2.0, 0.25 };
            for (int k = 0; k < 2; k++) {
                pts[n++] = (point){ CASE_FLUX, (lf_velocity_model)m, 1.0, k_full[k], 0.25 };
                pts[n++] = (point){ CASE_FLUX, (lf_velocity_model)m, 1.0, 2.0, cfl_full[k] };
            }
        }
    }
    double t_all = now_s();
    printf("lavaflow-bench on %s, %d points%s\n\n", lf_context_device_name(B.ctx), n, quick ? " (--quick)" : "");
    printf("| case | model | spacing m | kernel | cfl | particles | steps | GPU ms / sim s | wall s | front err | thickness err |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; i++) {
        point *p = &pts[i];
        run_point(&B, p);
        fprintf(csv, "%s,%s,%g,%g,%g,%u,%llu,%g,%.6g,%.4f,%.6g,%.6g\n", case_name[p->c], model_name[p->model], p->spacing, p->kernel,
                p->cfl, p->particles, (unsigned long long)p->steps, p->sim_s, p->ok ? p->gpu_ms / p->sim_s : NAN, p->wall_s,
                p->front_err, p->thick_err);
        fflush(csv);
        char thick[32] = "n/a"; /* the sheet has no thickness profile to compare */
        if (p->c != CASE_SHEET)
            snprintf(thick, sizeof thick, "%.2f %%", 100 * p->thick_err);
        printf("| %s | %s | %g | %g | %g | %u | %llu | %.1f | %.2f | %.2f %% | %s |\n", case_name[p->c], model_name[p->model],
               p->spacing, p->kernel, p->cfl, p->particles, (unsigned long long)p->steps, p->ok ? p->gpu_ms / p->sim_s : NAN,
               p->wall_s, 100 * p->front_err, thick);
        fflush(stdout);
    }
    fclose(csv);
    fclose(B.passes);
    snprintf(path, sizeof path, "%s/error_vs_cost.svg", out);
    write_svg(path, pts, n);

    if (stability) {
        snprintf(path, sizeof path, "%s/stability.csv", out);
        FILE *sf = fopen(path, "w");
        fprintf(sf, "model,viscosity_pas,thickness_m,largest_stable_dt_s,diffusive_bound_s,ratio\n");
        static const double mu_full[] = { 10, 1e2, 1e3, 1e4, 1e5, 1e6 }, mu_quick[] = { 10, 1e3, 1e6 };
        static const double Hs[] = { 0.5, 5.0 };
        const double *mus = quick ? mu_quick : mu_full;
        int nmu = quick ? 3 : 6;
        printf("\nStability map: largest stable fixed dt (s) over 40 steps of a uniform layer (bisection in log dt,\n"
               "1e-4..1e4 s); in brackets dt / (l^2 / D), the explicit diffusive bound, D = rho g H^3 / 3 mu, l = 2 m\n\n");
        printf("| model | H m |");
        for (int k = 0; k < nmu; k++)
            printf(" mu = %g |", mus[k]);
        printf("\n|---|---|");
        for (int k = 0; k < nmu; k++)
            printf("---|");
        printf("\n");
        for (int m = LF_VELOCITY_LOCAL; m <= LF_VELOCITY_EXPLICIT; m++)
            for (int h = 0; h < 2; h++) {
                printf("| %s | %g |", model_name[m], Hs[h]);
                for (int k = 0; k < nmu; k++) {
                    double dt = largest_stable_dt(&B, (lf_velocity_model)m, mus[k], Hs[h], quick ? 5 : 8);
                    double D = 2700 * 9.81 * pow(Hs[h], 3) / (3 * mus[k]), bound = 4.0 / D;
                    fprintf(sf, "%s,%g,%g,%.4g,%.4g,%.4g\n", model_name[m], mus[k], Hs[h], dt, bound, dt / bound);
                    if (dt > 0)
                        printf(" %.3g (%.2g) |", dt, dt / bound);
                    else
                        printf(" < 1e-4 |");
                    fflush(stdout);
                }
                printf("\n");
            }
        fclose(sf);
    }
    printf("\ntotal wall time %.1f s; outputs in %s\n", now_s() - t_all, out);
    lf_context_destroy(&B.ctx);
    return 0;
}
