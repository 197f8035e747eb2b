/* lf_sim's resources: the buffers of src/sim/buffers.def, the pipelines of
 * the passes a scene uses, host <-> device transfers, the device state at
 * t = 0, and creation and destruction. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "io/scene.h"
#include "sim/sim_internal.h"


/* Each binding's LF_BUF_* flags, from src/sim/buffers.def. */
static const uint32_t binding_flags[LF_NUM_BINDINGS] = {
#define LF_BUFFER(ID, name, bytes, flags_, type, member, qualifiers) [LF_B_##ID] = (flags_),
#include "sim/buffers.def"
#undef LF_BUFFER
};

lf_buffer *lf_sim_binding_buffer(lf_sim *sim, int binding, int s)
{
    if (binding == LF_B_P_IN)
        return &sim->buf[s == 0 ? LF_B_P_IN : LF_B_P_OUT];
    if (binding == LF_B_P_OUT)
        return &sim->buf[s == 0 ? LF_B_P_OUT : LF_B_P_IN];
    /* A disabled effect's buffers are not allocated and no pass that runs
     * touches them: their bindings point at a buffer that exists. */
    uint32_t f = binding_flags[binding];
    if ((f & LF_BUF_SOLIDIFY) && !sim->params.solidify)
        return &sim->buf[LF_B_TERRAIN];
    if ((f & LF_BUF_IMPLICIT) && sim->params.integrator != LF_INT_IMPLICIT)
        return &sim->buf[LF_B_VEL];
    if ((f & LF_BUF_HAZARD) && !sim->params.hazard)
        return &sim->buf[LF_B_FIELD];
    return &sim->buf[binding];
}

static lf_result copy_buffer(lf_sim *sim, VkBuffer src, VkDeviceSize so, VkBuffer dst, VkDeviceSize dof, VkDeviceSize size)
{
    VkCommandBuffer cmd;
    lf_result r = lf_cmd_begin(sim->ctx, &cmd);
    if (r != LF_SUCCESS)
        return r;
    VkBufferCopy c = { so, dof, size };
    sim->ctx->vk.vkCmdCopyBuffer(cmd, src, dst, 1, &c);
    lf_cmd_barrier(sim->ctx, cmd);
    return lf_cmd_submit_wait(sim->ctx, cmd);
}

/* Host <-> buffer copy: direct for mapped buffers, else chunked through the
 * staging buffer. */
lf_result lf_sim_transfer(lf_sim *sim, lf_buffer *b, VkDeviceSize offset, VkDeviceSize size, void *host, bool up)
{
    if (offset + size > b->size)
        return LF_ERROR_INVALID_ARGUMENT;
    if (b->map) {
        if (up)
            memcpy((char *)b->map + offset, host, size);
        else
            memcpy(host, (const char *)b->map + offset, size);
        return LF_SUCCESS;
    }
    for (VkDeviceSize done = 0; done < size;) {
        VkDeviceSize n = size - done < sim->staging.size ? size - done : sim->staging.size;
        char *h = (char *)host + done;
        if (up)
            memcpy(sim->staging.map, h, n);
        lf_result r = up ? copy_buffer(sim, sim->staging.buf, 0, b->buf, offset + done, n)
                         : copy_buffer(sim, b->buf, offset + done, sim->staging.buf, 0, n);
        if (r != LF_SUCCESS)
            return r;
        if (!up)
            memcpy(h, sim->staging.map, n);
        done += n;
    }
    return LF_SUCCESS;
}

lf_result lf_sim_upload(lf_sim *sim, int binding, VkDeviceSize offset, VkDeviceSize size, const void *src)
{
    return lf_sim_transfer(sim, lf_sim_binding_buffer(sim, binding, sim->parity), offset, size, (void *)src, true);
}

lf_result lf_sim_download(lf_sim *sim, int binding, VkDeviceSize offset, VkDeviceSize size, void *dst)
{
    return lf_sim_transfer(sim, lf_sim_binding_buffer(sim, binding, sim->parity), offset, size, dst, false);
}

lf_result lf_sim_read_state(lf_sim *sim)
{
    return lf_sim_download(sim, LF_B_STATE, 0, sizeof(SimState), &sim->state);
}

VkDeviceSize lf_sim_buffer_bytes(const SimParams *p, int b, VkDeviceSize np)
{
    VkDeviceSize tiles = lf_sim_tiles(p);
    switch (b) {
#define LF_BUFFER(ID, name, bytes, flags, type, member, qualifiers) \
    case LF_B_##ID: return (VkDeviceSize)(bytes);
#include "sim/buffers.def"
#undef LF_BUFFER
    }
    return 0;
}

uint32_t lf_sim_buffer_flags(int b)
{
    return b >= 0 && b < LF_NUM_BINDINGS ? binding_flags[b] : 0;
}

static lf_result create_buffers(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    const SimParams *p = &sim->params;
    VkDeviceSize np = p->max_particles;
    VkDeviceSize sizes[LF_NUM_BINDINGS];
    uint32_t flags[LF_NUM_BINDINGS];
    for (int b = 0; b < LF_NUM_BINDINGS; b++) {
        uint32_t f = flags[b] = lf_sim_buffer_flags(b);
        bool off = ((f & LF_BUF_SOLIDIFY) && !p->solidify) || ((f & LF_BUF_IMPLICIT) && p->integrator != LF_INT_IMPLICIT) ||
                   ((f & LF_BUF_HAZARD) && !p->hazard);
        sizes[b] = off ? 0 : lf_sim_buffer_bytes(p, b, np);
    }
    VkDeviceSize limit = ctx->props.limits.maxStorageBufferRange;
    for (int b = 0; b < LF_NUM_BINDINGS; b++) {
        if (sizes[b] == 0)
            continue; /* a disabled effect's buffer: its binding aliases another (lf_sim_binding_buffer) */
        if (sizes[b] > limit) {
            lf_log(&ctx->log, LF_LOG_ERROR,
                   "[numerics] max_particles / terrain size: a %llu-byte buffer exceeds this device's maxStorageBufferRange (%llu bytes)",
                   (unsigned long long)sizes[b], (unsigned long long)limit);
            return LF_ERROR_LIMIT;
        }
        VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        if (flags[b] & LF_BUF_INDIRECT)
            usage |= VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
        lf_result r = lf_buffer_create(ctx, sizes[b], usage, (flags[b] & LF_BUF_HOST) != 0, &sim->buf[b]);
        if (r != LF_SUCCESS)
            return r;
    }
    VkDeviceSize st = np * sizeof(Particle);
    if (sizes[LF_B_FIELD] > st)
        st = sizes[LF_B_FIELD];
    if (st > 64u << 20)
        st = 64u << 20; /* transfers are chunked */
    return lf_buffer_create(ctx, st, VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, &sim->staging);
}

lf_result lf_sim_create_pipeline(lf_sim *sim, lf_pass_id id)
{
    lf_context *ctx = sim->ctx;
    lf_result res = LF_SUCCESS;
    const lf_pass_info *pi = &lf_pass_table[id];
    if (sim->pipe[id])
        return LF_SUCCESS;
    VkShaderModuleCreateInfo smi = { .sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, .codeSize = pi->spv_size, .pCode = pi->spv };
    VkShaderModule mod;
    VK_CHECK(ctx, ctx->vk.vkCreateShaderModule(ctx->device, &smi, ctx->alloc, &mod));
    VkComputePipelineCreateInfo cpi = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_COMPUTE_BIT,
                   .module = mod, .pName = "main" },
        .layout = sim->layout,
    };
    VkResult vr = ctx->vk.vkCreateComputePipelines(ctx->device, ctx->pipeline_cache, 1, &cpi, ctx->alloc, &sim->pipe[id]);
    ctx->vk.vkDestroyShaderModule(ctx->device, mod, ctx->alloc);
    VK_CHECK(ctx, vr);
fail:
    return res;
}

static lf_result create_pipelines(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    lf_result res = LF_SUCCESS;
    VkDescriptorSetLayoutBinding b[LF_NUM_BINDINGS];
    for (int i = 0; i < LF_NUM_BINDINGS; i++)
        b[i] = (VkDescriptorSetLayoutBinding){ .binding = (uint32_t)i, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                               .descriptorCount = 1, .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT };
    VkDescriptorSetLayoutCreateInfo dli = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                            .bindingCount = LF_NUM_BINDINGS, .pBindings = b };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &dli, ctx->alloc, &sim->dsl));
    /* set 1: the surface and flow images, bound only by the surface pass (src/sim/frame.c) */
    VkDescriptorSetLayoutBinding sb[2];
    for (uint32_t i = 0; i < 2; i++)
        sb[i] = (VkDescriptorSetLayoutBinding){ .binding = i, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                                .descriptorCount = 1, .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT };
    VkDescriptorSetLayoutCreateInfo sli = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                            .bindingCount = 2, .pBindings = sb };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &sli, ctx->alloc, &sim->surface_dsl));
    VkDescriptorSetLayout set_layouts[2] = { sim->dsl, sim->surface_dsl };
    VkPushConstantRange pcr = { VK_SHADER_STAGE_COMPUTE_BIT, 0, 8 };
    VkPipelineLayoutCreateInfo pli = { .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 2,
                                       .pSetLayouts = set_layouts, .pushConstantRangeCount = 1, .pPushConstantRanges = &pcr };
    VK_CHECK(ctx, ctx->vk.vkCreatePipelineLayout(ctx->device, &pli, ctx->alloc, &sim->layout));
    VkDescriptorPoolSize ps[2] = { { VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * LF_NUM_BINDINGS }, { VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 2 } };
    VkDescriptorPoolCreateInfo dpi = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 3,
                                       .poolSizeCount = 2, .pPoolSizes = ps };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorPool(ctx->device, &dpi, ctx->alloc, &sim->dpool));
    VkDescriptorSetLayout layouts[2] = { sim->dsl, sim->dsl };
    VkDescriptorSetAllocateInfo dai = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, .descriptorPool = sim->dpool,
                                        .descriptorSetCount = 2, .pSetLayouts = layouts };
    VK_CHECK(ctx, ctx->vk.vkAllocateDescriptorSets(ctx->device, &dai, sim->set));
    for (int s = 0; s < 2; s++) {
        VkDescriptorBufferInfo bi[LF_NUM_BINDINGS];
        VkWriteDescriptorSet w[LF_NUM_BINDINGS];
        for (int i = 0; i < LF_NUM_BINDINGS; i++) {
            bi[i] = (VkDescriptorBufferInfo){ lf_sim_binding_buffer(sim, i, s)->buf, 0, VK_WHOLE_SIZE };
            w[i] = (VkWriteDescriptorSet){ .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = sim->set[s],
                                           .dstBinding = (uint32_t)i, .descriptorCount = 1,
                                           .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &bi[i] };
        }
        ctx->vk.vkUpdateDescriptorSets(ctx->device, LF_NUM_BINDINGS, w, 0, NULL);
    }
    /* Only the passes this scene dispatches get a pipeline: those of its
     * sort, step and refresh, and those run at creation. The passes of a
     * drawn scene get theirs on first use (src/sim/frame.c). */
    bool used[LF_PASS_COUNT];
    for (int i = 0; i < LF_PASS_COUNT; i++) {
        const lf_pass_info *pi = &lf_pass_table[i];
        used[i] = (pi->seq & LF_SEQ_INIT) ||
                  ((pi->seq & (LF_SEQ_SORT | LF_SEQ_STEP | LF_SEQ_REFRESH)) && lf_pass_enabled((lf_pass_id)i, &sim->params, false));
    }
    for (int i = 0; i < LF_PASS_COUNT; i++)
        if (used[i] && (res = lf_sim_create_pipeline(sim, (lf_pass_id)i)))
            return res;
fail:
    return res;
}

static lf_result init_device_state(lf_sim *sim)
{
    lf_result r;
    SimState st;
    memset(&st, 0, sizeof st);
    st.min_dt = 3.0e38f;
    st.imp_budget = sim->params.imp_max_iter;
    st.bbox[0] = st.bbox[1] = LF_BOX_NONE; /* empty: the release grows it */
    st.tile_region[0] = st.tile_region[1] = st.dirty[0] = st.dirty[1] = LF_BOX_NONE;
    /* the initial lava: live before the release, which emits after it */
    if (sim->init_n) {
        uint32_t g = sim->params.n_vents - 1; /* its GPU vent, the last (lf_sim_setup_params) */
        st.count = st.count_all = st.next_id = st.emitted[g] = sim->init_n;
        for (int k = 0; k < 4; k++) {
            float b = (float)sim->init_box[k];
            memcpy(&st.bbox[k], &b, 4); /* positions >= 0 order as their bits */
        }
        /* the P_OUT the release writes, the first step's P_IN */
        if ((r = lf_sim_upload(sim, LF_B_P_IN, 0, (VkDeviceSize)sim->init_n * sizeof(Particle), sim->init_p)))
            return r;
        free(sim->init_p);
        sim->init_p = NULL;
    }
    uint32_t disp[LF_NUM_DISPATCH * 3] = { 0 };
    for (int k = 0; k < LF_NUM_DISPATCH; k++) /* step_end writes only x of the emit slot */
        disp[3 * k + 1] = disp[3 * k + 2] = 1;
    disp[LF_DISPATCH_ONE * 3] = 1; /* the release's step_end */
    disp[LF_DISPATCH_CORNERS * 3] = (sim->params.tnx + 1 + LF_TEX_WG - 1) / LF_TEX_WG; /* every corner, from 0 */
    disp[LF_DISPATCH_CORNERS * 3 + 1] = (sim->params.tny + 1 + LF_TEX_WG - 1) / LF_TEX_WG;
    if ((r = lf_sim_upload(sim, LF_B_PARAMS, 0, sizeof sim->params, &sim->params)) ||
        (r = lf_sim_upload(sim, LF_B_STATE, 0, sizeof st, &st)) ||
        (r = lf_sim_upload(sim, LF_B_DISPATCH, 0, sizeof disp, disp)) ||
        (r = lf_sim_upload(sim, LF_B_TERRAIN, 0, (VkDeviceSize)sim->params.tnx * sim->params.tny * 4, sim->terrain.z)))
        return r;
    VkCommandBuffer cmd;
    if ((r = lf_cmd_begin(sim->ctx, &cmd)))
        return r;
    /* the histogram starts at zero; the scatter returns it to zero each step */
    sim->ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_CELL_COUNT].buf, 0, VK_WHOLE_SIZE, 0);
    if (sim->params.solidify)
        sim->ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_DEPOSIT].buf, 0, VK_WHOLE_SIZE, 0);
    /* the field is written on active tiles only: zero elsewhere from the start */
    sim->ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_FIELD].buf, 0, VK_WHOLE_SIZE, 0);
    sim->ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_FLOW].buf, 0, VK_WHOLE_SIZE, 0);
    /* hazard fields: -1.0f (never reached) in both the maximum and the arrival */
    if (sim->params.hazard)
        sim->ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_HAZARD].buf, 0, VK_WHOLE_SIZE, 0xbf800000u);
    sim->ctx->vk.vkCmdFillBuffer(cmd, sim->buf[LF_B_TILE_FLAG].buf, 0, VK_WHOLE_SIZE, 0);
    lf_cmd_barrier(sim->ctx, cmd);
    static const lf_pass_call tg[] = { { LF_PASS_TERRAIN_GRADIENT, 0 } };
    lf_sim_record(sim, cmd, sim->parity, tg, 1, LF_MODE_STEP);
    /* t = 0 releases: written as the P_OUT of the other set, which is the
     * P_IN of the first step. */
    static const lf_pass_call rel[] = { { LF_PASS_STEP_END, 0 }, { LF_PASS_EMIT, 0 } };
    lf_sim_record(sim, cmd, 1 - sim->parity, rel, 2, LF_MODE_RELEASE);
    if ((r = lf_cmd_submit_wait(sim->ctx, cmd)))
        return r;
    return lf_sim_read_state(sim);
}

lf_result lf_sim_create(lf_context *ctx, const lf_sim_desc *desc, lf_sim **out)
{
    if (out)
        *out = NULL;
    if (!ctx || !desc || !desc->scene || !desc->terrain || !out || !desc->terrain->z || desc->terrain->nx < 2 || desc->terrain->ny < 2)
        return LF_ERROR_INVALID_ARGUMENT;
    /* The library never trusts a scene it did not check (vent count, spacing...). */
    char err[512];
    /* a grid given replaces the scene's file: validation does not read it */
    lf_scene *chk = malloc(sizeof *chk);
    if (!chk)
        return LF_ERROR_OUT_OF_MEMORY;
    *chk = *desc->scene;
    if (desc->initial_thickness)
        chk->initial.thickness[0] = '\0';
    lf_result vr = lf_scene_validate_terrain(chk, desc->terrain, "scene", err, sizeof err);
    free(chk);
    if (vr) {
        lf_log(&ctx->log, LF_LOG_ERROR, "%s", err);
        return vr;
    }
    lf_sim *sim = calloc(1, sizeof *sim);
    if (!sim)
        return LF_ERROR_OUT_OF_MEMORY;
    sim->ctx = ctx;
    sim->scene = *desc->scene;
    lf_scene_georeference(&sim->scene, desc->terrain, "scene", NULL, 0); /* eastings to x_m, y_m: checked above */
    lf_scene_resolve(&sim->scene); /* the scene's zero-means-default values, as lf_sim_setup_params reads them */
    sim->terrain = *desc->terrain;
    sim->terrain.crs = NULL; /* the host's; the simulation needs no CRS */
    size_t n = (size_t)sim->terrain.nx * sim->terrain.ny;
    sim->terrain.z = malloc(n * sizeof(float));
    lf_result r = LF_ERROR_OUT_OF_MEMORY;
    if (!sim->terrain.z)
        goto fail;
    memcpy(sim->terrain.z, desc->terrain->z, n * sizeof(float));
    if ((r = lf_sim_fill_nodata(&sim->terrain))) {
        lf_log(&ctx->log, LF_LOG_ERROR, "terrain: every cell is NODATA");
        goto fail;
    }
    sim->query_slots = desc->frames_in_flight ? desc->frames_in_flight : 2;
    if (sim->query_slots > LF_MAX_QUERY_SLOTS) {
        lf_log(&ctx->log, LF_LOG_ERROR, "lf_sim_desc.frames_in_flight: %u, at most %d", desc->frames_in_flight, LF_MAX_QUERY_SLOTS);
        r = LF_ERROR_INVALID_ARGUMENT;
        goto fail;
    }
    sim->max_vents = desc->max_vents ? desc->max_vents : (uint32_t)sim->scene.n_vents;
    if (sim->max_vents > LF_MAX_VENTS || sim->max_vents < (uint32_t)sim->scene.n_vents) {
        lf_log(&ctx->log, LF_LOG_ERROR, "lf_sim_desc.max_vents: %u, the scene has %d and at most %d are possible", desc->max_vents,
               sim->scene.n_vents, LF_MAX_VENTS);
        r = LF_ERROR_INVALID_ARGUMENT;
        goto fail;
    }
    for (int v = 0; v < LF_MAX_VENTS; v++) {
        sim->vent_on[v] = true;
        sim->vent_rate[v] = -1;
    }
    if ((r = lf_sim_initial_particles(sim, desc->initial_thickness)) || (r = lf_sim_setup_params(sim)))
        goto fail;
    sim->scene_hash = lf_scene_hash(&sim->scene, LF_SCENE_HASH_SIMULATION);
    sim->terrain_hash = lf_heightmap_hash(&sim->terrain);
    sim->n_step = lf_sim_build_step(&sim->params, sim->step);
    sim->narrow_barriers = !desc->full_barriers;
    sim->profile = desc->profile && ctx->timestamps;
    if ((r = create_buffers(sim)) || (r = create_pipelines(sim)) || (r = lf_sim_record_batches(sim)) ||
        (r = init_device_state(sim)) || (r = lf_sim_build_actions(sim)))
        goto fail;
    *out = sim;
    return LF_SUCCESS;
fail:
    lf_sim_destroy(&sim);
    return r;
}

void lf_sim_destroy(lf_sim **psim)
{
    if (!psim || !*psim)
        return;
    lf_sim *sim = *psim;
    lf_context *ctx = sim->ctx;
    if (ctx && ctx->device) {
        ctx->vk.vkDeviceWaitIdle(ctx->device);
        if (sim->batch[0])
            ctx->vk.vkFreeCommandBuffers(ctx->device, ctx->pool, 2, sim->batch);
        if (sim->queries)
            ctx->vk.vkDestroyQueryPool(ctx->device, sim->queries, ctx->alloc);
        for (int i = 0; i < LF_PASS_COUNT; i++)
            if (sim->pipe[i])
                ctx->vk.vkDestroyPipeline(ctx->device, sim->pipe[i], ctx->alloc);
        if (sim->dpool)
            ctx->vk.vkDestroyDescriptorPool(ctx->device, sim->dpool, ctx->alloc);
        if (sim->layout)
            ctx->vk.vkDestroyPipelineLayout(ctx->device, sim->layout, ctx->alloc);
        if (sim->dsl)
            ctx->vk.vkDestroyDescriptorSetLayout(ctx->device, sim->dsl, ctx->alloc);
        if (sim->surface_dsl)
            ctx->vk.vkDestroyDescriptorSetLayout(ctx->device, sim->surface_dsl, ctx->alloc);
        lf_image_destroy(ctx, &sim->surface);
        lf_image_destroy(ctx, &sim->flow);
        for (int b = 0; b < LF_NUM_BINDINGS; b++)
            lf_buffer_destroy(ctx, &sim->buf[b]);
        lf_buffer_destroy(ctx, &sim->staging);
    }
    free(sim->terrain.z);
    free(sim->init_p);
    free(sim->actions);
    free(sim->host_p);
    free(sim->host_hl);
    free(sim->host_field);
    free(sim);
    *psim = NULL;
}
