/* Kernel math against independent expectations: K0/K1 against numerical
 * quadrature of their integral representations, kernel normalisation by
 * 2D quadrature, the disc mean of K0 by quadrature, viscosity reference
 * reference values, the lubrication mobility and the Bingham factor against
 * the film's own velocity profile, the thickness's self-term correction on
 * two lattices (docs/METHOD.md §2-§5). */
#include <math.h>
#include <stdio.h>
#include "lf_shared.h"
#include "lf_kernels.h"
#include "testutil.h"
#include "cases.h"

/* K_nu(x) = int_0^inf exp(-x cosh t) cosh(nu t) dt, trapezoid on [0, 20]. */
static double bessel_k_quad(int nu, double x)
{
    double s = 0, h = 2e-4;
    for (double t = 0; t < 20; t += h) {
        double f0 = exp(-x * cosh(t)) * cosh(nu * t), f1 = exp(-x * cosh(t + h)) * cosh(nu * (t + h));
        s += 0.5 * h * (f0 + f1);
    }
    return s;
}

static double radial_integral(float (*w)(float, float), float l)
{
    double s = 0;
    int n = 20000;
    for (int i = 0; i < n; i++) {
        double r = (i + 0.5) * l / n;
        s += w((float)r, l) * 2 * M_PI * r * (l / n);
    }
    return s;
}

static float spiky(float r, float l) { return r < l ? (float)(10.0 / M_PI) / powf(l, 5) * powf(l - r, 3) : 0; }

int main(void)
{
    const double xs[] = { 0.05, 0.2, 0.5, 1.0, 1.5, 1.99, 2.01, 3.0, 5.0, 10.0 };
    for (unsigned i = 0; i < sizeof xs / sizeof xs[0]; i++) {
        REQUIRE_REL(lf_k0((float)xs[i]), bessel_k_quad(0, xs[i]), 2e-5);
        REQUIRE_REL(lf_k1((float)xs[i]), bessel_k_quad(1, xs[i]), 2e-5);
    }
    /* docs/METHOD.md §3: the series reads 0.395 at x = 1 (K0 = 0.421), 0.110 at 1.5 (K0 = 0.214) */
    REQUIRE_FEQ(lf_k0_series(1.0f), 0.395, 1e-3);
    REQUIRE_FEQ(lf_k0(1.0f), 0.421, 1e-3);
    REQUIRE_FEQ(lf_k0_series(1.5f), 0.110, 1e-3);
    REQUIRE_FEQ(lf_k0(1.5f), 0.214, 1e-3);
    REQUIRE(lf_k0_series(1.8f) == 0.0f); /* clamped where the series goes negative */

    /* 2D kernels integrate to 1 */
    REQUIRE_FEQ(radial_integral(lf_wendland, 2.0f), 1.0, 1e-4);
    REQUIRE_FEQ(radial_integral(spiky, 1.5f), 1.0, 1e-4);
    /* spiky derivative matches a finite difference */
    for (float r = 0.1f; r < 1.4f; r += 0.3f)
        REQUIRE_REL(lf_spiky_dr(r, 1.5f), (spiky(r + 1e-3f, 1.5f) - spiky(r - 1e-3f, 1.5f)) / 2e-3, 2e-3);
    for (float r = 0.1f; r < 1.9f; r += 0.3f)
        REQUIRE_REL(lf_wendland_dr_over_r(r, 2.0f) * r, (lf_wendland(r + 1e-3f, 2.0f) - lf_wendland(r - 1e-3f, 2.0f)) / 2e-3, 3e-3);

    /* the thickness's self-term correction (docs/METHOD.md §2): with it the
     * Wendland sum of a uniform layer of unit area per particle is 1 on the
     * hexagonal lattice it is taken from (summed here row by row, in float,
     * as the passes do) and within 0.3 % on a square lattice, which the
     * plain sum misses by 0.5-4 % */
    const float etas[] = { 2.0f, 2.5f, 3.0f };
    for (unsigned e = 0; e < sizeof etas / sizeof etas[0]; e++) {
        float eta = etas[e];
        double own = lf_wendland_self_eps(eta) * lf_wendland(0, eta), hex = 0, sq = 0, a = sqrt(2 / sqrt(3.0));
        for (int k = -8; k <= 8; k++)
            for (int j = -12; j <= 12; j++) {
                hex += lf_wendland((float)hypot(a * (j + 0.5 * k), a * k * sqrt(3.0) / 2), eta);
                sq += lf_wendland((float)hypot(j, k), eta);
            }
        printf("eta %.1f: eps %.4f; hexagonal sum %.4f -> %.5f, square %.4f -> %.5f\n", eta, lf_wendland_self_eps(eta), hex, hex - own, sq,
               sq - own);
        REQUIRE_FEQ(hex - own, 1.0, 1e-5);
        REQUIRE_FEQ(sq - own, 1.0, 3e-3);
        REQUIRE(fabs(sq - own - 1) < fabs(sq - 1) / 4);
        REQUIRE(sq - 1 > 4e-3); /* the plain sum's bias, which the correction removes */
    }

    /* disc mean of K0 over radius a (X = k a), by quadrature of K0 itself */
    const double Xs[] = { 0.01, 0.1, 0.3, 0.49, 0.51, 1.0, 2.0, 5.0 };
    for (unsigned i = 0; i < sizeof Xs / sizeof Xs[0]; i++) {
        double X = Xs[i], s = 0;
        int n = 400;
        for (int k = 0; k < n; k++) { /* midpoint rule; K0's log singularity is integrable */
            double x = (k + 0.5) * X / n;
            s += bessel_k_quad(0, x) * x * (X / n);
        }
        double mean = 2 * s / (X * X);
        REQUIRE_REL(lf_k0_disc_mean((float)X), mean, 2e-3);
        if (X <= 1.0)
            REQUIRE_REL(lf_k0_series_disc_mean((float)X), mean, X < 0.5 ? 1e-3 : 0.05);
    }

    /* viscosity laws at their reference points (docs/METHOD.md §4) */
    REQUIRE_REL(lf_viscosity(LF_VISC_VFT, 0, 0, 0, -4.7f, 5429.7f, 595.5f, 1e12f, 1200.0f), 19148.47, 1e-4);
    REQUIRE_REL(lf_viscosity(LF_VISC_EXPONENTIAL, 100.0f, 0.04f, 1273.15f, 0, 0, 0, 1e12f, 1200.0f), 1865.29, 1e-4);
    REQUIRE(lf_viscosity(LF_VISC_CONSTANT, 1000.0f, 0, 0, 0, 0, 0, 1e9f, 500.0f) == 1000.0f);
    REQUIRE(lf_viscosity(LF_VISC_EXPONENTIAL, 100.0f, 0.04f, 1400.0f, 0, 0, 0, 1e6f, 300.0f) == 1e6f);

    /* heat integrator: radiation alone into 0 K against theta0 (1 + 3 k theta0^3 t)^(-1/3),
     * with steps from 0.01 s (a change of about 1.3e-3 K a step, some 11 float
     * ulps of T = 1400 K) to 100 s. T is summed in double here, so this checks
     * the increment lf_heat_step returns, not its float accumulation (heat.comp
     * keeps the low part in T_lo; check_passes compares that to ref.c). */
    const double rho_cp = 2700.0 * 1150.0, es = 0.95 * 5.670374419e-8;
    const double dts[] = { 0.01, 1.0, 10.0, 100.0 };
    for (unsigned i = 0; i < sizeof dts / sizeof dts[0]; i++) {
        double h = 0.5, T0 = 1400, T = T0, t_end = dts[i] < 1 ? 100 : 20000, k = es / (rho_cp * h);
        for (double t = 0; t < t_end - 1e-9; t += dts[i])
            T += lf_heat_step((float)T, (float)h, (float)dts[i], (float)rho_cp, (float)es, 0, 0, 0, 0, 0, 0, 1e4f);
        REQUIRE_REL(T, case_slab_temperature(T0, k, t_end), 2e-5);
    }
    /* the linear terms alone relax exponentially to the air / ground mix */
    {
        double h = 2, T0 = 1400, T = T0, lam = 50, kg = 2, Tinf = (lam * 300 + kg / h * 280) / (lam + kg / h);
        for (int n = 0; n < 100; n++)
            T += lf_heat_step((float)T, (float)h, 50.0f, (float)rho_cp, 0, (float)lam, (float)kg, 300, 280, 0, 0, 1e4f);
        REQUIRE_REL(T - Tinf, (T0 - Tinf) * exp(-(lam + kg / h) * 5000 / (rho_cp * h)), 1e-4);
    }
    /* thin margins and huge steps stay bounded: never below ambient, never above the start */
    {
        float T = 1400, lo = 1e9f, hi = 0;
        for (int n = 0; n < 1000; n++) {
            T += lf_heat_step(T, 1e-5f, 1000.0f, (float)rho_cp, (float)es, 20, 2, 300, 300, 0, 300, 1400);
            lo = fminf(lo, T), hi = fmaxf(hi, T);
        }
        REQUIRE(lo >= 300.0f && hi <= 1400.0f && isfinite(T));
        REQUIRE_FEQ(T, 300, 0.01);
        /* lava colder than the air warms towards it, without overshoot */
        float Tc = 250;
        for (int n = 0; n < 100; n++)
            Tc += lf_heat_step(Tc, 0.1f, 1000.0f, (float)rho_cp, (float)es, 20, 2, 300, 300, 0, 250, 300);
        REQUIRE(Tc <= 300.0f && Tc > 299.0f);
    }

    /* the lubrication flow: a Newtonian film's flux q = -(rho g h^3 / 3 mu)
     * grad S from its parabolic profile u(z) = (rho g |grad S| / mu)(h z - z^2 / 2),
     * integrated here by the midpoint rule: the mobility is q / h, the
     * diffusivity q / |grad S|, the Green's source factor beta times the
     * diffusivity. Then each in float as the shaders write it, to the bit:
     * the order of the products is part of the contract (lf_kernels.h). */
    {
        const float rho = 2700, g = 9.81f, beta = 0.3f, hs[] = { 0.01f, 0.5f, 3, 40 }, mus[] = { 1, 1e3f, 1e7f };
        for (unsigned a = 0; a < sizeof hs / sizeof hs[0]; a++)
            for (unsigned b = 0; b < sizeof mus / sizeof mus[0]; b++) {
                double h = hs[a], mu = mus[b], q = 0;
                int nz = 4000;
                for (int k = 0; k < nz; k++) {
                    double z = (k + 0.5) * h / nz;
                    q += rho * g / mu * (h * z - 0.5 * z * z) * (h / nz);
                }
                REQUIRE_REL(lf_mobility(rho, g, hs[a], mus[b]), q / h, 1e-6);
                REQUIRE_REL(lf_diffusivity(rho, g, hs[a], mus[b]), q, 1e-6);
                REQUIRE_REL(lf_green_source(beta, hs[a], rho, g, mus[b]), beta * q, 1e-6);
                float h3 = hs[a], mu3 = 3 * mus[b];
                REQUIRE(lf_mobility(rho, g, h3, mus[b]) == rho * g * h3 * h3 / mu3);
                REQUIRE(lf_diffusivity(rho, g, h3, mus[b]) == rho * g * h3 * h3 * h3 / mu3);
                REQUIRE(lf_green_source_num(beta, h3, rho, g) == beta * h3 * h3 * h3 * rho * g);
                REQUIRE(lf_green_source(beta, h3, rho, g, mus[b]) == beta * h3 * h3 * h3 * rho * g / mu3);
            }
    }
    /* the Bingham factor against the flux of the Bingham film itself: below
     * the plug, z < Y = h (1 - xi), u = (tau_b / (mu h)) (Y z - z^2 / 2); the
     * plug moves at u(Y); the factor is that flux over the Newtonian one */
    {
        const float rho = 2500, g = 9.81f, h = 2, mu = 1e4f, slope = 0.05f, tb = rho * g * h * slope;
        const double xis[] = { 0.0, 1e-3, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99 };
        for (unsigned a = 0; a < sizeof xis / sizeof xis[0]; a++) {
            double xi = xis[a], Y = h * (1 - xi), q = 0;
            int nz = 20000;
            for (int k = 0; k < nz; k++) {
                double z = (k + 0.5) * h / nz, zz = fmin(z, Y);
                q += tb / (mu * h) * (Y * zz - 0.5 * zz * zz) * ((double)h / nz);
            }
            double qn = tb / (mu * h) * h * h * h / 3;
            float yield = (float)(xi * tb);
            REQUIRE_REL(lf_yield_factor(yield, rho, g, h, slope), q / qn, xi < 0.95 ? 1e-5 : 1e-3);
        }
        REQUIRE(lf_yield_factor(0, rho, g, h, slope) == 1.0f);      /* Newtonian */
        REQUIRE(lf_yield_factor(-1, rho, g, h, 0) == 1.0f);         /* no yield strength, even at rest */
        REQUIRE(lf_yield_factor(tb, rho, g, h, slope) == 0.0f);     /* xi = 1: at rest */
        REQUIRE(lf_yield_factor(2 * tb, rho, g, h, slope) == 0.0f); /* held */
        REQUIRE(lf_yield_factor(1, rho, g, h, 0) == 0.0f);          /* flat: no stress, at rest */
        float xi = 0.25f;
        REQUIRE(lf_yield_factor(xi * tb, rho, g, h, slope) == 1 - 1.5f * ((xi * tb) / tb) +
                                                                   0.5f * ((xi * tb) / tb) * ((xi * tb) / tb) * ((xi * tb) / tb));
        /* the tangent factor against the slope derivative of the flux s f(s)
         * at a fixed yield strength, by central differences in double */
        for (unsigned a = 0; a < sizeof xis / sizeof xis[0]; a++) {
            double y = xis[a] * tb, ds = 1e-4 * slope;
            double fp = 1 - 1.5 * y / (rho * g * h * (slope + ds)) + 0.5 * pow(y / (rho * g * h * (slope + ds)), 3);
            double fm = 1 - 1.5 * y / (rho * g * h * (slope - ds)) + 0.5 * pow(y / (rho * g * h * (slope - ds)), 3);
            double d = ((slope + ds) * fp - (slope - ds) * fm) / (2 * ds);
            REQUIRE_FEQ(lf_yield_tangent((float)y, rho, g, h, slope), d, 1e-4);
            REQUIRE(lf_yield_tangent((float)y, rho, g, h, slope) >= lf_yield_factor((float)y, rho, g, h, slope));
        }
        REQUIRE(lf_yield_tangent(0, rho, g, h, slope) == 1.0f);      /* Newtonian */
        REQUIRE(lf_yield_tangent(tb, rho, g, h, slope) == 0.0f);     /* at the yield */
        REQUIRE(lf_yield_tangent(2 * tb, rho, g, h, slope) == 0.0f); /* held */
        REQUIRE(lf_yield_tangent(1, rho, g, h, 0) == 0.0f);          /* flat */
    }
    return TEST_SUMMARY();
}
