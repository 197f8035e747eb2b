/* Terrain edits (docs/METHOD.md "Terrain edits"): lf_sim_record_terrain_edit
 * records the edit's parameters (vkCmdUpdateBuffer into the edit buffer) and
 * the LF_SEQ_EDIT rows of src/sim/passes.def into the host's command buffer:
 * edit_plan sizes the dispatches from the host's texel box, terrain_edit
 * applies the op on that box and marks the tiles it changed, and
 * terrain_gradient recomputes the corners whose stencil it touched. The cost
 * follows the edited area, not the map. Nothing here submits except
 * lf_sim_terrain_edit. */
#include <math.h>
#include <string.h>
#include "sim/sim_internal.h"

_Static_assert(LF_EDIT_GPU_POINTS == LF_MAX_EDIT_POINTS, "edit points");
_Static_assert(LF_ESHAPE_DISC == LF_EDIT_DISC && LF_ESHAPE_BOX == LF_EDIT_BOX && LF_ESHAPE_LINE == LF_EDIT_LINE, "edit shapes");
_Static_assert(LF_EOP_RAISE == LF_EDIT_RAISE && LF_EOP_LOWER == LF_EDIT_LOWER && LF_EOP_SET == LF_EDIT_SET &&
                   LF_EOP_CARVE == LF_EDIT_CARVE && LF_EOP_BUILD == LF_EDIT_BUILD,
               "edit ops");

/* The texels whose centres (i + 0.5) cell lie in [lo, hi], one more on each
 * side for rounding, clipped to [0, n - 1]; false when none. */
static bool texel_span(double lo, double hi, double cell, uint32_t n, uint32_t *a, uint32_t *b)
{
    double i0 = ceil(lo / cell - 0.5) - 1, i1 = floor(hi / cell - 0.5) + 1;
    if (!(i1 >= 0) || !(i0 <= (double)n - 1) || i0 > i1)
        return false;
    *a = i0 < 0 ? 0u : (uint32_t)i0;
    *b = i1 > (double)n - 1 ? n - 1 : (uint32_t)i1;
    return true;
}

bool lf_sim_edit_gpu(const SimParams *p, const lf_terrain_edit *e, LfEdit *out, const char **why)
{
    *why = NULL;
    memset(out, 0, sizeof *out);
    if (e->shape < LF_EDIT_DISC || e->shape > LF_EDIT_LINE)
        return *why = "unknown shape", false;
    if (e->op < LF_EDIT_RAISE || e->op > LF_EDIT_BUILD)
        return *why = "unknown op", false;
    if (e->shape == LF_EDIT_LINE ? e->n_points < 2 || e->n_points > LF_MAX_EDIT_POINTS : e->n_points != 1)
        return *why = e->shape == LF_EDIT_LINE ? "a line needs 2 to 16 points" : "a disc or box needs 1 point (its centre)", false;
    for (int k = 0; k < e->n_points; k++)
        if (!isfinite(e->points_m[k][0]) || !isfinite(e->points_m[k][1]))
            return *why = "points must be finite", false;
    if (!(e->radius_m >= 0) || !(e->width_m >= 0) || !(e->length_m >= 0) || !(e->falloff_m >= 0) ||
        !isfinite(e->radius_m) || !isfinite(e->width_m) || !isfinite(e->length_m) || !isfinite(e->falloff_m))
        return *why = "radius, width, length and falloff must be finite and >= 0", false;
    if (!isfinite(e->height_m) || !isfinite(e->angle_deg))
        return *why = "height and angle must be finite", false;
    double reach[2], lo[2], hi[2];
    double a = e->angle_deg * (3.14159265358979323846 / 180.0), ca = cos(a), sa = sin(a);
    if (e->shape == LF_EDIT_DISC) {
        reach[0] = reach[1] = e->radius_m;
    } else if (e->shape == LF_EDIT_BOX) {
        reach[0] = 0.5 * (fabs(ca) * e->length_m + fabs(sa) * e->width_m);
        reach[1] = 0.5 * (fabs(sa) * e->length_m + fabs(ca) * e->width_m);
    } else {
        reach[0] = reach[1] = 0.5 * e->width_m;
    }
    for (int c = 0; c < 2; c++) {
        lo[c] = hi[c] = e->points_m[0][c];
        for (int k = 1; k < e->n_points; k++) {
            lo[c] = fmin(lo[c], e->points_m[k][c]);
            hi[c] = fmax(hi[c], e->points_m[k][c]);
        }
        lo[c] -= reach[c] + e->falloff_m;
        hi[c] += reach[c] + e->falloff_m;
    }
    if (!texel_span(lo[0], hi[0], p->tcell, p->tnx, &out->box[0], &out->box[2]) ||
        !texel_span(lo[1], hi[1], p->tcell, p->tny, &out->box[1], &out->box[3]))
        return false; /* wholly outside the terrain */
    out->shape = (uint32_t)e->shape;
    out->op = (uint32_t)e->op;
    out->n_points = (uint32_t)e->n_points;
    out->radius = (float)e->radius_m;
    out->half_width = (float)(0.5 * e->width_m);
    out->half_length = (float)(0.5 * e->length_m);
    out->cos_a = (float)ca;
    out->sin_a = (float)sa;
    out->height = (float)e->height_m;
    out->falloff = (float)e->falloff_m;
    for (int k = 0; k < e->n_points; k++) {
        out->pts[2 * k] = (float)e->points_m[k][0];
        out->pts[2 * k + 1] = (float)e->points_m[k][1];
    }
    return true;
}

lf_result lf_sim_record_terrain_edit(lf_sim *sim, void *cmd, const lf_terrain_edit *edit)
{
    if (!sim || !cmd || !edit) {
        if (sim)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_record_terrain_edit: NULL command buffer or edit");
        return LF_ERROR_INVALID_ARGUMENT;
    }
    LfEdit g;
    const char *why;
    if (!lf_sim_edit_gpu(&sim->params, edit, &g, &why)) {
        if (!why)
            return LF_SUCCESS; /* outside the terrain: nothing changes */
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_record_terrain_edit: %s", why);
        return LF_ERROR_INVALID_ARGUMENT;
    }
    lf_pass_call calls[LF_MAX_STEP_CALLS];
    int n = lf_sim_build_edit(&sim->params, calls);
    for (int k = 0; k < n; k++) { /* on first use; no device work */
        lf_result r = lf_sim_create_pipeline(sim, calls[k].id);
        if (r)
            return r;
    }
    lf_context *ctx = sim->ctx;
    VkCommandBuffer cb = (VkCommandBuffer)cmd;
    /* Earlier commands (any stage) are done with the edit buffer, the terrain,
     * the state and the dispatch sizes before the update and the passes. */
    lf_cmd_memory_barrier(ctx, cb, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT |
                              VK_ACCESS_TRANSFER_WRITE_BIT);
    ctx->vk.vkCmdUpdateBuffer(cb, sim->buf[LF_B_EDIT].buf, 0, sizeof g, &g);
    lf_cmd_memory_barrier(ctx, cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                          VK_ACCESS_SHADER_READ_BIT);
    lf_sim_record(sim, cb, sim->parity, calls, n, LF_MODE_STEP);
    /* the terrain changed: the next read refreshes, the next surface recording rebuilds */
    sim->refreshed = false;
    sim->surface_fresh = false;
    return LF_SUCCESS;
}

lf_result lf_sim_terrain_edit(lf_sim *sim, const lf_terrain_edit *edit)
{
    if (!sim || !edit)
        return LF_ERROR_INVALID_ARGUMENT;
    LfEdit g;
    const char *why;
    if (!lf_sim_edit_gpu(&sim->params, edit, &g, &why)) { /* nothing to submit */
        if (why)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_terrain_edit: %s", why);
        return why ? LF_ERROR_INVALID_ARGUMENT : LF_SUCCESS;
    }
    VkCommandBuffer cmd;
    lf_result r = lf_cmd_begin(sim->ctx, &cmd);
    if (r)
        return r;
    r = lf_sim_record_terrain_edit(sim, cmd, edit);
    lf_result w = lf_cmd_submit_wait(sim->ctx, cmd);
    return r ? r : w;
}
