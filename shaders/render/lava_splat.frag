#version 450
#extension GL_GOOGLE_include_directive : require
/* One particle's share of the edge image's texel (lava_splat.vert), summed
 * by additive blending: R V W (the SPH thickness), G A W (the coverage,
 * a partition of unity inside the lava that falls to 0 across its edge, as
 * the simulation's field_cover), B A T W (the coverage-weighted
 * temperature), W the 2D Wendland C2 kernel (lf_kernels.h) at the texel
 * centre. */
#include "lf_shared.h"
#include "lf_kernels.h"

layout(location = 0) in vec2 v_off;
layout(location = 1) flat in vec4 v_q;
layout(location = 0) out vec4 o_sum;

void main()
{
    float w = lf_wendland(length(v_off), v_q.w);
    if (w <= 0.0)
        discard;
    o_sum = vec4(v_q.x * w, v_q.y * w, v_q.y * v_q.z * w, 0.0);
}
