#version 450
#extension GL_GOOGLE_include_directive : require
// End of the implicit solve: u' into vel (advect moves by it), the partial
// sums of the true (preconditioned) residual |M^-1 (A u' - b)|^2 (step_end decides on it), h' =
// h + dt D(u') into imp_st.x, and the bounds the next attempt takes:
// cfl min(l / |u'|, the conduction bound) and l / |u'| (the motion limit).
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

// a pair's terms of A u' (K, spiky) and of h' (the divergence, Wendland)
#define FINAL_PAIR(J_, Q_, D_, RR_, LIJ_, U_)                                                \
    {                                                                                        \
        float rr = (RR_);                                                                    \
        vec2 du = (U_) - imp_ur[J_].xy, n = (D_) / rr;                                       \
        k += imp_w2((Q_).z, rr, (LIJ_)) * dot(n, du) * n;                                    \
        div += (Q_).z * lf_wendland_dr_over_r(rr, (LIJ_)) * dot((D_), du);                   \
    }

void main()
{
    uint i = gl_GlobalInvocationID.x;
    vec4 part = vec4(0.0);
    if (i < st.count) {
        Particle pi = p_out[i];
        vec2 xi = vec2(pi.x, pi.y), u = imp_ur[i].xy, k = vec2(0.0);
        float div = 0.0;
        IMP_PAIRS(i, FINAL_PAIR, u)
        vec4 b = vel[i];
        vec2 au = u + st.dt * imp_coef(i) * k;
        vec2 res = imp_precond(i, au - b.xy);
        part.x = dot(res, res);
        imp_st[i] = vec4(pi.h + st.dt * div, 0.0, 0.0, 0.0);
        float sp = length(u), adv = sp > 0.0 ? pi.l / sp : prm.max_dt / prm.cfl;
        if (prm.thermal != 0u && prm.k_lava > 0.0)
            adv = min(adv, 0.1 * pi.l * pi.l * prm.rho_cp / prm.k_lava);
        float bound = max(prm.cfl * adv, 1e-9);
        vel[i] = vec4(u, bound, b.w);
        atomicMin(st.imp_adv_bits, floatBitsToUint(bound));
        if (sp > 0.0)
            atomicMin(st.imp_move_bits, floatBitsToUint(pi.l / sp));
    }
    imp_reduce(part);
}
