/* A finite-volume reference for the lubrication (thin-film, inertia-free)
 * equation on a uniform grid, independent of the SPH solver:
 *
 *     h_t + div q = s(x, y),   q = -beta' h^3 grad(b + h),   beta' = rho g / (3 mu)
 *
 * on the plane b = -x tan(theta) (downslope is +x), with a disc source of
 * constant flux Q spread uniformly over its area. Cell-centred h, fluxes on
 * the faces with the mobility (h_L^3 + h_R^3) / 2, no flux through the
 * domain's sides, SSP Runge-Kutta 2 in time at a fraction of the explicit
 * diffusive bound dx^2 / (4 beta' h^3). The flux form conserves volume to
 * rounding: sum h dx^2 = Q t. Used by tests/test_validation.c (case `slope`)
 * and checked on its own by tests/test_ref_film.c. */
#ifndef LF_REF_FILM_H
#define LF_REF_FILM_H

#include <stdint.h>

typedef struct ref_film_desc {
    int nx, ny;          /* cells */
    double dx;           /* cell size (m); cell (i, j) spans [i dx, (i + 1) dx) x [j dx, (j + 1) dx) */
    double tan_slope;    /* tan(theta) of the plane b = -x tan(theta) */
    double beta;         /* rho g / (3 mu), 1 / (m s) */
    double q;            /* source flux (m^3/s) */
    double xs, ys, rs;   /* source disc: centre and radius (m) */
    double cfl;          /* fraction of the explicit bound per step (0 < cfl <= 1; 0 gives 0.5) */
} ref_film_desc;

typedef struct ref_film {
    ref_film_desc d;
    double *h, *w, *k, *h1; /* thickness, source weight (1/m^2, sums to 1 / dx^2), rate, stage */
    double t;
    uint64_t steps;
    int i0, i1, j0, j1; /* the box that holds every wet or source cell, one cell of margin */
    double min_h;       /* smallest thickness ever produced by a stage (negative: undershoot) */
} ref_film;

/* 0 on success, -1 on a bad description or no memory. */
int ref_film_init(ref_film *f, const ref_film_desc *d);
void ref_film_free(ref_film *f);
/* Advances to time t (s); returns 0, or -1 if the flow reached the domain's side. */
int ref_film_advance(ref_film *f, double t);
/* sum h dx^2 (m^3) */
double ref_film_volume(const ref_film *f);
/* The flow's extent where h > thr: the farthest downslope (+x) and upslope
 * (-x) positions and the cross-slope bounds (m from the domain's corner).
 * Each edge is placed inside the last cell above thr by extrapolating h^3,
 * which is linear in the distance near a lubrication front, from the two
 * cells behind it to thr^3 (lines that graze the edge are left out; a
 * flow too small for any line gives infinities). */
void ref_film_extent(const ref_film *f, double thr, double *x_lo, double *x_hi, double *y_lo, double *y_hi);

#endif
