// Declarations shared by every simulation pass: the one descriptor set, the
// push constants and the neighbour-grid helpers. A pass uses what it needs.
#include "lf_shared.h"
#include "lf_kernels.h"

// The buffers, one block per row of src/sim/buffers.def, and their LF_B_*
// binding numbers: generated at build time by shaders/gen_buffers.c.
#include "lf_buffers.glsl"

// Active tiles: tiles per terrain row, the tile of a texel, and the texel of
// this invocation in a pass dispatched over the tile list.
uint tile_ntx() { return (prm.tnx + LF_TILE - 1u) / LF_TILE; }

uint tile_of(uvec2 texel) { return (texel.y / LF_TILE) * tile_ntx() + texel.x / LF_TILE; }

uvec2 tile_texel()
{
    uint tile = tile_list[gl_WorkGroupID.x], ntx = tile_ntx();
    return uvec2(tile % ntx, tile / ntx) * LF_TILE + gl_LocalInvocationID.xy;
}

// mode: LF_MODE_STEP, LF_MODE_REFRESH or LF_MODE_RELEASE (lf_shared.h).
layout(push_constant) uniform Push { uint mode; uint arg; } pc;

// The neighbour grid (docs/METHOD.md §7, in one or two levels, step_begin):
// level 0's cell holds 95 % of the kernels, level 1's the largest; a particle
// sits on the first level whose cell holds its l_want, so a thin edge
// particle with a large kernel does not coarsen every particle's search. A query of radius rho reads, on each level, the
// cells within ceil(rho / cell) of its own: one contiguous range per row.
uint level_of(float l)
{
    uint k = 0u;
    while (k + 1u < st.nlevels && l > st.lv_cell[k])
        ++k;
    return k;
}

uint particle_level(uint meta) { return (meta & LF_META_LEVEL_BITS) >> LF_META_LEVEL_SHIFT; }

// Cell of x on level k, clamped to the grid (a point outside the lava's box
// lands in a border cell, which keeps every neighbour search complete).
ivec2 lv_cell_of(uint k, vec2 x)
{
    return clamp(ivec2(floor((x - vec2(st.lv_x0[k], st.lv_y0[k])) / st.lv_cell[k])), ivec2(0),
                 ivec2(int(st.lv_gnx[k]) - 1, int(st.lv_gny[k]) - 1));
}

// No particle sits on level k this step (the same answer in every
// invocation, so the skip does not diverge).
bool lv_empty(uint k)
{
    uint first = st.lv_base[k], end = first + st.lv_gnx[k] * st.lv_gny[k];
    return cell_start[first] == cell_start[end];
}

// The sorted range of row c.y + dy of level k, columns c.x-R..c.x+R.
uvec2 lv_row_span(uint k, ivec2 c, int dy, int R)
{
    int cy = c.y + dy;
    if (cy < 0 || cy >= int(st.lv_gny[k]))
        return uvec2(0u);
    int x0 = max(c.x - R, 0), x1 = min(c.x + R, int(st.lv_gnx[k]) - 1);
    uint base = st.lv_base[k] + uint(cy) * st.lv_gnx[k];
    return uvec2(cell_start[base + uint(x0)], cell_start[base + uint(x1) + 1u]);
}

// FOR_NEIGHBOURS(x, rho, j) { ... } END_NEIGHBOURS: every sorted particle j
// that may lie within rho of x. rho may use lv_, the level, e.g.
// 0.5 * (l_i + st.lv_cell[lv_]) for a pair support l_ij = (l_i + l_j) / 2
// (particles of level lv_ have l_j <= its cell). The search is the
// (2R + 1)^2 cells around x's own cell, R = ceil(rho / cell): the same cells
// for every particle of a cell, so neighbouring invocations (the sort keeps
// them in one cell) walk the same ranges and load the same particles.
#define FOR_NEIGHBOURS(POS_, RHO_, J_)                                                        \
    for (uint lv_ = 0u; lv_ < st.nlevels; ++lv_) {                                            \
        if (lv_empty(lv_))                                                                     \
            continue;                                                                          \
        int R_ = int(ceil((RHO_) / st.lv_cell[lv_]));                                          \
        ivec2 c_ = lv_cell_of(lv_, POS_);                                                      \
        for (int dy_ = -R_; dy_ <= R_; ++dy_) {                                                \
            uvec2 r_ = lv_row_span(lv_, c_, dy_, R_);                                          \
            for (uint J_ = r_.x; J_ < r_.y; ++J_)
#define END_NEIGHBOURS }}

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

// Terrain gradient, bilinear from the corner-staggered grid (docs/METHOD.md §2).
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
