#version 450
#extension GL_GOOGLE_include_directive : require
#include "render_common.glsl"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec4 v_surf;
layout(location = 0) out vec4 o_colour;

void main()
{
    o_colour = vec4(terrain_colour(v_surf.r, v_surf.a) * hill_shade(v_normal), 1.0);
}
