#version 450
#extension GL_GOOGLE_include_directive : require
// BiCGStab's start from u = 0: r = r^ = b = u_explicit (the velocity pass),
// q = 0; the partial sums of |b|^2.
#include "sim_common.glsl"
#include "implicit.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    vec4 part = vec4(0.0);
    if (i < st.count) {
        vec2 b = vel[i].xy;
        imp_ur[i] = vec4(0.0, 0.0, b);
        imp_rq[i] = vec4(b, 0.0, 0.0);
        part.x = dot(b, b);
    }
    imp_reduce(part);
}
