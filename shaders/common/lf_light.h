/*
 * The built-in renderer's lighting, shared by its GLSL shaders and the C
 * side (src/render/render.c fills the per-frame light block from these
 * numbers; tests/test_crust.c, test_crust_render.c, test_render.c and
 * test_shadow.c compute expected colours with the same functions):
 *
 * - Radiance is in lf_blackbody units (lf_colour.h: the brightest channel
 *   of a 1400 K black body is 1), linear sRGB, times the exposure, then
 *   lf_tonemap: the lava's emission and the light reflected by the terrain
 *   and the crust go through one display transform.
 * - The time presets (lf_time_of_day): the sun's direction and colour, the
 *   sky's ambient light, the aerial perspective's haze. LF_SUN_* is the
 *   radiance of a white Lambertian surface facing the sun (irradiance / pi),
 *   LF_SKY_* that of a horizontal one under the open sky.
 * - lf_value_noise: smooth value noise over unit cells from lf_cell_hash
 *   (lf_crust.h), in [0, 1]; the materials' detail noise.
 */
#ifndef LF_LIGHT_H
#define LF_LIGHT_H

#include "lf_crust.h"

/* day: the sun from the north-west, 35 degrees up, warm white, and a sky
 * that lights a horizontal surface about a sixth as much as the sun does
 * (the contrast between slopes facing the sun and away, and the shadows,
 * is what makes relief read: under a 40-degree sun and a sky a quarter of
 * it St Helens was a washed-out grey, docs/GALLERY.md) */
#define LF_DAY_SUN_AZ_DEG 135.0   /* direction towards the sun: 0 east, 90 north */
#define LF_DAY_SUN_ELEV_DEG 35.0
#define LF_DAY_SUN_R 1.28
#define LF_DAY_SUN_G 1.20
#define LF_DAY_SUN_B 1.07
#define LF_DAY_SKY_R 0.13
#define LF_DAY_SKY_G 0.16
#define LF_DAY_SKY_B 0.22
#define LF_DAY_HAZE_R 0.36        /* the haze's radiance at the horizon */
#define LF_DAY_HAZE_G 0.44
#define LF_DAY_HAZE_B 0.58
#define LF_DAY_ZENITH_R 0.16      /* the sky's radiance straight up */
#define LF_DAY_ZENITH_G 0.28
#define LF_DAY_ZENITH_B 0.60
#define LF_DAY_EXTINCTION 1.0e-5  /* 1/m: the haze hides half of what lies 69 km away */

/* night: a low moon from the south-west, faint and cold; the lava lights the scene */
#define LF_NIGHT_SUN_AZ_DEG 225.0
#define LF_NIGHT_SUN_ELEV_DEG 30.0
#define LF_NIGHT_SUN_R 0.030
#define LF_NIGHT_SUN_G 0.038
#define LF_NIGHT_SUN_B 0.055
#define LF_NIGHT_SKY_R 0.008
#define LF_NIGHT_SKY_G 0.011
#define LF_NIGHT_SKY_B 0.020
#define LF_NIGHT_HAZE_R 0.004
#define LF_NIGHT_HAZE_G 0.005
#define LF_NIGHT_HAZE_B 0.009
#define LF_NIGHT_ZENITH_R 0.001
#define LF_NIGHT_ZENITH_G 0.0015
#define LF_NIGHT_ZENITH_B 0.004
#define LF_NIGHT_EXTINCTION 1.0e-5
#define LF_NIGHT_EXPOSURE 2.0     /* times lf_render_desc.exposure: a camera adapted to the dark, one stop up */

#define LF_LAVA_LIGHT_GAIN 1.0    /* the lava's blurred emission to the ground's irradiance (a point inside a wide pool's blur sees a sky of lava) */
#define LF_LAVA_LIGHT_BLOCKS 256  /* the lava's light is blurred on blocks of the terrain's texels, at most this many a side */
#define LF_LAVA_LIGHT_SIGMA 2.5   /* blocks: the blur's Gaussian */
#define LF_LAVA_LIGHT_RADIUS 6    /* blocks: and its reach */
#define LF_SUN_DISC_DEG 0.27      /* the sun's angular radius: the shadows' penumbra */
#define LF_SUN_STEPS 112          /* the march towards the sun: steps of half a cell, growing 6 % a step beyond 8 cells */

/* Basalt: the crust's and the cooled rock's albedo, from
 * LF_BASALT_ALBEDO_MIN to LF_BASALT_ALBEDO_MAX (lf_basalt_albedo). */
#define LF_BASALT_ALBEDO_MIN 0.05
#define LF_BASALT_ALBEDO_MAX 0.10
#define LF_BASALT_GRAIN_M 0.7     /* the albedo's variation: noise of this scale */
#define LF_CRUST_ROUGHNESS 0.9    /* the crust's basalt, GGX */
/* The melt's sheen: GGX of this roughness, its reflection times
 * LF_MELT_SHEEN. Faint: white light added to the melt's orange is what
 * desaturates it (at 0.3 and roughness 0.45 a sun glint of up to 0.3 turned
 * 1400 K melt pale peach). */
#define LF_MELT_ROUGHNESS 0.6
#define LF_MELT_SHEEN 0.1

/* The terrain's materials, linear albedo: bare rock on steep slopes and
 * ridges, pale ash, and dark vegetation on the gentle lower ground and in
 * hollows (lf_terrain_albedo). */
#define LF_ROCK_R 0.095
#define LF_ROCK_G 0.088
#define LF_ROCK_B 0.078
#define LF_ASH_R 0.195
#define LF_ASH_G 0.185
#define LF_ASH_B 0.150
#define LF_VEG_R 0.055
#define LF_VEG_G 0.085
#define LF_VEG_B 0.040
#define LF_TERRAIN_ROUGHNESS 0.9

#ifdef VULKAN
#define LFL_MIN min
#else
#define LFL_MIN fminf
#endif

#define LF_DEPOSIT_COOL_S 120.0   /* s: the e-folding time of a fresh deposit's surface temperature */
#define LF_DEPOSIT_GROWTH_M 0.001 /* a deposit this much thicker than when last seen is fresh again */

/* The surface temperature (K) of rock that solidified age seconds ago at
 * the solidus, towards the ambient: ambient + (solidus - ambient)
 * exp(-age / LF_DEPOSIT_COOL_S), never rising with age. At a 1300 K
 * solidus it glows dull red for about a minute and is dark from about
 * three. */
LFC_FN float lf_deposit_temperature(float age_s, float solidus_k, float ambient_k)
{
    float a = LFC_CLAMP(age_s, 0.0, 1e9);
    return ambient_k + (solidus_k - ambient_k) * LFC_EXP2(-1.44269504f * a / LFC_F(LF_DEPOSIT_COOL_S));
}

LFC_FN float lf_value_noise(float x, float y)
{
    float fx = LFC_FLOOR(x), fy = LFC_FLOOR(y);
    int i = LFC_INT(fx), j = LFC_INT(fy);
    float u = x - fx, v = y - fy;
    u = u * u * (3.0f - 2.0f * u);
    v = v * v * (3.0f - 2.0f * v);
    float a = LFC_F(lf_cell_hash(i, j) >> 8) * (1.0f / 16777216.0f);
    float b = LFC_F(lf_cell_hash(i + 1, j) >> 8) * (1.0f / 16777216.0f);
    float c = LFC_F(lf_cell_hash(i, j + 1) >> 8) * (1.0f / 16777216.0f);
    float d = LFC_F(lf_cell_hash(i + 1, j + 1) >> 8) * (1.0f / 16777216.0f);
    return (a + (b - a) * u) + ((c + (d - c) * u) - (a + (b - a) * u)) * v;
}

/* Schlick's Fresnel for a dielectric with F0 0.04, at cosine c. */
LFC_FN float lf_fresnel(float c)
{
    float m = 1.0f - c;
    return 0.04f + 0.96f * m * m * m * m * m;
}

/* Channel of lf_lit's radiance for albedo alb, the sun's and the sky's
 * channel sun and sky, the sun's visibility sun_vis, the ambient occlusion
 * ao, the normal's z (nz), n.l, n.v, the specular factor spec (lf_ggx) and
 * the roughness: Lambert under the sun and the sky's (1 + nz) / 2, plus
 * the sun's specular and the sky's reflection (Fresnel at n.v, dimmed as
 * the surface roughens). */
LFC_FN float lf_lit_channel(float alb, float sun, float sky, float sun_vis, float ao, float nz, float nl, float nv, float spec,
                            float rough)
{
    float skyl = sky * ao * (0.5f + 0.5f * nz);
    return alb * (sun * nl * sun_vis + skyl) + spec * sun_vis * sun + lf_fresnel(nv) * (1.0f - rough) * skyl;
}

/* Channel c seen through the haze from distance dist (m): extinction ext
 * (1/m), the haze's channel haze. */
LFC_FN float lf_aerial_channel(float c, float haze, float dist, float ext)
{
    float f = LFC_EXP2(-1.44269504f * ext * dist);
    return c * f + haze * (1.0f - f);
}

/* The terrain's detail noise at (x, y) (m), in [0, 1] with mean 0.5:
 * value noise over 96, 24, 6 and 1.5 m (weights 0.5, 1, 0.8, 0.64: the
 * ground's grain rather than 96 m blotches, which read as cloud), each octave fading to its mean as
 * the pixel's footprint (m) grows past a quarter of its size. */
LFC_FN float lf_terrain_detail(float x, float y, float footprint_m)
{
    float s = 0.0f, w = 0.0f, scale = 96.0f, amp = 0.5f;
    for (int o = 0; o < 4; o++) {
        float keep = 1.0f - lf_smooth(0.25f, 0.5f, footprint_m / scale);
        float n = lf_value_noise(x / scale + 7.3f * LFC_F(o), y / scale - 3.1f * LFC_F(o));
        s += amp * (0.5f + (n - 0.5f) * keep);
        w += amp;
        scale *= 0.25f;
        amp = o == 0 ? 1.0f : amp * 0.8f;
    }
    return s / w;
}

/* How scorched the ground is by lava nearby, 0 to 1, from the luminance
 * of the lava's light on it (lf_lava_light, shaders/render/light_common.glsl):
 * none below LF_SCORCH_LO, full from LF_SCORCH_HI (a tenth of the light a
 * point beside a wide 1400 K pool gets). Nothing grows there: a crater
 * floor is a hollow in the terrain's lowest ground, where vegetation would
 * otherwise ring the lava. */
#define LF_SCORCH_LO 0.002
#define LF_SCORCH_HI 0.03
LFC_FN float lf_scorch(float lava_light_lum)
{
    return lf_smooth(LFC_F(LF_SCORCH_LO), LFC_F(LF_SCORCH_HI), lava_light_lum);
}

/* Channel c (0 red, 1 green, 2 blue) of the terrain's albedo where the
 * ground's slope is tan_slope, its curvature curv (the mean tangent of its
 * horizons: negative on ridges, positive in hollows), its elevation elev
 * (0 the terrain's lowest, 1 its highest), the detail noise detail and
 * the scorch (lf_scorch: ground beside hot lava): rock from about 30
 * degrees and on sharp ridges, vegetation on gentle slopes in the lower
 * half and in hollows unless scorched, ash elsewhere, the boundaries
 * broken up and the albedo varied +-55 % by the detail. Red never exceeds
 * green by more than 0.016, so no terrain reads as lava. */
LFC_FN float lf_terrain_albedo(float tan_slope, float curv, float elev, float detail, float scorch, int c)
{
    float rock_c = c == 0 ? LFC_F(LF_ROCK_R) : c == 1 ? LFC_F(LF_ROCK_G) : LFC_F(LF_ROCK_B);
    float ash_c = c == 0 ? LFC_F(LF_ASH_R) : c == 1 ? LFC_F(LF_ASH_G) : LFC_F(LF_ASH_B);
    float veg_c = c == 0 ? LFC_F(LF_VEG_R) : c == 1 ? LFC_F(LF_VEG_G) : LFC_F(LF_VEG_B);
    float d = detail - 0.5f;
    float rock = lf_smooth(0.5f, 0.9f, tan_slope + 0.5f * d - 1.5f * LFL_MIN(curv, 0.0f));
    float veg = (1.0f - lf_smooth(0.3f, 0.55f, tan_slope)) * (1.0f - lf_smooth(0.35f, 0.6f, elev + 0.3f * d)) *
                lf_smooth(-0.08f, 0.04f, curv + 0.2f * d) * (1.0f - rock) * (1.0f - scorch);
    float a = rock * rock_c + veg * veg_c + (1.0f - rock - veg) * ash_c;
    return a * (0.45f + 1.1f * detail);
}

/* The specular of lf_lit (shaders/render/light_common.glsl): GGX (Walter
 * et al. 2007) of roughness rough with Smith-Schlick visibility and
 * Schlick's Fresnel from F0 0.04, times pi n.l: the radiance reflected
 * towards the eye per unit of the sun's (white Lambertian) radiance, from
 * the cosines n.l, n.v, n.h and v.h (h the half vector). */
LFC_FN float lf_ggx(float nl, float nv, float nh, float vh, float rough)
{
    float a = rough * rough, a2 = a * a;
    float dn = nh * nh * (a2 - 1.0f) + 1.0f;
    float d = a2 / (3.14159265f * dn * dn);
    float k = 0.5f * a;
    float vis = 0.25f / ((nl * (1.0f - k) + k) * (nv * (1.0f - k) + k));
    return 3.14159265f * d * vis * lf_fresnel(vh) * nl;
}

/* The basalt's albedo at terrain point (x, y) (m): within
 * [LF_BASALT_ALBEDO_MIN, LF_BASALT_ALBEDO_MAX], grey. */
LFC_FN float lf_basalt_albedo(float x, float y)
{
    float n = 0.6f * lf_value_noise(x / LFC_F(LF_BASALT_GRAIN_M), y / LFC_F(LF_BASALT_GRAIN_M)) +
              0.4f * lf_value_noise(x / LFC_F(3.1 * LF_BASALT_GRAIN_M) + 17.0f, y / LFC_F(3.1 * LF_BASALT_GRAIN_M));
    return LFC_F(LF_BASALT_ALBEDO_MIN) + LFC_F(LF_BASALT_ALBEDO_MAX - LF_BASALT_ALBEDO_MIN) * LFC_CLAMP(n, 0.0, 1.0);
}

/* The basalt's albedo on the crust at (x, y) under lava moving at (ux, uy)
 * at time t: lf_basalt_albedo carried by the flow map of lf_crust_plates
 * (its two layers, cross-faded), so the grain moves with the plates; a
 * mean of values in the range, so in the range too. */
LFC_FN float lf_crust_albedo(float x, float y, float ux, float uy, float t)
{
    float s = 0.0f;
    for (int k = 0; k < 2; k++) {
        float ph = lf_flow_phase(t, k);
        float d = ph * LFC_F(LF_CRUST_FLOW_PERIOD_S);
        s += lf_flow_weight(ph) * lf_basalt_albedo(x - ux * d, y - uy * d);
    }
    return s;
}

#endif
