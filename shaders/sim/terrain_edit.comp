#version 450
#extension GL_GOOGLE_include_directive : require
// A terrain edit on the texels of its box (docs/METHOD.md "Terrain edits"):
// d, the distance from the texel centre to the shape (0 inside), gives the
// weight w = 1 inside, 1 - smoothstep(0, falloff, d) in the falloff band, 0
// beyond, and the op moves the height by w times its change:
//   raise z + w h, lower z - w h, set z + w (h - z),
//   carve z + w min(h - z, 0), build z + w max(h - z, 0).
// A changed texel marks its tile, so the next refresh rewrites the surface
// image there. The CPU reference is lf_ref_terrain_edit (src/ref/ref.c).
#include "sim_common.glsl"
layout(local_size_x = LF_TEX_WG, local_size_y = LF_TEX_WG) in;

float seg_dist(vec2 p, vec2 a, vec2 b)
{
    vec2 ab = b - a;
    float l2 = dot(ab, ab);
    float s = l2 > 0.0 ? clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    return length(p - (a + s * ab));
}

void main()
{
    uvec2 t = uvec2(edit_prm.box[0], edit_prm.box[1]) + gl_GlobalInvocationID.xy;
    if (t.x > edit_prm.box[2] || t.y > edit_prm.box[3])
        return;
    vec2 x = (vec2(t) + 0.5) * prm.tcell;
    vec2 c = vec2(edit_prm.pts[0], edit_prm.pts[1]);
    float d;
    if (edit_prm.shape == LF_ESHAPE_DISC) {
        d = max(length(x - c) - edit_prm.radius, 0.0);
    } else if (edit_prm.shape == LF_ESHAPE_BOX) {
        vec2 r = x - c;
        vec2 q = abs(vec2(dot(r, vec2(edit_prm.cos_a, edit_prm.sin_a)), dot(r, vec2(-edit_prm.sin_a, edit_prm.cos_a))));
        d = length(max(q - vec2(edit_prm.half_length, edit_prm.half_width), vec2(0.0)));
    } else {
        float m = 3.0e38;
        for (uint k = 1u; k < edit_prm.n_points; k++)
            m = min(m, seg_dist(x, vec2(edit_prm.pts[2u * k - 2u], edit_prm.pts[2u * k - 1u]),
                                vec2(edit_prm.pts[2u * k], edit_prm.pts[2u * k + 1u])));
        d = max(m - edit_prm.half_width, 0.0);
    }
    float f = edit_prm.falloff;
    float w = d <= 0.0 ? 1.0 : (f > 0.0 && d < f ? 1.0 - smoothstep(0.0, f, d) : 0.0);
    if (w <= 0.0)
        return;
    uint k = t.y * prm.tnx + t.x;
    float z = terrain[k], h = edit_prm.height, dz;
    if (edit_prm.op == LF_EOP_RAISE)
        dz = h;
    else if (edit_prm.op == LF_EOP_LOWER)
        dz = -h;
    else if (edit_prm.op == LF_EOP_SET)
        dz = h - z;
    else if (edit_prm.op == LF_EOP_CARVE)
        dz = min(h - z, 0.0);
    else
        dz = max(h - z, 0.0);
    float zn = z + w * dz;
    if (zn != z) {
        terrain[k] = zn;
        atomicOr(tile_flag[tile_of(t)], LF_TILE_ACTIVE);
    }
}
