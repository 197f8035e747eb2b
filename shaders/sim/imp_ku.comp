#version 450
#extension GL_GOOGLE_include_directive : require
// Green's model: K u' into imp_rq.xy (r^ is done with), for imp_final's true
// residual.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count)
        return;
    vec2 k;
    IMP_K(i, imp_ur[i].xy, imp_ur[j_].xy, k);
    imp_rq[i] = vec4(k, 0.0, 0.0);
}
