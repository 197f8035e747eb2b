/* The lava surface, blended over the terrain. Per pixel, from the
 * particles' sums on the edge image (lava_at, render_common.glsl: below the
 * terrain's cell) interpolated bilinearly: the edge is the 0.5 contour of
 * the lava coverage, antialiased over about a pixel, and thin
 * lava is translucent; `temperature`: black-body radiance (lf_colour.h)
 * where the lava is molten, a crust of dark basalt plates (lf_crust.h:
 * three octaves, the largest LF_CRUST_PLATE_M across) with glowing cracks
 * and incandescent rims as it cools towards the solidus, the plates carried
 * by the flow (a flow map over the flow image's velocity and the simulated
 * time); plus the light the basalt (rough, normal-mapped at the rims) and
 * the melt (a faint glassy sheen) reflect (light_common.glsl), exposed and
 * tone mapped (lf_display); `thickness`: an orange to deep red ramp,
 * hill-shaded. With LAVA_EMIT, a second output carries the exposed emitted
 * radiance in linear sRGB, unclamped, before the tone map (the HDR input of
 * the glow pass: shaders/render/bloom.comp, tonemap.frag). */
#include "render_common.glsl"
#include "light_common.glsl"

#define LF_CRUST_RIM_M 0.25 /* m: how far a plate stands above the melt at its crack */

/* the simulation's flow image: R, G the lava's velocity (m/s) */
layout(set = 0, binding = 4, rgba32f) uniform readonly image2D flow_img;
/* the simulation's state: its clock t is the time of the frame's surface */
layout(std430, set = 0, binding = 5) readonly buffer SimStateBuf { SimState sim_state; };

/* The flow image interpolated bilinearly at xy, as surf_bilinear. */
vec2 flow_bilinear(vec2 xy)
{
    ivec2 t, hi = ivec2(pc.dims.xy) - 1;
    vec2 w;
    grid_cell(xy, t, w);
    return LF_IMAGE_BILINEAR(flow_img, t, w, hi, xy);
}

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec4 v_surf;
layout(location = 2) in float v_gT;
layout(location = 3) in vec2 v_xy;
layout(location = 0) out vec4 o_colour;
#if LAVA_EMIT
layout(location = 1) out vec4 o_emit;
#endif

void main()
{
    vec3 l = lava_at(v_xy, sim_state.count > 0u);
    float h = l.x;
    /* the edge: the coverage's 0.5 contour, antialiased over about a pixel */
    float w = max(fwidth(l.z), 1e-4);
    float edge = clamp((l.z - 0.5) / w + 0.5, 0.0, 1.0);
    if (edge <= 0.0)
        discard;
    /* thin lava lets the ground show through */
    float alpha = edge * (0.6 + 0.4 * l.z);
    float shade = hill_shade(v_normal);
    int view = int(pc.grid.w);
    vec3 c, emit = vec3(0.0);
    if (view == LF_RV_TEMPERATURE) {
        float T = l.y / max(h, 1e-6);
        float crust = lf_crust_fraction(T, pc.temps.x);
        /* plates in world metres, carried by the flow; the cracks close as
         * the crust fraction grows: none where it is 0, thin where it is 1;
         * antialiased over the pixel's footprint in noise units (F2 - F1
         * changes by about 1 per unit) */
        float plate_m = LF_CRUST_PLATE_M;
        float aa = max(length(fwidth(v_xy)) / plate_m, 1e-4);
        float plate = 0.0, cool = 0.0, cgx = 0.0, cgy = 0.0;
        vec2 u = vec2(0.0);
        if (crust > 0.0) {
            u = flow_bilinear(v_xy);
            plate = lf_crust_plates(v_xy.x, v_xy.y, u.x, u.y, sim_state.t, plate_m, crust, aa, cool, cgx, cgy);
        }
        /* the emitted radiance: the melt's, and the plates' surface
         * (lf_crust_surface_temperature: as hot as the melt at a crack's
         * edge, dark inside), unclamped */
        float Ts = lf_crust_surface_temperature(T, crust, cool);
        vec3 radiance = mix(lf_blackbody(T), lf_blackbody(Ts), plate);
        emit = pc.grid.z * radiance;
        /* the reflected light: the plates rough dark basalt whose grain
         * moves with them, normal-mapped (a plate's rim rises by
         * LF_CRUST_RIM_M from the crack's edge: the rim value's gradient,
         * analytic, as screen-space derivatives come in 2 x 2 blocks), the
         * melt a faint glassy sheen */
        float alb = lf_crust_albedo(v_xy.x, v_xy.y, u.x, u.y, sim_state.t);
        vec3 pos = vec3(v_xy, v_surf.r + v_surf.g);
        vec3 n = normalize(normalize(v_normal) - LF_CRUST_RIM_M * vec3(cgx, cgy, 0.0));
        vec3 v = normalize(lt.eye.xyz - pos);
        vec4 lg = light_bilinear(v_xy); /* the terrain's shadow and occlusion, the lava lying on it */
        float sun_vis = lf_sun_visibility(v_xy);
        vec3 refl = mix(LF_MELT_SHEEN * lf_lit(vec3(0.0), n, v, sun_vis, lg.g, LF_MELT_ROUGHNESS),
                        lf_lit(vec3(alb), n, v, sun_vis, lg.g, LF_CRUST_ROUGHNESS), plate);
        c = lf_display(lf_aerial(radiance + refl, pos));
    } else {
        float t = clamp(h / LF_THICKNESS_RAMP_M, 0.0, 1.0);
        vec3 ramp = mix(vec3(1.00, 0.62, 0.12), vec3(0.72, 0.06, 0.03), sqrt(t));
        c = ramp * (0.55 + 0.45 * shade);
    }
    o_colour = vec4(c, alpha);
#if LAVA_EMIT
    o_emit = vec4(emit, alpha);
#endif
}
