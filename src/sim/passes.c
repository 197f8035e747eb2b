/* The pass table (see passes.h). The SPIR-V arrays are generated at build
 * time by glslangValidator --vn from shaders/sim/<name>.comp. */
#include "sim/passes.h"

#include "step_begin.spv.h"
#include "grid_key.spv.h"
#include "scan_reduce.spv.h"
#include "scan_top.spv.h"
#include "scan_down.spv.h"
#include "grid_scatter.spv.h"
#include "grid_cell_sort.spv.h"
#include "grid_reorder.spv.h"
#include "thickness.spv.h"
#include "gradient.spv.h"
#include "velocity.spv.h"
#include "step_end.spv.h"
#include "advect.spv.h"
#include "emit.spv.h"
#include "field.spv.h"
#include "terrain_gradient.spv.h"
#include "heat.spv.h"
#include "solidify_plan.spv.h"
#include "deposit.spv.h"
#include "frame_begin.spv.h"
#include "surface.spv.h"
#include "tile_mark.spv.h"
#include "tile_list.spv.h"

#define PASS(id, name, slot) [id] = { #name, lf_spv_##name, sizeof(lf_spv_##name), slot }

const lf_pass_info lf_pass_table[LF_PASS_COUNT] = {
    PASS(LF_PASS_STEP_BEGIN, step_begin, LF_DISPATCH_DIRECT_ONE),
    PASS(LF_PASS_GRID_KEY, grid_key, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_SCAN_REDUCE, scan_reduce, LF_DISPATCH_SCAN),
    PASS(LF_PASS_SCAN_TOP, scan_top, LF_DISPATCH_ONE),
    PASS(LF_PASS_SCAN_DOWN, scan_down, LF_DISPATCH_SCAN),
    PASS(LF_PASS_GRID_SCATTER, grid_scatter, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_GRID_CELL_SORT, grid_cell_sort, LF_DISPATCH_CELLS),
    PASS(LF_PASS_GRID_REORDER, grid_reorder, LF_DISPATCH_COPY),
    PASS(LF_PASS_THICKNESS, thickness, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_GRADIENT, gradient, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_VELOCITY, velocity, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_STEP_END, step_end, LF_DISPATCH_ONE),
    PASS(LF_PASS_ADVECT, advect, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_EMIT, emit, LF_DISPATCH_EMIT),
    PASS(LF_PASS_FIELD, field, LF_DISPATCH_TILES),
    PASS(LF_PASS_TERRAIN_GRADIENT, terrain_gradient, LF_DISPATCH_CORNERS),
    PASS(LF_PASS_HEAT, heat, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_SOLIDIFY_PLAN, solidify_plan, LF_DISPATCH_ONE),
    PASS(LF_PASS_DEPOSIT, deposit, LF_DISPATCH_DEPOSIT),
    PASS(LF_PASS_FRAME_BEGIN, frame_begin, LF_DISPATCH_DIRECT_ONE),
    PASS(LF_PASS_SURFACE, surface, LF_DISPATCH_TILES),
    PASS(LF_PASS_TILE_MARK, tile_mark, LF_DISPATCH_PARTICLES),
    PASS(LF_PASS_TILE_LIST, tile_list, LF_DISPATCH_TILE_SCAN),
};
