/* lf_sim's pass graph: the sort, step and refresh sequences built from the
 * pass table (src/sim/passes.def), the barriers their read and write lists
 * imply, and the recording of a list of calls into a command buffer. */
#include "sim/sim_internal.h"


/* Appends the calls of every pass of `seq` that is enabled, in table order;
 * the ITER rows as their loop (passes.h), where the first of them stands.
 * The EDIT sequence takes its rows in every scene (an edit needs the terrain
 * gradient with solidification off too). */
static int build_sequence(const SimParams *p, uint32_t seq, bool drawn, uint32_t iters, lf_pass_call *out, int n)
{
    bool looped = false;
    for (int id = 0; id < LF_PASS_COUNT; id++) {
        const lf_pass_info *pi = &lf_pass_table[id];
        if (!(pi->seq & seq) || (seq != LF_SEQ_EDIT && !lf_pass_enabled((lf_pass_id)id, p, drawn)))
            continue;
        if (pi->seq & LF_SEQ_ITER) {
            if (looped)
                continue;
            looped = true;
            uint32_t runs = pi->calls * iters;
            for (uint32_t k = 0; k < runs; k++)
                for (int it = id; it < LF_PASS_COUNT; it++)
                    if ((lf_pass_table[it].seq & LF_SEQ_ITER) && lf_pass_enabled((lf_pass_id)it, p, drawn) && n < LF_MAX_STEP_CALLS)
                        out[n++] = (lf_pass_call){ (lf_pass_id)it, k };
            continue;
        }
        for (uint32_t a = 0; a < pi->calls && n < LF_MAX_STEP_CALLS; a++)
            out[n++] = (lf_pass_call){ (lf_pass_id)id, a };
    }
    return n;
}

/* A step is the sort and then the step's passes, each where its effect is on
 * (src/sim/passes.def): a disabled effect is not in the list, so it costs no
 * dispatch. */
int lf_sim_build_step_iters(const SimParams *p, uint32_t iters, lf_pass_call *out)
{
    return build_sequence(p, LF_SEQ_STEP, false, iters, out, build_sequence(p, LF_SEQ_SORT, false, iters, out, 0));
}

int lf_sim_build_step(const SimParams *p, lf_pass_call *out)
{
    return lf_sim_build_step_iters(p, p->imp_max_iter, out);
}

int lf_sim_build_sort(const SimParams *p, lf_pass_call *out)
{
    return build_sequence(p, LF_SEQ_SORT, false, p->imp_max_iter, out, 0);
}

/* The output refresh (mode LF_MODE_REFRESH, after the sort): thickness into
 * scratch, active tiles, the field; and the surface image once drawn. It
 * leaves the trajectory untouched. */
int lf_sim_build_refresh(const SimParams *p, bool drawn, lf_pass_call *out)
{
    return build_sequence(p, LF_SEQ_REFRESH, drawn, p->imp_max_iter, out, 0);
}

/* A terrain edit (src/sim/edit.c): its plan, its texels and the terrain
 * gradient on the corners they changed. */
int lf_sim_build_edit(const SimParams *p, lf_pass_call *out)
{
    return build_sequence(p, LF_SEQ_EDIT, false, p->imp_max_iter, out, 0);
}

uint32_t lf_sim_tiles(const SimParams *p)
{
    return ((p->tnx + LF_TILE - 1) / LF_TILE) * ((p->tny + LF_TILE - 1) / LF_TILE);
}

void lf_sim_record_refresh(lf_sim *sim, VkCommandBuffer cmd)
{
    lf_pass_call calls[LF_MAX_STEP_CALLS];
    bool drawn = sim->surface.image != VK_NULL_HANDLE;
    int n = lf_sim_build_sort(&sim->params, calls);
    n = lf_sim_build_refresh(&sim->params, drawn, calls + n) + n;
    /* Once the scene is drawn, every refresh also updates the surface image
     * on the same tiles (set 1): the list clears a tile only once. */
    if (drawn)
        sim->ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, sim->layout, 1, 1, &sim->surface_set, 0, NULL);
    lf_sim_record(sim, cmd, sim->parity, calls, n, LF_MODE_REFRESH);
    sim->parity ^= 1; /* the sort wrote the particles, sorted, to the other buffer */
    sim->surface_fresh = drawn;
    sim->field_fresh = true;
    sim->refreshed = false;
}

/* The barrier before a dispatch, from the table's read and write lists:
 * none where the dispatch touches nothing that an unbarriered earlier one
 * wrote (and writes nothing one read); else compute to compute, plus the
 * indirect-argument read where an earlier pass wrote the dispatch sizes. A
 * list ends with the full lf_cmd_barrier, since anything may follow it. */
typedef struct barrier_state {
    uint32_t written, read; /* LF_RW bits since the last barrier */
} barrier_state;

static void barrier_before(const lf_context *ctx, VkCommandBuffer cmd, barrier_state *b, const lf_pass_info *pi, bool narrow)
{
    uint32_t reads = pi->reads | (pi->dispatch != LF_DISPATCH_DIRECT_ONE ? LF_RW(DISPATCH) : 0u);
    if (!narrow) {
        if (b->written | b->read)
            lf_cmd_barrier(ctx, cmd);
    } else if (((reads | pi->writes) & b->written) || (pi->writes & b->read)) {
        bool indirect = (b->written & LF_RW(DISPATCH)) != 0;
        lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                              VK_ACCESS_SHADER_WRITE_BIT,
                              VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | (indirect ? VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT : 0),
                              VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                                  (indirect ? VK_ACCESS_INDIRECT_COMMAND_READ_BIT : 0));
    } else {
        b->written |= pi->writes;
        b->read |= reads;
        return;
    }
    b->written = pi->writes;
    b->read = reads;
}

/* query0 >= 0: a timestamp before the first call and after each one. */
void lf_sim_record_timed(lf_sim *sim, VkCommandBuffer cmd, int s, const lf_pass_call *calls, int n, uint32_t mode, int query0)
{
    sim->ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, sim->layout, 0, 1, &sim->set[s], 0, NULL);
    if (query0 >= 0)
        sim->ctx->vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, sim->queries, (uint32_t)query0);
    barrier_state bs = { 0, 0 };
    for (int k = 0; k < n; k++) {
        const lf_pass_info *pi = &lf_pass_table[calls[k].id];
        if (!sim->pipe[calls[k].id])
            continue; /* a pass of a disabled effect: it has no pipeline (internal callers only) */
        barrier_before(sim->ctx, cmd, &bs, pi, sim->narrow_barriers);
        uint32_t pc[2] = { mode, calls[k].arg };
        sim->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, sim->pipe[calls[k].id]);
        sim->ctx->vk.vkCmdPushConstants(cmd, sim->layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, pc);
        if (pi->dispatch == LF_DISPATCH_DIRECT_ONE)
            sim->ctx->vk.vkCmdDispatch(cmd, 1, 1, 1);
        else
            sim->ctx->vk.vkCmdDispatchIndirect(cmd, sim->buf[LF_B_DISPATCH].buf, (VkDeviceSize)pi->dispatch * 3 * sizeof(uint32_t));
        if (query0 >= 0)
            sim->ctx->vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, sim->queries, (uint32_t)(query0 + k + 1));
    }
    lf_cmd_barrier(sim->ctx, cmd);
}

void lf_sim_record(lf_sim *sim, VkCommandBuffer cmd, int s, const lf_pass_call *calls, int n, uint32_t mode)
{
    lf_sim_record_timed(sim, cmd, s, calls, n, mode, -1);
}

void lf_sim_record_step(lf_sim *sim, VkCommandBuffer cmd, int s)
{
    lf_sim_record(sim, cmd, s, sim->step, sim->n_step, LF_MODE_STEP);
}

lf_result lf_sim_run(lf_sim *sim, const lf_pass_call *calls, int n, uint32_t mode)
{
    VkCommandBuffer cmd;
    lf_result r = lf_cmd_begin(sim->ctx, &cmd);
    if (r != LF_SUCCESS)
        return r;
    lf_sim_record(sim, cmd, sim->parity, calls, n, mode);
    return lf_cmd_submit_wait(sim->ctx, cmd);
}
