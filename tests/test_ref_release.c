/* The 1D lubrication reference of a release (tests/cases.h, case_release)
 * on its own (CPU only), on the bench's peer case (1e4 m^3 from a column
 * 20 m in radius, mu = 1e4 Pa s, rho = 2700 kg/m^3):
 * - volume is conserved to rounding at every time;
 * - the front (the radius above 1 cm, as the bench reads it) converges with
 *   the grid at 1000 s: halving dr from 0.05 to 0.025 m moves it at most 0.6
 *   times as far as halving it from 0.1 to 0.05 m did, and by under 0.1 %;
 * - and with the step: halving rel_dt moves it by under 0.02 %, less each
 *   halving;
 * - late (r_N / r0 of 4 to 6), the release is Huppert's (1982) similarity
 *   solution, r_N = (1024 / (81 pi^3))^(1/8) (beta' V^3 t)^(1/8): the radius
 *   above 10 % of its thickness scale within 0.02 %, above 1 cm within
 *   0.05 % at 1e5 s. */
#include <math.h>
#include <stdio.h>
#include "testutil.h"
#include "cases.h"

static const double V = 1e4, r0 = 20, rmax = 90;

static double betap(void) { return case_betap(2700, 1e4); }

/* The radius above h at time t, grid dr, step factor eps; the volume checked. */
static double front(double dr, double eps, double t, double h)
{
    case_release R;
    REQUIRE(case_release_init(&R, betap(), V, r0, rmax, dr, eps) == 0);
    REQUIRE(case_release_advance(&R, t) == 0);
    REQUIRE_REL(case_release_volume(&R), V, 1e-12);
    double r = case_release_radius_above(&R, h);
    case_release_free(&R);
    return r;
}

static void grid_convergence(void)
{
    double r[3], dr[3] = { 0.1, 0.05, 0.025 };
    for (int k = 0; k < 3; k++)
        r[k] = front(dr[k], 1e-3, 1000, 0.01);
    double d1 = r[0] - r[1], d2 = r[1] - r[2];
    printf("grid: radius above 1 cm at 1000 s %.4f, %.4f, %.4f m at dr = 0.1, 0.05, 0.025 m; differences %+.3f %%, %+.3f %%\n", r[0], r[1],
           r[2], 100 * d1 / r[2], 100 * d2 / r[2]);
    REQUIRE(fabs(d2) <= 0.6 * fabs(d1));
    REQUIRE(fabs(d2) < 1e-3 * r[2]);
}

static void step_convergence(void)
{
    double r[3], eps[3] = { 2e-3, 1e-3, 5e-4 };
    for (int k = 0; k < 3; k++)
        r[k] = front(0.05, eps[k], 1000, 0.01);
    double d1 = r[0] - r[1], d2 = r[1] - r[2];
    printf("step: radius above 1 cm at 1000 s %.4f, %.4f, %.4f m at rel_dt = 2e-3, 1e-3, 5e-4; differences %+.4f %%, %+.4f %%\n", r[0],
           r[1], r[2], 100 * d1 / r[2], 100 * d2 / r[2]);
    REQUIRE(fabs(d1) < 2e-4 * r[2]);
    REQUIRE(fabs(d2) < fabs(d1));
}

static void late_time(void)
{
    const double c = pow(1024 / (81 * M_PI * M_PI * M_PI), 0.125), bp = betap();
    static const double t[] = { 1e3, 1e4, 1e5 };
    case_release R;
    REQUIRE(case_release_init(&R, bp, V, r0, 200, 0.05, 2e-3) == 0);
    for (int k = 0; k < 3; k++) {
        REQUIRE(case_release_advance(&R, t[k]) == 0);
        REQUIRE_REL(case_release_volume(&R), V, 1e-12);
        double rN = c * pow(bp * V * V * V * t[k], 0.125), H = case_huppert_volume_scale(rN, bp, t[k]);
        double e10 = case_release_radius_above(&R, 0.1 * H) / (rN * sqrt(1 - 1e-3)) - 1;
        double want1 = rN * sqrt(1 - pow(0.01 / H, 3)), e1 = case_release_radius_above(&R, 0.01) / want1 - 1;
        printf("late: t = %6.0f s  r_N = %7.3f m (%.1f r0)  radius above 0.1 H %+.4f %%, above 1 cm %+.4f %% against the similarity solution\n",
               t[k], rN, rN / r0, 100 * e10, 100 * e1);
        REQUIRE(fabs(e10) < 2e-4);
        if (k == 2)
            REQUIRE(fabs(e1) < 5e-4);
    }
    case_release_free(&R);
}

int main(void)
{
    grid_convergence();
    step_convergence();
    late_time();
    return TEST_SUMMARY();
}
