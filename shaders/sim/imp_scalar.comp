#version 450
#extension GL_GOOGLE_include_directive : require
// BiCGStab's scalars after imp_iter's phase arg % 3 (one thread), from its
// partial sums; once the solve has stopped (converged, broken down) the
// iterations left dispatch nothing.
//   0: alpha = rho / (r^ . v)
//   1: an iteration done; |s| / |b| <= tol: converged (phase 2 still applies
//      alpha p, with omega = 0); else omega = (t . s) / (t . t)
//   2: |r| / |b| <= tol: converged; else beta = (rho' / rho)(alpha / omega)
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = 1) in;

void main()
{
    uint phase = pc.arg % 3u;
    if (st.imp_done != 0u) {
        if (st.imp_done == LF_IMP_HALF && phase == 2u)
            imp_stop(LF_IMP_CONVERGED);
        return;
    }
    vec4 s = imp_sum_partials();
    if (phase == 0u) {
        if (s.x == 0.0)
            imp_stop(LF_IMP_BREAKDOWN);
        else
            st.imp_alpha = st.imp_rho / s.x;
    } else if (phase == 1u) {
        st.imp_iter += 1u;
        st.imp_rel = sqrt(s.x) / st.imp_bnorm;
        if (!(st.imp_rel > prm.imp_tol)) {
            st.imp_omega = 0.0;
            st.imp_done = LF_IMP_HALF;
        } else {
            st.imp_omega = s.y > 0.0 ? s.z / s.y : 0.0;
        }
    } else {
        st.imp_rel = sqrt(s.x) / st.imp_bnorm;
        float rho1 = s.y;
        if (!(st.imp_rel > prm.imp_tol))
            imp_stop(LF_IMP_CONVERGED);
        else if (rho1 == 0.0 || st.imp_omega == 0.0)
            imp_stop(LF_IMP_BREAKDOWN);
        else {
            st.imp_beta = (rho1 / st.imp_rho) * (st.imp_alpha / st.imp_omega);
            st.imp_rho = rho1;
        }
    }
}
