/* The renderer's light on the CPU, from the functions it shares with the
 * shaders (shaders/common/lf_light.h, lf_colour.h): the display colour of
 * a horizontal surface under the day preset, and the tone map undone.
 * Used by the frame tests that check a pixel's value (test_render.c,
 * test_crust_render.c, test_shadow.c). */
#ifndef LF_RENDER_LIGHT_H
#define LF_RENDER_LIGHT_H

#include <math.h>
#include <stdint.h>
#include "lf_light.h"

/* The day preset's sun direction (unit, towards the sun). */
static inline void day_sun(double l[3])
{
    const double deg = M_PI / 180;
    l[0] = cos(LF_DAY_SUN_ELEV_DEG * deg) * cos(LF_DAY_SUN_AZ_DEG * deg);
    l[1] = cos(LF_DAY_SUN_ELEV_DEG * deg) * sin(LF_DAY_SUN_AZ_DEG * deg);
    l[2] = sin(LF_DAY_SUN_ELEV_DEG * deg);
}

/* The radiance (exposure 1, before the haze) a horizontal surface of
 * albedo alb at p reflects to the eye at eye, the sun visible by sun_vis,
 * ambient occlusion ao, roughness rough; *dist gets the eye's distance. */
static inline void day_flat_radiance(const double alb[3], const double p[3], const double eye[3], double sun_vis, double ao,
                                     double rough, double out[3], double *dist)
{
    const double sun[3] = { LF_DAY_SUN_R, LF_DAY_SUN_G, LF_DAY_SUN_B }, sky[3] = { LF_DAY_SKY_R, LF_DAY_SKY_G, LF_DAY_SKY_B };
    double l[3], v[3] = { eye[0] - p[0], eye[1] - p[1], eye[2] - p[2] };
    day_sun(l);
    double d = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int c = 0; c < 3; c++)
        v[c] /= d;
    double h[3] = { v[0] + l[0], v[1] + l[1], v[2] + l[2] }, hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    double nv = fmax(v[2], 1e-3), vh = (v[0] * h[0] + v[1] * h[1] + v[2] * h[2]) / hl;
    double spec = lf_ggx((float)l[2], (float)nv, (float)(h[2] / hl), (float)vh, (float)rough);
    for (int c = 0; c < 3; c++)
        out[c] = lf_lit_channel((float)alb[c], (float)sun[c], (float)sky[c], (float)sun_vis, (float)ao, 1.0f, (float)l[2],
                                (float)nv, (float)spec, (float)rough);
    *dist = d;
}

/* The 8-bit display value of day radiance rad seen from dist (m): the haze,
 * the tone map at exposure 1, the sRGB encoding, in [0, 255]. */
static inline void day_display(const double rad[3], double dist, double out[3])
{
    const double haze[3] = { LF_DAY_HAZE_R, LF_DAY_HAZE_G, LF_DAY_HAZE_B };
    float x[3], y[3];
    for (int c = 0; c < 3; c++)
        x[c] = lf_aerial_channel((float)rad[c], (float)haze[c], (float)dist, (float)LF_DAY_EXTINCTION);
    lf_tonemap(x, y);
    for (int c = 0; c < 3; c++)
        out[c] = 255.0 * lf_srgb_encode(y[c]);
}

/* Display (8-bit sRGB) back to the scene-linear value the tone map took:
 * the curve's inverse per channel, then the inset's (it keeps the
 * luminance Y, so x = (y - s Y) / (1 - s)). */
static inline void untonemap(const uint8_t *p, double x[3])
{
    double y[3];
    for (int c = 0; c < 3; c++)
        y[c] = lf_tonemap_curve_inverse(lf_srgb_decode(p[c] / 255.0f));
    double Y = 0.2126 * y[0] + 0.7152 * y[1] + 0.0722 * y[2];
    for (int c = 0; c < 3; c++)
        x[c] = (y[c] - LF_TONEMAP_INSET * Y) / (1 - LF_TONEMAP_INSET);
}

#endif
