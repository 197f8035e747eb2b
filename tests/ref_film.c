/* The finite-volume lubrication reference of ref_film.h. */
#include "ref_film.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define AT(f, a, i, j) ((a)[(size_t)(j) * (size_t)(f)->d.nx + (size_t)(i)])

int ref_film_init(ref_film *f, const ref_film_desc *d)
{
    memset(f, 0, sizeof *f);
    if (d->nx < 3 || d->ny < 3 || !(d->dx > 0) || !(d->beta > 0) || !(d->q >= 0) || !(d->rs > 0) || !(d->cfl >= 0 && d->cfl <= 1))
        return -1;
    f->d = *d;
    if (f->d.cfl == 0)
        f->d.cfl = 0.5;
    size_t n = (size_t)d->nx * (size_t)d->ny;
    f->h = calloc(n, sizeof(double));
    f->w = calloc(n, sizeof(double));
    f->k = calloc(n, sizeof(double));
    f->h1 = calloc(n, sizeof(double));
    if (!f->h || !f->w || !f->k || !f->h1) {
        ref_film_free(f);
        return -1;
    }
    /* The disc's share of each cell by 16 x 16 sub-samples, normalised so that
     * the source adds exactly q per second. */
    double sum = 0, dx = d->dx;
    f->i0 = d->nx, f->i1 = -1, f->j0 = d->ny, f->j1 = -1;
    for (int j = 0; j < d->ny; j++)
        for (int i = 0; i < d->nx; i++) {
            int in = 0;
            for (int b = 0; b < 16; b++)
                for (int a = 0; a < 16; a++) {
                    double x = (i + (a + 0.5) / 16) * dx, y = (j + (b + 0.5) / 16) * dx;
                    in += hypot(x - d->xs, y - d->ys) < d->rs;
                }
            if (in) {
                AT(f, f->w, i, j) = in;
                sum += in;
                f->i0 = i < f->i0 ? i : f->i0, f->i1 = i > f->i1 ? i : f->i1;
                f->j0 = j < f->j0 ? j : f->j0, f->j1 = j > f->j1 ? j : f->j1;
            }
        }
    if (sum == 0 || f->i0 < 1 || f->j0 < 1 || f->i1 > d->nx - 2 || f->j1 > d->ny - 2) {
        ref_film_free(f);
        return -1;
    }
    for (size_t c = 0; c < n; c++)
        f->w[c] /= sum * dx * dx;
    return 0;
}

void ref_film_free(ref_film *f)
{
    free(f->h);
    free(f->w);
    free(f->k);
    free(f->h1);
    f->h = f->w = f->k = f->h1 = NULL;
}

/* k = s - div q over the box [i0 - 1, i1 + 1] x [j0 - 1, j1 + 1], which holds
 * every cell a wet cell can reach in one step; zero flux through the domain's
 * sides. Face fluxes per unit width: F = beta M (tan - dh/dx) across x faces,
 * F = -beta M dh/dy across y faces, M = (h_L^3 + h_R^3) / 2. */
static void rate(ref_film *f, const double *h, int i0, int i1, int j0, int j1)
{
    const double dx = f->d.dx, b = f->d.beta, s = f->d.tan_slope, q = f->d.q;
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++)
            AT(f, f->k, i, j) = q * AT(f, f->w, i, j);
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++) {
            double hc = AT(f, h, i, j), mc = hc * hc * hc;
            if (i + 1 < f->d.nx && i + 1 <= i1) {
                double hr = AT(f, h, i + 1, j), m = 0.5 * (mc + hr * hr * hr);
                double F = b * m * (s - (hr - hc) / dx) / dx;
                AT(f, f->k, i, j) -= F;
                AT(f, f->k, i + 1, j) += F;
            }
            if (j + 1 < f->d.ny && j + 1 <= j1) {
                double hu = AT(f, h, i, j + 1), m = 0.5 * (mc + hu * hu * hu);
                double F = -b * m * (hu - hc) / dx / dx;
                AT(f, f->k, i, j) -= F;
                AT(f, f->k, i, j + 1) += F;
            }
        }
}

/* The explicit bound at thickness hm: diffusion dx^2 / (4 D), D = beta hm^3,
 * and the kinematic wave dx / (3 beta hm^2 tan). */
static double bound(const ref_film *f, double hm)
{
    double D = f->d.beta * hm * hm * hm, c = 3 * f->d.beta * hm * hm * fabs(f->d.tan_slope);
    double dt = 1.0;
    if (D > 0)
        dt = fmin(dt, f->d.dx * f->d.dx / (4 * D));
    if (c > 0)
        dt = fmin(dt, f->d.dx / c);
    return f->d.cfl * dt;
}

int ref_film_advance(ref_film *f, double t_end)
{
    const int nx = f->d.nx, ny = f->d.ny;
    double wmax = 0;
    for (int j = f->j0; j <= f->j1; j++)
        for (int i = f->i0; i <= f->i1; i++)
            wmax = fmax(wmax, AT(f, f->w, i, j));
    while (f->t < t_end) {
        int i0 = f->i0 > 0 ? f->i0 - 1 : 0, i1 = f->i1 < nx - 1 ? f->i1 + 1 : nx - 1;
        int j0 = f->j0 > 0 ? f->j0 - 1 : 0, j1 = f->j1 < ny - 1 ? f->j1 + 1 : ny - 1;
        double hm = 0;
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++)
                hm = fmax(hm, AT(f, f->h, i, j));
        double dt = bound(f, hm);
        dt = bound(f, hm + f->d.q * wmax * dt); /* the source's rise within the step */
        if (f->t + dt >= t_end)
            dt = t_end - f->t;
        else if (f->t + 2 * dt > t_end)
            dt = 0.5 * (t_end - f->t); /* no sliver step */
        /* SSP-RK2: h1 = h + dt k(h); h = (h + h1 + dt k(h1)) / 2 */
        rate(f, f->h, i0, i1, j0, j1);
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                double v = AT(f, f->h, i, j) + dt * AT(f, f->k, i, j);
                AT(f, f->h1, i, j) = v;
                f->min_h = fmin(f->min_h, v);
            }
        rate(f, f->h1, i0, i1, j0, j1);
        int a0 = nx, a1 = -1, b0 = ny, b1 = -1;
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                double v = 0.5 * (AT(f, f->h, i, j) + AT(f, f->h1, i, j) + dt * AT(f, f->k, i, j));
                AT(f, f->h, i, j) = v;
                f->min_h = fmin(f->min_h, v);
                if (v != 0 || AT(f, f->w, i, j) > 0) {
                    a0 = i < a0 ? i : a0, a1 = i > a1 ? i : a1;
                    b0 = j < b0 ? j : b0, b1 = j > b1 ? j : b1;
                }
            }
        f->i0 = a0, f->i1 = a1, f->j0 = b0, f->j1 = b1;
        f->t += dt;
        f->steps++;
        if (a0 == 0 || b0 == 0 || a1 == nx - 1 || b1 == ny - 1)
            return -1;
    }
    return 0;
}

double ref_film_volume(const ref_film *f)
{
    double v = 0;
    for (size_t c = 0; c < (size_t)f->d.nx * (size_t)f->d.ny; c++)
        v += f->h[c];
    return v * f->d.dx * f->d.dx;
}

static int wet(const ref_film *f, int i, int j, double thr)
{
    return i >= 0 && j >= 0 && i < f->d.nx && j < f->d.ny && AT(f, f->h, i, j) > thr;
}

/* Cell (i, j) and its four neighbours above thr. */
static int interior(const ref_film *f, int i, int j, double thr)
{
    return wet(f, i, j, thr) && wet(f, i - 1, j, thr) && wet(f, i + 1, j, thr) && wet(f, i, j - 1, thr) && wet(f, i, j + 1, thr);
}

/* Where the flow's edge lies along a line of cells, from the last cell above
 * thr, (i, j), in direction (di, dj): h^3 is linear in the distance near a
 * lubrication front, so it is extrapolated from the two cells behind (i, j)
 * to thr^3. The cell at the edge is only partly filled (its mean is no point
 * value), so it is not used; both cells behind must be interior, which
 * leaves out lines that graze the edge. The edge found must lie between the
 * centre of the cell behind and the far side of (i, j): the edge cell's
 * mean can be above thr while the front is still short of it, by the
 * scheme's spreading over a cell. Returns 1 and the offset from (i, j)'s
 * centre in cells in *o, or 0 where the line gives no edge. */
static int edge(const ref_film *f, int i, int j, int di, int dj, double thr, double *o)
{
    if (!interior(f, i - di, j - dj, thr) || !interior(f, i - 2 * di, j - 2 * dj, thr))
        return 0;
    double p = AT(f, f->h, i - di, j - dj), q = AT(f, f->h, i - 2 * di, j - 2 * dj);
    if (!(q > p))
        return 0;
    double p3 = p * p * p, q3 = q * q * q, t3 = thr * thr * thr;
    *o = (p3 - t3) / (q3 - p3) - 1;
    return *o >= -1 && *o <= 0.5;
}

void ref_film_extent(const ref_film *f, double thr, double *x_lo, double *x_hi, double *y_lo, double *y_hi)
{
    const int nx = f->d.nx, ny = f->d.ny;
    const double dx = f->d.dx;
    double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            if (!(AT(f, f->h, i, j) > thr))
                continue;
            double xc = (i + 0.5) * dx, yc = (j + 0.5) * dx, o;
            if (!wet(f, i + 1, j, thr) && edge(f, i, j, 1, 0, thr, &o))
                xh = fmax(xh, xc + dx * o);
            if (!wet(f, i - 1, j, thr) && edge(f, i, j, -1, 0, thr, &o))
                xl = fmin(xl, xc - dx * o);
            if (!wet(f, i, j + 1, thr) && edge(f, i, j, 0, 1, thr, &o))
                yh = fmax(yh, yc + dx * o);
            if (!wet(f, i, j - 1, thr) && edge(f, i, j, 0, -1, thr, &o))
                yl = fmin(yl, yc - dx * o);
        }
    *x_lo = xl, *x_hi = xh, *y_lo = yl, *y_hi = yh;
}
