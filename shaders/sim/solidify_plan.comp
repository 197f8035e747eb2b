#version 450
#extension GL_GOOGLE_include_directive : require
// Sizes the write-back (one thread): the deposit gather runs over this step's
// deposit box, and the terrain gradient over the corners whose stencil holds
// a changed texel (corner c reads texels c-1 and c, at the edges 0..1 and
// n-2..n-1). Nothing solidified: both stay at zero (step_begin).
#include "sim_common.glsl"
layout(local_size_x = 1) in;

void main()
{
    if (st.n_solid == 0u)
        return;
    uvec2 b0 = uvec2(st.box[0], st.box[1]), b1 = uvec2(st.box[2], st.box[3]);
    // the next refresh scans these tiles (the deposit pass marks them)
    st.dirty = uint[4](min(st.dirty[0], b0.x / LF_TILE), min(st.dirty[1], b0.y / LF_TILE),
                       max(st.dirty[2], b1.x / LF_TILE), max(st.dirty[3], b1.y / LF_TILE));
    uvec2 n = b1 - b0 + 1u;
    uint w = LF_TEX_WG;
    dispatch_args[LF_DISPATCH_DEPOSIT * 3u + 0u] = (n.x + w - 1u) / w;
    dispatch_args[LF_DISPATCH_DEPOSIT * 3u + 1u] = (n.y + w - 1u) / w;
    dispatch_args[LF_DISPATCH_DEPOSIT * 3u + 2u] = 1u;
    uvec2 c0 = uvec2(max(ivec2(b0) - 1, ivec2(0)));
    uvec2 c1 = min(b1 + 2u, uvec2(prm.tnx, prm.tny));
    uvec2 m = c1 - c0 + 1u;
    st.corner0[0] = c0.x;
    st.corner0[1] = c0.y;
    dispatch_args[LF_DISPATCH_CORNERS * 3u + 0u] = (m.x + w - 1u) / w;
    dispatch_args[LF_DISPATCH_CORNERS * 3u + 1u] = (m.y + w - 1u) / w;
    dispatch_args[LF_DISPATCH_CORNERS * 3u + 2u] = 1u;
}
