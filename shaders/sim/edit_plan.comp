#version 450
#extension GL_GOOGLE_include_directive : require
// Sizes a terrain edit (one thread; docs/METHOD.md "Terrain edits"): the edit
// pass over the edit's texel box (the host's, in the edit buffer), the
// terrain gradient over the corners whose stencil holds a texel of that box
// (as solidify_plan.comp: corner c reads texels c-1 and c, at the edges 0..1
// and n-2..n-1), and the tiles the next refresh rescans (terrain_edit marks
// the ones it changed).
#include "sim_common.glsl"
layout(local_size_x = 1) in;

void main()
{
    uvec2 b0 = uvec2(edit_prm.box[0], edit_prm.box[1]), b1 = uvec2(edit_prm.box[2], edit_prm.box[3]);
    st.dirty = uint[4](min(st.dirty[0], b0.x / LF_TILE), min(st.dirty[1], b0.y / LF_TILE),
                       max(st.dirty[2], b1.x / LF_TILE), max(st.dirty[3], b1.y / LF_TILE));
    uvec2 n = b1 - b0 + 1u;
    uint w = LF_TEX_WG;
    dispatch_args[LF_DISPATCH_EDIT * 3u + 0u] = (n.x + w - 1u) / w;
    dispatch_args[LF_DISPATCH_EDIT * 3u + 1u] = (n.y + w - 1u) / w;
    dispatch_args[LF_DISPATCH_EDIT * 3u + 2u] = 1u;
    uvec2 c0 = uvec2(max(ivec2(b0) - 1, ivec2(0)));
    uvec2 c1 = min(b1 + 2u, uvec2(prm.tnx, prm.tny));
    uvec2 m = c1 - c0 + 1u;
    st.corner0[0] = c0.x;
    st.corner0[1] = c0.y;
    dispatch_args[LF_DISPATCH_CORNERS * 3u + 0u] = (m.x + w - 1u) / w;
    dispatch_args[LF_DISPATCH_CORNERS * 3u + 1u] = (m.y + w - 1u) / w;
    dispatch_args[LF_DISPATCH_CORNERS * 3u + 2u] = 1u;
}
