#version 450
#extension GL_GOOGLE_include_directive : require
// Lava thickness and temperature on the terrain grid, gathered per texel
// through the sorted neighbour grid (no float atomics). Shepard-normalised,
// h = sum V W / sum A W and T = sum A T W / sum A W, where the particles cover
// the texel (sum A W >= 1/2): the field then ends at the flow's edge instead
// of smearing a kernel radius beyond it. (0, 0) where there is no lava.
// flow: the velocity averaged the same way as T, u = sum A u W / sum A W
// (the particles' depth-averaged velocity; the renderer's flow map).
// Reads (h, l) from grad.xy as written by the output refresh.
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

void main()
{
    uvec2 t = tile_texel(); // over the active tiles only; the rest stays zero
    if (t.x >= prm.tnx || t.y >= prm.tny)
        return;
    vec2 x = (vec2(t) + 0.5) * prm.tcell;
    float num = 0.0, cov = 0.0, heat = 0.0;
    vec2 mom = vec2(0.0);
    if (st.count > 0u) {
        FOR_NEIGHBOURS(x, st.lv_cell[lv_], j) {
            vec2 hl = grad[j].xy;
            float w = lf_wendland(length(x - vec2(p_out[j].x, p_out[j].y)), hl.y);
            float aw = (p_out[j].V / hl.x) * w;
            num += p_out[j].V * w;
            cov += aw;
            heat += aw * p_out[j].T;
            mom += aw * vec2(p_out[j].ux, p_out[j].uy);
        } END_NEIGHBOURS
    }
    uint k = t.y * prm.tnx + t.x;
    field[k] = cov >= 0.5 ? vec2(num, heat) / cov : vec2(0.0);
    flow[k] = cov >= 0.5 ? mom / cov : vec2(0.0);
}
