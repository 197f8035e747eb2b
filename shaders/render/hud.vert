#version 450
#extension GL_GOOGLE_include_directive : require
/* The HUD box: one quad in pixels, top-left. */
#include "render_common.glsl"
#include "hud_common.glsl"

layout(location = 0) out vec2 v_px; /* pixels from the box's top-left corner */

void main()
{
    const vec2 corner[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(1, 1), vec2(0, 0), vec2(1, 1), vec2(0, 1));
    vec2 c = corner[gl_VertexIndex % 6];
    vec2 size = hud_box_size();
    vec2 px = HUD_MARGIN + c * size;
    v_px = c * size;
    gl_Position = vec4(px / pc.hud.xy * 2.0 - 1.0, 0.0, 1.0);
}
