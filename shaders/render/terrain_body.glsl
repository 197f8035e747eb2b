/* The terrain, hill-shaded and coloured by elevation and deposit, under
 * the map overlay where one is set; with
 * TERRAIN_EMIT (the glow path) also a second output, no emitted light. */
#include "render_common.glsl"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec4 v_surf;
layout(location = 3) in vec2 v_xy;
layout(location = 0) out vec4 o_colour;
#if TERRAIN_EMIT
layout(location = 1) out vec4 o_emit;
#endif

void main()
{
    /* the deposit per pixel (bilinear), so cooled rock keeps the flow's outline on a decimated mesh */
    float deposit = pc.temps.x > 0.0 ? surf_bilinear(v_xy).a : v_surf.a;
    vec3 c = terrain_colour(v_surf.r, deposit);
    /* the map over the terrain colour, edge antialiased over a pixel, hill-shaded with it */
    vec2 ov = overlay_bilinear(v_xy);
    float edge = clamp((ov.y - 0.5) / max(fwidth(ov.y), 1e-4) + 0.5, 0.0, 1.0);
    c = mix(c, overlay_ramp(ov.x), OVERLAY_OPACITY * edge);
    o_colour = vec4(c * hill_shade(v_normal), 1.0);
#if TERRAIN_EMIT
    o_emit = vec4(0.0);
#endif
}
