/* lf_sim: owns the device buffers and pipelines, records batches of steps
 * and reads results back. The step itself is data: lf_sim_build_step lists
 * its passes from the scene's effects. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "io/scene.h"
#include "sim/sim_internal.h"

/* Appends the calls of every pass of `seq` that is enabled, in table order;
 * the ITER rows as their loop (passes.h), where the first of them stands. */
static int build_sequence(const SimParams *p, uint32_t seq, bool drawn, uint32_t iters, lf_pass_call *out, int n)
{
    bool looped = false;
    for (int id = 0; id < LF_PASS_COUNT; id++) {
        const lf_pass_info *pi = &lf_pass_table[id];
        if (!(pi->seq & seq) || !lf_pass_enabled((lf_pass_id)id, p, drawn))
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
static int build_step(const SimParams *p, uint32_t iters, lf_pass_call *out)
{
    return build_sequence(p, LF_SEQ_STEP, false, iters, out, build_sequence(p, LF_SEQ_SORT, false, iters, out, 0));
}

int lf_sim_build_step(const SimParams *p, lf_pass_call *out)
{
    return build_step(p, p->imp_max_iter, out);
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

#define BATCH_STEPS 16 /* even, so a batch leaves the set parity unchanged */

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
    sim->refreshed = false;
}

/* Each binding's LF_BUF_* flags, from src/sim/buffers.def. */
static const uint32_t binding_flags[LF_NUM_BINDINGS] = {
#define LF_BUFFER(ID, name, bytes, flags_) [LF_B_##ID] = (flags_),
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
static void record_calls(lf_sim *sim, VkCommandBuffer cmd, int s, const lf_pass_call *calls, int n, uint32_t mode, int query0)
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
    record_calls(sim, cmd, s, calls, n, mode, -1);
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
static lf_result transfer(lf_sim *sim, int binding, VkDeviceSize offset, VkDeviceSize size, void *host, bool up)
{
    lf_buffer *b = lf_sim_binding_buffer(sim, binding, sim->parity);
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
    return transfer(sim, binding, offset, size, (void *)src, true);
}

lf_result lf_sim_download(lf_sim *sim, int binding, VkDeviceSize offset, VkDeviceSize size, void *dst)
{
    return transfer(sim, binding, offset, size, dst, false);
}

lf_result lf_sim_read_state(lf_sim *sim)
{
    return lf_sim_download(sim, LF_B_STATE, 0, sizeof(SimState), &sim->state);
}

/* NODATA holes are filled by repeated averaging of valid neighbours, so the
 * terrain under them is smooth and the gradient finite. */
static lf_result fill_nodata(lf_heightmap *hm)
{
    size_t n = (size_t)hm->nx * hm->ny, missing = 0;
    for (size_t i = 0; i < n; i++)
        missing += !isfinite(hm->z[i]);
    if (missing == n)
        return LF_ERROR_FORMAT;
    while (missing) {
        size_t before = missing;
        for (int j = 0; j < hm->ny; j++)
            for (int i = 0; i < hm->nx; i++) {
                float *z = &hm->z[(size_t)j * hm->nx + i];
                if (isfinite(*z))
                    continue;
                double s = 0;
                int c = 0;
                static const int d[4][2] = { { 1, 0 }, { -1, 0 }, { 0, 1 }, { 0, -1 } };
                for (int k = 0; k < 4; k++) {
                    int a = i + d[k][0], b = j + d[k][1];
                    if (a < 0 || b < 0 || a >= hm->nx || b >= hm->ny)
                        continue;
                    float v = hm->z[(size_t)b * hm->nx + a];
                    if (isfinite(v)) {
                        s += v;
                        c++;
                    }
                }
                if (c) {
                    *z = (float)(s / c);
                    missing--;
                }
            }
        if (missing == before)
            return LF_ERROR_FORMAT;
    }
    return LF_SUCCESS;
}

/* The GPU's mirrors of the public enums (lf_shared.h): setup_params and the
 * renderer pass the public values across as they are. */
_Static_assert(LF_VM_LOCAL == LF_VELOCITY_LOCAL && LF_VM_GREEN == LF_VELOCITY_GREEN &&
                   LF_VM_GREEN_SERIES == LF_VELOCITY_GREEN_SERIES && LF_VM_EXPLICIT == LF_VELOCITY_EXPLICIT,
               "LF_VM_* must match lf_velocity_model");
_Static_assert(LF_VISC_CONSTANT == LF_VISCOSITY_CONSTANT && LF_VISC_EXPONENTIAL == LF_VISCOSITY_EXPONENTIAL &&
                   LF_VISC_VFT == LF_VISCOSITY_VFT,
               "LF_VISC_* must match lf_viscosity_model");
_Static_assert(LF_INT_EXPLICIT == LF_INTEGRATOR_EXPLICIT && LF_INT_IMPLICIT == LF_INTEGRATOR_IMPLICIT,
               "LF_INT_* must match lf_integrator");
_Static_assert(LF_RV_TEMPERATURE == LF_VIEW_TEMPERATURE && LF_RV_THICKNESS == LF_VIEW_THICKNESS &&
                   LF_RV_PARTICLES == LF_VIEW_PARTICLES,
               "LF_RV_* must match lf_view");

static lf_result setup_params(lf_sim *sim)
{
    const lf_scene *sc = &sim->scene;
    SimParams *p = &sim->params;
    memset(p, 0, sizeof *p);
    double s = sc->numerics.particle_spacing_m;
    double eta = sc->numerics.kernel_radius_factor;
    p->tnx = (uint32_t)sim->terrain.nx;
    p->tny = (uint32_t)sim->terrain.ny;
    p->tcell = (float)sim->terrain.cell_m;
    p->width = (float)(sim->terrain.nx * sim->terrain.cell_m);
    p->height = (float)(sim->terrain.ny * sim->terrain.cell_m);
    p->eta = (float)eta;
    p->l_ref = (float)(eta * s);
    p->l_cap = (float)(sc->numerics.kernel_growth_max * eta * s);
    p->l_min = (float)(0.1 * eta * s);
    /* Up to LF_MAX_LEVELS levels of cells >= l_ref, each allocated over the
     * whole terrain (+2 cells for the box's snapping and rounding). */
    double cells = LF_MAX_LEVELS * (ceil(p->width / p->l_ref) + 2) * (ceil(p->height / p->l_ref) + 2);
    if (cells > 64.0 * 1024 * 1024) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "[numerics] particle_spacing_m: %g m gives a neighbour grid of %.0f cells on this terrain, more than 64M cells",
               s, cells);
        return LF_ERROR_LIMIT;
    }
    p->ncells_max = (uint32_t)cells;
    p->nblocks_max = (p->ncells_max + 1 + LF_SCAN_BLOCK - 1) / LF_SCAN_BLOCK;
    p->rho = (float)sc->lava.density_kgm3;
    p->g = 9.81f;
    p->beta = (float)sc->numerics.shape_factor;
    p->velocity_model = (uint32_t)sc->numerics.velocity_model; /* LF_VM_*: the same values */
    p->visc_model = (uint32_t)sc->lava.viscosity_model;        /* LF_VISC_*: the same values */
    p->mu0 = (float)sc->lava.viscosity_pas;
    p->visc_b = (float)sc->lava.viscosity_b_per_k;
    p->visc_t0 = (float)sc->lava.viscosity_ref_k;
    p->vft_a = (float)sc->lava.vft_a;
    p->vft_b = (float)sc->lava.vft_b;
    p->vft_c = (float)sc->lava.vft_c;
    p->mu_max = (float)sc->lava.viscosity_max_pas;
    p->yield = (float)sc->lava.yield_strength_pa;
    const lf_thermal_desc *th = &sc->thermal;
    p->thermal = sc->effects.thermal;
    p->solidify = sc->effects.thermal && sc->effects.solidify;
    p->t_air = (float)th->ambient_k;
    p->t_ground = (float)th->ground_k;
    p->rho_cp = (float)(sc->lava.density_kgm3 * th->specific_heat_jkgk);
    p->eps_sigma = (float)(th->emissivity * 5.670374419e-8);
    p->convection = (float)th->convection_wm2k;
    p->k_ground = (float)th->ground_conductivity_wmk;
    p->k_lava = (float)th->lava_conductivity_wmk;
    p->solidus = (float)th->solidus_k;
    p->cfl = (float)sc->numerics.cfl;
    p->max_dt = (float)sc->numerics.max_dt_s;
    p->fixed_dt = (float)sc->numerics.fixed_dt_s;
    p->max_particles = sc->numerics.max_particles;
    p->integrator = (uint32_t)sc->numerics.integrator; /* LF_INT_*: the same values */
    p->imp_tol = (float)sc->numerics.implicit_tolerance;
    p->imp_max_iter = sc->numerics.implicit_max_iterations;
    p->hazard = sc->hazard.outputs;
    p->hazard_threshold = (float)sc->hazard.threshold_m;

    /* A scene vent becomes up to two GPU vents: a t = 0 release and an
     * effusion, each with a single particle volume, so the ledger can count
     * particles exactly. */
    uint32_t nv = 0;
    double v_eff = s * s * sc->numerics.particle_height_m;
    for (int i = 0; i < sc->n_vents; i++) {
        const lf_vent_desc *v = &sc->vents[i];
        bool has_rate = v->rate_m3s > 0 || v->n_rate_points > 0;
        for (int kind = 0; kind < 2; kind++) {
            if ((kind == 0 && !(v->volume_m3 > 0)) || (kind == 1 && !has_rate))
                continue;
            if (nv >= LF_MAX_GPU_VENTS) {
                lf_log(&sim->ctx->log, LF_LOG_ERROR, "[vent] too many vents: at most %d releases and effusions together", LF_MAX_GPU_VENTS);
                return LF_ERROR_LIMIT;
            }
            LfVent *g = &p->vents[nv];
            g->x = (float)v->x_m;
            g->y = (float)v->y_m;
            g->radius = (float)v->radius_m;
            g->temperature = (float)v->temperature_k;
            g->start = (float)v->start_s;
            g->stop = isinf(v->stop_s) ? 3.0e38f : (float)v->stop_s;
            if (kind == 0) {
                double n = round(M_PI * v->radius_m * v->radius_m / (s * s));
                if (n < 1)
                    n = 1;
                if (n > sc->numerics.max_particles)
                    n = sc->numerics.max_particles;
                g->release_n = (uint32_t)n;
                g->v0 = (float)(v->volume_m3 / n);
            } else {
                g->v0 = (float)v_eff;
                g->rate = (float)v->rate_m3s;
                g->n_points = (uint32_t)(v->n_rate_points < LF_MAX_GPU_RATE_POINTS ? v->n_rate_points : LF_MAX_GPU_RATE_POINTS);
                for (uint32_t k = 0; k < g->n_points; k++) {
                    g->table_t[k] = (float)v->rate_t_s[k];
                    g->table_q[k] = (float)v->rate_q_m3s[k];
                }
            }
            sim->gpu_vent_scene[nv] = i;
            nv++;
        }
    }
    p->n_vents = nv;
    sim->n_gpu_vents = nv;
    return LF_SUCCESS;
}

static lf_result create_buffers(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    const SimParams *p = &sim->params;
    VkDeviceSize np = p->max_particles;
    VkDeviceSize tiles = lf_sim_tiles(p), sizes[LF_NUM_BINDINGS];
    uint32_t flags[LF_NUM_BINDINGS];
    int nb = 0;
#define LF_BUFFER(ID, name, bytes, flags_)                                                       \
    _Static_assert(LF_B_##ID < LF_NUM_BINDINGS, "binding " #ID);                                  \
    sizes[LF_B_##ID] = (((flags_) & LF_BUF_SOLIDIFY) && !p->solidify) ||                            \
                               (((flags_) & LF_BUF_IMPLICIT) && p->integrator != LF_INT_IMPLICIT) ||     \
                               (((flags_) & LF_BUF_HAZARD) && !p->hazard)                                \
                           ? 0                                                                         \
                           : (VkDeviceSize)(bytes);                                                    \
    flags[LF_B_##ID] = (flags_);                                                                   \
    nb++;
#include "sim/buffers.def"
#undef LF_BUFFER
    if (nb != LF_NUM_BINDINGS) /* a binding without a row in src/sim/buffers.def */
        return LF_ERROR_INVALID_ARGUMENT;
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
    VK_CHECK(ctx, ctx->vk.vkCreateShaderModule(ctx->device, &smi, NULL, &mod));
    VkComputePipelineCreateInfo cpi = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_COMPUTE_BIT,
                   .module = mod, .pName = "main" },
        .layout = sim->layout,
    };
    VkResult vr = ctx->vk.vkCreateComputePipelines(ctx->device, VK_NULL_HANDLE, 1, &cpi, NULL, &sim->pipe[id]);
    ctx->vk.vkDestroyShaderModule(ctx->device, mod, NULL);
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
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &dli, NULL, &sim->dsl));
    /* set 1: the surface and flow images, bound only by the surface pass (src/sim/frame.c) */
    VkDescriptorSetLayoutBinding sb[2];
    for (uint32_t i = 0; i < 2; i++)
        sb[i] = (VkDescriptorSetLayoutBinding){ .binding = i, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                                .descriptorCount = 1, .stageFlags = VK_SHADER_STAGE_COMPUTE_BIT };
    VkDescriptorSetLayoutCreateInfo sli = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                            .bindingCount = 2, .pBindings = sb };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &sli, NULL, &sim->surface_dsl));
    VkDescriptorSetLayout set_layouts[2] = { sim->dsl, sim->surface_dsl };
    VkPushConstantRange pcr = { VK_SHADER_STAGE_COMPUTE_BIT, 0, 8 };
    VkPipelineLayoutCreateInfo pli = { .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 2,
                                       .pSetLayouts = set_layouts, .pushConstantRangeCount = 1, .pPushConstantRanges = &pcr };
    VK_CHECK(ctx, ctx->vk.vkCreatePipelineLayout(ctx->device, &pli, NULL, &sim->layout));
    VkDescriptorPoolSize ps[2] = { { VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * LF_NUM_BINDINGS }, { VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 2 } };
    VkDescriptorPoolCreateInfo dpi = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 3,
                                       .poolSizeCount = 2, .pPoolSizes = ps };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorPool(ctx->device, &dpi, NULL, &sim->dpool));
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

/* The implicit solve's iterations recorded per step in the batches: twice
 * the last batch's mean and more, so that an easy solve does not pay for
 * imp_max_iter recorded (and idle) dispatches. A solve that runs out of them
 * idles the rest of its batch (step_end), the next batch records half as
 * many again, and the attempt is redone at the same dt. */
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
static lf_result record_batch_steps(lf_sim *sim)
{
    lf_context *ctx = sim->ctx;
    lf_result res = LF_SUCCESS;
    sim->n_bstep = build_step(&sim->params, sim->imp_budget, sim->bstep);
    uint32_t nq = sim->batch_steps * (uint32_t)(sim->n_bstep + 1);
    for (int s = 0; s < 2; s++) {
        VK_CHECK(ctx, ctx->vk.vkResetCommandBuffer(sim->batch[s], 0));
        VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO };
        VK_CHECK(ctx, ctx->vk.vkBeginCommandBuffer(sim->batch[s], &bi));
        if (sim->profile)
            ctx->vk.vkCmdResetQueryPool(sim->batch[s], sim->queries, 0, nq);
        for (uint32_t k = 0; k < sim->batch_steps; k++)
            record_calls(sim, sim->batch[s], (s + (int)k) & 1, sim->bstep, sim->n_bstep, LF_MODE_STEP,
                         sim->profile ? (int)(k * (uint32_t)(sim->n_bstep + 1)) : -1);
        VK_CHECK(ctx, ctx->vk.vkEndCommandBuffer(sim->batch[s]));
    }
fail:
    return res;
}

static lf_result record_batches(lf_sim *sim)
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
        VK_CHECK(ctx, ctx->vk.vkCreateQueryPool(ctx->device, &qi, NULL, &sim->queries));
    }
    sim->imp_budget = sim->params.imp_max_iter < IMP_BUDGET_MIN ? sim->params.imp_max_iter : IMP_BUDGET_MIN;
    res = record_batch_steps(sim);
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
    st->imp_peak = 0;
    st->imp_short = 0;
    if (want > sim->imp_budget || 2 * want <= sim->imp_budget) {
        sim->imp_budget = want;
        return record_batch_steps(sim);
    }
    return LF_SUCCESS;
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
    lf_result vr = lf_scene_validate_terrain(desc->scene, desc->terrain, "scene", err, sizeof err);
    if (vr) {
        lf_log(&ctx->log, LF_LOG_ERROR, "%s", err);
        return vr;
    }
    lf_sim *sim = calloc(1, sizeof *sim);
    if (!sim)
        return LF_ERROR_OUT_OF_MEMORY;
    sim->ctx = ctx;
    sim->scene = *desc->scene;
    lf_scene_resolve(&sim->scene); /* the scene's zero-means-default values, as setup_params reads them */
    sim->terrain = *desc->terrain;
    sim->terrain.crs = NULL; /* the host's; the simulation needs no CRS */
    size_t n = (size_t)sim->terrain.nx * sim->terrain.ny;
    sim->terrain.z = malloc(n * sizeof(float));
    lf_result r = LF_ERROR_OUT_OF_MEMORY;
    if (!sim->terrain.z)
        goto fail;
    memcpy(sim->terrain.z, desc->terrain->z, n * sizeof(float));
    if ((r = fill_nodata(&sim->terrain))) {
        lf_log(&ctx->log, LF_LOG_ERROR, "terrain: every cell is NODATA");
        goto fail;
    }
    if ((r = setup_params(sim)))
        goto fail;
    sim->n_step = lf_sim_build_step(&sim->params, sim->step);
    /* LAVAFLOW_FULL_BARRIERS=1: a full barrier after every dispatch, to
     * measure what the narrow ones save (docs/BENCHMARKS.md) */
    const char *fb = getenv("LAVAFLOW_FULL_BARRIERS");
    sim->narrow_barriers = !(fb && fb[0] == '1');
    sim->profile = desc->profile && ctx->timestamps;
    if ((r = create_buffers(sim)) || (r = create_pipelines(sim)) || (r = record_batches(sim)) ||
        (r = init_device_state(sim)))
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
            ctx->vk.vkDestroyQueryPool(ctx->device, sim->queries, NULL);
        for (int i = 0; i < LF_PASS_COUNT; i++)
            if (sim->pipe[i])
                ctx->vk.vkDestroyPipeline(ctx->device, sim->pipe[i], NULL);
        if (sim->dpool)
            ctx->vk.vkDestroyDescriptorPool(ctx->device, sim->dpool, NULL);
        if (sim->layout)
            ctx->vk.vkDestroyPipelineLayout(ctx->device, sim->layout, NULL);
        if (sim->dsl)
            ctx->vk.vkDestroyDescriptorSetLayout(ctx->device, sim->dsl, NULL);
        if (sim->surface_dsl)
            ctx->vk.vkDestroyDescriptorSetLayout(ctx->device, sim->surface_dsl, NULL);
        lf_image_destroy(ctx, &sim->surface);
        lf_image_destroy(ctx, &sim->flow);
        for (int b = 0; b < LF_NUM_BINDINGS; b++)
            lf_buffer_destroy(ctx, &sim->buf[b]);
        lf_buffer_destroy(ctx, &sim->staging);
    }
    free(sim->terrain.z);
    free(sim->host_p);
    free(sim->host_hl);
    free(sim->host_field);
    free(sim);
    *psim = NULL;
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

/* One simulation's advance to t_s: segments that end at each hazard sample
 * time on the way (a sample there) and at t_s, each a series of batches. */
typedef struct advance_run {
    lf_sim *sim;
    double t_s;
    double target;         /* the current segment's end */
    bool hazard;           /* it ends in a hazard sample */
    bool running;          /* its batches are under way */
    bool done;
    bool pending;          /* submitted, and the wait for it has not returned VK_SUCCESS */
    uint32_t steps_before; /* before the last batch: the step count, */
    uint32_t iters_before, retries_before; /* the implicit iterations and retries */
    VkFence fence;
} advance_run;

static void next_segment(advance_run *a)
{
    lf_sim *sim = a->sim;
    double every = sim->scene.hazard.interval_s, tk = (double)sim->hazard_k * every;
    a->hazard = sim->params.hazard && every > 0 && tk <= a->t_s;
    a->target = a->hazard ? tk : a->t_s;
}

/* The end of a segment: its hazard sample and the next segment, or done. */
static lf_result end_segment(advance_run *a)
{
    a->running = false;
    if (!a->hazard) {
        a->done = true;
        return LF_SUCCESS;
    }
    lf_result r = hazard_sample(a->sim);
    a->sim->hazard_k++;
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
    /* solves: the steps taken, the attempts refused and one that ran out of
     * the recorded iterations (the batch then idled: it goes on) */
    bool ran_out = st->imp_short != 0;
    lf_result r = adapt_imp_budget(sim, st, st->steps - a->steps_before + st->imp_retries - a->retries_before + ran_out,
                                   st->imp_iters - a->iters_before);
    if (r || ran_out) {
        sim->state = *st;
        return r;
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
        VK_CHECK(ctx, ctx->vk.vkCreateFence(ctx->device, &fci, NULL, &a[i].fence));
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
                r->sim->refreshed = false;
                r->sim->surface_fresh = false;
                r->running = true;
            }
            if (!r->running)
                continue;
            lf_sim *sim = r->sim;
            SimState *st = sim->buf[LF_B_STATE].map;
            r->steps_before = st->steps, r->iters_before = st->imp_iters, r->retries_before = st->imp_retries;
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
            ctx->vk.vkDestroyFence(ctx->device, a[i].fence, NULL);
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

/* The output refresh (lf_sim_record_refresh: sort, thickness into scratch,
 * active tiles, field, and the surface once drawn); then read back the
 * particles, their (h, l) and the field. */
static lf_result refresh(lf_sim *sim)
{
    if (sim->refreshed)
        return LF_SUCCESS;
    VkCommandBuffer cmd;
    lf_result r = lf_cmd_begin(sim->ctx, &cmd);
    if (r)
        return r;
    lf_sim_record_refresh(sim, cmd);
    if ((r = lf_cmd_submit_wait(sim->ctx, cmd)))
        return r;
    if ((r = lf_sim_read_state(sim)))
        return r;
    uint32_t n = sim->state.count;
    size_t nt = (size_t)sim->params.tnx * sim->params.tny;
    free(sim->host_p);
    free(sim->host_hl);
    sim->host_p = malloc((n ? n : 1) * sizeof(Particle));
    sim->host_hl = malloc((n ? n : 1) * 4 * sizeof(float));
    if (!sim->host_field)
        sim->host_field = malloc(nt * 2 * sizeof(float));
    if (!sim->host_p || !sim->host_hl || !sim->host_field)
        return LF_ERROR_OUT_OF_MEMORY;
    if (n && ((r = lf_sim_download(sim, LF_B_P_IN, 0, (VkDeviceSize)n * sizeof(Particle), sim->host_p)) ||
              (r = lf_sim_download(sim, LF_B_GRAD, 0, (VkDeviceSize)n * 16, sim->host_hl))))
        return r;
    if ((r = lf_sim_download(sim, LF_B_FIELD, 0, nt * 2 * sizeof(float), sim->host_field)))
        return r;
    sim->refreshed = true;
    return LF_SUCCESS;
}

/* Volumes per ledger entry: particle counts per GPU vent times its particle volume. */
static void fill_ledger(const lf_sim *sim, const SimState *st, lf_stats *stats)
{
    for (uint32_t v = 0; v < sim->n_gpu_vents; v++) {
        double v0 = sim->params.vents[v].v0;
        stats->emitted_m3 += st->emitted[v] * v0;
        stats->outflow_m3 += st->outflow[v] * v0;
        stats->solidified_m3 += st->solidified[v] * v0;
        stats->capped_m3 += st->capped[v] * v0;
    }
    stats->min_dt_s = st->steps ? st->min_dt : 0;
    stats->last_dt_s = st->dt;
    stats->implicit_iterations = st->imp_iters;
    stats->implicit_last_iterations = st->imp_last;
    stats->implicit_retries = st->imp_retries;
}

lf_result lf_sim_read(lf_sim *sim, lf_stats *stats, lf_particle *particles, uint32_t max_particles, uint32_t *n_particles)
{
    if (!sim)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result r = refresh(sim);
    if (r)
        return r;
    const SimState *st = &sim->state;
    uint32_t n = st->count;
    if (n_particles)
        *n_particles = n;
    if (particles)
        for (uint32_t i = 0; i < n && i < max_particles; i++) {
            const Particle *p = &sim->host_p[i];
            particles[i] = (lf_particle){ p->x, p->y, p->V, sim->host_hl[4 * i], p->T, p->ux, p->uy, sim->host_hl[4 * i + 1],
                                          p->id, (uint32_t)sim->gpu_vent_scene[p->meta & LF_META_VENT_MASK] };
        }
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->t_s = st->t;
        stats->steps = st->steps;
        stats->particles = n;
        for (uint32_t i = 0; i < n; i++) {
            const Particle *p = &sim->host_p[i];
            stats->lava_m3 += p->V;
            double h = sim->host_hl[4 * i], sp = hypot(p->ux, p->uy);
            if (h > stats->max_thickness_m)
                stats->max_thickness_m = h;
            if (sp > stats->max_speed_ms)
                stats->max_speed_ms = sp;
        }
        fill_ledger(sim, st, stats);
    }
    return LF_SUCCESS;
}

lf_result lf_sim_poll(lf_sim *sim, lf_stats *stats)
{
    if (!sim || !stats)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result r = lf_sim_read_state(sim); /* the state buffer is mapped: a copy, no submission */
    if (r)
        return r;
    memset(stats, 0, sizeof *stats);
    stats->t_s = sim->state.t;
    stats->steps = sim->state.steps;
    stats->particles = sim->state.count;
    fill_ledger(sim, &sim->state, stats);
    /* the live volume from the ledger; thickness and speed need a read-back */
    stats->lava_m3 = stats->emitted_m3 - stats->outflow_m3 - stats->solidified_m3;
    return LF_SUCCESS;
}

lf_result lf_sim_set_vent_position(lf_sim *sim, int vent, double x_m, double y_m)
{
    if (!sim)
        return LF_ERROR_INVALID_ARGUMENT;
    if (vent < 0 || vent >= sim->scene.n_vents || !(x_m >= 0 && x_m <= sim->params.width) ||
        !(y_m >= 0 && y_m <= sim->params.height)) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_set_vent_position: vent %d at (%g, %g) m: %s", vent, x_m, y_m,
               vent < 0 || vent >= sim->scene.n_vents ? "no such vent" : "outside the terrain");
        return LF_ERROR_INVALID_ARGUMENT;
    }
    sim->scene.vents[vent].x_m = x_m;
    sim->scene.vents[vent].y_m = y_m;
    lf_result r = LF_SUCCESS;
    for (uint32_t g = 0; g < sim->n_gpu_vents && !r; g++)
        if (sim->gpu_vent_scene[g] == vent) {
            sim->params.vents[g].x = (float)x_m;
            sim->params.vents[g].y = (float)y_m;
            r = lf_sim_upload(sim, LF_B_PARAMS, offsetof(SimParams, vents) + g * sizeof(LfVent), 2 * sizeof(float),
                              &sim->params.vents[g].x); /* x, y lead LfVent */
        }
    return r;
}

lf_result lf_sim_read_field(lf_sim *sim, lf_field field, float *out)
{
    if (!sim || !out || field < LF_FIELD_THICKNESS || field > LF_FIELD_INUNDATED)
        return LF_ERROR_INVALID_ARGUMENT;
    size_t nt = (size_t)sim->params.tnx * sim->params.tny;
    if (field >= LF_FIELD_MAX_THICKNESS) {
        if (!sim->params.hazard) {
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_read_field: hazard fields need [hazard] outputs = on");
            return LF_ERROR_INVALID_ARGUMENT;
        }
        /* the refresh samples the hazard fields at the current time */
        lf_result r = refresh(sim);
        float *hz = r ? NULL : malloc(nt * 2 * sizeof(float));
        if (!r && !hz)
            r = LF_ERROR_OUT_OF_MEMORY;
        if (!r)
            r = lf_sim_download(sim, LF_B_HAZARD, 0, nt * 2 * sizeof(float), hz);
        for (size_t k = 0; !r && k < nt; k++) {
            float a = hz[2 * k + 1];
            out[k] = field == LF_FIELD_MAX_THICKNESS ? fmaxf(hz[2 * k], 0.0f)
                     : field == LF_FIELD_ARRIVAL     ? (a >= 0 ? a : NAN)
                                                     : (a >= 0 ? 1.0f : 0.0f);
        }
        free(hz);
        return r;
    }
    if (field == LF_FIELD_TERRAIN)
        return lf_sim_download(sim, LF_B_TERRAIN, 0, nt * sizeof(float), out);
    if (field == LF_FIELD_DEPOSIT) {
        if (!sim->params.solidify) {
            memset(out, 0, nt * sizeof(float));
            return LF_SUCCESS;
        }
        return lf_sim_download(sim, LF_B_DEPOSIT, 0, nt * sizeof(float), out);
    }
    lf_result r = refresh(sim);
    if (r)
        return r;
    for (size_t k = 0; k < nt; k++) {
        float h = sim->host_field[2 * k];
        out[k] = field == LF_FIELD_THICKNESS ? h : (h > 0 ? sim->host_field[2 * k + 1] : NAN);
    }
    return LF_SUCCESS;
}

lf_result lf_sim_read_thickness(lf_sim *sim, float *out)
{
    return lf_sim_read_field(sim, LF_FIELD_THICKNESS, out);
}

bool lf_sim_profiling(const lf_sim *sim)
{
    return sim && sim->profile;
}

void lf_sim_profile_reset(lf_sim *sim)
{
    if (!sim)
        return;
    memset(sim->prof_ns, 0, sizeof sim->prof_ns);
    memset(sim->prof_calls, 0, sizeof sim->prof_calls);
    sim->prof_step0 = sim->state.steps;
}

uint32_t lf_sim_passes(const lf_sim *sim, lf_pass_report *out, uint32_t max)
{
    if (!sim)
        return 0;
    lf_pass_report tmp[LF_PASS_COUNT];
    uint32_t n = 0, steps = sim->state.steps - sim->prof_step0;
    bool seen[LF_PASS_COUNT] = { false };
    for (int j = 0; j < sim->n_step; j++) { /* in the step's order */
        lf_pass_id id = sim->step[j].id;
        if (seen[id])
            continue;
        seen[id] = true;
        /* dispatches recorded per step: the iterations' vary with the budget */
        uint64_t calls = sim->prof_calls[id];
        uint32_t per = 0;
        for (int k = 0; k < sim->n_bstep; k++)
            per += sim->bstep[k].id == id;
        tmp[n++] = (lf_pass_report){ .name = lf_pass_table[id].name,
                                     .per_step = steps && calls ? (uint32_t)((calls + steps / 2) / steps) : per,
                                     .dispatches = steps && calls ? calls : (uint64_t)per * steps,
                                     .gpu_ms = 1e-6 * sim->prof_ns[id] };
    }
    for (uint32_t k = 0; out && k < n && k < max; k++)
        out[k] = tmp[k];
    return n;
}

uint32_t lf_sim_buffers(const lf_sim *sim, lf_buffer_report *out, uint32_t max)
{
    static const char *const names[LF_NUM_BINDINGS] = {
#define LF_BUFFER(ID, name, bytes, flags) [LF_B_##ID] = #name,
#include "sim/buffers.def"
#undef LF_BUFFER
    };
    if (!sim)
        return 0;
    uint32_t n = 0;
    for (int b = 0; b < LF_NUM_BINDINGS; b++) {
        if (!sim->buf[b].buf)
            continue; /* a disabled effect's: not allocated */
        if (out && n < max)
            out[n] = (lf_buffer_report){ names[b], sim->buf[b].size };
        n++;
    }
    if (out && n < max)
        out[n] = (lf_buffer_report){ "staging", sim->staging.size };
    n++;
    if (sim->surface.image) { /* only once the scene is drawn */
        if (out && n < max)
            out[n] = (lf_buffer_report){ "surface_image", (uint64_t)sim->params.tnx * sim->params.tny * 16 };
        n++;
        if (out && n < max)
            out[n] = (lf_buffer_report){ "flow_image", (uint64_t)sim->params.tnx * sim->params.tny * 16 };
        n++;
    }
    return n;
}
