/* lf_sim's read-back: the output refresh and what it reads (particles,
 * fields, hazard fields), the ledger and stats, the per-pass report and the
 * buffer report. Every call here submits and waits, except lf_sim_poll and
 * the reports. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "sim/sim_internal.h"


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
    stats->implicit_steps = st->imp_steps;
    stats->stopped = st->stopped != 0;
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

void lf_sim_stats_from_state(const lf_sim *sim, const SimState *st, lf_stats *stats)
{
    memset(stats, 0, sizeof *stats);
    stats->t_s = st->t;
    stats->steps = st->steps;
    stats->particles = st->count;
    fill_ledger(sim, st, stats);
    /* the live volume from the ledger; thickness and speed need a read-back */
    stats->lava_m3 = stats->emitted_m3 - stats->outflow_m3 - stats->solidified_m3;
}

lf_result lf_sim_poll(lf_sim *sim, lf_stats *stats)
{
    if (!sim || !stats)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result r = lf_sim_read_state(sim); /* the state buffer is mapped: a copy, no submission */
    if (r)
        return r;
    lf_sim_stats_from_state(sim, &sim->state, stats);
    return LF_SUCCESS;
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
#define LF_BUFFER(ID, name, bytes, flags, type, member, qualifiers) [LF_B_##ID] = #name,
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
