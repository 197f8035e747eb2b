#version 450
#extension GL_GOOGLE_include_directive : require
/* Debug view: one flat disc per live particle (instanced, 6 vertices each,
 * vkCmdDrawIndirect with the count the surface pass wrote). */
#include "render_common.glsl"
#include "lf_shared.h"

layout(std430, set = 0, binding = 1) readonly buffer Particles { Particle p[]; };

layout(location = 0) out vec2 v_uv;
layout(location = 1) out float v_temp;

void main()
{
    const vec2 corner[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
    Particle q = p[gl_InstanceIndex];
    vec2 uv = corner[gl_VertexIndex % 6];
    float cell = pc.grid.x;
    /* bilinear terrain under the particle, plus its thickness and a small lift above the mesh */
    vec2 f = vec2(q.x, q.y) / cell - 0.5;
    ivec2 t0 = ivec2(floor(f));
    vec2 w = f - vec2(t0);
    float z00 = surf_at(t0).r, z10 = surf_at(t0 + ivec2(1, 0)).r;
    float z01 = surf_at(t0 + ivec2(0, 1)).r, z11 = surf_at(t0 + ivec2(1, 1)).r;
    float z = mix(mix(z00, z10, w.x), mix(z01, z11, w.x), w.y);
    float r = max(0.3 * q.l, 0.5 * cell);
    v_uv = uv;
    v_temp = q.T;
    gl_Position = pc.mvp * vec4(q.x + uv.x * r, q.y + uv.y * r, z + q.h + 0.25 * r, 1.0);
}
