#version 450
#extension GL_GOOGLE_include_directive : require
/* Terrain and lava meshes: a (gx x gy) grid over the texel centres,
 * displaced by the surface image (terrain: R; lava: R + G). */
#include "render_common.glsl"

layout(constant_id = 0) const int LAVA = 0;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec4 v_surf; /* R, G, B, A at the vertex */
layout(location = 2) out float v_gT;  /* G * B: temperature weighted by thickness */
layout(location = 3) out vec2 v_xy;   /* terrain-local metres, for per-pixel sampling */

ivec2 texel_of(uint gi, uint gj)
{
    uint ti = pc.dims.z > 1 ? gi * (pc.dims.x - 1) / (pc.dims.z - 1) : 0;
    uint tj = pc.dims.w > 1 ? gj * (pc.dims.y - 1) / (pc.dims.w - 1) : 0;
    return ivec2(ti, tj);
}

float height_at(ivec2 t)
{
    vec4 s = surf_at(t);
    return LAVA != 0 ? s.r + s.g : s.r;
}

void main()
{
    uint gi = uint(gl_VertexIndex) % pc.dims.z, gj = uint(gl_VertexIndex) / pc.dims.z;
    ivec2 t = texel_of(gi, gj);
    vec4 s = surf_at(t);
    float cell = pc.grid.x;
    /* normal from the neighbouring mesh vertices' texels (the mesh's own scale) */
    ivec2 tw = texel_of(gi > 0 ? gi - 1 : gi, gj), te = texel_of(min(gi + 1, pc.dims.z - 1), gj);
    ivec2 ts = texel_of(gi, gj > 0 ? gj - 1 : gj), tn = texel_of(gi, min(gj + 1, pc.dims.w - 1));
    float dx = max(float(te.x - tw.x), 1.0) * cell, dy = max(float(tn.y - ts.y), 1.0) * cell;
    v_normal = vec3(-(height_at(te) - height_at(tw)) / dx, -(height_at(tn) - height_at(ts)) / dy, 1.0);
    v_surf = s;
    v_gT = s.g * s.b;
    float z = LAVA != 0 ? s.r + s.g : s.r;
    v_xy = (vec2(t) + 0.5) * cell;
    gl_Position = pc.mvp * vec4(v_xy, z, 1.0);
}
