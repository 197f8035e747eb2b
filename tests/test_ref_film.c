/* The finite-volume lubrication reference of tests/ref_film.c on its own
 * (CPU only):
 * - on flat ground, a constant flux spreads as Huppert's (1982) similarity
 *   solution, r_N = 0.715 (beta' Q^3)^(1/8) t^(1/2), within 1 %;
 * - volume is conserved to rounding (sum h dx^2 = Q t), the flow stays
 *   symmetric about the source's line and undershoots (h < 0 ahead of the
 *   front) by 2e-3 of its largest thickness at most (dx <= 0.5 m);
 * - on the validation suite's 5 degree plane, the downslope length and the
 *   width at 150 s at dx = 0.5 m are within 1 % of those at 0.25 m.
 *   usage: test_ref_film [--converge]   (--converge: the slope case at 150 s
 *   and 300 s at dx = 1, 0.5, 0.25 and 0.125 m, for docs/BENCHMARKS.md; the
 *   finest takes minutes) */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "ref_film.h"
#include "testutil.h"
#include "cases.h"

/* The slope case of tests/test_validation.c: rho = 2700 kg/m^3 (the scene
 * default), mu = 1000 Pa s, Q = 1 m^3/s from a disc of radius 3 m at (30, 40)
 * on a 100 m x 80 m plane inclined at 5 degrees; h > 0.02 m. */
static const double slope_beta = 2700 * 9.81 / (3 * 1000.0), slope_thr = 0.02;

static ref_film_desc slope_desc(double dx)
{
    return (ref_film_desc){ .nx = (int)(100 / dx), .ny = (int)(80 / dx), .dx = dx, .tan_slope = tan(5 * M_PI / 180),
                            .beta = slope_beta, .q = 1, .xs = 30, .ys = 40, .rs = 3, .cfl = 0.9 };
}

static double hmax(const ref_film *f)
{
    double m = 0;
    for (size_t c = 0; c < (size_t)f->d.nx * (size_t)f->d.ny; c++)
        m = fmax(m, f->h[c]);
    return m;
}

/* Length from the source and width where h > thr; checks the ledger and the
 * symmetry on the way. */
static void slope_extent(ref_film *f, double t, double *L, double *W)
{
    REQUIRE(ref_film_advance(f, t) == 0);
    double xl, xh, yl, yh;
    ref_film_extent(f, slope_thr, &xl, &xh, &yl, &yh);
    *L = xh - f->d.xs;
    *W = yh - yl;
    REQUIRE_REL(ref_film_volume(f), f->d.q * t, 1e-12);
    REQUIRE_FEQ(yh - f->d.ys, f->d.ys - yl, 1e-9);
    if (f->d.dx <= 0.5) /* the undershoot falls as dx^3: 5e-3 of hmax at 1 m */
        REQUIRE(f->min_h > -2e-3 * hmax(f));
}

static void huppert(void)
{
    const double dx = 0.5, beta = case_betap(2700, 1000.0), q = 1;
    ref_film f;
    REQUIRE(ref_film_init(&f, &(ref_film_desc){ .nx = 64, .ny = 64, .dx = dx, .beta = beta, .q = q, .xs = 16, .ys = 16, .rs = 1, .cfl = 0.9 }) == 0);
    static const double t[] = { 50, 100 };
    for (int k = 0; k < 2; k++) {
        REQUIRE(ref_film_advance(&f, t[k]) == 0);
        double xl, xh, yl, yh;
        ref_film_extent(&f, 1e-3, &xl, &xh, &yl, &yh);
        double r = 0.25 * (xh - xl + yh - yl), want = case_huppert_flux_front(CASE_HUPPERT_FLUX_ETA, beta, q, t[k]);
        printf("flat, constant flux: t = %4.0f s  front %.3f m  Huppert %.3f m  error %+.2f %%  (dx %.2f m, %llu steps)\n", t[k], r, want,
               100 * (r / want - 1), dx, (unsigned long long)f.steps);
        REQUIRE_REL(r, want, 0.01);
        REQUIRE_REL(ref_film_volume(&f), q * t[k], 1e-12);
        REQUIRE_FEQ(xh - 16, 16 - xl, 1e-9);
        REQUIRE_FEQ(xh - xl, yh - yl, 1e-9);
        REQUIRE(f.min_h > -2e-3 * hmax(&f));
    }
    ref_film_free(&f);
}

static void slope(int converge)
{
    static const double dxs[] = { 1, 0.5, 0.25, 0.125 }, t[] = { 150, 300 };
    int n = converge ? 4 : 2, first = converge ? 0 : 1, nt = converge ? 2 : 1;
    double L[4][2], W[4][2];
    for (int d = first; d < first + n; d++) {
        ref_film f;
        ref_film_desc desc = slope_desc(dxs[d]);
        REQUIRE(ref_film_init(&f, &desc) == 0);
        for (int k = 0; k < nt; k++) {
            slope_extent(&f, t[k], &L[d][k], &W[d][k]);
            printf("5 degree plane: dx %5.3f m  t = %3.0f s  length %7.3f m  width %7.3f m  (%llu steps, undershoot %.1e m, h max %.3f m)\n",
                   dxs[d], t[k], L[d][k], W[d][k], (unsigned long long)f.steps, f.min_h, hmax(&f));
        }
        ref_film_free(&f);
    }
    for (int k = 0; k < nt; k++) {
        REQUIRE_REL(L[1][k], L[2][k], 0.01);
        REQUIRE_REL(W[1][k], W[2][k], 0.01);
    }
}

int main(int argc, char **argv)
{
    int converge = argc > 1 && strcmp(argv[1], "--converge") == 0;
    huppert();
    slope(converge);
    /* a description it cannot hold */
    ref_film f;
    REQUIRE(ref_film_init(&f, &(ref_film_desc){ .nx = 10, .ny = 10, .dx = 1, .beta = 1, .q = 1, .xs = 0, .ys = 5, .rs = 2 }) == -1);
    return TEST_SUMMARY();
}
