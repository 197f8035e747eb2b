/*
 * Kernel math shared by the GLSL passes and the plain-C reference (src/ref),
 * so the reference checks the pass logic, not a second copy of the formulas.
 * Scalar functions only; docs/METHOD.md §2-§5.
 */
#ifndef LF_KERNELS_H
#define LF_KERNELS_H

#ifdef VULKAN
#define LF_FN
#define LF_LOG log
#define LF_EXP exp
#define LF_SQRT sqrt
#define LF_POW pow
#define LF_MAX max
#define LF_MIN min
#define LF_ABS abs
#define LF_F(x) float(x)
#define LF_LDEXP ldexp
#define LF_LOG2 log2
#define LF_CEIL ceil
#define LF_INT(x) int(x)
#define LF_U(x) uint(x)
#else
#include <math.h>
#include <stdint.h>
#include "lf_shared.h"
#define LF_FN static inline
#define LF_LOG logf
#define LF_EXP expf
#define LF_SQRT sqrtf
#define LF_POW powf
#define LF_MAX fmaxf
#define LF_MIN fminf
#define LF_ABS fabsf
#define LF_F(x) ((float)(x))
#define LF_LDEXP ldexpf
#define LF_LOG2 log2f
#define LF_CEIL ceilf
#define LF_INT(x) ((int)(x))
#define LF_U(x) ((uint32_t)(x))
#endif

#define LF_PI 3.14159265358979
#define LF_EULER_GAMMA 0.5772156649015329

/* Bilinear sampling of a cell-centred grid of n cells of tcell along one
 * axis (point queries): the continuous index of x, clamped to [0, n - 1],
 * and the lower cell, at most n - 2, so that the weight of the upper one is
 * f - lower; at a cell centre the weight is exactly 0 or 1. */
LF_FN float lf_grid_coord(float x, float tcell, float n)
{
    return LF_MIN(LF_MAX(x / tcell - 0.5, 0.0), n - 1.0);
}

LF_FN int lf_grid_lower(float f, int n)
{
    return LF_MIN(LF_INT(f), n - 2);
}

/* Wendland C2 in 2D, support l: W = 7/(pi l^2) (1-q)^4 (1+4q). Positive
 * definite, so it resists pairing (Dehnen & Aly 2012); integrates to 1. */
LF_FN float lf_wendland(float r, float l)
{
    float q = r / l;
    if (q >= 1.0)
        return 0.0;
    float a = 1.0 - q;
    float a2 = a * a;
    return LF_F(7.0 / LF_PI) / (l * l) * a2 * a2 * (1.0 + 4.0 * q);
}

#ifndef VULKAN
/* The self-term correction of the thickness sum (docs/METHOD.md §2, after
 * Dehnen & Aly 2012): on a hexagonal lattice of unit area per particle the
 * Wendland sum at support eta is 1 + eps W(0, eta) (eps = 0.0716 at eta = 2:
 * the plain sum is 4.0 % high), so h_i = sum_j V_j W_ij - eps V_i W(0, l_i)
 * is exact there at any spacing. Host-side only: params.c sets
 * SimParams.self_eps from it. */
static inline double lf_wendland_self_eps(double eta)
{
    const double a = sqrt(2 / sqrt(3.0)); /* the lattice's spacing */
    int n = (int)ceil(eta / a) + 1;
    double sum = 0, w0 = 7 / (LF_PI * eta * eta);
    for (int v = -n; v <= n; v++)
        for (int u = -n - 1 - n / 2; u <= n + 1 + n / 2; u++) {
            double x = a * (u + 0.5 * v), y = a * v * sqrt(3.0) / 2, q = sqrt(x * x + y * y) / eta;
            if (q < 1)
                sum += w0 * (1 - q) * (1 - q) * (1 - q) * (1 - q) * (1 + 4 * q);
        }
    return (sum - 1) / w0;
}
#endif

/* dW/dr / r of the Wendland C2 kernel: finite at r = 0, used by the SPH
 * Laplacian (Brookshaw form). */
LF_FN float lf_wendland_dr_over_r(float r, float l)
{
    float q = r / l;
    if (q >= 1.0)
        return 0.0;
    float a = 1.0 - q;
    return LF_F(-140.0 / LF_PI) / (l * l * l * l) * a * a * a;
}

/* dW/dr of the 2D spiky kernel W = 10/(pi l^5) (l-r)^3: its gradient does not
 * vanish at r -> 0, which the thickness gradient needs (docs/METHOD.md §2). */
LF_FN float lf_spiky_dr(float r, float l)
{
    if (r >= l)
        return 0.0;
    float a = l - r;
    float l2 = l * l;
    return LF_F(-30.0 / LF_PI) / (l2 * l2 * l) * a * a;
}

/* Modified Bessel I0, I1 for |x| <= 3.75 (Abramowitz & Stegun 9.8.1, 9.8.3). */
LF_FN float lf_i0_small(float x)
{
    float u = x / 3.75;
    float u2 = u * u;
    return 1.0 + u2 * (3.5156229 + u2 * (3.0899424 + u2 * (1.2067492 + u2 * (0.2659732 + u2 * (0.0360768 + u2 * 0.0045813)))));
}

LF_FN float lf_i1_small(float x)
{
    float u = x / 3.75;
    float u2 = u * u;
    return x * (0.5 + u2 * (0.87890594 + u2 * (0.51498869 + u2 * (0.15084934 + u2 * (0.02658733 + u2 * (0.00301532 + u2 * 0.00032411))))));
}

/* K0 (A&S 9.8.5 for x <= 2, 9.8.6 above; |error| < 1e-7 relative-ish). */
LF_FN float lf_k0(float x)
{
    if (x <= 2.0) {
        float t = x * 0.5;
        float t2 = t * t;
        return -LF_LOG(t) * lf_i0_small(x) - 0.57721566 +
               t2 * (0.42278420 + t2 * (0.23069756 + t2 * (0.03488590 + t2 * (0.00262698 + t2 * (0.00010750 + t2 * 0.00000740)))));
    }
    float y = 2.0 / x;
    float p = 1.25331414 + y * (-0.07832358 + y * (0.02189568 + y * (-0.01062446 + y * (0.00587872 + y * (-0.00251540 + y * 0.00053208)))));
    return p * LF_EXP(-x) / LF_SQRT(x);
}

/* K1 (A&S 9.8.7 for x <= 2, 9.8.8 above). */
LF_FN float lf_k1(float x)
{
    if (x <= 2.0) {
        float t = x * 0.5;
        float t2 = t * t;
        float xk1 = x * LF_LOG(t) * lf_i1_small(x) + 1.0 +
                    t2 * (0.15443144 + t2 * (-0.67278579 + t2 * (-0.18156897 + t2 * (-0.01919402 + t2 * (-0.00110404 + t2 * (-0.00004686))))));
        return xk1 / x;
    }
    float y = 2.0 / x;
    float p = 1.25331414 + y * (0.23498619 + y * (-0.03655620 + y * (0.01504268 + y * (-0.00780353 + y * (0.00325614 + y * (-0.00068245))))));
    return p * LF_EXP(-x) / LF_SQRT(x);
}

/* The slides' "W_new": the two-term small-argument series of K0. Accurate for
 * x <~ 1 only and negative beyond x ~ 1.72, where it is clamped to 0. */
LF_FN float lf_k0_series(float x)
{
    float a = -LF_LOG(x * 0.5) - LF_F(LF_EULER_GAMMA);
    return LF_MAX(a + 0.25 * x * x * (a + 1.0), 0.0);
}

/* Mean of K0(k r) over a disc of radius a, X = k a: 2 (1 - X K1(X)) / X^2.
 * Below X = 0.5 the difference cancels in float, so use its series
 * -L + 1/2 + (X^2/8)(5/4 - L), L = ln(X/2) + gamma. This replaces the
 * prototype's r >= 1e-3 clamp of the singular self term (docs/METHOD.md §3). */
LF_FN float lf_k0_disc_mean(float X)
{
    if (X < 0.5) {
        float L = LF_LOG(X * 0.5) + LF_F(LF_EULER_GAMMA);
        return -L + 0.5 + 0.125 * X * X * (1.25 - L);
    }
    return 2.0 * (1.0 - X * lf_k1(X)) / (X * X);
}

/* Disc mean of the series kernel: the same second-order series, exactly (it is
 * the integral of lf_k0_series), clamped where the series goes negative. */
LF_FN float lf_k0_series_disc_mean(float X)
{
    float L = LF_LOG(X * 0.5) + LF_F(LF_EULER_GAMMA);
    return LF_MAX(-L + 0.5 + 0.125 * X * X * (1.25 - L), 1e-6);
}

/* One viscosity law mu(T), clamped above (docs/METHOD.md §4). */
LF_FN float lf_viscosity(lf_uint model, float mu0, float b, float t0, float va, float vb, float vc,
                         float mu_max, float T)
{
    float mu = mu0;
    if (model == LF_VISC_EXPONENTIAL)
        mu = mu0 * LF_EXP(LF_MIN(b * (t0 - T), 80.0));
    else if (model == LF_VISC_VFT)
        mu = (T > vc + 1.0) ? LF_POW(10.0, LF_MIN(va + vb / (T - vc), 30.0)) : mu_max;
    return LF_MIN(mu, mu_max);
}

/* 1 - (1 + x)^(-1/3) and 1 - exp(-y) without cancellation for small
 * arguments (GLSL has no log1p / expm1). */
LF_FN float lf_one_minus_cbrt_inv(float x)
{
    if (x < 1e-3)
        return x * (LF_F(1.0 / 3.0) - x * (LF_F(2.0 / 9.0) - x * LF_F(14.0 / 81.0)));
    return 1.0 - 1.0 / LF_POW(1.0 + x, LF_F(1.0 / 3.0));
}

LF_FN float lf_one_minus_exp_neg(float y)
{
    if (y < 1e-3)
        return y * (1.0 - y * (0.5 - y * LF_F(1.0 / 6.0)));
    return 1.0 - LF_EXP(-y);
}

/* The lubrication flow of a column of thickness h and viscosity mu
 * (docs/METHOD.md §3), in float arithmetic in GLSL and C alike (the constants
 * through LF_F, so C does not widen to double): the shaders and the
 * reference evaluate each in the same order, and their results stay the same
 * to the bit. Three quantities, each its own product, not one derived from
 * another (that would round differently):
 *   mobility      rho g h^2 / (3 mu), the local model's u = -m grad S;
 *   diffusivity   rho g h^3 / (3 mu), the explicit step bound l^2 / D;
 *   Green's source factor beta h^3 rho g / (3 mu), b = it times grad S. */
LF_FN float lf_mobility(float rho, float g, float h, float mu)
{
    return rho * g * h * h / (LF_F(3.0) * mu);
}

LF_FN float lf_diffusivity(float rho, float g, float h, float mu)
{
    return rho * g * h * h * h / (LF_F(3.0) * mu);
}

/* beta h^3 rho g, the Green's source factor's numerator: gradient.comp
 * multiplies it into grad S before it divides by 3 mu, and the reference
 * and the implicit solve divide first (lf_green_source); two orders, kept
 * each as it was. */
LF_FN float lf_green_source_num(float beta, float h, float rho, float g)
{
    return beta * h * h * h * rho * g;
}

LF_FN float lf_green_source(float beta, float h, float rho, float g, float mu)
{
    return lf_green_source_num(beta, h, rho, g) / (LF_F(3.0) * mu);
}

/* numerics.well_balanced (gradient.comp, docs/METHOD.md §2): at a particle
 * where the thickness gradient's plain sum stands (det L_i < LF_GRAD_DET_MIN),
 * the share s of the bed's gradient that takes the same normalisation L_i,
 * grad B <- (s L_i + (1 - s) I) grad B. rise: the bed's rise over one kernel
 * radius l_i towards the kernel's empty side; h: the particle's thickness.
 * s = t w: t = det L_i / LF_GRAD_DET_MIN (a lone particle, L_i = 0, slides on
 * the full slope), w = 2 rise / h - 1 clamped to [0, 1], whole where the bed
 * a kernel radius out stands above the lava's surface (a shore: a bank the
 * lava rests against), none where it rises less than half the thickness (a
 * flowing edge: a front, a flank, lava running down or across the slope). */
LF_FN float lf_shore_share(float det, float rise, float h)
{
    float w = LF_MIN(LF_MAX(LF_F(2.0) * rise / h - LF_F(1.0), LF_F(0.0)), LF_F(1.0));
    return w * LF_MAX(det, LF_F(0.0)) / LF_F(LF_GRAD_DET_MIN);
}

/* The Bingham plug-flow factor 1 - 3/2 xi + 1/2 xi^3 of a column of
 * thickness h under the surface slope |grad S| = gnorm, xi = tau_y / tau_b
 * with the basal stress tau_b = rho g h |grad S|: 0 (at rest) for xi >= 1,
 * 1 without a yield strength (docs/METHOD.md §3). The caller gives the norm
 * (GLSL's length, C's hypotf round differently). */
LF_FN float lf_yield_factor(float yield, float rho, float g, float h, float gnorm)
{
    if (yield <= LF_F(0.0))
        return LF_F(1.0);
    float tb = rho * g * h * gnorm;
    float xi = tb > LF_F(0.0) ? yield / tb : LF_F(1.0);
    return xi >= LF_F(1.0) ? LF_F(0.0) : LF_F(1.0) - LF_F(1.5) * xi + LF_F(0.5) * xi * xi * xi;
}

/* The Bingham flux's tangent factor d(s f(s)) / ds = 1 - xi^3 along the
 * slope s = |grad S| (f the plug-flow factor above, xi = tau_y / tau_b): the
 * factor of the mobility that a step linearised in the gradient's change
 * takes. It is 0 where the column is held (xi >= 1) and 1 without a yield
 * strength, and it exceeds f (3 (1 - xi) against 3/2 (1 - xi)^2 near the
 * yield): the secant f would let a long step carry the flow on past the
 * yield slope (docs/METHOD.md §4). */
LF_FN float lf_yield_tangent(float yield, float rho, float g, float h, float gnorm)
{
    if (yield <= LF_F(0.0))
        return LF_F(1.0);
    float tb = rho * g * h * gnorm;
    float xi = tb > LF_F(0.0) ? yield / tb : LF_F(1.0);
    return xi >= LF_F(1.0) ? LF_F(0.0) : LF_F(1.0) - xi * xi * xi;
}

/* The temperature change over one step of the lumped heat balance of a lava
 * column of thickness h (docs/METHOD.md §5):
 *   rho c_p h dT/dt = -eps sigma (T^4 - Ta^4) - lam (T - Ta) - kg (T - Tg) / h + q
 * with q the lateral conduction (W/m^2), held over the step. Split in two
 * exact solves: the T^4 loss, T (1 + 3 k T^3 dt)^(-1/3) with
 * k = eps sigma / (rho c_p h); then the linear terms and the sources
 * eps sigma Ta^4 + q, an exponential relaxation. No step size makes it
 * unstable, thin margins included (h -> 0 relaxes straight to the ground and
 * air temperature), and the result is clamped so that T + dT stays in
 * [lo, hi] (the neighbourhood's range and the ambient temperatures): it never
 * overshoots. Exact for radiation alone into 0 K, the closed form of
 * docs/METHOD.md §5. Returned as a change, computed without cancellation, because
 * a step's change is often below a float ulp of T: the caller accumulates it
 * in a compensated sum. */
LF_FN float lf_heat_step(float T, float h, float dt, float rho_cp, float eps_sigma, float lam,
                         float kg, float Ta, float Tg, float q, float lo, float hi)
{
    float hh = LF_MAX(h, 1e-6);
    float hc = rho_cp * hh;
    float d1 = -T * lf_one_minus_cbrt_inv(3.0 * (eps_sigma / hc) * T * T * T * dt);
    float a = lam + kg / hh;
    float Ta2 = Ta * Ta;
    float src = eps_sigma * Ta2 * Ta2 + lam * Ta + (kg / hh) * Tg + q;
    float d2 = dt * src / hc;
    if (a > 0.0)
        d2 = (src / a - (T + d1)) * lf_one_minus_exp_neg(a * dt / hc);
    return LF_MIN(LF_MAX(d1 + d2, lo - T), hi - T);
}

/* The crust ([thermal] crust = on, docs/METHOD.md §5). A column of well-mixed
 * core at T loses heat through two conductive boundary layers that grow from
 * its emission as in a half-space suddenly cooled (Carslaw & Jaeger 1959
 * §2.4; Turcotte & Schubert 2002 §4.15): the flux k dT / sqrt(pi kappa tau)
 * is that of a layer of thickness delta = sqrt(pi kappa tau). Over a step
 * from age tau0 to tau1 the layer whose conductance k / delta is the step's
 * mean of that flux is sqrt(pi kappa) (sqrt(tau0) + sqrt(tau1)) / 2. */
LF_FN float lf_crust_delta(float kappa, float tau0, float tau1)
{
    return LF_SQRT(LF_F(LF_PI) * kappa) * 0.5 * (LF_SQRT(LF_MAX(tau0, 0.0)) + LF_SQRT(LF_MAX(tau1, 0.0)));
}

/* The crust's surface temperature s: the root of the surface balance
 *   eps sigma (s^4 - Ta^4) + lam (s - Ta) = G (T - s),
 * G = k / delta the crust's conductance. The left side minus the right is
 * increasing and convex in s, so Newton from s = T (where it is >= 0 for
 * T >= Ta) falls monotonically onto the root; a fixed count keeps the GPU
 * and the reference on the same arithmetic. */
LF_FN float lf_crust_surface(float T, float G, float eps_sigma, float lam, float Ta)
{
    float s = T, Ta2 = Ta * Ta, Ta4 = Ta2 * Ta2;
    for (int k = 0; k < 16; k++) {
        float s2 = s * s;
        float f = eps_sigma * (s2 * s2 - Ta4) + lam * (s - Ta) - G * (T - s);
        s -= f / (4.0 * eps_sigma * s2 * s + lam + G);
    }
    return s;
}

/* The conductances (W m^-2 K^-1) of the crust model for a column of
 * thickness h between ages tau0 and tau1: U, from the core at T to the air
 * at Ta through the upper crust and its surface (1/U = 1/G + 1/h_r, h_r
 * the surface's radiative and convective conductance at s; exact:
 * U (T - Ta) = G (T - s)), and Gb, from the core to the ground at Tg
 * through the basal layer in series with the ground's own, the contact of
 * two half-spaces (the ground taken with the lava's rho c_p and its own
 * conductivity kg). Each layer in the lava is at most h / 2: where the two
 * meet, the column conducts across its whole thickness. */
LF_FN float lf_crust_top(float T, float h, float tau0, float tau1, float rho_cp, float eps_sigma, float lam,
                         float kl, float Ta)
{
    float d = LF_MAX(LF_MIN(lf_crust_delta(kl / rho_cp, tau0, tau1), 0.5 * h), 1e-6);
    float G = kl / d;
    float s = lf_crust_surface(T, G, eps_sigma, lam, Ta);
    float hr = eps_sigma * (s * s + Ta * Ta) * (s + Ta) + lam;
    return G + hr > 0.0 ? G * hr / (G + hr) : 0.0;
}

LF_FN float lf_crust_base(float h, float tau0, float tau1, float rho_cp, float kl, float kg)
{
    if (!(kl > 0.0 && kg > 0.0))
        return 0.0;
    float db = LF_MAX(LF_MIN(lf_crust_delta(kl / rho_cp, tau0, tau1), 0.5 * h), 1e-6);
    float dg = lf_crust_delta(kg / rho_cp, tau0, tau1);
    return 1.0 / (db / kl + dg / kg);
}

/* The temperature change over one step of the core of a column of
 * thickness h with a crust (docs/METHOD.md §5):
 *   rho c_p h dT/dt = -U (T - Ta) - Gb (T - Tg) + q
 * with U and Gb (lf_crust_top, lf_crust_base) at the step's start T and
 * ages tau0..tau1, held over the step: an exact exponential relaxation,
 * stable at any step and clamped to [lo, hi] as lf_heat_step. The column's
 * whole thickness holds the heat (the crust's own share is neglected, as
 * FLOWGO does). */
LF_FN float lf_crust_step(float T, float h, float dt, float tau0, float tau1, float rho_cp, float eps_sigma,
                          float lam, float kl, float kg, float Ta, float Tg, float q, float lo, float hi)
{
    float hh = LF_MAX(h, 1e-6);
    float hc = rho_cp * hh;
    float U = lf_crust_top(T, hh, tau0, tau1, rho_cp, eps_sigma, lam, kl, Ta);
    float Gb = lf_crust_base(hh, tau0, tau1, rho_cp, kl, kg);
    float a = U + Gb;
    float src = U * Ta + Gb * Tg + q;
    float d = dt * src / hc;
    if (a > 0.0)
        d = (src / a - T) * lf_one_minus_exp_neg(a * dt / hc);
    return LF_MIN(LF_MAX(d, lo - T), hi - T);
}

/* Radius of a solidified particle's deposit footprint on a grid of cell tc:
 * its kernel radius, but never so small that it misses every texel centre. */
LF_FN float lf_deposit_radius(float l, float tc)
{
    return LF_MAX(l, 1.5 * tc);
}

/* The kernel-radius histogram that sizes the neighbour grid's levels
 * (step_begin): bin b holds l <= lf_lhist_edge(b), edges a quarter octave
 * apart from l_min; the last bin takes the rest. */
LF_FN float lf_lhist_edge(lf_uint b, float l_min)
{
    /* l_min 2^((b + 1) / 4), exact in GLSL and C alike: one rounded product
     * and a power-of-two scale */
    lf_uint q = b + 1u, f = q % 4u;
    float frac = f == 0u ? LF_F(1.0) : (f == 1u ? LF_F(1.18920712) : (f == 2u ? LF_F(1.41421356) : LF_F(1.68179283)));
    return LF_LDEXP(l_min * frac, LF_INT(q / 4u));
}

LF_FN lf_uint lf_lhist_bin(float l, float l_min)
{
    int b = LF_INT(LF_CEIL(LF_F(4.0) * LF_LOG2(LF_MAX(l, l_min) / l_min))) - 1;
    return LF_U(b < 0 ? 0 : (b > LF_LHIST_BINS - 1 ? LF_LHIST_BINS - 1 : b));
}

/* The implicit solve's |b| floor (lf_shared.h, LF_IMP_U_FLOOR), for n
 * particles at step dt; 1 without a step. */
LF_FN float lf_imp_bnorm_floor(lf_uint n, float l_ref, float dt)
{
    return dt > LF_F(0.0) ? LF_SQRT(LF_F(n)) * LF_F(LF_IMP_U_FLOOR) * l_ref / dt : LF_F(1.0);
}

#endif
