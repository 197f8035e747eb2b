#version 450
#extension GL_GOOGLE_include_directive : require
// The gridded thickness, step 3 of 5 (output refresh, per particle): the
// footprints' grid sums S_i (footprint.comp, grad.z) vary from particle to
// particle with where each kernel falls on the texels, and a per-particle
// 1/S_i puts that scatter into the field (a pond's surface 2.7 % rough
// against 2 % for the Shepard field). The correction is spread instead over
// the particle's neighbours, conservatively (docs/METHOD.md §8): particle k
// hands its volume V_k to its neighbours i in proportion to psi_ik V_i S_i,
//   D_k = sum_i psi_ik V_i S_i   -> grad.w,
// psi_ik = W(r_ik, (l_i + l_k) / 2) (symmetric), over the particles with
// S_i > 0. A particle with S_k < 0 (no covered texel) keeps its own
// footprint: D_k = 0.
// Reads (h, l, S) from grad.xyz.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (k >= st.count)
        return;
    vec4 g = grad[k];
    if (g.z <= 0.0) {
        grad[k].w = 0.0;
        return;
    }
    vec2 xk = vec2(p_out[k].x, p_out[k].y);
    float D = 0.0;
    FOR_NEIGHBOURS(xk, max(st.lv_cell[lv_], g.y), i) {
        vec3 hls = grad[i].xyz;
        if (hls.z > 0.0)
            D += lf_wendland(length(xk - vec2(p_out[i].x, p_out[i].y)), 0.5 * (hls.y + g.y)) * p_out[i].V * hls.z;
    } END_NEIGHBOURS
    grad[k].w = D;
}
