#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 2c: exclusive scan inside each block plus the block's offset:
// cell_start[c] is the first sorted slot of cell c.
#include "sim_common.glsl"
layout(local_size_x = LF_SCAN_WG) in;
shared uint tmp[LF_SCAN_WG];

void main()
{
    uint n = st.ncells + 1u;
    uint lid = gl_LocalInvocationID.x;
    uint base = gl_WorkGroupID.x * LF_SCAN_BLOCK + lid * LF_SCAN_PER_THREAD;
    uint v[LF_SCAN_PER_THREAD];
    uint s = 0u;
    for (uint k = 0u; k < LF_SCAN_PER_THREAD; ++k) {
        v[k] = base + k < n ? cell_count[base + k] : 0u;
        s += v[k];
    }
    tmp[lid] = s;
    barrier();
    for (uint off = 1u; off < LF_SCAN_WG; off <<= 1u) {
        uint add = lid >= off ? tmp[lid - off] : 0u;
        barrier();
        tmp[lid] += add;
        barrier();
    }
    uint run = block_sums[gl_WorkGroupID.x] + tmp[lid] - s;
    for (uint k = 0u; k < LF_SCAN_PER_THREAD; ++k) {
        if (base + k < n)
            cell_start[base + k] = run;
        run += v[k];
    }
}
