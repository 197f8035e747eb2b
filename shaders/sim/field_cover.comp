#version 450
#extension GL_GOOGLE_include_directive : require
// The gridded thickness, step 1 of 5 (output refresh, over the active tiles;
// field_cover, footprint, footprint_sum, footprint_smooth, field): each texel's particle coverage
//   c_t = sum_j A_j W(x_t - x_j, l_j),  A_j = V_j / h_j,
// a partition of unity inside the lava that falls to 0 across its edge. The
// texels with c_t >= 1/2 carry lava (docs/METHOD.md §8). Written to field.y
// (field.x = 0); the field pass reads it and overwrites both.
// Reads (h, l) from grad.xy as written by the output refresh.
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

void main()
{
    uvec2 t = tile_texel();
    if (t.x >= prm.tnx || t.y >= prm.tny)
        return;
    vec2 x = (vec2(t) + 0.5) * prm.tcell;
    float cov = 0.0;
    if (st.count > 0u) {
        FOR_NEIGHBOURS(x, st.lv_cell[lv_], j) {
            vec2 hl = grad[j].xy;
            cov += (p_out[j].V / hl.x) * lf_wendland(length(x - vec2(p_out[j].x, p_out[j].y)), hl.y);
        } END_NEIGHBOURS
    }
    field[t.y * prm.tnx + t.x] = vec2(0.0, cov);
}
