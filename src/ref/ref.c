/* Plain-C reference of the simulation passes (see ref.h). */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include "ref/ref.h"
#include "lf_kernels.h"

static float clampf(float v, float a, float b) { return v < a ? a : v > b ? b : v; }

static float bits_float(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t float_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

void lf_ref_box(const Particle *p, uint32_t n, float box[4])
{
    box[0] = box[1] = 3.4028235e38f;
    box[2] = box[3] = 0;
    for (uint32_t i = 0; i < n; i++)
        if (!(p[i].meta & LF_META_DEAD)) {
            box[0] = fminf(box[0], fmaxf(p[i].x, 0));
            box[1] = fminf(box[1], fmaxf(p[i].y, 0));
            box[2] = fmaxf(box[2], fmaxf(p[i].x, 0));
            box[3] = fmaxf(box[3], fmaxf(p[i].y, 0));
        }
}

void lf_ref_grid_size(const SimParams *prm, const float box[4], SimState *st)
{
    float lo[2] = { 0, 0 }, hi[2] = { prm->width, prm->height };
    if (box && box[0] <= box[2] && box[1] <= box[3]) {
        lo[0] = box[0], lo[1] = box[1], hi[0] = box[2], hi[1] = box[3];
    }
    float lmax;
    memcpy(&lmax, &st->lmax_bits, sizeof lmax);
    lmax = fmaxf(lmax, prm->l_ref);
    float c0 = lmax;
    uint32_t total = 0, acc = 0;
    for (uint32_t b = 0; b < LF_LHIST_BINS; b++)
        total += st->lhist[b];
    uint32_t need = (uint32_t)ceilf((float)LF_LEVEL0_SHARE * (float)total);
    for (uint32_t b = 0; b < LF_LHIST_BINS && total > 0; b++) {
        acc += st->lhist[b];
        if (acc >= need) {
            c0 = clampf(lf_lhist_edge(b, prm->l_min), prm->l_ref, lmax);
            break;
        }
    }
    st->nlevels = c0 * (float)LF_LEVEL_SPLIT < lmax ? 2 : 1;
    uint32_t base = 0;
    for (uint32_t k = 0; k < st->nlevels; k++) {
        float c = k + 1 == st->nlevels ? lmax : c0;
        float x0 = floorf(lo[0] / c) * c, y0 = floorf(lo[1] / c) * c;
        uint32_t nx = (uint32_t)floorf((hi[0] - x0) / c) + 1, ny = (uint32_t)floorf((hi[1] - y0) / c) + 1;
        uint32_t mx = (uint32_t)ceilf(prm->width / c) + 1, my = (uint32_t)ceilf(prm->height / c) + 1;
        st->lv_cell[k] = c;
        st->lv_x0[k] = x0;
        st->lv_y0[k] = y0;
        st->lv_gnx[k] = nx < mx ? nx : mx;
        st->lv_gny[k] = ny < my ? ny : my;
        st->lv_base[k] = base;
        base += st->lv_gnx[k] * st->lv_gny[k];
    }
    st->ncells = base;
    st->nblocks = (st->ncells + 1 + LF_SCAN_BLOCK - 1) / LF_SCAN_BLOCK;
    /* as step_begin: the step's thickness pass refills them */
    st->lmax_bits = 0;
    memset(st->lhist, 0, sizeof st->lhist);
}

static uint32_t level_of(const SimState *st, float l)
{
    uint32_t k = 0;
    while (k + 1 < st->nlevels && l > st->lv_cell[k])
        k++;
    return k;
}

static uint32_t particle_level(const Particle *p) { return (p->meta & LF_META_LEVEL_BITS) >> LF_META_LEVEL_SHIFT; }

static void cell_of(const SimState *st, uint32_t k, float x, float y, int *cx, int *cy)
{
    *cx = (int)clampf(floorf((x - st->lv_x0[k]) / st->lv_cell[k]), 0, (float)st->lv_gnx[k] - 1);
    *cy = (int)clampf(floorf((y - st->lv_y0[k]) / st->lv_cell[k]), 0, (float)st->lv_gny[k] - 1);
}

uint32_t lf_ref_sort(const SimParams *prm, const SimState *st, const Particle *in, uint32_t n_all,
                     Particle *out, uint32_t *cell_start, uint32_t *sorted_idx)
{
    uint32_t nb = st->ncells + 1;
    uint32_t *fill = calloc(nb, sizeof *fill);
    uint32_t *key = malloc((n_all ? n_all : 1) * sizeof *key);
    uint32_t *level = malloc((n_all ? n_all : 1) * sizeof *level);
    memset(cell_start, 0, (nb + 1) * sizeof *cell_start);
    for (uint32_t i = 0; i < n_all; i++) {
        int cx, cy;
        uint32_t k = level_of(st, in[i].l_want);
        cell_of(st, k, in[i].x, in[i].y, &cx, &cy);
        level[i] = k;
        key[i] = (in[i].meta & LF_META_DEAD) ? st->ncells : st->lv_base[k] + (uint32_t)cy * st->lv_gnx[k] + (uint32_t)cx;
        cell_start[key[i] + 1]++;
    }
    for (uint32_t c = 0; c < nb; c++)
        cell_start[c + 1] += cell_start[c];
    for (uint32_t i = 0; i < n_all; i++) /* in index order: stable */
        sorted_idx[cell_start[key[i]] + fill[key[i]]++] = i;
    uint32_t count = cell_start[st->ncells];
    for (uint32_t k = 0; k < count; k++) {
        out[k] = in[sorted_idx[k]];
        out[k].meta = (out[k].meta & ~LF_META_LEVEL_BITS) | (level[sorted_idx[k]] << LF_META_LEVEL_SHIFT);
    }
    free(fill);
    free(key);
    free(level);
    return count;
}

void lf_ref_terrain_gradient(const SimParams *prm, const float *z, float *tg)
{
    int nx = (int)prm->tnx, ny = (int)prm->tny;
#define Z(i, j) z[(size_t)(j) * nx + (i)]
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            int i0 = i - 1 < 0 ? 0 : (i - 1 > nx - 2 ? nx - 2 : i - 1);
            int j0 = j - 1 < 0 ? 0 : (j - 1 > ny - 2 ? ny - 2 : j - 1);
            int ja = j - 1 < 0 ? 0 : j - 1, jb = j > ny - 1 ? ny - 1 : j;
            int ia = i - 1 < 0 ? 0 : i - 1, ib = i > nx - 1 ? nx - 1 : i;
            size_t k = ((size_t)j * (nx + 1) + i) * 2;
            tg[k] = 0.5f * ((Z(i0 + 1, ja) - Z(i0, ja)) + (Z(i0 + 1, jb) - Z(i0, jb))) / prm->tcell;
            tg[k + 1] = 0.5f * ((Z(ia, j0 + 1) - Z(ia, j0)) + (Z(ib, j0 + 1) - Z(ib, j0))) / prm->tcell;
        }
#undef Z
}

double lf_ref_edit_weight(double d, double f)
{
    if (d <= 0)
        return 1.0;
    if (!(f > 0) || d >= f)
        return 0.0;
    double s = d / f;
    return 1.0 - s * s * (3.0 - 2.0 * s);
}

/* Distance from (x, y) to the edit's shape, 0 inside. */
static double edit_distance(const lf_terrain_edit *e, double x, double y)
{
    double cx = e->points_m[0][0], cy = e->points_m[0][1];
    if (e->shape == LF_EDIT_DISC)
        return fmax(hypot(x - cx, y - cy) - e->radius_m, 0.0);
    if (e->shape == LF_EDIT_BOX) {
        double a = e->angle_deg * (3.14159265358979323846 / 180.0);
        double u = (x - cx) * cos(a) + (y - cy) * sin(a), v = -(x - cx) * sin(a) + (y - cy) * cos(a);
        double qu = fmax(fabs(u) - 0.5 * e->length_m, 0.0), qv = fmax(fabs(v) - 0.5 * e->width_m, 0.0);
        return hypot(qu, qv);
    }
    double m = INFINITY;
    for (int k = 1; k < e->n_points; k++) {
        double ax = e->points_m[k - 1][0], ay = e->points_m[k - 1][1];
        double bx = e->points_m[k][0] - ax, by = e->points_m[k][1] - ay, l2 = bx * bx + by * by;
        double s = l2 > 0 ? ((x - ax) * bx + (y - ay) * by) / l2 : 0.0;
        s = s < 0 ? 0 : s > 1 ? 1 : s;
        m = fmin(m, hypot(x - ax - s * bx, y - ay - s * by));
    }
    return fmax(m - 0.5 * e->width_m, 0.0);
}

uint32_t lf_ref_terrain_edit(const SimParams *prm, const lf_terrain_edit *e, float *terrain, uint32_t *flags)
{
    uint32_t changed = 0, ntx = (prm->tnx + LF_TILE - 1) / LF_TILE;
    for (uint32_t j = 0; j < prm->tny; j++)
        for (uint32_t i = 0; i < prm->tnx; i++) {
            double w = lf_ref_edit_weight(edit_distance(e, (i + 0.5) * prm->tcell, (j + 0.5) * prm->tcell), e->falloff_m);
            if (w <= 0)
                continue;
            float *z = &terrain[(size_t)j * prm->tnx + i];
            double h = e->height_m, dz;
            switch (e->op) {
            case LF_EDIT_RAISE: dz = h; break;
            case LF_EDIT_LOWER: dz = -h; break;
            case LF_EDIT_SET: dz = h - *z; break;
            case LF_EDIT_CARVE: dz = fmin(h - *z, 0.0); break;
            default: dz = fmax(h - *z, 0.0); break;
            }
            float zn = (float)(*z + w * dz);
            if (zn != *z) {
                *z = zn;
                changed++;
                if (flags)
                    flags[(j / LF_TILE) * ntx + i / LF_TILE] |= LF_TILE_ACTIVE;
            }
        }
    return changed;
}

/* Every sorted particle j that may lie within rho of (xx, yy): on each level
 * lv_ that holds particles, the cells within R = ceil(rho / cell) of the
 * point's own, in the order the GPU walks them (rows of contiguous ranges).
 * rho may use LV_CELL. */
#define LV_CELL ((r)->st.lv_cell[lv_])
#define FOR_NEIGHBOURS(r, xx, yy, rho, j)                                                               \
    for (uint32_t lv_ = 0; lv_ < (r)->st.nlevels; lv_++)                                               \
        if (!level_empty(r, lv_))                                                                       \
            for (int cx_, cy_, R_ = reach(&(r)->st, lv_, xx, yy, (rho), &cx_, &cy_), dy_ = -R_; dy_ <= R_; dy_++) \
                for (int dx_ = -R_; dx_ <= R_; dx_++)                                                   \
                    if (cx_ + dx_ >= 0 && cy_ + dy_ >= 0 && cx_ + dx_ < (int)(r)->st.lv_gnx[lv_] &&        \
                        cy_ + dy_ < (int)(r)->st.lv_gny[lv_])                                              \
                        for (uint32_t c_ = (r)->st.lv_base[lv_] + (uint32_t)(cy_ + dy_) * (r)->st.lv_gnx[lv_] + \
                                           (uint32_t)(cx_ + dx_),                                          \
                                      j = (r)->cell_start[c_];                                             \
                             j < (r)->cell_start[c_ + 1]; j++)

/* Level k's cell of (x, y) and the reach in cells of a query of radius rho. */
static int reach(const SimState *st, uint32_t k, float x, float y, float rho, int *cx, int *cy)
{
    cell_of(st, k, x, y, cx, cy);
    return (int)ceilf(rho / st->lv_cell[k]);
}

static bool level_empty(const lf_ref *r, uint32_t k)
{
    uint32_t first = r->st.lv_base[k];
    return r->cell_start[first] == r->cell_start[first + r->st.lv_gnx[k] * r->st.lv_gny[k]];
}

void lf_ref_thickness(lf_ref *r, uint32_t arg)
{
    const SimParams *prm = r->prm;
    float *hl = malloc((r->count ? r->count : 1) * 2 * sizeof(float));
    float *wants = malloc((r->count ? r->count : 1) * sizeof(float));
    for (uint32_t i = 0; i < r->count; i++) {
        const Particle *pi = &r->p[i];
        float li = arg == 0 ? pi->l : r->aux[2 * i + 1];
        double h = 0;
        FOR_NEIGHBOURS(r, pi->x, pi->y, 0.5f * (li + LV_CELL), j) {
            float lj = arg == 0 ? r->p[j].l : r->aux[2 * j + 1];
            h += r->p[j].V * lf_wendland(hypotf(pi->x - r->p[j].x, pi->y - r->p[j].y), 0.5f * (li + lj));
        }
        h -= prm->self_eps * pi->V * lf_wendland(0, li);
        float want = clampf(prm->eta * sqrtf(pi->V / (float)h), prm->l_min, prm->l_cap);
        hl[2 * i] = (float)h;
        hl[2 * i + 1] = fminf(want, r->st.lv_cell[particle_level(pi)]);
        wants[i] = want;
    }
    for (uint32_t i = 0; i < r->count; i++) {
        if (arg == 0) {
            r->aux[2 * i] = hl[2 * i];
            r->aux[2 * i + 1] = hl[2 * i + 1];
        } else {
            r->p[i].h = hl[2 * i];
            r->p[i].l = hl[2 * i + 1];
            r->p[i].l_want = wants[i];
            uint32_t bits;
            memcpy(&bits, &wants[i], sizeof bits);
            if (bits > r->st.lmax_bits)
                r->st.lmax_bits = bits;
            r->st.lhist[lf_lhist_bin(wants[i], prm->l_min)]++;
        }
    }
    free(hl);
    free(wants);
}

void lf_ref_terrain_grad_at(const lf_ref *r, float x, float y, float g[2])
{
    const SimParams *prm = r->prm;
    float gx = clampf(x / prm->tcell, 0, (float)prm->tnx - 1e-4f), gy = clampf(y / prm->tcell, 0, (float)prm->tny - 1e-4f);
    int i = (int)floorf(gx), j = (int)floorf(gy);
    float fx = gx - i, fy = gy - j;
    size_t w = prm->tnx + 1, k = (size_t)j * w + i;
    for (int c = 0; c < 2; c++) {
        float a = r->tgrad[2 * k + c] * (1 - fx) + r->tgrad[2 * (k + 1) + c] * fx;
        float b = r->tgrad[2 * (k + w) + c] * (1 - fx) + r->tgrad[2 * (k + w + 1) + c] * fx;
        g[c] = a * (1 - fy) + b * fy;
    }
}

float lf_ref_viscosity(const SimParams *prm, float T)
{
    return lf_viscosity(prm->visc_model, prm->mu0, prm->visc_b, prm->visc_t0, prm->vft_a, prm->vft_b, prm->vft_c, prm->mu_max, T);
}

void lf_ref_bed_gradient(const lf_ref *r, const Particle *pi, double det, const double L[3], const double ga[2], float g[2])
{
    lf_ref_terrain_grad_at(r, pi->x, pi->y, g);
    if (det >= LF_GRAD_DET_MIN || !r->prm->well_balanced)
        return;
    /* the bed's share s of the plain sum's normalisation L_i, -ga / |ga| the kernel's empty side */
    double ga_n = hypot(ga[0], ga[1]);
    float rise = ga_n > 0 ? (float)(-(g[0] * ga[0] + g[1] * ga[1]) / ga_n * pi->l) : 0.0f;
    float s = lf_shore_share((float)det, rise, pi->h);
    float lx = (float)(L[0] * g[0] + L[1] * g[1]), ly = (float)(L[1] * g[0] + L[2] * g[1]);
    g[0] += (lx - g[0]) * s;
    g[1] += (ly - g[1]) * s;
}

void lf_ref_gradient(lf_ref *r)
{
    const SimParams *prm = r->prm;
    for (uint32_t i = 0; i < r->count; i++) {
        const Particle *pi = &r->p[i];
        /* gradient.comp: sum_j V_j gradW_ij, sum_j A_j gradW_ij, L_i = sum_j A_j (x_j - x_i) (x) gradW_ij */
        double gh[2] = { 0, 0 }, ga[2] = { 0, 0 }, L[3] = { 0, 0, 0 };
        FOR_NEIGHBOURS(r, pi->x, pi->y, 0.5f * (pi->l + LV_CELL), j) {
            float dx = pi->x - r->p[j].x, dy = pi->y - r->p[j].y, rr = hypotf(dx, dy);
            if (j == i || rr <= 0)
                continue;
            float w = lf_spiky_dr(rr, 0.5f * (pi->l + r->p[j].l)) / rr, A = r->p[j].V / r->p[j].h;
            gh[0] += r->p[j].V * w * dx;
            gh[1] += r->p[j].V * w * dy;
            ga[0] += A * w * dx;
            ga[1] += A * w * dy;
            L[0] -= A * w * dx * dx;
            L[1] -= A * w * dx * dy;
            L[2] -= A * w * dy * dy;
        }
        double det = L[0] * L[2] - L[1] * L[1];
        if (det >= LF_GRAD_DET_MIN) {
            double d[2] = { gh[0] - pi->h * ga[0], gh[1] - pi->h * ga[1] };
            gh[0] = (L[2] * d[0] - L[1] * d[1]) / det + pi->h * ga[0];
            gh[1] = (L[0] * d[1] - L[1] * d[0]) / det + pi->h * ga[1];
        }
        float gb[2];
        lf_ref_bed_gradient(r, pi, det, L, ga, gb);
        float gs[2] = { gb[0] + (float)gh[0], gb[1] + (float)gh[1] };
        float c = lf_green_source(prm->beta, pi->h, prm->rho, prm->g, lf_ref_viscosity(prm, pi->T));
        float *g = &r->grad[4 * i];
        g[0] = gs[0];
        g[1] = gs[1];
        g[2] = c * gs[0];
        g[3] = c * gs[1];
    }
}

float lf_ref_yield_factor(const SimParams *prm, float h, const float gs[2])
{
    return lf_yield_factor(prm->yield, prm->rho, prm->g, h, hypotf(gs[0], gs[1]));
}

float lf_ref_yield_tangent(const SimParams *prm, float h, const float gs[2])
{
    return lf_yield_tangent(prm->yield, prm->rho, prm->g, h, hypotf(gs[0], gs[1]));
}

float lf_ref_velocity(lf_ref *r)
{
    const SimParams *prm = r->prm;
    float dt_min = prm->max_dt, adv_min = prm->max_dt;
    for (uint32_t i = 0; i < r->count; i++) {
        const Particle *pi = &r->p[i];
        const float *gs = &r->grad[4 * i];
        float h = pi->h, mu = lf_ref_viscosity(prm, pi->T);
        float D = lf_diffusivity(prm->rho, prm->g, h, mu);
        float f = lf_ref_yield_factor(prm, h, gs);
        float u[2], dt_diff;
        if (prm->velocity_model == LF_VM_LOCAL) {
            float c = -lf_mobility(prm->rho, prm->g, h, mu) * f;
            u[0] = c * gs[0];
            u[1] = c * gs[1];
            dt_diff = pi->l * pi->l / D;
        } else if (prm->velocity_model == LF_VM_EXPLICIT) {
            float nu = mu / prm->rho;
            double lap[2] = { 0, 0 };
            bool coupled = false;
            FOR_NEIGHBOURS(r, pi->x, pi->y, 0.5f * (pi->l + LV_CELL), j) {
                if (j == i)
                    continue;
                const Particle *pj = &r->p[j];
                float w = 2 * (pj->V / pj->h) * lf_wendland_dr_over_r(hypotf(pi->x - pj->x, pi->y - pj->y), 0.5f * (pi->l + pj->l));
                lap[0] += w * (pi->ux - pj->ux);
                lap[1] += w * (pi->uy - pj->uy);
                coupled = coupled || w != 0;
            }
            u[0] = -prm->g * gs[0] * f + nu * (float)lap[0];
            u[1] = -prm->g * gs[1] * f + nu * (float)lap[1];
            dt_diff = pi->l / sqrtf(prm->g * h);
            if (coupled)
                dt_diff = fminf(dt_diff, 0.15f * pi->l * pi->l / nu);
            float sp = hypotf(pi->ux, pi->uy);
            if (sp > 0)
                dt_diff = fminf(dt_diff, pi->l / sp);
        } else {
            int series = prm->velocity_model == LF_VM_GREEN_SERIES;
            float k = sqrtf(prm->beta) / h, Ai = pi->V / h, X = k * sqrtf(Ai / (float)LF_PI);
            double ws = Ai * (series ? lf_k0_series_disc_mean(X) : lf_k0_disc_mean(X)) * lf_wendland(0, pi->l);
            double num[2] = { ws * r->grad[4 * i + 2], ws * r->grad[4 * i + 3] }, den = ws;
            FOR_NEIGHBOURS(r, pi->x, pi->y, 0.5f * (pi->l + LV_CELL), j) {
                if (j == i)
                    continue;
                const Particle *pj = &r->p[j];
                float rr = hypotf(pi->x - pj->x, pi->y - pj->y), lij = 0.5f * (pi->l + pj->l);
                if (rr >= lij)
                    continue;
                float kr = fmaxf(k * rr, 1e-6f);
                double w = (pj->V / pj->h) * (series ? lf_k0_series(kr) : lf_k0(kr)) * lf_wendland(rr, lij);
                num[0] += w * r->grad[4 * j + 2];
                num[1] += w * r->grad[4 * j + 3];
                den += w;
            }
            u[0] = (float)(-(num[0] / den) / (prm->beta * h)) * f;
            u[1] = (float)(-(num[1] / den) / (prm->beta * h)) * f;
            dt_diff = fmaxf(pi->l * pi->l, h * h / prm->beta) / D;
        }
        if (prm->thermal && prm->k_lava > 0)
            dt_diff = fminf(dt_diff, 0.1f * pi->l * pi->l * prm->rho_cp / prm->k_lava);
        float dt = dt_diff, dt_adv = prm->thermal && prm->k_lava > 0 ? 0.1f * pi->l * pi->l * prm->rho_cp / prm->k_lava : 3.0e38f;
        if (prm->velocity_model != LF_VM_EXPLICIT) {
            float sp = hypotf(u[0], u[1]);
            if (sp > 0) {
                dt = fminf(dt, pi->l / sp);
                dt_adv = fminf(dt_adv, pi->l / sp);
            }
        }
        dt = fmaxf(prm->cfl * dt, 1e-9f);
        adv_min = fminf(adv_min, fmaxf(prm->cfl * dt_adv, 1e-9f));
        if (prm->still_time > 0) {
            float sp = prm->velocity_model == LF_VM_EXPLICIT ? hypotf(pi->ux, pi->uy) : hypotf(u[0], u[1]);
            r->st.umax_bits = float_bits(sp) > r->st.umax_bits ? float_bits(sp) : r->st.umax_bits;
        }
        float *v = &r->vel[4 * i];
        v[0] = u[0];
        v[1] = u[1];
        v[2] = dt;
        v[3] = pi->T;
        dt_min = fminf(dt_min, dt);
    }
    if (prm->integrator == LF_INT_IMPLICIT)
        r->st.adv_bits = float_bits(adv_min);
    return dt_min;
}

void lf_ref_advect(lf_ref *r, float dt)
{
    const SimParams *prm = r->prm;
    for (uint32_t i = 0; i < r->count; i++) {
        Particle *p = &r->p[i];
        float T_step = p->T; /* this step's viscosity is at the temperature before the heat update */
        p->T = r->vel[4 * i + 3];
        if (p->meta & LF_META_SOLID) {
            p->meta |= LF_META_DEAD;
            r->st.solidified[p->meta & LF_META_VENT_MASK]++;
            continue;
        }
        float u = r->vel[4 * i], v = r->vel[4 * i + 1];
        if (prm->velocity_model == LF_VM_EXPLICIT) { /* basal drag implicit */
            float damp = 1 + 3 * (lf_ref_viscosity(prm, T_step) / prm->rho) * dt / (p->h * p->h);
            u = (p->ux + dt * u) / damp;
            v = (p->uy + dt * v) / damp;
        }
        p->x += dt * u;
        p->y += dt * v;
        p->ux = u;
        p->uy = v;
        if (!(p->x >= 0 && p->y >= 0 && p->x < prm->width && p->y < prm->height)) {
            p->meta |= LF_META_DEAD;
            r->st.outflow[p->meta & LF_META_VENT_MASK]++;
        }
    }
}

void lf_ref_field(const lf_ref *r, float *hl, float *field, float *flow)
{
    const SimParams *prm = r->prm;
    size_t nt = (size_t)prm->tnx * prm->tny;
    float c2 = prm->tcell * prm->tcell;
    double *cov = calloc(nt ? nt : 1, sizeof *cov);
    /* field_cover: c_t = sum A W */
    for (uint32_t ty = 0; ty < prm->tny; ty++)
        for (uint32_t tx = 0; tx < prm->tnx; tx++) {
            float x = (tx + 0.5f) * prm->tcell, y = (ty + 0.5f) * prm->tcell;
            double c = 0;
            if (r->count)
                FOR_NEIGHBOURS(r, x, y, LV_CELL, j)
                    c += (r->p[j].V / hl[4 * j]) * lf_wendland(hypotf(x - r->p[j].x, y - r->p[j].y), hl[4 * j + 1]);
            cov[(size_t)ty * prm->tnx + tx] = c;
        }
    /* footprint: S_j over the covered texels, else over the plain footprint (-S_j) */
    for (uint32_t j = 0; j < r->count; j++) {
        const Particle *pj = &r->p[j];
        float l = hl[4 * j + 1];
        int lo[2], hi[2];
        lf_ref_texel_range(prm, pj->x, pj->y, l, lo, hi);
        double S = 0;
        for (int ty = lo[1]; ty <= hi[1]; ty++)
            for (int tx = lo[0]; tx <= hi[0]; tx++) {
                double c = cov[(size_t)ty * prm->tnx + (size_t)tx];
                if (c >= 0.5)
                    S += lf_wendland(hypotf((tx + 0.5f) * prm->tcell - pj->x, (ty + 0.5f) * prm->tcell - pj->y), l) / c;
            }
        if (S > 0) {
            hl[4 * j + 2] = (float)(S * c2);
            continue;
        }
        float rd = lf_deposit_radius(l, prm->tcell);
        lf_ref_texel_range(prm, pj->x, pj->y, rd, lo, hi);
        for (int ty = lo[1]; ty <= hi[1]; ty++)
            for (int tx = lo[0]; tx <= hi[0]; tx++)
                S += lf_wendland(hypotf((tx + 0.5f) * prm->tcell - pj->x, (ty + 0.5f) * prm->tcell - pj->y), rd);
        hl[4 * j + 2] = (float)(-S * c2);
    }
    /* footprint_sum: D_k = sum_i psi_ik V_i S_i over the S_i > 0 (0 for a lone particle) */
    for (uint32_t k = 0; k < r->count; k++) {
        const Particle *pk = &r->p[k];
        float l = hl[4 * k + 1];
        double D = 0;
        if (hl[4 * k + 2] > 0)
            FOR_NEIGHBOURS(r, pk->x, pk->y, fmaxf(LV_CELL, l), i)
                if (hl[4 * i + 2] > 0)
                    D += lf_wendland(hypotf(pk->x - r->p[i].x, pk->y - r->p[i].y), 0.5f * (hl[4 * i + 1] + l)) *
                         (double)r->p[i].V * hl[4 * i + 2];
        hl[4 * k + 3] = (float)D;
    }
    /* footprint_smooth: f_j = sum_k psi_jk V_k / D_k, written as 1 / f_j over S_j */
    for (uint32_t j = 0; j < r->count; j++) {
        const Particle *pj = &r->p[j];
        float l = hl[4 * j + 1];
        if (!(hl[4 * j + 2] > 0))
            continue;
        double f = 0;
        FOR_NEIGHBOURS(r, pj->x, pj->y, fmaxf(LV_CELL, l), k)
            if (hl[4 * k + 3] > 0)
                f += lf_wendland(hypotf(pj->x - r->p[k].x, pj->y - r->p[k].y), 0.5f * (hl[4 * k + 1] + l)) *
                     (double)r->p[k].V / hl[4 * k + 3];
        hl[4 * j + 2] = (float)(1.0 / f);
    }
    /* field: h = (1 / c_t) sum V W / S, the averages T and u */
    for (uint32_t ty = 0; ty < prm->tny; ty++)
        for (uint32_t tx = 0; tx < prm->tnx; tx++) {
            float x = (tx + 0.5f) * prm->tcell, y = (ty + 0.5f) * prm->tcell;
            size_t k = (size_t)ty * prm->tnx + tx;
            double c = cov[k], num = 0, heat = 0, mu = 0, mv = 0, lone = 0, lheat = 0, lu = 0, lv = 0;
            if (r->count)
                FOR_NEIGHBOURS(r, x, y, lf_deposit_radius(LV_CELL, prm->tcell), j) {
                    const Particle *pj = &r->p[j];
                    float rr = hypotf(x - pj->x, y - pj->y), S = hl[4 * j + 2];
                    float w = lf_wendland(rr, hl[4 * j + 1]);
                    double aw = (pj->V / hl[4 * j]) * w;
                    if (S > 0)
                        num += (double)pj->V * w / S;
                    heat += aw * pj->T, mu += aw * pj->ux, mv += aw * pj->uy;
                    if (S < 0) {
                        double q = (double)pj->V * lf_wendland(rr, lf_deposit_radius(hl[4 * j + 1], prm->tcell)) / -S;
                        lone += q, lheat += q * pj->T, lu += q * pj->ux, lv += q * pj->uy;
                    }
                }
            double h = (c >= 0.5 ? num / c : 0) + lone, f[3] = { 0, 0, 0 };
            if (c >= 0.5)
                f[0] = heat / c, f[1] = mu / c, f[2] = mv / c;
            else if (lone > 0)
                f[0] = lheat / lone, f[1] = lu / lone, f[2] = lv / lone;
            else
                h = 0;
            field[2 * k] = (float)h;
            field[2 * k + 1] = (float)f[0];
            if (flow) {
                flow[2 * k] = (float)f[1];
                flow[2 * k + 1] = (float)f[2];
            }
        }
    free(cov);
}

uint32_t lf_ref_heat(lf_ref *r)
{
    const SimParams *prm = r->prm;
    float dt = r->st.dt;
    uint32_t n_solid = 0;
    for (uint32_t i = 0; i < r->count; i++) {
        Particle *pi = &r->p[i];
        double q = 0;
        float lo = pi->T, hi = pi->T;
        FOR_NEIGHBOURS(r, pi->x, pi->y, 0.5f * (pi->l + LV_CELL), j) {
            const Particle *pj = &r->p[j];
            float rr = hypotf(pi->x - pj->x, pi->y - pj->y), lij = 0.5f * (pi->l + pj->l);
            if (j == i || rr >= lij)
                continue;
            q += (pj->V / pj->h) * fminf(pi->h, pj->h) * (pi->T - pj->T) * 2 * lf_wendland_dr_over_r(rr, lij);
            lo = fminf(lo, pj->T);
            hi = fmaxf(hi, pj->T);
        }
        lo = fminf(lo, fminf(prm->t_air, prm->t_ground));
        hi = fmaxf(hi, fmaxf(prm->t_air, prm->t_ground));
        float d;
        if (prm->crust) {
            float tau1 = r->st.t - pi->t_birth; /* the age at the step's end, as heat.comp */
            d = lf_crust_step(pi->T, pi->h, dt, tau1 - dt, tau1, prm->rho_cp, prm->eps_sigma, prm->convection,
                              prm->k_lava, prm->k_ground, prm->t_air, prm->t_ground, prm->k_lava * (float)q, lo, hi);
        } else {
            d = lf_heat_step(pi->T, pi->h, dt, prm->rho_cp, prm->eps_sigma, prm->convection, prm->k_ground,
                             prm->t_air, prm->t_ground, prm->k_lava * (float)q, lo, hi);
        }
        d += pi->T_lo;
        volatile float T = pi->T + d; /* the two-sum must round as the GPU's does */
        r->vel[4 * i + 3] = T;
        pi->T_lo = d - (T - pi->T);
        if (prm->solidify && T < prm->solidus) {
            pi->meta |= LF_META_SOLID;
            n_solid++;
        }
    }
    return n_solid;
}

/* A scatter, deliberately unlike the GPU's gather: each solid particle spreads
 * V over the texels of its footprint with weights normalised on the grid. */
void lf_ref_deposit(const lf_ref *r, float *terrain, float *deposit)
{
    const SimParams *prm = r->prm;
    float tc = prm->tcell;
    for (uint32_t i = 0; i < r->count; i++) {
        const Particle *p = &r->p[i];
        if (!(p->meta & LF_META_SOLID))
            continue;
        float rd = lf_deposit_radius(p->l, tc);
        double S = 0;
        for (uint32_t ty = 0; ty < prm->tny; ty++)
            for (uint32_t tx = 0; tx < prm->tnx; tx++)
                S += lf_wendland(hypotf((tx + 0.5f) * tc - p->x, (ty + 0.5f) * tc - p->y), rd);
        S *= (double)tc * tc;
        for (uint32_t ty = 0; ty < prm->tny; ty++)
            for (uint32_t tx = 0; tx < prm->tnx; tx++) {
                double w = lf_wendland(hypotf((tx + 0.5f) * tc - p->x, (ty + 0.5f) * tc - p->y), rd);
                if (w > 0) {
                    size_t k = (size_t)ty * prm->tnx + tx;
                    terrain[k] += (float)(p->V * w / S);
                    deposit[k] += (float)(p->V * w / S);
                }
            }
    }
}

float lf_ref_rate_integral(const LfVent *vt, float a, float b)
{
    a = fmaxf(a, vt->start);
    b = fminf(b, vt->stop);
    if (b <= a)
        return 0;
    if (vt->n_points == 0)
        return vt->rate * (b - a);
    double sum = 0;
    float t0 = vt->table_t[0], tn = vt->table_t[vt->n_points - 1];
    if (a < t0)
        sum += vt->table_q[0] * (fminf(b, t0) - a);
    if (b > tn)
        sum += vt->table_q[vt->n_points - 1] * (b - fmaxf(a, tn));
    for (uint32_t s = 0; s + 1 < vt->n_points; s++) {
        float s0 = vt->table_t[s], s1 = vt->table_t[s + 1], lo = fmaxf(a, s0), hi = fminf(b, s1);
        if (hi <= lo)
            continue;
        float q0 = vt->table_q[s], dq = (vt->table_q[s + 1] - q0) / (s1 - s0);
        sum += (q0 + dq * (0.5f * (lo + hi) - s0)) * (hi - lo);
    }
    return (float)sum;
}


static void set_slot(uint32_t *disp, int slot, uint32_t x, uint32_t y)
{
    disp[3 * slot] = x;
    disp[3 * slot + 1] = y;
    disp[3 * slot + 2] = 1;
}

void lf_ref_texel_range(const SimParams *prm, float x, float y, float r, int lo[2], int hi[2])
{
    float c[2] = { x, y };
    int n[2] = { (int)prm->tnx, (int)prm->tny };
    for (int a = 0; a < 2; a++) {
        int l = (int)floorf((c[a] - r) / prm->tcell - 0.5f), h = (int)floorf((c[a] + r) / prm->tcell - 0.5f) + 1;
        lo[a] = l < 0 ? 0 : l;
        hi[a] = h > n[a] - 1 ? n[a] - 1 : h;
    }
}

void lf_ref_step_begin(const SimParams *prm, SimState *st, uint32_t mode, uint32_t *disp)
{
    bool refresh = mode == LF_MODE_REFRESH;
    float rem = st->t_target - st->t;
    bool on = refresh || (rem > 1e-6f * fmaxf(st->t_target, 1.0f) && st->stopped == 0);
    st->is_active = on ? 1 : 0;
    bool has_box = st->bbox[0] <= st->bbox[2] && st->bbox[1] <= st->bbox[3];
    float box[4];
    for (int k = 0; k < 4; k++)
        box[k] = bits_float(st->bbox[k]);
    uint32_t lhist[LF_LHIST_BINS], lmax_bits = st->lmax_bits;
    memcpy(lhist, st->lhist, sizeof lhist);
    lf_ref_grid_size(prm, has_box ? box : NULL, st); /* resets the reductions */
    if (!refresh && on) {
        st->dt_bits = float_bits(prm->max_dt);
        st->adv_bits = st->dt_bits;
        st->umax_bits = 0;
        st->bbox[0] = st->bbox[1] = LF_BOX_NONE;
        st->bbox[2] = st->bbox[3] = 0;
        memcpy(st->lhist_prev, lhist, sizeof lhist); /* the last step's, for an attempt that runs out */
        st->lmax_prev = lmax_bits;
    } else { /* kept: no thickness pass refills them */
        memcpy(st->lhist, lhist, sizeof lhist);
        st->lmax_bits = lmax_bits;
    }
    if (refresh) {
        uint32_t now[4] = { LF_BOX_NONE, LF_BOX_NONE, 0, 0 };
        if (has_box) {
            int a0[2], a1[2], b0[2], b1[2];
            float reach = lf_deposit_radius(st->lv_cell[st->nlevels - 1], prm->tcell);
            lf_ref_texel_range(prm, box[0], box[1], reach, a0, a1);
            lf_ref_texel_range(prm, box[2], box[3], reach, b0, b1);
            now[0] = (uint32_t)a0[0] / LF_TILE, now[1] = (uint32_t)a0[1] / LF_TILE;
            now[2] = (uint32_t)b1[0] / LF_TILE, now[3] = (uint32_t)b1[1] / LF_TILE;
        }
        uint32_t scan[4];
        for (int k = 0; k < 4; k++) {
            uint32_t a = now[k], b = st->tile_region[k], c = st->dirty[k];
            if (k < 2)
                scan[k] = a < b ? (a < c ? a : c) : (b < c ? b : c);
            else
                scan[k] = a > b ? (a > c ? a : c) : (b > c ? b : c);
        }
        memcpy(st->tile_scan, scan, sizeof scan);
        memcpy(st->tile_region, now, sizeof now);
        st->dirty[0] = st->dirty[1] = LF_BOX_NONE;
        st->dirty[2] = st->dirty[3] = 0;
        uint32_t area = scan[0] <= scan[2] && scan[1] <= scan[3] ? (scan[2] - scan[0] + 1) * (scan[3] - scan[1] + 1) : 0;
        uint32_t groups = (area + LF_WG - 1) / LF_WG;
        set_slot(disp, LF_DISPATCH_TILE_SCAN, groups > 1 ? groups : 1, 1);
        set_slot(disp, LF_DISPATCH_TILES, 0, 1);
    }
    st->n_solid = 0;
    st->box[0] = st->box[1] = LF_BOX_NONE;
    st->box[2] = st->box[3] = 0;
    uint32_t a = on ? 1 : 0;
    set_slot(disp, LF_DISPATCH_PARTICLES, a * ((st->count_all + LF_WG - 1) / LF_WG), 1);
    set_slot(disp, LF_DISPATCH_CELLS, a * ((st->ncells + 1 + LF_WG - 1) / LF_WG), 1);
    set_slot(disp, LF_DISPATCH_SCAN, a * st->nblocks, 1);
    set_slot(disp, LF_DISPATCH_ONE, a, 1);
    set_slot(disp, LF_DISPATCH_EMIT, 0, 1);
    set_slot(disp, LF_DISPATCH_COPY, (st->count_all + LF_WG - 1) / LF_WG, 1);
    set_slot(disp, LF_DISPATCH_DEPOSIT, 0, 0);
    set_slot(disp, LF_DISPATCH_CORNERS, 0, 0);
    set_slot(disp, LF_DISPATCH_IMPLICIT, 0, 1);
    set_slot(disp, LF_DISPATCH_IMP_ITER, 0, 1);
    set_slot(disp, LF_DISPATCH_IMP_ONE, 0, 1);
}

int lf_ref_imp_begin(const SimParams *prm, SimState *st, uint32_t *disp)
{
    float bound = prm->fixed_dt > 0 && st->imp_retry == 0 ? prm->fixed_dt
                  : st->imp_dt > 0                        ? st->imp_dt
                                                          : bits_float(st->adv_bits);
    float expl = bits_float(st->dt_bits);
    int explicit_step = prm->auto_ratio > 0 && st->imp_redo == 0 &&
                        (prm->fixed_dt > 0 ? prm->fixed_dt <= expl : expl >= prm->auto_ratio * bound);
    st->imp_redo = 0;
    uint32_t nwg = (st->count + LF_WG - 1) / LF_WG;
    st->imp_nwg = nwg;
    st->imp_iter = 0;
    st->imp_adv_bits = float_bits(prm->max_dt);
    st->imp_move_bits = 0x7f800000u;
    if (explicit_step) {
        st->imp_done = LF_IMP_SKIPPED;
        nwg = 0;
    } else {
        float rem = st->t_target - st->t;
        st->dt = prm->fixed_steps ? bound
                 : rem <= bound * (1 + (float)LF_LAND_SLACK) ? rem
                 : rem < 2 * bound                          ? 0.5f * rem
                                                            : bound;
        st->imp_done = 0;
    }
    set_slot(disp, LF_DISPATCH_IMPLICIT, nwg, 1);
    set_slot(disp, LF_DISPATCH_IMP_ITER, nwg, 1);
    set_slot(disp, LF_DISPATCH_IMP_ONE, explicit_step ? 0 : 1, 1);
    return explicit_step;
}

bool lf_ref_vent_done(const LfVent *vt, float t)
{
    if (vt->release_n > 0 || t >= vt->stop)
        return true;
    if (vt->n_points == 0)
        return vt->rate <= 0;
    return t >= vt->table_t[vt->n_points - 1] && vt->table_q[vt->n_points - 1] <= 0;
}

void lf_ref_step_end(const SimParams *prm, SimState *st, uint32_t mode, uint32_t *disp)
{
    bool release = mode == LF_MODE_RELEASE;
    float dt = 0;
    if (!release) {
        float bound = prm->fixed_dt > 0 ? prm->fixed_dt : bits_float(st->dt_bits);
        float rem = st->t_target - st->t;
        dt = prm->fixed_steps ? bound : rem <= bound * (1 + (float)LF_LAND_SLACK) ? rem : (rem < 2 * bound ? 0.5f * rem : bound);
        st->dt = dt;
        if (prm->integrator == LF_INT_IMPLICIT) { /* auto's explicit step: the next implicit attempt starts afresh */
            st->imp_dt = 0;
            st->imp_retry = 0;
        }
    }
    if (!release && dt > 0)
        st->imp_dt_last = dt; /* the implicit warm start's extrapolation (velocity.comp) */
    uint32_t total = 0;
    for (uint32_t v = 0; v < prm->n_vents; v++) {
        const LfVent *vt = &prm->vents[v];
        uint32_t n = 0;
        if (release) {
            n = vt->release_n;
        } else if (vt->release_n == 0) {
            float want = st->emit_frac[v] + lf_ref_rate_integral(vt, st->t, st->t + dt) / vt->v0;
            n = (uint32_t)floorf(want);
            st->emit_frac[v] = want - (float)n;
        }
        uint32_t used = st->count + total;
        uint32_t room = prm->max_particles - (used < prm->max_particles ? used : prm->max_particles);
        uint32_t ok = n < room ? n : room;
        st->capped[v] += n - ok;
        st->emit_off[v] = total;
        st->emit_n[v] = ok;
        st->emitted[v] += ok;
        total += ok;
    }
    st->n_new = total;
    st->count_all = st->count + total;
    st->next_id += total;
    disp[3 * LF_DISPATCH_EMIT] = total > 0 ? prm->n_vents + (total + LF_WG - 1) / LF_WG : 0;
    if (!release && prm->still_time > 0 && dt > 0) { /* [run] stop_when_still */
        bool over = st->next_id > 0;
        for (uint32_t v = 0; v < prm->n_vents; v++)
            over = over && lf_ref_vent_done(&prm->vents[v], st->t + dt);
        st->still_t = over && bits_float(st->umax_bits) < prm->still_speed ? st->still_t + dt : 0.0f;
        if (st->still_t >= prm->still_time)
            st->stopped = 1;
    }
    if (!release) { /* Kahan summation of t; volatile keeps each rounding */
        volatile float y = dt - st->t_comp;
        volatile float tt = st->t + y;
        volatile float c = (tt - st->t) - y;
        st->t_comp = c;
        st->t = tt;
        st->steps++;
        st->min_dt = fminf(st->min_dt, dt);
    }
}

void lf_ref_r2_point(const LfVent *vt, uint32_t seq, float *dx, float *dy)
{ /* R2 sequence in 0.32 fixed point, mapped to the disc, or along a fissure (u1 along, u2 across) */
    float u1 = (float)(uint32_t)(seq * 3242174889u + 2147483648u) * (1.0f / 4294967296.0f);
    float u2 = (float)(uint32_t)(seq * 2447445413u + 2147483648u) * (1.0f / 4294967296.0f);
    if (vt->n_line < 2) {
        float r = vt->radius * sqrtf(u1);
        *dx = r * cosf(6.28318530718f * u2);
        *dy = r * sinf(6.28318530718f * u2);
        return;
    }
    float s = u1 * vt->line_cum[vt->n_line - 1];
    uint32_t k = 0;
    while (k + 2 < vt->n_line && s >= vt->line_cum[k + 1])
        k++;
    float ax = vt->line[2 * k], ay = vt->line[2 * k + 1], bx = vt->line[2 * k + 2], by = vt->line[2 * k + 3];
    float len = vt->line_cum[k + 1] - vt->line_cum[k];
    float ex = (bx - ax) / len, ey = (by - ay) / len, along = s - vt->line_cum[k], across = (u2 - 0.5f) * vt->width;
    *dx = ax + ex * along + -ey * across;
    *dy = ay + ey * along + ex * across;
}

void lf_ref_emit_candidate(const LfVent *vt, uint32_t seq, uint32_t c, float l_ref, float *dx, float *dy)
{
    if (vt->n_line >= 2) {
        lf_ref_r2_point(vt, seq + c * (uint32_t)LF_EMIT_STRIDE, dx, dy);
        return;
    }
    lf_ref_r2_point(vt, seq, dx, dy);
    if (c > 0) {
        LfVent j = *vt;
        j.radius = fminf((float)LF_EMIT_JITTER * l_ref, vt->radius);
        float jx, jy;
        lf_ref_r2_point(&j, seq + c * (uint32_t)LF_EMIT_STRIDE, &jx, &jy);
        *dx += jx;
        *dy += jy;
        float r = sqrtf(*dx * *dx + *dy * *dy);
        if (r > vt->radius) { /* mirrored back across the rim */
            float f = (2.0f * vt->radius - r) / r;
            *dx *= f;
            *dy *= f;
        }
    }
}

/* Squared distance from (x, y) to the nearest live particle where this step
 * left it (p, in the grid's sorted order; it moved at most its level's cell;
 * grid NULL: none), capped at gap^2. */
static float live_nearest2(const lf_ref *grid, const Particle *p, float x, float y, float gap)
{
    float best = gap * gap;
    if (grid) {
        FOR_NEIGHBOURS(grid, x, y, gap + grid->st.lv_cell[lv_], j) {
            float dx = x - p[j].x, dy = y - p[j].y, d2 = dx * dx + dy * dy;
            best = d2 < best ? d2 : best;
        }
    }
    return best;
}

void lf_ref_emit(const SimParams *prm, SimState *st, Particle *p, const lf_ref *grid)
{
    float gap = (float)LF_EMIT_GAP * prm->l_ref;
    for (uint32_t v = 0; v < prm->n_vents; v++) {
        const LfVent *vt = &prm->vents[v];
        uint32_t n = st->emit_n[v], seq0 = st->emitted[v] - n;
        float seen[LF_EMIT_SEEN][2]; /* the vent's first new positions, which later ones keep clear of */
        for (uint32_t k = 0; k < n; k++) {
            uint32_t seq = seq0 + k;
            float dx = 0, dy = 0;
            if (vt->release_n > 0) { /* Vogel spiral: golden-angle turns, radius for equal areas */
                float r = vt->radius * sqrtf(((float)seq + 0.5f) / (float)vt->release_n);
                float a = (float)seq * 2.39996322972865332f;
                dx = r * cosf(a);
                dy = r * sinf(a);
            } else { /* the first candidate clear of every particle, else the farthest, where it lands */
                float best = -1;
                for (uint32_t c = 0; c < LF_EMIT_CANDIDATES; c++) {
                    float cx, cy;
                    lf_ref_emit_candidate(vt, seq, c, prm->l_ref, &cx, &cy);
                    float x = clampf(vt->x + cx, 0, prm->width * 0.99999f), y = clampf(vt->y + cy, 0, prm->height * 0.99999f);
                    float d2 = live_nearest2(st->count > 0 ? grid : NULL, p, x, y, gap);
                    for (uint32_t m = 0; k < LF_EMIT_SEEN && m < k; m++) {
                        float ex = x - seen[m][0], ey = y - seen[m][1], e2 = ex * ex + ey * ey;
                        d2 = e2 < d2 ? e2 : d2;
                    }
                    if (d2 > best)
                        best = d2, dx = cx, dy = cy;
                }
            }
            Particle *q = &p[st->count + st->emit_off[v] + k];
            *q = (Particle){ .x = clampf(vt->x + dx, 0, prm->width * 0.99999f),
                             .y = clampf(vt->y + dy, 0, prm->height * 0.99999f),
                             .V = vt->v0,
                             .T = vt->temperature,
                             .l = prm->l_ref,
                             .id = st->next_id - st->n_new + st->emit_off[v] + k,
                             .meta = v,
                             .l_want = prm->l_ref,
                             .t_birth = st->t };
            if (k < LF_EMIT_SEEN)
                seen[k][0] = q->x, seen[k][1] = q->y;
            uint32_t bx = float_bits(q->x), by = float_bits(q->y);
            st->bbox[0] = bx < st->bbox[0] ? bx : st->bbox[0];
            st->bbox[1] = by < st->bbox[1] ? by : st->bbox[1];
            st->bbox[2] = bx > st->bbox[2] ? bx : st->bbox[2];
            st->bbox[3] = by > st->bbox[3] ? by : st->bbox[3];
        }
    }
}

void lf_ref_footprint(const SimParams *prm, const Particle *p, float *S, uint32_t box[4])
{
    float rd = lf_deposit_radius(p->l, prm->tcell);
    int lo[2], hi[2];
    lf_ref_texel_range(prm, p->x, p->y, rd, lo, hi);
    double s = 0;
    for (int ty = lo[1]; ty <= hi[1]; ty++)
        for (int tx = lo[0]; tx <= hi[0]; tx++)
            s += lf_wendland(hypotf((tx + 0.5f) * prm->tcell - p->x, (ty + 0.5f) * prm->tcell - p->y), rd);
    *S = (float)(s * prm->tcell * prm->tcell);
    uint32_t b[4] = { (uint32_t)lo[0], (uint32_t)lo[1], (uint32_t)hi[0], (uint32_t)hi[1] };
    for (int k = 0; k < 2; k++) {
        box[k] = b[k] < box[k] ? b[k] : box[k];
        box[k + 2] = b[k + 2] > box[k + 2] ? b[k + 2] : box[k + 2];
    }
}

void lf_ref_solidify_plan(const SimParams *prm, SimState *st, uint32_t *disp)
{
    if (st->n_solid == 0)
        return;
    const uint32_t *b = st->box, w = LF_TEX_WG;
    for (int k = 0; k < 2; k++) {
        uint32_t t0 = b[k] / LF_TILE, t1 = b[k + 2] / LF_TILE;
        st->dirty[k] = t0 < st->dirty[k] ? t0 : st->dirty[k];
        st->dirty[k + 2] = t1 > st->dirty[k + 2] ? t1 : st->dirty[k + 2];
    }
    set_slot(disp, LF_DISPATCH_DEPOSIT, (b[2] - b[0] + 1 + w - 1) / w, (b[3] - b[1] + 1 + w - 1) / w);
    /* corner c's stencil reads texels c-1 and c */
    uint32_t c0[2], c1[2], n[2] = { prm->tnx, prm->tny };
    for (int k = 0; k < 2; k++) {
        c0[k] = b[k] >= 1 ? b[k] - 1 : 0;
        c1[k] = b[k + 2] + 2 < n[k] ? b[k + 2] + 2 : n[k];
        st->corner0[k] = c0[k];
    }
    set_slot(disp, LF_DISPATCH_CORNERS, (c1[0] - c0[0] + 1 + w - 1) / w, (c1[1] - c0[1] + 1 + w - 1) / w);
}

void lf_ref_tile_mark(const SimParams *prm, const Particle *p, const float *hl, uint32_t n, uint32_t *flags)
{
    uint32_t ntx = (prm->tnx + LF_TILE - 1) / LF_TILE;
    for (uint32_t i = 0; i < n; i++) {
        int lo[2], hi[2];
        lf_ref_texel_range(prm, p[i].x, p[i].y, lf_deposit_radius(hl[4 * i + 1], prm->tcell), lo, hi);
        for (int ty = lo[1] / LF_TILE; ty <= hi[1] / LF_TILE; ty++)
            for (int tx = lo[0] / LF_TILE; tx <= hi[0] / LF_TILE; tx++)
                flags[(uint32_t)ty * ntx + (uint32_t)tx] |= LF_TILE_ACTIVE;
    }
}

uint32_t lf_ref_tile_list(const SimParams *prm, SimState *st, uint32_t *flags, uint32_t *list)
{
    uint32_t ntx = (prm->tnx + LF_TILE - 1) / LF_TILE, n = 0;
    st->draw[0] = 6, st->draw[1] = st->count, st->draw[2] = st->draw[3] = 0;
    const uint32_t *s = st->tile_scan;
    if (s[0] > s[2] || s[1] > s[3])
        return 0;
    for (uint32_t ty = s[1]; ty <= s[3]; ty++)
        for (uint32_t tx = s[0]; tx <= s[2]; tx++) {
            uint32_t t = ty * ntx + tx;
            if (!flags[t])
                continue;
            list[n++] = t;
            flags[t] = (flags[t] & LF_TILE_ACTIVE) ? LF_TILE_WAS_ACTIVE : 0;
        }
    return n;
}

/* Texel e (0 .. LF_TILE^2 - 1) of a listed tile, as tile_texel() in
 * sim_common.glsl lays it out; false past the terrain's edge. */
static bool listed_texel(const SimParams *prm, uint32_t tile, uint32_t e, size_t *t)
{
    uint32_t ntx = (prm->tnx + LF_TILE - 1) / LF_TILE;
    uint32_t x = tile % ntx * LF_TILE + e % LF_TILE, y = tile / ntx * LF_TILE + e / LF_TILE;
    if (x >= prm->tnx || y >= prm->tny)
        return false;
    *t = (size_t)y * prm->tnx + x;
    return true;
}

void lf_ref_surface(const SimParams *prm, const float *terrain, const float *field, const float *flow, const float *deposit,
                    const uint32_t *list, uint32_t nlist, float *rgba, float *flow_rgba)
{
    for (uint32_t k = 0; k < nlist; k++)
        for (uint32_t e = 0; e < LF_TILE * LF_TILE; e++) {
            size_t t;
            if (!listed_texel(prm, list[k], e, &t))
                continue;
            float *o = &rgba[4 * t];
            o[0] = terrain[t];
            o[1] = field[2 * t];
            o[2] = field[2 * t] > 0 ? field[2 * t + 1] : 0.0f;
            o[3] = prm->solidify ? deposit[t] : 0.0f;
            float *q = &flow_rgba[4 * t];
            bool lava = field[2 * t] > 0;
            q[0] = lava ? flow[2 * t] : 0.0f;
            q[1] = lava ? flow[2 * t + 1] : 0.0f;
            q[2] = q[3] = 0.0f;
        }
}

void lf_ref_hazard(const SimParams *prm, const float *field, const uint32_t *list, uint32_t nlist, float t,
                   float *hazard)
{
    for (uint32_t k = 0; k < nlist; k++)
        for (uint32_t e = 0; e < LF_TILE * LF_TILE; e++) {
            size_t i;
            if (!listed_texel(prm, list[k], e, &i))
                continue;
            float h = field[2 * i];
            if (h > hazard[2 * i])
                hazard[2 * i] = h;
            if (hazard[2 * i + 1] < 0 && h > prm->hazard_threshold)
                hazard[2 * i + 1] = t;
        }
}

void lf_ref_query(const SimParams *prm, const float *field, const float *flow, const float *terrain, const float *deposit,
                  const float *xy, uint32_t n, float *out)
{
    int nx = (int)prm->tnx, ny = (int)prm->tny;
    for (uint32_t q = 0; q < n; q++) {
        float x = xy[2 * q], y = xy[2 * q + 1], *o = out + LF_QUERY_RESULT_FLOATS * q;
        bool inside = x >= 0 && y >= 0 && x <= prm->width && y <= prm->height;
        float fx = lf_grid_coord(x, prm->tcell, (float)nx), fy = lf_grid_coord(y, prm->tcell, (float)ny);
        int i0 = lf_grid_lower(fx, nx), j0 = lf_grid_lower(fy, ny);
        float wx = fx - (float)i0, wy = fy - (float)j0;
        float h = 0, b = 0, d = 0, wl = 0, ts = 0, ux = 0, uy = 0;
        for (int c = 0; c < 4; c++) {
            int di = c & 1, dj = c >> 1;
            float w = (di ? wx : 1.0f - wx) * (dj ? wy : 1.0f - wy);
            size_t k = (size_t)(j0 + dj) * prm->tnx + (size_t)(i0 + di);
            h += w * field[2 * k];
            b += w * terrain[k];
            if (deposit)
                d += w * deposit[k];
            if (field[2 * k] > 0 && w > 0) {
                wl += w;
                ts += w * field[2 * k + 1];
                ux += w * flow[2 * k];
                uy += w * flow[2 * k + 1];
            }
        }
        if (!inside) {
            for (int k = 0; k < LF_QUERY_RESULT_FLOATS; k++)
                o[k] = 0;
            o[2] = NAN;
            continue;
        }
        o[0] = h, o[1] = b + h, o[2] = wl > 0 ? ts / wl : NAN;
        o[3] = wl > 0 ? ux / wl : 0, o[4] = wl > 0 ? uy / wl : 0;
        o[5] = d, o[6] = b, o[7] = 1;
    }
}
