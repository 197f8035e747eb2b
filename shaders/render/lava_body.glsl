/* The lava surface, blended over the terrain. Per pixel, from the surface
 * image interpolated bilinearly: the edge is the 0.5 contour of the lava
 * coverage (render_common.glsl), antialiased over about a pixel, and thin
 * lava is translucent; `temperature`: black-body emission (lf_colour.h) where the
 * lava is molten, a crust of dark plates with glowing cracks as it cools
 * towards the solidus; `thickness`: an orange to deep red ramp, hill-shaded.
 * With LAVA_EMIT, a second output carries the emitted light in linear sRGB,
 * unclamped (the HDR input of the glow pass: shaders/render/bloom.comp). */
#include "render_common.glsl"
#define LF_BB_UBO_BINDING 3 /* the black-body table (src/render/render.c) */
#include "lf_colour.h"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec4 v_surf;
layout(location = 2) in float v_gT;
layout(location = 3) in vec2 v_xy;
layout(location = 0) out vec4 o_colour;
#if LAVA_EMIT
layout(location = 1) out vec4 o_emit;
#endif

vec2 cell_hash(vec2 p)
{
    p = vec2(dot(p, vec2(127.1, 311.7)), dot(p, vec2(269.5, 183.3)));
    return fract(sin(p) * 43758.5453);
}

/* Cellular (Worley) noise: F2 - F1, 0 on the borders between cells. */
float plate_border(vec2 p)
{
    vec2 i0 = floor(p);
    float f1 = 8.0, f2 = 8.0;
    for (int j = -1; j <= 1; j++)
        for (int i = -1; i <= 1; i++) {
            vec2 c = i0 + vec2(i, j);
            float d = length(c + cell_hash(c) - p);
            if (d < f1) {
                f2 = f1;
                f1 = d;
            } else if (d < f2) {
                f2 = d;
            }
        }
    return f2 - f1;
}

void main()
{
    vec3 l = lava_bilinear(v_xy);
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
        /* plates about 6 cells across (at least 3 m), fixed in the terrain's frame */
        float e = plate_border(v_xy / max(6.0 * pc.grid.x, 3.0));
        /* the cracks close as the crust fraction grows: none where it is 0, thin where it is 1 */
        float crack_w = mix(0.6, 0.04, crust);
        float ew = max(fwidth(e), 1e-4);
        float plate = smoothstep(crack_w - ew, crack_w + ew, e) * smoothstep(0.0, 0.15, crust);
        vec3 molten = lf_blackbody(T);
        /* plates: dark lit basalt, their surface a few hundred kelvin cooler than the melt */
        vec3 rock = vec3(0.035, 0.030, 0.028) * shade * 1.6 + lf_blackbody(T - 250.0);
        vec3 lin = mix(molten, rock, plate);
        emit = mix(molten, lf_blackbody(T - 250.0), plate);
        c = vec3(lf_srgb_encode(lin.r), lf_srgb_encode(lin.g), lf_srgb_encode(lin.b));
    } else {
        float t = clamp(h / max(pc.grid.z, 1e-3), 0.0, 1.0);
        vec3 ramp = mix(vec3(1.00, 0.62, 0.12), vec3(0.72, 0.06, 0.03), sqrt(t));
        c = ramp * (0.55 + 0.45 * shade);
    }
    o_colour = vec4(c, alpha);
#if LAVA_EMIT
    o_emit = vec4(emit, alpha);
#endif
}
