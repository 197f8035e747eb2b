/* Plain-C reference of the implicit thickness step (see ref.h): the
 * operators, the h' forms' diagonal, relaxed (block) Jacobi, BiCGStab and CG,
 * and one whole step.
 *
 * The step's frozen quantities become per-pair weights once, in setup; each
 * operator application is then a few sweeps, as the GPU would run them.
 * POSITIONS (the default; unknown u', 2 per particle): A u = b with
 *   b = u(x), the explicit velocity (gradient and velocity passes), and
 *   1. (K u)_i = sum_j hs_ij (u_i - u_j),  hs_ij = V_j W''(r_ij, l_ij) r^ r^
 *   2. (A u)_i = u_i + dt f_i c_i (K u)_i,  c_i = w_ii + sum_j w_ij,
 *      f_i the Bingham flux's tangent factor 1 - xi^3
 *      (green: the kernel's average of the neighbours' mobility)
 *   then h'_i = h_i + dt sum_j d_ij . (u'_i - u'_j).
 * The h' forms (unknown h'):
 *   1. grad S'_i = grad b_i + z_i h'_i + sum_j e_ij (h'_j - h'_i)
 *        e_ij = M_i A_j gradW_ij (spiky, l_ij), M_i = L_i^-1 or 1;
 *        z_i = sum_j A_j gradW_ij (summation forms) or 0 (difference)
 *   2. u'_i = -f_i (w_ii grad S'_i + sum_j w_ij grad S'_j)
 *   3. R_i = h'_i - h_i - dt sum_j d_ij . (u'_i - u'_j)
 * with, in both,
 *   local: w_ii = rho g h_i^2 / (3 mu_i), no pair terms
 *   green: w_ij = K0 W A_j c_j / (beta h_i den_i), c_j = beta h_j^3 rho g / (3 mu_j)
 *   d_ij = V_j gradW_ij (Wendland, l_ij): the thickness kernel's gradient.
 * Vectors are double here; the weights are float, as on the GPU. */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include "ref/ref.h"
#include "lf_kernels.h"

struct lf_ref_imp {
    uint32_t n, npair, uncorrected;
    float dt, l_ref;
    bool green;
    uint32_t *start; /* n + 1: particle i's pairs are [start[i], start[i + 1]) */
    uint32_t *nb;    /* pair -> neighbour j */
    uint32_t *rev;   /* pair (i, j) -> pair (j, i) */
    float *e;        /* pair: 2, corrected gradient weight */
    float *d;        /* pair: 2, divergence weight */
    float *w;        /* pair: Green's weight (green only) */
    float *h;        /* particle: frozen thickness */
    float *gb;       /* particle: 2, terrain gradient */
    float *f;        /* particle: yield factor (POSITIONS: the tangent factor) */
    float *z;        /* particle: 2, self weight of the gradient */
    float *hs;       /* pair: 3 (xx, xy, yy), V_j times the radial Hessian of W (POSITIONS only) */
    bool positions;
    float *wself;    /* particle: w_ii */
    float *cpos;     /* particle: c_i = w_ii + sum_j w_ij, POSITIONS' coefficient */
    float *pc;       /* particle: 3 (xx, xy, yy), M_i^-1 of the preconditioner (POSITIONS only) */
    float *dw;       /* particle: V_i / (f_i c_i), 0 where f_i c_i = 0: the weight under which A is symmetric (POSITIONS only) */
};

static float clampf(float v, float a, float b) { return v < a ? a : v > b ? b : v; }

/* The pairs (i, j), j != i, r_ij < l_ij, found on the cells the reference's
 * neighbour walk visits: per level, the cells within ceil(rho / cell) of
 * i's own, rho = (l_i + cell) / 2. Appends to *nb (grown as needed). */
static bool find_pairs(const lf_ref *r, uint32_t i, uint32_t **nb, uint32_t *np, uint32_t *cap)
{
    const SimState *st = &r->st;
    const Particle *pi = &r->p[i];
    for (uint32_t k = 0; k < st->nlevels; k++) {
        uint32_t first = st->lv_base[k], ncell = st->lv_gnx[k] * st->lv_gny[k];
        if (r->cell_start[first] == r->cell_start[first + ncell])
            continue;
        float c = st->lv_cell[k];
        int cx = (int)clampf(floorf((pi->x - st->lv_x0[k]) / c), 0, (float)st->lv_gnx[k] - 1);
        int cy = (int)clampf(floorf((pi->y - st->lv_y0[k]) / c), 0, (float)st->lv_gny[k] - 1);
        int R = (int)ceilf(0.5f * (pi->l + c) / c);
        for (int dy = -R; dy <= R; dy++)
            for (int dx = -R; dx <= R; dx++) {
                int x = cx + dx, y = cy + dy;
                if (x < 0 || y < 0 || x >= (int)st->lv_gnx[k] || y >= (int)st->lv_gny[k])
                    continue;
                uint32_t cell = first + (uint32_t)y * st->lv_gnx[k] + (uint32_t)x;
                for (uint32_t j = r->cell_start[cell]; j < r->cell_start[cell + 1]; j++) {
                    const Particle *pj = &r->p[j];
                    if (j == i || hypotf(pi->x - pj->x, pi->y - pj->y) >= 0.5f * (pi->l + pj->l))
                        continue;
                    if (*np == *cap) {
                        uint32_t *t = realloc(*nb, sizeof **nb * (*cap = *cap * 2 + 64));
                        if (!t)
                            return false;
                        *nb = t;
                    }
                    (*nb)[(*np)++] = j;
                }
            }
    }
    return true;
}

void lf_ref_imp_destroy(lf_ref_imp *s)
{
    if (!s)
        return;
    free(s->start), free(s->nb), free(s->rev), free(s->e), free(s->d), free(s->w);
    free(s->h), free(s->gb), free(s->f), free(s->wself), free(s->cpos), free(s->z), free(s->hs), free(s->pc), free(s->dw);
    free(s);
}

uint32_t lf_ref_imp_count(const lf_ref_imp *s) { return s->n; }
uint32_t lf_ref_imp_uncorrected(const lf_ref_imp *s) { return s->uncorrected; }

uint32_t lf_ref_imp_pairs(const lf_ref_imp *s, uint32_t i, const uint32_t **nb)
{
    *nb = s->nb + s->start[i];
    return s->start[i + 1] - s->start[i];
}

/* sweep 1 */
static void grad_s(const lf_ref_imp *s, const double *x, bool affine, double *gs)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double g[2] = { (affine ? s->gb[2 * i] : 0) + s->z[2 * i] * x[i], (affine ? s->gb[2 * i + 1] : 0) + s->z[2 * i + 1] * x[i] };
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            double dh = x[s->nb[p]] - x[i];
            g[0] += s->e[2 * p] * dh;
            g[1] += s->e[2 * p + 1] * dh;
        }
        gs[2 * i] = g[0];
        gs[2 * i + 1] = g[1];
    }
}

/* sweep 2 */
static void velocity(const lf_ref_imp *s, const double *gs, double *u)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double v[2] = { s->wself[i] * gs[2 * i], s->wself[i] * gs[2 * i + 1] };
        if (s->green && s->f[i] > 0)
            for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
                v[0] += s->w[p] * gs[2 * s->nb[p]];
                v[1] += s->w[p] * gs[2 * s->nb[p] + 1];
            }
        u[2 * i] = -s->f[i] * v[0];
        u[2 * i + 1] = -s->f[i] * v[1];
    }
}

/* sweep 3: R (affine) or its linear part A x */
static void divergence(const lf_ref_imp *s, const double *x, const double *u, bool affine, double *res)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double dv = 0;
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            uint32_t j = s->nb[p];
            dv += s->d[2 * p] * (u[2 * i] - u[2 * j]) + s->d[2 * p + 1] * (u[2 * i + 1] - u[2 * j + 1]);
        }
        res[i] = x[i] - (affine ? s->h[i] : 0) - s->dt * dv;
    }
}

/* Scratch of 4 doubles per particle. */
static void apply(const lf_ref_imp *s, const double *x, bool affine, double *res, double *scratch)
{
    double *gs = scratch, *u = scratch + 2 * (size_t)s->n;
    grad_s(s, x, affine, gs);
    velocity(s, gs, u);
    divergence(s, x, u, affine, res);
}

lf_ref_imp *lf_ref_imp_create(const lf_ref *r, float dt, const lf_ref_solve *cfg)
{
    const SimParams *prm = r->prm;
    if (prm->velocity_model == LF_VM_EXPLICIT)
        return NULL;
    uint32_t n = r->count, cap = 0;
    lf_ref_imp *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->n = n;
    s->dt = dt;
    s->l_ref = prm->l_ref;
    s->green = prm->velocity_model != LF_VM_LOCAL;
    bool series = prm->velocity_model == LF_VM_GREEN_SERIES;
    size_t n1 = n ? n : 1;
    s->start = calloc(n1 + 1, sizeof *s->start);
    s->h = malloc(n1 * sizeof(float));
    s->gb = malloc(n1 * 2 * sizeof(float));
    s->f = malloc(n1 * sizeof(float));
    s->wself = malloc(n1 * sizeof(float));
    s->z = calloc(n1 * 2, sizeof(float));
    if (!s->start || !s->h || !s->gb || !s->f || !s->wself || !s->z)
        goto fail;
    for (uint32_t i = 0; i < n; i++) {
        s->start[i] = s->npair;
        if (!find_pairs(r, i, &s->nb, &s->npair, &cap))
            goto fail;
    }
    s->start[n] = s->npair;
    size_t np1 = s->npair ? s->npair : 1;
    s->rev = malloc(np1 * sizeof *s->rev);
    s->e = malloc(np1 * 2 * sizeof(float));
    s->d = malloc(np1 * 2 * sizeof(float));
    s->w = malloc(np1 * sizeof(float));
    s->positions = cfg->gradient == LF_REF_GRAD_POSITIONS;
    s->hs = s->positions ? malloc(np1 * 3 * sizeof(float)) : NULL;
    if (!s->rev || !s->e || !s->d || !s->w || (s->positions && !s->hs))
        goto fail;

    for (uint32_t i = 0; i < n; i++) {
        const Particle *pi = &r->p[i];
        s->h[i] = pi->h;
        /* L_i = sum_j A_j gradW_ij (x) (x_j - x_i), symmetric for a radial kernel */
        double L[4] = { 0, 0, 0, 0 };
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            const Particle *pj = &r->p[s->nb[p]];
            float dx = pi->x - pj->x, dy = pi->y - pj->y, rr = hypotf(dx, dy), lij = 0.5f * (pi->l + pj->l);
            float gk = rr > 0 ? (pj->V / pj->h) * lf_spiky_dr(rr, lij) / rr : 0; /* A_j gradW_ij = gk (x_i - x_j) */
            s->e[2 * p] = gk * dx;
            s->e[2 * p + 1] = gk * dy;
            if (s->positions) {
                /* d(gradW_ij)/dx_i, radial part: W'' r^ r^, W'' = 60 (l - r) / (pi l^5) (spiky) */
                float l2 = lij * lij, w2 = rr < lij ? pj->V * 60.0f / (float)LF_PI * (lij - rr) / (l2 * l2 * lij) : 0;
                float nx = rr > 0 ? dx / rr : 0, ny = rr > 0 ? dy / rr : 0;
                s->hs[3 * p] = w2 * nx * nx;
                s->hs[3 * p + 1] = w2 * nx * ny;
                s->hs[3 * p + 2] = w2 * ny * ny;
            }
            float wd = pj->V * lf_wendland_dr_over_r(rr, lij);
            s->d[2 * p] = wd * dx;
            s->d[2 * p + 1] = wd * dy;
            L[0] -= (double)gk * dx * dx;
            L[1] -= (double)gk * dx * dy;
            L[3] -= (double)gk * dy * dy;
            uint32_t j = s->nb[p];
            s->rev[p] = UINT32_MAX;
            for (uint32_t q = s->start[j]; j < i && q < s->start[j + 1]; q++)
                if (s->nb[q] == i) {
                    s->rev[p] = q;
                    s->rev[q] = p;
                }
        }
        L[2] = L[1];
        if (cfg->gradient != LF_REF_GRAD_DIFFERENCE) { /* summation forms */
            double zz[2] = { 0, 0 };
            for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++)
                zz[0] += s->e[2 * p], zz[1] += s->e[2 * p + 1];
            s->z[2 * i] = (float)zz[0], s->z[2 * i + 1] = (float)zz[1];
        }
        double det = L[0] * L[3] - L[1] * L[2], ga[2] = { 0, 0 }; /* sum_j A_j gradW_ij */
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++)
            ga[0] += s->e[2 * p], ga[1] += s->e[2 * p + 1];
        lf_ref_bed_gradient(r, pi, det, (const double[3]){ L[0], L[1], L[3] }, ga, &s->gb[2 * i]);
        bool plain = cfg->gradient == LF_REF_GRAD_SUMMATION; /* POSITIONS: the corrected summation of gradient.comp */
        if (!plain && det >= (cfg->det_min > 0 ? cfg->det_min : (float)LF_GRAD_DET_MIN)) {
            double M[4] = { L[3] / det, -L[1] / det, -L[2] / det, L[0] / det };
            for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
                float ex = s->e[2 * p], ey = s->e[2 * p + 1];
                s->e[2 * p] = (float)(M[0] * ex + M[1] * ey);
                s->e[2 * p + 1] = (float)(M[2] * ex + M[3] * ey);
            }
        } else if (!plain) {
            s->uncorrected++;
        }
    }

    /* the yield factor from the start of the step's gradient: the
     * plug-flow factor f of the h' forms' velocity, or POSITIONS' operator's
     * tangent factor 1 - xi^3 (its b = u(x) carries f) */
    double *h0 = calloc(n1, sizeof(double)), *gs = calloc(n1 * 2, sizeof(double));
    if (!h0 || !gs) {
        free(h0), free(gs);
        goto fail;
    }
    for (uint32_t i = 0; i < n; i++)
        h0[i] = s->h[i];
    grad_s(s, h0, true, gs);
    for (uint32_t i = 0; i < n; i++) {
        float g[2] = { (float)gs[2 * i], (float)gs[2 * i + 1] };
        s->f[i] = s->positions ? lf_ref_yield_tangent(prm, s->h[i], g) : lf_ref_yield_factor(prm, s->h[i], g);
    }
    free(h0), free(gs);

    for (uint32_t i = 0; i < n; i++) {
        const Particle *pi = &r->p[i];
        float h = pi->h, mu = lf_ref_viscosity(prm, pi->T);
        if (!s->green) {
            s->wself[i] = lf_mobility(prm->rho, prm->g, h, mu);
            continue;
        }
        /* velocity.comp's Green's weights, times the source factor c_j */
        float k = sqrtf(prm->beta) / h, Ai = pi->V / h, X = k * sqrtf(Ai / (float)LF_PI);
        double ws = Ai * (series ? lf_k0_series_disc_mean(X) : lf_k0_disc_mean(X)) * lf_wendland(0, pi->l), den = ws;
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            const Particle *pj = &r->p[s->nb[p]];
            float rr = hypotf(pi->x - pj->x, pi->y - pj->y), kr = fmaxf(k * rr, 1e-6f);
            double w = (pj->V / pj->h) * (series ? lf_k0_series(kr) : lf_k0(kr)) * lf_wendland(rr, 0.5f * (pi->l + pj->l));
            s->w[p] = (float)w;
            den += w;
        }
        double scale = 1 / (prm->beta * h * den);
        /* the Green's source factor (lf_green_source) folded into the double
         * product with the weight and the scale, in this order: not the
         * float function, which would round differently */
        s->wself[i] = (float)(ws * scale * prm->beta * h * h * h * prm->rho * prm->g / (3 * mu));
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            const Particle *pj = &r->p[s->nb[p]];
            s->w[p] = (float)(s->w[p] * scale * prm->beta * pj->h * pj->h * pj->h * prm->rho * prm->g / (3 * lf_ref_viscosity(prm, pj->T)));
        }
    }
    /* POSITIONS' coefficient c_i (as imp_setup: the float sum of the weights
     * before the scale) and the preconditioner, A's block diagonal
     * M_i = I + dt f_i c_i sum_j hs_ij */
    if (s->positions) {
        if (!(s->pc = malloc(n1 * 3 * sizeof(float))) || !(s->cpos = malloc(n1 * sizeof(float))) ||
            !(s->dw = malloc(n1 * sizeof(float))))
            goto fail;
        for (uint32_t i = 0; i < n; i++) {
            double c = s->wself[i];
            for (uint32_t p = s->start[i]; s->green && p < s->start[i + 1]; p++)
                c += s->w[p];
            s->cpos[i] = (float)c;
            float a[3] = { 0, 0, 0 };
            for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++)
                a[0] += s->hs[3 * p], a[1] += s->hs[3 * p + 1], a[2] += s->hs[3 * p + 2];
            float cc = dt * s->f[i] * s->cpos[i];
            float m00 = 1 + cc * a[0], m01 = cc * a[1], m11 = 1 + cc * a[2], det = m00 * m11 - m01 * m01;
            s->pc[3 * i] = m11 / det, s->pc[3 * i + 1] = -m01 / det, s->pc[3 * i + 2] = m00 / det;
            float fc = s->f[i] * s->cpos[i];
            s->dw[i] = fc > 0 ? r->p[i].V / fc : 0;
        }
    }
    return s;
fail:
    lf_ref_imp_destroy(s);
    return NULL;
}

static double *to_double(const float *a, uint32_t n)
{
    double *x = calloc(n ? n : 1, sizeof *x);
    for (uint32_t i = 0; x && i < n; i++)
        x[i] = a[i];
    return x;
}

void lf_ref_imp_grad(const lf_ref_imp *s, const float *hp, float *out)
{
    double *x = to_double(hp, s->n), *gs = malloc((s->n ? s->n : 1) * 2 * sizeof *gs);
    if (x && gs) {
        grad_s(s, x, true, gs);
        for (uint32_t i = 0; i < 2 * s->n; i++)
            out[i] = (float)gs[i];
    }
    free(x), free(gs);
}

void lf_ref_imp_velocity(const lf_ref_imp *s, const float *hp, float *out)
{
    double *x = to_double(hp, s->n), *sc = malloc((s->n ? s->n : 1) * 4 * sizeof *sc);
    if (x && sc) {
        grad_s(s, x, true, sc);
        velocity(s, sc, sc + 2 * (size_t)s->n);
        for (uint32_t i = 0; i < 2 * s->n; i++)
            out[i] = (float)sc[2 * (size_t)s->n + i];
    }
    free(x), free(sc);
}

void lf_ref_imp_residual(const lf_ref_imp *s, const float *hp, float *out)
{
    double *x = to_double(hp, s->n), *res = malloc((s->n ? s->n : 1) * sizeof *res), *sc = malloc((s->n ? s->n : 1) * 4 * sizeof *sc);
    if (x && res && sc) {
        apply(s, x, true, res, sc);
        for (uint32_t i = 0; i < s->n; i++)
            out[i] = (float)res[i];
    }
    free(x), free(res), free(sc);
}

/* dR_i/dh'_i. h'_i enters grad S'_k for k = i (-sum_l e_il) and for each
 * neighbour k of i (e_ki); u'_j through the grad S'_k it weights (j itself,
 * and for green j's neighbours); R_i through u'_i and its neighbours' u'_j. */
void lf_ref_imp_diagonal(const lf_ref_imp *s, float *diag)
{
    uint32_t n = s->n;
    double *gam = malloc((n ? n : 1) * 2 * sizeof *gam);
    uint32_t *mark = malloc((n ? n : 1) * sizeof *mark);
    if (!gam || !mark) {
        free(gam), free(mark);
        return;
    }
    for (uint32_t i = 0; i < n; i++)
        mark[i] = UINT32_MAX;
    for (uint32_t i = 0; i < n; i++) {
        double gi[2] = { s->z[2 * i], s->z[2 * i + 1] };
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            gi[0] -= s->e[2 * p];
            gi[1] -= s->e[2 * p + 1];
            uint32_t k = s->nb[p], q = s->rev[p];
            mark[k] = i;
            gam[2 * k] = q != UINT32_MAX ? s->e[2 * q] : 0;
            gam[2 * k + 1] = q != UINT32_MAX ? s->e[2 * q + 1] : 0;
        }
        mark[i] = i;
        gam[2 * i] = gi[0];
        gam[2 * i + 1] = gi[1];
        /* du'_j / dh'_i for j = i (t = -1) and j = nb[p] */
        double dui[2] = { 0, 0 }, dd = 0;
        for (int64_t t = -1; t < (int64_t)(s->start[i + 1] - s->start[i]); t++) {
            uint32_t j = t < 0 ? i : s->nb[s->start[i] + t];
            double du[2] = { s->wself[j] * gam[2 * j], s->wself[j] * gam[2 * j + 1] };
            if (s->green && s->f[j] > 0)
                for (uint32_t q = s->start[j]; q < s->start[j + 1]; q++)
                    if (mark[s->nb[q]] == i) {
                        du[0] += s->w[q] * gam[2 * s->nb[q]];
                        du[1] += s->w[q] * gam[2 * s->nb[q] + 1];
                    }
            du[0] *= -s->f[j];
            du[1] *= -s->f[j];
            if (t < 0) {
                dui[0] = du[0], dui[1] = du[1];
            } else {
                uint32_t p = s->start[i] + (uint32_t)t;
                dd += s->d[2 * p] * (dui[0] - du[0]) + s->d[2 * p + 1] * (dui[1] - du[1]);
            }
        }
        diag[i] = (float)(1 - s->dt * dd);
    }
    free(gam), free(mark);
}

static double dot(const double *a, const double *b, uint32_t n)
{
    double s = 0;
    for (uint32_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* POSITIONS: y = A u = u + dt f_i c_i (K u)_i, (K u)_i = sum_j hs_ij (u_i - u_j). */
static void apply_positions(const lf_ref_imp *s, const double *u, double *y)
{
    for (uint32_t i = 0; i < s->n; i++) {
        double k[2] = { 0, 0 };
        for (uint32_t p = s->start[i]; p < s->start[i + 1]; p++) {
            uint32_t j = s->nb[p];
            double ux = u[2 * i] - u[2 * j], uy = u[2 * i + 1] - u[2 * j + 1];
            k[0] += s->hs[3 * p] * ux + s->hs[3 * p + 1] * uy;
            k[1] += s->hs[3 * p + 1] * ux + s->hs[3 * p + 2] * uy;
        }
        double c = s->dt * s->f[i] * s->cpos[i];
        y[2 * i] = u[2 * i] + c * k[0], y[2 * i + 1] = u[2 * i + 1] + c * k[1];
    }
}

/* v_i = M_i^-1 v_i. */
static void precondition(const lf_ref_imp *s, double *v)
{
    for (uint32_t i = 0; i < s->n; i++) {
        const float *m = &s->pc[3 * i];
        double x = v[2 * i], y = v[2 * i + 1];
        v[2 * i] = m[0] * x + m[1] * y;
        v[2 * i + 1] = m[1] * x + m[2] * y;
    }
}

/* y = A u, or M^-1 A u with pc. */
static void apply_pc(const lf_ref_imp *s, bool pc, const double *u, double *y)
{
    apply_positions(s, u, y);
    if (pc)
        precondition(s, y);
}

void lf_ref_imp_precondition(const lf_ref_imp *s, float *v)
{
    double *x = s->pc ? to_double(v, 2 * s->n) : NULL;
    if (!x)
        return;
    precondition(s, x);
    for (uint32_t i = 0; i < 2 * s->n; i++)
        v[i] = (float)x[i];
    free(x);
}

void lf_ref_imp_weights(const lf_ref_imp *s, float *dw)
{
    for (uint32_t i = 0; s->dw && i < s->n; i++)
        dw[i] = s->dw[i];
}

void lf_ref_imp_coefs(const lf_ref_imp *s, float *c)
{
    for (uint32_t i = 0; s->cpos && i < s->n; i++)
        c[i] = s->cpos[i];
}

void lf_ref_imp_apply(const lf_ref_imp *s, const float *u, float *y)
{
    size_t n2 = 2 * (size_t)(s->n ? s->n : 1);
    /* calloc: with n = 0 nothing is read, but the compiler cannot see it */
    double *x = calloc(n2, sizeof *x), *yy = malloc(n2 * sizeof *yy);
    if (x && yy && s->positions) {
        for (size_t i = 0; i < 2 * (size_t)s->n; i++)
            x[i] = u[i];
        apply_positions(s, x, yy);
        for (size_t i = 0; i < 2 * (size_t)s->n; i++)
            y[i] = (float)yy[i];
    }
    free(x), free(yy);
}

/* POSITIONS, CG: A = I + dt F C K is self-adjoint and positive definite
 * under the weight D_i = V_i / (f_i c_i) (V K is a Laplacian with the
 * symmetric weights V_i V_j W''(r_ij, l_ij) r^ r^), and so is the block
 * diagonal M; a row with f_i c_i = 0 is u_i = b_i, taken exactly at the start
 * so that it stays out of the iteration (its residual and direction stay 0).
 * Preconditioned CG in the D inner product, in the Chronopoulos-Gear order
 * (imp_iter runs the pipelined form, the same iterates in exact arithmetic):
 * one operator application and one set of sums per iteration,
 *   k: z = M^-1 r, p = z + beta p, s = w + beta s, u += alpha p,
 *      r -= alpha s, z = M^-1 r, w = A z;
 *      gamma = (r, z)_D, delta = (w, z)_D, |z|^2
 *   then |z| / |M^-1 b| <= tol: converged; beta = gamma / gamma_last
 *   (k = 0: alpha = beta = 0 before, beta 0 after), alpha = gamma /
 *   (delta - beta gamma / alpha_last).
 * b the raw right-hand side u(h); r: scratch. Returns the relative residual
 * |z| / bnorm. */
static double solve_cg(const lf_ref_imp *s, const lf_ref_solve *cfg, const double *b, double bnorm, double *u, double *r,
                       lf_ref_solve_info *out)
{
    uint32_t n = 2 * s->n;
    size_t n1 = n ? n : 1;
    double *buf = calloc(n1 * 4, sizeof(double));
    if (!buf)
        return INFINITY;
    double *z = buf, *p = buf + n1, *sv = buf + 2 * n1, *w = buf + 3 * n1;
    for (uint32_t i = 0; i < s->n; i++)
        if (!(s->dw[i] > 0))
            u[2 * i] = b[2 * i], u[2 * i + 1] = b[2 * i + 1];
    apply_positions(s, u, r);
    for (uint32_t i = 0; i < n; i++)
        r[i] = b[i] - r[i];
    memcpy(z, r, n * sizeof *z);
    precondition(s, z);
    double rel = sqrt(dot(z, z, n)) / bnorm, alpha = 0, beta = 0, gamma_last = 0;
    for (uint32_t k = 0; rel > cfg->tol && k < cfg->max_iter; k++) {
        for (uint32_t i = 0; i < n; i++) {
            p[i] = z[i] + beta * p[i];
            sv[i] = w[i] + beta * sv[i];
            u[i] += alpha * p[i];
            r[i] -= alpha * sv[i];
        }
        memcpy(z, r, n * sizeof *z);
        precondition(s, z);
        apply_positions(s, z, w);
        out->applies++;
        out->iterations++;
        double gamma = 0, delta = 0;
        for (uint32_t i = 0; i < s->n; i++) {
            gamma += s->dw[i] * (r[2 * i] * z[2 * i] + r[2 * i + 1] * z[2 * i + 1]);
            delta += s->dw[i] * (w[2 * i] * z[2 * i] + w[2 * i + 1] * z[2 * i + 1]);
        }
        rel = sqrt(dot(z, z, n)) / bnorm;
        if (rel <= cfg->tol)
            break;
        beta = k == 0 ? 0 : gamma / gamma_last;
        double den = k == 0 ? delta : delta - beta * gamma / alpha;
        if (!(gamma > 0) || !(den > 0))
            break;
        alpha = gamma / den;
        gamma_last = gamma;
    }
    /* the last update's u is the one rel measured */
    free(buf);
    return rel;
}

/* POSITIONS: BiCGStab (or CG) on A u' = u(h) (the explicit velocity); then
 * h' = h + dt D(u'). u (2 per particle) in: a start; out: u'. */
static int solve_positions(const lf_ref_imp *s, const lf_ref_solve *cfg, double *u, double *hp, lf_ref_solve_info *out)
{
    uint32_t n = 2 * s->n;
    size_t n1 = n ? n : 1;
    double *buf = calloc(n1 * 10, sizeof(double));
    if (!buf)
        return 0;
    double *b = buf, *r = buf + n1, *rh = buf + 2 * n1, *p = buf + 3 * n1, *v = buf + 4 * n1, *t = buf + 5 * n1, *sc = buf + 6 * n1,
           *hh = buf + 8 * n1;
    for (uint32_t i = 0; i < s->n; i++)
        hh[i] = s->h[i];
    grad_s(s, hh, true, sc);
    velocity(s, sc, b);
    /* BiCGStab and CG solve M^-1 A u' = M^-1 b (imp_setup), Jacobi A u' = b */
    bool pc = cfg->solver != LF_REF_SOLVE_JACOBI;
    double *braw = buf + 9 * n1;
    memcpy(braw, b, n * sizeof *b);
    if (pc)
        precondition(s, b);
    double bnorm = fmax(sqrt(dot(b, b, n)), lf_imp_bnorm_floor(s->n, s->l_ref, s->dt)); /* imp_norm */
    if (!(bnorm > 0))
        bnorm = 1;
    apply_pc(s, pc, u, r);
    out->applies = 1;
    for (uint32_t i = 0; i < n; i++) {
        r[i] = b[i] - r[i];
        rh[i] = r[i];
    }
    double rel = sqrt(dot(r, r, n)) / bnorm, rho = 1, alpha = 1, om = 1;
    if (cfg->solver == LF_REF_SOLVE_JACOBI) {
        /* relaxed block Jacobi: u += omega M^-1 r, M the 2x2 diagonal block of A (the Krylov solvers' preconditioner) */
        while (rel > cfg->tol && out->iterations < cfg->max_iter) {
            memcpy(v, r, n * sizeof *v);
            precondition(s, v);
            for (uint32_t i = 0; i < n; i++)
                u[i] += cfg->omega * v[i];
            apply_positions(s, u, r);
            for (uint32_t i = 0; i < n; i++)
                r[i] = b[i] - r[i];
            out->applies++;
            out->iterations++;
            rel = sqrt(dot(r, r, n)) / bnorm;
        }
    }
    if (cfg->solver == LF_REF_SOLVE_CG)
        rel = solve_cg(s, cfg, braw, bnorm, u, r, out);
    while (cfg->solver == LF_REF_SOLVE_BICGSTAB && rel > cfg->tol && out->iterations < cfg->max_iter) {
        double rho1 = dot(rh, r, n);
        if (rho1 == 0 || om == 0)
            break;
        double beta = (rho1 / rho) * (alpha / om);
        rho = rho1;
        for (uint32_t i = 0; i < n; i++)
            p[i] = r[i] + beta * (p[i] - om * v[i]);
        apply_pc(s, pc, p, v);
        double rv = dot(rh, v, n);
        if (rv == 0)
            break;
        alpha = rho / rv;
        for (uint32_t i = 0; i < n; i++) {
            r[i] -= alpha * v[i];
            u[i] += alpha * p[i];
        }
        out->applies++;
        out->iterations++;
        rel = sqrt(dot(r, r, n)) / bnorm;
        if (rel <= cfg->tol)
            break;
        apply_pc(s, pc, r, t);
        out->applies++;
        double tt = dot(t, t, n);
        om = tt > 0 ? dot(t, r, n) / tt : 0;
        for (uint32_t i = 0; i < n; i++) {
            u[i] += om * r[i];
            r[i] -= om * t[i];
        }
        rel = sqrt(dot(r, r, n)) / bnorm;
    }
    apply_pc(s, pc, u, r);
    out->applies++;
    for (uint32_t i = 0; i < n; i++)
        r[i] -= b[i];
    rel = sqrt(dot(r, r, n)) / bnorm;
    divergence(s, hh, u, true, hp); /* hp = -(dt D(u')) */
    bool finite = true;
    for (uint32_t i = 0; i < s->n; i++) {
        hp[i] = s->h[i] - hp[i];
        finite = finite && isfinite(hp[i]) && isfinite(u[2 * i]) && isfinite(u[2 * i + 1]);
    }
    out->residual = rel;
    out->converged = finite && rel <= cfg->tol;
    free(buf);
    return out->converged;
}

int lf_ref_imp_solve(const lf_ref_imp *s, const lf_ref_solve *cfg, float *hp, lf_ref_solve_info *info)
{
    if (s->positions) {
        lf_ref_solve_info out = { 0 };
        double *u = calloc(2 * (size_t)(s->n ? s->n : 1), sizeof(double)), *h2 = calloc(s->n ? s->n : 1, sizeof(double));
        int ok = u && h2 && solve_positions(s, cfg, u, h2, &out);
        for (uint32_t i = 0; ok && i < s->n; i++)
            hp[i] = (float)h2[i];
        free(u), free(h2);
        if (info)
            *info = out;
        return ok;
    }
    uint32_t n = s->n;
    size_t n1 = n ? n : 1;
    lf_ref_solve_info out = { 0 };
    double *buf = calloc(n1 * 12, sizeof(double));
    float *dg = malloc(n1 * sizeof(float));
    if (!buf || !dg) {
        free(buf), free(dg);
        if (info)
            *info = out;
        return 0;
    }
    double *x = buf, *sc = buf + n1, *r = buf + 5 * n1, *b = buf + 6 * n1;
    for (uint32_t i = 0; i < n; i++)
        x[i] = hp[i];
    /* b = -R(0): the right-hand side the relative residual is measured on */
    double *zero = buf + 7 * n1;
    apply(s, zero, true, b, sc);
    for (uint32_t i = 0; i < n; i++)
        b[i] = -b[i];
    double bnorm = sqrt(dot(b, b, n));
    if (!(bnorm > 0))
        bnorm = 1;
    bool need_diag = cfg->solver == LF_REF_SOLVE_JACOBI || cfg->precondition;
    if (need_diag)
        lf_ref_imp_diagonal(s, dg);
    apply(s, x, true, r, sc); /* R(x) */
    out.applies = 1;
    double rel = sqrt(dot(r, r, n)) / bnorm;

    if (cfg->solver == LF_REF_SOLVE_JACOBI) {
        while (rel > cfg->tol && out.iterations < cfg->max_iter) {
            for (uint32_t i = 0; i < n; i++)
                x[i] -= cfg->omega * r[i] / dg[i];
            apply(s, x, true, r, sc);
            out.applies++;
            out.iterations++;
            rel = sqrt(dot(r, r, n)) / bnorm;
        }
    } else {
        /* BiCGStab on A x = b, A the linear part of R; right-preconditioned
         * by the diagonal when asked. r holds b - A x = -R(x). */
        double *rh = buf + 7 * n1, *p = buf + 8 * n1, *v = buf + 9 * n1, *ph = buf + 10 * n1, *t = buf + 11 * n1;
        for (uint32_t i = 0; i < n; i++) {
            r[i] = -r[i];
            rh[i] = r[i];
            p[i] = v[i] = 0;
        }
        double rho = 1, alpha = 1, om = 1;
        while (rel > cfg->tol && out.iterations < cfg->max_iter) {
            double rho1 = dot(rh, r, n);
            if (rho1 == 0 || om == 0)
                break;
            double beta = (rho1 / rho) * (alpha / om);
            rho = rho1;
            for (uint32_t i = 0; i < n; i++) {
                p[i] = r[i] + beta * (p[i] - om * v[i]);
                ph[i] = cfg->precondition ? p[i] / dg[i] : p[i];
            }
            apply(s, ph, false, v, sc);
            double rv = dot(rh, v, n);
            if (rv == 0)
                break;
            alpha = rho / rv;
            for (uint32_t i = 0; i < n; i++) {
                r[i] -= alpha * v[i]; /* s */
                x[i] += alpha * ph[i];
            }
            out.applies++;
            out.iterations++;
            rel = sqrt(dot(r, r, n)) / bnorm;
            if (rel <= cfg->tol)
                break;
            for (uint32_t i = 0; i < n; i++)
                ph[i] = cfg->precondition ? r[i] / dg[i] : r[i];
            apply(s, ph, false, t, sc);
            out.applies++;
            double tt = dot(t, t, n);
            om = tt > 0 ? dot(t, r, n) / tt : 0;
            for (uint32_t i = 0; i < n; i++) {
                x[i] += om * ph[i];
                r[i] -= om * t[i];
            }
            rel = sqrt(dot(r, r, n)) / bnorm;
        }
        /* the true residual, not the recurrence's */
        apply(s, x, true, r, sc);
        out.applies++;
        rel = sqrt(dot(r, r, n)) / bnorm;
    }
    bool finite = true;
    for (uint32_t i = 0; i < n; i++) {
        finite = finite && isfinite(x[i]);
        hp[i] = (float)x[i];
    }
    out.residual = rel;
    out.converged = finite && rel <= cfg->tol;
    free(buf), free(dg);
    if (info)
        *info = out;
    return out.converged;
}

int lf_ref_implicit_step(lf_ref *r, float dt, const lf_ref_solve *cfg, float *h_new, lf_ref_solve_info *info)
{
    const SimParams *prm = r->prm;
    lf_ref_solve_info out = { 0 };
    lf_ref_imp *s = lf_ref_imp_create(r, dt, cfg);
    float *hp = malloc((r->count ? r->count : 1) * sizeof(float)), *u = malloc((r->count ? r->count : 1) * 2 * sizeof(float));
    int ok = s && hp && u;
    if (ok) {
        for (uint32_t i = 0; i < r->count; i++)
            hp[i] = r->p[i].h;
        if (s->positions) {
            double *ud = calloc(2 * (size_t)(r->count ? r->count : 1), sizeof(double)), *h2 = calloc(r->count ? r->count : 1, sizeof(double));
            for (uint32_t i = 0; ud && i < r->count; i++) /* warm: the velocity the particles last moved by (imp_setup) */
                ud[2 * i] = r->p[i].ux, ud[2 * i + 1] = r->p[i].uy;
            ok = ud && h2 && solve_positions(s, cfg, ud, h2, &out);
            for (uint32_t i = 0; ok && i < r->count; i++) {
                hp[i] = (float)h2[i];
                u[2 * i] = (float)ud[2 * i], u[2 * i + 1] = (float)ud[2 * i + 1];
            }
            free(ud), free(h2);
        } else {
            ok = lf_ref_imp_solve(s, cfg, hp, &out);
            if (ok)
                lf_ref_imp_velocity(s, hp, u);
        }
    }
    if (ok) {
        out.dt_adv = prm->max_dt;
        for (uint32_t i = 0; i < r->count; i++) {
            float sp = hypotf(u[2 * i], u[2 * i + 1]), b = sp > 0 ? fmaxf(prm->cfl * r->p[i].l / sp, 1e-9f) : prm->max_dt;
            float *v = &r->vel[4 * i];
            v[0] = u[2 * i];
            v[1] = u[2 * i + 1];
            v[2] = b;
            v[3] = r->p[i].T;
            out.dt_adv = fminf(out.dt_adv, b);
            out.dh_rel = fmaxf(out.dh_rel, fabsf(hp[i] - r->p[i].h) / r->p[i].h);
            if (h_new)
                h_new[i] = hp[i];
            if (cfg->max_move > 0 && dt * sp > cfg->max_move * r->p[i].l)
                out.refused = 1;
        }
        ok = !out.refused;
    }
    if (ok) {
        r->st.dt = dt;
        lf_ref_advect(r, dt);
    }
    lf_ref_imp_destroy(s);
    free(hp), free(u);
    if (info)
        *info = out;
    return ok;
}
