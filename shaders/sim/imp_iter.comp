#version 450
#extension GL_GOOGLE_include_directive : require
// One iteration k = arg of the preconditioned CG on A u' = u_explicit
// (implicit.glsl), pipelined (Ghysels and Vanroose 2014): one operator
// application, on m = M^-1 w of the last iteration, and one set of sums,
// with the scalars alpha, beta imp_scalar left in the state. With
// u = M^-1 r, q = M^-1 s, z = A q (s = A p):
//   n = A m, z = n + beta z, q = m + beta q, p = u + beta p,
//   x += alpha p, u -= alpha q, w -= alpha z, m = M^-1 w;
//   partial (r, u)_D (r = M u), (w, u)_D, |u|^2 (the D inner product).
// k = 0 only forms w = A u0 (m = u0, imp_setup). x, p (imp_ur), u, q
// (imp_rq) and z, w (imp_pv) are the particle's own; m alternates between
// two sets by the parity of k (imp_cg_m), so the pass reads its neighbours'
// m from the set it does not write.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x, par = pc.arg & 1u;
    vec4 part = vec4(0.0);
    if (i < st.count) {
        float alpha = st.imp_alpha, beta = st.imp_beta;
        vec2 m = imp_cg_m(i, par), n;
        IMP_K(i, m, imp_cg_m(j_, par), n);
        n = m + st.dt * imp_coef(i) * n;
        vec4 xp = imp_ur[i], uq = imp_rq[i], zw = imp_pv[i];
        if (pc.arg == 0u) { // w = A u0; nothing moves
            zw = vec4(0.0, 0.0, n);
        } else {
            vec2 z = n + beta * zw.xy, q = m + beta * uq.zw, p = uq.xy + beta * xp.zw;
            xp = vec4(xp.xy + alpha * p, p);
            uq = vec4(uq.xy - alpha * q, q);
            zw = vec4(z, zw.zw - alpha * z);
        }
        imp_ur[i] = xp;
        imp_rq[i] = uq;
        imp_pv[i] = zw;
        vec2 u = uq.xy, w = zw.zw;
        imp_cg_store_m(i, 1u - par, imp_precond(i, w));
        float d = imp_weight(i);
        part.xyz = vec3(d * dot(imp_unprecond(i, u), u), d * dot(w, u), dot(u, u));
    }
    imp_reduce(part);
}
