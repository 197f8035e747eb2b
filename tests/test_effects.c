/* The pass graph follows the scene's effects: for isothermal,
 * thermal and thermal + solidify scenes the step's pass list, the dispatch
 * counts and the pipelines are exactly the expected ones, and a disabled
 * effect allocates no memory (its binding aliases another buffer). The
 * active tiles of an output refresh are exactly the tiles within one kernel
 * radius of a particle, and the neighbour grid spans the lava, not the terrain. */
#include <string.h>
#include "sim/sim_internal.h"
#include "testsim.h"

static const char *const core[] = { "step_begin", "grid_key", "scan_reduce", "scan_top", "scan_down", "grid_scatter",
                                    "grid_cell_sort", "grid_reorder", "thickness", "gradient", "velocity", "step_end" };

static void check_effects(lf_context *ctx, bool thermal, bool solidify)
{
    run R;
    flat(&R, 60, 60, 1.0);
    R.sc.numerics.integrator = LF_INTEGRATOR_EXPLICIT; /* the core step; the implicit one's passes: check_implicit */
    R.sc.effects.thermal = thermal;
    R.sc.effects.solidify = solidify;
    R.sc.vents[0].rate_m3s = 1;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    REQUIRE(lf_sim_advance_to(R.sim, 20) == LF_SUCCESS);
    lf_stats s;
    uint32_t np;
    REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, &np) == LF_SUCCESS);
    REQUIRE(s.steps > 0);

    /* the expected list, in order */
    const char *want[24];
    int n = 0;
    for (size_t i = 0; i < sizeof core / sizeof core[0]; i++)
        want[n++] = core[i];
    if (thermal)
        want[n++] = "heat";
    if (solidify) {
        want[n++] = "solidify_plan";
        want[n++] = "deposit";
        want[n++] = "terrain_gradient";
    }
    want[n++] = "advect";
    want[n++] = "emit";
    lf_pass_report p[32];
    uint32_t got = lf_sim_passes(R.sim, p, 32);
    REQUIRE(got == (uint32_t)n);
    for (int i = 0; i < n && i < (int)got; i++) {
        REQUIRE(!strcmp(p[i].name, want[i]));
        uint32_t per = !strcmp(want[i], "thickness") ? 2 : 1;
        REQUIRE(p[i].per_step == per);
        REQUIRE(p[i].dispatches == per * s.steps);
    }
    /* pipelines: the step's passes plus tile_mark, tile_list, field_cover,
     * footprint, footprint_sum, footprint_smooth and field (outputs);
     * terrain_gradient (creation) and nothing else: no surface or frame_begin
     * until the scene is drawn */
    int pipes = 0;
    for (int i = 0; i < LF_PASS_COUNT; i++)
        pipes += R.sim->pipe[i] != VK_NULL_HANDLE;
    REQUIRE(pipes == n + 7 + !solidify);
    REQUIRE(!R.sim->pipe[LF_PASS_SURFACE] && !R.sim->pipe[LF_PASS_FRAME_BEGIN] && !R.sim->surface.image);
    REQUIRE((R.sim->pipe[LF_PASS_HEAT] != VK_NULL_HANDLE) == thermal);
    REQUIRE((R.sim->pipe[LF_PASS_DEPOSIT] != VK_NULL_HANDLE) == solidify);
    /* memory: the deposit grid exists only with solidify, and nothing of the
     * renderer before the scene is drawn */
    lf_buffer_report b[32];
    uint32_t nb = lf_sim_buffers(R.sim, b, 32);
    bool found = false, surface = false;
    for (uint32_t i = 0; i < nb && i < 32; i++) {
        if (!strcmp(b[i].name, "deposit")) {
            found = true;
            REQUIRE(b[i].bytes == 60u * 60u * 4u);
        }
        surface |= !strcmp(b[i].name, "surface_image");
    }
    REQUIRE(found == solidify && !surface);
    for (uint32_t i = 0; i < nb && i < 32; i++) /* the implicit solve's buffers only with it, the hazard fields likewise */
        REQUIRE(strncmp(b[i].name, "implicit", 8) != 0 && strcmp(b[i].name, "hazard") != 0);
    REQUIRE(!R.sim->pipe[LF_PASS_HAZARD]);
    printf("thermal %s, solidify %s: %d passes, %d pipelines, %llu steps\n", thermal ? "on" : "off", solidify ? "on" : "off", n,
           pipes, (unsigned long long)s.steps);
    run_end(&R);
}

/* The implicit integrator (local, green: the same passes): the core step
 * with the solve between velocity and step_end, its iteration passes
 * recorded implicit_max_iterations times (one dispatch each), and its
 * buffers. */
static void check_implicit(lf_context *ctx, lf_velocity_model model)
{
    bool green = model == LF_VELOCITY_GREEN;
    run R;
    flat(&R, 60, 60, 1.0);
    R.sc.vents[0].rate_m3s = 1;
    R.sc.numerics.integrator = LF_INTEGRATOR_IMPLICIT;
    R.sc.numerics.implicit_max_iterations = 7;
    REQUIRE(run_start(&R, ctx, model));
    REQUIRE(lf_sim_advance_to(R.sim, 20) == LF_SUCCESS);
    lf_stats s;
    REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, NULL) == LF_SUCCESS);
    REQUIRE(s.steps > 0 && s.implicit_iterations > 0);
    const char *want[24];
    int n = 0;
    static const char *const head[] = { "step_begin", "grid_key", "scan_reduce", "scan_top", "scan_down", "grid_scatter",
                                        "grid_cell_sort", "grid_reorder", "thickness", "gradient", "velocity", "imp_begin",
                                        "imp_setup", "imp_norm" };
    for (size_t i = 0; i < sizeof head / sizeof head[0]; i++)
        want[n++] = head[i];
    want[n++] = "imp_iter";
    want[n++] = "imp_scalar";
    want[n++] = "imp_final";
    want[n++] = "step_end";
    want[n++] = "advect";
    want[n++] = "emit";
    lf_pass_report p[32];
    uint32_t got = lf_sim_passes(R.sim, p, 32);
    REQUIRE(got == (uint32_t)n);
    for (int i = 0; i < n && i < (int)got; i++) {
        REQUIRE(!strcmp(p[i].name, want[i]));
        uint32_t per = !strcmp(want[i], "thickness")                                                            ? 2
                       : !strcmp(want[i], "imp_iter") || !strcmp(want[i], "imp_scalar") ? 7
                                                                                         : 1;
        REQUIRE(p[i].per_step == per);
    }
    lf_buffer_report b[32];
    uint32_t nb = lf_sim_buffers(R.sim, b, 32), imp = 0;
    for (uint32_t i = 0; i < nb && i < 32; i++)
        imp += !strncmp(b[i].name, "implicit", 8);
    REQUIRE(imp == 7); /* x_p, u_q, z_w, m, precond, partials, undo */
    printf("implicit %s: %d passes, %llu steps, %llu iterations, %u retries\n", green ? "green" : "local", n, (unsigned long long)s.steps,
           (unsigned long long)s.implicit_iterations, s.implicit_retries);
    run_end(&R);
}

/* Hazard outputs: the same step, the hazard pass's pipeline for the
 * refresh, its buffer (two floats per texel), and the fields read back
 * consistent with each other; without them a hazard field is refused. */
static void check_hazard(lf_context *ctx)
{
    run R;
    flat(&R, 60, 60, 1.0);
    R.sc.numerics.integrator = LF_INTEGRATOR_EXPLICIT; /* the core step's passes */
    R.sc.vents[0].rate_m3s = 1;
    R.sc.hazard.outputs = true;
    R.sc.hazard.interval_s = 4;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    REQUIRE(lf_sim_advance_to(R.sim, 20) == LF_SUCCESS);
    lf_pass_report p[32];
    uint32_t got = lf_sim_passes(R.sim, p, 32);
    REQUIRE(got == sizeof core / sizeof core[0] + 2); /* the core, advect and emit */
    REQUIRE(R.sim->pipe[LF_PASS_HAZARD] != VK_NULL_HANDLE);
    lf_buffer_report b[32];
    uint32_t nb = lf_sim_buffers(R.sim, b, 32);
    bool found = false;
    for (uint32_t i = 0; i < nb && i < 32; i++)
        if (!strcmp(b[i].name, "hazard")) {
            found = true;
            REQUIRE(b[i].bytes == 60u * 60u * 8u);
        }
    REQUIRE(found);
    float *a = calloc(3600, sizeof *a), *h = calloc(3600, sizeof *h), *in = calloc(3600, sizeof *in);
    REQUIRE(a && h && in);
    if (a && h && in) {
        REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_ARRIVAL, a) == LF_SUCCESS);
        REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_MAX_THICKNESS, h) == LF_SUCCESS);
        REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_INUNDATED, in) == LF_SUCCESS);
        int covered = 0, bad = 0;
        for (int k = 0; k < 3600; k++) {
            bool arrived = !isnan(a[k]);
            covered += arrived;
            /* arrived: inundated, thicker than the threshold once, at a sample time */
            bad += arrived != (in[k] == 1.0f) || arrived != (h[k] > R.sc.hazard.threshold_m) ||
                   (arrived && (a[k] < 0 || a[k] > 20 || fmodf(a[k], 4.0f) != 0));
        }
        REQUIRE(covered > 0 && bad == 0);
        printf("hazard: %d cells inundated by t = 20 s\n", covered);
    }
    free(a);
    free(h);
    free(in);
    run_end(&R);
    flat(&R, 60, 60, 1.0);
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    float one[3600];
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_ARRIVAL, one) == LF_ERROR_INVALID_ARGUMENT);
    run_end(&R);
}

/* Emitters: a scene with only a t = 0 release (emitted at creation) steps
 * without the emit pass. */
static void check_release_only(lf_context *ctx)
{
    run R;
    flat(&R, 40, 40, 1.0);
    R.sc.numerics.integrator = LF_INTEGRATOR_EXPLICIT; /* the core step's passes */
    R.sc.vents[0].volume_m3 = 30;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    REQUIRE(lf_sim_advance_to(R.sim, 5) == LF_SUCCESS);
    lf_pass_report p[32];
    uint32_t n = lf_sim_passes(R.sim, p, 32), emit = 0;
    for (uint32_t i = 0; i < n && i < 32; i++)
        emit += !strcmp(p[i].name, "emit");
    lf_stats s;
    REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, NULL) == LF_SUCCESS);
    printf("release only: %u passes, emit %s; %u particles, %.1f m3\n", n, emit ? "present" : "absent", s.particles, s.lava_m3);
    REQUIRE(emit == 0 && n == 13 && s.particles > 0);
    REQUIRE_FEQ(s.lava_m3, 30, 1e-3);
    run_end(&R);
}

static int tile_of(const SimParams *p, int tx, int ty) { return ty * (int)((p->tnx + LF_TILE - 1) / LF_TILE) + tx; }

/* Two flows 100 m apart on a 200 x 64 m plane: after two refreshes of the
 * same state, the active-tile list is exactly the set of tiles holding a
 * texel centre within a kernel radius of some particle (texel_range), which
 * leaves the gap between the flows out. */
static void check_tiles(lf_context *ctx)
{
    run R;
    flat(&R, 200, 64, 1.0);
    R.sc.n_vents = 2;
    R.sc.vents[0].x_m = 40;
    R.sc.vents[0].rate_m3s = 1;
    R.sc.vents[1] = R.sc.vents[0];
    R.sc.vents[1].x_m = 150;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    REQUIRE(lf_sim_advance_to(R.sim, 30) == LF_SUCCESS);
    uint32_t np = 0;
    REQUIRE(lf_sim_read(R.sim, NULL, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    R.sim->refreshed = false; /* refresh again: the same particles, so "was active" = active */
    REQUIRE(lf_sim_read(R.sim, NULL, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    const SimParams *p = &R.sim->params;
    uint32_t nt = lf_sim_tiles(p);
    char *want = calloc(nt, 1), *got = calloc(nt, 1);
    for (uint32_t i = 0; i < np; i++) {
        double x = R.p[i].x_m, y = R.p[i].y_m, l = R.p[i].kernel_m, c = p->tcell;
        int x0 = (int)fmax(floor((x - l) / c - 0.5), 0), x1 = (int)fmin(floor((x + l) / c - 0.5) + 1, p->tnx - 1);
        int y0 = (int)fmax(floor((y - l) / c - 0.5), 0), y1 = (int)fmin(floor((y + l) / c - 0.5) + 1, p->tny - 1);
        for (int ty = y0 / LF_TILE; ty <= y1 / LF_TILE; ty++)
            for (int tx = x0 / LF_TILE; tx <= x1 / LF_TILE; tx++)
                want[tile_of(p, tx, ty)] = 1;
    }
    uint32_t disp[3], n_list = 0, *list = malloc(nt * 4);
    REQUIRE(lf_sim_download(R.sim, LF_B_DISPATCH, LF_DISPATCH_TILES * 12, 12, disp) == LF_SUCCESS);
    REQUIRE(lf_sim_download(R.sim, LF_B_TILE_LIST, 0, nt * 4, list) == LF_SUCCESS);
    n_list = disp[0];
    bool in_range = n_list <= nt;
    REQUIRE(in_range);
    for (uint32_t k = 0; in_range && k < n_list; k++) {
        REQUIRE(list[k] < nt && !got[list[k]]); /* each tile once */
        if (list[k] < nt)
            got[list[k]] = 1;
    }
    uint32_t n_want = 0, differ = 0, gap = 0;
    for (uint32_t t = 0; t < nt; t++) {
        n_want += want[t];
        differ += want[t] != got[t];
    }
    for (int ty = 0; ty < (int)((p->tny + LF_TILE - 1) / LF_TILE); ty++) /* x = 88..104 m: between the flows */
        gap += got[tile_of(p, 11, ty)] + got[tile_of(p, 12, ty)];
    printf("active tiles: %u listed, %u expected, %u differ, %u of %u terrain tiles; %u in the gap\n", n_list, n_want, differ,
           n_list, nt, gap);
    REQUIRE(n_want > 0 && differ == 0 && gap == 0 && n_list < nt / 2);
    /* the neighbour grid of the last refresh spans the two flows' box, not the terrain */
    SimState st;
    REQUIRE(lf_sim_download(R.sim, LF_B_STATE, 0, sizeof st, &st) == LF_SUCCESS);
    REQUIRE(st.lv_x0[0] > 0 && st.lv_x0[0] + st.lv_gnx[0] * st.lv_cell[0] < p->width);
    printf("neighbour grid: %u levels, the finest %ux%u cells of %.2f m from x = %.1f m (terrain %.0f m)\n", st.nlevels,
           st.lv_gnx[0], st.lv_gny[0], st.lv_cell[0], st.lv_x0[0], p->width);
    free(want), free(got), free(list);
    run_end(&R);
}

int main(void)
{
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    check_effects(ctx, false, false);
    check_effects(ctx, true, false);
    check_effects(ctx, true, true);
    check_implicit(ctx, LF_VELOCITY_LOCAL);
    check_implicit(ctx, LF_VELOCITY_GREEN);
    check_hazard(ctx);
    check_tiles(ctx);
    check_release_only(ctx);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
