/*
 * The crust's flow map (shaders/common/lf_crust.h, the function the lava
 * shader evaluates per pixel), on the CPU, against the closed form of a
 * pattern carried by a uniform flow:
 *
 * 1. the two layers' cross-fade weights sum to 1 at every time, and a
 *    layer's weight is 0 where its phase wraps;
 * 2. between two times with no wrap in either layer, each layer of the
 *    plate pattern under a uniform velocity u is the earlier one shifted
 *    by u dt: the peak of the two patterns' normalised cross-correlation
 *    lies within half a texel of u dt (more than a texel from 0, where a
 *    pattern fixed in the terrain's frame would peak);
 * 3. with u = 0 the pattern does not change at all;
 * 4. across a layer's wrap the pattern changes no more than the flow
 *    moves it anyway (the wrapping layer has weight 0 there): no jump;
 * 5-7. the octaves' mean cover and rim gradient, the basalt's albedo range,
 *    and a deposit's cooling (lf_light.h);
 * 8. a plate's surface temperature: the melt's at a crack, dark inside.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "testutil.h"
#include "lf_light.h"

#define CELL_M 1.0f     /* the terrain cell the renderer would have */
#define STEP_M 0.25f    /* sample spacing */
#define N 256           /* samples per side: a 64 m square */
#define MAX_SHIFT 20    /* searched shifts, samples each way (5 m) */

static float plate_m(void) { return (float)LF_CRUST_PLATE_M; }

static void pattern(float ux, float uy, float t, double *out)
{
    float cool, gx, gy;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++)
            out[j * N + i] = lf_crust_plates(100.0f + i * STEP_M, 50.0f + j * STEP_M, ux, uy, t, plate_m(), 0.8f, 0.03f, &cool, &gx, &gy);
}

/* The mean plate cover over the 64 m square at crust fraction crust,
 * footprint aa (noise units); *cool_lo, *cool_hi get the range of the rim
 * value and *bad the share of samples where its gradient differs from
 * central differences over 1 mm by more than 5 % of the gradient's largest
 * magnitude there (the rim is smooth but for the plates' Voronoi edges). */
static double mean_cover(float crust, float aa, double *cool_lo, double *cool_hi, double *bad)
{
    double s = 0;
    int nbad = 0;
    *cool_lo = 1e9, *cool_hi = -1e9;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            float x = 100.0f + i * STEP_M, y = 50.0f + j * STEP_M, cool, gx, gy, c1, c2, c3, c4, dummy;
            float c = lf_crust_plates(x, y, 0, 0, 1.0f, plate_m(), crust, aa, &cool, &gx, &gy);
            s += c;
            *cool_lo = fmin(*cool_lo, cool);
            *cool_hi = fmax(*cool_hi, cool);
            const float h = 1e-3f;
            lf_crust_plates(x + h, y, 0, 0, 1.0f, plate_m(), crust, aa, &c1, &dummy, &dummy);
            lf_crust_plates(x - h, y, 0, 0, 1.0f, plate_m(), crust, aa, &c2, &dummy, &dummy);
            lf_crust_plates(x, y + h, 0, 0, 1.0f, plate_m(), crust, aa, &c3, &dummy, &dummy);
            lf_crust_plates(x, y - h, 0, 0, 1.0f, plate_m(), crust, aa, &c4, &dummy, &dummy);
            double fx = (c1 - c2) / (2 * h), fy = (c3 - c4) / (2 * h);
            double scale = fmax(fmax(hypot(fx, fy), hypot(gx, gy)), 0.05);
            nbad += hypot(fx - gx, fy - gy) > 0.05 * scale;
        }
    *bad = (double)nbad / (N * N);
    return s / (N * N);
}

int main(void)
{
    const double T = LF_CRUST_FLOW_PERIOD_S;

    /* 1. the weights */
    double worst_sum = 0;
    for (double t = 0; t < 3 * T; t += T / 97) {
        float w0 = lf_flow_weight(lf_flow_phase((float)t, 0)), w1 = lf_flow_weight(lf_flow_phase((float)t, 1));
        worst_sum = fmax(worst_sum, fabs(w0 + w1 - 1.0));
    }
    REQUIRE(worst_sum < 1e-5);
    REQUIRE_FEQ(lf_flow_weight(lf_flow_phase((float)T, 0)), 0.0, 1e-6);
    REQUIRE_FEQ(lf_flow_weight(lf_flow_phase((float)(1.5 * T), 1)), 0.0, 1e-6);
    REQUIRE_FEQ(lf_flow_weight(lf_flow_phase((float)(1.5 * T), 0)), 1.0, 1e-6);

    double *a = malloc(sizeof(double) * N * N), *b = malloc(sizeof(double) * N * N);
    REQUIRE(a && b);
    if (!a || !b)
        return TEST_SUMMARY();

    /* 2. a uniform flow: t1 and t2 in (0, T/2), where neither layer wraps,
     * either side of T/4, where the weights are equal: each layer moves by
     * u dt, and the layers' weights (0.4, 0.6) and (0.6, 0.4) keep the
     * match of each layer with itself the strongest */
    const float ux = 1.8f, uy = -1.0f, t1 = (float)(0.2 * T), t2 = (float)(0.3 * T);
    pattern(ux, uy, t1, a);
    pattern(ux, uy, t2, b);
    double on = 0;
    for (int k = 0; k < N * N; k++)
        on += a[k] > 0.5;
    REQUIRE(on > 0.3 * N * N && on < 0.95 * N * N); /* plates and cracks both there */
    int sx = 0, sy = 0;
    double c = test_best_shift(a, b, N, N, MAX_SHIFT, MAX_SHIFT, &sx, &sy);
    double want_x = ux * (t2 - t1), want_y = uy * (t2 - t1);
    double err = hypot(sx * STEP_M - want_x, sy * STEP_M - want_y);
    printf("uniform flow u = (%.2f, %.2f) m/s, dt = %.2f s: correlation peak at (%.2f, %.2f) m (u dt = (%.2f, %.2f) m), "
           "error %.3f m, peak %.3f\n", ux, uy, t2 - t1, sx * STEP_M, sy * STEP_M, want_x, want_y, err, c);
    REQUIRE(err <= 0.5 * CELL_M);
    REQUIRE(c > 0.8);
    REQUIRE(hypot(want_x, want_y) > CELL_M); /* a pattern that stayed put would fail */

    /* 3. no flow: nothing moves */
    pattern(0, 0, t1, a);
    pattern(0, 0, t2, b);
    double dmax = 0;
    for (int k = 0; k < N * N; k++)
        dmax = fmax(dmax, fabs((double)a[k] - b[k]));
    c = test_best_shift(a, b, N, N, MAX_SHIFT, MAX_SHIFT, &sx, &sy);
    printf("no flow: peak at (%d, %d) samples, largest change %.2g\n", sx, sy, dmax);
    REQUIRE(sx == 0 && sy == 0);
    REQUIRE(dmax < 1e-5);

    /* 4. across layer 1's wrap at T/2 and layer 0's at T: no larger a change
     * than the flow's own over the same 2 ms away from any wrap (a layer
     * that restarted at full weight would change the cover by up to 1) */
    const float eps = 1e-3f;
    pattern(ux, uy, (float)(0.25 * T) - eps, a);
    pattern(ux, uy, (float)(0.25 * T) + eps, b);
    double dref = 0;
    for (int k = 0; k < N * N; k++)
        dref = fmax(dref, fabs((double)a[k] - b[k]));
    printf("at t = %.1f s: largest change %.3g over %.0f ms\n", 0.25 * T, dref, 2e3 * eps);
    for (int w = 1; w <= 2; w++) {
        float tw = (float)(0.5 * T * w);
        pattern(ux, uy, tw - eps, a);
        pattern(ux, uy, tw + eps, b);
        dmax = 0;
        for (int k = 0; k < N * N; k++)
            dmax = fmax(dmax, fabs((double)a[k] - b[k]));
        printf("across the wrap at t = %.1f s: largest change %.3g over %.0f ms\n", tw, dmax, 2e3 * eps);
        REQUIRE(dmax <= dref + 0.01);
    }

    /* 5. the plates' octaves fade to their mean cover as the pixel's
     * footprint outgrows their cracks: the mean cover (the cracks' share of
     * light) seen from afar stays within 0.1 of the resolved pattern's; the
     * rim value lies in [0, 1], and its gradient (the normal map's) is the
     * derivative of the value at all but a few samples */
    for (int k = 0; k < 2; k++) {
        float crust = k ? 0.95f : 0.6f;
        double lo, hi, lo2, hi2, bad, bad2;
        double near = mean_cover(crust, 0.002f, &lo, &hi, &bad), far = mean_cover(crust, 2.0f, &lo2, &hi2, &bad2);
        printf("crust %.2f: mean plate cover %.3f resolved, %.3f from afar; rim value in [%.3f, %.3f], gradient off the "
               "differences at %.2f %% of the samples"
               "\n", crust, near, far, lo, hi, 100 * bad);
        REQUIRE(fabs(near - far) < 0.1);
        REQUIRE(near > 0.2 && near < 0.99);
        REQUIRE(lo >= 0.0 && hi <= 1.0 + 1e-6 && hi > 0.9);
        REQUIRE(bad < 0.02);
    }

    /* 6. the basalt's albedo (lf_light.h): within its documented range over
     * a 200 m square at 5 cm, and not constant */
    double alo = 1, ahi = 0;
    for (int j = 0; j < 4000; j++)
        for (int i = 0; i < 4000; i += 7) {
            double al = lf_basalt_albedo(-50.0f + i * 0.05f, 20.0f + j * 0.05f);
            alo = fmin(alo, al), ahi = fmax(ahi, al);
        }
    printf("basalt albedo: %.4f to %.4f (range %.2f to %.2f)\n", alo, ahi, LF_BASALT_ALBEDO_MIN, LF_BASALT_ALBEDO_MAX);
    REQUIRE(alo >= LF_BASALT_ALBEDO_MIN && ahi <= LF_BASALT_ALBEDO_MAX);
    REQUIRE(ahi - alo > 0.02);

    /* 7. a deposit's surface cools (lf_light.h): from the solidus at age 0,
     * never rising with age, within 2 % of the excess over the ambient
     * after four e-folding times */
    const float sol = 1300, amb = 300;
    double prev = 1e9, worst_rise = 0;
    for (double age = 0; age <= 8 * LF_DEPOSIT_COOL_S; age += 0.5) {
        double T = lf_deposit_temperature((float)age, sol, amb);
        worst_rise = fmax(worst_rise, T - prev);
        prev = T;
    }
    double t4 = lf_deposit_temperature((float)(4 * LF_DEPOSIT_COOL_S), sol, amb);
    printf("deposit cooling: %.1f K at age 0, %.1f K after 4 e-folding times (%.0f s), largest rise %.2g K\n",
           lf_deposit_temperature(0, sol, amb), t4, 4 * LF_DEPOSIT_COOL_S, worst_rise);
    REQUIRE_FEQ(lf_deposit_temperature(0, sol, amb), sol, 1e-3);
    REQUIRE(worst_rise <= 0);
    REQUIRE(t4 - amb < 0.02 * (sol - amb) && t4 > amb);

    /* 8. a plate's surface (lf_crust.h): as hot as the melt at a crack's
     * edge, never warmer further in, and inside the rim so cool for melt
     * up to 1420 K that its glow (lf_blackbody's red) is under 1/500: the
     * basalt reads dark, not tinted red */
    double worst_glow = 0, plate_rise = 0;
    for (float T = 1100; T <= 1420; T += 10)
        for (float crust = 0; crust <= 1.0f; crust += 0.125f) {
            REQUIRE_FEQ(lf_crust_surface_temperature(T, crust, 0), T, 1e-3);
            double last = T;
            for (float cool = 0.05f; cool <= 1.0f; cool += 0.05f) {
                double Ts = lf_crust_surface_temperature(T, crust, cool);
                plate_rise = fmax(plate_rise, Ts - last);
                last = Ts;
            }
            worst_glow = fmax(worst_glow, lf_blackbody_channel(lf_crust_surface_temperature(T, crust, 1), 0));
        }
    printf("plate surface: inside the rim at most %.2g (red) for melt to 1420 K; largest rise inwards %.2g K\n", worst_glow,
           plate_rise);
    REQUIRE(plate_rise <= 0);
    REQUIRE(worst_glow < 1.0 / 500);
    free(a);
    free(b);
    return TEST_SUMMARY();
}
