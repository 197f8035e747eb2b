#version 450
#extension GL_GOOGLE_include_directive : require
// One iteration k = arg of the preconditioned CG on A u' = u_explicit
// (implicit.glsl), in the Chronopoulos-Gear order: one operator application
// and one set of sums, with the scalars alpha, beta imp_scalar left in the
// state (alpha = beta = 0 at k = 0, imp_norm). On the preconditioned
// vectors z = M^-1 r, w^ = M^-1 w, s^ = M^-1 s (s = A p):
//   p = z + beta p, s^ = w^ + beta s^, u += alpha p, z -= alpha s^,
//   w = A z, w^ = M^-1 w;
//   partial (r, z)_D (r = M z), (w, z)_D, |z|^2 (the D inner product,
//   implicit.glsl).
// z, w^ and s^ are read from the set of iteration parity k % 2 and written
// to the other (imp_cg_rw), so a neighbour's new z is formed from what the
// pass does not write; u and p (imp_ur) are the particle's own.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x, par = pc.arg & 1u;
    vec4 part = vec4(0.0);
    if (i < st.count) {
        float alpha = st.imp_alpha, beta = st.imp_beta;
        vec4 zw = imp_cg_rw(i, par), up = imp_ur[i];
        vec2 p = zw.xy + beta * up.zw, sh = zw.zw + beta * imp_cg_s(i, par);
        vec2 u = up.xy + alpha * p, z = zw.xy - alpha * sh, k;
        IMP_K(i, z, imp_cg_z(j_, par, alpha, beta), k);
        vec2 w = z + st.dt * imp_coef(i) * k;
        imp_ur[i] = vec4(u, p);
        imp_cg_store(i, 1u - par, vec4(z, imp_precond(i, w)), sh);
        float d = imp_weight(i);
        part.xyz = vec3(d * dot(imp_unprecond(i, z), z), d * dot(w, z), dot(z, z));
    }
    imp_reduce(part);
}
