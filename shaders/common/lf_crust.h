/*
 * The lava crust's plates, shared by the lava shader
 * (shaders/render/lava_body.glsl) and the C test (tests/test_crust.c), so
 * both evaluate the same pattern with the same arithmetic:
 *
 * - lf_plate_border(px, py): cellular (Worley) noise F2 - F1 over unit
 *   cells, one feature point per cell from an integer hash (the same bits
 *   in C and GLSL); 0 on the borders between plates. lf_plate_border_grad
 *   also gives its gradient (for the plates' normals).
 * - The flow map (Vlachos, "Water Flow in Portal 2", SIGGRAPH 2010): the
 *   pattern is sampled at x - u d for two layers, d = phase T with the
 *   phases half a period T apart, and cross-faded with triangle weights
 *   that are 0 when a layer's phase wraps. Between wraps each layer moves
 *   at exactly the lava's velocity u, so the plates drift with the flow
 *   and never further than u T from where they started.
 * - lf_crust_plates(...): the plate cover, 1 on a plate and 0 in a crack,
 *   with cracks that narrow as the crust fraction rises, over
 *   LF_CRUST_OCTAVES octaves of plates sized in metres; and the rim value
 *   (0 at a crack's edge, 1 inside the plate) with its gradient.
 */
#ifndef LF_CRUST_H
#define LF_CRUST_H

#include "lf_colour.h"

#ifdef VULKAN
#define LFK_U32 uint
#define LFK_U(x) uint(x)
#define LFK_SQRT sqrt
#define LFK_ABS abs
#else
#include <stdint.h>
#define LFK_U32 uint32_t
#define LFK_U(x) ((uint32_t)(x))
#define LFK_SQRT sqrtf
#define LFK_ABS fabsf
#endif

#define LF_CRUST_FLOW_PERIOD_S 8.0 /* s: the flow map's cycle T */
#define LF_CRUST_PLATE_M 6.0       /* m: the largest plates' size */
#define LF_CRUST_OCTAVES 3         /* plates broken into smaller ones this many times over */
#define LF_CRUST_LACUNARITY 2.6    /* each octave's plates this many times smaller */
#define LF_CRUST_RIM 0.12          /* the hot rim along a crack, in noise units of its octave */
#define LF_CRUST_COOL_K 420.0      /* K: a plate's surface inside its rim, this much below the melt... */
#define LF_CRUST_COOL_CRUST_K 180.0 /* ...and this much more times the crust fraction */

#ifdef VULKAN
#define LFK_OUT(T) out T
#define LFK_SET(p, v) (p) = (v)
#define LFC_MAXF max
#else
#define LFK_OUT(T) T *
#define LFK_SET(p, v) (*(p) = (v))
#define LFC_MAXF fmaxf
#endif

LFC_FN float lf_smooth(float a, float b, float x)
{
    float t = LFC_CLAMP((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3.0f - 2.0f * t);
}

/* The hash of noise cell (i, j): its feature point is (low 16 bits, high
 * 16 bits) / 65536 within the cell. */
LFC_FN LFK_U32 lf_cell_hash(int i, int j)
{
    LFK_U32 h = (LFK_U(i) * 0x8da6b343u) ^ (LFK_U(j) * 0xd8163841u);
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}

/* F2 - F1 at (px, py), and its gradient in (*gx, *gy): the unit vector
 * from the nearest feature point minus that from the second nearest. */
LFC_FN float lf_plate_border_grad(float px, float py, LFK_OUT(float) gx, LFK_OUT(float) gy)
{
    float fx = LFC_FLOOR(px), fy = LFC_FLOOR(py);
    int i0 = LFC_INT(fx), j0 = LFC_INT(fy);
    float f1 = 8.0f, f2 = 8.0f, x1 = 0.0f, y1 = 0.0f, x2 = 0.0f, y2 = 0.0f;
    for (int j = -1; j <= 1; j++)
        for (int i = -1; i <= 1; i++) {
            LFK_U32 h = lf_cell_hash(i0 + i, j0 + j);
            float dx = px - (fx + LFC_F(i) + LFC_F(h & 0xffffu) * (1.0f / 65536.0f));
            float dy = py - (fy + LFC_F(j) + LFC_F(h >> 16) * (1.0f / 65536.0f));
            float d = LFK_SQRT(dx * dx + dy * dy);
            if (d < f1) {
                f2 = f1, x2 = x1, y2 = y1;
                f1 = d, x1 = dx, y1 = dy;
            } else if (d < f2) {
                f2 = d, x2 = dx, y2 = dy;
            }
        }
    LFK_SET(gx, x2 / LFC_MAXF(f2, 1e-6f) - x1 / LFC_MAXF(f1, 1e-6f));
    LFK_SET(gy, y2 / LFC_MAXF(f2, 1e-6f) - y1 / LFC_MAXF(f1, 1e-6f));
    return f2 - f1;
}

LFC_FN float lf_plate_border(float px, float py)
{
    float gx, gy;
#ifdef VULKAN
    return lf_plate_border_grad(px, py, gx, gy);
#else
    return lf_plate_border_grad(px, py, &gx, &gy);
#endif
}

/* The mean plate cover of cracks of half-width w (noise units): the share
 * of the plane where F2 - F1 >= w, fitted to a sampling of it (within 0.01
 * for w up to 0.25). */
LFC_FN float lf_crack_mean(float w) { return LFC_CLAMP(1.0f - w * (2.56f - 1.4f * w), 0.0, 1.0); }

/* The surface temperature (K) of a plate over melt at T with crust
 * fraction crust, at rim value cool (lf_crust_plates: 0 at a crack's edge,
 * 1 inside): as hot as the melt at the edge, and inside LF_CRUST_COOL_K +
 * LF_CRUST_COOL_CRUST_K crust K cooler, below about 1000 K for melt up to
 * 1420 K, where lf_blackbody is under 1/500: the plates' basalt reads dark
 * in daylight, not tinted by its own glow, and only the rims and cracks
 * glow. */
LFC_FN float lf_crust_surface_temperature(float T, float crust, float cool)
{
    return T - (LFC_F(LF_CRUST_COOL_K) + LFC_F(LF_CRUST_COOL_CRUST_K) * crust) * cool;
}

/* The phase of flow-map layer k (0 or 1) at simulated time t, in [0, 1):
 * layer 1 wraps half a period after layer 0. */
LFC_FN float lf_flow_phase(float t, int k)
{
    float p = t / LFC_F(LF_CRUST_FLOW_PERIOD_S) + 0.5f * LFC_F(k);
    return p - LFC_FLOOR(p);
}

/* A layer's cross-fade weight: 0 where its phase wraps, 1 half-way; the two
 * layers' weights sum to 1. */
LFC_FN float lf_flow_weight(float phase) { return 1.0f - LFK_ABS(2.0f * phase - 1.0f); }

/* The crust's plate cover at terrain point (x, y) (m) under lava moving at
 * (ux, uy) (m/s) at simulated time t: 1 on a plate, 0 in a crack; 0
 * without crust. LF_CRUST_OCTAVES octaves of cellular noise, the largest
 * plates plate_m across, each octave LF_CRUST_LACUNARITY times smaller with
 * cracks a quarter as wide (a crack at any octave is a crack), the finer
 * octaves opening only as the crust fraction rises from 0.4 to 0.9. The cracks'
 * half-width in noise units of the largest octave goes from 0.6 (crust 0)
 * to 0.04 (crust 1); aa is the pixel's footprint in those units: an octave
 * whose plates the pixels cannot resolve fades to its mean cover, so the
 * mean light of the cracks does not change with distance. *cool gets how
 * far the point lies inside its largest plate: 0 at a crack's edge, rising
 * to 1 over LF_CRUST_RIM noise units (the plate's incandescent rim: its
 * surface is hottest where it meets the melt), smooth at the pixel's
 * scale, and (*cool_gx, *cool_gy) its gradient per metre (the rim's
 * relief, for the normal). The flow map moves every octave. */
LFC_FN float lf_crust_plates(float x, float y, float ux, float uy, float t, float plate_m, float crust, float aa,
                             LFK_OUT(float) cool, LFK_OUT(float) cool_gx, LFK_OUT(float) cool_gy)
{
    float crack0 = 0.6f + (0.04f - 0.6f) * crust;
    float older = lf_smooth(0.4f, 0.9f, crust); /* the finer octaves' cracks open as the crust thickens */
    float s = 0.0f, c = 0.0f, cgx = 0.0f, cgy = 0.0f;
    for (int k = 0; k < 2; k++) {
        float ph = lf_flow_phase(t, k);
        float d = ph * LFC_F(LF_CRUST_FLOW_PERIOD_S);
        float px = (x - ux * d) / plate_m, py = (y - uy * d) / plate_m;
        float cover = 1.0f, inner = 1.0f, igx = 0.0f, igy = 0.0f, scale = 1.0f, crack_w = crack0, a = aa;
        for (int o = 0; o < LF_CRUST_OCTAVES; o++) {
            /* the octave's share: 1 while its plates span four pixels or more, 0 from two
             * (smaller ones would alias); a thin crack the pixel does resolve
             * is antialiased by the smoothstep over the footprint */
            float keep = 1.0f - lf_smooth(0.25f, 0.5f, a);
            float f = lf_crack_mean(crack_w); /* the octave's factor on the cover */
            if (keep > 0.0f && (o == 0 || older > 0.0f)) {
                float ex, ey;
#ifdef VULKAN
                float e = lf_plate_border_grad(px * scale + LFC_F(31 * o), py * scale - LFC_F(17 * o), ex, ey);
#else
                float e = lf_plate_border_grad(px * scale + LFC_F(31 * o), py * scale - LFC_F(17 * o), &ex, &ey);
#endif
                float on = lf_smooth(crack_w - a, crack_w + a, e);
                f += (on - f) * keep;
                if (o == 0) {
                    float r0 = crack_w, r1 = crack_w + LFC_F(LF_CRUST_RIM) + a;
                    float u = LFC_CLAMP((e - r0) / (r1 - r0), 0.0, 1.0);
                    inner = 1.0f - keep + keep * u * u * (3.0f - 2.0f * u);
                    float de = keep * 6.0f * u * (1.0f - u) / (r1 - r0); /* d inner / d e */
                    igx = de * ex / plate_m;
                    igy = de * ey / plate_m;
                }
            }
            cover *= o > 0 ? 1.0f - older + older * f : f;
            scale *= LFC_F(LF_CRUST_LACUNARITY);
            a *= LFC_F(LF_CRUST_LACUNARITY);
            crack_w *= 0.25f;
        }
        float w = lf_flow_weight(ph);
        s += w * cover;
        c += w * inner;
        cgx += w * igx;
        cgy += w * igy;
    }
    LFK_SET(cool, c);
    LFK_SET(cool_gx, cgx);
    LFK_SET(cool_gy, cgy);
    return s * lf_smooth(0.0f, 0.15f, crust);
}

#endif
