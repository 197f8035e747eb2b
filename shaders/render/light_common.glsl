/* The lighting of the renderer's fragment shaders (terrain, lava, sky):
 * the frame's light block, the shading, the aerial perspective and the
 * display transform. Include after render_common.glsl. */
#define LF_BB_UBO_BINDING 3 /* the black-body table (src/render/render.c) */
#include "lf_colour.h"
#include "lf_light.h"

/* The frame's light (src/render/render.c fills it from the preset of
 * shaders/common/lf_light.h that lf_render_desc.time names); radiance in
 * lf_blackbody units (lf_colour.h), before the exposure. */
layout(std140, set = 0, binding = 7) uniform Light {
    vec4 eye;        /* xyz: the camera (terrain-local m); w: the haze's extinction (1/m) */
    vec4 sun;        /* xyz: unit vector towards the sun; w: tan of its elevation */
    vec4 sun_rgb;    /* a white Lambertian surface facing the sun; w: tan of the sun's angular radius */
    vec4 sky_rgb;    /* a horizontal one under the open sky; w: the lava light's gain */
    vec4 haze_rgb;   /* the haze, and the sky at the horizon */
    vec4 zenith_rgb; /* the sky straight up */
    vec4 ray_x, ray_y, ray_z; /* the view ray through NDC (x, y): ray_z + x ray_x + y ray_y */
} lt;

#define LF_PI 3.14159265

/* the terrain's light (shaders/render/terrain_light.comp): R the horizon's
 * tangent toward the sun, G the ambient occlusion, B the curvature */
layout(set = 0, binding = 8, rgba32f) uniform readonly image2D light_img;

/* the lava's light on the terrain's grid (shaders/render/lava_light.comp),
 * in blocks of lt.haze_rgb.w texels */
layout(set = 0, binding = 9, rgba16f) uniform readonly image2D lava_light;

/* The light the lava sends to the ground at xy (terrain-local metres):
 * its blurred emission, bilinear between the blocks' centres, times the
 * lava light's gain (lt.sky_rgb.w: the share of the sky a point beside a
 * wide pool sees filled with lava; 0 without it). */
vec3 lf_lava_light(vec2 xy)
{
    if (lt.sky_rgb.w <= 0.0)
        return vec3(0.0);
    ivec2 hi = imageSize(lava_light) - 1;
    vec2 f = xy / (pc.grid.x * lt.haze_rgb.w) - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0);
    return lt.sky_rgb.w * LF_IMAGE_BILINEAR(lava_light, t, w, hi, rgb);
}

/* The light image at xy (terrain-local metres), bilinear between the texel centres. */
vec4 light_bilinear(vec2 xy)
{
    ivec2 t, hi = ivec2(pc.dims.xy) - 1;
    vec2 w;
    grid_cell(xy, t, w);
    return LF_IMAGE_BILINEAR(light_img, t, w, hi, rgba);
}

/* The sun's visibility at xy (terrain-local metres): 0 to 1 over the
 * disc's angular diameter (the penumbra: a tangent band of +-tan(radius)
 * (1 + tan^2 elevation)) as the horizon's tangent toward the sun falls
 * below the sun's. The horizon is the light image's where its four texels
 * around xy agree (all above or all below the band); between them, where
 * a shadow's edge passes, it is marched again from xy itself over the
 * bilinear terrain, as terrain_light.comp marches from texel centres, so
 * the edge lies where the terrain puts it, not half-way between texels. */
float lf_sun_visibility(vec2 xy)
{
    float w = lt.sun_rgb.w * (1.0 + lt.sun.w * lt.sun.w), tn = lt.sun.w;
    ivec2 t, hi = ivec2(pc.dims.xy) - 1;
    vec2 f;
    grid_cell(xy, t, f);
    float a = imageLoad(light_img, clamp(t, ivec2(0), hi)).r, b = imageLoad(light_img, clamp(t + ivec2(1, 0), ivec2(0), hi)).r;
    float c = imageLoad(light_img, clamp(t + ivec2(0, 1), ivec2(0), hi)).r, d = imageLoad(light_img, clamp(t + ivec2(1, 1), ivec2(0), hi)).r;
    float lo = min(min(a, b), min(c, d)), up = max(max(a, b), max(c, d));
    if (lo > tn + w)
        return 0.0;
    if (up < tn - w)
        return 1.0;
    float cell = pc.grid.x, h0 = surf_bilinear(xy).r, best = -1e9, s = 0.5;
    vec2 dir = normalize(lt.sun.xy), lo_m = vec2(0.0), hi_m = vec2(pc.dims.xy) * cell;
    for (int k = 0; k < LF_SUN_STEPS; k++) {
        vec2 q = xy + s * cell * dir;
        if (any(lessThan(q, lo_m)) || any(greaterThan(q, hi_m)))
            break;
        best = max(best, (surf_bilinear(q).r - h0) / (s * cell));
        s += max(0.5, 0.06 * s);
    }
    return smoothstep(-w, w, tn - best);
}

/* The radiance a surface of albedo `albedo` and normal n (unit) reflects
 * towards v (unit, to the eye) under the frame's sun (sun_vis: its
 * visibility, 1 lit, 0 in shadow) and sky (ao: the open share of it):
 * lf_lit_channel per channel with lf_ggx's specular (lf_light.h). */
vec3 lf_lit(vec3 albedo, vec3 n, vec3 v, float sun_vis, float ao, float rough)
{
    vec3 l = lt.sun.xyz;
    float nl = max(dot(n, l), 0.0), nv = max(dot(n, v), 1e-3);
    vec3 hv = normalize(v + l);
    float spec = lf_ggx(nl, nv, max(dot(n, hv), 0.0), max(dot(v, hv), 0.0), rough);
    vec3 r;
    for (int c = 0; c < 3; c++)
        r[c] = lf_lit_channel(albedo[c], lt.sun_rgb[c], lt.sky_rgb[c], sun_vis, ao, n.z, nl, nv, spec, rough);
    return r;
}

/* Aerial perspective: radiance c seen from the eye at terrain point p
 * (lf_aerial_channel per channel). */
vec3 lf_aerial(vec3 c, vec3 p)
{
    float d = length(p - lt.eye.xyz);
    return vec3(lf_aerial_channel(c.r, lt.haze_rgb.r, d, lt.eye.w), lf_aerial_channel(c.g, lt.haze_rgb.g, d, lt.eye.w),
                lf_aerial_channel(c.b, lt.haze_rgb.b, d, lt.eye.w));
}

/* Radiance to the display: exposed (pc.grid.z), tone mapped (lf_tonemap),
 * sRGB-encoded. */
vec3 lf_display(vec3 radiance)
{
    vec3 lin = lf_tonemap(pc.grid.z * radiance);
    return vec3(lf_srgb_encode(lin.r), lf_srgb_encode(lin.g), lf_srgb_encode(lin.b));
}
