#version 450
#extension GL_GOOGLE_include_directive : require
// One third of a BiCGStab iteration (arg % 3) on M^-1 A (implicit.glsl),
// with the scalars imp_scalar left in the state:
//   0: p = r + beta q, v = M^-1 A p     partial r^ . v
//   1: s = r - alpha v, t = M^-1 A s    partial s . s, t . t, t . s
//   2: u += alpha p + omega s, r = s - omega t, q = p - omega v
//                                       partial r . r, r^ . r
// A neighbour's p (phase 0) or s (phase 1) is formed from what the pass does
// not write, so no pass reads a value another invocation writes.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x, phase = pc.arg % 3u;
    vec4 part = vec4(0.0);
    if (i < st.count) {
        float dtc = st.dt * imp_coef(i);
        if (phase == 0u) {
            float beta = st.imp_beta;
            vec2 p = imp_ur[i].zw + beta * imp_rq[i].zw, k;
            IMP_K(i, p, imp_ur[j_].zw + beta * imp_rq[j_].zw, k);
            vec2 v = imp_precond(i, p + dtc * k);
            imp_pv[i] = vec4(p, v);
            part.x = dot(imp_rq[i].xy, v);
        } else if (phase == 1u) {
            float alpha = st.imp_alpha;
            vec2 s = imp_ur[i].zw - alpha * imp_pv[i].zw, k;
            IMP_K(i, s, imp_ur[j_].zw - alpha * imp_pv[j_].zw, k);
            vec2 t = imp_precond(i, s + dtc * k);
            imp_st[i] = vec4(s, t);
            part.xyz = vec3(dot(s, s), dot(t, t), dot(t, s));
        } else {
            float alpha = st.imp_alpha, om = st.imp_omega;
            vec4 ur = imp_ur[i], pv = imp_pv[i], sv = imp_st[i];
            vec2 rh = imp_rq[i].xy;
            vec2 u = ur.xy + alpha * pv.xy + om * sv.xy;
            vec2 r = sv.xy - om * sv.zw;
            imp_ur[i] = vec4(u, r);
            imp_rq[i] = vec4(rh, pv.xy - om * pv.zw);
            part.xy = vec2(dot(r, r), dot(rh, r));
        }
    }
    imp_reduce(part);
}
