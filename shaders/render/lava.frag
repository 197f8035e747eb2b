#version 450
#extension GL_GOOGLE_include_directive : require
/* Lava where the thickness exceeds the threshold: incandescent colours by
 * temperature, or a thickness ramp (isothermal scenes), hill-shaded. */
#include "render_common.glsl"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec4 v_surf;
layout(location = 2) in float v_gT;
layout(location = 0) out vec4 o_colour;

/* Approximate incandescence of basalt: yellow-white above ~1350 K through
 * orange and red, no glow below ~900 K. Returns (colour, glow weight). */
vec4 incandescence(float T)
{
    vec3 c = vec3(0.55, 0.06, 0.03);
    c = mix(c, vec3(0.85, 0.13, 0.03), smoothstep(1000.0, 1150.0, T));
    c = mix(c, vec3(1.00, 0.45, 0.07), smoothstep(1150.0, 1250.0, T));
    c = mix(c, vec3(1.00, 0.75, 0.30), smoothstep(1250.0, 1350.0, T));
    c = mix(c, vec3(1.00, 0.84, 0.55), smoothstep(1350.0, 1450.0, T));
    return vec4(c, smoothstep(900.0, 1150.0, T));
}

void main()
{
    if (v_surf.g < pc.grid.y)
        discard;
    float shade = hill_shade(v_normal);
    int view = int(pc.grid.w);
    vec3 c;
    if (view == LF_RV_TEMPERATURE) {
        /* thickness-weighted, so the rim does not blend with the T = 0 of bare texels */
        float T = v_gT / max(v_surf.g, 1e-6);
        vec4 e = incandescence(T);
        vec3 crust = vec3(0.24, 0.14, 0.11) * shade;
        /* emission barely depends on the light; the crust is lit */
        c = mix(crust, e.rgb * (0.8 + 0.2 * shade), e.a);
    } else {
        float t = clamp(v_surf.g / max(pc.grid.z, 1e-3), 0.0, 1.0);
        vec3 ramp = mix(vec3(1.00, 0.62, 0.12), vec3(0.72, 0.06, 0.03), sqrt(t));
        c = ramp * (0.55 + 0.45 * shade);
    }
    o_colour = vec4(c, 1.0);
}
