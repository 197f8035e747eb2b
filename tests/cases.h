/* The closed forms the validation tests and lavaflow-bench measure against,
 * and the case scenes they share (docs/METHOD.md §5, §9): one copy, so a
 * test and the bench cannot drift apart on a constant or a vent. Double
 * precision, each written in the one order its callers had. */
#ifndef LF_CASES_H
#define LF_CASES_H

#include "lavaflow/lavaflow.h"

/* Huppert's (1982) published constant of the constant-flux front; the bench
 * uses case_flux_eta(), the same constant from its own similarity profile. */
#define CASE_HUPPERT_FLUX_ETA 0.715

/* beta' = rho g / (3 mu), the lubrication spreading rate of a viscous
 * gravity current (g = 9.81 m/s^2). */
double case_betap(double rho, double mu);

/* Axisymmetric gravity currents on flat ground (Huppert 1982):
 * constant flux Q, r_N = eta (beta' Q^3)^(1/8) t^(1/2), h = H F(r / r_N)
 * with H = (r_N^2 / (beta' t))^(1/3); constant volume V,
 * r_N = 0.894 (beta' V^3 t)^(1/8), h = H (1 - (r / r_N)^2)^(1/3) with
 * H = (3 r_N^2 / (16 beta' t))^(1/3). */
double case_huppert_flux_front(double eta, double betap, double Q, double t);
double case_huppert_flux_scale(double rN, double betap, double t);
double case_huppert_volume_front(double betap, double V, double t);
double case_huppert_volume_scale(double rN, double betap, double t);
double case_huppert_volume_profile(double xi);

/* The constant-flux similarity profile F(xi) (0 beyond the front) and its
 * front constant eta_N from the source flux, integrated once on first use. */
double case_flux_eta(void);
double case_flux_F(double xi);

/* The closed forms' radius of the region thicker than h (the profiles fall
 * monotonically): constant volume r_N (1 - (h / H)^3)^(1/2), constant flux
 * xi_c r_N with F(xi_c) = h / H (bisection). 0 where h >= the centre's. */
double case_volume_radius_above(double betap, double V, double t, double h);
double case_flux_radius_above(double eta, double betap, double Q, double t, double h);

/* The equivalent-area radius sqrt(A / pi) of the region where the
 * texel-centred field f on hm exceeds h, the field sampled bilinearly 4 x 4
 * times per texel so that the texel size does not quantise the area. */
double case_equivalent_radius(const lf_heightmap *hm, const float *f, double h);

/* The axisymmetric lubrication equation h_t = (1/r) d/dr (r beta' h^3 dh/dr)
 * from the column a release vent lays down (volume_m3 over radius_m: equal
 * particles spread uniformly over the disc, so a flat column V / (pi r0^2)
 * deep), solved by finite volumes on cells of dr out to rmax (a closed wall
 * there): face mobility (h_L^3 + h_R^3) / 2, backward Euler with Newton's
 * method on the tridiagonal system, steps of rel_dt times the time reached
 * (and at least rel_dt dr^2 / (beta' h0^3)), so that it converges to the
 * PDE itself, which Huppert's similarity solution (case_huppert_volume_*)
 * only approaches as r_N / r0 grows (docs/METHOD.md §9). Volume is
 * conserved to rounding; h >= 0. */
typedef struct case_release {
    double betap, dr, rel_dt, t, h0;
    int n, active; /* cells; the solve covers [0, active) (beyond it h = 0) */
    double *h, *work;
    long steps;
} case_release;
/* 0, or -1 if out of memory (or rmax does not hold the column) */
int case_release_init(case_release *R, double betap, double V, double r0, double rmax, double dr, double rel_dt);
/* to time t (>= R->t); -1 if the flow reaches the wall or Newton fails */
int case_release_advance(case_release *R, double t);
/* the radius of the region thicker than h (the outermost crossing, linear
 * between cell centres); 0 if none */
double case_release_radius_above(const case_release *R, double h);
/* h at radius r, linear between cell centres */
double case_release_h(const case_release *R, double r);
/* 2 pi sum h_i r_i dr */
double case_release_volume(const case_release *R);
void case_release_free(case_release *R);

/* The least-squares slope of log(err) against log(spacing) over n points:
 * the observed order of convergence. */
double case_observed_order(int n, const double *spacing, const double *err);

/* A constant-volume current of area A per unit width in a straight channel,
 * its half-current's front 1.411 (beta' A^3 t)^(1/5) (Huppert 1982). */
double case_planar_front(double betap, double A, double t);

/* A wide sheet on a plane inclined at theta: rho g h^2 sin(theta) / (3 mu). */
double case_sheet_speed(double rho, double mu, double h, double sin_theta);
/* The same law's departure on a finite sheet, from the lubrication PDE the
 * solver steps (tests/ref_film.h: q = -beta' h^3 grad(b + h) on the plane
 * b = -x tan(theta), no source): a disc r0 in radius and h0 deep released at
 * t = 0, on cells of dx; at each of the nt times, the h-weighted mean of
 * its velocity over the cells within r_in of its volume's centroid, over the
 * same mean of case_sheet_speed(rho, mu, h, sin theta) (so the heightmap's
 * tan(theta) and the slump of the sheet's edges are in it), into ratio[].
 * 0, or -1 (no memory, or the flow reached the domain's side). */
int case_sheet_reference(double rho, double mu, double theta, double h0, double r0, double r_in, double dx, int nt, const double *t,
                         double *ratio);

/* A slab of thickness h cooling by radiation alone into 0 K
 * (docs/METHOD.md §5): T = T0 (1 + 3 k T0^3 t)^(-1/3),
 * k = eps sigma / (rho c_p h). */
double case_slab_k(double rho, double cp, double emissivity, double h);
double case_slab_temperature(double T0, double k, double t);

/* Bingham rest shapes on a flat bed (the shallow yield-stress balance
 * rho g h |grad h| = tau_y, H = tau_y / (rho g), g = 9.81 m/s^2):
 * the axisymmetric pile h^2 = 2 H (R - r), of volume
 * V = (8 pi / 15) sqrt(2 H) R^(5/2), centre thickness sqrt(2 H R) and rms
 * radius sqrt(8/21) R; the planar dam break of a block H0 high and L0 long
 * (half-length, from its centre line) comes to rest at
 * L = L0 + H0^2 / (6 H) if H0^2 <= 3 H L0 (a plateau stays), else at
 * (3 H0 L0 / (2 sqrt(2 H)))^(2/3). */
double case_bingham_scale(double tau_y, double rho);
double case_bingham_pile_radius(double H, double V);
double case_bingham_pile_centre(double H, double R);
double case_bingham_pile_rms(double R);
double case_bingham_dam_length(double H, double H0, double L0);
/* The dam break's rest thickness at distance x from the centre line, rest
 * length L: min(H0, sqrt(2 H (L - x))), 0 beyond L. */
double case_bingham_dam_profile(double H, double H0, double L, double x);
/* The pond (lavaflow-bench case `pond`): a closed paraboloid bowl
 * b = D (r / R)^2 - D, R = 30 m, D = 10 m, centred at (40, 40) m on an 80 m
 * square, CASE_POND_V m^3 poured at mu = 1e4 Pa s through a 3 m vent at its
 * bottom over CASE_POND_POUR s: a pool about 2 m deep and 14 m in radius.
 * case_pond_terrain fills hm's heights (its cells and size the caller's);
 * case_pond_scene sets vents[0]'s rate, stop and radius and the viscosity. */
#define CASE_POND_R 30.0
#define CASE_POND_D 10.0
#define CASE_POND_V 600.0
#define CASE_POND_POUR 60.0
void case_pond_terrain(lf_heightmap *hm);
void case_pond_scene(lf_scene *sc);
/* The level V = pi R^2 H^2 / (2 D) implies for the volume V in the bowl,
 * against the mean of b + h over the texels within 0.7 of the pool's radius
 * of (x0, y0): (mean - (H - D)) / H; *spread (if not NULL) gets the
 * surface's (max - min) / H there. */
double case_pond_level_error(const lf_heightmap *hm, const float *field, double x0, double y0, double V, double *spread);
/* The pond's flatness, two measures of the same inner pool (within 0.7 of
 * the pool's radius of (x0, y0)) as fractions of the depth H: on the grid,
 * the rms of b + h about its mean over the texels; on the particles, the rms
 * about their mean of b(x_i) + h_i, b the exact bowl at the particle and h_i
 * its own thickness (n particles of p). */
double case_pond_grid_rms(const lf_heightmap *hm, const float *field, double x0, double y0, double V);
double case_pond_particle_rms(const lf_particle *p, uint32_t n, double x0, double y0, double V);

/* The case scenes, applied to a scene whose terrain and vents[0] the caller
 * has set up (its size, its vent's position); the caller adds its own
 * numerics. */
/* Constant flux: 1 m^3/s at mu = 1500 Pa s. */
void case_flux_scene(lf_scene *sc);
/* Constant volume: 400 m^3 released from a column 7 m in radius, mu = 1000 Pa s. */
void case_volume_scene(lf_scene *sc);
/* The finite sheet (lavaflow-bench case `sheet`): a disc CASE_SHEET_R0 m
 * in radius and CASE_SHEET_H0 m deep at (35, 50) m, mu = 1e4 Pa s, on a
 * plane falling at CASE_SHEET_THETA towards +x (b = tan(theta) (100 - x)),
 * measured within CASE_SHEET_R_IN of its centroid (its radius less two
 * kernel supports at 2 m spacing, where the rim's smoothing starts).
 * case_sheet_terrain fills hm's heights (its cells and size the
 * caller's); case_sheet_scene sets vents[0] and the viscosity;
 * case_sheet_ratio is the particles' mean u within CASE_SHEET_R_IN of their
 * centroid over the mean of case_sheet_speed at their h, the quantity
 * case_sheet_reference gives for the PDE (1 if none are there). */
#define CASE_SHEET_THETA (6 * M_PI / 180)
#define CASE_SHEET_H0 2.0
#define CASE_SHEET_R0 22.0
#define CASE_SHEET_R_IN 14.0
void case_sheet_terrain(lf_heightmap *hm);
void case_sheet_scene(lf_scene *sc);
double case_sheet_ratio(const lf_particle *pp, uint32_t np, double rho, double mu);
/* The thick column: 8 m deep and 8 m in radius (k l about 0.4 on a 2 m
 * kernel), mu = 1000 Pa s. */
void case_thick_scene(lf_scene *sc);
/* The peer case (IMEX_SfloW2D's): 1e4 m^3 released from a column 20 m in
 * radius (8 m deep), mu = 1e4 Pa s, rho = 2700 kg/m^3. */
void case_imex_scene(lf_scene *sc);
/* The slab: 1 m thick, 30 m in radius, at 1400 K, that cannot spread (1e9 Pa s),
 * radiating (emissivity 0.95, c_p 1150 J/kg/K) into 0 K air and ground. */
void case_slab_scene(lf_scene *sc);

#endif
