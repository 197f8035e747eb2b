/* The drop-in path (lavaflow.h, "drop-in"): lavaflow records its compute
 * work into a host's command buffer and exposes the surface image. Nothing
 * here waits on the device except the first-use set-up of the image. */
#include <string.h>
#include "sim/sim_internal.h"
#include "sim/sim_view.h"

#define FRAME_STEPS_DEFAULT 16

/* Creates the surface image, its descriptor set and the pipelines only a
 * drawn scene needs, the LF_ON_DRAWN rows of src/sim/passes.def (the
 * "rendering" effect costs nothing until used). */
static lf_result ensure_surface(lf_sim *sim)
{
    if (sim->surface.image)
        return LF_SUCCESS;
    lf_context *ctx = sim->ctx;
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    lf_result res = lf_image_create(ctx, sim->params.tnx, sim->params.tny, VK_FORMAT_R32G32B32A32_SFLOAT, usage,
                                    VK_IMAGE_LAYOUT_GENERAL, &sim->surface);
    if (res)
        return res;
    if ((res = lf_image_create(ctx, sim->params.tnx, sim->params.tny, VK_FORMAT_R32G32B32A32_SFLOAT, usage, VK_IMAGE_LAYOUT_GENERAL,
                               &sim->flow)))
        goto fail;
    for (int i = 0; i < LF_PASS_COUNT; i++)
        if (lf_pass_table[i].enable == LF_ON_DRAWN && (res = lf_sim_create_pipeline(sim, (lf_pass_id)i)))
            goto fail;
    VkDescriptorSetAllocateInfo dai = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, .descriptorPool = sim->dpool,
                                        .descriptorSetCount = 1, .pSetLayouts = &sim->surface_dsl };
    VK_CHECK(ctx, ctx->vk.vkAllocateDescriptorSets(ctx->device, &dai, &sim->surface_set));
    VkDescriptorImageInfo ii[2] = { { .imageView = sim->surface.view, .imageLayout = VK_IMAGE_LAYOUT_GENERAL },
                                    { .imageView = sim->flow.view, .imageLayout = VK_IMAGE_LAYOUT_GENERAL } };
    VkWriteDescriptorSet w[2];
    for (uint32_t i = 0; i < 2; i++)
        w[i] = (VkWriteDescriptorSet){ .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = sim->surface_set, .dstBinding = i,
                                       .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &ii[i] };
    ctx->vk.vkUpdateDescriptorSets(ctx->device, 2, w, 0, NULL);
    /* The image starts undefined: the first rebuild writes it all. */
    if ((res = lf_sim_surface_reset(sim)))
        goto fail;
    return LF_SUCCESS;
fail:
    lf_image_destroy(ctx, &sim->flow);
    lf_image_destroy(ctx, &sim->surface);
    return res;
}

/* Lists every tile once (as "was active"), so that the next rebuild writes
 * the whole image; later ones touch the lava's tiles. */
lf_result lf_sim_surface_reset(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    VkCommandBuffer cmd;
    lf_result res = lf_cmd_begin(ctx, &cmd);
    if (res)
        return res;
    ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_TILE_FLAG].buf, 0, VK_WHOLE_SIZE, LF_TILE_WAS_ACTIVE);
    uint32_t all[4] = { 0, 0, (sim->params.tnx - 1) / LF_TILE, (sim->params.tny - 1) / LF_TILE };
    ctx->vk.vkCmdUpdateBuffer(cmd, sim->buf[LF_B_STATE].buf, offsetof(SimState, tile_region), sizeof all, all);
    return lf_cmd_submit_wait(ctx, cmd);
}

/* After a recorded frame or query: the counters into the ring's slot, for
 * lf_sim_poll_slot once the host's fence has signalled. */
static void copy_state(lf_sim *sim, VkCommandBuffer cmd, uint32_t slot)
{
    VkBufferCopy c = { 0, slot * LF_QUERY_SLOT_BYTES + LF_QUERY_STATE_AT * 4, sizeof(SimState) };
    sim->ctx->vk.vkCmdCopyBuffer(cmd, sim->buf[LF_B_STATE].buf, sim->buf[LF_B_QUERY].buf, 1, &c);
    lf_cmd_memory_barrier(sim->ctx, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                          VK_ACCESS_HOST_READ_BIT);
}

/* Before lavaflow's first dispatch in a host command buffer: the host's
 * earlier work (any stage) is done with our buffers and the image. */
static void barrier_in(const lf_context *ctx, VkCommandBuffer cmd)
{
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT |
                              VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

/* Rebuilds the surface unless nothing has stepped since it was last
 * recorded (a renderer after lf_sim_record_frame, a paused viewer), then the
 * barrier towards the host's reads. */
static void record_surface(lf_sim *sim, VkCommandBuffer cmd)
{
    if (!sim->surface_fresh)
        lf_sim_record_refresh(sim, cmd);
    /* the image, the sorted particles and the draw arguments, for the host's draws */
    lf_cmd_memory_barrier(sim->ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                          VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT |
                              VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
}

lf_result lf_sim_surface(lf_sim *sim, lf_surface_info *out)
{
    if (out)
        memset(out, 0, sizeof *out);
    if (!sim || !out)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result r = ensure_surface(sim);
    if (r)
        return r;
    *out = (lf_surface_info){
        .image = (uint64_t)(uintptr_t)sim->surface.image,
        .view = (uint64_t)(uintptr_t)sim->surface.view,
        .format = VK_FORMAT_R32G32B32A32_SFLOAT,
        .layout = VK_IMAGE_LAYOUT_GENERAL,
        .width = sim->params.tnx,
        .height = sim->params.tny,
        .cell_m = sim->terrain.cell_m,
        .flow_image = (uint64_t)(uintptr_t)sim->flow.image,
        .flow_view = (uint64_t)(uintptr_t)sim->flow.view,
    };
    return LF_SUCCESS;
}

lf_result lf_sim_record_surface(lf_sim *sim, void *cmd)
{
    if (!sim || !cmd)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result r = ensure_surface(sim);
    if (r)
        return r;
    barrier_in(sim->ctx, (VkCommandBuffer)cmd);
    record_surface(sim, (VkCommandBuffer)cmd);
    return LF_SUCCESS;
}

lf_context *lf_sim_context(const lf_sim *sim) { return sim->ctx; }
const lf_heightmap *lf_sim_terrain(const lf_sim *sim) { return &sim->terrain; }

lf_result lf_sim_view_get(lf_sim *sim, lf_sim_view *out)
{
    memset(out, 0, sizeof *out);
    lf_result r = ensure_surface(sim);
    if (r)
        return r;
    *out = (lf_sim_view){
        .ctx = sim->ctx,
        .terrain = &sim->terrain,
        .nx = sim->params.tnx,
        .ny = sim->params.tny,
        .surface = sim->surface.view,
        .flow = sim->flow.view,
        .state = sim->buf[LF_B_STATE].buf,
        .tile_list = sim->buf[LF_B_TILE_LIST].buf,
        .tile_dispatch = sim->buf[LF_B_DISPATCH].buf,
        .tile_dispatch_offset = (VkDeviceSize)LF_DISPATCH_TILES * 3 * sizeof(uint32_t),
        .particles = { lf_sim_binding_buffer(sim, LF_B_P_IN, 0)->buf, lf_sim_binding_buffer(sim, LF_B_P_IN, 1)->buf },
        .draw = sim->buf[LF_B_STATE].buf,
        .draw_offset = offsetof(SimState, draw),
        .thermal = sim->scene.effects.thermal,
        .solidus_k = (float)sim->scene.thermal.solidus_k,
        .ambient_k = (float)sim->scene.thermal.ambient_k,
    };
    return LF_SUCCESS;
}

lf_result lf_sim_view_record(lf_sim *sim, VkCommandBuffer cmd, uint32_t *current)
{
    lf_result r = lf_sim_record_surface(sim, cmd);
    /* the set the next step would read from holds the refreshed particles in P_IN */
    *current = (uint32_t)(sim->parity & 1);
    return r;
}

lf_result lf_sim_record_frame(lf_sim *sim, void *cmd, const lf_frame_desc *desc)
{
    if (!sim || !cmd || !desc || !(desc->advance_s >= 0) || !(desc->advance_s < 1e30)) {
        if (sim)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_record_frame: %s", !cmd || !desc ? "NULL command buffer or desc"
                                                                                          : "advance_s must be finite and >= 0");
        return LF_ERROR_INVALID_ARGUMENT;
    }
    lf_result r = ensure_surface(sim);
    if (r)
        return r;
    VkCommandBuffer cb = (VkCommandBuffer)cmd;
    uint32_t steps = desc->max_steps ? desc->max_steps : FRAME_STEPS_DEFAULT;
    float adv = (float)desc->advance_s;
    uint32_t adv_bits;
    memcpy(&adv_bits, &adv, sizeof adv_bits);
    if (desc->slot >= sim->query_slots) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_record_frame: slot %u, the ring has %u (lf_sim_desc.frames_in_flight)", desc->slot,
               sim->query_slots);
        return LF_ERROR_INVALID_ARGUMENT;
    }
    lf_pass_call begin = { LF_PASS_FRAME_BEGIN, adv_bits };
    barrier_in(sim->ctx, cb);
    lf_sim_record(sim, cb, sim->parity, &begin, 1, LF_MODE_STEP);
    /* Each step alternates the particle buffers (the reorder always swaps,
     * even when idle), so the parity after the frame is known here. */
    for (uint32_t k = 0; k < steps; k++) {
        lf_sim_record_step(sim, cb, sim->parity);
        sim->parity ^= 1;
    }
    sim->refreshed = false;
    sim->surface_fresh = false;
    sim->field_fresh = false;
    if (!desc->skip_surface)
        record_surface(sim, cb);
    else
        lf_cmd_memory_barrier(sim->ctx, cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                              VK_ACCESS_MEMORY_READ_BIT);
    copy_state(sim, cb, desc->slot);
    return LF_SUCCESS;
}

lf_result lf_sim_record_query(lf_sim *sim, void *cmd, const double *xy_m, uint32_t n, uint32_t slot)
{
    if (!sim || !cmd || (n && !xy_m) || n > LF_MAX_QUERY_POINTS || slot >= sim->query_slots) {
        if (sim)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_record_query: %s",
                   !cmd || (n && !xy_m)         ? "NULL command buffer or points"
                   : n > LF_MAX_QUERY_POINTS   ? "more than LF_MAX_QUERY_POINTS points"
                                               : "slot outside the ring (lf_sim_desc.frames_in_flight)");
        return LF_ERROR_INVALID_ARGUMENT;
    }
    /* the query pass's pipeline on first use: a scene never queried has none */
    lf_result r = lf_sim_create_pipeline(sim, LF_PASS_QUERY);
    if (r)
        return r;
    VkCommandBuffer cb = (VkCommandBuffer)cmd;
    const lf_context *ctx = sim->ctx;
    barrier_in(ctx, cb);
    if (n) {
        for (uint32_t k = 0; k < 2 * n; k++)
            sim->query_xy[k] = (float)xy_m[k];
        ctx->vk.vkCmdUpdateBuffer(cb, sim->buf[LF_B_QUERY].buf, slot * LF_QUERY_SLOT_BYTES, (VkDeviceSize)n * 8, sim->query_xy);
        lf_cmd_memory_barrier(ctx, cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                              VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    }
    if (!sim->field_fresh)
        lf_sim_record_refresh(sim, cb);
    lf_pass_call q = { LF_PASS_QUERY, slot | (n << 4) };
    lf_sim_record(sim, cb, sim->parity, &q, 1, LF_MODE_QUERY);
    copy_state(sim, cb, slot);
    sim->query_n[slot] = n;
    return LF_SUCCESS;
}

lf_result lf_sim_query_result(lf_sim *sim, uint32_t slot, lf_query_result *out, uint32_t max, uint32_t *n, double *t_s)
{
    if (!sim || !n || slot >= sim->query_slots || (max && !out))
        return LF_ERROR_INVALID_ARGUMENT;
    const float *ring = (const float *)((const char *)sim->buf[LF_B_QUERY].map + slot * LF_QUERY_SLOT_BYTES);
    _Static_assert(sizeof(lf_query_result) == LF_QUERY_RESULT_FLOATS * sizeof(float), "lf_query_result is a slot's result");
    *n = sim->query_n[slot];
    for (uint32_t k = 0; k < *n && k < max; k++)
        memcpy(&out[k], ring + LF_QUERY_RESULTS_AT + LF_QUERY_RESULT_FLOATS * k, sizeof out[k]);
    if (t_s) {
        SimState st;
        memcpy(&st, ring + LF_QUERY_STATE_AT, sizeof st);
        *t_s = st.t;
    }
    return LF_SUCCESS;
}

lf_result lf_sim_poll_slot(lf_sim *sim, uint32_t slot, lf_stats *stats)
{
    if (!sim || !stats || slot >= sim->query_slots)
        return LF_ERROR_INVALID_ARGUMENT;
    SimState st;
    memcpy(&st, (const char *)sim->buf[LF_B_QUERY].map + slot * LF_QUERY_SLOT_BYTES + LF_QUERY_STATE_AT * 4, sizeof st);
    lf_sim_stats_from_state(sim, &st, stats);
    return LF_SUCCESS;
}

