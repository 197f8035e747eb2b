/* The terrain: its material by slope, curvature and elevation with
 * detail noise (lf_terrain_albedo, shaders/common/lf_light.h; no
 * vegetation where the lava's light scorches the ground: lf_scorch), basalt
 * where lava solidified (glowing while fresh: lf_deposit_temperature of
 * its age, from the dates terrain_light.comp keeps), under the map overlay where one is set; lit by the
 * sun (with the heightfield's shadow: the light image's horizon toward it)
 * and the sky (with the light image's ambient occlusion) and, in the
 * temperature view of a thermal scene, by the lava nearby (its emission
 * blurred on the terrain's grid: lava_light.comp), seen through the haze
 * (aerial perspective), exposed and tone mapped; with TERRAIN_EMIT
 * (the glow path) also a second output, the fresh rock's emitted light. */
#include "render_common.glsl"
#include "light_common.glsl"

/* the deposits' dates (terrain_light.comp's copy image: B the simulated time a texel's deposit last grew) */
layout(set = 0, binding = 10, rgba32f) uniform readonly image2D dep_seen;
/* the simulation's state: its clock t is the time of the frame's surface */
layout(std430, set = 0, binding = 5) readonly buffer SimStateBuf { SimState sim_state; };

/* The simulated time the deposit at xy last grew, bilinear between the
 * texels (an undated deposit counts as 10^4 s old). */
float deposit_time(vec2 xy)
{
    ivec2 t, hi = ivec2(pc.dims.xy) - 1;
    vec2 w;
    grid_cell(xy, t, w);
    float lo = sim_state.t - 1e4;
    float a = max(imageLoad(dep_seen, clamp(t, ivec2(0), hi)).b, lo), b = max(imageLoad(dep_seen, clamp(t + ivec2(1, 0), ivec2(0), hi)).b, lo);
    float c = max(imageLoad(dep_seen, clamp(t + ivec2(0, 1), ivec2(0), hi)).b, lo), d = max(imageLoad(dep_seen, clamp(t + ivec2(1, 1), ivec2(0), hi)).b, lo);
    return mix(mix(a, b, w.x), mix(c, d, w.x), w.y);
}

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
    vec3 n = normalize(v_normal);
    vec3 pos = vec3(v_xy, v_surf.r);
    vec4 lg = light_bilinear(v_xy);
    float tan_slope = length(n.xy) / max(n.z, 1e-3);
    float elev = clamp((v_surf.r - pc.temps.z) / max(pc.temps.w - pc.temps.z, 1e-3), 0.0, 1.0);
    float detail = lf_terrain_detail(v_xy.x, v_xy.y, length(fwidth(v_xy)));
    vec3 lava_l = lf_lava_light(v_xy);
    float scorch = lf_scorch(lf_luminance(lava_l)); /* nothing grows beside the lava */
    vec3 alb = vec3(lf_terrain_albedo(tan_slope, lg.b, elev, detail, scorch, 0),
                    lf_terrain_albedo(tan_slope, lg.b, elev, detail, scorch, 1),
                    lf_terrain_albedo(tan_slope, lg.b, elev, detail, scorch, 2));
    /* solidified lava: basalt, from 2 mm to 3 cm of deposit */
    alb = mix(alb, vec3(lf_basalt_albedo(v_xy.x, v_xy.y)), smoothstep(0.002, 0.03, deposit));
    /* the map over the ground, its ramp's colour as an albedo, edge antialiased over a pixel */
    vec2 ov = overlay_bilinear(v_xy);
    float edge = clamp((ov.y - 0.5) / max(fwidth(ov.y), 1e-4) + 0.5, 0.0, 1.0);
    vec3 ramp = overlay_ramp(ov.x);
    ramp = vec3(lf_srgb_decode(ramp.r), lf_srgb_decode(ramp.g), lf_srgb_decode(ramp.b));
    alb = mix(alb, ramp, OVERLAY_OPACITY * edge);
    vec3 v = normalize(lt.eye.xyz - pos);
    vec3 c = lf_lit(alb, n, v, lf_sun_visibility(v_xy), lg.g, LF_TERRAIN_ROUGHNESS) + alb * lava_l;
    /* fresh rock glows: its surface cools from the solidus with its age (lf_deposit_temperature) */
    vec3 glow = vec3(0.0);
    if (pc.temps.x > 0.0 && deposit > 0.002) {
        float Td = lf_deposit_temperature(sim_state.t - deposit_time(v_xy), pc.temps.x, pc.temps.y);
        glow = smoothstep(0.002, 0.03, deposit) * lf_blackbody(Td);
    }
    o_colour = vec4(lf_display(lf_aerial(c + glow, pos)), 1.0);
#if TERRAIN_EMIT
    o_emit = vec4(pc.grid.z * glow, 1.0);
#endif
}
