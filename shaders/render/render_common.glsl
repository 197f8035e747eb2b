/* Shared by the renderer's shaders (never by the simulation's): bindings,
 * push constants and the colour maps. The layouts match src/render/render.c. */

/* the simulation's surface image: R terrain, G lava thickness, B temperature, A deposit */
layout(set = 0, binding = 0, rgba32f) uniform readonly image2D surf;
/* the map overlay (lf_renderer_set_overlay): one value in [0, 1] per terrain
 * texel, -1 where there is none; a 1 x 1 placeholder when no map is set */
layout(set = 0, binding = 6, r32f) uniform readonly image2D overlay;
/* the lava's edge image (lava_splat.vert, .frag): F x F texels per terrain
 * texel, R sum V W, G the coverage sum A W, B sum A T W; a 1 x 1 placeholder
 * where the renderer keeps none (the lava then comes from the surface image) */
layout(set = 0, binding = 11, rgba32f) uniform readonly image2D lava_edge;

layout(push_constant) uniform PC {
    mat4 mvp;    /* terrain-local metres -> Vulkan clip space */
    vec4 grid;   /* cell (m), lava threshold (m), exposure (lf_colour.h), view */
    uvec4 dims;  /* texels nx, ny; mesh vertices gx, gy */
    vec4 temps;  /* solidus (K), ambient (K), lowest and highest terrain (m) */
    vec4 hud;    /* target width, height (px); HUD columns, rows */
} pc;

#include "lf_shared.h" /* LF_RV_*: the view, numbered as lf_view */
#include "image_common.glsl"

#define LF_THICKNESS_RAMP_M 4.0 /* the thickness view's ramp saturates here */

vec4 surf_at(ivec2 t)
{
    return imageLoad(surf, clamp(t, ivec2(0), ivec2(pc.dims.xy) - 1));
}

/* The texel whose centre is below and left of xy (terrain-local metres), and
 * xy's bilinear weights between it and its three neighbours up and right:
 * every per-pixel fetch of a terrain-grid image interpolates through it. */
void grid_cell(vec2 xy, out ivec2 t, out vec2 w)
{
    vec2 f = xy / pc.grid.x - 0.5;
    vec2 i0 = floor(f);
    w = f - i0;
    t = ivec2(i0);
}

/* The surface image interpolated bilinearly between the texel centres at
 * xy (terrain-local metres), clamped at the borders: the fragment shaders
 * sample it per pixel, so edges and colours follow the fields below the
 * mesh's resolution. */
vec4 surf_bilinear(vec2 xy)
{
    ivec2 t;
    vec2 w;
    grid_cell(xy, t, w);
    vec4 a = surf_at(t), b = surf_at(t + ivec2(1, 0)), c = surf_at(t + ivec2(0, 1)), d = surf_at(t + ivec2(1, 1));
    return mix(mix(a, b, w.x), mix(c, d, w.x), w.y);
}

/* Lava coverage of a texel: 0 below the draw threshold, rising to 1 at
 * LF_LAVA_FULL_M. Interpolated bilinearly, its 0.5 contour is the lava's edge:
 * half-way between covered and bare texel centres, so a staircase of texels
 * gives a straight edge. */
float lava_cover(float h)
{
    return clamp((h - pc.grid.y) / (LF_LAVA_FULL_M - pc.grid.y), 0.0, 1.0);
}

/* The lava at xy, bilinear: x thickness, y thickness-weighted temperature
 * (G * B, so the rim does not blend with the T = 0 of bare texels),
 * z coverage. */
vec3 lava_bilinear(vec2 xy)
{
    ivec2 t;
    vec2 w;
    grid_cell(xy, t, w);
    vec4 a = surf_at(t), b = surf_at(t + ivec2(1, 0)), c = surf_at(t + ivec2(0, 1)), d = surf_at(t + ivec2(1, 1));
    vec3 la = vec3(a.g, a.g * a.b, lava_cover(a.g)), lb = vec3(b.g, b.g * b.b, lava_cover(b.g));
    vec3 lc = vec3(c.g, c.g * c.b, lava_cover(c.g)), ld = vec3(d.g, d.g * d.b, lava_cover(d.g));
    return mix(mix(la, lb, w.x), mix(lc, ld, w.x), w.y);
}

/* The lava at xy from the particles, below the terrain's cell: the edge
 * image interpolated bilinearly between its texel centres (F per terrain
 * texel), as lava_bilinear: x the thickness and y the thickness-weighted
 * temperature, both Shepard-normalised by the coverage c (so they hold the
 * particles' values out to the edge instead of fading with c), z a coverage
 * that is 0.5 where c = 0.5, the particles' edge (the simulation's covered
 * texels have c >= 0.5), and 1 from c = 0.75, times lava_cover of the
 * thickness. Without an edge image, or without particles (particles false:
 * a surface image written without them): lava_bilinear. */
vec3 lava_at(vec2 xy, bool particles)
{
    ivec2 n = imageSize(lava_edge);
    if (n.x <= 1 || !particles)
        return lava_bilinear(xy);
    float fc = pc.grid.x * float(pc.dims.x) / float(n.x);
    vec2 f = xy / fc - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0), hi = n - 1;
    vec4 s = LF_IMAGE_BILINEAR(lava_edge, t, w, hi, rgba);
    float cov = s.g;
    if (cov <= 1e-6)
        return vec3(0.0);
    float h = s.r / cov;
    return vec3(h, h * s.b / cov, clamp(2.0 * cov - 0.5, 0.0, 1.0) * lava_cover(h));
}

/* Hill shading: the cartographic sun from the north-west, but high. */
float hill_shade(vec3 n)
{
    const vec3 sun = normalize(vec3(-0.3536, 0.3536, 0.866)); /* 60 degrees up: flanks facing away stay readable */
    return 0.35 + 0.65 * max(dot(normalize(n), sun), 0.0);
}

/* The map overlay's colour ramp over [0, 1], linear between four stops:
 * pale yellow, orange, red, dark crimson (docs/FORMATS.md, "render-map";
 * tests/test_render.c checks the end colours). */
vec3 overlay_ramp(float v)
{
    const vec3 c0 = vec3(1.00, 0.95, 0.60), c1 = vec3(0.99, 0.70, 0.30), c2 = vec3(0.89, 0.26, 0.14),
               c3 = vec3(0.50, 0.00, 0.15);
    float t = clamp(v, 0.0, 1.0) * 3.0;
    return t < 1.0 ? mix(c0, c1, t) : t < 2.0 ? mix(c1, c2, t - 1.0) : mix(c2, c3, t - 2.0);
}
#define OVERLAY_OPACITY 0.85

/* The overlay at xy (terrain-local metres) from the four texels around it:
 * x the mean value of those above 0 (weighted bilinearly), y their bilinear
 * coverage, whose 0.5 contour is the map's edge (as the lava's). Texels at 0
 * or without a value are not drawn; y = 0 everywhere without a map. */
vec2 overlay_bilinear(vec2 xy)
{
    ivec2 n = ivec2(pc.dims.xy);
    if (imageSize(overlay) != n)
        return vec2(0.0);
    ivec2 t;
    vec2 w;
    grid_cell(xy, t, w);
    float wt[4] = float[4]((1.0 - w.x) * (1.0 - w.y), w.x * (1.0 - w.y), (1.0 - w.x) * w.y, w.x * w.y);
    ivec2 o[4] = ivec2[4](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 1));
    float cover = 0.0, sum = 0.0;
    for (int k = 0; k < 4; k++) {
        float a = imageLoad(overlay, clamp(t + o[k], ivec2(0), n - 1)).r;
        float c = a > 0.0 ? wt[k] : 0.0;
        cover += c;
        sum += c * a;
    }
    return vec2(cover > 0.0 ? sum / cover : 0.0, cover);
}
