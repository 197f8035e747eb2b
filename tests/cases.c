/* The closed forms and case scenes of tests/cases.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cases.h"
#include "ref_film.h"

double case_betap(double rho, double mu) { return rho * 9.81 / (3 * mu); }

double case_huppert_flux_front(double eta, double betap, double Q, double t)
{
    return eta * pow(betap * Q * Q * Q, 0.125) * sqrt(t);
}

double case_huppert_flux_scale(double rN, double betap, double t) { return cbrt(rN * rN / (betap * t)); }

double case_huppert_volume_front(double betap, double V, double t) { return 0.894 * pow(betap * V * V * V * t, 0.125); }

double case_huppert_volume_scale(double rN, double betap, double t) { return cbrt(3 * rN * rN / (16 * betap * t)); }

double case_huppert_volume_profile(double xi) { return xi >= 1 ? 0 : cbrt(1 - xi * xi); }

/* The constant-flux similarity profile: h = H(t) F(xi), xi = r / r_N,
 * r_N = eta_N (beta' Q^3)^(1/8) t^(1/2), H = (r_N^2 / (beta' t))^(1/3), with
 * (xi F^3 F')' + (xi^2 / 2) F' = 0, F(1) = 0 and the front condition
 * F^2 F' = -1/2 there; eta_N follows from the source flux,
 * 2 pi beta' H^4 (-xi F^3 F')(0) = Q. Integrated inward from the front in
 * w = (1 - xi)^(1/3), where F and G = xi F^3 F' are smooth (RK4). */
#define FLUX_N 4000
static double flux_xi_tab[FLUX_N + 1], flux_F_tab[FLUX_N + 1], flux_eta;

static void flux_rhs(double w, const double y[2], double d[2])
{
    double xi = 1 - w * w * w, F = y[0], G = y[1], F3 = F * F * F;
    d[0] = -3 * w * w * G / (xi * F3);      /* dF/dw = dF/dxi dxi/dw */
    d[1] = -3 * w * w * (-xi * G / (2 * F3)); /* dG/dxi = -(xi^2/2) F' = -xi G / (2 F^3) */
}

static void flux_similarity(void)
{
    if (flux_eta > 0)
        return;
    double w0 = 1e-3, w1 = cbrt(1 - 1e-5), hw = (w1 - w0) / FLUX_N;
    double xi0 = 1 - w0 * w0 * w0, F0 = cbrt(1.5 * (1 - xi0));
    double y[2] = { F0, -xi0 * F0 / 2 }, w = w0;
    for (int k = 0; k <= FLUX_N; k++) {
        flux_xi_tab[FLUX_N - k] = 1 - w * w * w;
        flux_F_tab[FLUX_N - k] = y[0];
        if (k == FLUX_N)
            break;
        double k1[2], k2[2], k3[2], k4[2], t[2];
        flux_rhs(w, y, k1);
        for (int i = 0; i < 2; i++)
            t[i] = y[i] + 0.5 * hw * k1[i];
        flux_rhs(w + 0.5 * hw, t, k2);
        for (int i = 0; i < 2; i++)
            t[i] = y[i] + 0.5 * hw * k2[i];
        flux_rhs(w + 0.5 * hw, t, k3);
        for (int i = 0; i < 2; i++)
            t[i] = y[i] + hw * k3[i];
        flux_rhs(w + hw, t, k4);
        for (int i = 0; i < 2; i++)
            y[i] += hw / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        w += hw;
    }
    flux_eta = pow(1 / (2 * M_PI * -y[1]), 3.0 / 8);
}

double case_flux_eta(void)
{
    flux_similarity();
    return flux_eta;
}

/* F(xi) by linear interpolation (xi in the table's range; 0 beyond the front). */
double case_flux_F(double xi)
{
    flux_similarity();
    if (xi >= 1)
        return 0;
    if (xi <= flux_xi_tab[0])
        return flux_F_tab[0];
    int lo = 0, hi = FLUX_N;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (flux_xi_tab[mid] <= xi)
            lo = mid;
        else
            hi = mid;
    }
    double a = (xi - flux_xi_tab[lo]) / (flux_xi_tab[hi] - flux_xi_tab[lo]);
    return flux_F_tab[lo] + a * (flux_F_tab[hi] - flux_F_tab[lo]);
}

double case_volume_radius_above(double betap, double V, double t, double h)
{
    double rN = case_huppert_volume_front(betap, V, t), H = case_huppert_volume_scale(rN, betap, t), x = h / H;
    return x >= 1 ? 0 : rN * sqrt(1 - x * x * x);
}

double case_flux_radius_above(double eta, double betap, double Q, double t, double h)
{
    double rN = case_huppert_flux_front(eta, betap, Q, t), H = case_huppert_flux_scale(rN, betap, t), lo = 0, hi = 1;
    for (int k = 0; k < 60; k++) {
        double mid = 0.5 * (lo + hi);
        if (H * case_flux_F(mid) > h)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi) * rN;
}

/* Bilinear value of the texel-centred field f at (x, y) m. */
static double field_at(const lf_heightmap *hm, const float *f, double x, double y)
{
    double gx = x / hm->cell_m - 0.5, gy = y / hm->cell_m - 0.5;
    int i = (int)floor(gx), j = (int)floor(gy);
    double a = gx - i, b = gy - j, v = 0;
    for (int dj = 0; dj < 2; dj++)
        for (int di = 0; di < 2; di++) {
            int ii = i + di, jj = j + dj;
            if (ii >= 0 && jj >= 0 && ii < hm->nx && jj < hm->ny)
                v += (di ? a : 1 - a) * (dj ? b : 1 - b) * f[(size_t)jj * hm->nx + ii];
        }
    return v;
}

double case_equivalent_radius(const lf_heightmap *hm, const float *f, double h)
{
    const int sub = 4;
    double d = hm->cell_m / sub;
    long n = 0;
    for (int j = 0; j < hm->ny * sub; j++)
        for (int i = 0; i < hm->nx * sub; i++)
            if (field_at(hm, f, (i + 0.5) * d, (j + 0.5) * d) > h)
                n++;
    return sqrt(n * d * d / M_PI);
}

/* ---------------------------------------------------------------- the release's 1D reference */

int case_release_init(case_release *R, double betap, double V, double r0, double rmax, double dr, double rel_dt)
{
    memset(R, 0, sizeof *R);
    R->n = (int)ceil(rmax / dr);
    if (R->n < 4 || r0 >= 0.9 * rmax)
        return -1;
    R->h = calloc((size_t)R->n, sizeof(double));
    R->work = calloc((size_t)R->n * 6, sizeof(double));
    if (!R->h || !R->work) {
        case_release_free(R);
        return -1;
    }
    R->betap = betap, R->dr = dr, R->rel_dt = rel_dt, R->h0 = V / (M_PI * r0 * r0);
    /* each cell the column's share of its annulus */
    for (int i = 0; i < R->n; i++) {
        double a = i * dr, b = (i + 1) * dr, c = fmin(b, r0);
        R->h[i] = c > a ? R->h0 * (c * c - a * a) / (b * b - a * a) : 0;
        if (R->h[i] > 0)
            R->active = i + 1;
    }
    return 0;
}

void case_release_free(case_release *R)
{
    free(R->h);
    free(R->work);
    R->h = R->work = NULL;
}

/* One backward Euler step of dt over cells [0, m): Newton on
 * res_i = (h_i - hn_i) r_i dr - dt (F_{i+1/2} - F_{i-1/2}),
 * F_{i+1/2} = beta' r_{i+1/2} M (h_{i+1} - h_i) / dr, M = (h_i^3 + h_{i+1}^3) / 2,
 * no flux through the axis or past cell m - 1 (h = 0 beyond it). */
static int release_step(case_release *R, double dt, int m)
{
    double *hn = R->work, *lo = hn + R->n, *di = lo + R->n, *up = di + R->n, *rhs = up + R->n, *cp = rhs + R->n;
    double *h = R->h, dr = R->dr;
    memcpy(hn, h, sizeof(double) * (size_t)m);
    for (int it = 0; it < 50; it++) {
        for (int i = 0; i < m; i++) {
            double ri = (i + 0.5) * dr;
            rhs[i] = -(h[i] - hn[i]) * ri * dr;
            di[i] = ri * dr, lo[i] = up[i] = 0;
        }
        for (int i = 0; i + 1 < m; i++) { /* face i + 1/2 */
            double c = R->betap * (i + 1) * dr / dr, a = h[i], b = h[i + 1], M = 0.5 * (a * a * a + b * b * b), g = b - a;
            double F = c * M * g, dFa = c * (1.5 * a * a * g - M), dFb = c * (1.5 * b * b * g + M);
            rhs[i] += dt * F, rhs[i + 1] -= dt * F;
            di[i] -= dt * dFa, up[i] -= dt * dFb;
            lo[i + 1] += dt * dFa, di[i + 1] += dt * dFb;
        }
        /* Thomas: J delta = rhs */
        double big = 0;
        cp[0] = up[0] / di[0], rhs[0] /= di[0];
        for (int i = 1; i < m; i++) {
            double d = di[i] - lo[i] * cp[i - 1];
            cp[i] = up[i] / d;
            rhs[i] = (rhs[i] - lo[i] * rhs[i - 1]) / d;
        }
        for (int i = m - 2; i >= 0; i--)
            rhs[i] -= cp[i] * rhs[i + 1];
        for (int i = 0; i < m; i++) {
            h[i] = fmax(h[i] + rhs[i], 0.0);
            big = fmax(big, fabs(rhs[i]));
        }
        if (!(big == big))
            return -1;
        if (big < 1e-13 * R->h0)
            return 0;
    }
    return -1;
}

int case_release_advance(case_release *R, double t)
{
    const int margin = 16;
    double tmin = R->dr * R->dr / (R->betap * R->h0 * R->h0 * R->h0);
    while (R->t < t) {
        double dt = fmin(R->rel_dt * fmax(R->t, tmin), t - R->t);
        int m = R->active + margin < R->n ? R->active + margin : R->n;
        if (release_step(R, dt, m))
            return -1;
        while (m < R->n && R->h[m - 1] > 0) { /* the front ran to the window's edge: redo on a wider one */
            memcpy(R->h, R->work, sizeof(double) * (size_t)m); /* release_step's copy of the step's start */
            m = m + 4 * margin < R->n ? m + 4 * margin : R->n;
            if (release_step(R, dt, m))
                return -1;
        }
        R->t = dt >= t - R->t ? t : R->t + dt;
        R->steps++;
        while (R->active < m && R->h[R->active] > 0)
            R->active++;
        if (R->active >= R->n - 1)
            return -1;
    }
    return 0;
}

double case_release_radius_above(const case_release *R, double h)
{
    for (int i = R->active - 1; i >= 0; i--)
        if (R->h[i] > h) {
            double a = R->h[i], b = i + 1 < R->n ? R->h[i + 1] : 0;
            return (i + 0.5 + (a - h) / (a - b)) * R->dr;
        }
    return 0;
}

double case_release_h(const case_release *R, double r)
{
    double g = r / R->dr - 0.5;
    if (g <= 0)
        return R->h[0];
    int i = (int)floor(g);
    if (i + 1 >= R->n)
        return 0;
    double a = g - i;
    return (1 - a) * R->h[i] + a * R->h[i + 1];
}

double case_release_volume(const case_release *R)
{
    double v = 0;
    for (int i = 0; i < R->n; i++)
        v += R->h[i] * (i + 0.5);
    return 2 * M_PI * v * R->dr * R->dr;
}

double case_observed_order(int n, const double *spacing, const double *err)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < n; k++) {
        double x = log(spacing[k]), y = log(err[k]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

double case_planar_front(double betap, double A, double t) { return 1.411 * pow(betap * A * A * A * t, 0.2); }

double case_sheet_speed(double rho, double mu, double h, double sin_theta)
{
    return rho * 9.81 * h * h * sin_theta / (3 * mu);
}

int case_sheet_reference(double rho, double mu, double theta, double h0, double r0, double r_in, double dx, int nt, const double *t,
                         double *ratio)
{
    /* the disc in the middle of a square with a sheet's width of margin
     * each side and twice its radius downslope */
    double side = 6 * r0, xs = 2 * r0, ys = 3 * r0, bp = case_betap(rho, mu), tn = tan(theta), sn = sin(theta);
    ref_film f;
    ref_film_desc d = { .nx = (int)ceil(side / dx), .ny = (int)ceil(side / dx), .dx = dx, .tan_slope = tn, .beta = bp, .xs = xs, .ys = ys, .rs = r0, .cfl = 0.5 };
    if (ref_film_init(&f, &d))
        return -1;
    for (int j = 0; j < d.ny; j++)
        for (int i = 0; i < d.nx; i++)
            f.h[(size_t)j * d.nx + i] = hypot((i + 0.5) * dx - xs, (j + 0.5) * dx - ys) < r0 ? h0 : 0;
    int rc = 0;
    for (int k = 0; k < nt && !rc; k++) {
        rc = ref_film_advance(&f, t[k]);
        double V = 0, cx = 0, cy = 0, got = 0, want = 0;
        for (int j = 0; j < d.ny; j++)
            for (int i = 0; i < d.nx; i++) {
                double h = f.h[(size_t)j * d.nx + i];
                V += h, cx += h * (i + 0.5) * dx, cy += h * (j + 0.5) * dx;
            }
        cx /= V, cy /= V;
        for (int j = 1; j + 1 < d.ny; j++)
            for (int i = 1; i + 1 < d.nx; i++) {
                size_t c = (size_t)j * d.nx + i;
                double h = f.h[c];
                if (h <= 0 || hypot((i + 0.5) * dx - cx, (j + 0.5) * dx - cy) >= r_in)
                    continue;
                got += h * bp * h * h * (tn - (f.h[c + 1] - f.h[c - 1]) / (2 * dx)); /* u = -beta' h^2 d(b + h)/dx */
                want += h * case_sheet_speed(rho, mu, h, sn);
            }
        ratio[k] = want > 0 ? got / want : NAN;
    }
    ref_film_free(&f);
    return rc;
}

double case_slab_k(double rho, double cp, double emissivity, double h)
{
    return emissivity * 5.670374419e-8 / (rho * cp * h);
}

double case_slab_temperature(double T0, double k, double t) { return T0 * pow(1 + 3 * k * T0 * T0 * T0 * t, -1.0 / 3); }

double case_bingham_scale(double tau_y, double rho) { return tau_y / (rho * 9.81); }

double case_bingham_pile_radius(double H, double V) { return pow(15 * V / (8 * M_PI * sqrt(2 * H)), 0.4); }

double case_bingham_pile_centre(double H, double R) { return sqrt(2 * H * R); }

double case_bingham_pile_rms(double R) { return sqrt(8.0 / 21) * R; }

double case_bingham_dam_length(double H, double H0, double L0)
{
    return H0 * H0 <= 3 * H * L0 ? L0 + H0 * H0 / (6 * H) : pow(3 * H0 * L0 / (2 * sqrt(2 * H)), 2.0 / 3);
}

double case_bingham_dam_profile(double H, double H0, double L, double x)
{
    return x >= L ? 0 : fmin(H0, sqrt(2 * H * (L - x)));
}

void case_pond_terrain(lf_heightmap *hm)
{
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            double r = hypot((i + 0.5) * hm->cell_m - 40, (j + 0.5) * hm->cell_m - 40);
            hm->z[(size_t)j * hm->nx + i] = (float)(r < CASE_POND_R ? CASE_POND_D * (r / CASE_POND_R) * (r / CASE_POND_R) - CASE_POND_D : 0);
        }
}

void case_pond_scene(lf_scene *sc)
{
    sc->vents[0].radius_m = 3;
    sc->vents[0].rate_m3s = CASE_POND_V / CASE_POND_POUR;
    sc->vents[0].stop_s = CASE_POND_POUR;
    sc->lava.viscosity_pas = 1e4;
}

/* the depth H and the pool's radius the volume V implies */
static void pond_pool(double V, double *H, double *rp)
{
    *H = sqrt(2 * V * CASE_POND_D / (M_PI * CASE_POND_R * CASE_POND_R));
    *rp = CASE_POND_R * sqrt(*H / CASE_POND_D);
}

/* b + h over the texels within 0.7 of the pool's radius: its mean, its rms
 * about the mean and its range (max - min); false where no texel is there */
static bool pond_surface(const lf_heightmap *hm, const float *field, double x0, double y0, double rp, double *mean, double *rms,
                         double *range)
{
    double lo = INFINITY, hi = -INFINITY, sum = 0, sum2 = 0;
    int cells = 0;
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            if (hypot((i + 0.5) * hm->cell_m - x0, (j + 0.5) * hm->cell_m - y0) > 0.7 * rp)
                continue;
            double z = hm->z[(size_t)j * hm->nx + i] + field[(size_t)j * hm->nx + i];
            lo = fmin(lo, z), hi = fmax(hi, z), sum += z, sum2 += z * z, cells++;
        }
    if (!cells)
        return false;
    *mean = sum / cells;
    *rms = sqrt(fmax(sum2 / cells - *mean * *mean, 0));
    *range = hi - lo;
    return true;
}

double case_pond_level_error(const lf_heightmap *hm, const float *field, double x0, double y0, double V, double *spread)
{
    double H, rp, mean, rms, range;
    pond_pool(V, &H, &rp);
    bool ok = pond_surface(hm, field, x0, y0, rp, &mean, &rms, &range);
    if (spread)
        *spread = ok ? range / H : 1;
    return ok ? (mean - (H - CASE_POND_D)) / H : 1;
}

double case_pond_grid_rms(const lf_heightmap *hm, const float *field, double x0, double y0, double V)
{
    double H, rp, mean, rms, range;
    pond_pool(V, &H, &rp);
    return pond_surface(hm, field, x0, y0, rp, &mean, &rms, &range) ? rms / H : 1;
}

double case_pond_particle_rms(const lf_particle *p, uint32_t n, double x0, double y0, double V)
{
    double H, rp, sum = 0, sum2 = 0;
    pond_pool(V, &H, &rp);
    uint32_t k = 0;
    for (uint32_t i = 0; i < n; i++) {
        double r = hypot(p[i].x_m - x0, p[i].y_m - y0);
        if (r > 0.7 * rp)
            continue;
        double z = CASE_POND_D * (r / CASE_POND_R) * (r / CASE_POND_R) - CASE_POND_D + p[i].thickness_m;
        sum += z, sum2 += z * z, k++;
    }
    return k ? sqrt(fmax(sum2 / k - (sum / k) * (sum / k), 0)) / H : 1;
}

void case_flux_scene(lf_scene *sc)
{
    sc->vents[0].rate_m3s = 1.0;
    sc->lava.viscosity_pas = 1500;
}

void case_volume_scene(lf_scene *sc)
{
    sc->vents[0].volume_m3 = 400;
    sc->vents[0].radius_m = 7;
    sc->lava.viscosity_pas = 1000;
}

void case_sheet_terrain(lf_heightmap *hm)
{
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++)
            hm->z[(size_t)j * hm->nx + i] = (float)(tan(CASE_SHEET_THETA) * (100 - (i + 0.5) * hm->cell_m));
}

void case_sheet_scene(lf_scene *sc)
{
    sc->vents[0] = (lf_vent_desc){ .x_m = 35, .y_m = 50, .radius_m = CASE_SHEET_R0, .volume_m3 = M_PI * CASE_SHEET_R0 * CASE_SHEET_R0 * CASE_SHEET_H0,
                                   .stop_s = INFINITY, .temperature_k = 1420 };
    sc->lava.viscosity_pas = 1e4;
}

double case_sheet_ratio(const lf_particle *pp, uint32_t np, double rho, double mu)
{
    double cx = 0, cy = 0, got = 0, want = 0, s = sin(CASE_SHEET_THETA);
    for (uint32_t i = 0; i < np; i++)
        cx += pp[i].x_m / np, cy += pp[i].y_m / np;
    for (uint32_t i = 0; i < np; i++)
        if (hypot(pp[i].x_m - cx, pp[i].y_m - cy) < CASE_SHEET_R_IN) {
            got += pp[i].u_ms;
            want += case_sheet_speed(rho, mu, pp[i].thickness_m, s);
        }
    return want > 0 ? got / want : 1;
}

void case_thick_scene(lf_scene *sc)
{
    sc->vents[0].radius_m = 8;
    sc->vents[0].volume_m3 = M_PI * 64 * 8;
    sc->lava.viscosity_pas = 1000;
}

void case_imex_scene(lf_scene *sc)
{
    sc->vents[0].radius_m = 20;
    sc->vents[0].volume_m3 = 1e4;
    sc->lava.viscosity_pas = 1e4;
    sc->lava.density_kgm3 = 2700;
}

void case_slab_scene(lf_scene *sc)
{
    sc->effects.thermal = true;
    sc->lava.viscosity_pas = 1e9;
    sc->thermal = (lf_thermal_desc){ .ambient_k = 0, .ground_k = 0, .specific_heat_jkgk = 1150, .emissivity = 0.95, .solidus_k = 100 };
    sc->vents[0].radius_m = 30;
    sc->vents[0].volume_m3 = M_PI * 900 * 1.0;
    sc->vents[0].temperature_k = 1400;
}
