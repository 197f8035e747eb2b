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
    p->well_balanced = sc->numerics.well_balanced;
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
    /* the initial lava: a GPU vent that emits nothing, whose particles
     * creation uploads (one volume each, so the ledger counts them too) */
    if (sim->init_n) {
        if (nv >= LF_MAX_GPU_VENTS) {
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "[initial] thickness: too many vents: at most %d releases and effusions with it",
                   LF_MAX_GPU_VENTS - 1);
            return LF_ERROR_LIMIT;
        }
        p->vents[nv] = (LfVent){ .temperature = (float)sc->initial.temperature_k, .v0 = (float)sim->init_v0, .placed = 1 };
        sim->gpu_vent_scene[nv] = -1;
        for (uint32_t k = 0; k < sim->init_n; k++) {
            Particle *q = &sim->init_p[k];
            q->meta = nv, q->T = p->vents[nv].temperature, q->l = q->l_want = p->l_ref;
        }
        nv++;
    }
    p->n_vents = nv;
    sim->n_gpu_vents = nv;
    return LF_SUCCESS;
}

/* The initial thickness as particles of one volume V0 = V / N, V the
 * grid's integral sum h c^2 (exact: N V0 = V) and N about the lava's area
 * over spacing^2 (one particle per spacing^2 where the thickness is the
 * mean). The grid is taken in blocks about a spacing wide (single cells
 * where the cells are wider): each block's share sum h c^2 / V0, rounded with
 * the remainder carried on to the next block (error diffusion in row order),
 * so thin lava holds fewer particles and the SPH thickness follows the grid.
 * k particles in a block sit on an m x m lattice where k = m^2 (one in each
 * cell of a grid on the particle spacing), its alternate rows shifted by half
 * its spacing, else on the R2 sequence over it; in a block on the lava's
 * edge, at its lava cells in turn, each at its R2 point inside its cell (so
 * two particles of one cell never coincide). The stagger: a square lattice
 * rearranges as soon as it moves, and that transient yields a Bingham block
 * throughout and drains it (test_validation `dam`: rms distance +11.5 % and +6.8 % from a
 * square lattice, +0.5 % and +0.8 % staggered). */
lf_result lf_sim_initial_particles(lf_sim *sim, const lf_heightmap *given)
{
    lf_heightmap read = { 0 };
    const lf_heightmap *g = given;
    lf_result r = LF_SUCCESS;
    char err[LF_PATH_MAX + 256];
    if (!g) {
        if ((r = lf_initial_thickness_read(&sim->scene, &read, err, sizeof err))) {
            lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s", err);
            return r;
        }
        if (!read.z)
            return LF_SUCCESS;
        g = &read;
    }
    const char *name = given ? "lf_sim_desc.initial_thickness" : sim->scene.initial.thickness;
    const lf_heightmap *t = &sim->terrain;
    double c = g->cell_m, ox = g->xll - t->xll, oy = g->yll - t->yll, W = t->nx * t->cell_m, H = t->ny * t->cell_m;
    double V = 0, A = 0;
    if ((r = lf_initial_check(g, t, name, &V, &A, err, sizeof err))) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s", err);
        if (given && r == LF_ERROR_FORMAT)
            r = LF_ERROR_INVALID_ARGUMENT;
        goto done;
    }
    double s = sim->scene.numerics.particle_spacing_m;
    double n_want = fmax(1, round(A / (s * s)));
    if (n_want + 1 > sim->scene.numerics.max_particles) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR,
               "%s: [initial] thickness: %.0f m2 of lava at a spacing of %g m is about %.0f particles, more than [numerics] "
               "max_particles (%u)", name, A, s, n_want, sim->scene.numerics.max_particles);
        r = LF_ERROR_LIMIT;
        goto done;
    }
    double v0 = V / n_want, carry = 0;
    uint32_t cap = (uint32_t)n_want + 1, n = 0;
    Particle *pp = calloc(cap, sizeof *pp);
    if (!pp) {
        r = LF_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    double box[4] = { INFINITY, INFINITY, -INFINITY, -INFINITY };
    int bs = c < s ? (int)fmax(1, floor(s / c + 0.5)) : 1; /* cells per block side: a block about a spacing wide */
    for (int J = 0; J < g->ny; J += bs)
        for (int I = 0; I < g->nx; I += bs) {
            int i1 = I + bs < g->nx ? I + bs : g->nx, j1 = J + bs < g->ny ? J + bs : g->ny, lava = 0;
            double Vb = 0;
            for (int j = J; j < j1; j++)
                for (int i = I; i < i1; i++) {
                    float h = g->z[(size_t)j * g->nx + i];
                    if (h > 0)
                        Vb += h * c * c, lava++;
                }
            if (!lava)
                continue;
            double want = carry + Vb / v0, kk = floor(want + 0.5);
            uint32_t k = kk > cap - n ? cap - n : (uint32_t)kk;
            carry = want - k;
            bool full = lava == (i1 - I) * (j1 - J);
            int m = (int)lround(sqrt((double)k));
            for (uint32_t q = 0; q < k; q++) {
                double u, v, x, y;
                if (full && (uint32_t)(m * m) == k) {
                    uint32_t row = (uint32_t)(J / bs) * (uint32_t)m + q / (uint32_t)m; /* the lattice's row */
                    u = ((q % (uint32_t)m) + (row % 2 ? 0.75 : 0.25)) / m, v = ((q / (uint32_t)m) + 0.5) / m;
                } else { /* R2: the plastic number's (1/g, 1/g^2) */
                    u = fmod(0.5 + (q + 1) * 0.7548776662466927, 1.0), v = fmod(0.5 + (q + 1) * 0.5698402909980532, 1.0);
                }
                if (full) { /* over the block */
                    x = ox + (I + u * (i1 - I)) * c, y = oy + (J + v * (j1 - J)) * c;
                } else { /* a block on the lava's edge: in its lava cells, in turn */
                    int want_cell = (int)((uint64_t)q * (uint32_t)lava / k), seen = 0;
                    x = y = 0;
                    for (int j = J; j < j1; j++)
                        for (int i = I; i < i1; i++)
                            if (g->z[(size_t)j * g->nx + i] > 0 && seen++ == want_cell)
                                x = ox + (i + u) * c, y = oy + (j + v) * c; /* R2: apart within the cell */
                }
                x = fmin(fmax(x, 0), W * 0.99999), y = fmin(fmax(y, 0), H * 0.99999);
                pp[n] = (Particle){ .x = (float)x, .y = (float)y, .id = n }; /* T, l, meta: lf_sim_setup_params */
                box[0] = fmin(box[0], x), box[1] = fmin(box[1], y), box[2] = fmax(box[2], x), box[3] = fmax(box[3], y);
                n++;
            }
        }
    /* n >= 1: the shares add up to n_want >= 1 and the carry stays in [-1/2, 1/2) */
    sim->init_v0 = V / n; /* N V0 = V, whatever the rounding left */
    for (uint32_t k = 0; k < n; k++)
        pp[k].V = (float)sim->init_v0;
    sim->init_p = pp;
    sim->init_n = n;
    memcpy(sim->init_box, box, sizeof box);
done:
    lf_heightmap_free(&read);
    return r;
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
