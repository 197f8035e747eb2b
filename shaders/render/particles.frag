#version 450
#extension GL_GOOGLE_include_directive : require
#include "render_common.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 1) in float v_temp;
layout(location = 0) out vec4 o_colour;

void main()
{
    float d = dot(v_uv, v_uv);
    if (d > 1.0)
        discard;
    /* blue discs (no terrain or lava colour is blue), paler when hot; a dark rim */
    float hot = pc.temps.x > 0.0 ? clamp((v_temp - pc.temps.y) / max(1450.0 - pc.temps.y, 1.0), 0.0, 1.0) : 0.0;
    vec3 c = mix(vec3(0.10, 0.45, 1.00), vec3(0.55, 0.85, 1.00), hot);
    o_colour = vec4(d > 0.7 ? c * 0.45 : c, 1.0);
}
