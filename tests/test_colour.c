/*
 * The renderer's colour science (shaders/common/lf_colour.h) against an
 * independent computation: Planck's law integrated over 360-830 nm with
 * Simpson's rule against the CIE 1931 2-degree colour-matching functions
 * (the multi-lobe fit of Wyman, Sloan & Shirley 2013, "Simple Analytic
 * Approximations to the CIE XYZ Color Matching Functions"), converted to
 * linear sRGB (IEC 61966-2-1 matrix), exposed so that the brightest channel
 * at 1400 K is 1, out-of-gamut negatives clipped to 0. The header's table
 * plus its interpolation must match at every 5 K from 700 K to 2100 K,
 * not only at its nodes. Also: hotter is bluer and whiter (g/r and b/r never
 * fall), the crust fraction never rises with temperature, and the sRGB
 * transfer function matches its definition.
 *
 * `test_colour --table` prints the header's table from this integrator.
 */
#include <stdio.h>
#include <string.h>
#include "testutil.h"
#include "lf_colour.h"

static double lobe(double l, double mu, double s1, double s2)
{
    double t = (l - mu) / (l < mu ? s1 : s2);
    return exp(-0.5 * t * t);
}

static void cmf(double l, double xyz[3])
{
    xyz[0] = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) - 0.065 * lobe(l, 501.1, 20.4, 26.2);
    xyz[1] = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
    xyz[2] = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
}

/* Spectral radiance of a black body, W / (m^2 sr m), at wavelength l_nm. */
static double planck(double l_nm, double T)
{
    const double h = 6.62607015e-34, c = 2.99792458e8, k = 1.380649e-23;
    double l = l_nm * 1e-9;
    return 2 * h * c * c / (l * l * l * l * l) / expm1(h * c / (l * k * T));
}

/* Unexposed linear sRGB of a black body at T. */
static void planck_rgb_raw(double T, double rgb[3])
{
    double X = 0, Y = 0, Z = 0;
    const int n = 470; /* 1 nm steps, an even count for Simpson */
    for (int i = 0; i <= n; i++) {
        double l = 360.0 + i, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2), xyz[3];
        cmf(l, xyz);
        double p = planck(l, T) * w;
        X += p * xyz[0], Y += p * xyz[1], Z += p * xyz[2];
    }
    rgb[0] = 3.2406 * X - 1.5372 * Y - 0.4986 * Z;
    rgb[1] = -0.9689 * X + 1.8758 * Y + 0.0415 * Z;
    rgb[2] = 0.0557 * X - 0.2040 * Y + 1.0570 * Z;
}

static double exposure(void)
{
    double rgb[3];
    planck_rgb_raw(1400.0, rgb);
    return 1.0 / fmax(rgb[0], fmax(rgb[1], rgb[2]));
}

static void planck_rgb(double T, double k, double rgb[3])
{
    planck_rgb_raw(T, rgb);
    for (int c = 0; c < 3; c++)
        rgb[c] = fmax(rgb[c] * k, 0.0);
}

static void print_table(void)
{
    double k = exposure();
    printf("/* T = LF_BB_T0 + LF_BB_DT * i: r, g, b chromaticity (sum 1), log2 of r + g + b */\n");
    for (int i = 0; i < LF_BB_N; i++) {
        double T = LF_BB_T0 + LF_BB_DT * i, rgb[3];
        planck_rgb(T, k, rgb);
        double s = rgb[0] + rgb[1] + rgb[2];
        printf("    %.6f, %.6f, %.6f, %.5f, /* %4.0f K */\n", rgb[0] / s, rgb[1] / s, rgb[2] / s, log2(s), T);
    }
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--table")) {
        print_table();
        return 0;
    }
    double k = exposure();

    /* 1. the table and its interpolation against the integral: each channel
     * within 0.5% of the brightest channel, and the brightness (r + g + b)
     * within 0.5%, over the table's span; below it (extrapolated) only
     * dark: under 1e-6 in every channel, as the integral is */
    for (double T = 300; T < LF_BB_T0; T += 5) {
        double ref[3];
        planck_rgb(T, k, ref);
        float got[3];
        lf_blackbody((float)(T), got);
        for (int c = 0; c < 3; c++)
            REQUIRE(got[c] < 1e-6 && ref[c] < 1e-6);
    }
    double worst = 0, worst_sum = 0, worst_T = 0;
    for (double T = LF_BB_T0; T <= LF_BB_T0 + LF_BB_DT * (LF_BB_N - 1); T += 5) {
        double ref[3];
        planck_rgb(T, k, ref);
        float got[3];
        lf_blackbody((float)(T), got);
        double mx = fmax(ref[0], fmax(ref[1], ref[2]));
        for (int c = 0; c < 3; c++) {
            double e = fabs(got[c] - ref[c]) / mx;
            if (e > worst)
                worst = e, worst_T = T;
        }
        double s = ref[0] + ref[1] + ref[2], sg = got[0] + got[1] + got[2];
        worst_sum = fmax(worst_sum, fabs(sg - s) / s);
    }
    fprintf(stderr, "blackbody: worst channel error %.4f of the brightest channel (at %.0f K), worst brightness error %.4f\n",
            worst, worst_T, worst_sum);
    REQUIRE(worst < 0.005);
    REQUIRE(worst_sum < 0.005);

    /* 2. the exposure: 1400 K saturates (its brightest channel is 1), 900 K is
     * dark (below 1/1000 in every channel), 1500 K exceeds 1 */
    float c1400[3], c900[3], c1500[3];
    lf_blackbody(1400.0f, c1400);
    lf_blackbody(900.0f, c900);
    lf_blackbody(1500.0f, c1500);
    fprintf(stderr, "1400 K: %.4f %.4f %.4f; 900 K: %.2e %.2e %.2e\n", c1400[0], c1400[1], c1400[2], c900[0], c900[1], c900[2]);
    REQUIRE_FEQ(fmax(c1400[0], fmax(c1400[1], c1400[2])), 1.0, 0.01);
    REQUIRE(c900[0] < 1e-3 && c900[1] < 1e-3 && c900[2] < 1e-3);
    REQUIRE(c1500[0] > 1.0);
    /* red-dominant at lava temperatures */
    REQUIRE(c1400[0] > c1400[1] && c1400[1] > c1400[2]);

    /* 3. hotter is bluer and whiter: g/r and b/r never fall with T (the
     * reference too, so the test's own integrator is checked) */
    double pg = 0, pb = 0, rg = 0, rb = 0;
    int mono = 1, mono_ref = 1;
    for (double T = 700; T <= 2100; T += 5) {
        float c[3];
        lf_blackbody((float)(T), c);
        double g = c[1] / c[0], b = c[2] / c[0];
        mono &= g >= pg - 1e-6 && b >= pb - 1e-6;
        pg = g, pb = b;
        double ref[3];
        planck_rgb(T, k, ref);
        mono_ref &= ref[1] / ref[0] >= rg && ref[2] / ref[0] >= rb;
        rg = ref[1] / ref[0], rb = ref[2] / ref[0];
    }
    REQUIRE(mono);
    REQUIRE(mono_ref);

    /* 4. the crust fraction: 0 well above the crust temperature, 1 at and below
     * the solidus, never rising with T; 0 in isothermal scenes (solidus 0) */
    const float sol = 1270.0f;
    float prev = 2.0f;
    int crust_mono = 1;
    for (float T = 300.0f; T <= 2000.0f; T += 1.0f) {
        float f = lf_crust_fraction(T, sol);
        crust_mono &= f <= prev + 1e-7f && f >= 0.0f && f <= 1.0f;
        prev = f;
    }
    REQUIRE(crust_mono);
    REQUIRE(lf_crust_fraction(sol, sol) == 1.0f);
    REQUIRE(lf_crust_fraction(sol - 200.0f, sol) == 1.0f);
    REQUIRE(lf_crust_fraction(sol + LF_CRUST_RANGE_K, sol) == 0.0f);
    REQUIRE(lf_crust_fraction(1420.0f, 0.0f) == 0.0f);
    float mid = lf_crust_fraction(sol + 0.5f * LF_CRUST_RANGE_K, sol);
    REQUIRE(mid > 0.3f && mid < 0.7f);

    /* 5. the sRGB transfer function (IEC 61966-2-1) */
    for (double v = 0; v <= 1.0; v += 0.01) {
        double want = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055;
        REQUIRE_FEQ(lf_srgb_encode((float)(v)), want, 1e-5);
        REQUIRE_FEQ(lf_srgb_decode((float)(want)), v, 1e-5);
    }
    return TEST_SUMMARY();
}
