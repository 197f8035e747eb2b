#version 450
#extension GL_GOOGLE_include_directive : require
/* The terrain's light, per texel of the surface image's terrain (R): the
 * light image (R: the horizon toward the sun, as the largest tangent of
 * the elevation angle to any terrain point along the sun's azimuth; G: the
 * ambient occlusion, the cosine-weighted share of the sky above the
 * horizons of LIGHT_DIRS azimuths within LIGHT_AO_CELLS cells; B: the mean
 * of those horizons' signed tangents, negative on ridges and positive in
 * hollows: the curvature the materials follow). The fragment shaders
 * compare the sun's tangent with R, interpolated bilinearly, so a shadow's
 * edge follows the terrain below the texel's size.
 *
 * Mode 0 (a dispatch over the whole terrain, the renderer's first frame;
 * mode 2 the same when the sun moves): every texel, and the terrain it saw
 * into the copy image. Mode 1 (indirect, one workgroup per tile the simulation's
 * last surface refresh rewrote, src/sim's tile list): a tile whose terrain
 * moved by more than LIGHT_EPS_M from the copy since its light was last
 * computed takes the new terrain into the copy and recomputes the light of
 * the tiles within LIGHT_REACH_TILES of it (the occlusion's reach); the
 * rest of the terrain is not touched.
 *
 * The copy image also dates the deposits (R terrain, G deposit, B time):
 * in mode 1 a texel whose deposit (surface A) has grown by
 * LF_DEPOSIT_GROWTH_M since it was dated takes the simulation's clock as
 * its time (the terrain shader cools it from the solidus from then on:
 * lf_deposit_temperature), mode 2 likewise over the whole terrain; mode 0
 * dates every deposit there is as long cold (-1e30). */
#include "lf_shared.h" /* LF_TILE */
#include "lf_colour.h"
#include "lf_light.h" /* LF_SUN_STEPS */

layout(local_size_x = LF_TILE, local_size_y = LF_TILE) in;

layout(set = 0, binding = 0, rgba32f) uniform readonly image2D surf;
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D light_img;
layout(set = 0, binding = 2, rgba32f) uniform image2D seen;
layout(std430, set = 0, binding = 3) readonly buffer TileList { uint tile_list[]; };
/* the simulation's state: its clock t, the time of the refreshed surface */
layout(std430, set = 0, binding = 7) readonly buffer SimStateBuf { SimState sim_state; };

layout(push_constant) uniform LightPC {
    uvec4 dims; /* texels nx, ny; tiles per row; mode */
    vec4 sun;   /* unit horizontal direction towards the sun (x, y); cell (m); - */
} lp;

#define LIGHT_DIRS 8
#define LIGHT_AO_CELLS 16.0
#define LIGHT_EPS_M 0.01
#define LIGHT_REACH_TILES 2 /* LIGHT_AO_CELLS / LF_TILE */

/* The terrain at texel coordinates q (texel centres at integers),
 * bilinear, clamped to the border texels. */
float terrain_at(vec2 q)
{
    ivec2 hi = ivec2(lp.dims.xy) - 1;
    vec2 f = clamp(q, vec2(0.0), vec2(hi));
    ivec2 t = min(ivec2(floor(f)), hi);
    vec2 w = f - vec2(t);
    ivec2 t1 = min(t + 1, hi);
    float a = imageLoad(surf, t).r, b = imageLoad(surf, ivec2(t1.x, t.y)).r;
    float c = imageLoad(surf, ivec2(t.x, t1.y)).r, d = imageLoad(surf, t1).r;
    return mix(mix(a, b, w.x), mix(c, d, w.x), w.y);
}

/* The largest tangent of the elevation from texel p's terrain (height h0)
 * to the terrain along direction d (unit, in texels) from 0.5 texel out to
 * max_t texels, in steps growing with the distance; -1e9 beyond the
 * terrain's edge (nothing there). */
float horizon(ivec2 p, float h0, vec2 d, float max_t, int steps)
{
    float best = -1e9, t = 0.5;
    vec2 lo = vec2(-0.5), hi = vec2(lp.dims.xy) - 0.5;
    for (int k = 0; k < steps && t <= max_t; k++) {
        vec2 q = vec2(p) + t * d;
        if (any(lessThan(q, lo)) || any(greaterThan(q, hi)))
            break;
        best = max(best, (terrain_at(q) - h0) / (t * lp.sun.z));
        t += max(0.5, 0.06 * t);
    }
    return best;
}

void light_texel(ivec2 p)
{
    if (p.x < 0 || p.y < 0 || p.x >= int(lp.dims.x) || p.y >= int(lp.dims.y))
        return;
    float h0 = imageLoad(surf, p).r;
    float sun_h = horizon(p, h0, lp.sun.xy, 1e9, LF_SUN_STEPS);
    float ao = 0.0, curv = 0.0;
    for (int k = 0; k < LIGHT_DIRS; k++) {
        float a = 6.28318531 * (float(k) + 0.5) / float(LIGHT_DIRS);
        float hz = horizon(p, h0, vec2(cos(a), sin(a)), LIGHT_AO_CELLS, 64);
        float tn = max(hz, 0.0);
        ao += 1.0 / (1.0 + tn * tn); /* cos^2 of the horizon's elevation: the open share of a cosine-weighted sky */
        curv += clamp(hz, -2.0, 2.0);
    }
    imageStore(light_img, p, vec4(sun_h, ao / float(LIGHT_DIRS), curv / float(LIGHT_DIRS), 0.0));
}

shared uint moved;

/* The copy's deposit and date after this refresh (G, B of old): fresh
 * where the deposit grew by LF_DEPOSIT_GROWTH_M, the deposit alone where
 * it shrank (an edit: the rest keeps its date). */
vec2 dated(float dep, vec4 old)
{
    if (dep > old.g + LF_DEPOSIT_GROWTH_M)
        return vec2(dep, sim_state.t);
    return vec2(min(dep, old.g), old.b);
}

void main()
{
    if (lp.dims.w != 1u) {
        ivec2 p = ivec2(gl_GlobalInvocationID.xy);
        if (p.x < int(lp.dims.x) && p.y < int(lp.dims.y)) {
            light_texel(p);
            vec4 s = imageLoad(surf, p);
            /* mode 0 dates the deposits there are as cold; mode 2 (the sun moved) keeps their dates */
            vec2 d = lp.dims.w == 0u ? vec2(s.a, -1e30) : dated(s.a, imageLoad(seen, p));
            imageStore(seen, p, vec4(s.r, d, 0.0));
        }
        return;
    }
    uint tile = tile_list[gl_WorkGroupID.x];
    ivec2 t0 = ivec2(tile % lp.dims.z, tile / lp.dims.z) * LF_TILE;
    ivec2 p = t0 + ivec2(gl_LocalInvocationID.xy);
    if (gl_LocalInvocationIndex == 0u)
        moved = 0u;
    barrier();
    bool in_t = p.x < int(lp.dims.x) && p.y < int(lp.dims.y);
    vec4 sf = in_t ? imageLoad(surf, p) : vec4(0.0);
    vec4 old = in_t ? imageLoad(seen, p) : vec4(0.0), now = old;
    if (in_t)
        now.gb = dated(sf.a, old);
    bool moved_here = in_t && abs(sf.r - old.r) > LIGHT_EPS_M;
    if (moved_here)
        atomicOr(moved, 1u);
    barrier();
    if (moved != 0u)
        now.r = sf.r;
    if (in_t && now != old)
        imageStore(seen, p, now);
    if (moved == 0u)
        return;
    for (int j = -LIGHT_REACH_TILES; j <= LIGHT_REACH_TILES; j++)
        for (int i = -LIGHT_REACH_TILES; i <= LIGHT_REACH_TILES; i++)
            light_texel(p + ivec2(i, j) * LF_TILE);
}
