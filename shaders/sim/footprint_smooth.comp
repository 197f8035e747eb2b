#version 450
#extension GL_GOOGLE_include_directive : require
// The gridded thickness, step 4 of 5 (output refresh, per particle): the
// smoothed normalisation (docs/METHOD.md §8). Particle j receives
//   f_j = sum_k psi_jk V_k / D_k      (footprint_sum's D_k in grad.w)
// per unit of its own volume and footprint, so that
//   sum_j V_j S_j f_j = sum_k (V_k / D_k) sum_j psi_jk V_j S_j = sum_k V_k:
// the field still integrates to the lava's volume, while f_j, an average of
// 1 / S over the neighbours, varies smoothly. Written as the effective
// footprint 1 / f_j over S_j in grad.z, the field pass's divisor; a lone
// particle (S_j < 0) keeps its -S_j.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint j = gl_GlobalInvocationID.x;
    if (j >= st.count)
        return;
    vec4 g = grad[j];
    if (g.z <= 0.0)
        return;
    vec2 xj = vec2(p_out[j].x, p_out[j].y);
    float f = 0.0;
    FOR_NEIGHBOURS(xj, max(st.lv_cell[lv_], g.y), k) {
        vec2 lD = grad[k].yw;
        if (lD.y > 0.0)
            f += lf_wendland(length(xj - vec2(p_out[k].x, p_out[k].y)), 0.5 * (lD.x + g.y)) * p_out[k].V / lD.y;
    } END_NEIGHBOURS
    grad[j].z = 1.0 / f;
}
