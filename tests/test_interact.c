/*
 * Lava the world can touch, as a game's frame loop drives it (lavaflow.h:
 * edits, vents, queries, the poll ring, fixed steps), two frames in flight:
 *  - 1000 recorded frames with terrain edits, vent changes and queries make
 *    no vkQueueSubmit of the library's own (counted through the context's
 *    function table);
 *  - a query equals lf_sim_read_field at the same simulated time;
 *  - each slot of the poll ring holds its own last frame's counters;
 *  - a vent switched off emits nothing more; one added emits where it is put;
 *    the ledger stays exact;
 *  - with numerics.fixed_steps, frames at 30, 60 and 144 Hz reach the same
 *    state at t = 10 s, byte for byte; without it (30 and 60 Hz) the steps
 *    differ.
 */
#include <string.h>
#include "sim/sim_internal.h"
#include "testsim.h"

static lf_context *ctx;
static VkCommandPool pool;
static PFN_vkQueueSubmit real_submit;
static uint32_t library_submits;

static VKAPI_ATTR VkResult VKAPI_CALL counting_submit(VkQueue q, uint32_t n, const VkSubmitInfo *si, VkFence f)
{
    library_submits++;
    return real_submit(q, n, si, f);
}

/* The host's two frames in flight: a command buffer and a fence each. */
typedef struct frames {
    VkCommandBuffer cmd[2];
    VkFence fence[2];
    bool pending[2];
} frames;

static void frames_init(frames *F)
{
    VkCommandBufferAllocateInfo ai = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = pool,
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 2 };
    REQUIRE(ctx->vk.vkAllocateCommandBuffers(ctx->device, &ai, F->cmd) == VK_SUCCESS);
    VkFenceCreateInfo fi = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO };
    for (int k = 0; k < 2; k++) {
        REQUIRE(ctx->vk.vkCreateFence(ctx->device, &fi, NULL, &F->fence[k]) == VK_SUCCESS);
        F->pending[k] = false;
    }
}

static void frame_wait(frames *F, int k)
{
    if (!F->pending[k])
        return;
    REQUIRE(ctx->vk.vkWaitForFences(ctx->device, 1, &F->fence[k], VK_TRUE, UINT64_MAX) == VK_SUCCESS);
    F->pending[k] = false;
}

/* Waits for slot k's last frame, then begins recording its next one. */
static VkCommandBuffer frame_begin(frames *F, int k)
{
    frame_wait(F, k);
    REQUIRE(ctx->vk.vkResetFences(ctx->device, 1, &F->fence[k]) == VK_SUCCESS);
    REQUIRE(ctx->vk.vkResetCommandBuffer(F->cmd[k], 0) == VK_SUCCESS);
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO };
    REQUIRE(ctx->vk.vkBeginCommandBuffer(F->cmd[k], &bi) == VK_SUCCESS);
    return F->cmd[k];
}

/* The host's own submission: the real function, not the counted one. */
static void frame_submit(frames *F, int k)
{
    REQUIRE(ctx->vk.vkEndCommandBuffer(F->cmd[k]) == VK_SUCCESS);
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &F->cmd[k] };
    REQUIRE(real_submit(ctx->queue, 1, &si, F->fence[k]) == VK_SUCCESS);
    F->pending[k] = true;
}

static void frames_free(frames *F)
{
    frame_wait(F, 0);
    frame_wait(F, 1);
    for (int k = 0; k < 2; k++)
        ctx->vk.vkDestroyFence(ctx->device, F->fence[k], NULL);
    ctx->vk.vkFreeCommandBuffers(ctx->device, pool, 2, F->cmd);
}

/* A 2 degree plane down to the east, 80 x 48 m, one vent at the west. */
static void scene(run *R, bool fixed)
{
    flat(R, 80, 48, 1.0);
    R->sc.numerics.max_particles = 6000;
    R->sc.vents[0].x_m = 15;
    R->sc.vents[0].y_m = 24;
    R->sc.vents[0].rate_m3s = 4;
    R->sc.effects.thermal = true;
    R->sc.numerics.fixed_dt_s = 0.05;
    R->sc.numerics.fixed_steps = fixed;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            R->hm.z[j * R->hm.nx + i] = (float)(-0.035 * i);
}

static bool start(run *R, uint32_t max_vents)
{
    R->ctx = ctx;
    R->field = malloc(sizeof(float) * R->hm.nx * R->hm.ny);
    R->p = malloc(sizeof(lf_particle) * R->sc.numerics.max_particles);
    return lf_sim_create(ctx, &(lf_sim_desc){ .scene = &R->sc, .terrain = &R->hm, .frames_in_flight = 2, .max_vents = max_vents },
                         &R->sim) == LF_SUCCESS;
}

/* emitted = live + outflow + solidified, to float rounding */
static void require_ledger(lf_sim *sim)
{
    lf_stats s;
    REQUIRE(lf_sim_read(sim, &s, NULL, 0, NULL) == LF_SUCCESS);
    REQUIRE_FEQ(s.emitted_m3, s.lava_m3 + s.outflow_m3 + s.solidified_m3, 1e-4 * s.emitted_m3 + 1e-6);
}

static void test_frame_loop(void)
{
    run R = { 0 };
    scene(&R, true);
    REQUIRE(start(&R, 3));
    lf_surface_info si;
    REQUIRE(lf_sim_surface(R.sim, &si) == LF_SUCCESS); /* the image's first use submits: before counting */
    frames F;
    frames_init(&F);
    real_submit = ctx->vk.vkQueueSubmit;
    ctx->vk.vkQueueSubmit = counting_submit;

    enum { NQ = 64 };
    double xy[2 * NQ];
    for (int q = 0; q < NQ; q++) /* cell centres along the flow's axis and across it */
        xy[2 * q] = (q < 40 ? 10 + q : 20) + 0.5, xy[2 * q + 1] = (q < 40 ? 24 : 4 + (q - 40)) + 0.5;
    int added = -1;
    double emitted_off = -1;
    const int n_frames = 1000;
    const double adv = 1.0 / 60;
    for (int f = 0; f < n_frames; f++) {
        int k = f % 2;
        VkCommandBuffer cmd = frame_begin(&F, k);
        if (f == 300) { /* a wall across the slope, downstream */
            lf_terrain_edit e = { .shape = LF_EDIT_LINE, .op = LF_EDIT_RAISE, .n_points = 2,
                                  .points_m = { { 60, 4 }, { 60, 44 } }, .width_m = 3, .height_m = 2, .falloff_m = 1 };
            REQUIRE(lf_sim_record_terrain_edit(R.sim, cmd, &e) == LF_SUCCESS);
        }
        if (f == 400) { /* the scene's vent moves north */
            lf_vent_state vs;
            REQUIRE(lf_sim_vent_state(R.sim, 0, &vs) == LF_SUCCESS);
            vs.y_m = 30;
            REQUIRE(lf_sim_record_vent(R.sim, cmd, 0, &vs) == LF_SUCCESS);
        }
        if (f == 500) { /* a second vent, to the south */
            lf_vent_state vs = { .on = true, .x_m = 15, .y_m = 10, .radius_m = 2, .rate_m3s = 3, .temperature_k = 1400 };
            REQUIRE(lf_sim_record_add_vent(R.sim, cmd, &vs, &added) == LF_SUCCESS);
            REQUIRE(added == 1);
        }
        if (f == 700) { /* the scene's vent off */
            lf_vent_state vs;
            REQUIRE(lf_sim_vent_state(R.sim, 0, &vs) == LF_SUCCESS);
            vs.on = false;
            REQUIRE(lf_sim_record_vent(R.sim, cmd, 0, &vs) == LF_SUCCESS);
        }
        REQUIRE(lf_sim_record_frame(R.sim, cmd, &(lf_frame_desc){ .advance_s = adv, .max_steps = 4, .slot = (uint32_t)k }) ==
                LF_SUCCESS);
        REQUIRE(lf_sim_record_query(R.sim, cmd, xy, NQ, (uint32_t)k) == LF_SUCCESS);
        frame_submit(&F, k);
        if (f == 702) { /* slot 0's frame 702 began after 700's vent change took effect */
            frame_wait(&F, 0);
            lf_stats s;
            REQUIRE(lf_sim_poll_slot(R.sim, 0, &s) == LF_SUCCESS);
            emitted_off = s.emitted_m3;
        }
    }
    /* both frames done: the last query (slot 1) against lf_sim_read_field now */
    frame_wait(&F, 0);
    frame_wait(&F, 1);
    printf("1000 frames with an edit, vent changes and queries: %u submits by the library\n", library_submits);
    REQUIRE(library_submits == 0);
    ctx->vk.vkQueueSubmit = real_submit;

    lf_query_result qr[NQ];
    uint32_t nq = 0;
    double tq = -1;
    REQUIRE(lf_sim_query_result(R.sim, 1, qr, NQ, &nq, &tq) == LF_SUCCESS);
    REQUIRE(nq == NQ);
    lf_stats p0, p1;
    REQUIRE(lf_sim_poll_slot(R.sim, 0, &p0) == LF_SUCCESS);
    REQUIRE(lf_sim_poll_slot(R.sim, 1, &p1) == LF_SUCCESS);
    /* each slot holds its last frame's counters: frame f ends after the whole
     * 0.05 s steps that end by (f + 1) / 60 s, floor((f + 1) / 3) of them */
    REQUIRE(p0.steps == (uint64_t)((n_frames - 1) / 3) && p1.steps == (uint64_t)(n_frames / 3));
    REQUIRE_FEQ(p1.t_s, 0.05 * (double)p1.steps, 1e-4);
    REQUIRE_FEQ(tq, n_frames * adv, 0.051); /* whole 0.05 s steps up to the frames' time */
    size_t nt = (size_t)R.hm.nx * R.hm.ny;
    float *th = malloc(nt * 4), *te = malloc(nt * 4), *tr = malloc(nt * 4);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_THICKNESS, th) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TEMPERATURE, te) == LF_SUCCESS);
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TERRAIN, tr) == LF_SUCCESS);
    REQUIRE_FEQ(lf_sim_time(R.sim), tq, 0);
    int lava = 0, diffs = 0;
    for (int q = 0; q < NQ; q++) {
        size_t c = (size_t)(xy[2 * q + 1]) * R.hm.nx + (size_t)xy[2 * q];
        bool same = qr[q].thickness_m == th[c] && qr[q].terrain_m == tr[c] && qr[q].inside == 1 &&
                    (isnan(te[c]) ? isnan(qr[q].temperature_k) : qr[q].temperature_k == te[c]) &&
                    fabsf(qr[q].surface_m - (tr[c] + th[c])) <= 1e-5f * fabsf(tr[c]) + 1e-6f;
        diffs += !same;
        lava += th[c] > 0;
    }
    printf("query of %d points against lf_sim_read_field at t = %.3f s: %d with lava, %d differ\n", NQ, tq, lava, diffs);
    REQUIRE(diffs == 0);
    REQUIRE(lava > 10 && lava < NQ);
    /* the wall: the edited terrain, 2 m up on its crest */
    size_t crest = (size_t)24 * R.hm.nx + 60;
    REQUIRE_FEQ(tr[crest], R.hm.z[crest] + 2.0, 1e-4);
    /* vents: the scene's emits nothing after it went off, the added one emitted where it was put */
    lf_stats s;
    uint32_t n = 0;
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &n) == LF_SUCCESS);
    /* mean y of vent 1's particles, and of vent 0's emitted before its move
     * (ids below 20: 4 m3/s of 1 m3 particles for the first 5 s) and after it
     * (ids from 30: after 7.5 s; the move was at 6.67 s): the plane runs east,
     * so a particle keeps about the y it was emitted at */
    double y1 = 0, y_early = 0, y_late = 0;
    int n_new = 0, n_early = 0, n_late = 0;
    for (uint32_t i = 0; i < n; i++) {
        const lf_particle *q = &R.p[i];
        if (q->vent == 1)
            y1 += q->y_m, n_new++;
        else if (q->id < 20)
            y_early += q->y_m, n_early++;
        else if (q->id >= 30)
            y_late += q->y_m, n_late++;
    }
    y1 /= n_new ? n_new : 1, y_early /= n_early ? n_early : 1, y_late /= n_late ? n_late : 1;
    printf("vent 0: mean y %.1f m before its move to y = 30, %.1f m after; vent 1 (at y = 10): %d particles, mean y %.1f m\n",
           y_early, y_late, n_new, y1);
    REQUIRE(n_new > 15 && y1 < 14);
    REQUIRE(n_early > 10 && y_early < 26.5);
    REQUIRE(n_late > 10 && y_late > 27.5);
    lf_stats end;
    REQUIRE(lf_sim_poll_slot(R.sim, 1, &end) == LF_SUCCESS);
    /* after 702 only vent 1 emits: 3 m3/s for the rest of the run */
    REQUIRE_FEQ(end.emitted_m3 - emitted_off, 3.0 * (tq - 702 * adv), 3.0 * 0.25);
    require_ledger(R.sim);
    /* one more frame into slot 0 (two steps): slot 0 gets its counters, slot 1 keeps its own */
    VkCommandBuffer extra = frame_begin(&F, 0);
    REQUIRE(lf_sim_record_frame(R.sim, extra, &(lf_frame_desc){ .advance_s = 0.1, .max_steps = 4, .slot = 0 }) == LF_SUCCESS);
    frame_submit(&F, 0);
    frame_wait(&F, 0);
    lf_stats q0, q1;
    REQUIRE(lf_sim_poll_slot(R.sim, 0, &q0) == LF_SUCCESS && lf_sim_poll_slot(R.sim, 1, &q1) == LF_SUCCESS);
    REQUIRE(q0.steps == p1.steps + 2 && q1.steps == p1.steps && q1.t_s == p1.t_s);
    /* the state with the added vent, through memory into a fresh simulation:
     * its vents as they were, and 1 s more on both gives the same particles */
    size_t size = 0;
    REQUIRE(lf_sim_save_memory(R.sim, NULL, 0, &size) == LF_SUCCESS);
    void *blob = malloc(size);
    REQUIRE(lf_sim_save_memory(R.sim, blob, size, &size) == LF_SUCCESS);
    run R2 = { 0 };
    scene(&R2, true);
    REQUIRE(start(&R2, 3));
    REQUIRE(lf_sim_load_memory(R2.sim, blob, size) == LF_SUCCESS);
    for (int v = 0; v < 2; v++) {
        lf_vent_state a, b;
        REQUIRE(lf_sim_vent_state(R.sim, v, &a) == LF_SUCCESS && lf_sim_vent_state(R2.sim, v, &b) == LF_SUCCESS);
        REQUIRE(a.on == b.on && a.x_m == b.x_m && a.y_m == b.y_m && a.rate_m3s == b.rate_m3s);
    }
    double t1 = lf_sim_time_reached(R.sim) + 1.0;
    REQUIRE(lf_sim_advance_to(R.sim, t1) == LF_SUCCESS && lf_sim_advance_to(R2.sim, t1) == LF_SUCCESS);
    uint32_t n1 = 0, n2 = 0;
    REQUIRE(lf_sim_read(R.sim, NULL, R.p, R.sc.numerics.max_particles, &n1) == LF_SUCCESS);
    REQUIRE(lf_sim_read(R2.sim, NULL, R2.p, R2.sc.numerics.max_particles, &n2) == LF_SUCCESS);
    REQUIRE(n1 == n2 && n1 > 0 && memcmp(R.p, R2.p, n1 * sizeof *R.p) == 0);
    printf("saved (%zu bytes) and loaded with an added vent: %u particles 1 s later, %s\n", size, n1,
           n1 == n2 && memcmp(R.p, R2.p, n1 * sizeof *R.p) == 0 ? "identical" : "DIFFERENT");
    free(blob);
    run_end(&R2);
    frames_free(&F);
    free(th), free(te), free(tr);
    run_end(&R);
}

/* Frames at hz to 10 s; the particles (by id) and the counters. */
static void run_rate(bool fixed, double hz, lf_stats *st, lf_particle **out, uint32_t *n)
{
    run R = { 0 };
    scene(&R, fixed);
    REQUIRE(start(&R, 0));
    frames F;
    frames_init(&F);
    int n_frames = (int)lround(10.0 * hz);
    for (int f = 0; f < n_frames; f++) {
        int k = f % 2;
        VkCommandBuffer cmd = frame_begin(&F, k);
        REQUIRE(lf_sim_record_frame(R.sim, cmd, &(lf_frame_desc){ .advance_s = 1.0 / hz, .max_steps = 8, .skip_surface = true,
                                                                   .slot = (uint32_t)k }) == LF_SUCCESS);
        frame_submit(&F, k);
    }
    frames_free(&F);
    REQUIRE(lf_sim_read(R.sim, st, R.p, R.sc.numerics.max_particles, n) == LF_SUCCESS);
    *out = malloc(sizeof **out * (*n ? *n : 1));
    memcpy(*out, R.p, sizeof **out * *n);
    run_end(&R);
}

static void test_frame_rates(void)
{
    static const double hz[3] = { 30, 60, 144 };
    lf_stats st[3];
    lf_particle *p[3];
    uint32_t n[3];
    for (int r = 0; r < 3; r++) {
        run_rate(true, hz[r], &st[r], &p[r], &n[r]);
        printf("fixed_steps, %3.0f Hz: t = %.4f s, %llu steps, %u particles\n", hz[r], st[r].t_s, (unsigned long long)st[r].steps,
               n[r]);
    }
    for (int r = 1; r < 3; r++) {
        REQUIRE(st[r].steps == st[0].steps && n[r] == n[0]);
        REQUIRE(st[r].t_s == st[0].t_s);
        REQUIRE(n[r] == n[0] && memcmp(p[r], p[0], sizeof *p[0] * n[0]) == 0);
    }
    REQUIRE(st[0].steps == 200 && n[0] > 20); /* 10 s of 0.05 s steps */
    /* the control: fixed_dt without fixed_steps cuts steps to land on each frame */
    lf_stats c30, c60;
    lf_particle *q30, *q60;
    uint32_t m30, m60;
    run_rate(false, 30, &c30, &q30, &m30);
    run_rate(false, 60, &c60, &q60, &m60);
    printf("without fixed_steps: %llu steps at 30 Hz, %llu at 60 Hz\n", (unsigned long long)c30.steps,
           (unsigned long long)c60.steps);
    REQUIRE(c30.steps != c60.steps);
    for (int r = 0; r < 3; r++)
        free(p[r]);
    free(q30), free(q60);
}

int main(void)
{
    if (lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) != LF_SUCCESS)
        return 1;
    VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                    .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, .queueFamilyIndex = ctx->queue_family };
    REQUIRE(ctx->vk.vkCreateCommandPool(ctx->device, &pci, NULL, &pool) == VK_SUCCESS);
    test_frame_loop();
    test_frame_rates();
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    ctx->vk.vkDestroyCommandPool(ctx->device, pool, NULL);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
