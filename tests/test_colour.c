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
 * The display transform (lf_tonemap, docs/METHOD.md "Colour pipeline")
 * against its definitions written out again here in double: the ACES fit
 * of Narkowicz (2015) and the luminance-preserving inset. It is monotone:
 * the curve strictly increasing up to its white point, each output channel
 * and the output luminance never falling (the luminance strictly rising
 * until every channel is white) as the exposure of any colour rises over
 * 20 stops, nor when any one input channel rises; its inverse round-trips
 * and adding light through it (the glow) never darkens. Melt is ordered by
 * temperature: the luminance of the tonemapped radiance, from this test's
 * own Planck integral, rises strictly with T from the solidus to 1700 K at
 * every exposure tried, and the header's colour follows it; at the default
 * exposure 1250 K is deep red, 1420 K orange, 1600 K yellow-white and
 * 1100 K near black.
 *
 * The lighting functions the shaders and the render tests' expected pixels
 * share (shaders/common/lf_light.h, tests/render_light.h) against closed
 * forms, so an error in them cannot hide behind both sides computing it:
 * lf_lit_channel with the sky and the specular off is Lambert's
 * albedo * sun * cos(theta), and 0 in shadow; under the sky alone, flat and
 * fully rough, albedo * sky; lf_ggx at normal incidence is
 * pi D vis F = 0.04 / (4 rough^4) (D = 1 / (pi a^2), a = rough^2, vis = 1/4,
 * F = F0), and 0 at grazing light; lf_fresnel is F0 = 0.04 head-on and 1
 * at grazing; the tone curve's fixed points are 0 at 0 and 1 from its white
 * point, with 2.54 / 3.16 at 1, and lf_tonemap keeps black black and takes
 * any grey at or above the white point to white.
 *
 * `test_colour --table` prints the header's table from this integrator.
 */
#include <stdio.h>
#include <string.h>
#include "testutil.h"
#include "lf_colour.h"
#include "lf_light.h"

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

/* The display transform's definitions, in double. */
static double ref_curve(double x)
{
    x = fmax(x, 0.0);
    return fmin(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 1.0);
}

static double ref_lum(const double c[3]) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

static void ref_tonemap(const double x[3], double out[3])
{
    double p[3] = { fmax(x[0], 0), fmax(x[1], 0), fmax(x[2], 0) }, y = ref_lum(p);
    for (int c = 0; c < 3; c++)
        out[c] = ref_curve(0.85 * p[c] + 0.15 * y);
}

static double lum_f(const float c[3]) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

/* 8-bit sRGB of the header's display colour of a black body at T, exposure e. */
static void melt_srgb8(double T, double e, int out[3])
{
    float L[3], x[3], o[3];
    lf_blackbody((float)T, L);
    for (int c = 0; c < 3; c++)
        x[c] = (float)e * L[c];
    lf_tonemap(x, o);
    for (int c = 0; c < 3; c++)
        out[c] = (int)lrint(255.0 * lf_srgb_encode(o[c]));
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

    /* 6. the tone curve: the fit as written, 0 at 0, 1 from the white point
     * on (the fit crosses 1 there), strictly increasing before it */
    REQUIRE(lf_tonemap_curve(0.0f) == 0.0f);
    REQUIRE(lf_tonemap_curve(-1.0f) == 0.0f);
    REQUIRE(fabs(ref_curve(LF_TONEMAP_WHITE) - 1.0) < 1e-4 && ref_curve(LF_TONEMAP_WHITE - 0.01) < 1.0);
    int curve_ok = 1, curve_strict = 1;
    double curve_err = 0;
    float prev_y = -1.0f;
    for (int i = 0; i <= 200000; i++) {
        float x = (float)(i * (LF_TONEMAP_WHITE / 200000.0));
        float y = lf_tonemap_curve(x);
        curve_err = fmax(curve_err, fabs(y - ref_curve(x)));
        curve_ok &= y >= prev_y && y >= 0.0f && y <= 1.0f;
        prev_y = y;
    }
    for (double x = 0; x + 1e-3 <= LF_TONEMAP_WHITE - 1e-3; x += 1e-3)
        curve_strict &= lf_tonemap_curve((float)(x + 1e-3)) > lf_tonemap_curve((float)x);
    for (double x = LF_TONEMAP_WHITE + 1e-3; x < 1e6; x *= 1.5)
        curve_ok &= lf_tonemap_curve((float)x) == 1.0f;
    fprintf(stderr, "tone curve: worst error %.2e against the fit; 0.18 -> %.4f, 1 -> %.4f\n", curve_err,
            lf_tonemap_curve(0.18f), lf_tonemap_curve(1.0f));
    REQUIRE(curve_ok);
    REQUIRE(curve_strict);
    REQUIRE(curve_err < 1e-6);
    /* its inverse, and light added through it (tonemap.frag's glow) never darkens */
    int inv_ok = 1;
    float prev_x = -1.0f;
    for (int i = 0; i <= 10000; i++) {
        float y = (float)(i / 10000.0), x = lf_tonemap_curve_inverse(y);
        inv_ok &= x >= prev_x && fabsf(lf_tonemap_curve(x) - y) < 2e-6f;
        for (float g = 1e-4f; g < 100.0f; g *= 4.0f)
            inv_ok &= lf_tonemap_curve(x + g) >= y - 2e-6f;
        prev_x = x;
    }
    REQUIRE(inv_ok);

    /* 7. the tonemap of colours: 125 colours (each channel 0, 0.05, 0.2, 0.5
     * or 1) and black-body chromaticities every 100 K from 700 K to 2100 K,
     * each exposed by 2^-12 to 2^8 in 1/32 stops: every channel and the
     * luminance never fall, the luminance rises strictly until every channel
     * is white, [0, 1]; within 1e-5 of the double reference; raising one input
     * channel by a tenth never lowers an output channel */
    float cols[125 + 15][3];
    int nc = 0;
    const float lv[5] = { 0.0f, 0.05f, 0.2f, 0.5f, 1.0f };
    for (int a = 0; a < 5; a++)
        for (int b = 0; b < 5; b++)
            for (int c = 0; c < 5; c++)
                cols[nc][0] = lv[a], cols[nc][1] = lv[b], cols[nc][2] = lv[c], nc++;
    for (int i = 0; i < 15; i++) {
        float bb[3];
        lf_blackbody(700.0f + 100.0f * i, bb);
        float s = bb[0] + bb[1] + bb[2];
        for (int c = 0; c < 3; c++)
            cols[nc][c] = bb[c] / s;
        nc++;
    }
    int tm_mono = 1, tm_strict = 1, tm_range = 1, tm_partial = 1;
    double tm_err = 0;
    for (int k = 0; k < nc; k++) {
        float prev[3] = { -1, -1, -1 };
        double prev_l = -1;
        int dark = cols[k][0] + cols[k][1] + cols[k][2] == 0.0f;
        for (int s = -12 * 32; s <= 8 * 32; s++) {
            float e = exp2f(s / 32.0f), x[3], o[3];
            double xd[3], od[3];
            for (int c = 0; c < 3; c++)
                x[c] = e * cols[k][c], xd[c] = x[c];
            lf_tonemap(x, o);
            ref_tonemap(xd, od);
            double l = lum_f(o);
            int white = o[0] == 1.0f && o[1] == 1.0f && o[2] == 1.0f;
            for (int c = 0; c < 3; c++) {
                tm_mono &= o[c] >= prev[c];
                tm_range &= o[c] >= 0.0f && o[c] <= 1.0f;
                tm_err = fmax(tm_err, fabs(o[c] - od[c]));
            }
            tm_mono &= l >= prev_l;
            if (!dark && !white && s > -12 * 32)
                tm_strict &= l > prev_l;
            for (int c = 0; c < 3; c++) {
                float x2[3] = { x[0], x[1], x[2] }, o2[3];
                x2[c] += 0.1f * fmaxf(e, 1e-3f);
                lf_tonemap(x2, o2);
                for (int d = 0; d < 3; d++)
                    tm_partial &= o2[d] >= o[d];
            }
            memcpy(prev, o, sizeof prev);
            prev_l = l;
        }
    }
    fprintf(stderr, "tonemap: %d colours x 641 exposures, worst error %.2e against the reference\n", nc, tm_err);
    REQUIRE(tm_mono);
    REQUIRE(tm_strict);
    REQUIRE(tm_range);
    REQUIRE(tm_partial);
    REQUIRE(tm_err < 1e-5);
    /* the inset keeps the luminance: a grey stays grey, the fit's own value */
    float grey[3] = { 0.18f, 0.18f, 0.18f }, og[3];
    lf_tonemap(grey, og);
    REQUIRE(og[0] == og[1] && og[1] == og[2]);
    REQUIRE_FEQ(og[0], ref_curve(0.18), 1e-6);

    /* 8. melt ordered by temperature: from the default scene's solidus
     * (1270 K) to 1700 K every 1 K, at exposures 1/4 to 4, the luminance of
     * the tonemapped radiance rises strictly, from this test's Planck
     * integral and the reference tonemap, and from the header's (to within
     * 0.005 of it) */
    int melt_ref = 1, melt_hdr = 1;
    double melt_err = 0;
    const double exps[5] = { 0.25, 0.5, 1.0, 2.0, 4.0 };
    for (int q = 0; q < 5; q++) {
        double pr = -1, ph = -1;
        for (double T = 1270; T <= 1700; T += 1) {
            double ref[3], od[3];
            planck_rgb(T, k * exps[q], ref);
            ref_tonemap(ref, od);
            float L[3], x[3], o[3];
            lf_blackbody((float)T, L);
            for (int c = 0; c < 3; c++)
                x[c] = (float)exps[q] * L[c];
            lf_tonemap(x, o);
            double lr = ref_lum(od), lh = lum_f(o);
            melt_ref &= lr > pr;
            melt_hdr &= lh > ph;
            melt_err = fmax(melt_err, fabs(lh - lr));
            pr = lr, ph = lh;
        }
    }
    fprintf(stderr, "melt: luminance of the tonemapped radiance, 1270-1700 K, header against the integral: worst %.4f\n",
            melt_err);
    REQUIRE(melt_ref);
    REQUIRE(melt_hdr);
    REQUIRE(melt_err < 0.005);
    /* the look at the default exposure, in 8-bit sRGB */
    int c1100[3], c1250[3], c1420[3], c1600[3];
    melt_srgb8(1100, LF_EXPOSURE_DEFAULT, c1100);
    melt_srgb8(1250, LF_EXPOSURE_DEFAULT, c1250);
    melt_srgb8(1420, LF_EXPOSURE_DEFAULT, c1420);
    melt_srgb8(1600, LF_EXPOSURE_DEFAULT, c1600);
    fprintf(stderr, "default exposure: 1100 K %d %d %d, 1250 K %d %d %d, 1420 K %d %d %d, 1600 K %d %d %d\n", c1100[0],
            c1100[1], c1100[2], c1250[0], c1250[1], c1250[2], c1420[0], c1420[1], c1420[2], c1600[0], c1600[1], c1600[2]);
    REQUIRE(c1100[0] < 40 && c1100[1] < 10);                                    /* near black */
    REQUIRE(c1250[0] >= 80 && c1250[0] >= 4 * c1250[1] && c1250[1] >= c1250[2]); /* deep red */
    REQUIRE(c1420[0] > 200 && c1420[0] >= c1420[1] + 60 && c1420[1] >= c1420[2] + 40); /* orange */
    REQUIRE(c1600[0] > 245 && c1600[1] >= 0.9 * c1600[0] && c1600[2] >= 0.7 * c1600[0]); /* yellow-white */

    /* 9. the lighting functions against closed forms */
    const double albs[3] = { 0.05, 0.3, 0.9 }, suns[2] = { LF_DAY_SUN_R, LF_NIGHT_SUN_B };
    double lam_err = 0;
    int lam_shadow = 1;
    for (int a = 0; a < 3; a++)
        for (int q = 0; q < 2; q++)
            for (int d = 0; d <= 90; d += 5) {
                double nl = cos(d * 3.14159265358979323846 / 180.0);
                float got = lf_lit_channel((float)albs[a], (float)suns[q], 0.0f, 1.0f, 0.7f, 0.8f, (float)nl, 0.6f, 0.0f, 0.5f);
                lam_err = fmax(lam_err, fabs(got - albs[a] * suns[q] * nl) / (albs[a] * suns[q]));
                lam_shadow &= lf_lit_channel((float)albs[a], (float)suns[q], 0.0f, 0.0f, 0.7f, 0.8f, (float)nl, 0.6f,
                                             0.3f, 0.5f) == 0.0f;
            }
    fprintf(stderr, "Lambert: albedo x sun x cos(theta), worst relative error %.2e\n", lam_err);
    REQUIRE(lam_err < 1e-6);
    REQUIRE(lam_shadow); /* no sun, no sky: nothing, specular included */
    /* the open sky alone over flat ground (nz = 1), fully rough: albedo x sky */
    REQUIRE_FEQ(lf_lit_channel(0.3f, 0.0f, (float)LF_DAY_SKY_B, 1.0f, 1.0f, 1.0f, 0.7f, 0.9f, 0.0f, 1.0f),
                0.3 * LF_DAY_SKY_B, 1e-7);
    /* a vertical wall (nz = 0) sees half the sky */
    REQUIRE_FEQ(lf_lit_channel(0.3f, 0.0f, (float)LF_DAY_SKY_B, 1.0f, 1.0f, 0.0f, 0.7f, 0.9f, 0.0f, 1.0f),
                0.5 * 0.3 * LF_DAY_SKY_B, 1e-7);
    REQUIRE_FEQ(lf_fresnel(1.0f), 0.04, 1e-7);
    REQUIRE_FEQ(lf_fresnel(0.0f), 1.0, 1e-7);
    double ggx_err = 0;
    for (double r = 0.3; r <= 1.0001; r += 0.05) {
        double want = 0.04 / (4.0 * pow(r, 4));
        ggx_err = fmax(ggx_err, fabs(lf_ggx(1.0f, 1.0f, 1.0f, 1.0f, (float)r) - want) / want);
    }
    fprintf(stderr, "GGX at normal incidence: 0.01 / rough^4, worst relative error %.2e\n", ggx_err);
    REQUIRE(ggx_err < 1e-4); /* float: D's 1 + (a^2 - 1) rounds away bits of a small a^2 */
    REQUIRE(lf_ggx(0.0f, 0.8f, 0.7f, 0.7f, 0.5f) == 0.0f); /* light along the surface reflects nothing */
    /* the tone curve: 2.54 / 3.16 at 1, 1 at and past the white point */
    REQUIRE_FEQ(lf_tonemap_curve(1.0f), 2.54 / 3.16, 1e-6);
    REQUIRE(lf_tonemap_curve((float)LF_TONEMAP_WHITE) == 1.0f && lf_tonemap_curve(100.0f) == 1.0f);
    float black[3] = { 0, 0, 0 }, white_in[3] = { (float)LF_TONEMAP_WHITE, (float)LF_TONEMAP_WHITE,
                                                     (float)LF_TONEMAP_WHITE }, tb[3], tw[3];
    lf_tonemap(black, tb);
    lf_tonemap(white_in, tw);
    REQUIRE(tb[0] == 0.0f && tb[1] == 0.0f && tb[2] == 0.0f);
    REQUIRE(tw[0] == 1.0f && tw[1] == 1.0f && tw[2] == 1.0f);
    return TEST_SUMMARY();
}
