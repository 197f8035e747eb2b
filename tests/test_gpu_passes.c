/* Every GPU pass against the plain-C reference (src/ref) on a small random
 * input: the sort must give the same cells in the same order, the SPH passes
 * the same values to float tolerance. Runs on lavapipe with validation on;
 * a validation message is a failure. */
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

int main(void)
{
    lf_context *ctx = NULL;
    lf_result r = lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx);
    REQUIRE(r == LF_SUCCESS);
    if (r)
        return TEST_SUMMARY();
    printf("device: %s\n", lf_context_device_name(ctx));

    lf_scene sc;
    lf_scene_defaults(&sc);
    sc.numerics.max_particles = 4096;
    sc.numerics.particle_spacing_m = 1.0;
    sc.numerics.kernel_radius_factor = 2.0;
    sc.effects.thermal = sc.effects.solidify = true;
    sc.thermal.solidus_k = 1410;            /* about half the particles freeze */
    sc.thermal.lava_conductivity_wmk = 1e4; /* make lateral conduction visible */
    int nx = 48, ny = 40;
    lf_heightmap hm = { .nx = nx, .ny = ny, .cell_m = 1.0 };
    hm.z = malloc(sizeof(float) * nx * ny);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            hm.z[j * nx + i] = 0.1f * i + 0.05f * j + 0.5f * sinf(0.3f * i) * cosf(0.2f * j);
    lf_sim *sim = NULL;
    r = lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &sim);
    REQUIRE(r == LF_SUCCESS);
    if (r)
        return TEST_SUMMARY();
    SimParams prm = sim->params;

    /* terrain gradient (computed at create) */
    size_t ncorner = (size_t)(nx + 1) * (ny + 1);
    float *tg_gpu = malloc(ncorner * 8), *tg_ref = malloc(ncorner * 8);
    lf_sim_download(sim, LF_B_TGRAD, 0, ncorner * 8, tg_gpu);
    lf_ref_terrain_gradient(&prm, hm.z, tg_ref);
    REQUIRE(max_rel_diff(tg_gpu, tg_ref, ncorner * 2, 1, 0) < 1e-5);

    /* random particles, clustered so cells hold many, some dead */
    uint32_t N = 1500;
    Particle *in = calloc(N, sizeof *in);
    for (uint32_t i = 0; i < N; i++) {
        float a = 6.283f * frand(), rr = 12.0f * sqrtf(frand());
        in[i] = (Particle){ .x = 24 + rr * cosf(a), .y = 20 + rr * sinf(a), .V = 0.5f + frand(), .T = 1400 + 20 * frand(),
                            .l = i % 40 == 0 ? 4.0f + 7.0f * frand() : 1.5f + frand(), .id = i, .meta = (i % 97 == 5) ? LF_META_DEAD : 0,
                            .ux = frand() - 0.5f, .uy = frand() - 0.5f };
    }
    for (uint32_t i = 0; i < N; i++) /* l_want >= l, as a thickness pass leaves it; some want more */
        in[i].l_want = i % 7 == 0 ? in[i].l + 2.0f * frand() : in[i].l;
    SimState *st = sim->buf[LF_B_STATE].map;
    st->count_all = N;
    st->t = 0;
    st->t_target = 100;
    float box[4]; /* the grid spans the live particles' box, as advect and emit leave it */
    lf_ref_box(in, N, box);
    memcpy(st->bbox, box, sizeof box);
    /* the kernel-radius histogram and maximum a thickness pass would leave:
     * one in five particles has a large kernel, so the grid takes two levels */
    uint32_t lhist[LF_LHIST_BINS] = { 0 }, lmax_bits = 0;
    for (uint32_t i = 0; i < N; i++)
        if (!(in[i].meta & LF_META_DEAD)) {
            float lk = in[i].l_want;
            uint32_t bits;
            memcpy(&bits, &lk, 4);
            lmax_bits = bits > lmax_bits ? bits : lmax_bits;
            lhist[lf_lhist_bin(lk, prm.l_min)]++;
        }
    memcpy(st->lhist, lhist, sizeof lhist);
    st->lmax_bits = lmax_bits;
    lf_sim_upload(sim, LF_B_P_IN, 0, N * sizeof(Particle), in);

    /* --- sort --- */
    lf_pass_call sort[LF_MAX_STEP_CALLS];
    REQUIRE(lf_sim_run(sim, sort, lf_sim_build_sort(&prm, sort), LF_MODE_STEP) == LF_SUCCESS);
    lf_ref ref = { .prm = &prm, .terrain = hm.z, .tgrad = tg_ref };
    memcpy(ref.st.lhist, lhist, sizeof lhist);
    ref.st.lmax_bits = lmax_bits;
    lf_ref_grid_size(&prm, box, &ref.st);
    REQUIRE(st->nlevels == ref.st.nlevels && st->nlevels == 2 && st->ncells == ref.st.ncells);
    for (uint32_t k = 0; k < st->nlevels && k < LF_MAX_LEVELS; k++) {
        REQUIRE_FEQ(st->lv_cell[k], ref.st.lv_cell[k], 0);
        REQUIRE_FEQ(st->lv_x0[k], ref.st.lv_x0[k], 0);
        REQUIRE_FEQ(st->lv_y0[k], ref.st.lv_y0[k], 0);
        REQUIRE(st->lv_gnx[k] == ref.st.lv_gnx[k] && st->lv_gny[k] == ref.st.lv_gny[k] && st->lv_base[k] == ref.st.lv_base[k]);
    }
    REQUIRE(st->ncells < prm.ncells_max); /* the box, not the terrain */
    size_t ncs = prm.ncells_max + 2;
    uint32_t *cs_gpu = malloc(ncs * 4), *idx_gpu = malloc(N * 4), *idx_ref = malloc(N * 4);
    ref.cell_start = malloc(ncs * 4);
    ref.p = calloc(N, sizeof(Particle));
    ref.count = lf_ref_sort(&prm, &ref.st, in, N, ref.p, ref.cell_start, idx_ref);
    lf_sim_download(sim, LF_B_CELL_START, 0, ncs * 4, cs_gpu);
    lf_sim_download(sim, LF_B_SORTED_IDX, 0, N * 4, idx_gpu);
    REQUIRE(st->count == ref.count);
    REQUIRE(ref.count == N - (N + 91) / 97);
    REQUIRE(memcmp(cs_gpu, ref.cell_start, (ref.st.ncells + 1) * 4) == 0);
    REQUIRE(memcmp(idx_gpu, idx_ref, ref.count * 4) == 0);
    Particle *p_gpu = calloc(N, sizeof(Particle));
    lf_sim_download(sim, LF_B_P_OUT, 0, ref.count * sizeof(Particle), p_gpu);
    REQUIRE(memcmp(p_gpu, ref.p, ref.count * sizeof(Particle)) == 0);
    uint32_t n = ref.count;

    /* --- thickness, two fixed-point passes --- */
    ref.aux = calloc(n, 8);
    ref.grad = calloc(n, 16);
    ref.vel = calloc(n, 16);
    float *aux_gpu = calloc(n, 8), *grad_gpu = calloc(n, 16), *vel_gpu = calloc(n, 16);
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_THICKNESS, 0 } }, 1, LF_MODE_STEP);
    lf_ref_thickness(&ref, 0);
    lf_sim_download(sim, LF_B_AUX, 0, n * 8, aux_gpu);
    REQUIRE(max_rel_diff(aux_gpu, ref.aux, n, 2, 0) < 1e-4);
    REQUIRE(max_rel_diff(aux_gpu, ref.aux, n, 2, 1) < 1e-4);
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_THICKNESS, 1 } }, 1, LF_MODE_STEP);
    lf_ref_thickness(&ref, 1);
    lf_sim_download(sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
    REQUIRE(max_rel_diff(&p_gpu[0].h, &ref.p[0].h, n, 12, 0) < 1e-4);
    REQUIRE(max_rel_diff(&p_gpu[0].l, &ref.p[0].l, n, 12, 0) < 1e-4);
    REQUIRE(max_rel_diff(&p_gpu[0].l_want, &ref.p[0].l_want, n, 12, 0) < 1e-4);
    /* the particles span several levels, and each kernel fits its level's cell */
    uint32_t levels_used = 0, misfit = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t k = (p_gpu[i].meta & LF_META_LEVEL_BITS) >> LF_META_LEVEL_SHIFT;
        levels_used |= 1u << k;
        misfit += !(p_gpu[i].l <= st->lv_cell[k]);
    }
    printf("sort: %u levels, used mask 0x%x, %u cells over the box (%u allocated)\n", st->nlevels, levels_used, st->ncells,
           prm.ncells_max);
    REQUIRE(misfit == 0 && levels_used == 3);
    memcpy(ref.p, p_gpu, n * sizeof(Particle)); /* continue from identical inputs */

    /* --- surface gradient --- */
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_GRADIENT, 0 } }, 1, LF_MODE_STEP);
    lf_ref_gradient(&ref);
    lf_sim_download(sim, LF_B_GRAD, 0, n * 16, grad_gpu);
    for (int c = 0; c < 4; c++)
        REQUIRE(max_rel_diff(grad_gpu, ref.grad, n, 4, c) < 1e-3);
    memcpy(ref.grad, grad_gpu, n * 16);

    /* --- velocity with a yield strength at the median basal stress: half the
     * particles are held at rest (green skips their neighbour sum) --- */
    float *tb = malloc(n * sizeof(float));
    for (uint32_t i = 0; i < n; i++)
        tb[i] = prm.rho * prm.g * ref.p[i].h * hypotf(ref.grad[4 * i], ref.grad[4 * i + 1]);
    qsort(tb, n, sizeof(float), cmp_float);
    prm.yield = 0.5f * (tb[n / 2] + tb[n / 2 + 1]); /* between two particles' stresses */
    free(tb);
    for (uint32_t model = LF_VM_LOCAL; model <= LF_VM_GREEN; model++) {
        prm.velocity_model = model;
        lf_sim_upload(sim, LF_B_PARAMS, 0, sizeof prm, &prm);
        lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_VELOCITY, 0 } }, 1, LF_MODE_STEP);
        lf_ref_velocity(&ref);
        lf_sim_download(sim, LF_B_VEL, 0, n * 16, vel_gpu);
        uint32_t rest_gpu = 0, rest_ref = 0;
        for (uint32_t i = 0; i < n; i++) {
            rest_gpu += vel_gpu[4 * i] == 0 && vel_gpu[4 * i + 1] == 0;
            rest_ref += ref.vel[4 * i] == 0 && ref.vel[4 * i + 1] == 0;
        }
        printf("yield %.1f Pa, model %u: %u of %u particles at rest (reference %u)\n", prm.yield, model, rest_gpu, n, rest_ref);
        REQUIRE(rest_gpu == rest_ref && rest_gpu >= n / 3 && rest_gpu < n);
        for (int c = 0; c < 2; c++)
            REQUIRE(max_rel_diff(vel_gpu, ref.vel, n, 4, c) < 2e-3);
    }
    prm.yield = 0;

    /* --- velocity, every model --- */
    for (uint32_t model = LF_VM_LOCAL; model <= LF_VM_EXPLICIT; model++) {
        prm.velocity_model = model;
        lf_sim_upload(sim, LF_B_PARAMS, 0, sizeof prm, &prm);
        st->dt_bits = 0x7f7fffffu;
        lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_VELOCITY, 0 } }, 1, LF_MODE_STEP);
        float dt_ref = lf_ref_velocity(&ref);
        lf_sim_download(sim, LF_B_VEL, 0, n * 16, vel_gpu);
        for (int c = 0; c < 3; c++) {
            double d = max_rel_diff(vel_gpu, ref.vel, n, 4, c);
            if (!(d < 2e-3))
                fprintf(stderr, "velocity model %u component %d: rel diff %g\n", model, c, d);
            REQUIRE(d < 2e-3);
        }
        float dt_gpu;
        memcpy(&dt_gpu, &st->dt_bits, 4);
        REQUIRE_REL(dt_gpu, fminf(dt_ref, prm.max_dt), 1e-3);
    }
    memcpy(ref.vel, vel_gpu, n * 16);

    /* --- dt choice (explicit model still selected) --- */
    float bound;
    memcpy(&bound, &st->dt_bits, 4);
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_STEP_END, 0 } }, 1, LF_MODE_STEP);
    REQUIRE_REL(st->dt, bound, 1e-6);
    REQUIRE_REL(st->t, bound, 1e-6);
    ref.st.dt = st->dt;

    /* --- heat: compare the temperature change, not T itself --- */
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_HEAT, 0 } }, 1, LF_MODE_STEP);
    uint32_t n_solid = lf_ref_heat(&ref);
    lf_sim_download(sim, LF_B_VEL, 0, n * 16, vel_gpu);
    lf_sim_download(sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
    float *dT_gpu = calloc(n, 4), *dT_ref = calloc(n, 4);
    uint32_t solid_gpu = 0, solid_same = 0;
    double dT_max = 0;
    for (uint32_t i = 0; i < n; i++) {
        /* T + T_lo before and after; ref.p[i].T_lo is the new low part, p_gpu's the GPU's */
        dT_gpu[i] = (float)(((double)vel_gpu[4 * i + 3] + p_gpu[i].T_lo) - p_gpu[i].T);
        dT_ref[i] = (float)(((double)ref.vel[4 * i + 3] + ref.p[i].T_lo) - ref.p[i].T);
        dT_max = fmax(dT_max, fabs(dT_ref[i]));
        solid_gpu += !!(p_gpu[i].meta & LF_META_SOLID);
        solid_same += (p_gpu[i].meta & LF_META_SOLID) == (ref.p[i].meta & LF_META_SOLID);
    }
    printf("heat: largest change %g K, GPU vs reference %g\n", dT_max, max_rel_diff(dT_gpu, dT_ref, n, 1, 0));
    REQUIRE(dT_max > 1e-3); /* the comparison saw cooling */
    REQUIRE(max_rel_diff(dT_gpu, dT_ref, n, 1, 0) < 1e-4);
    REQUIRE(st->n_solid == n_solid && solid_gpu == n_solid);
    REQUIRE(solid_same == n);
    REQUIRE(n_solid > n / 4 && n_solid < 3 * n / 4);
    memcpy(ref.vel, vel_gpu, n * 16);
    memcpy(ref.p, p_gpu, n * sizeof(Particle));

    /* --- write-back: the GPU gather over the deposit box against a CPU
     * scatter over the whole grid; then the terrain gradient where it changed */
    size_t nt = (size_t)nx * ny;
    float *z_ref = malloc(nt * 4), *dep_ref = calloc(nt, 4), *z_gpu = malloc(nt * 4), *dep_gpu = malloc(nt * 4);
    memcpy(z_ref, hm.z, nt * 4);
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_SOLIDIFY_PLAN, 0 }, { LF_PASS_DEPOSIT, 0 }, { LF_PASS_TERRAIN_GRADIENT, 0 } }, 3, LF_MODE_STEP);
    lf_ref_deposit(&ref, z_ref, dep_ref);
    lf_sim_download(sim, LF_B_TERRAIN, 0, nt * 4, z_gpu);
    lf_sim_download(sim, LF_B_DEPOSIT, 0, nt * 4, dep_gpu);
    REQUIRE(max_rel_diff(dep_gpu, dep_ref, nt, 1, 0) < 1e-4);
    REQUIRE(max_rel_diff(z_gpu, z_ref, nt, 1, 0) < 1e-5);
    double v_solid = 0, v_dep = 0;
    for (uint32_t i = 0; i < n; i++)
        v_solid += (p_gpu[i].meta & LF_META_SOLID) ? p_gpu[i].V : 0;
    for (size_t k = 0; k < nt; k++)
        v_dep += dep_gpu[k] * prm.tcell * prm.tcell;
    REQUIRE(v_solid > 100);
    REQUIRE_REL(v_dep, v_solid, 1e-5); /* volume conserved */
    lf_ref_terrain_gradient(&prm, z_ref, tg_ref);
    lf_sim_download(sim, LF_B_TGRAD, 0, ncorner * 8, tg_gpu);
    REQUIRE(max_rel_diff(tg_gpu, tg_ref, ncorner * 2, 1, 0) < 1e-4);

    /* --- advection: moves the liquid, retires the solid --- */
    lf_sim_run(sim, (lf_pass_call[]){ { LF_PASS_ADVECT, 0 } }, 1, LF_MODE_STEP);
    lf_ref_advect(&ref, st->dt);
    lf_sim_download(sim, LF_B_P_OUT, 0, n * sizeof(Particle), p_gpu);
    REQUIRE(max_rel_diff(&p_gpu[0].x, &ref.p[0].x, n, 12, 0) < 1e-5);
    REQUIRE(max_rel_diff(&p_gpu[0].y, &ref.p[0].y, n, 12, 0) < 1e-5);
    REQUIRE(max_rel_diff(&p_gpu[0].ux, &ref.p[0].ux, n, 12, 0) < 1e-4);
    REQUIRE(max_rel_diff(&p_gpu[0].T, &ref.p[0].T, n, 12, 0) < 1e-6);
    uint32_t dead_gpu = 0, dead_ref = 0;
    for (uint32_t i = 0; i < n; i++) {
        dead_gpu += !!(p_gpu[i].meta & LF_META_DEAD);
        dead_ref += !!(ref.p[i].meta & LF_META_DEAD);
    }
    REQUIRE(dead_gpu == dead_ref);
    REQUIRE(dead_gpu >= n_solid);
    REQUIRE(st->outflow[0] == ref.st.outflow[0]);
    REQUIRE(st->solidified[0] == ref.st.solidified[0] && st->solidified[0] == n_solid);
    /* the field below needs live particles: revive the retired ones */
    for (uint32_t i = 0; i < n; i++)
        p_gpu[i].meta &= ~(LF_META_DEAD | LF_META_SOLID);
    upload_sorted(sim, p_gpu, n);

    /* --- gridded thickness (field) --- */
    memcpy(ref.p, p_gpu, n * sizeof(Particle));
    for (uint32_t i = 0; i < n; i++)
        ref.p[i].T = 1200 + 0.1f * i; /* a temperature that varies for the field's average */
    upload_sorted(sim, ref.p, n);
    /* every tile listed once, as the first surface rebuild does, so the
     * field covers the whole terrain (test_effects checks the active list) */
    uint32_t ntile = lf_sim_tiles(&prm), *flags = malloc(ntile * 4);
    for (uint32_t k = 0; k < ntile; k++)
        flags[k] = LF_TILE_WAS_ACTIVE;
    lf_sim_upload(sim, LF_B_TILE_FLAG, 0, ntile * 4, flags);
    free(flags);
    uint32_t all[4] = { 0, 0, (prm.tnx - 1) / LF_TILE, (prm.tny - 1) / LF_TILE };
    memcpy(st->tile_scan, all, sizeof all);
    uint32_t d_tiles[3] = { 0, 1, 1 }, d_scan[3] = { (ntile + LF_WG - 1) / LF_WG, 1, 1 };
    lf_sim_upload(sim, LF_B_DISPATCH, LF_DISPATCH_TILES * 12, 12, d_tiles);
    lf_sim_upload(sim, LF_B_DISPATCH, LF_DISPATCH_TILE_SCAN * 12, 12, d_scan);
    lf_pass_call refresh[LF_MAX_STEP_CALLS];
    lf_sim_run(sim, refresh, lf_sim_build_refresh(&prm, false, refresh), LF_MODE_REFRESH);
    lf_sim_download(sim, LF_B_DISPATCH, LF_DISPATCH_TILES * 12, 12, d_tiles);
    REQUIRE(d_tiles[0] == ntile);
    /* mode 1 wrote (h, l) to grad; the field used the current grid, which the
     * reference rebuilds from the same (unsorted-since) particles */
    float *hl = calloc(n, 16), *f_gpu = calloc(nt, 8), *f_ref = calloc(nt, 8);
    lf_sim_download(sim, LF_B_GRAD, 0, n * 16, hl);
    lf_sim_download(sim, LF_B_FIELD, 0, nt * 8, f_gpu);
    lf_ref_field(&ref, hl, f_ref);
    REQUIRE(max_rel_diff(f_gpu, f_ref, nt, 2, 0) < 1e-4);
    REQUIRE(max_rel_diff(f_gpu, f_ref, nt, 2, 1) < 1e-5);
    double covered = 0;
    for (size_t i = 0; i < nt; i++)
        covered += f_ref[2 * i] > 0;
    REQUIRE(covered > 100); /* the comparison saw lava */

    /* rate integral of a piecewise-linear table against the trapezoid rule */
    LfVent v = { .start = 0, .stop = 3e38f, .n_points = 3, .table_t = { 0, 10, 30 }, .table_q = { 2, 4, 0 } };
    REQUIRE_FEQ(lf_ref_rate_integral(&v, 0, 30), 0.5 * (2 + 4) * 10 + 0.5 * 4 * 20, 1e-4);
    REQUIRE_FEQ(lf_ref_rate_integral(&v, 5, 15), 0.5 * (3 + 4) * 5 + 0.5 * (4 + 3) * 5, 1e-4);
    REQUIRE_FEQ(lf_ref_rate_integral(&v, 40, 50), 0, 1e-6);

    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_sim_destroy(&sim);
    lf_sim_destroy(&sim); /* twice is harmless */
    lf_context_destroy(&ctx);
    void *bufs[] = { hm.z, tg_gpu, tg_ref, in, cs_gpu, idx_gpu, idx_ref, ref.cell_start, ref.p, p_gpu, ref.aux, ref.grad,
                     ref.vel, aux_gpu, grad_gpu, vel_gpu, dT_gpu, dT_ref, z_ref, dep_ref, z_gpu, dep_gpu, hl, f_gpu, f_ref };
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
        free(bufs[i]);
    return TEST_SUMMARY();
}
