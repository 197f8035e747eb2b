/*
 * Colour science of the built-in renderer, shared by its GLSL shaders and
 * the C test (tests/test_colour.c), so both evaluate the same table with the
 * same arithmetic:
 *
 * - lf_blackbody(T): the linear-sRGB emission of a black body at T kelvin,
 *   Planck's law integrated against the CIE 1931 2-degree colour-matching
 *   functions, XYZ to linear sRGB (D65), with the exposure fixed so that the
 *   brightest channel at 1400 K is 1 (hotter lava saturates; below ~900 K the
 *   emission is under 1/1000: dark). Out-of-gamut negatives (the Planckian
 *   locus below ~1900 K lies outside sRGB's blue side) are clipped to 0.
 *   Tabulated every 50 K: chromaticity (r, g, b summing to 1) interpolated
 *   linearly in T, log2(r + g + b) linearly in 1/T (Wien: the brightness is
 *   close to exp(-a / T)), and extrapolated so beyond both ends.
 *   `test_colour --table` prints the table from its own integrator.
 * - lf_crust_fraction(T, solidus): how much of the surface is crust, 1 at
 *   and below the solidus, 0 from LF_CRUST_RANGE_K above it, never rising
 *   with T; 0 when the solidus is 0 (an isothermal scene).
 * - lf_srgb_encode / lf_srgb_decode: the sRGB transfer function.
 * - The display transform of emitted light (docs/METHOD.md, "Colour
 *   pipeline"): the scene's radiance x (linear sRGB, lf_blackbody units)
 *   times the exposure, then lf_tonemap: a luminance-preserving inset
 *   x' = (1 - s) x + s Y(x) (Y the Rec. 709 luminance, s = LF_TONEMAP_INSET:
 *   every channel gets a share of the others' light, so a saturated red
 *   that keeps brightening turns orange, yellow, then white, as film and
 *   eyes do; all its weights are non-negative, so no output falls when an
 *   input rises), then the ACES filmic curve fitted by Narkowicz (2015,
 *   "ACES Filmic Tone Mapping Curve") per channel, clipped to 1:
 *   lf_tonemap_curve, strictly increasing from 0 to 1 over
 *   [0, LF_TONEMAP_WHITE], 1 beyond. The result is display-linear (sRGB
 *   encode it for an 8-bit target). lf_tonemap_curve_inverse is its exact
 *   inverse on [0, 1], used to add light to an already tonemapped colour
 *   (the glow: shaders/render/tonemap.frag).
 */
#ifndef LF_COLOUR_H
#define LF_COLOUR_H

#ifdef VULKAN
#define LFC_FN
#define LFC_F(x) float(x)
#define LFC_CLAMP clamp
#define LFC_FLOOR floor
#define LFC_EXP2 exp2
#define LFC_POW pow
#define LFC_SQRT sqrt
#define LFC_INT(x) int(x)
#define LFC_TABLE(name, n) const float name[n] = float[n](
#define LFC_TABLE_END );
#else
#include <math.h>
#define LFC_FN static inline
#define LFC_F(x) ((float)(x))
#define LFC_CLAMP(x, a, b) fminf(fmaxf((x), (a)), (b))
#define LFC_FLOOR floorf
#define LFC_EXP2 exp2f
#define LFC_POW powf
#define LFC_SQRT sqrtf
#define LFC_INT(x) ((int)(x))
#define LFC_TABLE(name, n) static const float name[n] = {
#define LFC_TABLE_END };
#endif

#define LF_BB_T0 700.0 /* K, the first node */
#define LF_BB_DT 50.0  /* K between nodes */
#define LF_BB_N 29     /* nodes: 700 K to 2100 K */
#define LF_CRUST_RANGE_K 200.0 /* crust from this far above the solidus down to it */
#define LF_EXPOSURE_DEFAULT 1.0 /* lf_render_desc.exposure 0 means this */
#define LF_TONEMAP_INSET 0.15   /* s of the inset towards the luminance */
#define LF_TONEMAP_WHITE 7.2417 /* lf_tonemap_curve reaches 1 here */

LFC_TABLE(lf_bb_table, 116)
    /* T = LF_BB_T0 + LF_BB_DT * i: r, g, b chromaticity (sum 1), log2 of r + g + b */
    1.000000, 0.000000, 0.000000, -23.47281, /*  700 K */
    1.000000, 0.000000, 0.000000, -20.37844, /*  750 K */
    1.000000, 0.000000, 0.000000, -17.66153, /*  800 K */
    0.999958, 0.000042, 0.000000, -15.25696, /*  850 K */
    0.991156, 0.008844, 0.000000, -13.10124, /*  900 K */
    0.981813, 0.018187, 0.000000, -11.16576, /*  950 K */
    0.972104, 0.027896, 0.000000, -9.41831, /* 1000 K */
    0.962160, 0.037840, 0.000000, -7.83268, /* 1050 K */
    0.952081, 0.047919, 0.000000, -6.38731, /* 1100 K */
    0.941946, 0.058054, 0.000000, -5.06432, /* 1150 K */
    0.931816, 0.068184, 0.000000, -3.84878, /* 1200 K */
    0.921739, 0.078261, 0.000000, -2.72807, /* 1250 K */
    0.911750, 0.088250, 0.000000, -1.69148, /* 1300 K */
    0.901880, 0.098120, 0.000000, -0.72986, /* 1350 K */
    0.892151, 0.107849, 0.000000, 0.16464, /* 1400 K */
    0.882580, 0.117420, 0.000000, 0.99883, /* 1450 K */
    0.873180, 0.126820, 0.000000, 1.77862, /* 1500 K */
    0.863960, 0.136040, 0.000000, 2.50918, /* 1550 K */
    0.854928, 0.145072, 0.000000, 3.19502, /* 1600 K */
    0.846089, 0.153911, 0.000000, 3.84013, /* 1650 K */
    0.837444, 0.162556, 0.000000, 4.44804, /* 1700 K */
    0.828997, 0.171003, 0.000000, 5.02189, /* 1750 K */
    0.820745, 0.179255, 0.000000, 5.56445, /* 1800 K */
    0.812690, 0.187310, 0.000000, 6.07823, /* 1850 K */
    0.804828, 0.195172, 0.000000, 6.56545, /* 1900 K */
    0.795015, 0.202296, 0.002688, 7.03201, /* 1950 K */
    0.784914, 0.209053, 0.006033, 7.47679, /* 2000 K */
    0.774919, 0.215541, 0.009541, 7.90072, /* 2050 K */
    0.765035, 0.221763, 0.013202, 8.30528  /* 2100 K */
LFC_TABLE_END

#ifndef VULKAN
/* Channel c (0 red, 1 green, 2 blue) of lf_blackbody. */
LFC_FN float lf_blackbody_channel(float T, int c)
{
    T = LFC_CLAMP(T, 1.0, 1e5);
    float u = (T - LFC_F(LF_BB_T0)) / LFC_F(LF_BB_DT);
    int i = LFC_INT(LFC_FLOOR(LFC_CLAMP(u, 0.0, LFC_F(LF_BB_N - 2))));
    float f = u - LFC_F(i);
    float fc = LFC_CLAMP(f, 0.0, 1.0);
    /* the brightness goes linearly in 1/T between the nodes (and beyond the ends) */
    float fi = f * (LFC_F(LF_BB_T0) + LFC_F(LF_BB_DT) * LFC_F(i + 1)) / T;
    float chroma = lf_bb_table[4 * i + c] + (lf_bb_table[4 * i + 4 + c] - lf_bb_table[4 * i + c]) * fc;
    float l2 = lf_bb_table[4 * i + 3] + (lf_bb_table[4 * i + 7] - lf_bb_table[4 * i + 3]) * fi;
    return chroma * LFC_EXP2(LFC_CLAMP(l2, -126.0, 64.0));
}
#endif

LFC_FN float lf_crust_fraction(float T, float solidus)
{
    if (solidus <= 0.0)
        return 0.0;
    float t = LFC_CLAMP((T - solidus) / LFC_F(LF_CRUST_RANGE_K), 0.0, 1.0);
    return 1.0 - t * t * (3.0 - 2.0 * t);
}

LFC_FN float lf_srgb_encode(float v)
{
    v = LFC_CLAMP(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * LFC_POW(v, LFC_F(1.0 / 2.4)) - 0.055;
}

LFC_FN float lf_srgb_decode(float v)
{
    v = LFC_CLAMP(v, 0.0, 1.0);
    return v <= 0.04045 ? v / 12.92 : LFC_POW((v + 0.055) / 1.055, LFC_F(2.4));
}

/* The ACES fit: x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), whose
 * derivative's numerator, 1.408 x^2 + 0.7028 x + 0.0042, is positive for
 * x >= 0 (so strictly increasing), clipped to [0, 1] (it crosses 1 at
 * LF_TONEMAP_WHITE, approaching 2.51 / 2.43 above). Negative x gives 0. */
LFC_FN float lf_tonemap_curve(float x)
{
    x = LFC_CLAMP(x, 0.0, LFC_F(LF_TONEMAP_WHITE));
    return LFC_CLAMP(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

/* The x >= 0 with lf_tonemap_curve(x) = y, for y in [0, 1] (clamped): the
 * positive root of (2.51 - 2.43 y) x^2 + (0.03 - 0.59 y) x - 0.14 y = 0. */
LFC_FN float lf_tonemap_curve_inverse(float y)
{
    y = LFC_CLAMP(y, 0.0, 1.0);
    float a = 2.51 - 2.43 * y, b = 0.03 - 0.59 * y, c = -0.14 * y;
    return LFC_CLAMP((-b + LFC_SQRT(b * b - 4.0 * a * c)) / (2.0 * a), 0.0, LFC_F(LF_TONEMAP_WHITE));
}

/* Channel v of the inset, given the colour's luminance lum. */
LFC_FN float lf_tonemap_inset(float v, float lum)
{
    return (1.0 - LFC_F(LF_TONEMAP_INSET)) * v + LFC_F(LF_TONEMAP_INSET) * lum;
}

#ifdef VULKAN
float lf_luminance(vec3 c)
{
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

/* The inset alone (linear: the glow's light is inset before it is added to a tonemapped colour). */
vec3 lf_tonemap_inset3(vec3 x)
{
    x = max(x, vec3(0.0));
    float y = lf_luminance(x);
    return vec3(lf_tonemap_inset(x.r, y), lf_tonemap_inset(x.g, y), lf_tonemap_inset(x.b, y));
}

/* Scene radiance (already exposed) to display-linear sRGB in [0, 1]. */
vec3 lf_tonemap(vec3 x)
{
    vec3 i = lf_tonemap_inset3(x);
    return vec3(lf_tonemap_curve(i.r), lf_tonemap_curve(i.g), lf_tonemap_curve(i.b));
}
#else
static inline float lf_luminance(const float c[3])
{
    return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}

static inline void lf_tonemap(const float x[3], float out[3])
{
    float p[3] = { fmaxf(x[0], 0.0f), fmaxf(x[1], 0.0f), fmaxf(x[2], 0.0f) };
    float y = lf_luminance(p);
    for (int c = 0; c < 3; c++)
        out[c] = lf_tonemap_curve(lf_tonemap_inset(p[c], y));
}
#endif

#ifdef VULKAN
#ifdef LF_BB_UBO_BINDING
/* Node i of the table from a uniform buffer holding lf_bb_table (the
 * renderer fills it once): one indexed load, where the constant-index
 * search below costs lavapipe a loop over every node per call. */
layout(std140, set = 0, binding = LF_BB_UBO_BINDING) uniform LfBlackBody { vec4 node[LF_BB_N]; } lf_bb_ubo;
vec4 lf_bb_node(int i)
{
    return lf_bb_ubo.node[i];
}
#else
/* Node i of the table, read with constant indices only: lavapipe stalls on
 * a dynamically indexed constant array this size in a fragment shader. */
vec4 lf_bb_node(int i)
{
    vec4 r = vec4(0.0);
    for (int k = 0; k < LF_BB_N; k++)
        if (k == i)
            r = vec4(lf_bb_table[4 * k], lf_bb_table[4 * k + 1], lf_bb_table[4 * k + 2], lf_bb_table[4 * k + 3]);
    return r;
}
#endif

/* lf_blackbody_channel for the three channels at once, the same arithmetic. */
vec3 lf_blackbody(float T)
{
    T = LFC_CLAMP(T, 1.0, 1e5);
    float u = (T - LFC_F(LF_BB_T0)) / LFC_F(LF_BB_DT);
    int i = LFC_INT(LFC_FLOOR(LFC_CLAMP(u, 0.0, LFC_F(LF_BB_N - 2))));
    float f = u - LFC_F(i);
    float fc = LFC_CLAMP(f, 0.0, 1.0);
    float fi = f * (LFC_F(LF_BB_T0) + LFC_F(LF_BB_DT) * LFC_F(i + 1)) / T;
    vec4 a = lf_bb_node(i), b = lf_bb_node(i + 1);
    vec3 chroma = a.rgb + (b.rgb - a.rgb) * fc;
    float l2 = a.w + (b.w - a.w) * fi;
    return chroma * LFC_EXP2(LFC_CLAMP(l2, -126.0, 64.0));
}
#else
static inline void lf_blackbody(float T, float rgb[3])
{
    for (int c = 0; c < 3; c++)
        rgb[c] = lf_blackbody_channel(T, c);
}
#endif

#endif
