/* lf_sim's parameters: the scene translated into SimParams (the GPU's
 * read-only parameters) and GPU vents, the terrain's NODATA fill, and vent
 * changes at run time. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "sim/sim_internal.h"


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
