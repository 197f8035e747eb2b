#version 450
#extension GL_GOOGLE_include_directive : require
// The gridded thickness, step 5 of 5 (output refresh, over the active tiles),
// with temperature and velocity, gathered per texel through the sorted
// neighbour grid (no float atomics: portable and bit-reproducible). Where the
// particles cover the texel (c_t >= 1/2, field_cover's c_t in field.y):
//   h = (1 / c_t) sum_j V_j W_j / S_j      (S_j in grad.z: footprint_smooth's
//                                           effective footprint 1 / f_j)
// a Shepard-normalised field whose particle shares are each normalised on the
// grid, so that sum_t h_t cell^2 is the lava's volume (docs/METHOD.md §8),
// and T = sum A T W / c_t, u = sum A u W / c_t (A = V/h), the averages of
// the particles' temperature and depth-averaged velocity (the renderer's
// flow map). The field ends at the flow's edge instead of smearing a kernel
// radius beyond it. A particle with S_j < 0 (footprint.comp: it reaches no
// covered texel) adds V_j W(x_t - x_j, r_j) / |S_j| on its own footprint,
// r_j = lf_deposit_radius(l_j, cell), with its T and u where c_t < 1/2.
// (0, 0) where there is no lava.
// Reads (h, l, S) from grad.xyz as written by the output refresh.
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

void main()
{
    uvec2 t = tile_texel(); // over the active tiles only; the rest stays zero
    if (t.x >= prm.tnx || t.y >= prm.tny)
        return;
    uint k = t.y * prm.tnx + t.x;
    vec2 x = (vec2(t) + 0.5) * prm.tcell;
    float cov = field[k].y;
    bool covered = cov >= 0.5;
    float num = 0.0, heat = 0.0, lone = 0.0, lone_heat = 0.0;
    vec2 mom = vec2(0.0), lone_mom = vec2(0.0);
    if (st.count > 0u) {
        FOR_NEIGHBOURS(x, lf_deposit_radius(st.lv_cell[lv_], prm.tcell), j) {
            vec3 hls = grad[j].xyz;
            float r = length(x - vec2(p_out[j].x, p_out[j].y));
            float w = lf_wendland(r, hls.y);
            float aw = (p_out[j].V / hls.x) * w;
            if (hls.z > 0.0)
                num += p_out[j].V * w / hls.z;
            heat += aw * p_out[j].T;
            mom += aw * vec2(p_out[j].ux, p_out[j].uy);
            if (hls.z < 0.0) {
                float c = p_out[j].V * lf_wendland(r, lf_deposit_radius(hls.y, prm.tcell)) / -hls.z;
                lone += c;
                lone_heat += c * p_out[j].T;
                lone_mom += c * vec2(p_out[j].ux, p_out[j].uy);
            }
        } END_NEIGHBOURS
    }
    float h = (covered ? num / cov : 0.0) + lone;
    if (covered) {
        field[k] = vec2(h, heat / cov);
        flow[k] = mom / cov;
    } else if (lone > 0.0) {
        field[k] = vec2(h, lone_heat / lone);
        flow[k] = lone_mom / lone;
    } else {
        field[k] = vec2(0.0);
        flow[k] = vec2(0.0);
    }
}
