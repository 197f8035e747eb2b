/* The sky behind the terrain, a full-screen pass before it (no depth):
 * per pixel the view ray (the light block's ray_*), the zenith's colour
 * blending into the haze's towards the horizon, and below it the haze
 * alone (the ground beyond the terrain's edge, lost in the haze), plus the
 * sun's disc and its glare; exposed and tone mapped as the scene is.
 * With SKY_EMIT, a second output: no emitted light. */
#include "render_common.glsl"
#include "light_common.glsl"

layout(location = 0) out vec4 o_colour;
#if SKY_EMIT
layout(location = 1) out vec4 o_emit;
#endif

void main()
{
    vec2 ndc = 2.0 * gl_FragCoord.xy / pc.hud.xy - 1.0;
    vec3 d = normalize(lt.ray_z.xyz + ndc.x * lt.ray_x.xyz + ndc.y * lt.ray_y.xyz);
    float up = max(d.z, 0.0);
    vec3 c = mix(lt.haze_rgb.rgb, lt.zenith_rgb.rgb, 1.0 - pow(1.0 - up, 3.0));
    /* the sun: its disc (radius: the light block's tan) and a glare around it */
    float cs = dot(d, lt.sun.xyz);
    float disc_cos = 1.0 / sqrt(1.0 + lt.sun_rgb.w * lt.sun_rgb.w);
    c += lt.sun_rgb.rgb * (60.0 * smoothstep(disc_cos - 2e-5, disc_cos + 2e-5, cs) + 0.25 * pow(max(cs, 0.0), 64.0));
    o_colour = vec4(lf_display(c), 1.0);
#if SKY_EMIT
    o_emit = vec4(0.0);
#endif
}
