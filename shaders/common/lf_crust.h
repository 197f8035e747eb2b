/*
 * The lava crust's plates, shared by the lava shader
 * (shaders/render/lava_body.glsl) and the C test (tests/test_crust.c), so
 * both evaluate the same pattern with the same arithmetic:
 *
 * - lf_plate_border(px, py): cellular (Worley) noise F2 - F1 over unit
 *   cells, one feature point per cell from an integer hash (the same bits
 *   in C and GLSL); 0 on the borders between plates.
 * - The flow map (Vlachos, "Water Flow in Portal 2", SIGGRAPH 2010): the
 *   pattern is sampled at x - u d for two layers, d = phase T with the
 *   phases half a period T apart, and cross-faded with triangle weights
 *   that are 0 when a layer's phase wraps. Between wraps each layer moves
 *   at exactly the lava's velocity u, so the plates drift with the flow
 *   and never further than u T from where they started.
 * - lf_crust_plates(...): the plate cover, 1 on a plate and 0 in a crack,
 *   with cracks that narrow as the crust fraction rises.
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
#define LF_CRUST_PLATE_CELLS 6.0   /* plates about this many terrain cells across */
#define LF_CRUST_PLATE_MIN_M 3.0   /* and at least this many metres */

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

LFC_FN float lf_plate_border(float px, float py)
{
    float fx = LFC_FLOOR(px), fy = LFC_FLOOR(py);
    int i0 = LFC_INT(fx), j0 = LFC_INT(fy);
    float f1 = 8.0f, f2 = 8.0f;
    for (int j = -1; j <= 1; j++)
        for (int i = -1; i <= 1; i++) {
            LFK_U32 h = lf_cell_hash(i0 + i, j0 + j);
            float dx = fx + LFC_F(i) + LFC_F(h & 0xffffu) * (1.0f / 65536.0f) - px;
            float dy = fy + LFC_F(j) + LFC_F(h >> 16) * (1.0f / 65536.0f) - py;
            float d = LFK_SQRT(dx * dx + dy * dy);
            if (d < f1) {
                f2 = f1;
                f1 = d;
            } else if (d < f2) {
                f2 = d;
            }
        }
    return f2 - f1;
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
 * (ux, uy) (m/s) at simulated time t: plates plate_m across, cracks whose
 * half-width in noise units goes from 0.6 (crust 0) to 0.04 (crust 1),
 * antialiased over aa noise units; 0 without crust. */
LFC_FN float lf_crust_plates(float x, float y, float ux, float uy, float t, float plate_m, float crust, float aa)
{
    float crack_w = 0.6f + (0.04f - 0.6f) * crust;
    float s = 0.0f;
    for (int k = 0; k < 2; k++) {
        float ph = lf_flow_phase(t, k);
        float d = ph * LFC_F(LF_CRUST_FLOW_PERIOD_S);
        float e = lf_plate_border((x - ux * d) / plate_m, (y - uy * d) / plate_m);
        s += lf_flow_weight(ph) * lf_smooth(crack_w - aa, crack_w + aa, e);
    }
    return s * lf_smooth(0.0f, 0.15f, crust);
}

#endif
