#version 450
#extension GL_GOOGLE_include_directive : require
// The surface images the renderer and game hosts sample (lavaflow.h,
// "drop-in"), after the field pass has gathered the lava, per terrain texel:
// surface_img (terrain height, lava thickness, lava temperature or 0,
// deposit) and flow_img (the lava's depth-averaged velocity u, v, 0, 0;
// 0 where there is no lava).
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;
layout(set = 1, binding = 0, rgba32f) uniform writeonly image2D surface_img;
layout(set = 1, binding = 1, rgba32f) uniform writeonly image2D flow_img;

void main()
{
    uvec2 t = tile_texel(); // the active tiles of the refresh (the rest is unchanged)
    if (t.x >= prm.tnx || t.y >= prm.tny)
        return;
    uint k = t.y * prm.tnx + t.x;
    vec2 f = field[k];
    float dep = prm.solidify != 0u ? deposit[k] : 0.0;
    imageStore(surface_img, ivec2(t), vec4(terrain[k], f.x, f.x > 0.0 ? f.y : 0.0, dep));
    imageStore(flow_img, ivec2(t), vec4(f.x > 0.0 ? flow[k] : vec2(0.0), 0.0, 0.0));
}
