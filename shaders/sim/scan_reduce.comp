#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 2a: per-block totals of the histogram (reduce-then-scan; no
// decoupled look-back, which needs forward-progress guarantees lavapipe and
// some vendors lack).
#include "sim_common.glsl"
layout(local_size_x = LF_SCAN_WG) in;
shared uint partial[LF_SCAN_WG];

void main()
{
    uint n = st.ncells + 1u;
    uint base = gl_WorkGroupID.x * LF_SCAN_BLOCK + gl_LocalInvocationID.x * LF_SCAN_PER_THREAD;
    uint s = 0u;
    for (uint k = 0u; k < LF_SCAN_PER_THREAD; ++k)
        if (base + k < n)
            s += cell_count[base + k];
    partial[gl_LocalInvocationID.x] = s;
    barrier();
    for (uint off = LF_SCAN_WG / 2u; off > 0u; off >>= 1u) {
        if (gl_LocalInvocationID.x < off)
            partial[gl_LocalInvocationID.x] += partial[gl_LocalInvocationID.x + off];
        barrier();
    }
    if (gl_LocalInvocationID.x == 0u)
        block_sums[gl_WorkGroupID.x] = partial[0];
}
