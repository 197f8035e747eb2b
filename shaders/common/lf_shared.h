/*
 * One header shared by C and GLSL: workgroup sizes, binding indices and the
 * layouts of every buffer the simulation passes share. Structs hold scalars
 * only, so std430 and C agree on offsets without padding rules; the C side
 * checks sizes with _Static_assert.
 */
#ifndef LF_SHARED_H
#define LF_SHARED_H

#ifdef VULKAN /* GLSL (glslangValidator -V defines VULKAN) */
#define LF_STRUCT(name) struct name
#define LF_END(name) ;
#define lf_uint uint
#define lf_float float
#else
#include <stdint.h>
#define LF_STRUCT(name) typedef struct name
#define LF_END(name) name;
#define lf_uint uint32_t
#define lf_float float
#endif

#ifndef LF_WG
#define LF_WG 64          /* particle and cell passes (meson -Dworkgroup_size) */
#endif
#define LF_SCAN_WG 256    /* prefix scan: threads per workgroup */
#define LF_SCAN_PER_THREAD 4
#define LF_SCAN_BLOCK (LF_SCAN_WG * LF_SCAN_PER_THREAD) /* elements per scan block */
#define LF_TEX_WG 8       /* 8x8 texel passes */
#define LF_TILE LF_TEX_WG /* active tiles: LF_TILE x LF_TILE texels, one workgroup each */
#define LF_TILE_ACTIVE 1u     /* tile_flag: lava reaches it now (tile_mark) or the write-back changed it */
#define LF_TILE_WAS_ACTIVE 2u /* tile_flag: listed by the last refresh */
#define LF_MAX_GPU_VENTS 16
#define LF_MAX_GPU_RATE_POINTS 32
#define LF_MAX_GPU_LINE_POINTS 8 /* a fissure's polyline (= LF_MAX_FISSURE_POINTS) */

#define LF_BOX_NONE 0xffffffffu /* min of an empty box (texels, tiles, and bbox's float bits: positions are >= 0) */

/* Particle.meta bits */
#define LF_META_VENT_MASK 0xffffu
#define LF_META_DEAD 0x80000000u
#define LF_META_SOLID 0x40000000u /* below the solidus: joins the terrain this step */
#define LF_META_LEVEL_SHIFT 16u   /* bits 16..19: the neighbour-grid level of this step (grid_key) */
#define LF_META_LEVEL_BITS 0xf0000u

#define LF_MAX_LEVELS 2    /* neighbour-grid levels: most particles, and the few with the largest kernels */
#define LF_LHIST_BINS 32   /* kernel-radius histogram: bin b holds l <= l_min 2^((b + 1) / 4) */
#define LF_LEVEL0_SHARE 0.95 /* level 0's cell holds this share of the particles' kernels */
#define LF_LEVEL_SPLIT 1.15  /* two levels only when the largest kernel exceeds level 0's cell by this */

/* velocity models (match lf_velocity_model) */
#define LF_VM_LOCAL 1
#define LF_VM_GREEN 2
#define LF_VM_GREEN_SERIES 3
#define LF_VM_EXPLICIT 4

/* integrators (match lf_integrator) */
#define LF_INT_EXPLICIT 1
#define LF_INT_IMPLICIT 2 /* also numerics.integrator = auto: the implicit passes are in the step, and
                           * SimParams.auto_ratio > 0 lets imp_begin choose explicit steps */

/* viscosity laws (match lf_viscosity_model) */
#define LF_VISC_CONSTANT 1
#define LF_VISC_EXPONENTIAL 2
#define LF_VISC_VFT 3

/* renderer views (match lf_view; render_common.glsl) */
#define LF_RV_TEMPERATURE 1
#define LF_RV_THICKNESS 2
#define LF_RV_PARTICLES 3

/* The renderer's lava cover (src/render/render.c, render_common.glsl,
 * lava_light.comp, tests/render_test.h) and its image sizes. */
#define LF_LAVA_THRESHOLD_M 0.01 /* thinner lava is not drawn */
#define LF_LAVA_FULL_M 0.03      /* the lava covers its texel fully from here */
#define LF_EDGE_FACTOR 4         /* the edge image's texels per terrain texel, per side (fewer on large terrains) */
#define LF_BLOOM_DOWN 4          /* the bloom's images at 1 / LF_BLOOM_DOWN of the target, per side */

/* The simulation passes' push-constant mode (Push.mode in sim_common.glsl). */
#define LF_MODE_STEP 0u    /* a simulation step */
#define LF_MODE_REFRESH 1u /* an output refresh: step_begin runs even when idle, thickness writes only scratch */
#define LF_MODE_RELEASE 2u /* step_end plans the t = 0 release of volume vents, not a step's emission */
#define LF_MODE_QUERY 3u   /* query.comp: arg = slot | (points << 4) */

/* Descriptor bindings: one set shared by all simulation passes, one binding
 * per row of src/sim/buffers.def, numbered in row order. GLSL has them from
 * the generated lf_buffers.glsl (sim_common.glsl includes it), C from this
 * enum over the same rows. */
#ifndef VULKAN
enum lf_binding {
#define LF_BUFFER(ID, name, bytes, flags, type, member, qualifiers) LF_B_##ID,
#include "sim/buffers.def"
#undef LF_BUFFER
    LF_NUM_BINDINGS
};
#endif

/* Point queries (query.comp, lf_sim_record_query): a slot of LF_B_QUERY
 * holds LF_MAX_QUERY_POINTS points (x, y), then as many results of
 * LF_QUERY_RESULT_FLOATS floats (thickness, surface, temperature, u, v,
 * deposit, terrain, inside), then a copy of SimState (the counters the
 * frame or query left, for lf_sim_poll_slot). */
#define LF_MAX_QUERY_POINTS 4096
#define LF_QUERY_RESULT_FLOATS 8
#define LF_QUERY_RESULTS_AT (2 * LF_MAX_QUERY_POINTS)                  /* floats into the slot */
#define LF_QUERY_STATE_AT (LF_QUERY_RESULTS_AT + LF_QUERY_RESULT_FLOATS * LF_MAX_QUERY_POINTS)
#define LF_QUERY_STATE_FLOATS 1024 /* room for the SimState copy */
#define LF_QUERY_SLOT_FLOATS (LF_QUERY_STATE_AT + LF_QUERY_STATE_FLOATS)
#define LF_MAX_QUERY_SLOTS 8

/* dispatch slots in the indirect buffer (3 uints each) */
#define LF_DISPATCH_PARTICLES 0 /* over count_all (pre-sort particles) */
#define LF_DISPATCH_CELLS 1     /* over ncells + 1 */
#define LF_DISPATCH_SCAN 2      /* over scan blocks */
#define LF_DISPATCH_ONE 3       /* one workgroup, or zero when the step is idle */
#define LF_DISPATCH_EMIT 4      /* a workgroup per vent, then over the particles emitted (emit.comp) */
#define LF_DISPATCH_TILES 5     /* one 8x8 group per active tile (x counted by tile_list) */
#define LF_DISPATCH_COPY 6      /* over count_all even when idle: the reorder always swaps buffers */
#define LF_DISPATCH_DEPOSIT 7   /* over the texels of this step's deposit box */
#define LF_DISPATCH_CORNERS 8   /* over the terrain-gradient corners that box changed */
#define LF_DISPATCH_TILE_SCAN 9 /* over the tiles of the refresh's scan region (at least one group) */
/* The last step before a target takes what remains when that is within
 * this fraction above the bound (the clock's rounding, e.g. fixed_dt steps
 * landing on their output times), instead of splitting it in two. */
#define LF_LAND_SLACK 1e-4
/* fixed_steps: a step runs when it ends by the target within this fraction of a step */
#define LF_FIXED_SLACK 0.01
/* Effusion's placement (emit.comp): candidates per new particle, their
 * stride in the vent's R2 sequence, the gap to other particles (in l_ref)
 * that accepts one, the radius (in l_ref) around a disc vent's sequence
 * point within which its candidates after the first lie, and how many of a
 * vent's new particles a step are placed one after another, each clear of
 * the earlier ones. */
#define LF_EMIT_CANDIDATES 8
#define LF_EMIT_STRIDE 1048576
#define LF_EMIT_GAP 0.35
#define LF_EMIT_JITTER 0.5
#define LF_EMIT_SEEN 64
#define LF_DISPATCH_IMPLICIT 10 /* over the sorted particles, for the implicit solve (imp_begin) */
#define LF_DISPATCH_IMP_ITER 11 /* as IMPLICIT while the solve iterates; zero once it has stopped (imp_scalar) */
#define LF_DISPATCH_EDIT 12     /* over the texels of a terrain edit's box (edit_plan) */
#define LF_DISPATCH_IMP_ONE 13  /* one workgroup while the solve iterates (imp_scalar); zero once it has stopped or was skipped */
#define LF_NUM_DISPATCH 14

LF_STRUCT(LfVent) {
    lf_float x, y, radius, temperature;
    lf_float v0;          /* volume per particle */
    lf_float start, stop; /* active window for rate emission */
    lf_float rate;        /* constant rate when n_points == 0 */
    lf_uint n_points;     /* piecewise-linear table length */
    lf_uint release_n;    /* particles released at t = 0 (volume vents; rate = 0 then) */
    lf_uint n_line;       /* >= 2: a fissure, emitting along line[] instead of in the disc */
    lf_float width;       /* fissure: full width of the band about the polyline */
    lf_uint placed;       /* 1: the initial lava, its particles placed by the host at creation (no emission) */
    lf_uint pad1, pad2, pad3;
    lf_float table_t[LF_MAX_GPU_RATE_POINTS];
    lf_float table_q[LF_MAX_GPU_RATE_POINTS];
    lf_float line[2 * LF_MAX_GPU_LINE_POINTS]; /* fissure: vertices x, y relative to (x, y), the vent's centre */
    lf_float line_cum[LF_MAX_GPU_LINE_POINTS]; /* fissure: length along the polyline to vertex k (line_cum[0] = 0) */
} LF_END(LfVent)

LF_STRUCT(SimParams) {
    /* terrain */
    lf_uint tnx, tny;     /* terrain cells */
    lf_float tcell;       /* terrain cell size */
    lf_float width, height; /* domain extent = tnx*tcell, tny*tcell */
    /* neighbour grid */
    lf_uint ncells_max;       /* cells allocated over all levels (each over the whole terrain) */
    lf_uint nblocks_max;      /* scan blocks over ncells_max + 1 */
    lf_float l_ref;           /* eta * spacing: new particles' kernel, and the smallest grid cell */
    lf_float l_cap;           /* largest kernel radius */
    lf_float l_min;           /* smallest kernel radius */
    lf_float eta;             /* kernel_radius_factor */
    lf_float self_eps;        /* the thickness's self-term correction: h_i -= self_eps V_i W(0, l_i) (lf_wendland_self_eps) */
    /* physics */
    lf_float rho, g, beta;
    lf_uint velocity_model;
    lf_uint visc_model;
    lf_float mu0, visc_b, visc_t0, vft_a, vft_b, vft_c, mu_max, yield;
    /* heat (docs/METHOD.md §5) and solidification (§6) */
    lf_uint thermal, solidify;
    lf_float t_air, t_ground;  /* ambient air and ground temperatures */
    lf_float rho_cp;           /* rho * c_p */
    lf_float eps_sigma;        /* emissivity * Stefan-Boltzmann */
    lf_float convection;       /* W m^-2 K^-1 */
    lf_float k_ground, k_lava; /* W m^-1 K^-1 */
    lf_float solidus;
    /* time stepping */
    lf_float cfl, max_dt;
    lf_float fixed_dt; /* > 0: the step ignores the bounds (stability map) */
    lf_uint fixed_steps; /* with fixed_dt: steps are never shortened to land on t_target */
    lf_uint max_particles;
    lf_uint n_vents;
    lf_uint integrator;    /* LF_INT_* */
    lf_float imp_tol;      /* implicit: relative residual of the velocity solve */
    lf_uint imp_max_iter;  /* implicit: iterations recorded per step */
    lf_float auto_ratio;   /* auto (numerics.auto_switch_ratio; 0: implicit, every step): a step is explicit when
                            * the explicit bound is at least this fraction of the implicit candidate dt (imp_begin) */
    lf_uint query_slots;   /* slots of LF_B_QUERY (lf_sim_desc.frames_in_flight) */
    lf_uint vents_added;   /* vents may be added at run time (lf_sim_desc.max_vents): the emit pass stays in the step */
    lf_uint crust;         /* heat leaves through a conductive crust (lf_crust_step, docs/METHOD.md §5) */
    lf_uint hazard;           /* per-run hazard fields (hazard.outputs): the hazard pass and buffer */
    lf_float hazard_threshold; /* lava thicker than this counts as arrived (hazard.threshold_m) */
    /* [run] stop_when_still: once no vent emits any more, the run stops when the
     * largest speed has stayed below still_speed for still_time (0: never) */
    lf_float still_speed, still_time;
    lf_uint well_balanced; /* numerics.well_balanced: a shore's bed slope normalised as its plain thickness sum (gradient.comp) */
    LfVent vents[LF_MAX_GPU_VENTS];
} LF_END(SimParams)

/* The GPU-side clock and counters. dt is chosen here, never on the CPU. */
LF_STRUCT(SimState) {
    lf_uint count;      /* live particles after this step's sort */
    lf_uint count_all;  /* particles in P_IN at the start of the step (live + dead + new) */
    lf_float t;         /* simulated time */
    lf_float dt;        /* this step's dt (0 when idle) */
    lf_float t_target;  /* the time steps run to: set by lf_sim_advance_to, or on the GPU by frame_begin */
    lf_float t_target_comp; /* fixed_steps: compensation term of t_target, which frames accumulate (Kahan) */
    lf_uint dt_bits;    /* atomicMin of per-particle dt bound (float bits, positive) */
    lf_uint nlevels;    /* neighbour-grid levels this step: 1, or 2 when a few kernels are much larger */
    lf_uint lmax_bits;  /* atomicMax of l_want over the step's particles (float bits) */
    lf_uint steps;      /* steps taken (non-idle) */
    lf_uint next_id;    /* next particle id */
    lf_uint n_new;      /* particles emitted this step */
    lf_uint is_active;    /* 1 while t < t_target */
    lf_float min_dt;    /* smallest dt taken */
    lf_float t_comp;    /* compensation term of t (Kahan summation) */
    lf_uint n_solid;    /* particles that reached the solidus this step */
    lf_uint box[4];     /* this step's deposit box in texels: x0, y0, x1, y1 (inclusive; atomics) */
    lf_uint corner0[2]; /* origin of the LF_DISPATCH_CORNERS region */
    lf_uint ncells;     /* cells of every level this step; key ncells is the dead bin */
    lf_uint nblocks;    /* scan blocks over ncells + 1 */
    lf_uint bbox[4];    /* live particles' box as float bits (x0, y0, x1, y1; positions >= 0, atomics); x0 > x1: empty */
    lf_uint draw[4];    /* VkDrawIndirectCommand for the renderer's particle pass: {6, count, 0, 0} (tile_list) */
    lf_uint tile_region[4]; /* tiles (x0, y0, x1, y1) the last refresh's lava box reached; x0 > x1: empty */
    lf_uint tile_scan[4];   /* this refresh's scan region: tile_region, the new lava box and dirty */
    lf_uint dirty[4];       /* tiles the write-back changed since the last refresh */
    /* The neighbour grid, one level per cell size (step_begin): level k has
     * cells of lv_cell[k] laid over the lava's box from
     * (lv_x0, lv_y0), lv_gnx x lv_gny of them from key lv_base. */
    lf_float lv_cell[LF_MAX_LEVELS];
    lf_float lv_x0[LF_MAX_LEVELS], lv_y0[LF_MAX_LEVELS];
    lf_uint lv_gnx[LF_MAX_LEVELS], lv_gny[LF_MAX_LEVELS], lv_base[LF_MAX_LEVELS];
    lf_uint lhist[LF_LHIST_BINS];        /* particles per kernel-radius bin, for the next step's levels */
    lf_uint emitted[LF_MAX_GPU_VENTS];   /* particles emitted per vent */
    lf_uint outflow[LF_MAX_GPU_VENTS];   /* particles that left the domain per vent */
    lf_uint solidified[LF_MAX_GPU_VENTS]; /* particles that joined the terrain per vent */
    lf_uint capped[LF_MAX_GPU_VENTS];    /* particles not emitted: cap reached */
    lf_float emit_frac[LF_MAX_GPU_VENTS]; /* fractional particle carried to the next step */
    lf_uint emit_n[LF_MAX_GPU_VENTS];     /* this step's emission per vent */
    lf_uint emit_off[LF_MAX_GPU_VENTS];   /* this step's offset per vent */
    /* The implicit integrator (imp_*.comp, step_end). */
    lf_float imp_dt;      /* the next attempt's dt (0: none yet; the explicit velocity's advective bound) */
    lf_uint imp_retry;    /* the last attempt was refused: the next one takes imp_dt, even under fixed_dt */
    lf_uint imp_nwg;      /* workgroups of the solve's passes: partial sums in IMP_PART */
    lf_uint imp_done;     /* 0: iterating; LF_IMP_CONVERGED, LF_IMP_BREAKDOWN, LF_IMP_SKIPPED */
    lf_uint imp_iter;     /* iterations of this solve */
    lf_float imp_bnorm;   /* |u_explicit| */
    lf_float imp_rel;     /* relative residual: the recurrence's while iterating, then the true one (step_end) */
    lf_float imp_rho, imp_alpha, imp_dt_last, imp_beta; /* CG's gamma = (r, z)_D of the last iteration, alpha, beta (imp_scalar); the last step's dt (step_end; 0: none yet) */
    lf_uint imp_adv_bits; /* atomicMin of cfl min(l / |u'|, the conduction bound) (float bits) */
    lf_uint imp_move_bits; /* atomicMin of l / |u'| (float bits) */
    lf_uint imp_iters;    /* iterations of every solve */
    lf_uint imp_last;     /* iterations of the last solve */
    lf_uint imp_retries;  /* attempts refused and redone at a smaller dt */
    lf_uint imp_peak;     /* most iterations of one solve since the host last zeroed it (it sizes the recorded iterations) */
    lf_uint imp_budget;   /* iterations recorded per step (the host's batches; implicit_max_iterations otherwise) */
    lf_uint imp_short;    /* a solve ran out of recorded iterations: the batch idles until the host records more */
    lf_uint lmax_prev;    /* lmax_bits and lhist as the last step left them (step_begin), */
    lf_uint lhist_prev[LF_LHIST_BINS]; /* restored after an attempt that ran out (step_end) */
    lf_uint adv_bits;     /* atomicMin of the explicit velocity's cfl min(l / |u|, the conduction bound): the
                           * bound an implicit step starts from (velocity.comp; dt_bits adds the diffusive bound) */
    lf_uint imp_steps;    /* steps taken implicitly (auto: the rest went explicitly) */
    lf_uint imp_redo;     /* the last attempt ran out of recorded iterations: the redo is implicit again (auto) */
    /* [run] stop_when_still (SimParams.still_*): */
    lf_uint umax_bits;    /* atomicMax of the particles' speeds this step (float bits; velocity) */
    lf_float still_t;     /* time the speed has stayed below still_speed since the vents stopped (step_end) */
    lf_uint stopped;      /* 1: the lava has stopped; every later step idles (step_begin) */
} LF_END(SimState)

/* The thickness gradient's kernel correction L_i^-1 (docs/METHOD.md §2)
 * applies where det L_i reaches this fraction of its value on a regular
 * lattice (1); below it, at a lone particle or a one-sided edge, the plain
 * sum stands. */
#define LF_GRAD_DET_MIN 0.4

/* implicit: a step that would move a particle further than this many
 * kernel radii is refused and redone at a smaller dt */
#define LF_IMP_MAX_MOVE 1.0
/* implicit: the warm start extrapolates the velocity each particle moved by,
 * u0 = u^n + LF_IMP_EXTRAP min(dt / dt_last, 2) (u^n - u^{n-1}) (velocity.comp;
 * docs/METHOD.md §8): half the linear extrapolation took fewer iterations
 * than the full one or none (docs/BENCHMARKS.md) */
#define LF_IMP_EXTRAP 0.5
/* implicit: the residual is measured against max(|M^-1 u_explicit|, this
 * floor) = sqrt(particles) LF_IMP_U_FLOOR l_ref / dt, a velocity that moves
 * a particle LF_IMP_U_FLOOR kernel radii per step. In a pool near rest the
 * bed and thickness gradients cancel and u_explicit tends to 0, so a purely
 * relative residual would ask ever more of a float solve; the floor keeps
 * the error at implicit_tolerance x LF_IMP_U_FLOOR kernel radii per step. */
#define LF_IMP_U_FLOOR 0.1
/* implicit: the pair list's slots per particle (a multiple of 4): its
 * neighbour count, then up to LF_IMP_PAIRS - 1 neighbours (imp_setup);
 * a particle with more walks the grid instead */
#define LF_IMP_PAIRS 16
#define LF_IMP_CONVERGED 1u
#define LF_IMP_BREAKDOWN 3u
#define LF_IMP_SKIPPED 4u /* auto: imp_begin chose an explicit step; no solve runs */

/* A terrain edit as the GPU applies it (edit_plan, terrain_edit; the host
 * fills it from lf_terrain_edit, src/sim/edit.c). Shapes and ops match
 * lf_edit_shape and lf_edit_op. */
#define LF_EDIT_GPU_POINTS 16 /* = LF_MAX_EDIT_POINTS */
#define LF_ESHAPE_DISC 0u
#define LF_ESHAPE_BOX 1u
#define LF_ESHAPE_LINE 2u
#define LF_EOP_RAISE 0u
#define LF_EOP_LOWER 1u
#define LF_EOP_SET 2u
#define LF_EOP_CARVE 3u
#define LF_EOP_BUILD 4u
LF_STRUCT(LfEdit) {
    lf_uint box[4];       /* texels x0, y0, x1, y1 (inclusive) whose centres the shape and its falloff may reach */
    lf_uint shape, op, n_points, pad0;
    lf_float radius;      /* disc */
    lf_float half_width;  /* line and box */
    lf_float half_length; /* box, along its axis */
    lf_float cos_a, sin_a; /* box: the axis direction */
    lf_float height;      /* raise/lower: amount; set/carve/build: elevation */
    lf_float falloff;     /* width of the smoothstep band outside the shape (0: a sharp edge) */
    lf_float pad1;
    lf_float pts[2 * LF_EDIT_GPU_POINTS]; /* x, y pairs, terrain-local metres; disc and box: the centre */
} LF_END(LfEdit)

LF_STRUCT(Particle) {
    lf_float x, y;   /* position, m */
    lf_float V;      /* volume, m^3 */
    lf_float T;      /* temperature, K */
    lf_float h;      /* thickness at the particle */
    lf_float l;      /* kernel radius */
    lf_uint id;      /* emission order: the tie-break of the in-cell sort */
    lf_uint meta;    /* vent index, dead flag */
    lf_float ux, uy; /* depth-averaged velocity */
    lf_float T_lo;   /* low part of the temperature: T + T_lo is a compensated sum */
    lf_float l_want; /* the kernel radius the thickness pass wanted, >= l (l is clamped to the level's cell); sets the level */
    lf_float t_birth; /* simulated time of emission: the crust's age is t - t_birth (heat, docs/METHOD.md §5) */
} LF_END(Particle)

#ifndef VULKAN
_Static_assert(sizeof(Particle) == 52, "Particle layout");
_Static_assert(sizeof(LfVent) == 64 + 8 * LF_MAX_GPU_RATE_POINTS + 12 * LF_MAX_GPU_LINE_POINTS, "LfVent layout");
_Static_assert(sizeof(SimState) % 4 == 0, "SimState layout");
_Static_assert(sizeof(LfEdit) == 64 + 8 * LF_EDIT_GPU_POINTS, "LfEdit layout");
_Static_assert(sizeof(SimState) <= 4 * LF_QUERY_STATE_FLOATS, "the query ring's state copy holds a SimState");
#endif

#endif
