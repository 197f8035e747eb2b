#version 450
#extension GL_GOOGLE_include_directive : require
// Active tiles, step 1 (output refresh, after the thickness pass): every live
// particle marks the 8x8-texel tiles its field footprint reaches (bit 0):
// its kernel support, at least 1.5 texels (footprint.comp).
// Only those tiles can have lava, so the field and surface passes run on
// them alone (docs/ARCHITECTURE.md, "Cost follows the lava").
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    ivec2 lo, hi;
    // (h, l) of the refresh; the reach of its field footprint (footprint.comp)
    texel_range(vec2(p_out[i].x, p_out[i].y), lf_deposit_radius(grad[i].y, prm.tcell), lo, hi);
    for (uint ty = uint(lo.y) / LF_TILE; ty <= uint(hi.y) / LF_TILE; ++ty)
        for (uint tx = uint(lo.x) / LF_TILE; tx <= uint(hi.x) / LF_TILE; ++tx)
            atomicOr(tile_flag[ty * tile_ntx() + tx], LF_TILE_ACTIVE);
}
