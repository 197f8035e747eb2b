/* lf_sim's scheduler: the pre-recorded batches of steps, the implicit
 * solve's recorded iterations that follow its needs, and the advance of one
 * or several simulations to a time in segments that stop at hazard samples. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "sim/sim_internal.h"


#define BATCH_STEPS 16 /* even, so a batch leaves the set parity unchanged */

/* The implicit solve's iterations recorded per step in the batches: twice
 * the last batch's mean and more, so that an easy solve does not pay for
 * imp_max_iter recorded (and idle) dispatches. A solve that runs out of them
 * idles the rest of its batch (step_end), the next batch records half as
 * many again, and the attempt is redone at the same dt. With auto, a batch
 * that solved nothing is followed by one with a single iteration recorded
 * (adapt_imp_budget). */
#define IMP_BUDGET_MIN 8

static uint32_t imp_budget_for(double mean, uint32_t peak, uint32_t budget, uint32_t cap)
{
    uint32_t want = ((uint32_t)(2.0 * mean) + 4 + 3) & ~3u;
    if (peak >= budget) /* a solve ran out */
        want = want > budget + budget / 2 ? want : budget + budget / 2;
    want = want < IMP_BUDGET_MIN ? IMP_BUDGET_MIN : want;
    return want > cap ? cap : want;
}

/* (Re-)records both batches with the step cut to sim->imp_budget iterations. */
lf_result lf_sim_record_batch_steps(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    lf_result res = LF_SUCCESS;
    sim->n_bstep = lf_sim_build_step_iters(&sim->params, sim->imp_budget, sim->bstep);
    uint32_t nq = sim->batch_steps * (uint32_t)(sim->n_bstep + 1);
    for (int s = 0; s < 2; s++) {
        VK_CHECK(ctx, ctx->vk.vkResetCommandBuffer(sim->batch[s], 0));
        VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO };
        VK_CHECK(ctx, ctx->vk.vkBeginCommandBuffer(sim->batch[s], &bi));
        if (sim->profile)
            ctx->vk.vkCmdResetQueryPool(sim->batch[s], sim->queries, 0, nq);
        for (uint32_t k = 0; k < sim->batch_steps; k++)
            lf_sim_record_timed(sim, sim->batch[s], (s + (int)k) & 1, sim->bstep, sim->n_bstep, LF_MODE_STEP,
                         sim->profile ? (int)(k * (uint32_t)(sim->n_bstep + 1)) : -1);
        VK_CHECK(ctx, ctx->vk.vkEndCommandBuffer(sim->batch[s]));
    }
fail:
    return res;
}

lf_result lf_sim_record_batches(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    lf_result res = LF_SUCCESS;
    VkCommandBufferAllocateInfo ai = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = ctx->pool,
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 2 };
    VK_CHECK(ctx, ctx->vk.vkAllocateCommandBuffers(ctx->device, &ai, sim->batch));
    sim->batch_steps = BATCH_STEPS;
    if (sim->profile) { /* room for the longest step: imp_max_iter iterations */
        VkQueryPoolCreateInfo qi = { .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO, .queryType = VK_QUERY_TYPE_TIMESTAMP,
                                     .queryCount = sim->batch_steps * (uint32_t)(sim->n_step + 1) };
        VK_CHECK(ctx, ctx->vk.vkCreateQueryPool(ctx->device, &qi, ctx->alloc, &sim->queries));
    }
    sim->imp_budget = sim->params.imp_max_iter < IMP_BUDGET_MIN ? sim->params.imp_max_iter : IMP_BUDGET_MIN;
    res = lf_sim_record_batch_steps(sim);
fail:
    return res;
}

/* After a batch: the recorded iterations follow the solves' needs, growing at
 * once, shrinking only to half or less (so the batches are not re-recorded
 * every time). */
static lf_result adapt_imp_budget(lf_sim *sim, SimState *st, uint32_t solves, uint32_t iters)
{
    if (sim->params.integrator != LF_INT_IMPLICIT)
        return LF_SUCCESS;
    double mean = solves ? (double)iters / solves : 0.0;
    uint32_t want = imp_budget_for(mean, st->imp_short ? sim->imp_budget : st->imp_peak, sim->imp_budget,
                                   sim->params.imp_max_iter);
    /* auto, a batch of explicit steps only: one iteration recorded, so the
     * skipped solve costs few (empty) dispatches; a step that then goes
     * implicit runs out, and is redone with the budget above */
    if (sim->params.auto_ratio > 0 && solves == 0)
        want = 1;
    st->imp_peak = 0;
    st->imp_short = 0;
    if (want > sim->imp_budget || 2 * want <= sim->imp_budget) {
        sim->imp_budget = want;
        return lf_sim_record_batch_steps(sim);
    }
    return LF_SUCCESS;
}

/* Adds the first `active` steps of the last batch (the rest were idle). */
static void accumulate_profile(lf_sim *sim, uint32_t active)
{
    uint32_t per = (uint32_t)sim->n_bstep + 1, nq = sim->batch_steps * per;
    uint64_t ts[BATCH_STEPS * (LF_MAX_STEP_CALLS + 1)];
    if (active == 0 || nq > LF_ARRAY_LEN(ts) ||
        sim->ctx->vk.vkGetQueryPoolResults(sim->ctx->device, sim->queries, 0, nq, sizeof ts, ts, sizeof ts[0],
                              VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT) != VK_SUCCESS)
        return;
    double period = sim->ctx->props.limits.timestampPeriod;
    for (uint32_t k = 0; k < active && k < sim->batch_steps; k++)
        for (int j = 0; j < sim->n_bstep; j++) {
            sim->prof_ns[sim->bstep[j].id] += (double)(ts[k * per + j + 1] - ts[k * per + j]) * period;
            sim->prof_calls[sim->bstep[j].id]++;
        }
}

/* One hazard sample: an output refresh without the read-back (its hazard
 * pass updates the maximum and the arrival at the clock's time). */
static lf_result hazard_sample(lf_sim *sim)
{
    VkCommandBuffer cmd;
    lf_result r = lf_cmd_begin(sim->ctx, &cmd);
    if (r)
        return r;
    lf_sim_record_refresh(sim, cmd);
    return lf_cmd_submit_wait(sim->ctx, cmd);
}

/* Scheduled scene actions: (time, kind, index), sorted by time, then kind
 * (edits before vent changes), then scene order. lf_sim_advance_to ends a segment at each action's time
 * and applies the action there (apply_action), so every headless path (the
 * CLI's run, ensembles) honours them; recorded frames apply none. */
static int action_cmp(const void *pa, const void *pb)
{
    const lf_action *a = pa, *b = pb;
    if (a->t_s != b->t_s)
        return a->t_s < b->t_s ? -1 : 1;
    if (a->kind != b->kind)
        return a->kind < b->kind ? -1 : 1;
    return a->index - b->index;
}

lf_result lf_sim_build_actions(lf_sim *sim)
{
    int n = sim->scene.n_edits + sim->scene.n_vent_changes;
    sim->n_actions = sim->next_action = 0;
    if (n == 0)
        return LF_SUCCESS;
    sim->actions = calloc((size_t)n, sizeof *sim->actions);
    if (!sim->actions)
        return LF_ERROR_OUT_OF_MEMORY;
    for (int i = 0; i < sim->scene.n_edits; i++)
        sim->actions[sim->n_actions++] = (lf_action){ sim->scene.edits[i].at_s, LF_ACTION_TERRAIN_EDIT, i };
    for (int i = 0; i < sim->scene.n_vent_changes; i++)
        sim->actions[sim->n_actions++] = (lf_action){ sim->scene.vent_changes[i].at_s, LF_ACTION_VENT_CHANGE, i };
    qsort(sim->actions, (size_t)sim->n_actions, sizeof *sim->actions, action_cmp);
    return LF_SUCCESS;
}

/* Applies one action (a submission of its own: the headless path). */
static lf_result apply_action(lf_sim *sim, const lf_action *a)
{
    switch (a->kind) {
    case LF_ACTION_TERRAIN_EDIT: {
        lf_result r = lf_sim_terrain_edit(sim, &sim->scene.edits[a->index].edit);
        if (r)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "[edit %s] at %g s: could not apply it", sim->scene.edits[a->index].name,
                   a->t_s);
        return r;
    }
    case LF_ACTION_VENT_CHANGE: {
        const lf_scene_vent_change *vc = &sim->scene.vent_changes[a->index];
        lf_vent_state s;
        lf_result r = lf_sim_vent_state(sim, (int)vc->vent, &s);
        if (!r) {
            s.on = vc->on;
            s.x_m = vc->x_m >= 0 ? vc->x_m : s.x_m;
            s.y_m = vc->y_m >= 0 ? vc->y_m : s.y_m;
            s.radius_m = vc->radius_m >= 0 ? vc->radius_m : s.radius_m;
            s.rate_m3s = vc->rate_m3s >= 0 ? vc->rate_m3s : s.rate_m3s;
            s.temperature_k = vc->temperature_k >= 0 ? vc->temperature_k : s.temperature_k;
            r = lf_sim_vent_change(sim, (int)vc->vent, &s);
        }
        if (r)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "[vent_change %s] at %g s: could not apply it", vc->name, a->t_s);
        return r;
    }
    }
    return LF_ERROR_INVALID_ARGUMENT;
}

/* One simulation's advance to t_s: segments that end at each hazard sample
 * time and each scheduled action's time on the way (a sample, the actions
 * there) and at t_s, each a series of batches. An action at t_s itself is
 * applied at the end of this advance. */
typedef struct advance_run {
    lf_sim *sim;
    double t_s;
    double target;         /* the current segment's end */
    bool hazard;           /* it ends in a hazard sample */
    bool action;           /* it ends at the next scheduled action's time */
    bool running;          /* its batches are under way */
    bool done;
    bool pending;          /* submitted, and the wait for it has not returned VK_SUCCESS */
    uint32_t steps_before; /* before the last batch: the step count, */
    uint32_t iters_before, retries_before; /* the implicit iterations and retries, */
    uint32_t imp_steps_before;             /* and the steps taken implicitly */
    VkFence fence;
} advance_run;

static void next_segment(advance_run *a)
{
    lf_sim *sim = a->sim;
    double every = sim->scene.hazard.interval_s, tk = (double)sim->hazard_k * every;
    a->hazard = sim->params.hazard && every > 0 && tk <= a->t_s;
    a->target = a->hazard ? tk : a->t_s;
    a->action = false;
    if (sim->next_action < sim->n_actions) {
        double ta = sim->actions[sim->next_action].t_s;
        if (ta <= a->target) {
            a->hazard = a->hazard && tk <= ta;
            a->target = ta;
            a->action = true;
        }
    }
}

/* The end of a segment: its hazard sample and the next segment, or done. */
static lf_result end_segment(advance_run *a)
{
    a->running = false;
    if (!a->hazard && !a->action) {
        a->done = true;
        if (a->t_s > a->sim->t_reached)
            a->sim->t_reached = a->t_s;
        return LF_SUCCESS;
    }
    lf_sim *sim = a->sim;
    lf_result r = LF_SUCCESS;
    if (a->hazard) {
        r = hazard_sample(sim);
        sim->hazard_k++;
    }
    while (!r && a->action && sim->next_action < sim->n_actions && sim->actions[sim->next_action].t_s <= a->target)
        r = apply_action(sim, &sim->actions[sim->next_action++]);
    next_segment(a);
    return r;
}

/* The state after a batch: the segment goes on, ends, or failed. */
static lf_result after_batch(advance_run *a)
{
    lf_sim *sim = a->sim;
    lf_context *ctx = sim->ctx;
    SimState *st = sim->buf[LF_B_STATE].map;
    if (sim->profile)
        accumulate_profile(sim, st->steps - a->steps_before);
    st->imp_budget = sim->params.imp_max_iter; /* what lf_sim_record_step records */
    /* solves: the steps taken implicitly (auto's explicit ones solve
     * nothing), the attempts refused and one that ran out of the recorded
     * iterations (the batch then idled: it goes on) */
    bool ran_out = st->imp_short != 0;
    lf_result r = adapt_imp_budget(sim, st, st->imp_steps - a->imp_steps_before + st->imp_retries - a->retries_before + ran_out,
                                   st->imp_iters - a->iters_before);
    if (r || ran_out) {
        sim->state = *st;
        return r;
    }
    if (st->stopped) { /* [run] stop_when_still: the lava has stopped, nothing more to run */
        sim->state = *st;
        a->running = false;
        a->done = true;
        return LF_SUCCESS;
    }
    if (st->is_active == 0 || st->t >= st->t_target) {
        sim->state = *st;
        return end_segment(a);
    }
    sim->state = *st;
    if (st->steps == a->steps_before) {
        lf_log(&ctx->log, LF_LOG_ERROR, "simulation stalled at t = %g s (a batch took no step; implicit: last attempt dt %g s, "
                                        "relative residual %g, %u refused in all)",
               (double)st->t, (double)st->dt, (double)st->imp_rel, st->imp_retries);
        return LF_ERROR_VULKAN;
    }
    if (!isfinite(st->t)) {
        lf_log(&ctx->log, LF_LOG_ERROR, "simulation clock is not finite");
        return LF_ERROR_LIMIT;
    }
    return LF_SUCCESS;
}

/* Advances the n runs (simulations of one context) in lockstep: each round
 * submits one batch of every run whose segment is under way, then waits for
 * them all, so the device has the next simulation's batch while the host
 * looks at one's clock. A run's own work, and so its results, are those of
 * the run alone: each simulation has its buffers, batches and fence, and its
 * hazard samples are taken between rounds. */
static lf_result advance_runs(advance_run *a, uint32_t n)
{
    lf_context *ctx = a[0].sim->ctx;
    lf_result res = LF_SUCCESS;
    VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO };
    for (uint32_t i = 0; i < n; i++) {
        next_segment(&a[i]);
        VK_CHECK(ctx, ctx->vk.vkCreateFence(ctx->device, &fci, ctx->alloc, &a[i].fence));
    }
    for (;;) {
        uint32_t live = 0;
        for (uint32_t i = 0; i < n; i++) {
            advance_run *r = &a[i];
            while (!r->done && !r->running) {
                SimState *st = r->sim->buf[LF_B_STATE].map;
                if (r->target <= st->t) {
                    if ((res = end_segment(r)))
                        goto fail;
                    continue;
                }
                st->t_target = (float)r->target;
                st->t_target_comp = 0;
                r->sim->refreshed = false;
                r->sim->surface_fresh = false;
                r->sim->field_fresh = false;
                r->running = true;
            }
            if (!r->running)
                continue;
            lf_sim *sim = r->sim;
            SimState *st = sim->buf[LF_B_STATE].map;
            r->steps_before = st->steps, r->iters_before = st->imp_iters, r->retries_before = st->imp_retries;
            r->imp_steps_before = st->imp_steps;
            st->imp_budget = sim->imp_budget;
            VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1,
                                .pCommandBuffers = &sim->batch[sim->parity] };
            VK_CHECK(ctx, ctx->vk.vkResetFences(ctx->device, 1, &r->fence));
            VK_CHECK(ctx, ctx->vk.vkQueueSubmit(ctx->queue, 1, &si, r->fence));
            r->pending = true;
            live++;
        }
        if (!live)
            break;
        for (uint32_t i = 0; i < n; i++) {
            if (!a[i].pending)
                continue;
            VK_CHECK(ctx, ctx->vk.vkWaitForFences(ctx->device, 1, &a[i].fence, VK_TRUE, UINT64_MAX));
            a[i].pending = false;
        }
        for (uint32_t i = 0; i < n && !res; i++)
            if (a[i].running)
                res = after_batch(&a[i]);
        if (res)
            break;
    }
fail:
    /* A failed wait may leave a submission pending, and a fence must not be
     * destroyed in use: wait once more (a lost device returns at once). */
    for (uint32_t i = 0; i < n; i++) {
        if (a[i].pending)
            ctx->vk.vkWaitForFences(ctx->device, 1, &a[i].fence, VK_TRUE, UINT64_MAX);
        if (a[i].fence)
            ctx->vk.vkDestroyFence(ctx->device, a[i].fence, ctx->alloc);
    }
    return res;
}

/* With hazard outputs the clock stops at every multiple of hazard.interval_s
 * on the way, for a hazard sample there. */
lf_result lf_sim_advance_to(lf_sim *sim, double t_s)
{
    if (!sim || !(t_s >= 0) || !isfinite(t_s))
        return LF_ERROR_INVALID_ARGUMENT;
    advance_run a = { .sim = sim, .t_s = t_s };
    return advance_runs(&a, 1);
}

lf_result lf_sim_advance_many(lf_sim *const *sims, uint32_t n, const double *t_s)
{
    if (!sims || !t_s || n == 0)
        return LF_ERROR_INVALID_ARGUMENT;
    for (uint32_t i = 0; i < n; i++) {
        if (!sims[i] || sims[i]->ctx != sims[0]->ctx || !(t_s[i] >= 0) || !isfinite(t_s[i]))
            return LF_ERROR_INVALID_ARGUMENT;
        for (uint32_t j = 0; j < i; j++)
            if (sims[j] == sims[i])
                return LF_ERROR_INVALID_ARGUMENT;
    }
    advance_run *a = calloc(n, sizeof *a);
    if (!a)
        return LF_ERROR_OUT_OF_MEMORY;
    for (uint32_t i = 0; i < n; i++)
        a[i] = (advance_run){ .sim = sims[i], .t_s = t_s[i] };
    lf_result r = advance_runs(a, n);
    free(a);
    return r;
}

double lf_sim_time(const lf_sim *sim)
{
    return sim ? sim->state.t : 0.0;
}

double lf_sim_time_reached(const lf_sim *sim)
{
    return sim ? sim->t_reached : 0.0;
}
