#version 450
#extension GL_GOOGLE_include_directive : require
// The CG's start, warm from the velocity the particles last moved by
// (imp_start, which the velocity pass leaves with c_i before its yield
// factor): c_i and the preconditioner M_i^-1 (implicit.glsl) into imp_m; the
// preconditioned residual z = M^-1 (b - A u0), b = u_explicit (the velocity
// pass), as imp_iter's u and first m; x = u0, p = q = 0; the partial sums of
// |M^-1 b|^2 and |z|^2; the step's pair lists.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    vec4 part = vec4(0.0);
    if (i < st.count) {
        Particle pi = p_out[i];
        vec2 xi = vec2(pi.x, pi.y);
        vec3 a = vec3(0.0); // sum_j V_j W'' r^ r^: xx, xy, yy
        vec2 u0 = imp_start(i).xy, ku = vec2(0.0); // (K u0)_i
        uint np = 0u, lb = imp_pairs_at(i); // the pair list (implicit.glsl), four slots at a time
        uvec4 slots = uvec4(0u);
        FOR_NEIGHBOURS(xi, 0.5 * (pi.l + st.lv_cell[lv_]), j) {
            vec4 q = nbr[j];
            vec2 d = xi - q.xy;
            float lij = 0.5 * (pi.l + q.w), r2 = dot(d, d);
            if (j == i || r2 >= lij * lij)
                continue;
            if (r2 <= 0.0)
                continue;
            float rr = sqrt(r2);
            if (++np < uint(LF_IMP_PAIRS)) {
                slots = mix(slots, uvec4(j), equal(uvec4(np % 4u), uvec4(0u, 1u, 2u, 3u)));
                if (np % 4u == 3u)
                    imp_part[lb + np / 4u] = uintBitsToFloat(slots);
            }
            vec2 n = d / rr;
            float w2 = imp_w2(q.z, rr, lij);
            a += w2 * vec3(n.x * n.x, n.x * n.y, n.y * n.y);
            ku += w2 * dot(n, u0 - imp_start(j).xy) * n;
        } END_NEIGHBOURS
        if (np < uint(LF_IMP_PAIRS) && np % 4u != 3u)
            imp_part[lb + np / 4u] = uintBitsToFloat(slots);
        imp_part[lb].x = uintBitsToFloat(min(np, uint(LF_IMP_PAIRS)));
        float ci = imp_yield_factor(pi.h, grad[i].xy) * imp_start(i).z;
        float c = st.dt * ci;
        float m00 = 1.0 + c * a.x, m01 = c * a.y, m11 = 1.0 + c * a.z, det = m00 * m11 - m01 * m01;
        imp_m[i] = vec4(m11 / det, -m01 / det, m00 / det, ci);
        vec2 b = vel[i].xy, r = b - (u0 + c * ku), bp = imp_precond(i, b), z = imp_precond(i, r);
        imp_ur[i] = vec4(u0, 0.0, 0.0);
        imp_rq[i] = vec4(z, 0.0, 0.0);
        imp_st[i] = vec4(z, 0.0, 0.0);
        part.xy = vec2(dot(bp, bp), dot(z, z));
    }
    imp_reduce(part);
}
