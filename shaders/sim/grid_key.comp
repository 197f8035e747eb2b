#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 1: the cell key of every particle and an integer-atomic
// histogram. Dead particles go to the last bin (ncells), so the sort also
// compacts them away.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= st.count_all)
        return;
    Particle p = p_in[i];
    uint key = st.ncells;
    if ((p.meta & LF_META_DEAD) == 0u) {
        ivec2 c = grid_cell(vec2(p.x, p.y));
        key = uint(c.y) * st.gnx + uint(c.x);
    }
    keys[i] = key;
    atomicAdd(cell_count[key], 1u);
}
