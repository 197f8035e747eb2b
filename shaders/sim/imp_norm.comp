#version 450
#extension GL_GOOGLE_include_directive : require
// |M^-1 b| (at least lf_imp_bnorm_floor), the starting residual |M^-1 r| of
// the warm start (imp_setup), and CG's first scalars (alpha = beta = 0: the
// first iteration only forms w = A z and the sums).
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = 1) in;

void main()
{
    vec4 s = imp_sum_partials();
    float bnorm = max(sqrt(s.x), lf_imp_bnorm_floor(st.count, prm.l_ref, st.dt));
    st.imp_bnorm = bnorm > 0.0 ? bnorm : 1.0;
    st.imp_rel = sqrt(s.y) / st.imp_bnorm;
    st.imp_rho = 0.0;
    st.imp_alpha = 0.0;
    st.imp_beta = 0.0;
    if (!(st.imp_rel > prm.imp_tol))
        imp_stop(LF_IMP_CONVERGED);
}
