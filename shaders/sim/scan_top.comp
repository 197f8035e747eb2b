#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 2b: exclusive scan of the block totals in one workgroup, chunk
// by chunk with a running carry, so any number of blocks works.
#include "sim_common.glsl"
layout(local_size_x = LF_SCAN_WG) in;
shared uint tmp[LF_SCAN_WG];

void main()
{
    uint lid = gl_LocalInvocationID.x;
    uint carry = 0u;
    for (uint base = 0u; base < st.nblocks; base += LF_SCAN_WG) {
        uint i = base + lid;
        uint v = i < st.nblocks ? block_sums[i] : 0u;
        tmp[lid] = v;
        barrier();
        // Hillis-Steele inclusive scan in shared memory.
        for (uint off = 1u; off < LF_SCAN_WG; off <<= 1u) {
            uint add = lid >= off ? tmp[lid - off] : 0u;
            barrier();
            tmp[lid] += add;
            barrier();
        }
        if (i < st.nblocks)
            block_sums[i] = carry + tmp[lid] - v;
        uint total = tmp[LF_SCAN_WG - 1u];
        barrier();
        carry += total;
    }
    if (lid == 0u)
        cell_start[st.ncells + 1u] = carry;
}
