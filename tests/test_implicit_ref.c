/* The CPU reference of the implicit thickness step (src/ref/ref_implicit.c),
 * each part against an expectation it does not compute itself:
 *   operator: the corrected gradient is exact on a linear field; the
 *     diagonal equals a probe of the residual; u'(h) equals the reference's
 *     gradient and velocity passes; for small dt the solved h' is the
 *     thickness the particles really have after moving by the explicit
 *     velocities (a brute-force sum), to O(dt^2);
 *   solvers: relaxed Jacobi and BiCGStab, iterations to 1e-6 printed;
 *   step: volume unchanged, positions finite; Huppert's constant-volume
 *     front (METHOD.md 9) at dt up to 5 s, against the explicit steps;
 *   a smooth 5 m mound at a fixed dt of 100x the explicit diffusive bound:
 *     every solve converges, the largest thickness never rises, no NaN.
 * CPU only: no device.
 *   usage: test_implicit_ref [positions|difference|summation|corrected_sum [max_move [mound_move]]]
 *   (the gradient form, default positions; the Huppert runs' motion limit
 *   per step in kernel radii, default 0.5; the mound's, default a fixed dt) */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ref/ref.h"
#include "lf_kernels.h"
#include "testutil.h"
#include "cases.h"

typedef struct world {
    SimParams prm;
    lf_ref r;
    float *terrain;
    Particle *a, *b; /* before the sort, sorted */
    uint32_t n_all;
    uint32_t *idx;
    double t;
} world;

/* A flat (or tilted: z = slope x) terrain of nx x ny cells of `cell`, and
 * at its centre either a released column of volume V in a disc of radius r0,
 * placed as emit.comp places a release (Vogel spiral), spacing s; or (mound)
 * a smooth mound h = V (1 - r^2 / r0^2)^2 on a square lattice of spacing s. */
static void world_init_shape(world *w, int nx, int ny, float cell, float slope, float s, float V, float r0, float mu, uint32_t model,
                             int mound)
{
    memset(w, 0, sizeof *w);
    SimParams *p = &w->prm;
    p->tnx = (uint32_t)nx, p->tny = (uint32_t)ny, p->tcell = cell;
    p->width = nx * cell, p->height = ny * cell;
    p->eta = 2.0f;
    p->l_ref = p->eta * s, p->l_cap = 8 * p->eta * s, p->l_min = 0.1f * p->eta * s;
    p->ncells_max = (uint32_t)(LF_MAX_LEVELS * (ceil(p->width / p->l_ref) + 2) * (ceil(p->height / p->l_ref) + 2));
    p->rho = 2750, p->g = 9.81f, p->beta = 2.5f;
    p->velocity_model = model;
    p->visc_model = LF_VISC_CONSTANT, p->mu0 = mu, p->mu_max = 1e9f;
    p->cfl = 0.25f, p->max_dt = 1e4f;
    uint32_t n = (uint32_t)lround(M_PI * r0 * r0 / (s * s));
    if (mound)
        n = (uint32_t)(4 * r0 * r0 / (s * s)) + 8;
    p->max_particles = n;
    w->terrain = malloc(sizeof(float) * nx * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            w->terrain[j * nx + i] = slope * (i + 0.5f) * cell;
    w->r.prm = &w->prm;
    w->r.terrain = w->terrain;
    w->r.tgrad = malloc(sizeof(float) * 2 * (nx + 1) * (ny + 1));
    lf_ref_terrain_gradient(p, w->terrain, w->r.tgrad);
    w->r.cell_start = malloc(sizeof(uint32_t) * (p->ncells_max + 2));
    w->a = calloc(n, sizeof(Particle));
    w->b = calloc(n, sizeof(Particle));
    w->idx = malloc(sizeof(uint32_t) * n);
    w->r.aux = malloc(8 * (size_t)n);
    w->r.grad = malloc(16 * (size_t)n);
    w->r.vel = malloc(16 * (size_t)n);
    uint32_t m = 0;
    int side = (int)ceilf(r0 / s);
    for (int jy = -side; mound && jy <= side; jy++)
        for (int jx = -side; jx <= side; jx++) {
            float x = (jx + 0.5f) * s, y = (jy + 0.5f) * s, q = (x * x + y * y) / (r0 * r0);
            float hh = V * (1 - q) * (1 - q);
            if (hh < 0.05f * V || m >= n)
                continue;
            w->a[m] = (Particle){ .x = 0.5f * p->width + x, .y = 0.5f * p->height + y, .V = hh * s * s, .T = 1420,
                                  .l = p->l_ref, .l_want = p->l_ref, .id = m };
            m++;
        }
    if (mound)
        n = m;
    for (uint32_t k = 0; k < n; k++) {
        float rr = r0 * sqrtf((k + 0.5f) / n), ang = k * 2.39996322972865332f;
        if (!mound)
            w->a[k] = (Particle){ .x = 0.5f * p->width + rr * cosf(ang), .y = 0.5f * p->height + rr * sinf(ang), .V = V / n, .T = 1420,
                                  .l = p->l_ref, .l_want = p->l_ref, .id = k };
        uint32_t bits;
        memcpy(&bits, &p->l_ref, 4);
        w->r.st.lmax_bits = bits;
        w->r.st.lhist[lf_lhist_bin(p->l_ref, p->l_min)]++;
    }
    w->n_all = n;
}

static void world_init(world *w, int nx, int ny, float cell, float slope, float s, float V, float r0, float mu, uint32_t model)
{
    world_init_shape(w, nx, ny, cell, slope, s, V, r0, mu, model, 0);
}

static void world_free(world *w)
{
    free(w->terrain), free(w->r.tgrad), free(w->r.cell_start), free(w->a), free(w->b), free(w->idx);
    free(w->r.aux), free(w->r.grad), free(w->r.vel);
}

/* The start of a step: grid, sort, the two thickness passes. */
static void world_prepare(world *w)
{
    float box[4];
    lf_ref_box(w->a, w->n_all, box);
    lf_ref_grid_size(&w->prm, box, &w->r.st);
    w->r.count = lf_ref_sort(&w->prm, &w->r.st, w->a, w->n_all, w->b, w->r.cell_start, w->idx);
    w->r.p = w->b;
    lf_ref_thickness(&w->r, 0);
    lf_ref_thickness(&w->r, 1);
}

/* After advect: the moved particles become the next step's input. */
static void world_swap(world *w)
{
    Particle *t = w->a;
    w->a = w->b;
    w->b = t;
    w->n_all = w->r.count;
}

/* The front as test_validation reads it: the largest distance from the
 * release centre of a texel with lava in the gridded thickness (lf_ref_field
 * of the sorted particles, their h and l). */
static double world_front(world *w)
{
    uint32_t n = w->r.count;
    float *hl = malloc(16 * (size_t)(n ? n : 1)), *field = malloc(8 * (size_t)w->prm.tnx * w->prm.tny);
    for (uint32_t i = 0; i < n; i++)
        hl[4 * i] = w->r.p[i].h, hl[4 * i + 1] = w->r.p[i].l, hl[4 * i + 2] = hl[4 * i + 3] = 0;
    lf_ref_field(&w->r, hl, field, NULL);
    double rmax = 0, c = w->prm.tcell;
    for (uint32_t j = 0; j < w->prm.tny; j++)
        for (uint32_t i = 0; i < w->prm.tnx; i++)
            if (field[2 * ((size_t)j * w->prm.tnx + i)] > 0)
                rmax = fmax(rmax, hypot((i + 0.5) * c - 0.5 * w->prm.width, (j + 0.5) * c - 0.5 * w->prm.height));
    free(hl), free(field);
    return rmax;
}

static double max_h(const world *w)
{
    double m = 0;
    for (uint32_t i = 0; i < w->r.count; i++)
        m = isnan(m) || isnan(w->r.p[i].h) ? NAN : fmax(m, w->r.p[i].h);
    return m;
}

/* Thickness by direct summation over all particle pairs, kernel radii held:
 * the thickness particles at positions (x, y) have. */
static void brute_thickness(const Particle *p, const float *x, const float *y, uint32_t n, double *h)
{
    for (uint32_t i = 0; i < n; i++) {
        double s = 0;
        for (uint32_t j = 0; j < n; j++)
            s += p[j].V * lf_wendland(hypotf(x[i] - x[j], y[i] - y[j]), 0.5f * (p[i].l + p[j].l));
        h[i] = s;
    }
}

/* The reference's explicit velocity pass on the operator's gradient at h' = h. */
static void explicit_velocity(world *w, const lf_ref_imp *s, const float *h)
{
    uint32_t n = w->r.count;
    float *gs = malloc(8 * (size_t)n);
    lf_ref_imp_grad(s, h, gs);
    for (uint32_t i = 0; i < n; i++) {
        const Particle *p = &w->r.p[i];
        float c = w->prm.beta * p->h * p->h * p->h * w->prm.rho * w->prm.g / (3 * w->prm.mu0);
        float *g = &w->r.grad[4 * i];
        g[0] = gs[2 * i], g[1] = gs[2 * i + 1], g[2] = c * gs[2 * i], g[3] = c * gs[2 * i + 1];
    }
    lf_ref_velocity(&w->r);
    free(gs);
}

static float mound_move = -1; /* the mound's motion limit per step, kernel radii; < 0: a fixed dt of 100x the bound */
static lf_ref_solve krylov = { .solver = LF_REF_SOLVE_BICGSTAB, .max_iter = 500, .tol = 1e-6f, .precondition = 1, .max_move = 0.5f };

/* ---------------------------------------------------------------- operator */

static void check_operator(uint32_t model, const char *name)
{
    world w;
    /* Huppert's initial column on a tilted bed, so grad b enters */
    world_init(&w, 60, 60, 0.5f, 0.05f, 0.5f, 800, 6, 2e4f, model);
    world_prepare(&w);
    uint32_t n = w.r.count;
    float *h = malloc(4 * n), *hp = malloc(4 * n), *res = malloc(4 * n), *dg = malloc(4 * n), *u = malloc(8 * n), *gs = malloc(8 * n);
    for (uint32_t i = 0; i < n; i++)
        h[i] = w.r.p[i].h;

    /* the corrected difference gradient is exact on a linear field (grad b
     * of the tilt added) wherever L_i is regular */
    lf_ref_solve lin = krylov;
    lin.gradient = LF_REF_GRAD_DIFFERENCE;
    lf_ref_imp *s = lf_ref_imp_create(&w.r, 1.0f, &lin);
    REQUIRE(s != NULL);
    for (uint32_t i = 0; i < n; i++)
        hp[i] = 2.0f + 0.3f * w.r.p[i].x - 0.2f * w.r.p[i].y;
    lf_ref_imp_grad(s, hp, gs);
    uint32_t exact = 0;
    for (uint32_t i = 0; i < n; i++)
        exact += hypot(gs[2 * i] - 0.05 - 0.3, gs[2 * i + 1] + 0.2) < 1e-3;
    uint32_t unc = lf_ref_imp_uncorrected(s);
    printf("%s: corrected gradient of a linear field: %u of %u exact to 1e-3 (%u fall back to the plain sum)\n", name, exact, n, unc);
    REQUIRE(exact + unc >= n);
    lf_ref_imp_destroy(s);

    /* the corrected summation at h' = h is the gradient pass: u'(h) must be
     * the reference's gradient and velocity passes, untouched */
    lin.gradient = LF_REF_GRAD_CORRECTED_SUM;
    s = lf_ref_imp_create(&w.r, 1.0f, &lin);
    lf_ref_imp_velocity(s, h, u);
    lf_ref_gradient(&w.r);
    lf_ref_velocity(&w.r);
    double du = 0, umax = 0;
    for (uint32_t i = 0; i < n; i++) {
        du = fmax(du, hypot(u[2 * i] - w.r.vel[4 * i], u[2 * i + 1] - w.r.vel[4 * i + 1]));
        umax = fmax(umax, hypot(w.r.vel[4 * i], w.r.vel[4 * i + 1]));
    }
    printf("%s: corrected summation: u'(h) vs the gradient and velocity passes: max |du| / max |u| = %.2e\n", name, du / umax);
    REQUIRE(du / umax < 1e-5);
    lf_ref_imp_destroy(s);

    s = lf_ref_imp_create(&w.r, 1.0f, &krylov);

    /* the diagonal against a probe of the residual (R is affine in h'), for
     * the corrected difference form and the summation form */
    for (int form = 0; form < 2; form++) {
        lin.gradient = form ? LF_REF_GRAD_SUMMATION : LF_REF_GRAD_DIFFERENCE;
        lf_ref_imp *sd = lf_ref_imp_create(&w.r, 1.0f, &lin);
        lf_ref_imp_diagonal(sd, dg);
        lf_ref_imp_residual(sd, h, res);
        double worst_diag = 0;
        float *r1 = malloc(4 * n);
        for (uint32_t i = 0; i < n; i += 7) {
            memcpy(hp, h, 4 * n);
            hp[i] += 1.0f;
            lf_ref_imp_residual(sd, hp, r1);
            worst_diag = fmax(worst_diag, fabs((r1[i] - res[i]) - dg[i]) / fabs(dg[i]));
        }
        free(r1);
        lf_ref_imp_destroy(sd);
        printf("%s: %s form: diagonal vs probe: worst relative difference %.2e\n", name, form ? "summation" : "difference", worst_diag);
        REQUIRE(worst_diag < 1e-4);
    }

    /* u'(h) against the reference's explicit velocity pass on the operator's gradient */
    explicit_velocity(&w, s, h);
    lf_ref_imp_velocity(s, h, u);
    du = umax = 0;
    for (uint32_t i = 0; i < n; i++) {
        du = fmax(du, hypot(u[2 * i] - w.r.vel[4 * i], u[2 * i + 1] - w.r.vel[4 * i + 1]));
        umax = fmax(umax, hypot(w.r.vel[4 * i], w.r.vel[4 * i + 1]));
    }
    printf("%s: u'(h) vs the explicit velocity pass: max |du| / max |u| = %.2e\n", name, du / umax);
    REQUIRE(du / umax < 1e-5);
    lf_ref_imp_destroy(s);

    /* consistency: for small dt the solved h' is the thickness the particles
     * have after moving dt along the explicit velocities (O(dt^2)) */
    float *x = malloc(4 * n), *y = malloc(4 * n);
    double *hr = malloc(8 * n), *hb = malloc(8 * n), err[3], dmax[3];
    for (uint32_t i = 0; i < n; i++)
        x[i] = w.r.p[i].x, y[i] = w.r.p[i].y;
    /* the particles' h came from the fixed point's previous kernel radii:
     * compare changes, the sum at the radii held against h' - h */
    brute_thickness(w.r.p, x, y, n, hb);
    float dt0 = 2e-4f;
    for (int k = 0; k < 3; k++) {
        float dt = dt0 / (1 << k);
        s = lf_ref_imp_create(&w.r, dt, &krylov);
        memcpy(hp, h, 4 * n);
        lf_ref_solve_info info;
        lf_ref_solve c = krylov;
        c.tol = 1e-7f;
        REQUIRE(lf_ref_imp_solve(s, &c, hp, &info));
        for (uint32_t i = 0; i < n; i++)
            x[i] = w.r.p[i].x + dt * w.r.vel[4 * i], y[i] = w.r.p[i].y + dt * w.r.vel[4 * i + 1];
        brute_thickness(w.r.p, x, y, n, hr);
        err[k] = dmax[k] = 0;
        for (uint32_t i = 0; i < n; i++) {
            err[k] = fmax(err[k], fabs((hp[i] - h[i]) - (hr[i] - hb[i])));
            dmax[k] = fmax(dmax[k], fabs(hr[i] - hb[i]));
        }
        printf("%s: dt %.2e s: max |(h' - h) - (h_moved - h_held)| %.3e m, max |h_moved - h_held| %.3e m (%u iterations)\n", name, dt, err[k], dmax[k],
               info.iterations);
        lf_ref_imp_destroy(s);
    }
    printf("%s: consistency error ratios per halving of dt: %.2f, %.2f (O(dt^2): 4)\n", name, err[0] / err[1], err[1] / err[2]);
    REQUIRE(err[0] / err[1] > 3 && err[1] / err[2] > 3);
    REQUIRE(err[2] < 0.05 * dmax[2]);
    free(x), free(y), free(hr), free(hb);
    free(h), free(hp), free(res), free(dg), free(u), free(gs);
    world_free(&w);
}

/* ---------------------------------------------------------------- solvers */

static void compare_solvers(world *w, float dt, const char *name)
{
    lf_ref_imp *s = lf_ref_imp_create(&w->r, dt, &krylov);
    uint32_t n = w->r.count;
    float *hp = malloc(4 * n), *h1 = malloc(4 * n);
    static const struct {
        const char *name;
        lf_ref_solve c;
    } solvers[] = {
        { "Jacobi w=0.5", { .solver = LF_REF_SOLVE_JACOBI, .max_iter = 2000, .tol = 1e-6f, .omega = 0.5f } },
        { "Jacobi w=0.8", { .solver = LF_REF_SOLVE_JACOBI, .max_iter = 2000, .tol = 1e-6f, .omega = 0.8f } },
        { "Jacobi w=1.0", { .solver = LF_REF_SOLVE_JACOBI, .max_iter = 2000, .tol = 1e-6f, .omega = 1.0f } },
        { "BiCGStab", { .solver = LF_REF_SOLVE_BICGSTAB, .max_iter = 1000, .tol = 1e-6f } },
        { "BiCGStab+diag", { .solver = LF_REF_SOLVE_BICGSTAB, .max_iter = 1000, .tol = 1e-6f, .precondition = 1 } },
        { "CG", { .solver = LF_REF_SOLVE_CG, .max_iter = 2000, .tol = 1e-6f } },
    };
    printf("%s, dt = %g s, %u particles:", name, dt, n);
    bool have = false;
    for (size_t k = 0; k < sizeof solvers / sizeof solvers[0]; k++) {
        if (solvers[k].c.precondition && krylov.gradient == LF_REF_GRAD_POSITIONS)
            continue; /* preconditioning is for the h' forms */
        if (solvers[k].c.solver == LF_REF_SOLVE_CG && krylov.gradient != LF_REF_GRAD_POSITIONS)
            continue; /* CG needs the positions form's symmetric operator */
        for (uint32_t i = 0; i < n; i++)
            hp[i] = w->r.p[i].h;
        lf_ref_solve_info info;
        lf_ref_imp_solve(s, &solvers[k].c, hp, &info);
        printf("  %s %u it / %u ops%s", solvers[k].name, info.iterations, info.applies, info.converged ? "" : " (not converged)");
        if (!have && info.converged) {
            memcpy(h1, hp, 4 * n);
            have = true;
        } else if (info.converged) {
            double d = 0;
            for (uint32_t i = 0; i < n; i++)
                d = fmax(d, fabs(hp[i] - h1[i]) / h1[i]);
            REQUIRE(d < 1e-3); /* the same h' */
        }
    }
    printf("\n");
    free(hp), free(h1);
    lf_ref_imp_destroy(s);
}

/* ---------------------------------------------------------------- Huppert */

static double huppert_front(double V, double mu, double t)
{
    return case_huppert_volume_front(case_betap(2750, mu), V, t);
}

/* Runs to each of `times`; implicit: dt = min(dt_max, the advective bound,
 * twice the last dt), halved on a failed solve; explicit: the reference's
 * velocity-pass bound. Returns the worst |front error| at times >= 100 s. */
static double huppert_run(uint32_t model, bool implicit, float dt_max, const double *times, int nt, const char *name)
{
    world w;
    world_init(&w, 120, 120, 0.5f, 0, 0.5f, 800, 6, 2e4f, model);
    uint32_t steps = 0, retries = 0, iters = 0, iters_max = 0;
    float dt = 1e-3f;
    double worst = 0, vol0 = 0;
    for (uint32_t i = 0; i < w.n_all; i++)
        vol0 += w.a[i].V;
    bool finite = true;
    for (int k = 0; k < nt; k++) {
        while (w.t < times[k] - 1e-9) {
            world_prepare(&w);
            float rem = (float)(times[k] - w.t);
            if (implicit) {
                float d = fminf(dt, rem);
                lf_ref_solve_info info;
                while (!lf_ref_implicit_step(&w.r, d, &krylov, NULL, &info) && d > 1e-6f) {
                    d = info.refused ? fminf(0.5f * d, info.dt_adv) : 0.5f * d;
                    retries++;
                }
                iters += info.iterations;
                iters_max = info.iterations > iters_max ? info.iterations : iters_max;
                w.t += d;
                dt = fminf(dt_max, fminf(info.dt_adv, 2 * d));
            } else {
                float b;
                if (dt_max < 0) { /* explicit on the operator's (corrected) gradient */
                    lf_ref_imp *s = lf_ref_imp_create(&w.r, 1, &krylov);
                    float *h = malloc(4 * w.r.count);
                    for (uint32_t i = 0; i < w.r.count; i++)
                        h[i] = w.r.p[i].h;
                    explicit_velocity(&w, s, h);
                    b = w.prm.max_dt;
                    for (uint32_t i = 0; i < w.r.count; i++)
                        b = fminf(b, w.r.vel[4 * i + 2]);
                    free(h);
                    lf_ref_imp_destroy(s);
                } else {
                    lf_ref_gradient(&w.r);
                    b = lf_ref_velocity(&w.r);
                }
                float d = rem <= b ? rem : (rem < 2 * b ? 0.5f * rem : b);
                w.r.st.dt = d;
                lf_ref_advect(&w.r, d);
                w.t += d;
            }
            steps++;
            for (uint32_t i = 0; i < w.r.count; i++)
                finite = finite && isfinite(w.r.p[i].x) && isfinite(w.r.p[i].y);
            world_swap(&w);
        }
        world_prepare(&w);
        double f = world_front(&w), want = huppert_front(800, 2e4, times[k]), err = f / want - 1;
        if (times[k] >= 100)
            worst = isnan(err) || isnan(worst) ? NAN : fmax(worst, fabs(err));
        {
            double rs[4096];
            uint32_t nn = w.r.count;
            for (uint32_t i = 0; i < nn; i++)
                rs[i] = hypot(w.r.p[i].x - 0.5 * w.prm.width, w.r.p[i].y - 0.5 * w.prm.height);
            for (uint32_t i = 1; i < nn; i++)
                for (uint32_t j = i; j > 0 && rs[j - 1] > rs[j]; j--) {
                    double t = rs[j]; rs[j] = rs[j - 1]; rs[j - 1] = t;
                }
            printf("  [r max %.2f, r 99%% %.2f, r 95%% %.2f, hmax %.3f] ", rs[nn - 1], rs[(int)(0.99 * nn)], rs[(int)(0.95 * nn)], max_h(&w));
        }
        printf("%s: t = %6.1f s  front %6.3f m  Huppert %6.3f m  error %+6.2f %%  %u steps", name, times[k], f, want, 100 * err, steps);
        if (implicit)
            printf("  (%.1f BiCGStab iterations per step, at most %u; %u retries)", (double)iters / steps, iters_max, retries);
        printf("\n");
    }
    double vol = 0;
    for (uint32_t i = 0; i < w.n_all; i++)
        vol += w.a[i].V;
    REQUIRE(vol == vol0 && w.n_all == w.prm.max_particles); /* exactly: no particle lost, none changed */
    REQUIRE(finite);
    if (implicit && model == LF_VM_LOCAL) {
        world_prepare(&w);
        compare_solvers(&w, 5.0f, "solvers at the end of the run");
        world_swap(&w);
    }
    world_free(&w);
    return worst;
}

/* ---------------------------------------------------------------- mound */

static void mound(uint32_t model, const char *name)
{
    world w;
    /* a smooth 5 m mound of radius R */
    float R = 15;
    world_init_shape(&w, (int)(4 * R + 20), (int)(4 * R + 20), 0.5f, 0, 0.5f, 5, R, 1e4f, model, 1);
    for (int k = 0; k < 6; k++) { /* settle the kernel radii's fixed point first */
        world_prepare(&w);
        world_swap(&w);
    }
    world_prepare(&w);
    double bound = INFINITY;
    for (uint32_t i = 0; i < w.r.count; i++) {
        const Particle *p = &w.r.p[i];
        double D = w.prm.rho * w.prm.g * p->h * p->h * p->h / (3 * w.prm.mu0);
        bound = fmin(bound, w.prm.cfl * p->l * p->l / D);
    }
    compare_solvers(&w, (float)(100 * bound), "solvers on the 5 m mound at 100x the diffusive bound");
    world_swap(&w);
    /* dt = 100x the diffusive bound, fixed; or (mound_move >= 0) capped by
     * the advective bound, a step moving a particle further than mound_move l
     * being refused */
    float dt_want = (float)(100 * bound), dt = dt_want;
    lf_ref_solve mc = krylov;
    bool fixed = mound_move < 0;
    mc.max_move = fixed ? 0 : mound_move;
    int ok = 1, all_ok = 1;
    double h0 = 0, hprev = 0, rise = 0, t = 0;
    uint32_t iters = 0, steps = 40, fails = 0, refused = 0, capped = 0;
    for (uint32_t k = 0; k < steps; k++) {
        world_prepare(&w);
        double hm = max_h(&w);
        if (k == 0)
            h0 = hm;
        else
            rise = isnan(hm) ? NAN : fmax(rise, hm - hprev);
        hprev = hm;
        lf_ref_solve_info info;
        float d = dt;
        while (!(ok = lf_ref_implicit_step(&w.r, d, &mc, NULL, &info)) && d > 1e-6f) {
            if (info.refused)
                refused++;
            else
                fails++;
            d = info.refused ? fminf(0.5f * d, info.dt_adv) : 0.5f * d;
        }
        all_ok = all_ok && ok;
        capped += d < dt_want;
        t += d;
        iters += info.iterations;
        dt = fixed ? dt_want : fminf(dt_want, fminf(2 * d, info.dt_adv));
        world_swap(&w);
    }
    world_prepare(&w);
    double hm = max_h(&w);
    rise = isnan(hm) ? NAN : fmax(rise, hm - hprev);
    printf("%s: 5 m mound, %u particles, diffusive bound %.2e s, %u steps to %.3f s (mean dt %.0fx the bound; %u below 100x), "
           "max h %.3f -> %.3f m, largest rise %.2e m, %.1f BiCGStab iterations per step, %u refused (motion > %.2f l), %u failed solves\n",
           name, w.r.count, bound, steps, t, t / steps / bound, capped, h0, hm, rise, (double)iters / steps, refused, mc.max_move, fails);
    REQUIRE(all_ok); /* every step taken, after halving where a solve failed */
    REQUIRE(!fixed || (fails == 0 && capped == 0)); /* at 100x the bound throughout */
    REQUIRE(rise <= 1e-4 * h0); /* false for NaN */
    REQUIRE(hm < h0);
    world_free(&w);
}

int main(int argc, char **argv)
{
    if (argc > 1) {
        static const char *forms[] = { "positions", "difference", "summation", "corrected_sum" };
        int k = 0;
        while (k < 4 && strcmp(argv[1], forms[k]))
            k++;
        if (k == 4) {
            fprintf(stderr, "test_implicit_ref: unknown gradient form '%s' (positions, difference, summation, corrected_sum)\n", argv[1]);
            return 2;
        }
        krylov.gradient = (uint32_t)k;
        if (argc > 2)
            krylov.max_move = (float)atof(argv[2]);
        if (argc > 3)
            mound_move = (float)atof(argv[3]);
    }
    printf("gradient form %u, motion limit %.2f l per step\n", krylov.gradient, krylov.max_move);
    check_operator(LF_VM_LOCAL, "local");
    check_operator(LF_VM_GREEN, "green");
    static const double times[] = { 50, 100, 200 };
    double e_imp = huppert_run(LF_VM_LOCAL, true, 5.0f, times, 3, "implicit local, dt <= 5 s");
    REQUIRE(e_imp < 0.05);
    double e_exp = huppert_run(LF_VM_LOCAL, false, 0, times, 3, "explicit local");
    REQUIRE(e_exp < 0.05);
    double e_green = huppert_run(LF_VM_GREEN, true, 5.0f, times, 3, "implicit green, dt <= 5 s");
    REQUIRE(e_green < 0.05);
    mound(LF_VM_LOCAL, "local");
    mound(LF_VM_GREEN, "green");
    return TEST_SUMMARY();
}
