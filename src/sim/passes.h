/* The pass table: every simulation stage is one compute shader plus one entry
 * here naming its SPIR-V and how it is dispatched. All passes share one
 * descriptor set layout (shaders/common/lf_shared.h) and an 8-byte push
 * constant {mode, arg}. */
#ifndef LF_PASSES_H
#define LF_PASSES_H

#include <stddef.h>
#include <stdint.h>
#include "lf_shared.h"

typedef enum lf_pass_id {
    LF_PASS_STEP_BEGIN,
    LF_PASS_GRID_KEY,
    LF_PASS_SCAN_REDUCE,
    LF_PASS_SCAN_TOP,
    LF_PASS_SCAN_DOWN,
    LF_PASS_GRID_SCATTER,
    LF_PASS_GRID_CELL_SORT,
    LF_PASS_GRID_REORDER,
    LF_PASS_THICKNESS,
    LF_PASS_GRADIENT,
    LF_PASS_VELOCITY,
    LF_PASS_STEP_END,
    LF_PASS_ADVECT,
    LF_PASS_EMIT,
    LF_PASS_FIELD,
    LF_PASS_TERRAIN_GRADIENT,
    LF_PASS_HEAT,
    LF_PASS_SOLIDIFY_PLAN,
    LF_PASS_DEPOSIT,
    LF_PASS_FRAME_BEGIN,
    LF_PASS_SURFACE,
    LF_PASS_TILE_MARK,
    LF_PASS_TILE_LIST,
    LF_PASS_COUNT
} lf_pass_id;

#define LF_DISPATCH_DIRECT_ONE (-1) /* vkCmdDispatch(1, 1, 1) */

typedef struct lf_pass_info {
    const char *name;
    const uint32_t *spv;
    size_t spv_size;
    int dispatch; /* an LF_DISPATCH_* slot of the indirect buffer, or a DIRECT kind */
} lf_pass_info;

extern const lf_pass_info lf_pass_table[LF_PASS_COUNT];

#endif
