#version 450
#extension GL_GOOGLE_include_directive : require
// Sort, step 1: the level and cell key of every particle and an integer-atomic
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
        // the level of the kernel it wants (l <= l_want: thickness clamps l to it)
        uint k = level_of(p.l_want);
        ivec2 c = lv_cell_of(k, vec2(p.x, p.y));
        key = st.lv_base[k] + uint(c.y) * st.lv_gnx[k] + uint(c.x);
        p_in[i].meta = (p.meta & ~LF_META_LEVEL_BITS) | (k << LF_META_LEVEL_SHIFT);
    }
    keys[i] = key;
    atomicAdd(cell_count[key], 1u);
}
