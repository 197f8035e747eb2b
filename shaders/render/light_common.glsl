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

/* The radiance a surface of albedo `albedo` and normal n (unit) reflects
 * towards v (unit, to the eye): Lambert under the sun (sun_vis: its
 * visibility, 1 lit, 0 in shadow) and the sky (ao: the open share of it,
 * (1 + n.z) / 2 of it for a tilted surface), plus the specular of a
 * dielectric (F0 0.04, Schlick's Fresnel) of GGX roughness `rough` (Walter
 * et al. 2007, Smith-Schlick visibility) under the sun, and the sky's
 * reflection by the Fresnel term, dimmed as the surface roughens. */
vec3 lf_lit(vec3 albedo, vec3 n, vec3 v, float sun_vis, float ao, float rough)
{
    vec3 l = lt.sun.xyz;
    float nl = max(dot(n, l), 0.0), nv = max(dot(n, v), 1e-3);
    vec3 hv = normalize(v + l);
    float nh = max(dot(n, hv), 0.0), vh = max(dot(v, hv), 0.0);
    float a = rough * rough, a2 = a * a;
    float dn = nh * nh * (a2 - 1.0) + 1.0;
    float d = a2 / (LF_PI * dn * dn);
    float k = 0.5 * a;
    float vis = 0.25 / ((nl * (1.0 - k) + k) * (nv * (1.0 - k) + k));
    float f = 0.04 + 0.96 * pow(1.0 - vh, 5.0);
    float fv = 0.04 + 0.96 * pow(1.0 - nv, 5.0);
    vec3 sky = lt.sky_rgb.rgb * ao * (0.5 + 0.5 * n.z);
    return albedo * (lt.sun_rgb.rgb * nl * sun_vis + sky) + LF_PI * d * vis * f * nl * sun_vis * lt.sun_rgb.rgb +
           fv * (1.0 - rough) * sky;
}

/* Aerial perspective: radiance c seen from the eye at terrain point p,
 * dimmed by the haze's extinction and filled in with its colour. */
vec3 lf_aerial(vec3 c, vec3 p)
{
    float f = exp(-lt.eye.w * length(p - lt.eye.xyz));
    return c * f + lt.haze_rgb.rgb * (1.0 - f);
}

/* Radiance to the display: exposed (pc.grid.z), tone mapped (lf_tonemap),
 * sRGB-encoded. */
vec3 lf_display(vec3 radiance)
{
    vec3 lin = lf_tonemap(pc.grid.z * radiance);
    return vec3(lf_srgb_encode(lin.r), lf_srgb_encode(lin.g), lf_srgb_encode(lin.b));
}
