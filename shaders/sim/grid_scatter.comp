#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 3: scatter unsorted indices into their cell's slots. The atomic
// decrement hands out slots (in arbitrary order; grid_cell_sort fixes that)
// and leaves the histogram at zero for the next step.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count_all)
        return;
    uint key = keys[i];
    uint slot = cell_start[key] + atomicAdd(cell_count[key], 0xffffffffu) - 1u;
    sorted_idx[slot] = i;
}
