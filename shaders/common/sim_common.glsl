// Declarations shared by every simulation pass: the one descriptor set, the
// push constants and the neighbour-grid helpers. A pass uses what it needs.
#include "lf_shared.h"
#include "lf_kernels.h"

layout(std430, binding = LF_B_PARAMS) readonly buffer ParamsBuf { SimParams prm; };
layout(std430, binding = LF_B_STATE) coherent buffer StateBuf { SimState st; };
layout(std430, binding = LF_B_DISPATCH) buffer DispatchBuf { uint dispatch_args[]; };
layout(std430, binding = LF_B_P_IN) buffer PInBuf { Particle p_in[]; };
layout(std430, binding = LF_B_P_OUT) buffer POutBuf { Particle p_out[]; };
layout(std430, binding = LF_B_KEYS) buffer KeysBuf { uint keys[]; };
layout(std430, binding = LF_B_CELL_COUNT) buffer CellCountBuf { uint cell_count[]; };
layout(std430, binding = LF_B_CELL_START) buffer CellStartBuf { uint cell_start[]; };
layout(std430, binding = LF_B_BLOCK_SUMS) buffer BlockSumsBuf { uint block_sums[]; };
layout(std430, binding = LF_B_SORTED_IDX) buffer SortedIdxBuf { uint sorted_idx[]; };
layout(std430, binding = LF_B_AUX) buffer AuxBuf { vec2 aux[]; };
layout(std430, binding = LF_B_GRAD) buffer GradBuf { vec4 grad[]; };
layout(std430, binding = LF_B_VEL) buffer VelBuf { vec4 vel[]; };
layout(std430, binding = LF_B_TERRAIN) buffer TerrainBuf { float terrain[]; };
layout(std430, binding = LF_B_TGRAD) buffer TGradBuf { vec2 tgrad[]; };
layout(std430, binding = LF_B_FIELD) buffer FieldBuf { vec2 field[]; };
layout(std430, binding = LF_B_DEPOSIT) buffer DepositBuf { float deposit[]; };
layout(std430, binding = LF_B_TILE_FLAG) buffer TileFlagBuf { uint tile_flag[]; };
layout(std430, binding = LF_B_TILE_LIST) buffer TileListBuf { uint tile_list[]; };

// Texel of this invocation in a pass dispatched over the active tiles.
uvec2 tile_texel()
{
    uint tile = tile_list[gl_WorkGroupID.x], ntx = (prm.tnx + LF_TILE - 1u) / LF_TILE;
    return uvec2(tile % ntx, tile / ntx) * LF_TILE + gl_LocalInvocationID.xy;
}

// mode: 0 = a simulation step; 1 = an output refresh (writes only scratch).
layout(push_constant) uniform Push { uint mode; uint arg; } pc;

ivec2 grid_cell(vec2 x)
{
    return clamp(ivec2(floor((x - vec2(st.gx0, st.gy0)) / st.cell)), ivec2(0), ivec2(int(st.gnx) - 1, int(st.gny) - 1));
}

// The contiguous sorted range of row cy = c.y + dy, columns c.x-R..c.x+R.
// Rows dy = -R..R hold every particle within R cell sizes of cell c.
uvec2 grid_row_span(ivec2 c, int dy, int R)
{
    int cy = c.y + dy;
    if (cy < 0 || cy >= int(st.gny))
        return uvec2(0u);
    int x0 = max(c.x - R, 0), x1 = min(c.x + R, int(st.gnx) - 1);
    uint base = uint(cy) * st.gnx;
    return uvec2(cell_start[base + uint(x0)], cell_start[base + uint(x1) + 1u]);
}

// The three rows that hold every particle within one cell size (the largest
// kernel radius) of cell c.
uvec2 grid_row_range(ivec2 c, int dy) { return grid_row_span(c, dy, 1); }

// Texels whose centres may lie within r of x: [lo, hi], clamped to the grid.
void texel_range(vec2 x, float r, out ivec2 lo, out ivec2 hi)
{
    lo = max(ivec2(floor((x - r) / prm.tcell - 0.5)), ivec2(0));
    hi = min(ivec2(floor((x + r) / prm.tcell - 0.5)) + 1, ivec2(int(prm.tnx), int(prm.tny)) - 1);
}

float viscosity_at(float T)
{
    return lf_viscosity(prm.visc_model, prm.mu0, prm.visc_b, prm.visc_t0, prm.vft_a, prm.vft_b,
                        prm.vft_c, prm.mu_max, T);
}

// Terrain gradient, bilinear from the corner-staggered grid (METHOD.md 2).
vec2 terrain_gradient(vec2 x)
{
    vec2 g = clamp(x / prm.tcell, vec2(0.0), vec2(float(prm.tnx), float(prm.tny)) - 1e-4);
    ivec2 i = ivec2(floor(g));
    vec2 f = g - vec2(i);
    uint w = prm.tnx + 1u;
    uint k = uint(i.y) * w + uint(i.x);
    vec2 a = mix(tgrad[k], tgrad[k + 1u], f.x);
    vec2 b = mix(tgrad[k + w], tgrad[k + w + 1u], f.x);
    return mix(a, b, f.y);
}
