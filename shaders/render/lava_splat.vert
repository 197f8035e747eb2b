#version 450
#extension GL_GOOGLE_include_directive : require
/* The lava's edges below the terrain's cell: each live particle splatted as
 * a quad over its kernel's support onto the edge image, F x F texels per
 * terrain texel (src/render/render.c), with additive blending (in primitive
 * order, so the sums are the same every frame: no float atomics). Instanced,
 * 6 vertices per particle, vkCmdDrawIndirect on SimState.draw.
 * Push constants (render_common.glsl's block): mvp maps terrain-local metres
 * onto the edge image (row 0 south), grid.x is the edge image's texel (m). */
#include "render_common.glsl"
#include "lf_shared.h"

layout(std430, set = 0, binding = 1) readonly buffer Particles { Particle p[]; };

layout(location = 0) out vec2 v_off;    /* from the particle, m */
layout(location = 1) flat out vec4 v_q; /* V, A = V / h, T, the splat's radius */

void main()
{
    const vec2 corner[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
    Particle q = p[gl_InstanceIndex];
    /* the kernel radius, but at least 1.5 edge texels, so that a small
     * kernel's sum over the texels still holds its integral */
    float r = max(q.l, 1.5 * pc.grid.x);
    bool live = (q.meta & LF_META_DEAD) == 0u && q.h > 0.0;
    vec2 off = corner[gl_VertexIndex % 6] * r;
    v_off = off;
    v_q = vec4(q.V, live ? q.V / q.h : 0.0, q.T, r);
    /* a dead particle's quad collapses to a point: no fragment */
    gl_Position = pc.mvp * vec4(vec2(q.x, q.y) + (live ? off : vec2(0.0)), 0.0, 1.0);
}
