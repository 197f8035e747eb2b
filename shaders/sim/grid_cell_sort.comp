#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 4: order each cell's slots by unsorted index (insertion sort;
// cells hold a few dozen particles). Together with the counting sort this is
// a stable sort by cell, so a run is bit-reproducible on one device.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint c = gl_GlobalInvocationID.x;
    if (c >= st.ncells) // the dead bin needs no order
        return;
    uint s = cell_start[c], e = cell_start[c + 1u];
    for (uint a = s + 1u; a < e; ++a) {
        uint v = sorted_idx[a];
        uint b = a;
        while (b > s && sorted_idx[b - 1u] > v) {
            sorted_idx[b] = sorted_idx[b - 1u];
            --b;
        }
        sorted_idx[b] = v;
    }
}
