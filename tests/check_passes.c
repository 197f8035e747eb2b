/* Per-pass checks of the GPU simulation passes against the plain-C reference
 * (src/ref), in the spirit of dav1d's checkasm: one check per pass (or per
 * group of passes that cannot be observed apart), each on its own input from
 * a seeded generator, at several sizes, on a fresh simulation. A check
 * uploads what its passes read (their `reads` in src/sim/passes.def), runs
 * only them, downloads what they write and compares with the reference. A
 * failing check does not stop the others. Runs on lavapipe with validation
 * on; a validation message fails the check that caused it.
 *
 *   check_passes [--filter NAME] [--list] [--seed S]
 *
 * Every row of the pass table must be claimed by some check; the harness
 * fails at start-up otherwise. Exit status 0 only if every selected check
 * ran and passed. */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim/sim_internal.h"
#include "ref/ref.h"
#include "lf_kernels.h"
#include "testutil.h"

static uint32_t rng = 12345;
static float frand(void)
{
    rng = rng * 1664525u + 1013904223u;
    return (float)(rng >> 8) / 16777216.0f;
}

static uint32_t urand(uint32_t n) { return (uint32_t)(frand() * (float)n) % (n ? n : 1); }

static void log_cb(void *u, lf_log_level l, const char *m) { fprintf(stderr, "lavaflow: %s\n", m); }

/* max |a - b| relative to max |b| over n values */
static double max_rel_diff(const float *a, const float *b, size_t n, size_t stride, size_t off)
{
    double dmax = 0, bmax = 1e-30;
    for (size_t i = 0; i < n; i++) {
        double d = fabs((double)a[i * stride + off] - b[i * stride + off]);
        dmax = fmax(dmax, d);
        bmax = fmax(bmax, fabs(b[i * stride + off]));
    }
    return dmax / bmax;
}

/* Sorted particles as grid_reorder leaves them: P_OUT and the packed
 * neighbour data (x, y, V, l). */
static void upload_sorted(lf_sim *sim, const Particle *p, uint32_t n)
{
    float *nb = malloc((n ? n : 1) * 16);
    for (uint32_t i = 0; i < n; i++) {
        nb[4 * i] = p[i].x, nb[4 * i + 1] = p[i].y, nb[4 * i + 2] = p[i].V, nb[4 * i + 3] = p[i].l;
    }
    lf_sim_upload(sim, LF_B_P_OUT, 0, n * sizeof(Particle), p);
    lf_sim_upload(sim, LF_B_NBR, 0, (VkDeviceSize)n * 16, nb);
    free(nb);
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

static uint32_t fbits(float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    return u;
}

static float bitsf(uint32_t u)
{
    float f;
    memcpy(&f, &u, 4);
    return f;
}

/* ---- the running check ---- */

static lf_context *ctx;
static double worst; /* largest relative difference the running check compared */

/* A relative difference within tolerance; the largest goes into the report. */
#define DIFF(expr, tol)                                                                         \
    do {                                                                                        \
        double d_ = (expr);                                                                     \
        worst = fmax(worst, d_);                                                                \
        if (!(d_ < (tol)))                                                                      \
            fprintf(stderr, "%s:%d: %s = %g (tolerance %g)\n", __FILE__, __LINE__, #expr, d_, (double)(tol)); \
        REQUIRE(d_ < (tol));                                                                    \
    } while (0)

/* Buffers of the running check, freed after each size. */
static void *owned[256];
static int n_owned;
static void *alloc(size_t size)
{
    void *p = calloc(1, size ? size : 1);
    if (!p) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    if (n_owned < (int)(sizeof owned / sizeof owned[0]))
        owned[n_owned++] = p;
    return p;
}
static void free_owned(void)
{
    while (n_owned > 0)
        free(owned[--n_owned]);
}

/* One size: n particles (or scan cells), on an nx x ny terrain. */
typedef struct size_desc {
    uint32_t n;
    int nx, ny;
} size_desc;

/* ---- the fixture: a fresh simulation and a random input ---- */

typedef struct fix {
    lf_sim *sim;
    SimParams prm;
    lf_heightmap hm;
    float *tg;         /* reference terrain gradient of hm */
    uint32_t N;        /* particles generated */
    Particle *in;      /* unsorted, some dead */
    SimState st0;      /* the state before the sort */
    lf_ref ref;        /* sorted on the CPU: ref.p, ref.count, ref.cell_start, ref.st */
    uint32_t *idx;     /* the CPU sort's sorted index */
    SimState st;       /* the state a pass after the sort reads */
    uint32_t disp[LF_NUM_DISPATCH * 3];
} fix;

static bool fix_implicit; /* fix_open: the implicit integrator (its buffers and passes), model imp_model */
static lf_velocity_model imp_model = LF_VELOCITY_LOCAL;

static bool fix_open(fix *F, int nx, int ny)
{
    memset(F, 0, sizeof *F);
    lf_scene sc;
    lf_scene_defaults(&sc);
    if (fix_implicit) {
        sc.numerics.integrator = LF_INTEGRATOR_IMPLICIT;
        sc.numerics.velocity_model = LF_VELOCITY_LOCAL; /* the checks set imp_model in the parameters */
        sc.numerics.implicit_max_iterations = 80;
        sc.numerics.implicit_tolerance = 1e-4; /* above the pipelined CG's float floor (its true residual stalls near 3e-5) */
    } else {
        sc.numerics.integrator = LF_INTEGRATOR_EXPLICIT; /* the explicit step's passes */
    }
    sc.numerics.max_particles = 4096;
    sc.numerics.particle_spacing_m = 1.0;
    sc.numerics.kernel_radius_factor = 2.0;
    sc.effects.thermal = sc.effects.solidify = true;
    sc.hazard.outputs = true;
    sc.thermal.solidus_k = 1410;            /* about half the particles freeze */
    sc.thermal.lava_conductivity_wmk = 1e4; /* make lateral conduction visible */
    F->hm = (lf_heightmap){ .nx = nx, .ny = ny, .cell_m = 1.0 };
    F->hm.z = alloc(sizeof(float) * nx * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            F->hm.z[j * nx + i] = 0.1f * i + 0.05f * j + 0.5f * sinf(0.3f * i) * cosf(0.2f * j);
    lf_result r = lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &F->hm }, &F->sim);
    REQUIRE(r == LF_SUCCESS);
    if (r)
        return false;
    F->prm = F->sim->params;
    if (fix_implicit) {
        F->prm.velocity_model = (uint32_t)imp_model;
        lf_sim_upload(F->sim, LF_B_PARAMS, 0, sizeof F->prm, &F->prm);
    }
    F->tg = alloc((size_t)(nx + 1) * (ny + 1) * 8);
    lf_ref_terrain_gradient(&F->prm, F->hm.z, F->tg);
    return true;
}

static void fix_close(fix *F)
{
    lf_sim_destroy(&F->sim);
    lf_sim_destroy(&F->sim); /* twice is harmless */
    REQUIRE(F->sim == NULL);
    free_owned();
}

/* Every pass a check runs needs its pipeline (a disabled effect's pass has
 * none, and lf_sim_record would skip it). */
static bool need(fix *F, lf_pass_id id)
{
    lf_result r = lf_sim_create_pipeline(F->sim, id);
    REQUIRE(r == LF_SUCCESS && F->sim->pipe[id]);
    return r == LF_SUCCESS;
}

static lf_result run1(fix *F, lf_pass_id id, uint32_t arg, uint32_t mode)
{
    if (!need(F, id))
        return LF_ERROR_VULKAN;
    lf_result r = lf_sim_run(F->sim, &(lf_pass_call){ id, arg }, 1, mode);
    REQUIRE(r == LF_SUCCESS);
    return r;
}

static void upload_slot(fix *F, int slot, uint32_t x, uint32_t y)
{
    uint32_t d[3] = { x, y, 1 };
    lf_sim_upload(F->sim, LF_B_DISPATCH, (VkDeviceSize)slot * 12, 12, d);
}

static void empty_state(SimState *st)
{
    memset(st, 0, sizeof *st);
    st->min_dt = 3.0e38f;
    st->bbox[0] = st->bbox[1] = st->box[0] = st->box[1] = LF_BOX_NONE;
    st->tile_region[0] = st->tile_region[1] = st->dirty[0] = st->dirty[1] = LF_BOX_NONE;
}

/* N random particles clustered in a disc at the terrain's centre, so cells
 * hold many; one in 97 dead, one in 40 with a large kernel, one in 7 wanting
 * a larger one than it has. st0: the state the sort starts from. */
static void fix_particles(fix *F, uint32_t N)
{
    F->N = N;
    F->in = alloc(N * sizeof(Particle));
    float cx = 0.5f * F->hm.nx, cy = 0.5f * F->hm.ny, R = 0.3f * fminf(F->hm.nx, F->hm.ny);
    for (uint32_t i = 0; i < N; i++) {
        float a = 6.283f * frand(), rr = R * sqrtf(frand());
        F->in[i] = (Particle){ .x = cx + rr * cosf(a), .y = cy + rr * sinf(a), .V = 0.5f + frand(), .T = 1400 + 20 * frand(),
                               .l = i % 40 == 0 ? 4.0f + 7.0f * frand() : 1.5f + frand(), .id = i,
                               .meta = (i % 97 == 5) ? LF_META_DEAD : 0, .ux = frand() - 0.5f, .uy = frand() - 0.5f };
    }
    for (uint32_t i = 0; i < N; i++) /* l_want >= l, as a thickness pass leaves it; some want more */
        F->in[i].l_want = i % 7 == 0 ? F->in[i].l + 2.0f * frand() : F->in[i].l;
    SimState *st = &F->st0;
    empty_state(st);
    st->count_all = N;
    st->t = 0;
    st->t_target = 100;
    float box[4]; /* the grid spans the live particles' box, as advect and emit leave it */
    lf_ref_box(F->in, N, box);
    for (int k = 0; k < 4; k++)
        st->bbox[k] = box[0] <= box[2] ? fbits(box[k]) : st->bbox[k];
    /* the kernel-radius histogram and maximum a thickness pass would leave */
    for (uint32_t i = 0; i < N; i++)
        if (!(F->in[i].meta & LF_META_DEAD)) {
            uint32_t bits = fbits(F->in[i].l_want);
            st->lmax_bits = bits > st->lmax_bits ? bits : st->lmax_bits;
            st->lhist[lf_lhist_bin(F->in[i].l_want, F->prm.l_min)]++;
        }
}

/* The sort on the CPU (lf_ref_grid_size + lf_ref_sort): the input of every
 * pass after it. F->st is the state grid_reorder leaves. */
static void fix_sort(fix *F)
{
    lf_ref *r = &F->ref;
    *r = (lf_ref){ .prm = &F->prm, .terrain = F->hm.z, .tgrad = F->tg, .st = F->st0 };
    float box[4];
    for (int k = 0; k < 4; k++)
        box[k] = bitsf(F->st0.bbox[k]);
    lf_ref_grid_size(&F->prm, F->st0.bbox[0] <= F->st0.bbox[2] ? box : NULL, &r->st);
    r->st.bbox[0] = r->st.bbox[1] = LF_BOX_NONE, r->st.bbox[2] = r->st.bbox[3] = 0;
    r->st.dt_bits = fbits(F->prm.max_dt);
    r->st.is_active = 1;
    r->cell_start = alloc((F->prm.ncells_max + 2) * 4);
    r->p = alloc(F->N * sizeof(Particle));
    F->idx = alloc(F->N * 4);
    r->count = lf_ref_sort(&F->prm, &r->st, F->in, F->N, r->p, r->cell_start, F->idx);
    r->st.count = r->st.count_all = r->count;
    uint32_t n = r->count;
    r->aux = alloc(n * 8);
    r->grad = alloc(n * 16);
    r->vel = alloc(n * 16);
    F->st = r->st;
}

/* What a pass over the sorted particles reads: P_OUT, NBR, CELL_START,
 * STATE and its dispatch size. */
static void fix_upload_sorted(fix *F)
{
    upload_sorted(F->sim, F->ref.p, F->ref.count);
    lf_sim_upload(F->sim, LF_B_CELL_START, 0, (F->ref.st.ncells + 2) * 4, F->ref.cell_start);
    lf_sim_upload(F->sim, LF_B_STATE, 0, sizeof F->st, &F->st);
    upload_slot(F, LF_DISPATCH_PARTICLES, (F->ref.count + LF_WG - 1) / LF_WG, 1);
}

static void fix_state(fix *F, SimState *st) { lf_sim_download(F->sim, LF_B_STATE, 0, sizeof *st, st); }

/* The sort on the GPU from the unsorted particles F->in (and F->st0), then
 * the same on the CPU (fix_sort), for the checks of the sort's own passes. */
static bool fix_gpu_sort(fix *F)
{
    lf_sim_upload(F->sim, LF_B_STATE, 0, sizeof F->st0, &F->st0);
    lf_sim_upload(F->sim, LF_B_P_IN, 0, F->N * sizeof(Particle), F->in);
    lf_pass_call sort[LF_MAX_STEP_CALLS];
    int ns = lf_sim_build_sort(&F->prm, sort);
    for (int k = 0; k < ns; k++)
        need(F, sort[k].id);
    bool ok = lf_sim_run(F->sim, sort, ns, LF_MODE_STEP) == LF_SUCCESS;
    fix_sort(F);
    return ok;
}

/* Reference thickness (both passes): h, l, l_want of the step. */
static void ref_thickness(fix *F)
{
    lf_ref_thickness(&F->ref, 0);
    lf_ref_thickness(&F->ref, 1);
}

/* A standard input: N particles, sorted, thickness solved. */
static void fix_standard(fix *F, uint32_t N, bool thickness)
{
    fix_particles(F, N);
    fix_sort(F);
    if (thickness)
        ref_thickness(F);
}

/* ---- checks ---- */

/* Compares two states word by word; reports the first differing words. */
static bool same_words(const char *what, const uint32_t *a, const uint32_t *b, size_t n)
{
    int bad = 0;
    for (size_t k = 0; k < n; k++)
        if (a[k] != b[k] && bad++ < 4)
            fprintf(stderr, "%s word %zu: GPU 0x%08" PRIx32 " (%g), reference 0x%08" PRIx32 " (%g)\n", what, k, a[k],
                    bitsf(a[k]), b[k], bitsf(b[k]));
    return bad == 0;
}

static void check_step_begin(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    /* active step, idle step, refresh, refresh with no lava */
    for (int c = 0; c < 4; c++) {
        uint32_t mode = c >= 2 ? LF_MODE_REFRESH : LF_MODE_STEP;
        SimState st;
        empty_state(&st);
        st.count_all = s->n;
        st.t = 10 * frand();
        st.t_target = c == 1 ? st.t : st.t + 5 * frand() + 0.1f;
        st.dt_bits = fbits(0.3f), st.n_solid = 7, st.box[2] = 5; /* reset by an active step */
        if (c != 3) {
            float x0 = F.prm.width * frand(), y0 = F.prm.height * frand();
            float x1 = x0 + (F.prm.width - x0) * frand(), y1 = y0 + (F.prm.height - y0) * frand();
            st.bbox[0] = fbits(x0), st.bbox[1] = fbits(y0), st.bbox[2] = fbits(x1), st.bbox[3] = fbits(y1);
        }
        for (uint32_t i = 0; i < s->n; i++) {
            float l = i % 30 == 0 ? 3 + 6 * frand() : 1.5f + frand();
            st.lhist[lf_lhist_bin(l, F.prm.l_min)]++;
            st.lmax_bits = fbits(l) > st.lmax_bits ? fbits(l) : st.lmax_bits;
        }
        uint32_t ntx = (F.prm.tnx + LF_TILE - 1) / LF_TILE, nty = (F.prm.tny + LF_TILE - 1) / LF_TILE;
        if (c == 2) { /* a last region and a dirty box */
            st.tile_region[0] = urand(ntx), st.tile_region[1] = urand(nty);
            st.tile_region[2] = st.tile_region[0] + urand(ntx - st.tile_region[0]);
            st.tile_region[3] = st.tile_region[1] + urand(nty - st.tile_region[1]);
            st.dirty[0] = st.dirty[2] = urand(ntx), st.dirty[1] = st.dirty[3] = urand(nty);
        }
        uint32_t disp[LF_NUM_DISPATCH * 3], disp_ref[LF_NUM_DISPATCH * 3], disp_gpu[LF_NUM_DISPATCH * 3];
        for (int k = 0; k < LF_NUM_DISPATCH * 3; k++)
            disp[k] = disp_ref[k] = 1000 + urand(1000);
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_DISPATCH, 0, sizeof disp, disp);
        run1(&F, LF_PASS_STEP_BEGIN, 0, mode);
        SimState ref = st, gpu;
        lf_ref_step_begin(&F.prm, &ref, mode, disp_ref);
        fix_state(&F, &gpu);
        lf_sim_download(F.sim, LF_B_DISPATCH, 0, sizeof disp_gpu, disp_gpu);
        REQUIRE(same_words("step_begin state", (const uint32_t *)&gpu, (const uint32_t *)&ref, sizeof ref / 4));
        REQUIRE(same_words("step_begin dispatch", disp_gpu, disp_ref, LF_NUM_DISPATCH * 3));
        REQUIRE(gpu.is_active == (c != 1));
    }
    fix_close(&F);
}

static void check_sort(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_particles(&F, s->n);
    uint32_t N = F.N;
    REQUIRE(fix_gpu_sort(&F));
    lf_ref *ref = &F.ref;
    SimState st;
    fix_state(&F, &st);
    REQUIRE(st.nlevels == ref->st.nlevels && st.ncells == ref->st.ncells);
    if (N >= 500) /* one in five particles has a large kernel, so the grid takes two levels */
        REQUIRE(st.nlevels == 2);
    for (uint32_t k = 0; k < st.nlevels && k < LF_MAX_LEVELS; k++) {
        REQUIRE_FEQ(st.lv_cell[k], ref->st.lv_cell[k], 0);
        REQUIRE_FEQ(st.lv_x0[k], ref->st.lv_x0[k], 0);
        REQUIRE_FEQ(st.lv_y0[k], ref->st.lv_y0[k], 0);
        REQUIRE(st.lv_gnx[k] == ref->st.lv_gnx[k] && st.lv_gny[k] == ref->st.lv_gny[k] && st.lv_base[k] == ref->st.lv_base[k]);
    }
    REQUIRE(st.ncells < F.prm.ncells_max); /* the box, not the terrain */
    printf("  sort: %u levels, %u cells over the box (%u allocated)\n", st.nlevels, st.ncells, F.prm.ncells_max);
    size_t ncs = F.prm.ncells_max + 2;
    uint32_t *cs_gpu = alloc(ncs * 4), *idx_gpu = alloc(N * 4);
    lf_sim_download(F.sim, LF_B_CELL_START, 0, ncs * 4, cs_gpu);
    lf_sim_download(F.sim, LF_B_SORTED_IDX, 0, N * 4, idx_gpu);
    REQUIRE(st.count == ref->count && st.count_all == ref->count);
    REQUIRE(ref->count == N - (N + 91) / 97);
    REQUIRE(memcmp(cs_gpu, ref->cell_start, (ref->st.ncells + 2) * 4) == 0);
    REQUIRE(memcmp(idx_gpu, F.idx, ref->count * 4) == 0);
    Particle *p_gpu = alloc(N * sizeof(Particle));
    float *nbr = alloc(N * 16);
    lf_sim_download(F.sim, LF_B_P_OUT, 0, ref->count * sizeof(Particle), p_gpu);
    lf_sim_download(F.sim, LF_B_NBR, 0, ref->count * 16, nbr);
    REQUIRE(memcmp(p_gpu, ref->p, ref->count * sizeof(Particle)) == 0);
    uint32_t nbr_bad = 0;
    for (uint32_t i = 0; i < ref->count; i++)
        nbr_bad += nbr[4 * i] != ref->p[i].x || nbr[4 * i + 1] != ref->p[i].y || nbr[4 * i + 2] != ref->p[i].V ||
                   nbr[4 * i + 3] != ref->p[i].l;
    REQUIRE(nbr_bad == 0);
    /* the histogram is back to zero for the next step */
    uint32_t *cc = alloc((F.prm.ncells_max + 1) * 4), cc_sum = 0;
    lf_sim_download(F.sim, LF_B_CELL_COUNT, 0, (F.prm.ncells_max + 1) * 4, cc);
    for (uint32_t c = 0; c <= F.prm.ncells_max; c++)
        cc_sum += cc[c];
    REQUIRE(cc_sum == 0);
    fix_close(&F);
}

/* The implicit warm start's history (docs/METHOD.md §8): the sort gathers
 * into IMP_UNDO.zw the velocity each particle moved by the step before last,
 * which advect left in IMP_RQ tagged with the particle's id (a particle
 * whose tag does not match, emitted since, gets its own velocity); an
 * output refresh's thickness pass puts it back into IMP_RQ in that order;
 * advect leaves the velocity each moved by, or where the step was not taken
 * (dt 0) the history as it was. */
static bool fix_open_implicit(fix *F, const size_desc *s);
static void check_imp_history(const size_desc *s)
{
    fix F;
    if (!fix_open_implicit(&F, s))
        return;
    fix_particles(&F, s->n);
    uint32_t N = F.N;
    float *rq = alloc(N * 16 + 16);
    for (uint32_t i = 0; i < N; i++) {
        rq[4 * i] = frand() - 0.5f, rq[4 * i + 1] = frand() - 0.5f, rq[4 * i + 3] = 0;
        uint32_t tag = i % 5 == 3 ? i + 1 : i; /* one in five: no history */
        memcpy(&rq[4 * i + 2], &tag, 4);
    }
    lf_sim_upload(F.sim, LF_B_IMP_RQ, 0, N * 16, rq);
    REQUIRE(fix_gpu_sort(&F));
    lf_ref *ref = &F.ref;
    uint32_t n = ref->count, bad = 0, own = 0;
    float *undo = alloc(n * 16 + 16), *hist = alloc(n * 8 + 8), *got = alloc(n * 16 + 16), *vel = alloc(n * 16 + 16);
    lf_sim_download(F.sim, LF_B_IMP_UNDO, 0, n * 16, undo);
    for (uint32_t k = 0; k < n; k++) {
        uint32_t src = F.idx[k];
        bool has = src % 5 != 3;
        own += !has;
        hist[2 * k] = has ? rq[4 * src] : F.in[src].ux, hist[2 * k + 1] = has ? rq[4 * src + 1] : F.in[src].uy;
        bad += undo[4 * k + 2] != hist[2 * k] || undo[4 * k + 3] != hist[2 * k + 1];
    }
    printf("  history: %u of %u particles without one, %u wrong\n", own, n, bad);
    REQUIRE(bad == 0 && (n < 10 || (own > 0 && own < n)));
    /* an output refresh (no step follows its sort): thickness puts the
     * history back into IMP_RQ in the sorted order, tagged */
    upload_slot(&F, LF_DISPATCH_PARTICLES, (n + LF_WG - 1) / LF_WG, 1);
    run1(&F, LF_PASS_THICKNESS, 0, LF_MODE_REFRESH);
    lf_sim_download(F.sim, LF_B_IMP_RQ, 0, n * 16, got);
    bad = 0;
    for (uint32_t k = 0; k < n; k++) {
        uint32_t tag;
        memcpy(&tag, &got[4 * k + 2], 4);
        bad += got[4 * k] != hist[2 * k] || got[4 * k + 1] != hist[2 * k + 1] || tag != ref->p[k].id;
    }
    printf("  refresh: %u of %u histories wrong\n", bad, n);
    REQUIRE(bad == 0);
    for (uint32_t k = 0; k < n; k++)
        vel[4 * k] = frand() - 0.5f, vel[4 * k + 1] = frand() - 0.5f, vel[4 * k + 2] = 1, vel[4 * k + 3] = ref->p[k].T;
    lf_sim_upload(F.sim, LF_B_VEL, 0, n * 16, vel);
    upload_slot(&F, LF_DISPATCH_PARTICLES, (n + LF_WG - 1) / LF_WG, 1);
    for (int taken = 1; taken >= 0; taken--) {
        SimState st;
        fix_state(&F, &st);
        st.dt = taken ? 0.25f : 0;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        Particle *before = alloc(n * sizeof(Particle));
        lf_sim_download(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), before);
        run1(&F, LF_PASS_ADVECT, 0, LF_MODE_STEP);
        lf_sim_download(F.sim, LF_B_IMP_RQ, 0, n * 16, got);
        bad = 0;
        for (uint32_t k = 0; k < n; k++) {
            uint32_t tag;
            memcpy(&tag, &got[4 * k + 2], 4);
            float wx = taken ? before[k].ux : hist[2 * k], wy = taken ? before[k].uy : hist[2 * k + 1];
            bad += got[4 * k] != wx || got[4 * k + 1] != wy || tag != before[k].id;
        }
        printf("  advect, step %s: %u of %u histories wrong\n", taken ? "taken" : "not taken", bad, n);
        REQUIRE(bad == 0);
    }
    fix_close(&F);
}

static void check_scan(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    uint32_t M = s->n < F.prm.ncells_max ? s->n : F.prm.ncells_max, n = M + 1;
    REQUIRE(M == s->n);
    uint32_t *cc = alloc(n * 4), *want = alloc((n + 1) * 4), *got = alloc((n + 1) * 4);
    for (uint32_t c = 0; c < n; c++)
        cc[c] = c % 101 == 3 ? 500 + urand(2000) : urand(8);
    for (uint32_t c = 0; c < n; c++)
        want[c + 1] = want[c] + cc[c];
    SimState st;
    empty_state(&st);
    st.ncells = M;
    st.nblocks = (n + LF_SCAN_BLOCK - 1) / LF_SCAN_BLOCK;
    REQUIRE(st.nblocks <= F.prm.nblocks_max);
    lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
    lf_sim_upload(F.sim, LF_B_CELL_COUNT, 0, n * 4, cc);
    upload_slot(&F, LF_DISPATCH_SCAN, st.nblocks, 1);
    upload_slot(&F, LF_DISPATCH_ONE, 1, 1);
    lf_pass_call calls[] = { { LF_PASS_SCAN_REDUCE, 0 }, { LF_PASS_SCAN_TOP, 0 }, { LF_PASS_SCAN_DOWN, 0 } };
    for (int k = 0; k < 3; k++)
        need(&F, calls[k].id);
    REQUIRE(lf_sim_run(F.sim, calls, 3, LF_MODE_STEP) == LF_SUCCESS);
    lf_sim_download(F.sim, LF_B_CELL_START, 0, (n + 1) * 4, got);
    uint32_t bad = 0;
    for (uint32_t c = 0; c <= n; c++)
        bad += got[c] != want[c];
    if (bad)
        fprintf(stderr, "scan: %u of %u starts differ\n", bad, n + 1);
    REQUIRE(bad == 0);
    fix_close(&F);
}

static void check_thickness(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, false);
    fix_upload_sorted(&F);
    lf_ref *ref = &F.ref;
    uint32_t n = ref->count;
    float *aux_gpu = alloc(n * 8), *hl = alloc(n * 16);
    Particle *p_gpu = alloc(n * sizeof(Particle));
    run1(&F, LF_PASS_THICKNESS, 0, LF_MODE_STEP);
    lf_ref_thickness(ref, 0);
    lf_sim_download(F.sim, LF_B_AUX, 0, n * 8, aux_gpu);
    DIFF(max_rel_diff(aux_gpu, ref->aux, n, 2, 0), 1e-4);
    DIFF(max_rel_diff(aux_gpu, ref->aux, n, 2, 1), 1e-4);
    /* the second pass from the reference's first */
    lf_sim_upload(F.sim, LF_B_AUX, 0, n * 8, ref->aux);
    /* an output refresh writes (h, l) to scratch and leaves the particles */
    run1(&F, LF_PASS_THICKNESS, 1, LF_MODE_REFRESH);
    lf_sim_download(F.sim, LF_B_GRAD, 0, n * 16, hl);
    lf_sim_download(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
    REQUIRE(memcmp(p_gpu, ref->p, n * sizeof(Particle)) == 0);
    run1(&F, LF_PASS_THICKNESS, 1, LF_MODE_STEP);
    lf_ref_thickness(ref, 1);
    lf_sim_download(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
    DIFF(max_rel_diff(&p_gpu[0].h, &ref->p[0].h, n, 12, 0), 1e-4);
    DIFF(max_rel_diff(&p_gpu[0].l, &ref->p[0].l, n, 12, 0), 1e-4);
    DIFF(max_rel_diff(&p_gpu[0].l_want, &ref->p[0].l_want, n, 12, 0), 1e-4);
    float *hl_ref = alloc(n * 16);
    for (uint32_t i = 0; i < n; i++)
        hl_ref[4 * i] = ref->p[i].h, hl_ref[4 * i + 1] = ref->p[i].l;
    DIFF(max_rel_diff(hl, hl_ref, n, 4, 0), 1e-4);
    DIFF(max_rel_diff(hl, hl_ref, n, 4, 1), 1e-4);
    /* the next grid's reductions */
    SimState st;
    fix_state(&F, &st);
    REQUIRE_REL(bitsf(st.lmax_bits), bitsf(ref->st.lmax_bits), 1e-5);
    uint32_t sum = 0, moved = 0;
    for (int b = 0; b < LF_LHIST_BINS; b++) {
        sum += st.lhist[b];
        moved += st.lhist[b] > ref->st.lhist[b] ? st.lhist[b] - ref->st.lhist[b] : ref->st.lhist[b] - st.lhist[b];
    }
    REQUIRE(sum == n && moved <= 2); /* a want within rounding of a bin edge may move one particle */
    /* the particles span the levels, and each kernel fits its level's cell */
    uint32_t levels_used = 0, misfit = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t k = (p_gpu[i].meta & LF_META_LEVEL_BITS) >> LF_META_LEVEL_SHIFT;
        levels_used |= 1u << k;
        misfit += !(p_gpu[i].l <= st.lv_cell[k]);
    }
    REQUIRE(misfit == 0);
    if (n >= 500)
        REQUIRE(levels_used == 3);
    fix_close(&F);
}

static void check_gradient(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    fix_upload_sorted(&F);
    lf_sim_upload(F.sim, LF_B_TGRAD, 0, (size_t)(s->nx + 1) * (s->ny + 1) * 8, F.tg);
    uint32_t n = F.ref.count;
    float *grad_gpu = alloc(n * 16);
    run1(&F, LF_PASS_GRADIENT, 0, LF_MODE_STEP);
    lf_ref_gradient(&F.ref);
    lf_sim_download(F.sim, LF_B_GRAD, 0, n * 16, grad_gpu);
    for (int c = 0; c < 4; c++)
        DIFF(max_rel_diff(grad_gpu, F.ref.grad, n, 4, c), 1e-3);
    /* numerics.well_balanced (the default) acts: on this sloping terrain some
     * edge particles of the sparser discs (the 3000-particle one has none
     * below det L = 0.4) are shores, whose bed slope it changes */
    REQUIRE(F.prm.well_balanced);
    float *grad_on = alloc(n * 16);
    memcpy(grad_on, F.ref.grad, n * 16);
    F.prm.well_balanced = 0;
    lf_ref_gradient(&F.ref);
    uint32_t shores = 0;
    for (uint32_t i = 0; i < n; i++)
        shores += grad_on[4 * i] != F.ref.grad[4 * i] || grad_on[4 * i + 1] != F.ref.grad[4 * i + 1];
    printf("  gradient size %u: %u shore particles\n", n, shores);
    REQUIRE(shores < n / 4 + 1);
    if (n >= 30 && n <= 500)
        REQUIRE(shores > 0);
    fix_close(&F);
}

static void check_velocity(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    lf_ref *ref = &F.ref;
    lf_ref_gradient(ref);
    fix_upload_sorted(&F);
    uint32_t n = ref->count;
    lf_sim_upload(F.sim, LF_B_GRAD, 0, n * 16, ref->grad);
    float *vel_gpu = alloc(n * 16);
    SimParams *prm = &F.prm;
    /* a yield strength at the median basal stress: half the particles are
     * held at rest (green skips their neighbour sum) */
    if (n >= 4) {
        float *tb = alloc(n * sizeof(float));
        for (uint32_t i = 0; i < n; i++)
            tb[i] = prm->rho * prm->g * ref->p[i].h * hypotf(ref->grad[4 * i], ref->grad[4 * i + 1]);
        qsort(tb, n, sizeof(float), cmp_float);
        prm->yield = 0.5f * (tb[n / 2] + tb[n / 2 + 1]); /* between two particles' stresses */
        for (uint32_t model = LF_VM_LOCAL; model <= LF_VM_GREEN; model++) {
            prm->velocity_model = model;
            lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof *prm, prm);
            run1(&F, LF_PASS_VELOCITY, 0, LF_MODE_STEP);
            lf_ref_velocity(ref);
            lf_sim_download(F.sim, LF_B_VEL, 0, n * 16, vel_gpu);
            uint32_t rest_gpu = 0, rest_ref = 0;
            for (uint32_t i = 0; i < n; i++) {
                rest_gpu += vel_gpu[4 * i] == 0 && vel_gpu[4 * i + 1] == 0;
                rest_ref += ref->vel[4 * i] == 0 && ref->vel[4 * i + 1] == 0;
            }
            printf("  yield %.1f Pa, model %u: %u of %u particles at rest (reference %u)\n", prm->yield, model, rest_gpu, n,
                   rest_ref);
            REQUIRE(rest_gpu == rest_ref && rest_gpu >= n / 3 && rest_gpu < n);
            for (int c = 0; c < 2; c++)
                DIFF(max_rel_diff(vel_gpu, ref->vel, n, 4, c), 2e-3);
        }
        prm->yield = 0;
    }
    /* every model */
    for (uint32_t model = LF_VM_LOCAL; model <= LF_VM_EXPLICIT; model++) {
        prm->velocity_model = model;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof *prm, prm);
        prm->still_time = 1, prm->still_speed = 1; /* [run] stop_when_still: the speeds are reduced too */
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof *prm, prm);
        uint32_t big = 0x7f7fffffu, zero = 0;
        lf_sim_upload(F.sim, LF_B_STATE, offsetof(SimState, dt_bits), 4, &big);
        lf_sim_upload(F.sim, LF_B_STATE, offsetof(SimState, umax_bits), 4, &zero);
        ref->st.umax_bits = 0;
        run1(&F, LF_PASS_VELOCITY, 0, LF_MODE_STEP);
        float dt_ref = lf_ref_velocity(ref);
        lf_sim_download(F.sim, LF_B_VEL, 0, n * 16, vel_gpu);
        for (int c = 0; c < 3; c++) {
            double d = max_rel_diff(vel_gpu, ref->vel, n, 4, c);
            if (!(d < 2e-3))
                fprintf(stderr, "velocity model %u component %d: rel diff %g\n", model, c, d);
            DIFF(d, 2e-3);
        }
        DIFF(max_rel_diff(vel_gpu, ref->vel, n, 4, 3), 1e-7); /* w: the temperature, passed on */
        SimState st;
        fix_state(&F, &st);
        /* the pass reduces the particles' bounds; step_begin starts it at max_dt */
        REQUIRE_REL(fminf(bitsf(st.dt_bits), prm->max_dt), dt_ref, 1e-3);
        /* and the largest speed: the velocity model's, the explicit model's particle velocity */
        double umax = 0;
        for (uint32_t i = 0; i < n; i++)
            umax = fmax(umax, model == LF_VM_EXPLICIT ? hypot(ref->p[i].ux, ref->p[i].uy) : hypot(ref->vel[4 * i], ref->vel[4 * i + 1]));
        REQUIRE(umax > 0 || model == LF_VM_EXPLICIT);
        REQUIRE_REL(bitsf(st.umax_bits), bitsf(ref->st.umax_bits), 2e-3);
        REQUIRE_REL(bitsf(ref->st.umax_bits), umax, 1e-6);
        prm->still_time = prm->still_speed = 0;
    }
    /* with the implicit passes (implicit, auto): also the advective part
     * alone, which the diffusive bound of the explicit one does not bound */
    for (uint32_t model = LF_VM_LOCAL; model <= LF_VM_GREEN; model++) {
        prm->velocity_model = model;
        prm->integrator = LF_INT_IMPLICIT;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof *prm, prm);
        uint32_t start[2] = { fbits(prm->max_dt), fbits(prm->max_dt) };
        lf_sim_upload(F.sim, LF_B_STATE, offsetof(SimState, dt_bits), 4, &start[0]);
        lf_sim_upload(F.sim, LF_B_STATE, offsetof(SimState, adv_bits), 4, &start[1]);
        run1(&F, LF_PASS_VELOCITY, 0, LF_MODE_STEP);
        float dt_ref = lf_ref_velocity(ref);
        SimState st;
        fix_state(&F, &st);
        printf("  model %u: explicit bound %.3g s, advective %.3g s (reference %.3g, %.3g)\n", model, bitsf(st.dt_bits),
               bitsf(st.adv_bits), dt_ref, bitsf(ref->st.adv_bits));
        REQUIRE_REL(bitsf(st.dt_bits), dt_ref, 1e-3);
        REQUIRE_REL(bitsf(st.adv_bits), bitsf(ref->st.adv_bits), 1e-3);
        REQUIRE(bitsf(st.adv_bits) >= bitsf(st.dt_bits));
        prm->integrator = LF_INT_EXPLICIT;
    }
    fix_close(&F);
}

/* imp_begin: the attempt's dt and auto's switch rule against
 * lf_ref_imp_begin, state and dispatch words alike, on hand-set bounds whose
 * outcome is known: explicit bound E (dt_bits), implicit candidate I
 * (imp_dt, or adv_bits after an explicit step), ratio 0.25. */
static void check_imp_begin(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    need(&F, LF_PASS_IMP_BEGIN);
    static const struct {
        float ratio, fixed_dt, E, I, adv;
        uint32_t redo, retry;
        int expl; /* the outcome the rule gives */
    } cases[] = {
        { 0, 0, 0.01f, 2, 1, 0, 0, 0 },       /* implicit: always solved, dt = imp_dt */
        { 0.25f, 0, 0.5f, 0, 0.5f, 0, 0, 1 },  /* auto's first step on a thin sheet: E = adv */
        { 0.25f, 0, 0.1f, 0, 1, 0, 0, 0 },     /* the diffusive bound 10x below adv (a pond) */
        { 0.25f, 0, 0.3f, 1, 5, 0, 0, 1 },     /* after an implicit step: E = 0.3 I */
        { 0.25f, 0, 0.2f, 1, 5, 0, 0, 0 },     /* E = 0.2 I */
        { 0.25f, 0, 0.5f, 0, 0.5f, 1, 0, 0 },  /* the redo of an attempt that ran out stays implicit */
        { 0.25f, 0.1f, 0.2f, 0, 1, 0, 0, 1 },  /* fixed_dt within E */
        { 0.25f, 0.3f, 0.2f, 0, 1, 0, 0, 0 },  /* fixed_dt beyond E */
        { 0.25f, 0.3f, 0.01f, 0.05f, 1, 0, 1, 0 }, /* fixed_dt, a refused attempt: imp_dt */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        F.prm.integrator = LF_INT_IMPLICIT;
        F.prm.auto_ratio = cases[c].ratio;
        F.prm.fixed_dt = cases[c].fixed_dt;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
        SimState st;
        empty_state(&st);
        st.count = s->n;
        st.t = 10 * frand();
        st.t_target = st.t + (c % 2 ? 100 : 1.5f * fmaxf(cases[c].I, cases[c].adv)); /* far, or the last two steps */
        st.dt_bits = fbits(cases[c].E), st.adv_bits = fbits(cases[c].adv), st.imp_dt = cases[c].I;
        st.imp_redo = cases[c].redo, st.imp_retry = cases[c].retry;
        st.imp_done = 3, st.imp_iter = 9, st.dt = 123;
        uint32_t disp[LF_NUM_DISPATCH * 3], disp_ref[LF_NUM_DISPATCH * 3], disp_gpu[LF_NUM_DISPATCH * 3];
        for (int k = 0; k < LF_NUM_DISPATCH * 3; k++) /* one workgroup, as step_begin sizes it; the rest arbitrary */
            disp[k] = disp_ref[k] = k / 3 == LF_DISPATCH_ONE ? 1 : 1000 + urand(1000);
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_DISPATCH, 0, sizeof disp, disp);
        run1(&F, LF_PASS_IMP_BEGIN, 0, LF_MODE_STEP);
        SimState ref = st, gpu;
        int expl = lf_ref_imp_begin(&F.prm, &ref, disp_ref);
        fix_state(&F, &gpu);
        lf_sim_download(F.sim, LF_B_DISPATCH, 0, sizeof disp_gpu, disp_gpu);
        REQUIRE(same_words("imp_begin state", (const uint32_t *)&gpu, (const uint32_t *)&ref, sizeof ref / 4));
        REQUIRE(same_words("imp_begin dispatch", disp_gpu, disp_ref, LF_NUM_DISPATCH * 3));
        REQUIRE(expl == cases[c].expl);
        REQUIRE((gpu.imp_done == LF_IMP_SKIPPED) == (cases[c].expl != 0) && gpu.imp_redo == 0);
        uint32_t nwg = cases[c].expl ? 0 : (s->n + LF_WG - 1) / LF_WG;
        REQUIRE(disp_gpu[3 * LF_DISPATCH_IMPLICIT] == nwg && disp_gpu[3 * LF_DISPATCH_IMP_ITER] == nwg &&
                disp_gpu[3 * LF_DISPATCH_IMP_ONE] == (cases[c].expl ? 0u : 1u));
        if (!cases[c].expl && c % 2) /* far from the target: the candidate itself */
            REQUIRE(gpu.dt == (cases[c].fixed_dt > 0 && !cases[c].retry ? cases[c].fixed_dt : cases[c].I > 0 ? cases[c].I : cases[c].adv));
    }
    fix_close(&F);
}

/* fix_open with the implicit integrator's buffers; false (closed) if it failed. */
static bool fix_open_implicit(fix *F, const size_desc *s)
{
    fix_implicit = true;
    bool ok = fix_open(F, s->nx, s->ny);
    fix_implicit = false;
    if (!ok)
        fix_close(F);
    return ok;
}

/* Appends the implicit solve with ITERS iterations recorded, then step_end. */
static int solve_calls(lf_pass_call *calls, int nc, uint32_t iters)
{
    calls[nc++] = (lf_pass_call){ LF_PASS_IMP_BEGIN, 0 };
    calls[nc++] = (lf_pass_call){ LF_PASS_IMP_SETUP, 0 };
    calls[nc++] = (lf_pass_call){ LF_PASS_IMP_NORM, 0 };
    for (uint32_t k = 0; k < iters; k++) {
        calls[nc++] = (lf_pass_call){ LF_PASS_IMP_ITER, k };
        calls[nc++] = (lf_pass_call){ LF_PASS_IMP_SCALAR, k };
    }
    calls[nc++] = (lf_pass_call){ LF_PASS_IMP_FINAL, 0 };
    calls[nc++] = (lf_pass_call){ LF_PASS_STEP_END, 0 };
    return nc;
}

/* What the velocity pass leaves for imp_setup in IMP_PV (velocity.comp), 4
 * per particle: the warm start (u = (ux, uy) extrapolated from the history
 * hist, the IMP_UNDO.zw the sort left, by u + w (u - hist); NULL: u; or the
 * velocity vel where the yield strength holds the particle), the coefficient
 * c_i before the yield factor (imp's, lf_ref_imp_coefs; NULL: local's
 * mobility) and 0; into st, and the particles held counted. */
static uint32_t imp_start_ref(const fix *F, const float *vel, const float *c, const float *hist, float w, float *st)
{
    const lf_ref *ref = &F->ref;
    const SimParams *prm = &F->prm;
    uint32_t held_n = 0;
    for (uint32_t i = 0; i < ref->count; i++) {
        const Particle *p = &ref->p[i];
        const float *g = &ref->grad[4 * i];
        bool held = lf_yield_tangent(prm->yield, prm->rho, prm->g, p->h, hypotf(g[0], g[1])) == 0;
        held_n += held;
        float ux = hist ? p->ux + w * (p->ux - hist[4 * i + 2]) : p->ux, uy = hist ? p->uy + w * (p->uy - hist[4 * i + 3]) : p->uy;
        st[4 * i] = held ? vel[4 * i] : ux, st[4 * i + 1] = held ? vel[4 * i + 1] : uy;
        st[4 * i + 2] = c ? c[i] : lf_mobility(prm->rho, prm->g, p->h, lf_ref_viscosity(prm, p->T));
        st[4 * i + 3] = 0;
    }
    return held_n;
}

static void upload_imp_start(fix *F)
{
    uint32_t n = F->ref.count;
    float *st = alloc(n * 16 + 16), *c = alloc(n * 4 + 4);
    lf_ref_solve cfg = { .solver = LF_REF_SOLVE_CG, .gradient = LF_REF_GRAD_POSITIONS };
    lf_ref_imp *imp = lf_ref_imp_create(&F->ref, 1, &cfg);
    REQUIRE(imp != NULL);
    lf_ref_imp_coefs(imp, c);
    lf_ref_imp_destroy(imp);
    imp_start_ref(F, F->ref.vel, c, NULL, 0, st);
    lf_sim_upload(F->sim, LF_B_IMP_PV, 0, n * 16, st);
}

/* The implicit solve's input: the standard state, its gradient and explicit
 * local velocity b (uploaded), what the velocity pass leaves for imp_setup,
 * and dt = 100x the smallest explicit diffusive bound cfl l^2 / D. */
static float implicit_input(fix *F, uint32_t N)
{
    fix_standard(F, N, true);
    lf_ref *ref = &F->ref;
    lf_ref_gradient(ref);
    lf_ref_velocity(ref);
    /* the velocity the particles last moved by, which the solve starts
     * from: near this step's explicit one, as after a step of a smooth flow */
    for (uint32_t i = 0; i < ref->count; i++)
        ref->p[i].ux = 0.9f * ref->vel[4 * i] - 0.1f * ref->vel[4 * i + 1], ref->p[i].uy = 0.9f * ref->vel[4 * i + 1];
    fix_upload_sorted(F);
    uint32_t n = ref->count;
    lf_sim_upload(F->sim, LF_B_GRAD, 0, n * 16, ref->grad);
    lf_sim_upload(F->sim, LF_B_VEL, 0, n * 16, ref->vel);
    upload_imp_start(F);
    double bound = F->prm.max_dt;
    for (uint32_t i = 0; i < n; i++) {
        const Particle *p = &ref->p[i];
        double D = F->prm.rho * F->prm.g * p->h * p->h * p->h / (3 * F->prm.mu0);
        bound = fmin(bound, F->prm.cfl * p->l * p->l / D);
    }
    return (float)(100 * bound);
}

static lf_ref_solve imp_cfg(const SimParams *prm)
{
    return (lf_ref_solve){ .solver = LF_REF_SOLVE_CG, .max_iter = prm->imp_max_iter, .tol = prm->imp_tol,
                           .gradient = LF_REF_GRAD_POSITIONS, .max_move = (float)LF_IMP_MAX_MOVE };
}

/* imp_setup's pair lists (implicit.glsl) against the reference's pairs:
 * each particle's list holds its neighbours j != i, 0 < r_ij < l_ij, in the
 * walk's order, or says "more than LF_IMP_PAIRS - 1: walk the grid". A pair
 * within 1e-5 of the support's edge may fall either side (r^2 < l^2 on the
 * GPU, hypotf(r) < l here) and is left out of the comparison. */
static bool pair_on_edge(const fix *F, uint32_t i, uint32_t j)
{
    const Particle *a = &F->ref.p[i], *b = &F->ref.p[j];
    float l = 0.5f * (a->l + b->l), r = hypotf(a->x - b->x, a->y - b->y);
    return fabsf(r - l) <= 1e-5f * l;
}

/* wide: kernel radii so wide that some particles must walk the grid. */
static void check_pair_lists(fix *F, const lf_ref_imp *imp, bool wide)
{
    uint32_t n = F->ref.count, K = LF_IMP_PAIRS, listed = 0, walked = 0, bad = 0;
    uint32_t *lists = alloc((size_t)n * K * 4);
    lf_sim_download(F->sim, LF_B_IMP_PART, (VkDeviceSize)(F->prm.max_particles / LF_WG + 1) * 16, (VkDeviceSize)n * K * 4, lists);
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t *nb, *g = lists + (size_t)i * K;
        uint32_t m = lf_ref_imp_pairs(imp, i, &nb), want = 0;
        for (uint32_t k = 0; k < m; k++) {
            const Particle *a = &F->ref.p[i], *b = &F->ref.p[nb[k]];
            want += a->x != b->x || a->y != b->y; /* r = 0: no pair of the operator */
        }
        if (g[0] >= K) {
            walked++;
            bad += want < K; /* a list overflows only with K pairs or more, edge pairs included */
            continue;
        }
        listed++;
        /* the two sequences agree once coincident and edge pairs are left out */
        uint32_t k = 0, q = 1;
        for (;;) {
            while (k < m && ((F->ref.p[i].x == F->ref.p[nb[k]].x && F->ref.p[i].y == F->ref.p[nb[k]].y) || pair_on_edge(F, i, nb[k])))
                k++;
            while (q <= g[0] && g[q] < n && pair_on_edge(F, i, g[q]))
                q++;
            if (k >= m || q > g[0])
                break;
            if (g[q] != nb[k])
                break;
            k++, q++;
        }
        bad += k < m || q <= g[0];
    }
    printf("  pair lists: %u particles listed, %u walk the grid, %u differ from the reference\n", listed, walked, bad);
    REQUIRE(bad == 0 && listed + walked == n);
    /* the path each case is there for ran: wide kernels walk the grid once there are particles enough */
    REQUIRE(wide ? n < 4 * K || walked > 0 : listed > 0);
}

/* imp_iter, after imp_setup formed the coefficients and the
 * preconditioner: three pipelined CG iterations (arg 0 forms w = A m only;
 * arg 1 reads the second set of m and writes the first, arg 2 back) from
 * random vectors and scalars, against the recurrence on the reference's
 * operator, preconditioner and weights (src/ref/ref_implicit.c, solve_cg,
 * whose iterates it reproduces in exact arithmetic):
 *   n = A m, z = n + beta z, q = m + beta q, p = u + beta p,
 *   x += alpha p, u -= alpha q, w -= alpha z, m = M^-1 w;
 *   partial sums (M u, u)_D, (w, u)_D, |u|^2;
 * for imp_model (its row runs it for local and green), without and with a
 * yield strength, and with kernel radii three times as wide, where particles
 * have too many pairs to list. */
static void check_imp_iter_one(const size_desc *s, bool yield, bool wide)
{
    fix F;
    if (!fix_open_implicit(&F, s))
        return;
    if (wide) /* kernel radii up to their levels' cells: lists too long, the grid walked */
        F.prm.eta *= 3;
    float dt = implicit_input(&F, s->n);
    uint32_t n = F.ref.count, nwg = (n + LF_WG - 1) / LF_WG;
    /* with a yield strength at the median basal stress, the operator's
     * coefficients carry the Bingham tangent factor: 0 on the held half */
    if (wide)
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
    if (yield && n >= 4) {
        float *tb = alloc(n * sizeof(float));
        for (uint32_t i = 0; i < n; i++)
            tb[i] = F.prm.rho * F.prm.g * F.ref.p[i].h * hypotf(F.ref.grad[4 * i], F.ref.grad[4 * i + 1]);
        qsort(tb, n, sizeof(float), cmp_float);
        F.prm.yield = 0.5f * (tb[n / 2] + tb[n / 2 + 1]);
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
        upload_imp_start(&F);
        printf("  yield %.1f Pa\n", F.prm.yield);
    }
    {
        SimState st = F.st;
        st.dt = dt;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        upload_slot(&F, LF_DISPATCH_IMPLICIT, nwg, 1);
        run1(&F, LF_PASS_IMP_SETUP, 0, LF_MODE_STEP); /* its M^-1 and c */
    }
    /* the CPU's vectors, 2 per particle */
    enum { X, P, U, Q, Z, W, M, NV };
    float *v[NV], *n2 = alloc(n * 8), *g = alloc(n * 8), *dw = alloc(n * 4 + 4), *mi = alloc(n * 16 + 16);
    float *buf[4], *part = alloc(nwg * 16 + 16);
    for (int c = 0; c < NV; c++) {
        v[c] = alloc(n * 8);
        for (uint32_t i = 0; i < 2 * n; i++)
            v[c][i] = frand() - 0.5f;
    }
    for (int b = 0; b < 4; b++)
        buf[b] = alloc(n * 16);
    /* imp_ur (x, p), imp_rq (u, q), imp_pv (z, w), imp_st (m of set 0, of set 1) */
    static const int ids[4] = { LF_B_IMP_UR, LF_B_IMP_RQ, LF_B_IMP_PV, LF_B_IMP_ST };
    static const int at[4][2] = { { X, P }, { U, Q }, { Z, W }, { M, M } };
    for (uint32_t i = 0; i < n; i++)
        for (int b = 0; b < 4; b++)
            for (int c = 0; c < 4; c++)
                buf[b][4 * i + c] = v[at[b][c / 2]][2 * i + c % 2];
    for (int b = 0; b < 4; b++)
        lf_sim_upload(F.sim, ids[b], 0, n * 16, buf[b]);
    lf_ref_solve cfg = imp_cfg(&F.prm);
    lf_ref_imp *imp = lf_ref_imp_create(&F.ref, dt, &cfg);
    REQUIRE(imp != NULL);
    check_pair_lists(&F, imp, wide);
    lf_ref_imp_weights(imp, dw);
    /* M_i^-1 per particle, its columns from the unit vectors */
    for (int c = 0; c < 2; c++) {
        for (uint32_t i = 0; i < n; i++)
            g[2 * i] = c == 0, g[2 * i + 1] = c == 1;
        lf_ref_imp_precondition(imp, g);
        for (uint32_t i = 0; i < n; i++)
            mi[4 * i + 2 * c] = g[2 * i], mi[4 * i + 2 * c + 1] = g[2 * i + 1];
    }
    uint32_t held = 0;
    for (uint32_t i = 0; i < n; i++)
        held += !(dw[i] > 0);
    printf("  %u of %u particles held (D = 0)\n", held, n);
    REQUIRE(yield && n >= 4 ? held > 0 : held == 0);
    static const float scal[3][2] = { { 0, 0 }, { 0.7f, 0.3f }, { 0.4f, 1.1f } }; /* (alpha, beta) of the iterations */
    for (uint32_t k = 0; k < 3; k++) {
        float alpha = scal[k][0], beta = scal[k][1];
        SimState st = F.st;
        st.dt = dt, st.imp_alpha = alpha, st.imp_beta = beta, st.imp_nwg = nwg;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        upload_slot(&F, LF_DISPATCH_IMP_ITER, nwg, 1);
        run1(&F, LF_PASS_IMP_ITER, k, LF_MODE_STEP);
        lf_ref_imp_apply(imp, v[M], n2); /* n = A m */
        if (k == 0) {
            for (uint32_t i = 0; i < 2 * n; i++)
                v[Z][i] = 0, v[W][i] = n2[i];
        } else {
            for (uint32_t i = 0; i < 2 * n; i++) {
                v[Z][i] = n2[i] + beta * v[Z][i];
                v[Q][i] = v[M][i] + beta * v[Q][i];
                v[P][i] = v[U][i] + beta * v[P][i];
                v[X][i] += alpha * v[P][i];
                v[U][i] -= alpha * v[Q][i];
                v[W][i] -= alpha * v[Z][i];
            }
        }
        memcpy(v[M], v[W], n * 8);
        lf_ref_imp_precondition(imp, v[M]);
        double sums[3] = { 0, 0, 0 }, gs[3] = { 0, 0, 0 };
        for (uint32_t i = 0; i < n; i++) {
            const float *m = &mi[4 * i];
            double det = (double)m[0] * m[3] - (double)m[1] * m[2], ux = v[U][2 * i], uy = v[U][2 * i + 1];
            double mx = (m[3] * ux - m[2] * uy) / det, my = (m[0] * uy - m[1] * ux) / det; /* M u */
            sums[0] += dw[i] * (mx * ux + my * uy);
            sums[1] += dw[i] * ((double)v[W][2 * i] * ux + (double)v[W][2 * i + 1] * uy);
            sums[2] += ux * ux + uy * uy;
        }
        for (int b = 0; b < 4; b++)
            lf_sim_download(F.sim, ids[b], 0, n * 16, buf[b]);
        lf_sim_download(F.sim, LF_B_IMP_PART, 0, nwg * 16, part);
        /* every vector, m in the set this iteration wrote (set 1 - k % 2); float recurrences three deep */
        for (int b = 0; b < 4; b++)
            for (int h = 0; h < 2; h++) {
                if (b == 3 && h != (int)(1 - k % 2))
                    continue;
                for (uint32_t i = 0; i < n; i++)
                    g[2 * i] = buf[b][4 * i + 2 * h], g[2 * i + 1] = buf[b][4 * i + 2 * h + 1];
                for (int q = 0; q < 2; q++)
                    DIFF(max_rel_diff(g, v[at[b][h]], n, 2, q), 1e-5);
            }
        for (uint32_t q = 0; q < nwg; q++)
            for (int c = 0; c < 3; c++)
                gs[c] += part[4 * q + c];
        for (int c = 0; c < 3; c++)
            DIFF(fabs(gs[c] - sums[c]) / fmax(fabs(sums[c]), 1e-30), 1e-4);
    }
    lf_ref_imp_destroy(imp);
    fix_close(&F);
}

static void check_imp_iter(const size_desc *s)
{
    check_imp_iter_one(s, false, false);
    check_imp_iter_one(s, true, false);
    check_imp_iter_one(s, false, true);
}

/* The velocity pass's start of the implicit solve (IMP_PV, imp_start_ref)
 * with the implicit integrator, for imp_model, without and with a yield
 * strength at the median basal stress (the held particles start from their
 * velocity, which the pass itself computes), with no last step (no
 * extrapolation) and with dt / dt_last 1.5 and 3 (held to 2). */
static void check_imp_start(const size_desc *s)
{
    fix F;
    if (!fix_open_implicit(&F, s))
        return;
    implicit_input(&F, s->n);
    uint32_t n = F.ref.count;
    float *tb = alloc(n * sizeof(float) + 4), *vel = alloc(n * 16 + 16), *st = alloc(n * 16 + 16), *want = alloc(n * 16 + 16),
          *cs = alloc(n * 4 + 4);
    for (uint32_t i = 0; i < n; i++)
        tb[i] = F.prm.rho * F.prm.g * F.ref.p[i].h * hypotf(F.ref.grad[4 * i], F.ref.grad[4 * i + 1]);
    qsort(tb, n, sizeof(float), cmp_float);
    float *hist = alloc(n * 16 + 16);
    for (uint32_t i = 0; i < n; i++)
        hist[4 * i + 2] = F.ref.p[i].ux * (0.8f + 0.4f * frand()), hist[4 * i + 3] = F.ref.p[i].uy + 0.1f * (frand() - 0.5f);
    lf_sim_upload(F.sim, LF_B_IMP_UNDO, 0, n * 16, hist);
    for (int e = 0; e < 6; e++) {
        int y = e % 2, x = e / 2;
        const float last[3] = { 0, 0.2f, 0.1f }; /* dt 0.3 */
        SimState sv;
        fix_state(&F, &sv);
        sv.imp_dt = x ? 0.3f : 0, sv.imp_dt_last = last[x];
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof sv, &sv);
        float w = x ? LF_IMP_EXTRAP * fminf(sv.imp_dt / sv.imp_dt_last, 2.0f) : 0;
        F.prm.yield = y && n >= 4 ? 0.5f * (tb[n / 2] + tb[n / 2 + 1]) : 0;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
        run1(&F, LF_PASS_VELOCITY, 0, LF_MODE_STEP);
        lf_sim_download(F.sim, LF_B_VEL, 0, n * 16, vel);
        lf_sim_download(F.sim, LF_B_IMP_PV, 0, n * 16, st);
        lf_ref_solve cfg = imp_cfg(&F.prm);
        lf_ref_imp *imp = lf_ref_imp_create(&F.ref, 1, &cfg);
        REQUIRE(imp != NULL);
        lf_ref_imp_coefs(imp, cs);
        lf_ref_imp_destroy(imp);
        uint32_t held = imp_start_ref(&F, vel, cs, x ? hist : NULL, w, want);
        printf("  yield %.1f Pa, extrapolation %.2f: %u of %u held\n", F.prm.yield, w, held, n);
        REQUIRE(y && n >= 4 ? held > 0 && held < n : held == 0);
        /* the coefficient where the particle is not held (the held skip the Green's sum: c_i = 0 there) */
        for (uint32_t i = 0; i < n; i++)
            if (want[4 * i] == vel[4 * i] && want[4 * i + 1] == vel[4 * i + 1] && F.prm.yield > 0)
                want[4 * i + 2] = st[4 * i + 2];
        for (int c = 0; c < 4; c++)
            DIFF(max_rel_diff(st, want, n, 4, (size_t)c), c == 2 ? 1e-5 : x ? 1e-6 : 1e-9); /* the warm start exactly without extrapolation */
    }
    fix_close(&F);
}

/* The whole solve (imp_begin, imp_setup, imp_norm, the iterations of
 * imp_iter and imp_scalar, imp_final) and step_end's decision, against
 * lf_ref_implicit_step at the same dt and tolerance: u', h', the
 * iterations, and the next step's dt; for imp_model, as imp_iter. */
static void check_imp_solve(const size_desc *s)
{
    fix F;
    if (!fix_open_implicit(&F, s))
        return;
    float dt = 0.1f * implicit_input(&F, s->n); /* 10x the diffusive bound */
    uint32_t n = F.ref.count;
    SimState st = F.st;
    st.t = 0, st.t_target = 1e3f * dt;
    st.imp_dt = dt; /* the attempt's dt, as the last step left it */
    st.imp_budget = F.prm.imp_max_iter; /* every iteration recorded, as below */
    lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
    upload_slot(&F, LF_DISPATCH_ONE, 1, 1);
    lf_pass_call *calls = alloc(sizeof(lf_pass_call) * LF_MAX_STEP_CALLS);
    int nc = solve_calls(calls, 0, F.prm.imp_max_iter);
    for (int k = 0; k < nc; k++)
        need(&F, calls[k].id);
    REQUIRE(lf_sim_run(F.sim, calls, nc, LF_MODE_STEP) == LF_SUCCESS);
    float *vel = alloc(n * 16), *hst = alloc(n * 16), *h_ref = alloc(n * 4), *h_gpu = alloc(n * 4);
    lf_sim_download(F.sim, LF_B_VEL, 0, n * 16, vel);
    lf_sim_download(F.sim, LF_B_IMP_ST, 0, n * 16, hst);
    SimState gpu;
    fix_state(&F, &gpu);
    lf_ref_solve cfg = imp_cfg(&F.prm);
    lf_ref_solve_info info;
    int conv = lf_ref_implicit_step(&F.ref, dt, &cfg, h_ref, &info);
    for (uint32_t i = 0; i < n; i++)
        h_gpu[i] = hst[4 * i];
    printf("  %s, dt %.3g s: %u iterations (reference %u), relative residual %.2e (reference %.2e), %s\n", imp_model == LF_VELOCITY_GREEN ? "green" : "local", dt, gpu.imp_last,
           info.iterations, gpu.imp_rel, info.residual, gpu.dt > 0 ? "taken" : "refused");
    /* taken or refused alike (converged, and the motion limit) */
    REQUIRE(conv == (gpu.dt == dt) && gpu.imp_retries == (uint32_t)!conv && info.converged);
    /* float iterates against double ones, each stopped somewhere within the
     * tolerance: u' to 10x it, h' (dt times u''s divergence) to it */
    REQUIRE(abs((int)gpu.imp_last - (int)info.iterations) <= 2 + (int)info.iterations / 4);
    for (int c = 0; c < 2; c++)
        DIFF(max_rel_diff(vel, F.ref.vel, n, 4, c), 10 * F.prm.imp_tol);
    DIFF(max_rel_diff(h_gpu, h_ref, n, 1, 0), F.prm.imp_tol);
    /* the next attempt's dt: min(max_dt, cfl l / |u'|, 2 dt), or after a refusal min(dt / 2, cfl l / |u'|) */
    REQUIRE_REL(gpu.imp_dt, conv ? fminf(F.prm.max_dt, fminf(info.dt_adv, 2 * dt)) : fminf(0.5f * dt, info.dt_adv), 1e-3);
    fix_close(&F);
}

/* An implicit attempt that runs out of its recorded iterations leaves no
 * trace: thickness, gradient, velocity, a one-iteration solve, step_end and
 * advect, with one iteration recorded of implicit_max_iterations, must leave
 * the particles' kernel radii (l, l_want) and positions, and the kernel-radius
 * reductions (lmax, lhist), as the last step left them. The same sequence
 * with every iteration recorded changes them, so the check is not vacuous. */
static void check_imp_undo(const size_desc *s)
{
    if (s->n < 2) /* a lone particle's solve converges in one iteration */
        return;
    for (int full = 0; full < 2; full++) {
        fix F;
        if (!fix_open_implicit(&F, s))
            return;
        float dt = implicit_input(&F, s->n); /* 100x the diffusive bound: one iteration does not converge */
        uint32_t n = F.ref.count;
        for (uint32_t i = 0; i < n; i++) /* off the fixed point, so the thickness passes move them */
            F.ref.p[i].l *= 1.1f, F.ref.p[i].l_want = 1.2f * F.ref.p[i].l;
        Particle *before = alloc(n * sizeof(Particle)), *after = alloc(n * sizeof(Particle));
        memcpy(before, F.ref.p, n * sizeof(Particle));
        SimState st = F.st;
        st.t = 0, st.t_target = 1e3f * dt;
        st.imp_dt = dt;
        st.imp_budget = full ? F.prm.imp_max_iter : 1;
        st.lmax_prev = fbits(3.25f), st.lmax_bits = fbits(2.5f); /* as step_begin leaves them */
        for (uint32_t b = 0; b < LF_LHIST_BINS; b++)
            st.lhist_prev[b] = 7 + b, st.lhist[b] = 0;
        F.st = st;
        fix_upload_sorted(&F);
        upload_slot(&F, LF_DISPATCH_ONE, 1, 1);
        lf_pass_call *calls = alloc(sizeof(lf_pass_call) * LF_MAX_STEP_CALLS);
        int nc = 0;
        calls[nc++] = (lf_pass_call){ LF_PASS_THICKNESS, 0 };
        calls[nc++] = (lf_pass_call){ LF_PASS_THICKNESS, 1 };
        calls[nc++] = (lf_pass_call){ LF_PASS_GRADIENT, 0 };
        calls[nc++] = (lf_pass_call){ LF_PASS_VELOCITY, 0 };
        nc = solve_calls(calls, nc, st.imp_budget);
        calls[nc++] = (lf_pass_call){ LF_PASS_ADVECT, 0 };
        for (int k = 0; k < nc; k++)
            need(&F, calls[k].id);
        REQUIRE(lf_sim_run(F.sim, calls, nc, LF_MODE_STEP) == LF_SUCCESS);
        SimState gpu;
        fix_state(&F, &gpu);
        lf_sim_download(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), after);
        uint32_t moved_l = 0, moved_x = 0, hist_kept = 0;
        for (uint32_t i = 0; i < n; i++) {
            moved_l += after[i].l != before[i].l || after[i].l_want != before[i].l_want;
            moved_x += after[i].x != before[i].x || after[i].y != before[i].y;
        }
        for (uint32_t b = 0; b < LF_LHIST_BINS; b++)
            hist_kept += gpu.lhist[b] == 7 + b;
        printf("  %s: %u iterations, %s; %u of %u kernel radii and %u positions changed, lmax %s, %u of %u histogram bins kept\n",
               full ? "every iteration recorded" : "one iteration recorded", gpu.imp_last,
               gpu.imp_short ? "ran out" : gpu.dt > 0 ? "taken" : "refused", moved_l, n, moved_x,
               gpu.lmax_bits == fbits(3.25f) ? "kept" : "refilled", hist_kept, LF_LHIST_BINS);
        if (!full) {
            REQUIRE(gpu.imp_short == 1 && gpu.dt == 0 && gpu.t == 0);
            REQUIRE(moved_l == 0 && moved_x == 0);
            REQUIRE(gpu.lmax_bits == fbits(3.25f) && hist_kept == LF_LHIST_BINS);
        } else {
            REQUIRE(gpu.imp_short == 0 && moved_l > 0 && gpu.lmax_bits != fbits(3.25f) && hist_kept < LF_LHIST_BINS);
        }
        fix_close(&F);
    }
}

/* Vents for the emission plan: a constant rate, a rate table, a t = 0
 * release, a rate that starts later and a fissure (a polyline of three
 * points about the centre); rates scaled so the largest size reaches the
 * particle cap. */
static void random_vents(fix *F, uint32_t n, float dt)
{
    SimParams *prm = &F->prm;
    prm->n_vents = 5;
    for (uint32_t v = 0; v < 5; v++) {
        LfVent *vt = &prm->vents[v];
        memset(vt, 0, sizeof *vt);
        vt->x = prm->width * (0.2f + 0.6f * frand()), vt->y = prm->height * (0.2f + 0.6f * frand());
        vt->radius = 0.5f + 0.2f * fminf(prm->width, prm->height) * frand();
        vt->temperature = 1300 + 100 * frand();
        vt->v0 = 0.3f + frand();
        vt->start = 0, vt->stop = 3e38f;
        vt->rate = (0.3f * n + 2.7f) * vt->v0 / dt;
    }
    prm->vents[0].x = 0.1f; /* at the domain's edge: positions are clamped */
    LfVent *t = &prm->vents[1];
    t->n_points = 3;
    t->table_t[0] = 0, t->table_t[1] = 10, t->table_t[2] = 30;
    t->table_q[0] = t->rate, t->table_q[1] = 2 * t->rate, t->table_q[2] = 0;
    t->rate = 0;
    prm->vents[2].release_n = 5 + n / 10;
    prm->vents[2].rate = 0;
    prm->vents[3].start = 1e6f;
    LfVent *f = &prm->vents[4];
    float side = 0.15f * fminf(prm->width, prm->height);
    float pts[3][2] = { { -side, -0.5f * side }, { 0.2f * side, 0.4f * side }, { side, 0.3f * side } };
    f->n_line = 3;
    f->width = 0.1f * side;
    for (uint32_t k = 0; k < 3; k++) {
        f->line[2 * k] = pts[k][0], f->line[2 * k + 1] = pts[k][1];
        f->line_cum[k] = k ? f->line_cum[k - 1] + hypotf(pts[k][0] - pts[k - 1][0], pts[k][1] - pts[k - 1][1]) : 0;
    }
}

/* Distance from (x, y) to fissure vent vt's polyline. */
static double line_distance(const LfVent *vt, double x, double y)
{
    double best = INFINITY;
    for (uint32_t k = 0; k + 1 < vt->n_line; k++) {
        double ax = vt->x + vt->line[2 * k], ay = vt->y + vt->line[2 * k + 1];
        double bx = vt->x + vt->line[2 * k + 2], by = vt->y + vt->line[2 * k + 3];
        double ex = bx - ax, ey = by - ay, t = ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey);
        t = fmin(fmax(t, 0), 1);
        best = fmin(best, hypot(x - ax - t * ex, y - ay - t * ey));
    }
    return best;
}

static void check_step_end(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    float bound = 0.5f;
    random_vents(&F, s->n, bound);
    /* 0: the first step (dt is the bound); 1: the last two bounds split;
     * 2: the last sliver; 3: the t = 0 release; 4: a fixed dt; 5: a step
     * auto chose explicit (imp_begin): the explicit step, no solve read, and
     * the next implicit attempt starts afresh */
    for (int c = 0; c < 6; c++) {
        F.prm.fixed_dt = c == 4 ? 0.25f : 0;
        F.prm.integrator = c == 5 ? LF_INT_IMPLICIT : LF_INT_EXPLICIT;
        F.prm.auto_ratio = c == 5 ? 0.25f : 0;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
        SimState st;
        empty_state(&st);
        if (c == 5)
            st.imp_done = LF_IMP_SKIPPED, st.imp_dt = 7 * bound, st.imp_retry = 1, st.imp_steps = 11, st.imp_iters = 40;
        st.count = s->n;
        st.next_id = 1000 + urand(1000);
        st.t = c == 0 ? 0 : 5 + 10 * frand();
        st.t_target = c == 0 ? 100 : c == 1 ? st.t + 1.5f * bound : c == 2 ? st.t + 0.3f * bound : st.t + 50;
        st.t_comp = c == 0 ? 0 : 1e-7f * (frand() - 0.5f);
        st.dt_bits = fbits(bound);
        st.steps = urand(100), st.min_dt = 0.3f + frand();
        for (uint32_t v = 0; v < F.prm.n_vents; v++) {
            st.emit_frac[v] = frand();
            st.emitted[v] = urand(500);
            st.capped[v] = urand(3);
        }
        uint32_t disp[LF_NUM_DISPATCH * 3], disp_ref[LF_NUM_DISPATCH * 3], disp_gpu[LF_NUM_DISPATCH * 3];
        for (int k = 0; k < LF_NUM_DISPATCH * 3; k++) /* one workgroup, as step_begin sizes it; the rest arbitrary */
            disp[k] = disp_ref[k] = k / 3 == LF_DISPATCH_ONE ? 1 : urand(100);
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_DISPATCH, 0, sizeof disp, disp);
        uint32_t mode = c == 3 ? LF_MODE_RELEASE : LF_MODE_STEP;
        run1(&F, LF_PASS_STEP_END, 0, mode);
        SimState ref = st, gpu;
        lf_ref_step_end(&F.prm, &ref, mode, disp_ref);
        fix_state(&F, &gpu);
        lf_sim_download(F.sim, LF_B_DISPATCH, 0, sizeof disp_gpu, disp_gpu);
        if (c == 0) { /* dt is the bound, and t moves by it */
            REQUIRE_REL(gpu.dt, bound, 1e-6);
            REQUIRE_REL(gpu.t, bound, 1e-6);
        }
        if (s->n >= 3000 && c < 2) /* the cap was reached and counted */
            REQUIRE(gpu.count_all == F.prm.max_particles && gpu.capped[0] + gpu.capped[1] > st.capped[0] + st.capped[1]);
        /* the carried fractions: the rate integral sums in float here, in double there */
        double dfrac = 0;
        for (uint32_t v = 0; v < F.prm.n_vents; v++) {
            dfrac = fmax(dfrac, fabs(gpu.emit_frac[v] - ref.emit_frac[v]));
            gpu.emit_frac[v] = ref.emit_frac[v];
        }
        DIFF(dfrac, 1e-4);
        REQUIRE(same_words("step_end state", (const uint32_t *)&gpu, (const uint32_t *)&ref, sizeof ref / 4));
        REQUIRE(same_words("step_end dispatch", disp_gpu, disp_ref, LF_NUM_DISPATCH * 3));
        if (c == 5) /* the bound taken, nothing counted as implicit */
            REQUIRE(gpu.dt == bound && gpu.imp_dt == 0 && gpu.imp_retry == 0 && gpu.imp_steps == 11 && gpu.imp_iters == 40);
    }
    /* [run] stop_when_still: the stillness timer and the stop, against the
     * closed values: (a) the vents done, the speed below the threshold: the
     * timer grows by dt and reaches still_time; (b) a speed above it resets
     * the timer; (c) a vent still emitting holds it at 0; then step_begin
     * idles a stopped run */
    F.prm.fixed_dt = 0;
    F.prm.integrator = LF_INT_EXPLICIT; /* the step takes the bound (an implicit one would need a solve) */
    F.prm.still_speed = 0.01f, F.prm.still_time = 2.0f;
    for (int c = 0; c < 3; c++) {
        for (uint32_t v = 0; v < F.prm.n_vents; v++) /* every vent past its stop, or (c) all but vent 0 */
            F.prm.vents[v].stop = c == 2 && v == 0 ? 3e38f : 1.0f;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
        SimState st;
        empty_state(&st);
        st.count = s->n, st.next_id = 1000, st.t = 5, st.t_target = 50, st.min_dt = 1;
        st.dt_bits = fbits(bound);
        st.umax_bits = fbits(c == 1 ? 0.02f : 0.005f);
        st.still_t = 1.8f;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        uint32_t disp[LF_NUM_DISPATCH * 3] = { 0 }, disp_ref[LF_NUM_DISPATCH * 3] = { 0 };
        for (int k = 0; k < 3; k++) /* one workgroup, as step_begin sizes it */
            disp[3 * LF_DISPATCH_ONE + k] = disp_ref[3 * LF_DISPATCH_ONE + k] = 1;
        lf_sim_upload(F.sim, LF_B_DISPATCH, 0, sizeof disp, disp);
        run1(&F, LF_PASS_STEP_END, 0, LF_MODE_STEP);
        SimState ref = st, gpu;
        lf_ref_step_end(&F.prm, &ref, LF_MODE_STEP, disp_ref);
        fix_state(&F, &gpu);
        printf("  step_end, stop_when_still case %d: still for %g s, stopped %u\n", c, (double)gpu.still_t, gpu.stopped);
        REQUIRE_FEQ(gpu.still_t, (c == 0 ? 1.8f + bound : 0.0f), 1e-6);
        REQUIRE(gpu.stopped == (c == 0 ? 1u : 0u));
        for (uint32_t v = 0; v < F.prm.n_vents; v++)
            gpu.emit_frac[v] = ref.emit_frac[v];
        REQUIRE(same_words("step_end state (stop_when_still)", (const uint32_t *)&gpu, (const uint32_t *)&ref, sizeof ref / 4));
        if (c == 0) { /* stopped: the next step is idle, its clock where it stopped */
            run1(&F, LF_PASS_STEP_BEGIN, 0, LF_MODE_STEP);
            fix_state(&F, &gpu);
            REQUIRE(gpu.is_active == 0 && gpu.t == ref.t);
        }
    }
    F.prm.still_speed = F.prm.still_time = 0;
    /* the reference's rate integral of a piecewise-linear table against the trapezoid rule */
    LfVent v = { .start = 0, .stop = 3e38f, .n_points = 3, .table_t = { 0, 10, 30 }, .table_q = { 2, 4, 0 } };
    REQUIRE_FEQ(lf_ref_rate_integral(&v, 0, 30), 0.5 * (2 + 4) * 10 + 0.5 * 4 * 20, 1e-4);
    REQUIRE_FEQ(lf_ref_rate_integral(&v, 5, 15), 0.5 * (3 + 4) * 5 + 0.5 * (4 + 3) * 5, 1e-4);
    REQUIRE_FEQ(lf_ref_rate_integral(&v, 40, 50), 0, 1e-6);
    fix_close(&F);
}

static void check_emit(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    float dt = 0.5f;
    random_vents(&F, s->n, dt);
    lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
    uint32_t cap = F.prm.max_particles;
    Particle *live = alloc(cap * sizeof(Particle)), *gpu = alloc(cap * sizeof(Particle)), *ref = alloc(cap * sizeof(Particle));
    /* The live particles, sorted, with their grid, in a disc that vents
     * overlap (a step's effusion places its particles clear of them); after
     * them, what the emission overwrites. */
    fix_particles(&F, s->n);
    fix_sort(&F);
    for (uint32_t i = 0; i < cap; i++)
        live[i] = i < F.ref.count ? F.ref.p[i]
                                  : (Particle){ .x = F.prm.width * frand(), .y = F.prm.height * frand(), .V = 1, .T = 1234, .id = i, .meta = 7 };
    for (int c = 0; c < 2; c++) { /* the t = 0 release, a step's emission */
        uint32_t mode = c == 0 ? LF_MODE_RELEASE : LF_MODE_STEP;
        SimState st;
        empty_state(&st);
        if (c == 1) { /* the grid the step's sort left */
            st = F.st;
        }
        st.count = F.ref.count;
        st.t = c == 0 ? 0 : 3 + frand(), st.t_target = st.t + 10;
        st.dt_bits = fbits(dt);
        st.next_id = 5000 + urand(1000);
        for (uint32_t v = 0; v < F.prm.n_vents && c == 1; v++) /* later in each vent's sequence */
            st.emitted[v] = urand(300);
        if (c == 1) /* a box the emission grows */
            st.bbox[0] = st.bbox[1] = fbits(20.0f), st.bbox[2] = st.bbox[3] = fbits(21.0f);
        uint32_t disp[LF_NUM_DISPATCH * 3] = { 0 };
        lf_ref_step_end(&F.prm, &st, mode, disp); /* the plan, as step_end leaves it (checked there) */
        REQUIRE(st.n_new > 0);
        fix_upload_sorted(&F);
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_P_OUT, 0, cap * sizeof(Particle), live);
        upload_slot(&F, LF_DISPATCH_EMIT, disp[3 * LF_DISPATCH_EMIT], 1);
        run1(&F, LF_PASS_EMIT, 0, mode);
        SimState st_ref = st, st_gpu;
        memcpy(ref, live, cap * sizeof(Particle));
        lf_ref_emit(&F.prm, &st_ref, ref, &F.ref);
        lf_sim_download(F.sim, LF_B_P_OUT, 0, cap * sizeof(Particle), gpu);
        fix_state(&F, &st_gpu);
        uint32_t n0 = st.count, n1 = st.count + st.n_new;
        REQUIRE(memcmp(gpu, live, n0 * sizeof(Particle)) == 0);                         /* the live ones untouched */
        REQUIRE(memcmp(gpu + n1, live + n1, (cap - n1) * sizeof(Particle)) == 0);      /* nothing past the new ones */
        uint32_t bad = 0, outside = 0, per_vent[LF_MAX_GPU_VENTS] = { 0 };
        for (uint32_t i = n0; i < n1; i++) {
            const Particle *g = &gpu[i], *r = &ref[i];
            bad += g->V != r->V || g->T != r->T || g->l != r->l || g->l_want != r->l_want || g->id != r->id || g->meta != r->meta ||
                   g->h != 0 || g->ux != 0 || g->uy != 0 || g->T_lo != 0;
            uint32_t v = g->meta & LF_META_VENT_MASK;
            if (v < F.prm.n_vents) {
                const LfVent *vt = &F.prm.vents[v];
                per_vent[v]++;
                bool clamped = g->x == 0 || g->y == 0 || g->x == F.prm.width * 0.99999f || g->y == F.prm.height * 0.99999f;
                if (vt->n_line >= 2)
                    outside += !clamped && !(line_distance(vt, g->x, g->y) <= 0.5 * vt->width * (1 + 1e-5) + 1e-4);
                else
                    outside += !clamped && !(hypotf(g->x - vt->x, g->y - vt->y) <= vt->radius * (1 + 1e-5f) + 1e-5f);
            }
        }
        REQUIRE(bad == 0 && outside == 0);
        for (uint32_t v = 0; v < F.prm.n_vents; v++)
            REQUIRE(per_vent[v] == st.emit_n[v]);
        if (c == 1)
            printf("  emit: %u particles along the fissure (vent 4)\n", per_vent[4]);
        REQUIRE(c == 0 || per_vent[4] > 0 || st.capped[4] > 0); /* the fissure emits (unless the cap took all) */
        if (c == 1 && s->n >= 500) { /* dense live particles moved new ones off the sequence's first candidates */
            SimState st_plain = st;
            st_plain.count = 0;
            Particle *plain = alloc(cap * sizeof(Particle));
            memcpy(plain, live, cap * sizeof(Particle));
            lf_ref_emit(&F.prm, &st_plain, plain, NULL);
            uint32_t moved = 0;
            for (uint32_t i = 0; i < st.n_new; i++)
                moved += plain[i].x != ref[n0 + i].x || plain[i].y != ref[n0 + i].y;
            REQUIRE(moved > 0);
        }
        if (c == 1) { /* a vent's first new ones: each at the candidate farthest from every particle, brute force */
            uint32_t wrong = 0, checked = 0;
            float gap = (float)LF_EMIT_GAP * F.prm.l_ref;
            for (uint32_t v = 0; v < F.prm.n_vents; v++) {
                const LfVent *vt = &F.prm.vents[v];
                if (vt->release_n > 0)
                    continue;
                for (uint32_t k = 0; k < st.emit_n[v] && k < LF_EMIT_SEEN; k++) {
                    uint32_t seq = st.emitted[v] - st.emit_n[v] + k, first = n0 + st.emit_off[v];
                    double best = -1, bx = 0, by = 0;
                    for (uint32_t cand = 0; cand < LF_EMIT_CANDIDATES; cand++) {
                        float dx, dy;
                        lf_ref_emit_candidate(vt, seq, cand, F.prm.l_ref, &dx, &dy);
                        /* where it lands: clamped onto the terrain */
                        double x = fmin(fmax(vt->x + dx, 0), F.prm.width * 0.99999f), y = fmin(fmax(vt->y + dy, 0), F.prm.height * 0.99999f);
                        double d2 = (double)gap * gap;
                        for (uint32_t j = 0; j < first + k; j++) /* the live ones, the vent's earlier new ones */
                            if (j < n0 || j >= first)
                                d2 = fmin(d2, (x - gpu[j].x) * (x - gpu[j].x) + (y - gpu[j].y) * (y - gpu[j].y));
                        if (d2 > best)
                            best = d2, bx = x, by = y;
                    }
                    const Particle *g = &gpu[first + k];
                    wrong += fabs(g->x - bx) > 1e-4 || fabs(g->y - by) > 1e-4;
                    checked++;
                }
            }
            printf("  emit: %u of a vent's first new particles placed by the farthest-candidate rule, %u not\n", checked, wrong);
            REQUIRE(checked > 0 && wrong == 0);
        }
        /* positions, to the precision of the GPU's sin and cos */
        DIFF(max_rel_diff(&gpu[n0].x, &ref[n0].x, st.n_new, 12, 0), 1e-5);
        DIFF(max_rel_diff(&gpu[n0].y, &ref[n0].y, st.n_new, 12, 0), 1e-5);
        for (int k = 0; k < 4; k++)
            REQUIRE_FEQ(bitsf(st_gpu.bbox[k]), bitsf(st_ref.bbox[k]), 1e-4);
        st_gpu.bbox[0] = st_ref.bbox[0], st_gpu.bbox[1] = st_ref.bbox[1], st_gpu.bbox[2] = st_ref.bbox[2], st_gpu.bbox[3] = st_ref.bbox[3];
        REQUIRE(same_words("emit state", (const uint32_t *)&st_gpu, (const uint32_t *)&st_ref, sizeof st_ref / 4));
    }
    fix_close(&F);
}

/* The input of heat: the thickness solved, dt from the explicit model's
 * bound as step_end picks it. */
static float heat_input(fix *F)
{
    lf_ref *ref = &F->ref;
    lf_ref_gradient(ref);
    F->prm.velocity_model = LF_VM_EXPLICIT;
    float dt = lf_ref_velocity(ref);
    ref->st.dt = F->st.dt = dt;
    return dt;
}

/* crust: the crust model (lf_crust_step), at ages from 0 to 2 h, one in 9
 * particles emitted at the step's end (age dt) */
static void check_heat_one(const size_desc *s, bool crust)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    heat_input(&F);
    lf_ref *ref = &F.ref;
    uint32_t n = ref->count;
    F.prm.crust = crust;
    if (crust) { /* a lava conductivity of basalt: 1e4 would let every crust relax to the air in one step */
        F.prm.k_lava = 1.5f;
        F.st.t = ref->st.t = 7200;
        for (uint32_t i = 0; i < n; i++)
            ref->p[i].t_birth = i % 9 == 0 ? 7200 - F.st.dt : 7200 * frand();
    }
    lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
    fix_upload_sorted(&F);
    lf_sim_upload(F.sim, LF_B_VEL, 0, n * 16, ref->vel);
    run1(&F, LF_PASS_HEAT, 0, LF_MODE_STEP);
    uint32_t n_solid = lf_ref_heat(ref);
    float *vel_gpu = alloc(n * 16), *aux_gpu = alloc(n * 8);
    Particle *p_gpu = alloc(n * sizeof(Particle));
    lf_sim_download(F.sim, LF_B_VEL, 0, n * 16, vel_gpu);
    lf_sim_download(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
    lf_sim_download(F.sim, LF_B_AUX, 0, n * 8, aux_gpu);
    /* compare the temperature change, not T itself */
    float *dT_gpu = alloc(n * 4), *dT_ref = alloc(n * 4), *S_gpu = alloc(n * 4), *S_ref = alloc(n * 4);
    uint32_t solid_gpu = 0, solid_same = 0, box[4] = { LF_BOX_NONE, LF_BOX_NONE, 0, 0 };
    double dT_max = 0;
    for (uint32_t i = 0; i < n; i++) {
        /* T + T_lo before and after; ref.p[i].T_lo is the new low part, p_gpu's the GPU's */
        dT_gpu[i] = (float)(((double)vel_gpu[4 * i + 3] + p_gpu[i].T_lo) - p_gpu[i].T);
        dT_ref[i] = (float)(((double)ref->vel[4 * i + 3] + ref->p[i].T_lo) - ref->p[i].T);
        dT_max = fmax(dT_max, fabs(dT_ref[i]));
        solid_gpu += !!(p_gpu[i].meta & LF_META_SOLID);
        solid_same += (p_gpu[i].meta & LF_META_SOLID) == (ref->p[i].meta & LF_META_SOLID);
        if (ref->p[i].meta & LF_META_SOLID) { /* the deposit footprint's normalisation and box */
            lf_ref_footprint(&F.prm, &ref->p[i], &S_ref[i], box);
            S_gpu[i] = aux_gpu[2 * i];
        }
    }
    printf("  heat%s: largest change %g K, GPU vs reference %g\n", crust ? " (crust)" : "", dT_max,
           max_rel_diff(dT_gpu, dT_ref, n, 1, 0));
    REQUIRE(dT_max > 1e-3); /* the comparison saw cooling */
    DIFF(max_rel_diff(dT_gpu, dT_ref, n, 1, 0), 1e-4);
    SimState st;
    fix_state(&F, &st);
    REQUIRE(st.n_solid == n_solid && solid_gpu == n_solid);
    REQUIRE(solid_same == n);
    if (n >= 500)
        REQUIRE(n_solid > n / 4 && n_solid < 3 * n / 4);
    DIFF(max_rel_diff(S_gpu, S_ref, n, 1, 0), 1e-5);
    REQUIRE(memcmp(st.box, box, sizeof box) == 0);
    fix_close(&F);
}

static void check_heat(const size_desc *s)
{
    check_heat_one(s, false);
    check_heat_one(s, true);
}

static void check_solidify_plan(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    uint32_t nx = F.prm.tnx, ny = F.prm.tny, ntx = (nx + LF_TILE - 1) / LF_TILE, nty = (ny + LF_TILE - 1) / LF_TILE;
    /* nothing solid; a box at the low edges; one at the high edges; the
     * whole terrain; then random boxes (a group count is a rounding of the
     * box size, so many sizes) */
    for (int c = 0; c < 40; c++) {
        SimState st;
        empty_state(&st);
        st.n_solid = c == 0 ? 0 : 1 + urand(100);
        bool low = c == 1 || c == 3, high = c == 2 || c == 3;
        st.box[0] = low ? 0 : urand(nx), st.box[1] = low ? 0 : urand(ny);
        st.box[2] = high ? nx - 1 : st.box[0] + urand(nx - st.box[0]);
        st.box[3] = high ? ny - 1 : st.box[1] + urand(ny - st.box[1]);
        if (c == 0)
            st.box[0] = st.box[1] = LF_BOX_NONE, st.box[2] = st.box[3] = 0;
        if (c % 2) /* an earlier write-back's tiles since the last refresh */
            st.dirty[0] = st.dirty[2] = urand(ntx), st.dirty[1] = st.dirty[3] = urand(nty);
        st.corner0[0] = 77, st.corner0[1] = 78;
        uint32_t disp[LF_NUM_DISPATCH * 3], disp_ref[LF_NUM_DISPATCH * 3], disp_gpu[LF_NUM_DISPATCH * 3];
        for (int k = 0; k < LF_NUM_DISPATCH * 3; k++) /* one workgroup, as step_begin sizes it; the rest arbitrary */
            disp[k] = disp_ref[k] = k / 3 == LF_DISPATCH_ONE ? 1 : 9;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_DISPATCH, 0, sizeof disp, disp);
        run1(&F, LF_PASS_SOLIDIFY_PLAN, 0, LF_MODE_STEP);
        SimState ref = st, gpu;
        lf_ref_solidify_plan(&F.prm, &ref, disp_ref);
        fix_state(&F, &gpu);
        lf_sim_download(F.sim, LF_B_DISPATCH, 0, sizeof disp_gpu, disp_gpu);
        REQUIRE(same_words("solidify_plan state", (const uint32_t *)&gpu, (const uint32_t *)&ref, sizeof ref / 4));
        REQUIRE(same_words("solidify_plan dispatch", disp_gpu, disp_ref, LF_NUM_DISPATCH * 3));
        if (c > 0) { /* the dispatches cover the box, and the corners its texels touch */
            const uint32_t *d = &disp_gpu[3 * LF_DISPATCH_DEPOSIT], *k = &disp_gpu[3 * LF_DISPATCH_CORNERS];
            REQUIRE(d[0] * LF_TEX_WG >= st.box[2] - st.box[0] + 1 && d[1] * LF_TEX_WG >= st.box[3] - st.box[1] + 1);
            REQUIRE(gpu.corner0[0] + 1 <= st.box[0] + 1 && gpu.corner0[1] + 1 <= st.box[1] + 1);
            REQUIRE(gpu.corner0[0] + k[0] * LF_TEX_WG >= (st.box[2] + 2 < nx ? st.box[2] + 2 : nx) + 1);
            REQUIRE(gpu.corner0[1] + k[1] * LF_TEX_WG >= (st.box[3] + 2 < ny ? st.box[3] + 2 : ny) + 1);
        }
    }
    fix_close(&F);
}

static void check_deposit(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    lf_ref *ref = &F.ref;
    uint32_t n = ref->count;
    /* the particles below the solidus are solid, their footprints sized as heat leaves them */
    uint32_t box[4] = { LF_BOX_NONE, LF_BOX_NONE, 0, 0 }, n_solid = 0;
    for (uint32_t i = 0; i < n; i++)
        if (ref->p[i].T < F.prm.solidus) {
            ref->p[i].meta |= LF_META_SOLID;
            lf_ref_footprint(&F.prm, &ref->p[i], &ref->aux[2 * i], box);
            n_solid++;
        }
    memcpy(F.st.box, box, sizeof box);
    F.st.n_solid = n_solid;
    lf_ref_solidify_plan(&F.prm, &F.st, F.disp);
    fix_upload_sorted(&F);
    lf_sim_upload(F.sim, LF_B_AUX, 0, n * 8, ref->aux);
    upload_slot(&F, LF_DISPATCH_DEPOSIT, F.disp[3 * LF_DISPATCH_DEPOSIT], F.disp[3 * LF_DISPATCH_DEPOSIT + 1]);
    uint32_t ntile = lf_sim_tiles(&F.prm), *flags = alloc(ntile * 4), *flags_gpu = alloc(ntile * 4);
    for (uint32_t k = 0; k < ntile; k++)
        flags[k] = k % 3 == 0 ? LF_TILE_WAS_ACTIVE : 0;
    lf_sim_upload(F.sim, LF_B_TILE_FLAG, 0, ntile * 4, flags);
    size_t nt = (size_t)s->nx * s->ny;
    float *z_ref = alloc(nt * 4), *dep_ref = alloc(nt * 4), *z_gpu = alloc(nt * 4), *dep_gpu = alloc(nt * 4);
    memcpy(z_ref, F.hm.z, nt * 4);
    for (size_t k = 0; k < nt; k++) /* an earlier deposit */
        dep_ref[k] = k % 5 == 0 ? 0.01f * (float)(k % 7) : 0;
    lf_sim_upload(F.sim, LF_B_DEPOSIT, 0, nt * 4, dep_ref);
    lf_sim_upload(F.sim, LF_B_TERRAIN, 0, nt * 4, z_ref);
    run1(&F, LF_PASS_DEPOSIT, 0, LF_MODE_STEP);
    float *dep0 = alloc(nt * 4), *dz = alloc(nt * 4), *dz_z = alloc(nt * 4);
    memcpy(dep0, dep_ref, nt * 4);
    lf_ref_deposit(ref, dz_z, dz); /* from zero: dz > 0 wherever a footprint reaches */
    for (size_t k = 0; k < nt; k++)
        z_ref[k] += dz[k], dep_ref[k] += dz[k];
    lf_sim_download(F.sim, LF_B_TERRAIN, 0, nt * 4, z_gpu);
    lf_sim_download(F.sim, LF_B_DEPOSIT, 0, nt * 4, dep_gpu);
    lf_sim_download(F.sim, LF_B_TILE_FLAG, 0, ntile * 4, flags_gpu);
    DIFF(max_rel_diff(dep_gpu, dep_ref, nt, 1, 0), 1e-4);
    DIFF(max_rel_diff(z_gpu, z_ref, nt, 1, 0), 1e-5);
    double v_solid = 0, v_dep = 0;
    for (uint32_t i = 0; i < n; i++)
        v_solid += (ref->p[i].meta & LF_META_SOLID) ? ref->p[i].V : 0;
    for (size_t k = 0; k < nt; k++)
        v_dep += ((double)dep_gpu[k] - dep0[k]) * F.prm.tcell * F.prm.tcell;
    if (n >= 500)
        REQUIRE(v_solid > 100);
    REQUIRE_REL(v_dep, v_solid, 1e-5); /* volume conserved */
    /* the tiles the write-back changed are marked for the next refresh */
    uint32_t ntx = (F.prm.tnx + LF_TILE - 1) / LF_TILE, bad = 0;
    for (uint32_t k = 0; k < ntile; k++)
        flags[k] &= ~LF_TILE_ACTIVE;
    for (size_t k = 0; k < nt; k++)
        if (dz[k] > 0)
            flags[(k / F.prm.tnx) / LF_TILE * ntx + (k % F.prm.tnx) / LF_TILE] |= LF_TILE_ACTIVE;
    for (uint32_t k = 0; k < ntile; k++)
        bad += flags[k] != flags_gpu[k];
    REQUIRE(bad == 0);
    fix_close(&F);
}

static void check_terrain_gradient(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    size_t ncorner = (size_t)(s->nx + 1) * (s->ny + 1), nt = (size_t)s->nx * s->ny;
    float *tg_gpu = alloc(ncorner * 8), *z = alloc(nt * 4);
    /* computed at creation */
    lf_sim_download(F.sim, LF_B_TGRAD, 0, ncorner * 8, tg_gpu);
    DIFF(max_rel_diff(tg_gpu, F.tg, ncorner * 2, 1, 0), 1e-5);
    /* a random terrain, every corner */
    for (size_t k = 0; k < nt; k++)
        z[k] = 10 * frand();
    lf_sim_upload(F.sim, LF_B_TERRAIN, 0, nt * 4, z);
    SimState st;
    empty_state(&st);
    lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
    upload_slot(&F, LF_DISPATCH_CORNERS, (s->nx + 1 + LF_TEX_WG - 1) / LF_TEX_WG, (s->ny + 1 + LF_TEX_WG - 1) / LF_TEX_WG);
    run1(&F, LF_PASS_TERRAIN_GRADIENT, 0, LF_MODE_STEP);
    lf_ref_terrain_gradient(&F.prm, z, F.tg);
    lf_sim_download(F.sim, LF_B_TGRAD, 0, ncorner * 8, tg_gpu);
    DIFF(max_rel_diff(tg_gpu, F.tg, ncorner * 2, 1, 0), 1e-5);
    /* a change inside a box, over the corners solidify_plan sizes for it:
     * the whole gradient must match the changed terrain */
    st.n_solid = 1;
    st.box[0] = urand(s->nx), st.box[1] = urand(s->ny);
    st.box[2] = st.box[0] + urand(s->nx - st.box[0] < 6 ? s->nx - st.box[0] : 6);
    st.box[3] = st.box[1] + urand(s->ny - st.box[1] < 6 ? s->ny - st.box[1] : 6);
    for (uint32_t y = st.box[1]; y <= st.box[3]; y++)
        for (uint32_t x = st.box[0]; x <= st.box[2]; x++)
            z[(size_t)y * s->nx + x] += 0.5f + frand();
    uint32_t disp[LF_NUM_DISPATCH * 3] = { 0 };
    lf_ref_solidify_plan(&F.prm, &st, disp);
    lf_sim_upload(F.sim, LF_B_TERRAIN, 0, nt * 4, z);
    lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
    upload_slot(&F, LF_DISPATCH_CORNERS, disp[3 * LF_DISPATCH_CORNERS], disp[3 * LF_DISPATCH_CORNERS + 1]);
    run1(&F, LF_PASS_TERRAIN_GRADIENT, 0, LF_MODE_STEP);
    lf_ref_terrain_gradient(&F.prm, z, F.tg);
    lf_sim_download(F.sim, LF_B_TGRAD, 0, ncorner * 8, tg_gpu);
    DIFF(max_rel_diff(tg_gpu, F.tg, ncorner * 2, 1, 0), 1e-4);
    fix_close(&F);
}

/* A random edit of each shape and op, with a falloff band, over a part of
 * the terrain (some reaching past its edges): each applied through the
 * public record call (edit_plan, terrain_edit, terrain_gradient) against the
 * CPU reference on the whole grid, from the terrain as the GPU left it. */
static void random_edit(const size_desc *s, lf_edit_shape shape, lf_edit_op op, lf_terrain_edit *e)
{
    memset(e, 0, sizeof *e);
    e->shape = shape;
    e->op = op;
    float W = (float)s->nx, H = (float)s->ny;
    e->n_points = shape == LF_EDIT_LINE ? 2 + (int)urand(4) : 1;
    for (int k = 0; k < e->n_points; k++) {
        e->points_m[k][0] = -0.1 * W + 1.2 * W * frand();
        e->points_m[k][1] = -0.1 * H + 1.2 * H * frand();
    }
    float m = fminf(W, H);
    e->radius_m = 0.05 * m + 0.3 * m * frand();
    e->width_m = 0.05 * m + 0.2 * m * frand();
    e->length_m = 0.1 * m + 0.5 * m * frand();
    e->angle_deg = 360.0 * frand();
    e->height_m = op <= LF_EDIT_LOWER ? 0.5 + 3 * frand() : 1 + 6 * frand(); /* the terrain spans about 0 .. 8 m */
    e->falloff_m = frand() < 0.2f ? 0.0 : 0.5 + 0.2 * m * frand();
}

static void check_terrain_edit(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    size_t ncorner = (size_t)(s->nx + 1) * (s->ny + 1), nt = (size_t)s->nx * s->ny;
    uint32_t ntiles = lf_sim_tiles(&F.prm), ntx = (F.prm.tnx + LF_TILE - 1) / LF_TILE;
    float *z = alloc(nt * 4), *zr = alloc(nt * 4), *tg_gpu = alloc(ncorner * 8);
    uint32_t *flags = alloc(ntiles * 4), *rflags = alloc(ntiles * 4), total = 0;
    for (int shape = LF_EDIT_DISC; shape <= LF_EDIT_LINE; shape++)
        for (int op = LF_EDIT_RAISE; op <= LF_EDIT_BUILD; op++) {
            lf_terrain_edit e;
            random_edit(s, (lf_edit_shape)shape, (lf_edit_op)op, &e);
            SimState st;
            empty_state(&st);
            lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
            memset(rflags, 0, ntiles * 4);
            lf_sim_upload(F.sim, LF_B_TILE_FLAG, 0, ntiles * 4, rflags);
            lf_sim_download(F.sim, LF_B_TERRAIN, 0, nt * 4, zr);
            uint32_t changed = lf_ref_terrain_edit(&F.prm, &e, zr, rflags);
            total += changed;
            REQUIRE(lf_sim_terrain_edit(F.sim, &e) == LF_SUCCESS);
            lf_sim_download(F.sim, LF_B_TERRAIN, 0, nt * 4, z);
            double dz = 0;
            for (size_t k = 0; k < nt; k++)
                dz = fmax(dz, fabs((double)z[k] - zr[k]));
            DIFF(dz / 10.0, 2e-6); /* heights of 0 .. 10 m: float rounding */
            /* the gradient everywhere matches the edited terrain */
            lf_ref_terrain_gradient(&F.prm, z, F.tg);
            lf_sim_download(F.sim, LF_B_TGRAD, 0, ncorner * 8, tg_gpu);
            DIFF(max_rel_diff(tg_gpu, F.tg, ncorner * 2, 1, 0), 1e-5);
            /* every tile the reference changed is marked; a marked one lies in the dirty box */
            lf_sim_download(F.sim, LF_B_TILE_FLAG, 0, ntiles * 4, flags);
            fix_state(&F, &st);
            uint32_t missed = 0, outside = 0;
            for (uint32_t t = 0; t < ntiles; t++) {
                missed += (rflags[t] & LF_TILE_ACTIVE) && !(flags[t] & LF_TILE_ACTIVE);
                uint32_t tx = t % ntx, ty = t / ntx;
                outside += (flags[t] & LF_TILE_ACTIVE) &&
                           (tx < st.dirty[0] || tx > st.dirty[2] || ty < st.dirty[1] || ty > st.dirty[3]);
            }
            REQUIRE(missed == 0);
            REQUIRE(outside == 0);
            if (missed || outside || dz > 2e-5)
                fprintf(stderr, "edit shape %d op %d: %u texels changed, max |dz| %g, %u tiles unmarked, %u outside the dirty box\n",
                        shape, op, changed, dz, missed, outside);
        }
    REQUIRE(total > nt); /* the edits change a good part of the terrain */
    /* an edit wholly outside the terrain changes nothing; a bad one is refused */
    lf_terrain_edit e;
    random_edit(s, LF_EDIT_DISC, LF_EDIT_RAISE, &e);
    e.points_m[0][0] = -1000, e.falloff_m = 1;
    lf_sim_download(F.sim, LF_B_TERRAIN, 0, nt * 4, zr);
    REQUIRE(lf_sim_terrain_edit(F.sim, &e) == LF_SUCCESS);
    lf_sim_download(F.sim, LF_B_TERRAIN, 0, nt * 4, z);
    REQUIRE(memcmp(z, zr, nt * 4) == 0);
    e.points_m[0][0] = 1, e.radius_m = -1;
    REQUIRE(lf_sim_terrain_edit(F.sim, &e) == LF_ERROR_INVALID_ARGUMENT);
    e.radius_m = 1, e.n_points = 2;
    REQUIRE(lf_sim_terrain_edit(F.sim, &e) == LF_ERROR_INVALID_ARGUMENT);
    fix_close(&F);
}

static void check_advect(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    uint32_t n = s->n;
    /* random particles and velocities: some solid, some fast towards an edge */
    Particle *p = alloc(n * sizeof(Particle)), *p_gpu = alloc(n * sizeof(Particle));
    float *vel = alloc(n * 16);
    uint32_t n_solid = 0;
    for (uint32_t i = 0; i < n; i++) {
        p[i] = (Particle){ .x = F.prm.width * frand(), .y = F.prm.height * frand(), .V = 0.5f + frand(), .T = 1400 + 20 * frand(),
                           .h = 0.3f + 3 * frand(), .l = 2, .id = i, .meta = i % 3, .ux = frand() - 0.5f, .uy = frand() - 0.5f };
        p[i].meta |= i % 4 == 1 ? LF_META_SOLID : 0;
        n_solid += i % 4 == 1;
        vel[4 * i] = frand() - 0.5f, vel[4 * i + 1] = frand() - 0.5f, vel[4 * i + 2] = 1;
        if (i % 9 == 2) /* at the left edge, moving out */
            p[i].x = 0.1f * frand(), vel[4 * i] = -40;
        vel[4 * i + 3] = p[i].T - 0.01f * frand();
    }
    float dt = 0.7f;
    for (int c = 0; c < 2; c++) { /* the local model, the explicit one (implicit basal drag) */
        F.prm.velocity_model = c == 0 ? LF_VM_LOCAL : LF_VM_EXPLICIT;
        lf_sim_upload(F.sim, LF_B_PARAMS, 0, sizeof F.prm, &F.prm);
        SimState st;
        empty_state(&st);
        st.count = st.count_all = n;
        st.dt = dt;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), p);
        lf_sim_upload(F.sim, LF_B_VEL, 0, n * 16, vel);
        upload_slot(&F, LF_DISPATCH_PARTICLES, (n + LF_WG - 1) / LF_WG, 1);
        run1(&F, LF_PASS_ADVECT, 0, LF_MODE_STEP);
        lf_ref ref = { .prm = &F.prm, .st = st, .p = alloc(n * sizeof(Particle)), .count = n, .vel = vel };
        memcpy(ref.p, p, n * sizeof(Particle));
        lf_ref_advect(&ref, dt);
        lf_sim_download(F.sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
        DIFF(max_rel_diff(&p_gpu[0].x, &ref.p[0].x, n, 12, 0), 1e-5);
        DIFF(max_rel_diff(&p_gpu[0].y, &ref.p[0].y, n, 12, 0), 1e-5);
        DIFF(max_rel_diff(&p_gpu[0].ux, &ref.p[0].ux, n, 12, 0), 1e-4);
        DIFF(max_rel_diff(&p_gpu[0].uy, &ref.p[0].uy, n, 12, 0), 1e-4);
        DIFF(max_rel_diff(&p_gpu[0].T, &ref.p[0].T, n, 12, 0), 1e-6);
        uint32_t dead_gpu = 0, dead_ref = 0, meta_bad = 0;
        for (uint32_t i = 0; i < n; i++) {
            dead_gpu += !!(p_gpu[i].meta & LF_META_DEAD);
            dead_ref += !!(ref.p[i].meta & LF_META_DEAD);
            meta_bad += p_gpu[i].meta != ref.p[i].meta;
        }
        REQUIRE(dead_gpu == dead_ref && meta_bad == 0);
        REQUIRE(dead_gpu >= n_solid);
        SimState g;
        fix_state(&F, &g);
        REQUIRE(memcmp(g.outflow, ref.st.outflow, sizeof g.outflow) == 0);
        REQUIRE(memcmp(g.solidified, ref.st.solidified, sizeof g.solidified) == 0);
        REQUIRE(g.solidified[0] + g.solidified[1] + g.solidified[2] == n_solid);
        if (n >= 37)
            REQUIRE(g.outflow[0] + g.outflow[1] + g.outflow[2] > 0); /* the comparison saw outflow */
        /* the live particles' box, for the next step's grid */
        float box[4];
        lf_ref_box(ref.p, n, box);
        if (box[0] <= box[2]) {
            for (int k = 0; k < 4; k++)
                REQUIRE_FEQ(bitsf(g.bbox[k]), box[k], 1e-4 * F.prm.width);
        } else {
            REQUIRE(g.bbox[0] == LF_BOX_NONE && g.bbox[2] == 0);
        }
    }
    fix_close(&F);
}

/* (h, l) of the output refresh per particle, as its thickness pass writes
 * them to GRAD. */
static float *refresh_hl(fix *F)
{
    uint32_t n = F->ref.count;
    float *hl = alloc(n * 16);
    for (uint32_t i = 0; i < n; i++)
        hl[4 * i] = F->ref.p[i].h, hl[4 * i + 1] = F->ref.p[i].l;
    return hl;
}

static void check_field(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    lf_ref *ref = &F.ref;
    uint32_t n = ref->count;
    for (uint32_t i = 0; i < n; i++) {
        ref->p[i].T = 1200 + 0.1f * i; /* a temperature and a velocity that vary, for the field's averages */
        ref->p[i].ux = 0.5f + 0.01f * (float)(i % 37);
        ref->p[i].uy = -0.3f + 0.02f * (float)(i % 23);
    }
    fix_upload_sorted(&F);
    float *hl = refresh_hl(&F);
    lf_sim_upload(F.sim, LF_B_GRAD, 0, n * 16, hl);
    /* every tile listed once, as the first surface rebuild does, so the field
     * covers the whole terrain */
    uint32_t ntile = lf_sim_tiles(&F.prm), *list = alloc(ntile * 4);
    for (uint32_t k = 0; k < ntile; k++)
        list[k] = k;
    lf_sim_upload(F.sim, LF_B_TILE_LIST, 0, ntile * 4, list);
    upload_slot(&F, LF_DISPATCH_TILES, ntile, 1);
    run1(&F, LF_PASS_FIELD_COVER, 0, LF_MODE_REFRESH);
    run1(&F, LF_PASS_FOOTPRINT, 0, LF_MODE_REFRESH);
    run1(&F, LF_PASS_FOOTPRINT_SUM, 0, LF_MODE_REFRESH);
    run1(&F, LF_PASS_FOOTPRINT_SMOOTH, 0, LF_MODE_REFRESH);
    run1(&F, LF_PASS_FIELD, 0, LF_MODE_REFRESH);
    size_t nt = (size_t)s->nx * s->ny;
    float *f_gpu = alloc(nt * 8), *f_ref = alloc(nt * 8), *u_gpu = alloc(nt * 8), *u_ref = alloc(nt * 8);
    float *hl_gpu = alloc(n * 16);
    lf_sim_download(F.sim, LF_B_FIELD, 0, nt * 8, f_gpu);
    lf_sim_download(F.sim, LF_B_FLOW, 0, nt * 8, u_gpu);
    lf_sim_download(F.sim, LF_B_GRAD, 0, n * 16, hl_gpu);
    lf_ref_field(ref, hl, f_ref, u_ref);
    DIFF(max_rel_diff(hl_gpu, hl, n, 4, 2), 1e-4); /* the footprints' effective S */
    DIFF(max_rel_diff(hl_gpu, hl, n, 4, 3), 1e-4); /* the footprint sums D */
    DIFF(max_rel_diff(f_gpu, f_ref, nt, 2, 0), 1e-4);
    DIFF(max_rel_diff(f_gpu, f_ref, nt, 2, 1), 1e-5);
    DIFF(max_rel_diff(u_gpu, u_ref, nt, 2, 0), 1e-4);
    DIFF(max_rel_diff(u_gpu, u_ref, nt, 2, 1), 1e-4);
    /* the conservation law, independent of the reference: the gridded
     * thickness holds the particles' volume, footprints cut by the map's
     * edge included */
    double vol = 0, grid = 0, c2 = (double)F.prm.tcell * F.prm.tcell;
    for (uint32_t i = 0; i < n; i++)
        vol += ref->p[i].V;
    for (size_t i = 0; i < nt; i++)
        grid += f_gpu[2 * i] * c2;
    if (n)
        DIFF(fabs(grid / vol - 1), 1e-5);
    double covered = 0;
    for (size_t i = 0; i < nt; i++)
        covered += f_ref[2 * i] > 0;
    if (n >= 500)
        REQUIRE(covered > 100); /* the comparison saw lava */
    fix_close(&F);
}

static void check_tile_mark(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    fix_upload_sorted(&F);
    uint32_t n = F.ref.count;
    float *hl = refresh_hl(&F);
    lf_sim_upload(F.sim, LF_B_GRAD, 0, n * 16, hl);
    uint32_t ntile = lf_sim_tiles(&F.prm), *flags = alloc(ntile * 4), *flags_gpu = alloc(ntile * 4);
    for (uint32_t k = 0; k < ntile; k++) /* the last refresh's tiles: kept, the new bit added */
        flags[k] = k % 4 == 1 ? LF_TILE_WAS_ACTIVE : 0;
    lf_sim_upload(F.sim, LF_B_TILE_FLAG, 0, ntile * 4, flags);
    run1(&F, LF_PASS_TILE_MARK, 0, LF_MODE_REFRESH);
    lf_ref_tile_mark(&F.prm, F.ref.p, hl, n, flags);
    lf_sim_download(F.sim, LF_B_TILE_FLAG, 0, ntile * 4, flags_gpu);
    uint32_t bad = 0, marked = 0;
    for (uint32_t k = 0; k < ntile; k++) {
        bad += flags[k] != flags_gpu[k];
        marked += !!(flags[k] & LF_TILE_ACTIVE);
    }
    REQUIRE(bad == 0 && marked > 0);
    fix_close(&F);
}

static void check_tile_list(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    fix_standard(&F, s->n, true);
    uint32_t n = F.ref.count, ntx = (F.prm.tnx + LF_TILE - 1) / LF_TILE, nty = (F.prm.tny + LF_TILE - 1) / LF_TILE;
    uint32_t ntile = lf_sim_tiles(&F.prm), *flags = alloc(ntile * 4), *flags_gpu = alloc(ntile * 4);
    uint32_t *list = alloc(ntile * 4), *list_gpu = alloc(ntile * 4);
    float *hl = refresh_hl(&F);
    /* 0: the tiles within a kernel radius of a live particle, plus the last
     * refresh's (some now without lava) and a dirty box, over the scan region
     * step_begin lays out; 1: every tile, as the first surface rebuild */
    for (int c = 0; c < 2; c++) {
        SimState st = F.ref.st; /* the thickness pass's reductions size the reach */
        float box[4];
        lf_ref_box(F.ref.p, n, box);
        for (int k = 0; k < 4; k++)
            st.bbox[k] = fbits(box[k]);
        memset(flags, 0, ntile * 4);
        if (c == 0) {
            lf_ref_tile_mark(&F.prm, F.ref.p, hl, n, flags);
            st.tile_region[0] = urand(ntx), st.tile_region[1] = urand(nty);
            st.tile_region[2] = st.tile_region[0] + urand(ntx - st.tile_region[0]);
            st.tile_region[3] = st.tile_region[1] + urand(nty - st.tile_region[1]);
            for (uint32_t ty = st.tile_region[1]; ty <= st.tile_region[3]; ty++)
                for (uint32_t tx = st.tile_region[0]; tx <= st.tile_region[2]; tx++)
                    flags[ty * ntx + tx] |= (tx + ty) % 2 ? LF_TILE_WAS_ACTIVE : 0;
            uint32_t d = urand(ntile); /* the write-back's mark */
            st.dirty[0] = st.dirty[2] = d % ntx, st.dirty[1] = st.dirty[3] = d / ntx;
            flags[d] |= LF_TILE_ACTIVE;
            for (uint32_t k = 0; k < ntile; k++) /* outside the scan region: not listed, left as they are */
                flags[k] |= k % 11 == 4 ? LF_TILE_WAS_ACTIVE : 0;
        } else {
            for (uint32_t k = 0; k < ntile; k++)
                flags[k] = LF_TILE_WAS_ACTIVE;
            st.tile_region[0] = st.tile_region[1] = 0, st.tile_region[2] = ntx - 1, st.tile_region[3] = nty - 1;
        }
        uint32_t disp[LF_NUM_DISPATCH * 3] = { 0 };
        lf_ref_step_begin(&F.prm, &st, LF_MODE_REFRESH, disp); /* the scan region and its dispatch (checked there) */
        st.count = n;
        if (c == 0) { /* every tile a particle marks lies in the scan region */
            uint32_t *mark = alloc(ntile * 4), missed = 0;
            lf_ref_tile_mark(&F.prm, F.ref.p, hl, n, mark);
            for (uint32_t k = 0; k < ntile; k++)
                missed += mark[k] && !(k % ntx >= st.tile_scan[0] && k % ntx <= st.tile_scan[2] && k / ntx >= st.tile_scan[1] &&
                                       k / ntx <= st.tile_scan[3]);
            REQUIRE(missed == 0);
        }
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_TILE_FLAG, 0, ntile * 4, flags);
        lf_sim_upload(F.sim, LF_B_DISPATCH, 0, sizeof disp, disp);
        run1(&F, LF_PASS_TILE_LIST, 0, LF_MODE_REFRESH);
        uint32_t nl = lf_ref_tile_list(&F.prm, &st, flags, list);
        uint32_t d_tiles[3];
        lf_sim_download(F.sim, LF_B_DISPATCH, LF_DISPATCH_TILES * 12, 12, d_tiles);
        REQUIRE(d_tiles[0] == nl && d_tiles[1] == 1 && d_tiles[2] == 1);
        if (c == 1)
            REQUIRE(d_tiles[0] == ntile);
        uint32_t ng = d_tiles[0] < ntile ? d_tiles[0] : ntile;
        lf_sim_download(F.sim, LF_B_TILE_LIST, 0, ng * 4, list_gpu);
        lf_sim_download(F.sim, LF_B_TILE_FLAG, 0, ntile * 4, flags_gpu);
        qsort(list_gpu, ng, 4, cmp_u32); /* the order is the atomics' */
        REQUIRE(ng == nl && memcmp(list_gpu, list, nl * 4) == 0);
        REQUIRE(memcmp(flags_gpu, flags, ntile * 4) == 0);
        SimState g;
        fix_state(&F, &g);
        REQUIRE(memcmp(g.draw, st.draw, sizeof g.draw) == 0);
        REQUIRE(nl > 0);
    }
    fix_close(&F);
}

static void check_surface(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    lf_surface_info si;
    REQUIRE(lf_sim_surface(F.sim, &si) == LF_SUCCESS && need(&F, LF_PASS_SURFACE));
    size_t nt = (size_t)s->nx * s->ny;
    uint32_t ntile = lf_sim_tiles(&F.prm), *list = alloc(ntile * 4);
    float *z = alloc(nt * 4), *field = alloc(nt * 8), *flow = alloc(nt * 8), *dep = alloc(nt * 4), *want = alloc(nt * 32);
    lf_buffer rb = { 0 };
    REQUIRE(lf_buffer_create(ctx, nt * 32, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, &rb) == LF_SUCCESS);
    /* 0: every tile; 1: some tiles, the rest must keep what pass 0 wrote */
    for (int c = 0; c < 2 && rb.map; c++) {
        for (size_t k = 0; k < nt; k++) {
            z[k] = 100 * frand();
            field[2 * k] = k % 3 == 0 ? 0 : 5 * frand(), field[2 * k + 1] = 1000 + 400 * frand();
            dep[k] = k % 4 == 0 ? frand() : 0;
            flow[2 * k] = 4 * frand() - 2, flow[2 * k + 1] = 4 * frand() - 2;
        }
        uint32_t nl = 0;
        for (uint32_t k = 0; k < ntile; k++)
            if (c == 0 || frand() < 0.4f)
                list[nl++] = k;
        lf_sim_upload(F.sim, LF_B_TERRAIN, 0, nt * 4, z);
        lf_sim_upload(F.sim, LF_B_FIELD, 0, nt * 8, field);
        lf_sim_upload(F.sim, LF_B_FLOW, 0, nt * 8, flow);
        lf_sim_upload(F.sim, LF_B_DEPOSIT, 0, nt * 4, dep);
        lf_sim_upload(F.sim, LF_B_TILE_LIST, 0, ntile * 4, list);
        upload_slot(&F, LF_DISPATCH_TILES, nl, 1);
        VkCommandBuffer cmd;
        REQUIRE(lf_cmd_begin(ctx, &cmd) == LF_SUCCESS);
        ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, F.sim->layout, 1, 1, &F.sim->surface_set, 0, NULL);
        lf_sim_record(F.sim, cmd, F.sim->parity, &(lf_pass_call){ LF_PASS_SURFACE, 0 }, 1, LF_MODE_REFRESH);
        VkBufferImageCopy region = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { si.width, si.height, 1 } };
        ctx->vk.vkCmdCopyImageToBuffer(cmd, F.sim->surface.image, VK_IMAGE_LAYOUT_GENERAL, rb.buf, 1, &region);
        region.bufferOffset = nt * 16;
        ctx->vk.vkCmdCopyImageToBuffer(cmd, F.sim->flow.image, VK_IMAGE_LAYOUT_GENERAL, rb.buf, 1, &region);
        VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                               .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
        ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
        REQUIRE(lf_cmd_submit_wait(ctx, cmd) == LF_SUCCESS);
        lf_ref_surface(&F.prm, z, field, flow, dep, list, nl, want, want + nt * 4);
        const float *got = rb.map;
        size_t bad = 0;
        for (size_t k = 0; k < nt * 8; k++)
            bad += got[k] != want[k];
        if (bad)
            fprintf(stderr, "surface pass %d: %zu of %zu values (surface and flow images) differ\n", c, bad, nt * 8);
        REQUIRE(bad == 0);
    }
    lf_buffer_destroy(ctx, &rb);
    fix_close(&F);
}

/* Three samples of the hazard pass over random fields and tile lists (the
 * last ones subsets): the maximum and the arrival only grow from their -1
 * start, and an unlisted tile keeps what it holds. */
static void check_hazard(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    REQUIRE(need(&F, LF_PASS_HAZARD));
    size_t nt = (size_t)s->nx * s->ny;
    uint32_t ntile = lf_sim_tiles(&F.prm), *list = alloc(ntile * 4);
    float *field = alloc(nt * 8), *want = alloc(nt * 8), *got = alloc(nt * 8);
    for (size_t k = 0; k < 2 * nt; k++)
        want[k] = -1.0f;
    lf_sim_upload(F.sim, LF_B_HAZARD, 0, nt * 8, want);
    size_t arrived = 0;
    for (int c = 0; c < 3; c++) {
        SimState st;
        empty_state(&st);
        st.t = 10.0f * (float)(c + 1) + frand();
        for (size_t k = 0; k < nt; k++)
            field[2 * k] = k % 3 == 0 ? 0 : 2 * F.prm.hazard_threshold * frand(), field[2 * k + 1] = 1300;
        uint32_t nl = 0;
        for (uint32_t k = 0; k < ntile; k++)
            if (c == 0 || frand() < 0.5f)
                list[nl++] = k;
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        lf_sim_upload(F.sim, LF_B_FIELD, 0, nt * 8, field);
        lf_sim_upload(F.sim, LF_B_TILE_LIST, 0, ntile * 4, list);
        upload_slot(&F, LF_DISPATCH_TILES, nl, 1);
        run1(&F, LF_PASS_HAZARD, 0, LF_MODE_REFRESH);
        lf_ref_hazard(&F.prm, field, list, nl, st.t, want);
        lf_sim_download(F.sim, LF_B_HAZARD, 0, nt * 8, got);
        size_t bad = 0;
        for (size_t k = 0; k < 2 * nt; k++)
            bad += got[k] != want[k];
        if (bad)
            fprintf(stderr, "hazard sample %d: %zu of %zu values differ\n", c, bad, 2 * nt);
        REQUIRE(bad == 0);
    }
    for (size_t k = 0; k < nt; k++)
        arrived += want[2 * k + 1] > 10.0f && want[2 * k + 1] < 11.0f;
    REQUIRE(arrived > 0 && arrived < nt); /* the first sample set some arrivals, not all */
    fix_close(&F);
}

/* Queries of random points (some off the terrain, some at cell centres) on
 * random grids (deposit included), each ring slot its own points: the
 * results against the bilinear reference, exactly (the same float
 * operations). */
static void check_query(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    REQUIRE(lf_sim_create_pipeline(F.sim, LF_PASS_QUERY) == LF_SUCCESS);
    size_t nt = (size_t)s->nx * s->ny;
    float *field = alloc(nt * 8), *flow = alloc(nt * 8), *terrain = alloc(nt * 4), *deposit = alloc(nt * 4);
    for (size_t k = 0; k < nt; k++) {
        bool lava = frand() < 0.6f;
        field[2 * k] = lava ? 3 * frand() : 0, field[2 * k + 1] = lava ? 1200 + 200 * frand() : 0;
        flow[2 * k] = lava ? frand() - 0.5f : 0, flow[2 * k + 1] = lava ? frand() - 0.5f : 0;
        terrain[k] = 100 + 20 * frand();
        deposit[k] = frand() < 0.3f ? 2 * frand() : 0;
    }
    lf_sim_upload(F.sim, LF_B_FIELD, 0, nt * 8, field);
    lf_sim_upload(F.sim, LF_B_FLOW, 0, nt * 8, flow);
    lf_sim_upload(F.sim, LF_B_TERRAIN, 0, nt * 4, terrain);
    REQUIRE(F.prm.solidify); /* the fixture's deposit grid: the query reads it */
    lf_sim_upload(F.sim, LF_B_DEPOSIT, 0, nt * 4, deposit);
    uint32_t n = s->n < LF_MAX_QUERY_POINTS ? s->n : LF_MAX_QUERY_POINTS;
    /* each slot its own points: a slot's results come from its own */
    float *xy[2] = { alloc((size_t)n * 8), alloc((size_t)n * 8) }, *want = alloc((size_t)n * 4 * LF_QUERY_RESULT_FLOATS);
    float *got = alloc(LF_QUERY_SLOT_BYTES);
    for (uint32_t slot = 0; slot < 2; slot++)
        for (uint32_t q = 0; q < n; q++) {
            int kind = q % 4;
            float x = kind == 0 ? ((float)urand((uint32_t)s->nx) + 0.5f) * F.prm.tcell : (1.2f * frand() - 0.1f) * F.prm.width;
            float y = kind == 0 ? ((float)urand((uint32_t)s->ny) + 0.5f) * F.prm.tcell : (1.2f * frand() - 0.1f) * F.prm.height;
            xy[slot][2 * q] = x, xy[slot][2 * q + 1] = y;
        }
    for (uint32_t slot = 0; slot < 2; slot++) {
        lf_sim_upload(F.sim, LF_B_QUERY, slot * LF_QUERY_SLOT_BYTES, (VkDeviceSize)n * 8, xy[slot]);
        run1(&F, LF_PASS_QUERY, slot | (n << 4), LF_MODE_QUERY);
    }
    for (uint32_t slot = 0; slot < 2; slot++) {
        lf_ref_query(&F.prm, field, flow, terrain, deposit, xy[slot], n, want);
        lf_sim_download(F.sim, LF_B_QUERY, slot * LF_QUERY_SLOT_BYTES, LF_QUERY_SLOT_BYTES, got);
        size_t bad = 0;
        for (size_t k = 0; k < (size_t)n * LF_QUERY_RESULT_FLOATS; k++) {
            float g = got[LF_QUERY_RESULTS_AT + k], w = want[k];
            bad += !(g == w || (isnan(g) && isnan(w)));
        }
        if (bad)
            fprintf(stderr, "query slot %u: %zu of %u values differ\n", slot, bad, n * LF_QUERY_RESULT_FLOATS);
        REQUIRE(bad == 0);
    }
    /* at a cell centre a result is that cell's value (want: slot 1's) */
    for (uint32_t q = 0; q < n; q += 4) {
        size_t k = (size_t)(xy[1][2 * q + 1] / F.prm.tcell) * s->nx + (size_t)(xy[1][2 * q] / F.prm.tcell);
        REQUIRE(want[LF_QUERY_RESULT_FLOATS * q] == field[2 * k]);
        REQUIRE(want[LF_QUERY_RESULT_FLOATS * q + 5] == deposit[k]);
        REQUIRE(want[LF_QUERY_RESULT_FLOATS * q + 6] == terrain[k]);
    }
    fix_close(&F);
}

static void check_frame_begin(const size_desc *s)
{
    fix F;
    if (!fix_open(&F, s->nx, s->ny)) {
        fix_close(&F);
        return;
    }
    for (int c = 0; c < 3; c++) {
        SimState st, g;
        empty_state(&st);
        st.t = c == 0 ? 0 : 1000 * frand();
        st.t_target = 5, st.count = s->n;
        float adv = c == 2 ? 0 : 0.05f + 3 * frand();
        lf_sim_upload(F.sim, LF_B_STATE, 0, sizeof st, &st);
        run1(&F, LF_PASS_FRAME_BEGIN, fbits(adv), LF_MODE_STEP);
        fix_state(&F, &g);
        st.t_target = st.t + adv; /* the GPU's clock plus the frame's advance */
        REQUIRE(same_words("frame_begin state", (const uint32_t *)&g, (const uint32_t *)&st, sizeof st / 4));
    }
    fix_close(&F);
}

/* ---- the table ---- */

#define P(id) LF_PASS_##id
#define END (-1)
static const size_desc particle_sizes[] = { { 1, 48, 40 }, { 37, 48, 40 }, { 500, 48, 40 }, { 3000, 48, 40 }, { 0 } };
static const size_desc texel_sizes[] = { { 37, 13, 9 }, { 500, 48, 40 }, { 3000, 75, 61 }, { 0 } };
static const size_desc terrain_sizes[] = { { 0, 2, 2 }, { 0, 5, 3 }, { 0, 48, 40 }, { 0, 131, 77 }, { 0 } };
static const size_desc scan_sizes[] = { { 1, 200, 200 }, { 37, 200, 200 }, { 1023, 200, 200 }, { 5000, 200, 200 }, { 20000, 200, 200 }, { 0 } };
static const size_desc one_size[] = { { 1, 16, 16 }, { 0 } };

typedef struct check {
    const char *name;
    void (*fn)(const size_desc *s);
    const size_desc *sizes;
    int passes[8]; /* the pass ids it covers, END-terminated */
    bool each_model; /* run once per implicit velocity model (imp_model: local, then green), from the same random state */
} check;

static const check checks[] = {
    { "step_begin", check_step_begin, particle_sizes, { P(STEP_BEGIN), END } },
    { "sort", check_sort, particle_sizes,
      { P(GRID_KEY), P(SCAN_REDUCE), P(SCAN_TOP), P(SCAN_DOWN), P(GRID_SCATTER), P(GRID_CELL_SORT), P(GRID_REORDER), END } },
    { "imp_history", check_imp_history, particle_sizes, { P(GRID_REORDER), P(THICKNESS), P(ADVECT), END } },
    { "scan", check_scan, scan_sizes, { P(SCAN_REDUCE), P(SCAN_TOP), P(SCAN_DOWN), END } },
    { "thickness", check_thickness, particle_sizes, { P(THICKNESS), END } },
    { "gradient", check_gradient, particle_sizes, { P(GRADIENT), END } },
    { "velocity", check_velocity, particle_sizes, { P(VELOCITY), END } },
    { "step_end", check_step_end, particle_sizes, { P(STEP_END), END } },
    { "emit", check_emit, particle_sizes, { P(EMIT), END } },
    { "heat", check_heat, particle_sizes, { P(HEAT), END } },
    { "solidify_plan", check_solidify_plan, terrain_sizes, { P(SOLIDIFY_PLAN), END } },
    { "deposit", check_deposit, texel_sizes, { P(DEPOSIT), END } },
    { "terrain_gradient", check_terrain_gradient, terrain_sizes, { P(TERRAIN_GRADIENT), END } },
    { "terrain_edit", check_terrain_edit, terrain_sizes, { P(EDIT_PLAN), P(TERRAIN_EDIT), P(TERRAIN_GRADIENT), END } },
    { "advect", check_advect, particle_sizes, { P(ADVECT), END } },
    { "tile_mark", check_tile_mark, texel_sizes, { P(TILE_MARK), END } },
    { "tile_list", check_tile_list, texel_sizes, { P(TILE_LIST), END } },
    { "field", check_field, texel_sizes, { P(FIELD_COVER), P(FOOTPRINT), P(FOOTPRINT_SUM), P(FOOTPRINT_SMOOTH), P(FIELD), END } },
    { "surface", check_surface, texel_sizes, { P(SURFACE), END } },
    { "hazard", check_hazard, texel_sizes, { P(HAZARD), END } },
    { "frame_begin", check_frame_begin, one_size, { P(FRAME_BEGIN), END } },
    { "query", check_query, texel_sizes, { P(QUERY), END } },
    { "imp_begin", check_imp_begin, particle_sizes, { P(IMP_BEGIN), END } },
    { "imp_start", check_imp_start, particle_sizes, { P(VELOCITY), END }, .each_model = true },
    { "imp_iter", check_imp_iter, particle_sizes, { P(IMP_ITER), END }, .each_model = true },
    { "imp_solve", check_imp_solve, particle_sizes,
      { P(IMP_BEGIN), P(IMP_SETUP), P(IMP_NORM), P(IMP_SCALAR), P(IMP_FINAL), END }, .each_model = true },
    { "imp_undo", check_imp_undo, particle_sizes, { END } },
};
#define NCHECKS ((int)(sizeof checks / sizeof checks[0]))

static void size_label(const check *c, const size_desc *s, char *buf, size_t n)
{
    if (c->sizes == particle_sizes || c->sizes == scan_sizes || c->sizes == one_size)
        snprintf(buf, n, "%u", s->n);
    else if (s->n)
        snprintf(buf, n, "%ux%u:%u", s->nx, s->ny, s->n);
    else
        snprintf(buf, n, "%ux%u", s->nx, s->ny);
}

/* One check at one size: once, or once per implicit model. */
static void run_check(const check *c, const size_desc *s)
{
    if (!c->each_model) {
        c->fn(s);
        return;
    }
    for (imp_model = LF_VELOCITY_LOCAL; imp_model <= LF_VELOCITY_GREEN; imp_model++) {
        uint32_t seed = rng;
        c->fn(s);
        rng = seed;
    }
    imp_model = LF_VELOCITY_LOCAL;
}

static uint32_t hash_name(const char *s)
{
    uint32_t h = 2166136261u;
    while (*s)
        h = (h ^ (uint8_t)*s++) * 16777619u;
    return h;
}

static int usage(const char *argv0)
{
    fprintf(stderr, "usage: %s [--filter NAME] [--list] [--seed S]\n", argv0);
    return 2;
}

int main(int argc, char **argv)
{
    const char *filter = NULL;
    bool list = false;
    uint32_t seed = 12345;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--filter") && i + 1 < argc)
            filter = argv[++i];
        else if (!strcmp(argv[i], "--list"))
            list = true;
        else if (!strcmp(argv[i], "--seed") && i + 1 < argc) {
            char *end;
            unsigned long v = strtoul(argv[++i], &end, 0);
            if (*end || end == argv[i]) {
                fprintf(stderr, "%s: --seed: not a number: '%s'\n", argv[0], argv[i]);
                return 2;
            }
            seed = (uint32_t)v;
        } else {
            fprintf(stderr, "%s: unknown argument '%s'\n", argv[0], argv[i]);
            return usage(argv[0]);
        }
    }

    /* every row of the pass table is covered by some check */
    int uncovered = 0;
    for (int id = 0; id < LF_PASS_COUNT; id++) {
        bool claimed = false;
        for (int c = 0; c < NCHECKS && !claimed; c++)
            for (int k = 0; checks[c].passes[k] != END && !claimed; k++)
                claimed = checks[c].passes[k] == id;
        if (!claimed) {
            fprintf(stderr, "pass %s (src/sim/passes.def): no check covers it\n", lf_pass_table[id].name);
            uncovered++;
        }
    }
    if (uncovered)
        return 1;

    if (list) {
        for (int c = 0; c < NCHECKS; c++) {
            printf("%s:", checks[c].name);
            for (int k = 0; checks[c].passes[k] != END; k++)
                printf(" %s", lf_pass_table[checks[c].passes[k]].name);
            printf("\n");
        }
        return 0;
    }
    int selected = 0;
    for (int c = 0; c < NCHECKS; c++)
        selected += !filter || strstr(checks[c].name, filter) != NULL;
    if (!selected) {
        fprintf(stderr, "%s: no check matches '%s' (--list names them)\n", argv[0], filter);
        return 1;
    }

    lf_result r = lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx);
    REQUIRE(r == LF_SUCCESS);
    if (r)
        return TEST_SUMMARY();
    printf("device: %s\nseed: %u\n", lf_context_device_name(ctx), seed);
    int failed = 0, ran = 0;
    for (int c = 0; c < NCHECKS; c++) {
        if (filter && !strstr(checks[c].name, filter))
            continue;
        for (const size_desc *s = checks[c].sizes; s->nx; s++) {
            int f0 = lf_test_failures;
            uint32_t v0 = lf_context_validation_messages(ctx);
            worst = 0;
            rng = seed ^ hash_name(checks[c].name) ^ (s->n * 2654435761u) ^ ((uint32_t)s->nx << 20);
            run_check(&checks[c], s);
            uint32_t vmsg = lf_context_validation_messages(ctx) - v0;
            if (vmsg)
                fprintf(stderr, "check %s: %u validation messages\n", checks[c].name, vmsg);
            REQUIRE(vmsg == 0);
            bool ok = lf_test_failures == f0;
            char label[32];
            size_label(&checks[c], s, label, sizeof label);
            printf("check %s size %s: %s (max rel diff %.3g)\n", checks[c].name, label, ok ? "ok" : "FAILED", worst);
            fflush(stdout);
            failed += !ok;
            ran++;
        }
    }
    printf("%d of %d check sizes failed (seed %u)\n", failed, ran, seed);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
