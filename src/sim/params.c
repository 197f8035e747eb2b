/* lf_sim's parameters: the scene translated into SimParams (the GPU's
 * read-only parameters) and GPU vents, the terrain's NODATA fill, and vent
 * changes at run time. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io/scene.h"
#include "sim/sim_internal.h"
#include "lf_kernels.h"


/* NODATA holes are filled by repeated averaging of valid neighbours, so the
 * terrain under them is smooth and the gradient finite. */
lf_result lf_sim_fill_nodata(lf_heightmap *hm)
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

/* The GPU's mirrors of the public enums (lf_shared.h): lf_sim_setup_params and the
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

/* A GPU effusion vent's schedule from its scene vent: the window, the
 * constant rate and the rate table (at most LF_MAX_GPU_RATE_POINTS). */
static void gpu_vent_schedule(LfVent *g, const lf_vent_desc *v)
{
    g->start = (float)v->start_s;
    g->stop = isinf(v->stop_s) ? 3.0e38f : (float)v->stop_s;
    g->rate = (float)v->rate_m3s;
    g->n_points = (uint32_t)(v->n_rate_points < LF_MAX_GPU_RATE_POINTS ? v->n_rate_points : LF_MAX_GPU_RATE_POINTS);
    for (uint32_t k = 0; k < g->n_points; k++) {
        g->table_t[k] = (float)v->rate_t_s[k];
        g->table_q[k] = (float)v->rate_q_m3s[k];
    }
}

/* A fissure's polyline about its centroid (which the vent's x, y place),
 * with the length along it to each vertex. */
static void gpu_vent_line(LfVent *g, const lf_vent_desc *v)
{
    _Static_assert(LF_MAX_GPU_LINE_POINTS == LF_MAX_FISSURE_POINTS, "a fissure's vertices fit a GPU vent");
    if (v->shape != LF_VENT_FISSURE || v->n_points < 2)
        return;
    double c[2];
    lf_fissure_centroid(v, c);
    g->n_line = (uint32_t)v->n_points;
    g->width = (float)v->width_m;
    double cum = 0;
    for (uint32_t k = 0; k < g->n_line; k++) {
        g->line[2 * k] = (float)(v->points_m[k][0] - c[0]);
        g->line[2 * k + 1] = (float)(v->points_m[k][1] - c[1]);
        if (k > 0)
            cum += hypot((double)g->line[2 * k] - g->line[2 * k - 2], (double)g->line[2 * k + 1] - g->line[2 * k - 1]);
        g->line_cum[k] = (float)cum;
    }
}

lf_result lf_sim_setup_params(lf_sim *sim)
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
    p->self_eps = sc->numerics.thickness_correction ? (float)lf_wendland_self_eps(eta) : 0.0f;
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
    p->crust = sc->effects.thermal && th->crust;
    p->cfl = (float)sc->numerics.cfl;
    p->max_dt = (float)sc->numerics.max_dt_s;
    p->fixed_dt = (float)sc->numerics.fixed_dt_s;
    p->fixed_steps = sc->numerics.fixed_steps && sc->numerics.fixed_dt_s > 0;
    p->max_particles = sc->numerics.max_particles;
    /* auto runs the implicit integrator's passes, and imp_begin chooses each step (lf_shared.h) */
    bool auto_int = sc->numerics.integrator == LF_INTEGRATOR_AUTO;
    p->integrator = auto_int ? LF_INT_IMPLICIT : (uint32_t)sc->numerics.integrator; /* LF_INT_*: the same values */
    p->auto_ratio = auto_int ? (float)sc->numerics.auto_switch_ratio : 0.0f;
    p->imp_tol = (float)sc->numerics.implicit_tolerance;
    p->imp_max_iter = sc->numerics.implicit_max_iterations;
    p->query_slots = sim->query_slots;
    p->vents_added = sim->max_vents > (uint32_t)sc->n_vents;
    p->hazard = sc->hazard.outputs;
    p->hazard_threshold = (float)sc->hazard.threshold_m;
    p->still_speed = (float)sc->run.stop_when_still[0];
    p->still_time = (float)sc->run.stop_when_still[1];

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
            gpu_vent_line(g, v);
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
                gpu_vent_schedule(g, v);
            }
            sim->gpu_vent_scene[nv] = i;
            nv++;
        }
    }
    p->n_vents = nv;
    sim->n_gpu_vents = nv;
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
    lf_vent_state s;
    lf_sim_vent_state(sim, vent, &s);
    s.x_m = x_m;
    s.y_m = y_m;
    return lf_sim_vent_change(sim, vent, &s);
}

/* ---------------------------------------------------------------- vent control */

/* The scene vent's effusion GPU vent, or -1. */
static int effusion_of(const lf_sim *sim, int vent)
{
    for (uint32_t g = 0; g < sim->n_gpu_vents; g++)
        if (sim->gpu_vent_scene[g] == vent && sim->params.vents[g].release_n == 0)
            return (int)g;
    return -1;
}

lf_result lf_sim_vent_state(const lf_sim *sim, int vent, lf_vent_state *out)
{
    if (!sim || !out || vent < 0 || vent >= sim->scene.n_vents)
        return LF_ERROR_INVALID_ARGUMENT;
    const lf_vent_desc *v = &sim->scene.vents[vent];
    *out = (lf_vent_state){ .on = sim->vent_on[vent], .x_m = v->x_m, .y_m = v->y_m, .radius_m = v->radius_m,
                            .rate_m3s = sim->vent_rate[vent], .temperature_k = v->temperature_k };
    return LF_SUCCESS;
}

static bool check_state(const lf_sim *sim, const char *fn, const lf_vent_state *s)
{
    const char *bad = !s                                                              ? "NULL state"
                      : !(s->x_m >= 0 && s->x_m <= sim->params.width && s->y_m >= 0 && s->y_m <= sim->params.height) ? "centre outside the terrain"
                      : !(s->radius_m > 0 && s->radius_m < 1e6)                       ? "radius_m must be > 0"
                      : !(s->temperature_k > 0 && s->temperature_k < 1e5)             ? "temperature_k must be > 0"
                      : !(s->rate_m3s < 1e9)                                          ? "rate_m3s must be finite"
                                                                                      : NULL;
    if (bad)
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: %s", fn, bad);
    return !bad;
}

/* GPU vent g takes the state (its scene vent's schedule where rate < 0),
 * recorded as an update of its parameters. */
static void record_gpu_vent(lf_sim *sim, VkCommandBuffer cmd, uint32_t g, const lf_vent_state *s, const lf_vent_desc *v)
{
    LfVent *gv = &sim->params.vents[g];
    gv->x = (float)s->x_m;
    gv->y = (float)s->y_m;
    gv->radius = (float)s->radius_m;
    gv->temperature = (float)s->temperature_k;
    if (!s->on) {
        gv->n_points = 0;
        gv->rate = 0;
    } else if (s->rate_m3s >= 0) {
        gv->n_points = 0;
        gv->rate = (float)s->rate_m3s;
        gv->start = 0;
        gv->stop = 3.0e38f;
    } else {
        gpu_vent_schedule(gv, v);
    }
    sim->ctx->vk.vkCmdUpdateBuffer(cmd, sim->buf[LF_B_PARAMS].buf, offsetof(SimParams, vents) + g * sizeof(LfVent), sizeof(LfVent), gv);
}

/* Before a parameter update: the host's and our earlier reads are done; after
 * it: the update is visible to the passes. */
static void params_barrier(const lf_context *ctx, VkCommandBuffer cmd, bool before)
{
    if (before)
        lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT,
                              VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    else
        lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                              VK_ACCESS_SHADER_READ_BIT);
}

/* A new effusion GPU vent for scene vent `vent` (its particle volume that of effusion). */
static lf_result new_effusion(lf_sim *sim, const char *fn, int vent, uint32_t *g)
{
    if (sim->n_gpu_vents >= LF_MAX_GPU_VENTS || !lf_pass_enabled(LF_PASS_EMIT, &sim->params, false)) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: vent %d: %s", fn, vent,
               sim->n_gpu_vents >= LF_MAX_GPU_VENTS ? "no room for another GPU vent (16 in all)"
                                                    : "this simulation cannot emit (no effusive vent: create it with max_vents above the scene's)");
        return LF_ERROR_LIMIT;
    }
    double s = sim->scene.numerics.particle_spacing_m;
    *g = sim->n_gpu_vents++;
    memset(&sim->params.vents[*g], 0, sizeof sim->params.vents[*g]);
    sim->params.vents[*g].v0 = (float)(s * s * sim->scene.numerics.particle_height_m);
    sim->gpu_vent_scene[*g] = vent;
    return LF_SUCCESS;
}

lf_result lf_sim_record_vent(lf_sim *sim, void *cmd, int vent, const lf_vent_state *state)
{
    static const char fn[] = "lf_sim_record_vent";
    if (!sim || !cmd || vent < 0 || vent >= sim->scene.n_vents) {
        if (sim)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: %s", fn, !cmd ? "NULL command buffer" : "no such vent");
        return LF_ERROR_INVALID_ARGUMENT;
    }
    if (!check_state(sim, fn, state))
        return LF_ERROR_INVALID_ARGUMENT;
    VkCommandBuffer cb = (VkCommandBuffer)cmd;
    int g = effusion_of(sim, vent);
    if (g < 0 && state->on && state->rate_m3s > 0) {
        uint32_t ng;
        lf_result r = new_effusion(sim, fn, vent, &ng);
        if (r)
            return r;
        g = (int)ng;
    }
    lf_vent_desc *v = &sim->scene.vents[vent];
    if (v->shape == LF_VENT_FISSURE) /* the polyline moves with its centre */
        lf_fissure_place(v, state->x_m, state->y_m, NAN, NAN);
    v->x_m = state->x_m;
    v->y_m = state->y_m;
    v->radius_m = state->radius_m;
    v->temperature_k = state->temperature_k;
    sim->vent_on[vent] = state->on;
    sim->vent_rate[vent] = state->rate_m3s;
    params_barrier(sim->ctx, cb, true);
    /* a release vent's GPU vent moves with it (its particles are out already) */
    for (uint32_t k = 0; k < sim->n_gpu_vents; k++)
        if (sim->gpu_vent_scene[k] == vent && (int)k != g) {
            sim->params.vents[k].x = (float)state->x_m;
            sim->params.vents[k].y = (float)state->y_m;
            sim->ctx->vk.vkCmdUpdateBuffer(cb, sim->buf[LF_B_PARAMS].buf, offsetof(SimParams, vents) + k * sizeof(LfVent),
                                           sizeof(LfVent), &sim->params.vents[k]);
        }
    if (g >= 0)
        record_gpu_vent(sim, cb, (uint32_t)g, state, v);
    if (sim->params.n_vents != sim->n_gpu_vents) { /* a GPU vent was added for this vent */
        sim->params.n_vents = sim->n_gpu_vents;
        sim->ctx->vk.vkCmdUpdateBuffer(cb, sim->buf[LF_B_PARAMS].buf, offsetof(SimParams, n_vents), 4, &sim->params.n_vents);
    }
    params_barrier(sim->ctx, cb, false);
    return LF_SUCCESS;
}

void lf_sim_init_added_vent(lf_sim *sim, int v)
{
    lf_vent_desc *d = &sim->scene.vents[v];
    memset(d, 0, sizeof *d);
    snprintf(d->name, sizeof d->name, "added%d", v);
    d->stop_s = INFINITY;
}

lf_result lf_sim_vent_change(lf_sim *sim, int vent, const lf_vent_state *state)
{
    VkCommandBuffer cmd;
    lf_result r = lf_cmd_begin(sim->ctx, &cmd);
    if (r)
        return r;
    r = lf_sim_record_vent(sim, cmd, vent, state);
    lf_result w = lf_cmd_submit_wait(sim->ctx, cmd);
    return r ? r : w;
}

lf_result lf_sim_record_add_vent(lf_sim *sim, void *cmd, const lf_vent_state *state, int *vent)
{
    static const char fn[] = "lf_sim_record_add_vent";
    if (!sim || !cmd || !vent) {
        if (sim)
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: NULL command buffer or vent", fn);
        return LF_ERROR_INVALID_ARGUMENT;
    }
    if (!check_state(sim, fn, state))
        return LF_ERROR_INVALID_ARGUMENT;
    if ((uint32_t)sim->scene.n_vents >= sim->max_vents) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: the simulation has its %u vents (lf_sim_desc.max_vents)", fn, sim->max_vents);
        return LF_ERROR_LIMIT;
    }
    int v = sim->scene.n_vents;
    uint32_t g;
    lf_result r = new_effusion(sim, fn, v, &g);
    if (r)
        return r;
    lf_sim_init_added_vent(sim, v);
    sim->scene.n_vents++;
    *vent = v;
    lf_vent_state s = *state;
    if (s.rate_m3s < 0)
        s.rate_m3s = 0; /* an added vent has no schedule of its own */
    return lf_sim_record_vent(sim, cmd, v, &s);
}
