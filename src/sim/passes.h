/* The pass table (src/sim/passes.def): every simulation pass is one compute
 * shader plus one row there. All passes share one descriptor set layout
 * (shaders/common/lf_shared.h) and an 8-byte push constant {mode, arg}; the
 * surface pass also binds set 1, the surface image. */
#ifndef LF_PASSES_H
#define LF_PASSES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include "lf_shared.h"

typedef enum lf_pass_id {
#define LF_PASS(ID, name, dispatch, enable, seq, calls, reads, writes) LF_PASS_##ID,
#include "sim/passes.def"
#undef LF_PASS
    LF_PASS_COUNT
} lf_pass_id;

#define LF_DISPATCH_DIRECT_ONE (-1) /* vkCmdDispatch(1, 1, 1) */

/* What puts a pass into its sequences (lf_pass_enabled). */
typedef enum lf_pass_enable {
    LF_ON_ALWAYS,
    LF_ON_THERMAL,  /* effects.thermal */
    LF_ON_SOLIDIFY, /* effects.solidify (with thermal) */
    LF_ON_EFFUSION, /* a vent emits over time, not only at t = 0 */
    LF_ON_DRAWN,    /* the surface image exists: the scene is drawn or a host samples it */
    LF_ON_IMPLICIT, /* numerics.integrator = implicit */
    LF_ON_HAZARD,   /* hazard.outputs: per-run hazard fields */
} lf_pass_enable;

/* The sequences a pass appears in. */
#define LF_SEQ_SORT 1u    /* starts every step and every output refresh */
#define LF_SEQ_STEP 2u    /* a simulation step, after the sort */
#define LF_SEQ_REFRESH 4u /* an output refresh, after the sort */
#define LF_SEQ_INIT 8u    /* dispatched at creation (terrain gradient, t = 0 release) */
#define LF_SEQ_FRAME 16u  /* frame recording (src/sim/frame.c) */
/* With STEP: the implicit solve's iteration, a loop body at the place of its
 * first row. It runs calls x numerics.implicit_max_iterations times; run k
 * dispatches every enabled ITER row in table order with arg k. */
#define LF_SEQ_ITER 32u
/* A terrain edit (lf_sim_record_terrain_edit, src/sim/edit.c), in every
 * scene whatever the row's effect: never part of a step. */
#define LF_SEQ_EDIT 64u
#define LF_SEQ_QUERY 128u  /* a point query after an output refresh (lf_sim_record_query) */

/* Buffer bits of a pass's reads and writes: one per LF_B_* binding, and
 * the surface image (set 1). */
#define LF_RW_IMAGE_BIT 31u
#define LF_RW_BIT_(b) (1u << LF_RW_INDEX_##b)
/* LF_RW's names: each row of src/sim/buffers.def by its ID, and IMAGE. */
enum lf_rw_index {
#define LF_BUFFER(ID, name, bytes, flags, type, member, qualifiers) LF_RW_INDEX_##ID = LF_B_##ID,
#include "sim/buffers.def"
#undef LF_BUFFER
    LF_RW_INDEX_IMAGE = LF_RW_IMAGE_BIT
};
_Static_assert(LF_NUM_BINDINGS <= LF_RW_IMAGE_BIT, "a buffer bit would collide with the image's");
/* LF_RW(A, B, ...): the bits of up to eight buffers. */
#define LF_RW_N_(_1, _2, _3, _4, _5, _6, _7, _8, N, ...) N
#define LF_RW_1(a) LF_RW_BIT_(a)
#define LF_RW_2(a, ...) (LF_RW_BIT_(a) | LF_RW_1(__VA_ARGS__))
#define LF_RW_3(a, ...) (LF_RW_BIT_(a) | LF_RW_2(__VA_ARGS__))
#define LF_RW_4(a, ...) (LF_RW_BIT_(a) | LF_RW_3(__VA_ARGS__))
#define LF_RW_5(a, ...) (LF_RW_BIT_(a) | LF_RW_4(__VA_ARGS__))
#define LF_RW_6(a, ...) (LF_RW_BIT_(a) | LF_RW_5(__VA_ARGS__))
#define LF_RW_7(a, ...) (LF_RW_BIT_(a) | LF_RW_6(__VA_ARGS__))
#define LF_RW_8(a, ...) (LF_RW_BIT_(a) | LF_RW_7(__VA_ARGS__))
#define LF_RW_CAT_(a, b) a##b
#define LF_RW_SEL_(n) LF_RW_CAT_(LF_RW_, n)
#define LF_RW(...) LF_RW_SEL_(LF_RW_N_(__VA_ARGS__, 8, 7, 6, 5, 4, 3, 2, 1, 0))(__VA_ARGS__)

typedef struct lf_pass_info {
    const char *name;
    const uint32_t *spv;
    size_t spv_size;
    int dispatch;          /* an LF_DISPATCH_* slot of the indirect buffer, or LF_DISPATCH_DIRECT_ONE */
    lf_pass_enable enable;
    uint32_t seq;          /* LF_SEQ_* bits */
    uint32_t calls;        /* dispatches per appearance, arg 0..calls-1 */
    uint32_t reads, writes; /* LF_RW bits */
} lf_pass_info;

extern const lf_pass_info lf_pass_table[LF_PASS_COUNT];

/* Whether the pass's enabling effect is on for these parameters; `drawn`:
 * the surface image exists. */
bool lf_pass_enabled(lf_pass_id id, const SimParams *p, bool drawn);

#endif
