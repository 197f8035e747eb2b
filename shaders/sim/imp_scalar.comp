#version 450
#extension GL_GOOGLE_include_directive : require
// CG's scalars after imp_iter's iteration k = arg (one thread), from its
// partial sums gamma = (r, z)_D, delta = (w, z)_D and |z|^2: |z| / |b| <= tol
// (the preconditioned residual of the u the iteration left): converged;
// else beta = gamma / gamma_last (0 at k = 0) and
// alpha = gamma / (delta - beta gamma / alpha_last). Once the solve has
// stopped (converged, broken down) the iterations left dispatch nothing.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = 1) in;

void main()
{
    if (st.imp_done != 0u)
        return;
    uint k = pc.arg;
    vec4 s = imp_sum_partials();
    st.imp_iter = k + 1u;
    st.imp_rel = sqrt(s.z) / st.imp_bnorm;
    if (!(st.imp_rel > prm.imp_tol)) {
        imp_stop(LF_IMP_CONVERGED);
        return;
    }
    float gamma = s.x, beta = k == 0u ? 0.0 : gamma / st.imp_rho;
    float den = k == 0u ? s.y : s.y - beta * gamma / st.imp_alpha;
    if (!(gamma > 0.0) || !(den > 0.0)) {
        imp_stop(LF_IMP_BREAKDOWN);
        return;
    }
    st.imp_alpha = gamma / den;
    st.imp_beta = beta;
    st.imp_rho = gamma;
}
