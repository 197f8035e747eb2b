#version 450
#extension GL_GOOGLE_include_directive : require
/* The glow path's last pass, into the target: the scene's colour, with the
 * bloom (bilinear from its reduced size: exposed radiance) added as light
 * through the filmic tone map of lf_colour.h. The scene's colour is already
 * tone mapped (the lava's radiance in lava_body.glsl; the terrain is a
 * display colour), so it is taken back to the curve's input per channel
 * (lf_tonemap_curve_inverse), the bloom is added after the tone map's inset,
 * and the sum goes through the curve again: the identity where there is no
 * glow, the same display transform as the lava's own (lf_tonemap is linear
 * up to the curve, so T(inset(x) + inset(g)) = T(inset(x + g))), never above
 * 1 and never darker than the scene (the curve is increasing). */
#define POST_ACCESS readonly
#include "post_common.glsl"
#include "lf_colour.h"

layout(location = 0) out vec4 o_colour;

vec3 bloom_at(vec2 px)
{
    vec2 f = px / float(LF_BLOOM_DOWN) - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0), hi = pp.dims.zw - 1;
    vec3 a = imageLoad(bloom_a, clamp(t, ivec2(0), hi)).rgb;
    vec3 b = imageLoad(bloom_a, clamp(t + ivec2(1, 0), ivec2(0), hi)).rgb;
    vec3 c = imageLoad(bloom_a, clamp(t + ivec2(0, 1), ivec2(0), hi)).rgb;
    vec3 d = imageLoad(bloom_a, clamp(t + ivec2(1, 1), ivec2(0), hi)).rgb;
    return mix(mix(a, b, w.x), mix(c, d, w.x), w.y);
}

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 c = clamp(imageLoad(hdr_colour, p).rgb, 0.0, 1.0);
    vec3 g = lf_tonemap_inset3(pp.params.y * bloom_at(gl_FragCoord.xy));
    vec3 lin = vec3(lf_srgb_decode(c.r), lf_srgb_decode(c.g), lf_srgb_decode(c.b));
    vec3 x = vec3(lf_tonemap_curve_inverse(lin.r), lf_tonemap_curve_inverse(lin.g), lf_tonemap_curve_inverse(lin.b)) + g;
    lin = vec3(lf_tonemap_curve(x.r), lf_tonemap_curve(x.g), lf_tonemap_curve(x.b));
    o_colour = vec4(lf_srgb_encode(lin.r), lf_srgb_encode(lin.g), lf_srgb_encode(lin.b), 1.0);
}
