/* Plain-C reference of every simulation pass, written for clarity: the GPU
 * passes are tested against it on small inputs, and the benchmark times it as
 * the single-threaded baseline. Kernel formulas come from the same header
 * as the shaders (lf_kernels.h); the loops here are independent. */
#ifndef LF_REF_H
#define LF_REF_H

#include <stdint.h>
#include "lf_shared.h"
#include "lavaflow/lavaflow.h"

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
/* mu(T) as the shaders' viscosity_at, and the Bingham plug-flow factor as
 * velocity.comp's yield_factor (0 below the yield stress). */
/* A terrain edit (lavaflow.h lf_terrain_edit; docs/METHOD.md "Terrain
 * edits") applied to every texel of terrain (tnx x tny), in double from the
 * public description; flags (NULL, or a tile per LF_TILE x LF_TILE texels)
 * gets LF_TILE_ACTIVE where a texel changed. Returns the texels changed. */
uint32_t lf_ref_terrain_edit(const SimParams *prm, const lf_terrain_edit *e, float *terrain, uint32_t *flags);
/* The edit's weight at distance d outside its shape (1 inside, smoothstep
 * falloff over falloff_m). */
double lf_ref_edit_weight(double d, double falloff);
float lf_ref_viscosity(const SimParams *prm, float T);
float lf_ref_yield_factor(const SimParams *prm, float h, const float gs[2]);
/* The Bingham flux's tangent factor 1 - xi^3 (lf_kernels.h lf_yield_tangent),
 * the implicit operator's, as implicit.glsl's imp_yield_factor. */
float lf_ref_yield_tangent(const SimParams *prm, float h, const float gs[2]);
/* The terrain gradient at (x, y), bilinear from r->tgrad's cell corners. */
void lf_ref_terrain_grad_at(const lf_ref *r, float x, float y, float g[2]);
/* The bed's part of particle pi's surface gradient as gradient.comp forms
 * it from its kernel correction L (xx, xy, yy), det L and ga = sum_j A_j
 * grad W_ij: the terrain gradient, and with prm->well_balanced where
 * det < LF_GRAD_DET_MIN, (s L + (1 - s) I) times it, s = lf_shore_share. */
void lf_ref_bed_gradient(const lf_ref *r, const Particle *pi, double det, const double L[3], const double ga[2], float g[2]);
/* One thickness fixed-point pass (arg as in thickness.comp); with arg 1 writes
 * p.h, p.l and p.l_want and fills st.lhist / st.lmax_bits for the next grid. */
void lf_ref_thickness(lf_ref *r, uint32_t arg);
void lf_ref_gradient(lf_ref *r);
/* Returns the minimum dt bound; with the implicit passes
 * (prm->integrator LF_INT_IMPLICIT, also auto) sets st.adv_bits to the
 * minimum of its advective part alone (max_dt at most). */
float lf_ref_velocity(lf_ref *r);
void lf_ref_advect(lf_ref *r, float dt);
/* Heat over r->st.dt: new temperatures into vel[4i+3], solid particles
 * flagged (with solidify on). Returns the number flagged. */
uint32_t lf_ref_heat(lf_ref *r);
/* Adds the solid particles' volumes to terrain and deposit (tnx * tny). */
void lf_ref_deposit(const lf_ref *r, float *terrain, float *deposit);
/* The output refresh's field_cover, footprint and field passes: thickness
 * and temperature per texel (2 floats); flow, unless NULL: the velocity
 * (u, v) averaged as the temperature, per texel (2 floats). hl: per particle
 * (h, l, S, -) as the refresh's GRAD; S is written (footprint.comp). */
void lf_ref_field(const lf_ref *r, float *hl, float *field, float *flow);
float lf_ref_rate_integral(const LfVent *v, float a, float b);

/* ---- The one-thread and bookkeeping passes ----
 * disp: the indirect buffer (LF_NUM_DISPATCH slots of 3 uints); a function
 * writes the slots its pass writes and leaves the rest. */
/* Texels whose centres may lie within r of (x, y), clamped to the grid
 * (texel_range in sim_common.glsl). */
void lf_ref_texel_range(const SimParams *prm, float x, float y, float r, int lo[2], int hi[2]);
/* step_begin: whether the step is active, the grid's levels over st->bbox,
 * the reductions reset (an active step), the refresh's tile scan region
 * (mode LF_MODE_REFRESH) and every dispatch size. */
void lf_ref_step_begin(const SimParams *prm, SimState *st, uint32_t mode, uint32_t *disp);
/* imp_begin: the implicit attempt's dt into st->dt, the solve's counters and
 * the dispatch sizes of its passes; with prm->auto_ratio > 0 (auto) the
 * switch rule: returns 1 when the step goes explicit (st->imp_done =
 * LF_IMP_SKIPPED, every solve pass dispatched zero), which it does when
 * the explicit bound st->dt_bits is at least auto_ratio times the implicit
 * candidate dt (fixed_dt; else st->imp_dt, the last implicit step's bound;
 * else st->adv_bits, the explicit velocity's advective bound), with fixed_dt
 * when it allows fixed_dt, and never to redo an attempt that ran out
 * (st->imp_redo). */
int lf_ref_imp_begin(const SimParams *prm, SimState *st, uint32_t *disp);
/* step_end of an explicit step (explicit, or a step lf_ref_imp_begin chose
 * explicit; an implicit step's decision is lf_ref_implicit_step's): dt from
 * st->dt_bits (or fixed_dt), the emission plan per vent (LF_MODE_RELEASE:
 * the t = 0 release) against the particle cap, and the clock. */
void lf_ref_step_end(const SimParams *prm, SimState *st, uint32_t mode, uint32_t *disp);
/* Whether the vent emits nothing from time t on (step_end's [run]
 * stop_when_still waits for every vent to be done). */
bool lf_ref_vent_done(const LfVent *vt, float t);
/* Point seq of the R2 low-discrepancy sequence in the vent's disc, or along
 * its fissure (n_line >= 2: within width / 2 of the polyline, uniform in
 * length along it), as an offset from its centre (emit's effusion
 * candidates). */
void lf_ref_r2_point(const LfVent *vt, uint32_t seq, float *dx, float *dy);
/* Effusion candidate c of sequence point seq, as an offset from the vent's
 * centre: a disc vent's first is point seq, the others that point plus one
 * within min(LF_EMIT_JITTER l_ref, radius) of it (point seq + c *
 * LF_EMIT_STRIDE of the sequence in that disc), mirrored back into the vent
 * across its rim; a fissure's, point seq + c * LF_EMIT_STRIDE. */
void lf_ref_emit_candidate(const LfVent *vt, uint32_t seq, uint32_t c, float l_ref, float *dx, float *dy);
/* emit: the planned particles into p[st->count ..), growing st->bbox;
 * effusion keeps clear of the live particles (grid's cells, their positions
 * in p: where this step moved them; grid NULL: none live) and a vent's first
 * LF_EMIT_SEEN new ones of the step of the earlier ones. */
void lf_ref_emit(const SimParams *prm, SimState *st, Particle *p, const lf_ref *grid);
/* A solid particle's deposit footprint, as heat.comp sizes it: the
 * normalisation S = sum_t W(x_t - x, r_d) cell^2 over its texels, and the
 * deposit box (texels, inclusive) grown to cover them. */
void lf_ref_footprint(const SimParams *prm, const Particle *p, float *S, uint32_t box[4]);
/* solidify_plan: the deposit and corner dispatches, st->corner0 and the
 * dirty tiles, from st->box (nothing when st->n_solid is 0). */
void lf_ref_solidify_plan(const SimParams *prm, SimState *st, uint32_t *disp);
/* tile_mark: LF_TILE_ACTIVE into flags for every tile the kernel support
 * (hl[4i + 1]) of particles 0..n-1 reaches. */
void lf_ref_tile_mark(const SimParams *prm, const Particle *p, const float *hl, uint32_t n, uint32_t *flags);
/* tile_list: the flagged tiles of st->tile_scan into list (row order; the
 * GPU's order is its atomics'), the flags aged, st->draw. Returns the count. */
uint32_t lf_ref_tile_list(const SimParams *prm, SimState *st, uint32_t *flags, uint32_t *list);
/* surface: (terrain, thickness, temperature where there is lava else 0,
 * deposit) into rgba, and (the flow's u, v where there is lava else 0, 0, 0)
 * into flow_rgba (4 per texel each), on the listed tiles' texels only. */
void lf_ref_surface(const SimParams *prm, const float *terrain, const float *field, const float *flow, const float *deposit,
                    const uint32_t *list, uint32_t nlist, float *rgba, float *flow_rgba);
/* The hazard pass on the listed tiles: hazard (max thickness, arrival) per
 * texel, -1 for never reached; a thickness above prm->hazard_threshold sets
 * an unset arrival to t. */
void lf_ref_hazard(const SimParams *prm, const float *field, const uint32_t *list, uint32_t nlist, float t,
                   float *hazard);

/* The query pass: n points xy (x, y pairs) sampled bilinearly between cell
 * centres from the field, flow, terrain and deposit (deposit NULL: none),
 * LF_QUERY_RESULT_FLOATS floats a point into out (lavaflow.h, lf_query_result). */
void lf_ref_query(const SimParams *prm, const float *field, const float *flow, const float *terrain, const float *deposit,
                  const float *xy, uint32_t n, float *out);

/* ---- Implicit thickness step (ref_implicit.c) ----
 * With h_i, mu_i, volumes and kernel radii frozen at the start of the step
 * (after the two thickness passes), the step's velocity u' and the new
 * thickness h' satisfy
 *   h'_i = h_i + dt D_i(u'),  D_i(u) = sum_j V_j (u_i - u_j) . gradW_ij
 *   u'_i = -f_i sum_k w_ik grad S'_k
 * D the rate of change of the thickness the particles have when they move
 * by dt u' (W the thickness kernel, Wendland C2, l_ij = (l_i + l_j) / 2), so
 * h' is what they realise, to first order. f_i is the Bingham factor at the
 * step's start (0: the particle stays), w_ik the velocity model's weights:
 * the lubrication mobility rho g h_i^2 / (3 mu_i) on the diagonal (local),
 * or the Shepard-normalised K0 kernel of velocity.comp (green,
 * green_series). grad S' = grad b + grad h', the spiky SPH gradient, in one
 * of these forms (LF_REF_GRAD_*, A_j = V_j / h_j):
 *   POSITIONS (default): the gradient pass, sum_j V_j gradW_ij, at the
 *       positions x + dt u', linearised:
 *         grad h'_i = sum_j V_j gradW_ij + dt sum_j V_j H_ij (u'_i - u'_j)
 *       H_ij the radial part of the kernel's Hessian (W'' r^ r^). The
 *       unknown is u' (2 per particle); h' follows. At dt -> 0 this is the
 *       explicit step; the close-pair repulsion of the summation is implicit.
 *   DIFFERENCE: L_i^-1 sum_j A_j (h'_j - h'_i) gradW_ij, exact on linear
 *       fields, with the kernel-gradient correction L_i^-1 (Bonet & Lok 1999)
 *       where det L_i >= det_min, else the plain sum. No repulsion between
 *       close particles of equal h: particles pair.
 *   SUMMATION: sum_j A_j h'_j gradW_ij, the gradient pass at h' = h; its
 *       repulsion is explicit in the positions.
 *   CORRECTED_SUM: DIFFERENCE + h'_i sum_j A_j gradW_ij.
 * The h' forms solve R_i(h') = h'_i - h_i - dt D_i(u'(h')) = 0, linear in h'. */
typedef struct lf_ref_imp lf_ref_imp;

enum { LF_REF_SOLVE_JACOBI = 0, LF_REF_SOLVE_BICGSTAB = 1, LF_REF_SOLVE_CG = 2 /* POSITIONS only */ };
enum { LF_REF_GRAD_POSITIONS = 0, LF_REF_GRAD_DIFFERENCE = 1, LF_REF_GRAD_SUMMATION = 2, LF_REF_GRAD_CORRECTED_SUM = 3 };

typedef struct lf_ref_solve {
    uint32_t solver;   /* LF_REF_SOLVE_* */
    uint32_t max_iter; /* iterations (Jacobi, CG: one operator each; BiCGStab: two) */
    float tol;         /* relative residual: h' forms ||R(h')|| / ||R(0)||; POSITIONS (BiCGStab, CG) ||M^-1 (A u' - u(x))|| / ||M^-1 u(x)||, (Jacobi) ||A u' - u(x)|| / ||u(x)|| */
    float omega;       /* Jacobi relaxation */
    int precondition;  /* BiCGStab of the h' forms: right-preconditioned by the diagonal */
    float max_move;    /* lf_ref_implicit_step: a step that moves a particle more than max_move l is refused (0: any) */
    uint32_t gradient; /* LF_REF_GRAD_* */
    float det_min;     /* det(L_i) below this fraction of its regular-lattice value (1): the plain sum; 0: LF_GRAD_DET_MIN, gradient.comp's */
} lf_ref_solve;

typedef struct lf_ref_solve_info {
    uint32_t iterations;
    uint32_t applies; /* operator applications, setup and diagonal excluded */
    int converged;
    double residual;  /* final relative residual */
    float dt_adv;     /* lf_ref_implicit_step: min over particles of cfl l / |u'| */
    float dh_rel;     /* lf_ref_implicit_step: max over particles of |h' - h| / h */
    int refused;      /* lf_ref_implicit_step: converged, but a particle would move more than max_move l */
} lf_ref_solve_info;

/* Freezes the step's operator on r's sorted particles (thickness passes done,
 * tgrad filled), with cfg's gradient and det_min. NULL for the explicit
 * velocity model or out of memory. */
lf_ref_imp *lf_ref_imp_create(const lf_ref *r, float dt, const lf_ref_solve *cfg);
void lf_ref_imp_destroy(lf_ref_imp *s);
uint32_t lf_ref_imp_count(const lf_ref_imp *s);
/* The particles whose L_i fell back to the plain sum. */
uint32_t lf_ref_imp_uncorrected(const lf_ref_imp *s);
/* Particle i's pairs (j != i, r_ij < l_ij) in the order the neighbour walk
 * meets them: their count, and the neighbours' indices in *nb. */
uint32_t lf_ref_imp_pairs(const lf_ref_imp *s, uint32_t i, const uint32_t **nb);
/* The h' operator (for POSITIONS: SUMMATION's, so u'(h) is the explicit
 * velocity). grad S'_i = grad b_i + grad h'_i into gs (2 per particle). */
void lf_ref_imp_grad(const lf_ref_imp *s, const float *hp, float *gs);
/* u'_i (2 per particle). */
void lf_ref_imp_velocity(const lf_ref_imp *s, const float *hp, float *u);
/* R_i(h') (1 per particle). */
void lf_ref_imp_residual(const lf_ref_imp *s, const float *hp, float *res);
/* dR_i / dh'_i, exactly. */
void lf_ref_imp_diagonal(const lf_ref_imp *s, float *diag);
/* POSITIONS: y = A u (2 per particle), the operator the solvers solve. */
void lf_ref_imp_apply(const lf_ref_imp *s, const float *u, float *y);
/* POSITIONS: v_i = M_i^-1 v_i, the block-Jacobi preconditioner as imp_setup
 * forms it: M_i = I + dt f_i c_i sum_j hs_ij, A's block diagonal. */
void lf_ref_imp_precondition(const lf_ref_imp *s, float *v);
/* POSITIONS: CG's weights D_i = V_i / (f_i c_i), 0 where f_i c_i = 0
 * (1 per particle). */
void lf_ref_imp_weights(const lf_ref_imp *s, float *dw);
/* POSITIONS: the coefficients c_i, before the yield factor f_i (1 per particle). */
void lf_ref_imp_coefs(const lf_ref_imp *s, float *c);
/* Solves R(h') = 0 from the h' given (e.g. the frozen h); POSITIONS: solves
 * for u' (from 0) and returns h' = h + dt D(u'). Returns converged. */
int lf_ref_imp_solve(const lf_ref_imp *s, const lf_ref_solve *cfg, float *hp, lf_ref_solve_info *info);

/* One implicit step of dt on r (sorted, thickness passes done): solves for
 * h' (into h_new if not NULL; POSITIONS: cfg's solver from the particles' own
 * velocity (ux, uy), the one they last moved by, as imp_setup starts it), writes u' into vel (x, y; z: the advective
 * bound cfl l / |u'|; w: the temperature, as velocity.comp), and moves the
 * particles by dt u' with lf_ref_advect. A solve that does not converge, or
 * a step refused by max_move, leaves the particles as they were and returns
 * 0: retry with a smaller dt (refused: at most info->dt_adv). */
int lf_ref_implicit_step(lf_ref *r, float dt, const lf_ref_solve *cfg, float *h_new, lf_ref_solve_info *info);

#endif
