#version 450
#extension GL_GOOGLE_include_directive : require
// Terrain gradient on cell corners from the four surrounding cell-centre
// heights (the staggered grid of docs/METHOD.md §2); one-sided at the edges.
// Dispatched over a region from corner0: the whole grid at creation, the
// corners a deposit changed during a step (solidify_plan.comp).
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

float zc(int i, int j) { return terrain[uint(j) * prm.tnx + uint(i)]; }

void main()
{
    ivec2 c = ivec2(gl_GlobalInvocationID.xy) + ivec2(st.corner0[0], st.corner0[1]);
    int nx = int(prm.tnx), ny = int(prm.tny);
    if (c.x > nx || c.y > ny)
        return;
    int i0 = clamp(c.x - 1, 0, nx - 2), j0 = clamp(c.y - 1, 0, ny - 2);
    int ja = clamp(c.y - 1, 0, ny - 1), jb = clamp(c.y, 0, ny - 1);
    int ia = clamp(c.x - 1, 0, nx - 1), ib = clamp(c.x, 0, nx - 1);
    float gx = 0.5 * ((zc(i0 + 1, ja) - zc(i0, ja)) + (zc(i0 + 1, jb) - zc(i0, jb))) / prm.tcell;
    float gy = 0.5 * ((zc(ia, j0 + 1) - zc(ia, j0)) + (zc(ib, j0 + 1) - zc(ib, j0))) / prm.tcell;
    tgrad[uint(c.y) * (prm.tnx + 1u) + uint(c.x)] = vec2(gx, gy);
}
