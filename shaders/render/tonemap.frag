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
 * 1 and never darker than the scene (the curve is increasing). With a
 * heat haze (pp.params.z pixels, lf_render_desc.heat_haze), the scene's
 * colour is read displaced by up to that much where the bloom is bright
 * (its luminance over LF_HAZE_FULL, fading to none at 0): two octaves of
 * value noise (lf_light.h) over 24-pixel cells rising at 40 px/s of
 * simulated time, as hot air above the lava bends the light. */
#define POST_ACCESS readonly
#include "post_common.glsl"
#include "image_common.glsl"
#include "lf_colour.h"
#include "lf_light.h" /* lf_value_noise */

#define LF_HAZE_FULL 0.5   /* bloom luminance at which the haze is full */
#define LF_HAZE_CELL 24.0  /* px: the shimmer's noise cell */
#define LF_HAZE_RISE 40.0  /* px per simulated second: the pattern rises with the hot air */

layout(location = 0) out vec4 o_colour;

vec3 bloom_at(vec2 px)
{
    vec2 f = px / float(LF_BLOOM_DOWN) - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0), hi = pp.dims.zw - 1;
    return LF_IMAGE_BILINEAR(bloom_a, t, w, hi, rgb);
}

/* The scene's colour at px (pixels), bilinear between the pixel centres, clamped to the frame. */
vec3 colour_at(vec2 px)
{
    vec2 f = px - 0.5;
    vec2 i0 = floor(f), w = f - i0;
    ivec2 t = ivec2(i0), hi = pp.dims.xy - 1;
    return LF_IMAGE_BILINEAR(hdr_colour, t, w, hi, rgb);
}

void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 bl = bloom_at(gl_FragCoord.xy);
    vec3 c;
    float haze = pp.params.z * clamp(dot(bl, vec3(0.2126, 0.7152, 0.0722)) / LF_HAZE_FULL, 0.0, 1.0);
    if (haze > 0.0) {
        /* image rows grow downwards: the pattern rises as y + rise t */
        vec2 q = gl_FragCoord.xy / LF_HAZE_CELL + vec2(0.0, pp.params.w * LF_HAZE_RISE / LF_HAZE_CELL);
        vec2 n = vec2(lf_value_noise(q.x, q.y) + 0.5 * lf_value_noise(2.0 * q.x + 5.2, 2.0 * q.y - 1.3),
                      lf_value_noise(q.x + 11.7, q.y + 3.9) + 0.5 * lf_value_noise(2.0 * q.x - 7.1, 2.0 * q.y + 8.4));
        c = colour_at(gl_FragCoord.xy + haze * (n / 1.5 - 0.5) * 2.0);
    } else
        c = imageLoad(hdr_colour, p).rgb;
    c = clamp(c, 0.0, 1.0);
    vec3 g = lf_tonemap_inset3(pp.params.y * bl);
    vec3 lin = vec3(lf_srgb_decode(c.r), lf_srgb_decode(c.g), lf_srgb_decode(c.b));
    vec3 x = vec3(lf_tonemap_curve_inverse(lin.r), lf_tonemap_curve_inverse(lin.g), lf_tonemap_curve_inverse(lin.b)) + g;
    lin = vec3(lf_tonemap_curve(x.r), lf_tonemap_curve(x.g), lf_tonemap_curve(x.b));
    o_colour = vec4(lf_srgb_encode(lin.r), lf_srgb_encode(lin.g), lf_srgb_encode(lin.b), 1.0);
}
