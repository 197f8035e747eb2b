#version 450
#extension GL_GOOGLE_include_directive : require
// Green's model: the first half of imp_iter's operator, k = K x, which the
// Green's sum then reads at the neighbours (arg % 3):
//   0: p = r + beta q into imp_pv.xy, K p into imp_st.xy
//   1: s = r - alpha v and K s into imp_st
//   2: nothing
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x, phase = pc.arg % 3u;
    if (i >= st.count || phase == 2u)
        return;
    vec2 k;
    if (phase == 0u) {
        float beta = st.imp_beta;
        vec2 p = imp_ur[i].zw + beta * imp_rq[i].zw;
        IMP_K(i, p, imp_ur[j_].zw + beta * imp_rq[j_].zw, k);
        imp_pv[i] = vec4(p, 0.0, 0.0);
        imp_st[i] = vec4(k, 0.0, 0.0);
    } else {
        float alpha = st.imp_alpha;
        vec2 s = imp_ur[i].zw - alpha * imp_pv[i].zw;
        IMP_K(i, s, imp_ur[j_].zw - alpha * imp_pv[j_].zw, k);
        imp_st[i] = vec4(s, k);
    }
}
