#version 450
#extension GL_GOOGLE_include_directive : require
// Terrain write-back (docs/METHOD.md §6): each texel of the deposit box gathers the
// solid particles whose footprint covers it through the sorted neighbour grid,
// dz = sum_j V_j W(x_t - x_j, r_j) / S_j, and adds dz to the terrain and to the
// deposit. A gather in sorted order: portable and bit-reproducible, no float
// atomics. S_j (heat.comp) normalises each footprint on this grid, so the
// volume added is V_j exactly, up to rounding.
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

void main()
{
    uvec2 t = uvec2(st.box[0], st.box[1]) + gl_GlobalInvocationID.xy;
    if (t.x > st.box[2] || t.y > st.box[3])
        return;
    vec2 x = (vec2(t) + 0.5) * prm.tcell;
    // footprints reach lf_deposit_radius(l, tcell), l at most the level's cell
    float dz = 0.0;
    FOR_NEIGHBOURS(x, lf_deposit_radius(st.lv_cell[lv_], prm.tcell), j) {
        if ((p_out[j].meta & LF_META_SOLID) == 0u)
            continue;
        float rd = lf_deposit_radius(p_out[j].l, prm.tcell);
        dz += p_out[j].V * lf_wendland(length(x - vec2(p_out[j].x, p_out[j].y)), rd) / aux[j].x;
    } END_NEIGHBOURS
    if (dz > 0.0) {
        uint k = t.y * prm.tnx + t.x;
        terrain[k] += dz;
        deposit[k] += dz;
        atomicOr(tile_flag[tile_of(t)], LF_TILE_ACTIVE);
    }
}
