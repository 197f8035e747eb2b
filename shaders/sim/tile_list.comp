#version 450
#extension GL_GOOGLE_include_directive : require
// Active tiles, step 2: compacts the marked tiles of the scan region
// (step_begin: this refresh's lava box, the last refresh's and the tiles the
// write-back changed) into tile_list and counts them straight into the
// indirect dispatch of the tile passes. A tile active last time but not now
// is listed once more, so the field and surface clear what the lava left.
// Thread 0 also writes the renderer's particle draw {6, count, 0, 0}.
#include "sim_common.glsl"
layout(local_size_x = LF_WG) in;

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (k == 0u)
        st.draw = uint[4](6u, st.count, 0u, 0u);
    uvec2 a = uvec2(st.tile_scan[0], st.tile_scan[1]), b = uvec2(st.tile_scan[2], st.tile_scan[3]);
    if (a.x > b.x || a.y > b.y)
        return;
    uint w = b.x - a.x + 1u;
    if (k >= w * (b.y - a.y + 1u))
        return;
    uint t = (a.y + k / w) * tile_ntx() + a.x + k % w;
    uint f = tile_flag[t];
    if (f == 0u)
        return;
    tile_list[atomicAdd(dispatch_args[LF_DISPATCH_TILES * 3u], 1u)] = t;
    tile_flag[t] = (f & LF_TILE_ACTIVE) != 0u ? LF_TILE_WAS_ACTIVE : 0u;
}
