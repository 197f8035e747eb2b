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

/* day: the sun from the north-west, 40 degrees up, warm white */
#define LF_DAY_SUN_AZ_DEG 135.0   /* direction towards the sun: 0 east, 90 north */
#define LF_DAY_SUN_ELEV_DEG 40.0
#define LF_DAY_SUN_R 1.60
#define LF_DAY_SUN_G 1.50
#define LF_DAY_SUN_B 1.34
#define LF_DAY_SKY_R 0.20
#define LF_DAY_SKY_G 0.26
#define LF_DAY_SKY_B 0.36
#define LF_DAY_HAZE_R 0.50        /* the haze's radiance at the horizon */
#define LF_DAY_HAZE_G 0.58
#define LF_DAY_HAZE_B 0.70
#define LF_DAY_ZENITH_R 0.16      /* the sky's radiance straight up */
#define LF_DAY_ZENITH_G 0.28
#define LF_DAY_ZENITH_B 0.60
#define LF_DAY_EXTINCTION 1.0e-4  /* 1/m: the haze hides half of what lies 7 km away */

/* night: a low moon from the south-west, faint and cold; the lava lights the scene */
#define LF_NIGHT_SUN_AZ_DEG 225.0
#define LF_NIGHT_SUN_ELEV_DEG 30.0
#define LF_NIGHT_SUN_R 0.010
#define LF_NIGHT_SUN_G 0.013
#define LF_NIGHT_SUN_B 0.020
#define LF_NIGHT_SKY_R 0.003
#define LF_NIGHT_SKY_G 0.004
#define LF_NIGHT_SKY_B 0.008
#define LF_NIGHT_HAZE_R 0.004
#define LF_NIGHT_HAZE_G 0.005
#define LF_NIGHT_HAZE_B 0.009
#define LF_NIGHT_ZENITH_R 0.001
#define LF_NIGHT_ZENITH_G 0.0015
#define LF_NIGHT_ZENITH_B 0.004
#define LF_NIGHT_EXTINCTION 0.6e-4

#define LF_SUN_DISC_DEG 0.27      /* the sun's angular radius: the shadows' penumbra */

/* Basalt: the crust's and the cooled rock's albedo, from
 * LF_BASALT_ALBEDO_MIN to LF_BASALT_ALBEDO_MAX (lf_basalt_albedo). */
#define LF_BASALT_ALBEDO_MIN 0.05
#define LF_BASALT_ALBEDO_MAX 0.10
#define LF_BASALT_GRAIN_M 0.7     /* the albedo's variation: noise of this scale */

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
