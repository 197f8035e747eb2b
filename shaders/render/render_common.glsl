/* Shared by the renderer's shaders (never by the simulation's): bindings,
 * push constants and the colour maps. The layouts match src/render/render.c. */

/* the simulation's surface image: R terrain, G lava thickness, B temperature, A deposit */
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D surf;

layout(push_constant) uniform PC {
    mat4 mvp;    /* terrain-local metres -> Vulkan clip space */
    vec4 grid;   /* cell (m), lava threshold (m), thickness ramp scale (m), view */
    uvec4 dims;  /* texels nx, ny; mesh vertices gx, gy */
    vec4 temps;  /* solidus (K), ambient (K), lowest and highest terrain (m) */
    vec4 hud;    /* target width, height (px); HUD columns, rows */
} pc;

#include "lf_shared.h" /* LF_RV_*: the view, numbered as lf_view */

vec4 surf_at(ivec2 t)
{
    return imageLoad(surf, clamp(t, ivec2(0), ivec2(pc.dims.xy) - 1));
}

/* The surface image interpolated bilinearly between the texel centres at
 * xy (terrain-local metres), clamped at the borders: the fragment shaders
 * sample it per pixel, so edges and colours follow the fields below the
 * mesh's resolution. */
vec4 surf_bilinear(vec2 xy)
{
    vec2 f = xy / pc.grid.x - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0);
    vec4 a = surf_at(t), b = surf_at(t + ivec2(1, 0)), c = surf_at(t + ivec2(0, 1)), d = surf_at(t + ivec2(1, 1));
    return mix(mix(a, b, w.x), mix(c, d, w.x), w.y);
}

/* Lava coverage of a texel: 0 below the draw threshold, rising to 1 at
 * LAVA_FULL_M. Interpolated bilinearly, its 0.5 contour is the lava's edge:
 * half-way between covered and bare texel centres, so a staircase of texels
 * gives a straight edge. */
#define LAVA_FULL_M 0.03
float lava_cover(float h)
{
    return clamp((h - pc.grid.y) / (LAVA_FULL_M - pc.grid.y), 0.0, 1.0);
}

/* The lava at xy, bilinear: x thickness, y thickness-weighted temperature
 * (G * B, so the rim does not blend with the T = 0 of bare texels),
 * z coverage. */
vec3 lava_bilinear(vec2 xy)
{
    vec2 f = xy / pc.grid.x - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0);
    vec4 a = surf_at(t), b = surf_at(t + ivec2(1, 0)), c = surf_at(t + ivec2(0, 1)), d = surf_at(t + ivec2(1, 1));
    vec3 la = vec3(a.g, a.g * a.b, lava_cover(a.g)), lb = vec3(b.g, b.g * b.b, lava_cover(b.g));
    vec3 lc = vec3(c.g, c.g * c.b, lava_cover(c.g)), ld = vec3(d.g, d.g * d.b, lava_cover(d.g));
    return mix(mix(la, lb, w.x), mix(lc, ld, w.x), w.y);
}

/* Hill shading: the cartographic sun from the north-west, but high. */
float hill_shade(vec3 n)
{
    const vec3 sun = normalize(vec3(-0.3536, 0.3536, 0.866)); /* 60 degrees up: flanks facing away stay readable */
    return 0.35 + 0.65 * max(dot(normalize(n), sun), 0.0);
}

/* Elevation palette: green lowlands, olive, grey rock, pale summits. Red never
 * exceeds green, so no terrain pixel reads as lava (tests/test_render.c relies on it). */
vec3 terrain_colour(float z, float deposit)
{
    float t = clamp((z - pc.temps.z) / max(pc.temps.w - pc.temps.z, 1e-3), 0.0, 1.0);
    vec3 c = mix(vec3(0.30, 0.42, 0.24), vec3(0.42, 0.43, 0.32), smoothstep(0.0, 0.45, t));
    c = mix(c, vec3(0.50, 0.50, 0.48), smoothstep(0.4, 0.8, t));
    c = mix(c, vec3(0.74, 0.74, 0.73), smoothstep(0.85, 1.0, t));
    /* solidified lava: dark basalt, a little more of it as the deposit thickens */
    return mix(c, vec3(0.13, 0.125, 0.13), 0.92 * smoothstep(0.002, 0.03, deposit));
}
