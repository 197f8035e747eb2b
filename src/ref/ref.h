/* Plain-C reference of every simulation pass, written for clarity: the GPU
 * passes are tested against it on small inputs, and the benchmark times it as
 * the single-threaded baseline. Kernel formulas come from the same header
 * as the shaders (lf_kernels.h); the loops here are independent. */
#ifndef LF_REF_H
#define LF_REF_H

#include <stdint.h>
#include "lf_shared.h"

typedef struct lf_ref {
    const SimParams *prm;
    SimState st;          /* grid levels, t, dt, counters */
    const float *terrain; /* tnx * tny */
    float *tgrad;         /* (tnx+1)(tny+1) x 2 */
    Particle *p;          /* sorted particles, count */
    uint32_t count;
    uint32_t *cell_start; /* st.ncells + 2 */
    float *aux;           /* 2 per particle */
    float *grad;          /* 4 per particle */
    float *vel;           /* 4 per particle: u, v, dt bound, new temperature */
} lf_ref;

/* The box of the live particles (x0, y0, x1, y1), as advect and emit grow it;
 * x0 > x1 when there are none. */
void lf_ref_box(const Particle *p, uint32_t n, float box[4]);
/* The neighbour grid's levels as step_begin lays them over the live
 * particles' box (NULL or empty: the whole terrain), from st->lhist and
 * st->lmax_bits (as the last thickness pass left them; then reset). */
void lf_ref_grid_size(const SimParams *prm, const float box[4], SimState *st);
/* Stable counting sort by cell: out[k] = in[idx[k]], dead particles dropped.
 * Fills cell_start (st->ncells + 2) and sorted_idx (n_all). Returns live count. */
uint32_t lf_ref_sort(const SimParams *prm, const SimState *st, const Particle *in, uint32_t n_all,
                     Particle *out, uint32_t *cell_start, uint32_t *sorted_idx);
void lf_ref_terrain_gradient(const SimParams *prm, const float *terrain, float *tgrad);
/* One thickness fixed-point pass (arg as in thickness.comp); with arg 1 writes
 * p.h, p.l and p.l_want and fills st.lhist / st.lmax_bits for the next grid. */
void lf_ref_thickness(lf_ref *r, uint32_t arg);
void lf_ref_gradient(lf_ref *r);
/* Returns the minimum dt bound. */
float lf_ref_velocity(lf_ref *r);
void lf_ref_advect(lf_ref *r, float dt);
/* Heat over r->st.dt: new temperatures into vel[4i+3], solid particles
 * flagged (with solidify on). Returns the number flagged. */
uint32_t lf_ref_heat(lf_ref *r);
/* Adds the solid particles' volumes to terrain and deposit (tnx * tny). */
void lf_ref_deposit(const lf_ref *r, float *terrain, float *deposit);
/* Thickness and temperature per texel (2 floats). */
void lf_ref_field(const lf_ref *r, const float *hl, float *field);
float lf_ref_rate_integral(const LfVent *v, float a, float b);

#endif
