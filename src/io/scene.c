/*
 * Scene files: the INI parser, --set overrides, defaults and the sanity checks.
 * The key set, defaults and error format are fixed, and documented, in
 * docs/FORMATS.md; the key table below is the one source of truth.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/scene.h"
#include "util.h"

#define LINE_MAX_LEN 4096

/* ---------------------------------------------------------------- key table
 *
 * Every scene key, once: its type, default, valid range, unit and a line of
 * description. lf_scene_defaults, lf_scene_validate and the key tables of
 * docs/FORMATS.md (lf_scene_write_key_tables) all read it. Checks that involve
 * two keys or the terrain stay in lf_scene_validate; `also` states them for
 * the docs. */

enum section { S_TERRAIN, S_VENT, S_LAVA, S_THERMAL, S_NUMERICS, S_EFFECTS, S_RUN, S_HAZARD, S_ENSEMBLE, S_EDIT, S_VCHANGE, S_INITIAL, S_COUNT };
static const char *const section_names[S_COUNT] = {
    "terrain", "vent", "lava", "thermal", "numerics", "effects", "run", "hazard", "ensemble", "edit", "vent_change", "initial",
};

enum vtype {
    V_NUM,        /* finite double */
    V_NUM_INF,    /* double, +inf allowed (stop_s) */
    V_BOOL,
    V_COUNT,      /* uint32_t */
    V_SIZE2,      /* double[2] */
    V_SOURCE,     /* terrain.source */
    V_VISC,       /* lf_viscosity_model */
    V_VEL,        /* lf_velocity_model */
    V_INTEG,      /* lf_integrator */
    V_GRIDFMT,    /* lf_grid_format */
    V_REPROJ,     /* lf_reproject */
    V_RATE_TABLE, /* the vent's rate table */
    V_TIMES,      /* run.output_times_s */
    V_POINTS,     /* ensemble.vents: x:y, ... */
    V_DIST,       /* lf_distribution: a number, uniform A B or lognormal MEDIAN SIGMA */
    V_PATH,       /* a file path (char[LF_PATH_MAX]), relative to the scene file */
    V_ESHAPE,     /* lf_edit_shape (names index = value + 1) */
    V_EOP,        /* lf_edit_op (names index = value + 1) */
    V_EPOINTS,    /* edit.points_m: x y, x y, ... */
    V_LEVELS,     /* lf_level_list: x, x, ... (ensemble map levels) */
    V_COORD,      /* lf_coordinates */
    V_VSHAPE,     /* lf_vent_shape */
    V_VPOINTS,    /* vent.points_m / points_crs_m: x y, x y, ... (a fissure's polyline) */
};

/* The names of the enum values, indexed by value; [0] is the DEFAULT alias. */
static const char *const source_names[] = {NULL, "flat", "plane", "volcano"};
static const char *const visc_names[] = {NULL, "constant", "exponential", "vft"};
static const char *const vel_names[] = {NULL, "local", "green", "green_series", "explicit"};
static const char *const integ_names[] = {NULL, "explicit", "implicit", "auto"};
static const char *const gridfmt_names[] = {NULL, "asc", "tif"};
/* the edit enums start at 0: name i is value i - 1 */
static const char *const eshape_names[] = {NULL, "disc", "box", "line"};
static const char *const eop_names[] = {NULL, "raise", "lower", "set", "carve", "build"};
static const char *const reproj_names[] = {NULL, "none", "utm"};
static const char *const coord_names[] = {NULL, "local", "crs"};
static const char *const vshape_names[] = {NULL, "disc", "fissure"};

/* Which terrains a key's range check applies to. */
enum when { W_ALWAYS, W_PROCEDURAL, W_PLANE, W_FILE };

/* Range flags: an open end, and CAP (hi is a sanity cap: its own message);
 * NO_DEF: the key has no default (not given: not used), the docs say "none". */
enum { LO_OPEN = 1, HI_OPEN = 2, CAP = 4, NO_DEF = 8 };

typedef struct keydef {
    enum section sec;
    const char *key;
    enum vtype type;
    size_t off;      /* offset into the section's struct */
    double def;      /* default: the number, count, bool (0/1) or enum value; V_SIZE2: both */
    double lo, hi;   /* valid range of numbers and counts (+-INFINITY: open-ended) */
    unsigned fl;     /* LO_OPEN, HI_OPEN, CAP */
    enum when when;
    const char *unit;
    const char *doc;  /* one line, Markdown */
    const char *also; /* constraints checked across keys, for the docs */
} keydef;

#define ANY .lo = -INFINITY, .hi = INFINITY
#define GT(a) .lo = (a), .hi = INFINITY, .fl = LO_OPEN
#define GE(a) .lo = (a), .hi = INFINITY
#define IN(a, b) .lo = (a), .hi = (b)                     /* [a, b] */
#define IN_OC(a, b) .lo = (a), .hi = (b), .fl = LO_OPEN  /* (a, b] */
#define IN_CO(a, b) .lo = (a), .hi = (b), .fl = HI_OPEN  /* [a, b) */
#define GT_CAP(a, b) .lo = (a), .hi = (b), .fl = LO_OPEN | CAP
#define GE_CAP(a, b) .lo = (a), .hi = (b), .fl = CAP

#define KT(f, t, ...) {S_TERRAIN, #f, t, offsetof(lf_terrain_desc, f), __VA_ARGS__}
#define KV(f, t, ...) {S_VENT, #f, t, offsetof(lf_vent_desc, f), __VA_ARGS__}
#define KL(f, t, ...) {S_LAVA, #f, t, offsetof(lf_lava_desc, f), __VA_ARGS__}
#define KH(f, t, ...) {S_THERMAL, #f, t, offsetof(lf_thermal_desc, f), __VA_ARGS__}
#define KN(f, t, ...) {S_NUMERICS, #f, t, offsetof(lf_numerics_desc, f), __VA_ARGS__}
#define KE(f, t, ...) {S_EFFECTS, #f, t, offsetof(lf_effects_desc, f), __VA_ARGS__}
#define KR(f, t, ...) {S_RUN, #f, t, offsetof(lf_run_desc, f), __VA_ARGS__}
#define KZ(f, t, ...) {S_HAZARD, #f, t, offsetof(lf_hazard_desc, f), __VA_ARGS__}
#define KS(f, t, ...) {S_ENSEMBLE, #f, t, offsetof(lf_ensemble_desc, f), __VA_ARGS__}
#define KD(f, t, ...) {S_EDIT, #f, t, offsetof(lf_scene_edit, edit.f), __VA_ARGS__}
#define KC(f, t, ...) {S_VCHANGE, #f, t, offsetof(lf_scene_vent_change, f), __VA_ARGS__}
#define KI(f, t, ...) {S_INITIAL, #f, t, offsetof(lf_initial_desc, f), __VA_ARGS__}

static const double default_output_times[] = {600.0, 1800.0, 3600.0};

static const keydef keys[] = {
    KT(source, V_SOURCE, .def = LF_TERRAIN_VOLCANO,
       .doc = "`flat`, `plane`, `volcano` (built in, see [Terrains](#terrains)), or a path to a "
              "`.png` or `.asc` file (case-insensitive extension), or with GDAL a GeoTIFF or any "
              "single-band raster GDAL reads ([GeoTIFF](#geotiff-and-other-gdal-rasters)). In a "
              "scene file a relative "
              "path is relative to the scene file's directory; in `--set` it is relative to the "
              "current directory. A path may be written in double quotes."),
    KT(size_m, V_SIZE2, .def = 400, GT(0), .when = W_PROCEDURAL, .unit = "m",
       .doc = "extent in x and y, for flat / plane / volcano. The grid has "
              "`round(size / cell_m)` cells per side.",
       .also = "2 to 16384 cells per side"),
    KT(cell_m, V_NUM, .def = 1, GT(0), .when = W_PROCEDURAL, .unit = "m",
       .doc = "grid spacing of flat / plane / volcano; for a PNG, metres per pixel. An `.asc` "
              "file has its own `cellsize`, a GeoTIFF its geotransform's (a raster without one "
              "takes this key). For a file terrain, if the key is not given (or is 0), the "
              "PNG's sidecar `cell_size_m` is used, else 1.",
       .also = "a file terrain: ≥ 0"),
    KT(slope_deg, V_NUM, .def = 0, IN_CO(0, 90), .when = W_PLANE, .unit = "°",
       .doc = "plane: inclination."),
    KT(downhill_azimuth_deg, V_NUM, .def = 0, ANY, .when = W_PLANE, .unit = "°",
       .doc = "plane: direction of steepest descent, counter-clockwise from east: 0 = +x "
              "(east), 90 = +y (north)."),
    KT(elevation_unit_m, V_NUM, .def = 1, GE(0), .when = W_FILE, .unit = "m",
       .doc = "PNG: metres per grey level. If not given (or 0), the sidecar's `height_unit_m`, "
              "else 1."),
    KT(elevation_offset_m, V_NUM, .def = 0, ANY, .when = W_FILE, .unit = "m",
       .doc = "PNG: elevation of grey level 0."),
    KT(reproject, V_REPROJ, .def = LF_REPROJECT_NONE, .when = W_FILE,
       .doc = "a DEM whose CRS is geographic (degrees, e.g. WGS 84): `none` refuses it (its "
              "cells are not metres); `utm` warps it through GDAL (bilinear) to the UTM zone of "
              "its centre, on its own datum, with square cells. A projected DEM, or one without "
              "a CRS, is read as is. See [Geographic DEMs](#geographic-dems).",
       .also = "`utm` needs a build with GDAL and a DEM GDAL reads (not a PNG)"),

    KV(x_m, V_NUM, .def = 200, ANY, .unit = "m", .doc = "vent centre, x (east), terrain-local.",
       .also = "inside the terrain"),
    KV(y_m, V_NUM, .def = 200, ANY, .unit = "m", .doc = "vent centre, y (north), terrain-local.",
       .also = "inside the terrain"),
    KV(easting_m, V_NUM, .def = 0, ANY, .fl = NO_DEF, .unit = "m",
       .doc = "vent centre, easting in the terrain's CRS (after `reproject = utm`, its UTM zone's), "
              "instead of `x_m`: `x_m = easting_m − xll`, the terrain's south-west corner "
              "([Vents in the DEM's coordinates](#vents-in-the-dems-coordinates)).",
       .also = "with `northing_m`, not with `x_m` or `y_m`; a georeferenced terrain; inside it"),
    KV(northing_m, V_NUM, .def = 0, ANY, .fl = NO_DEF, .unit = "m",
       .doc = "vent centre, northing in the terrain's CRS, instead of `y_m`: `y_m = northing_m − yll`.",
       .also = "with `easting_m`, not with `x_m` or `y_m`; a georeferenced terrain; inside it"),
    KV(radius_m, V_NUM, .def = 5, GT(0), .unit = "m", .doc = "vent radius (a disc).",
       .also = "not larger than the terrain"),
    KV(shape, V_VSHAPE, .def = LF_VENT_DISC,
       .doc = "`disc`: particles emerge in the disc of `radius_m` about the centre; `fissure`: along the "
              "polyline `points_m`, in a band `width_m` wide, the rate spread along it in proportion to "
              "length ([Fissure vents](#fissure-vents)).",
       .also = "`fissure`: `points_m` or `points_crs_m`, no `x_m` / `y_m` / `easting_m` / `northing_m`, no "
               "`volume_m3`"),
    {S_VENT, "points_m", V_VPOINTS, 0, .unit = "m",
     .doc = "a fissure's polyline, `x y, x y, ...` terrain-local; its length-weighted centroid becomes the "
            "vent's centre.",
     .also = "2 to 8 points, inside the terrain, no zero-length segment; only with `shape = fissure`"},
    {S_VENT, "points_crs_m", V_VPOINTS, 0, .unit = "m",
     .doc = "instead of `points_m`: the polyline as `easting northing, ...` in the terrain's CRS, made "
            "terrain-local as `easting_m` is.",
     .also = "as `points_m`; a georeferenced terrain"},
    KV(width_m, V_NUM, .def = 10, GE(0), .unit = "m",
       .doc = "a fissure's full width: particles emerge within `width_m / 2` of its polyline."),
    KV(volume_m3, V_NUM, .def = 0, GE(0), .unit = "m³",
       .doc = "if > 0: this volume is released at t = 0 as a uniform cylinder of radius "
              "`radius_m`."),
    KV(rate_m3s, V_NUM, .def = 0, GE(0), .unit = "m³/s",
       .doc = "constant effusion rate between `start_s` and `stop_s`."),
    {S_VENT, "rate_table", V_RATE_TABLE, 0, .unit = "s : m³/s",
     .doc = "piecewise-linear effusion rate `t_s:rate_m3s, ...`; when given it replaces "
            "`rate_m3s`.",
     .also = "t ≥ 0 increasing, rate ≥ 0, at most 32 points"},
    KV(start_s, V_NUM, .def = 0, GE(0), .unit = "s", .doc = "effusion starts."),
    KV(stop_s, V_NUM_INF, .def = INFINITY, ANY, .unit = "s", .doc = "effusion stops.",
       .also = "≥ `start_s`"),
    KV(temperature_k, V_NUM, .def = 1420, GT_CAP(0, 5000), .unit = "K",
       .doc = "eruption temperature.", .also = "> `vft_c` with the vft model"),

    KL(density_kgm3, V_NUM, .def = 2700, GT_CAP(0, 1e5), .unit = "kg/m³", .doc = "lava density."),
    KL(viscosity_model, V_VISC, .def = LF_VISCOSITY_CONSTANT,
       .doc = "`constant`, `exponential` (μ = μ₀ exp(−b (T − T_ref)), Dragoni 1989), or `vft` "
              "(log10 μ = a + b / (T − c), Giordano et al. 2008). The temperature only changes "
              "with `thermal = on`."),
    KL(viscosity_pas, V_NUM, .def = 1000, GT_CAP(0, 1e15), .unit = "Pa s",
       .doc = "the constant viscosity, or μ₀ at the eruption temperature (exponential)."),
    KL(viscosity_b_per_k, V_NUM, .def = 0.04, GE_CAP(0, 10), .unit = "1/K",
       .doc = "exponential: b."),
    KL(viscosity_ref_k, V_NUM, .def = 0, GE_CAP(0, 5000), .unit = "K",
       .doc = "exponential: the temperature at which μ = `viscosity_pas`; 0 means the first "
              "vent's `temperature_k`."),
    KL(vft_a, V_NUM, .def = -4.7, ANY, .doc = "vft: a (μ in Pa s)."),
    KL(vft_b, V_NUM, .def = 5429.7, ANY, .unit = "K", .doc = "vft: b."),
    KL(vft_c, V_NUM, .def = 595.5, GE(0), .unit = "K", .doc = "vft: c."),
    KL(viscosity_max_pas, V_NUM, .def = 1e9, GT_CAP(0, 1e20), .unit = "Pa s",
       .doc = "upper cap on the viscosity.", .also = "≥ `viscosity_pas` unless vft"),
    KL(yield_strength_pa, V_NUM, .def = 0, GE_CAP(0, 1e9), .unit = "Pa",
       .doc = "Bingham yield strength τ_y: no flow where the basal stress ρ g h \\|∇S\\| ≤ τ_y, "
              "and the plug-flow factor 1 − 3ξ/2 + ξ³/2 (ξ = τ_y / stress) above it, in every "
              "velocity model."),

    KH(ambient_k, V_NUM, .def = 300, GE_CAP(0, 5000), .unit = "K",
       .doc = "air temperature (radiation and convection sink); 0 K gives the radiative "
              "closed form."),
    KH(ground_k, V_NUM, .def = 300, GE_CAP(0, 5000), .unit = "K", .doc = "ground temperature."),
    KH(specific_heat_jkgk, V_NUM, .def = 1150, GT(0), .unit = "J/(kg K)",
       .doc = "lava specific heat."),
    KH(emissivity, V_NUM, .def = 0.95, IN(0, 1),
       .doc = "radiative emissivity of the lava surface."),
    KH(convection_wm2k, V_NUM, .def = 20, GE_CAP(0, 1e6), .unit = "W/(m² K)",
       .doc = "air convection coefficient."),
    KH(ground_conductivity_wmk, V_NUM, .def = 2, GE_CAP(0, 1e4), .unit = "W/(m K)",
       .doc = "conduction to the ground: with `crust = on` through the lava's basal boundary "
              "layer and the ground's own, otherwise across the lava thickness, k (T − T_ground) / h."),
    KH(lava_conductivity_wmk, V_NUM, .def = 1.5, GE_CAP(0, 1e4), .unit = "W/(m K)",
       .doc = "lateral conduction between particles (an SPH Laplacian), and with `crust = on` "
              "the crust's conductivity (κ = k / ρ c_p sets its growth)."),
    KH(crust, V_BOOL, .def = 1,
       .doc = "`on`: radiation and convection leave from the surface of a conductive crust, and "
              "conduction to the ground crosses a basal layer, both growing as √(π κ t) with the "
              "lava's age t since emission, while the core's temperature sets the viscosity "
              "([METHOD.md](METHOD.md) §5). `off`: every loss leaves from the depth-averaged "
              "temperature (a 2 m layer at 1360 K radiates 1.75·10⁵ W/m²)."),
    KH(solidus_k, V_NUM, .def = 1270, GT_CAP(0, 5000), .unit = "K",
       .doc = "with `solidify = on`, a particle that cools below this joins the terrain."),

    KN(particle_spacing_m, V_NUM, .def = 1, GT(0), .unit = "m",
       .doc = "particle spacing: sets the particle volume and the reference kernel radius.",
       .also = "≤ the smaller terrain side"),
    KN(particle_height_m, V_NUM, .def = 1, GT_CAP(0, 1000), .unit = "m",
       .doc = "effusion: each new particle has volume `spacing² × particle_height_m`."),
    KN(kernel_radius_factor, V_NUM, .def = 2, GT_CAP(0, 100),
       .doc = "η: kernel radius `l_i = η √(V_i / h_i)`."),
    KN(kernel_growth_max, V_NUM, .def = 8, GE_CAP(1, 100),
       .doc = "cap: `l_i ≤ kernel_growth_max × η × spacing`; 1 keeps every kernel at "
              "`η × spacing` or below."),
    KN(thickness_correction, V_BOOL, .def = 1,
       .doc = "`on`: the thickness sum takes ε(η) V_i W(0, l_i) off its own term, ε the excess of "
              "the Wendland sum on a hexagonal lattice (0.0716 at η = 2), so a uniform layer's "
              "thickness is exact and the errors fall with the spacing ([METHOD.md](METHOD.md) §2). "
              "`off`: the plain sum, 4.0 % thick on a lattice at η = 2."),
    KN(well_balanced, V_BOOL, .def = 1,
       .doc = "`on`: at a shore (a flow's edge where the bed a kernel radius out rises above the "
              "lava's surface) the bed's slope takes the same edge normalisation as the thickness "
              "gradient's plain sum, so a pool at rest is level up to its shore; fronts and flanks "
              "that run down or across a slope keep the full slope ([METHOD.md](METHOD.md) §2). "
              "`off`: the terrain's slope everywhere (a pond then stops short of its shore and "
              "stands 1.9 % of its depth high at 1 m spacing)."),
    KN(velocity_model, V_VEL, .def = LF_VELOCITY_GREEN,
       .doc = "`local` (lubrication, u = −ρ g h² ∇S / 3μ), `green` (Shepard-normalised K0 "
              "Green's kernel), `green_series` (the two-term K0 series), `explicit` (inertial "
              "shallow water with explicit viscosity)."),
    KN(shape_factor, V_NUM, .def = 2.5, GT_CAP(0, 100),
       .doc = "β, the velocity profile's shape factor ([METHOD.md](METHOD.md) §3)."),
    KN(cfl, V_NUM, .def = 0.25, IN_OC(0, 1),
       .doc = "fraction of the advective and diffusive time-step bounds."),
    KN(max_dt_s, V_NUM, .def = 10, GT(0), .unit = "s",
       .doc = "upper bound on one time step. On slow, very viscous lava the step (explicit, implicit "
              "or `auto`) is this cap, not its bounds: a pile of 10⁸ Pa s took 8640 steps for a day at 10 s, "
              "185 at 600 s with its thickness within 0.7 % "
              "([BENCHMARKS.md](BENCHMARKS.md#a-slow-pile-and-max_dt_s)); effusion emits Q dt of lava in one step."),
    KN(fixed_dt_s, V_NUM, .def = 0, GE(0), .unit = "s",
       .doc = "if > 0, every step takes this dt and the adaptive bounds are ignored: for "
              "stability studies (`lavaflow-bench`), not for production runs. 0: off."),
    KN(fixed_steps, V_BOOL, .def = 0,
       .doc = "with `fixed_dt_s` > 0: every step takes exactly `fixed_dt_s` and none is shortened to "
              "land on a frame's, output's or `lf_sim_advance_to`'s time; a step runs only when it "
              "ends by the target (within 1 % of a step), so the run's steps do not depend on frame "
              "rates or output times (a target between steps is reached at the step before it). "
              "For games that must agree across machines.",
       .also = "needs `fixed_dt_s` > 0"),
    KN(max_particles, V_COUNT, .def = 1000000, GE(1),
       .doc = "particle cap; volume that cannot be emitted is counted in `capped_m3`."),
    KN(integrator, V_INTEG, .def = LF_INTEGRATOR_AUTO,
       .doc = "`auto` (each step explicit while the explicit bound is at least `auto_switch_ratio` "
              "of the implicit step's, else implicit; chosen on the GPU from the step's bounds), "
              "`implicit` (the velocity solved implicitly by preconditioned CG, the step bounded by "
              "`cfl` × l / \\|u\\| and `max_dt_s` only; a solve that does not converge is redone "
              "at half the step) or `explicit` (every step within the diffusive bound l² / D). "
              "With `velocity_model = green_series` or `explicit`, unset or `auto`: `explicit`.",
       .also = "`implicit` needs `velocity_model = local` or `green`"),
    KN(implicit_tolerance, V_NUM, .def = 1e-3, IN_OC(0, 1),
       .doc = "implicit: relative preconditioned residual \\|M⁻¹(A u − u_explicit)\\| / \\|M⁻¹u_explicit\\| "
              "at which the velocity solve stops, the denominator at least √N × 0.1 l / dt "
              "(docs/METHOD.md §8)."),
    KN(implicit_max_iterations, V_COUNT, .def = 80, IN(1, LF_MAX_IMPLICIT_ITERATIONS),
       .doc = "implicit: CG iterations (one operator application each) recorded per step (those "
              "after convergence dispatch nothing); a solve not converged by then is redone at half the step."),
    KN(auto_switch_ratio, V_NUM, .def = 0.5, IN_OC(0, 1),
       .doc = "auto: a step is explicit when the explicit bound (advective and diffusive) is at "
              "least this fraction of the dt the implicit step would take (the last implicit "
              "step's bound, or the explicit velocity's advective bound after an explicit one); 0.5 "
              "measured on lavapipe ([BENCHMARKS.md](BENCHMARKS.md#explicit-against-implicit))."),

    KE(thermal, V_BOOL, .def = 0,
       .doc = "cooling by radiation, convection, conduction to the ground and between "
              "particles; with it the viscosity follows the temperature. Off: the temperature "
              "stays at the vent's."),
    KE(solidify, V_BOOL, .def = 0,
       .doc = "lava below `solidus_k` joins the terrain: its volume is added to the heightmap "
              "over its footprint and later lava flows over it.",
       .also = "needs `thermal = on`"),

    KR(end_s, V_NUM, .def = 3600, GE(0), .unit = "s", .doc = "simulated duration."),
    {S_RUN, "output_times_s", V_TIMES, 0, .unit = "s",
     .doc = "times at which outputs are written.",
     .also = "increasing, each in [0, `end_s`], 1 to 256"},
    KR(output_every_s, V_NUM, .def = 0, GE(0), .unit = "s",
       .doc = "if > 0, replaces the list: outputs at every multiple of it below `end_s`, and "
              "at `end_s`. 0: off.",
       .also = "at most 100000 outputs"),
    KR(stop_when_still, V_SIZE2, .def = 0, GE(0), .unit = "m/s, s",
       .doc = "`SPEED DURATION`: once every vent has stopped emitting, the run ends when the lava's "
              "largest speed has stayed below `SPEED` for `DURATION` (the maps then show where the "
              "flow froze; `end_s` stays the cap). The speed is reduced on the GPU each step "
              "([Runs ended by the lava](#runs-ended-by-the-lava)). `0 0`: off.",
       .also = "both > 0, or both 0"),
    KR(grid_format, V_GRIDFMT, .def = LF_GRID_FORMAT_ASC,
       .doc = "file format of every grid output: `asc` (ESRI ASCII, `NAME.asc`) or `tif` "
              "(Float32 GeoTIFF, `NAME.tif`, with the terrain's CRS and geotransform; see "
              "[GeoTIFF outputs](#geotiff-outputs)).",
       .also = "`tif` needs a build with GDAL"),

    KZ(outputs, V_BOOL, .def = 0,
       .doc = "per-run hazard fields: `arrival_s.asc`, `max_thickness_m.asc` and `inundated.asc` "
              "at the end of the run ([Hazard outputs](#hazard-outputs)). Off: no hazard pass runs "
              "and no hazard buffer is allocated."),
    KZ(threshold_m, V_NUM, .def = 0.1, GT(0), .unit = "m",
       .doc = "lava thicker than this has arrived at a cell (arrival and inundation)."),
    KZ(interval_s, V_NUM, .def = 60, GT(0), .unit = "s",
       .doc = "hazard sampling period: the fields are sampled at every multiple of it and at "
              "every output time, so an arrival time is late by less than this.",
       .also = "at most 1000000 samples up to `end_s`"),

    KS(members, V_COUNT, .def = 20, IN(1, 100000),
       .doc = "ensemble members (`lavaflow ensemble --members` overrides it)."),
    KS(seed, V_COUNT, .def = 1, ANY,
       .doc = "seed of the members' random streams (`--seed` overrides it): the same seed gives "
              "the same members and maps."),
    {S_ENSEMBLE, "vents", V_POINTS, 0, .unit = "m",
     .doc = "candidate vent positions `x:y, ...` (as `coordinates` says); each member moves the first vent to one "
            "of the candidates (this list and `grid_*`), drawn uniformly. No candidates: the "
            "vent stays where the scene puts it.",
     .also = "at most 256, inside the terrain"},
    {S_ENSEMBLE, "vent_raster", V_PATH, offsetof(lf_ensemble_desc, vent_raster),
     .doc = "a vent-opening probability map instead of the candidates: weights ≥ 0 (NODATA: 0) on "
            "the terrain's grid (`.asc`, `.png`, or what GDAL reads), or with GDAL on a grid and CRS "
            "of its own, resampled onto the terrain's ([Vent-opening probability "
            "maps](#vent-opening-probability-maps)); each member's vent lies in a terrain cell drawn "
            "with probability proportional to its weight, uniformly within it. A relative path is "
            "relative to the scene file.",
     .also = "not with `vents` or `grid_n`; without GDAL the terrain's grid; weights ≥ 0, not all 0 on the terrain"},
    KS(coordinates, V_COORD, .def = LF_COORDINATES_LOCAL,
       .doc = "how `vents`, `grid_min_m` and `grid_max_m` are read: `local`, terrain-local x y (metres "
              "from the terrain's south-west corner); `crs`, easting northing in the terrain's CRS, "
              "made terrain-local by subtracting its corner `xll yll` "
              "([Vents in the DEM's coordinates](#vents-in-the-dems-coordinates)).",
       .also = "`crs` needs a georeferenced terrain"),
    KS(grid_min_m, V_SIZE2, .def = 0, ANY, .unit = "m",
       .doc = "a grid of candidate vents: its south-west point (x y, or easting northing)."),
    KS(grid_max_m, V_SIZE2, .def = 0, ANY, .unit = "m",
       .doc = "the grid's north-east point (x y, or easting northing)."),
    KS(grid_n, V_SIZE2, .def = 0, IN(0, 1000),
       .doc = "points per axis of the grid (x y, whole numbers); 0: no grid. One point on an "
              "axis sits at its minimum.",
       .also = "whole numbers; the grid inside the terrain"),
    KI(thickness, V_PATH,
       .doc = "lava present at t = 0: a thickness grid (`.asc`, or what GDAL reads), in metres, placed on the "
              "terrain by its georeference (its south-west corner against the terrain's) and seeded as "
              "particles that hold its integral exactly ([Initial lava](#initial-lava)). NODATA and 0: no "
              "lava. A relative path is relative to the scene file; \"\": none.",
       .also = "values ≥ 0, not all 0; lava only on the terrain"),
    KI(temperature_k, V_NUM, .def = 0, GE_CAP(0, 5000), .unit = "K",
       .doc = "the initial lava's temperature; 0: the first vent's `temperature_k` (no vent: that key's "
              "default)."),
    {S_ENSEMBLE, "rate_m3s", V_DIST, offsetof(lf_ensemble_desc, rate_m3s), .unit = "m³/s",
     .doc = "the first vent's effusion rate: a number, `uniform A B` "
            "or `lognormal MEDIAN SIGMA` (σ of the natural log). A vent with a `rate_table` keeps its "
            "curve, scaled so that its peak is the rate drawn ([Rate curves in "
            "ensembles](#rate-curves-in-ensembles)). Not given: the vent's own.",
     .also = "values ≥ 0; lognormal median > 0; a `rate_table` with a rate > 0"},
    {S_ENSEMBLE, "duration_s", V_DIST, offsetof(lf_ensemble_desc, duration_s), .unit = "s",
     .doc = "the first vent's effusion duration: `stop_s = start_s + duration`; a `rate_table`'s times "
            "are stretched about `start_s` so that its last point falls at `start_s + duration`. "
            "Same forms.",
     .also = "values ≥ 0; a `rate_table` whose last time is after `start_s`"},
    {S_ENSEMBLE, "viscosity_pas", V_DIST, offsetof(lf_ensemble_desc, viscosity_pas),
     .unit = "Pa s",
     .doc = "`[lava] viscosity_pas` (`viscosity_max_pas` is raised to it where lower). Same "
            "forms.",
     .also = "values > 0"},
    {S_ENSEMBLE, "fissure_azimuth_deg", V_DIST, offsetof(lf_ensemble_desc, fissure_azimuth_deg), .unit = "°",
     .doc = "the first vent a fissure: its azimuth (first to last point, clockwise from north), the polyline "
            "turned about its centre. Same forms. Not given: the scene's "
            "([Fissures in ensembles](#fissures-in-ensembles)).",
     .also = "the first vent has `shape = fissure`"},
    {S_ENSEMBLE, "fissure_length_m", V_DIST, offsetof(lf_ensemble_desc, fissure_length_m), .unit = "m",
     .doc = "the first vent a fissure: its length along the polyline, scaled about its centre. Same forms.",
     .also = "values > 0; the first vent has `shape = fissure`; the fissure inside the terrain"},
    KS(terrain_sigma_m, V_NUM, .def = 0, GE_CAP(0, 1000), .unit = "m",
       .doc = "DEM uncertainty: each member's terrain plus a spatially correlated Gaussian field of this "
              "standard deviation, seeded by the member ([Terrain uncertainty in "
              "ensembles](#terrain-uncertainty-in-ensembles)). 0: the scene's terrain."),
    KS(terrain_correlation_m, V_NUM, .def = 100, GT_CAP(0, 1e6), .unit = "m",
       .doc = "the field's correlation length: its correlation exp(−(r / L)²) falls to 1/e at r = L. "
              "Making a member's field takes (nx + 3 L / cell) × (ny + 3 L / cell) floats of noise.",
       .also = "at most 2730 terrain cells (with `terrain_sigma_m` > 0)"),
    {S_ENSEMBLE, "exceed_thickness_m", V_LEVELS, offsetof(lf_ensemble_desc, exceed_thickness_m),
     .unit = "m",
     .doc = "thicknesses x, `x, x, ...`: for each, the map `p_thickness_gt_X` of the fraction of "
            "members whose maximum thickness at the cell exceeds x ([Ensembles](#ensembles)).",
     .also = "at most 16, ≥ 0, increasing"},
    {S_ENSEMBLE, "arrival_within_s", V_LEVELS, offsetof(lf_ensemble_desc, arrival_within_s),
     .unit = "s",
     .doc = "times T, `T, T, ...`: for each, the map `p_arrival_le_T` of the fraction of members "
            "whose lava arrives at the cell by T.",
     .also = "at most 16, ≥ 0, increasing"},
    {S_ENSEMBLE, "outline_levels", V_LEVELS, offsetof(lf_ensemble_desc, outline_levels),
     .doc = "probabilities p, `p, p, ...`: the merge writes `outlines.geojson`, for each p the "
            "polygons of the cells where `probability` ≥ p, in the DEM's CRS "
            "([Iso-probability outlines](#iso-probability-outlines)); needs a build with GDAL.",
     .also = "at most 16, in (0, 1], increasing"},

    {S_EDIT, "at_s", V_NUM, offsetof(lf_scene_edit, at_s), .def = 0, GE(0), .unit = "s",
     .doc = "simulated time of the edit: a run stops there and applies it (an edit at an "
            "output time shows in that output)."},
    KD(shape, V_ESHAPE, .def = 1 + LF_EDIT_DISC,
       .doc = "`disc` (centre and `radius_m`), `box` (centre, `length_m` along the axis at "
              "`angle_deg`, `width_m` across) or `line` (a polyline of `width_m` through "
              "`points_m`)."),
    KD(points_m, V_EPOINTS, .unit = "m",
       .doc = "terrain-local `x y` pairs, comma-separated: the centre of a disc or box, the "
              "vertices of a line. Parts outside the terrain are clipped.",
       .also = "disc and box: 1 point; line: 2 to 16"),
    KD(radius_m, V_NUM, .def = 5, GE(0), .unit = "m", .doc = "disc: radius."),
    KD(width_m, V_NUM, .def = 4, GE(0), .unit = "m", .doc = "line: full width; box: across its axis."),
    KD(length_m, V_NUM, .def = 10, GE(0), .unit = "m", .doc = "box: along its axis."),
    KD(angle_deg, V_NUM, .def = 0, ANY, .unit = "°",
       .doc = "box: its axis, counter-clockwise from east (+x)."),
    KD(op, V_EOP, .def = 1 + LF_EDIT_RAISE,
       .doc = "`raise` or `lower` by `height_m`; `set` to the elevation `height_m`; `carve` "
              "down to it where higher; `build` up to it where lower."),
    KD(height_m, V_NUM, .def = 1, ANY, .unit = "m",
       .doc = "raise / lower: the amount; set / carve / build: the elevation."),
    KD(falloff_m, V_NUM, .def = 0, GE(0), .unit = "m",
       .doc = "a band outside the shape over which the change fades out (weight 1 − "
              "smoothstep(0, falloff_m, d) at distance d); 0: a sharp edge."),

    KC(at_s, V_NUM, .def = 0, GE(0), .unit = "s",
       .doc = "simulated time of the change: a run stops there and applies it."),
    KC(vent, V_COUNT, .def = 0, GE(0),
       .doc = "the vent it changes: its index in scene order, 0 for the first `[vent]`.",
       .also = "less than the number of vents"),
    KC(on, V_BOOL, .def = 1, .doc = "`off`: the vent emits nothing more (its lava stays, and in the ledger)."),
    KC(x_m, V_NUM, .def = -1, ANY, .unit = "m", .doc = "the vent's new centre; below 0: it stays."),
    KC(y_m, V_NUM, .def = -1, ANY, .unit = "m", .doc = "the vent's new centre; below 0: it stays."),
    KC(radius_m, V_NUM, .def = -1, ANY, .unit = "m", .doc = "its new radius; below 0: it stays."),
    KC(rate_m3s, V_NUM, .def = -1, ANY, .unit = "m³/s",
       .doc = "a constant effusion rate from `at_s` on (replacing its `rate_m3s` or `rate_table`); "
              "below 0: the rate or schedule it has."),
    KC(temperature_k, V_NUM, .def = -1, ANY, .unit = "K", .doc = "its new eruption temperature; below 0: it stays."),
};
#define N_KEYS ((int)LF_ARRAY_LEN(keys))

static const char *const *enum_names(enum vtype t, int *n)
{
    switch (t) {
    case V_SOURCE: *n = (int)LF_ARRAY_LEN(source_names); return source_names;
    case V_VISC: *n = (int)LF_ARRAY_LEN(visc_names); return visc_names;
    case V_VEL: *n = (int)LF_ARRAY_LEN(vel_names); return vel_names;
    case V_INTEG: *n = (int)LF_ARRAY_LEN(integ_names); return integ_names;
    case V_GRIDFMT: *n = (int)LF_ARRAY_LEN(gridfmt_names); return gridfmt_names;
    case V_ESHAPE: *n = (int)LF_ARRAY_LEN(eshape_names); return eshape_names;
    case V_EOP: *n = (int)LF_ARRAY_LEN(eop_names); return eop_names;
    case V_REPROJ: *n = (int)LF_ARRAY_LEN(reproj_names); return reproj_names;
    case V_COORD: *n = (int)LF_ARRAY_LEN(coord_names); return coord_names;
    case V_VSHAPE: *n = (int)LF_ARRAY_LEN(vshape_names); return vshape_names;
    default: *n = 0; return NULL;
    }
}

/* Writes key kd's default into base, the section's struct. */
static void set_default(const keydef *kd, void *base)
{
    void *field = (char *)base + kd->off;
    switch (kd->type) {
    case V_NUM:
    case V_NUM_INF: *(double *)field = kd->def; break;
    case V_BOOL: *(bool *)field = kd->def != 0; break;
    case V_COUNT: *(uint32_t *)field = (uint32_t)kd->def; break;
    case V_SIZE2: ((double *)field)[0] = ((double *)field)[1] = kd->def; break;
    case V_SOURCE: *(lf_terrain_source *)field = (lf_terrain_source)kd->def; break;
    case V_VISC: *(lf_viscosity_model *)field = (lf_viscosity_model)kd->def; break;
    case V_VEL: *(lf_velocity_model *)field = (lf_velocity_model)kd->def; break;
    case V_INTEG: *(lf_integrator *)field = LF_INTEGRATOR_DEFAULT; break; /* kd->def where the velocity model has it (lf_scene_resolve) */
    case V_GRIDFMT: *(lf_grid_format *)field = (lf_grid_format)kd->def; break;
    case V_REPROJ: *(lf_reproject *)field = (lf_reproject)kd->def; break;
    case V_COORD: *(lf_coordinates *)field = (lf_coordinates)kd->def; break;
    case V_VSHAPE: *(lf_vent_shape *)field = (lf_vent_shape)kd->def; break;
    case V_VPOINTS: ((lf_vent_desc *)base)->n_points = 0, ((lf_vent_desc *)base)->crs_points = false; break;
    case V_RATE_TABLE: ((lf_vent_desc *)base)->n_rate_points = 0; break;
    case V_POINTS: ((lf_ensemble_desc *)base)->n_vents = 0; break;
    case V_DIST: *(lf_distribution *)field = (lf_distribution){LF_DIST_FIXED, 0, 0}; break;
    case V_PATH: ((char *)field)[0] = '\0'; break;
    case V_ESHAPE: *(lf_edit_shape *)field = (lf_edit_shape)(kd->def - 1); break;
    case V_EOP: *(lf_edit_op *)field = (lf_edit_op)(kd->def - 1); break;
    case V_EPOINTS: ((lf_scene_edit *)base)->edit.n_points = 0; break;
    case V_LEVELS: ((lf_level_list *)field)->n = 0; break;
    case V_TIMES: {
        lf_run_desc *run = base;
        run->n_output_times = (int)LF_ARRAY_LEN(default_output_times);
        for (int i = 0; i < run->n_output_times; i++)
            run->output_times_s[i] = default_output_times[i];
        break;
    }
    }
}

static void section_defaults(enum section sec, void *base)
{
    for (int k = 0; k < N_KEYS; k++)
        if (keys[k].sec == sec)
            set_default(&keys[k], base);
}

/* ---------------------------------------------------------------- defaults */

static void vent_defaults(lf_vent_desc *v, const char *name)
{
    memset(v, 0, sizeof *v);
    snprintf(v->name, sizeof v->name, "%s", name ? name : "");
    section_defaults(S_VENT, v);
}

/* The repeatable named sections besides [vent]: [edit NAME] and
 * [vent_change NAME], each an array in lf_scene with a count and a name. */
typedef struct named {
    char *items;
    size_t stride, name_off;
    int *count, max;
} named;

static bool named_of(lf_scene *s, int sec, named *out)
{
    if (sec == S_EDIT)
        *out = (named){ (char *)s->edits, sizeof s->edits[0], offsetof(lf_scene_edit, name), &s->n_edits, LF_MAX_EDITS };
    else if (sec == S_VCHANGE)
        *out = (named){ (char *)s->vent_changes, sizeof s->vent_changes[0], offsetof(lf_scene_vent_change, name),
                        &s->n_vent_changes, LF_MAX_VENT_CHANGES };
    else
        return false;
    return true;
}

static char *named_name(const named *n, int i)
{
    return n->items + (size_t)i * n->stride + n->name_off;
}

/* A new item of a named section, at its defaults. */
static int named_add(const named *n, int sec, const char *name)
{
    int i = (*n->count)++;
    void *item = n->items + (size_t)i * n->stride;
    memset(item, 0, n->stride);
    snprintf(named_name(n, i), 64, "%s", name ? name : "");
    section_defaults((enum section)sec, item);
    return i;
}

void lf_scene_defaults(lf_scene *s)
{
    if (!s)
        return; /* the library never crashes on a NULL argument */
    memset(s, 0, sizeof *s);
    section_defaults(S_TERRAIN, &s->terrain);
    section_defaults(S_LAVA, &s->lava);
    section_defaults(S_THERMAL, &s->thermal);
    section_defaults(S_NUMERICS, &s->numerics);
    section_defaults(S_EFFECTS, &s->effects);
    section_defaults(S_RUN, &s->run);
    section_defaults(S_HAZARD, &s->hazard);
    section_defaults(S_ENSEMBLE, &s->ensemble);
    section_defaults(S_INITIAL, &s->initial);
}

static int find_section(const char *name)
{
    for (int i = 0; i < S_COUNT; i++)
        if (!strcmp(name, section_names[i]))
            return i;
    return -1;
}

static int find_key(int sec, const char *key)
{
    for (int i = 0; i < N_KEYS; i++)
        if ((int)keys[i].sec == sec && !strcmp(keys[i].key, key))
            return i;
    return -1;
}

static int key_index(int sec, const char *key)
{
    int k = find_key(sec, key);
    return k < 0 ? 0 : k; /* only used with names from the table */
}

/* ---------------------------------------------------------------- parser state */

typedef struct parser {
    lf_scene *scene;
    const char *file;        /* as the user spelled it, for messages */
    char dir[LF_PATH_MAX];   /* directory that relative paths resolve against; "" = cwd */
    int line;
    int section_line[S_COUNT]; /* first line of each non-vent, non-edit section, 0 = not seen */
    int sec, vent;             /* current section and vent or edit index */
    int key_line[N_KEYS];      /* line of each key in the current section instance */
    bool set[N_KEYS];          /* key given anywhere (file or --set) */
    unsigned char vent_pos[LF_MAX_VENTS]; /* each vent's POS_* keys given (file or --set) */
    char *err;
    size_t err_len;
} parser;

/* ---------------------------------------------------------------- string helpers */

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

static bool ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return false;
    return *a == *b;
}

/* "a, b or c" from names[1..n-1] (names[0] is the DEFAULT alias). */
static void join_names(const char *const *names, int n, const char *last, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 1; i < n && used < len; i++) {
        const char *sep = i == 1 ? "" : i == n - 1 ? last : ", ";
        int w = snprintf(buf + used, len - used, "%s%s", sep, names[i]);
        if (w < 0)
            break;
        used += (size_t)w;
    }
}

/* 0: ok, 1: not a number, 2: not finite (or NaN). */
static int parse_number(const char *s, bool allow_inf, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0')
        return 1;
    if (isnan(v) || (isinf(v) && (!allow_inf || v < 0)))
        return 2;
    *out = v;
    return 0;
}

/* ---------------------------------------------------------------- value parsing */

/* `where` is "FILE:LINE: [section] key" or "--set section.key". */
#define FAIL(p, ...) lf_fail((p)->err, (p)->err_len, LF_ERROR_PARSE, __VA_ARGS__)

static lf_result number_or_fail(parser *p, const char *where, const char *s, bool allow_inf,
                                double *out)
{
    int r = parse_number(s, allow_inf, out);
    if (r == 1)
        return FAIL(p, "%s: not a number: '%s'", where, s);
    if (r == 2)
        return FAIL(p, "%s: must be a finite number: '%s'", where, s);
    return LF_SUCCESS;
}

/* Splits s in place at commas into at most max trimmed items; empty items are an error. */
static int split_commas(char *s, char **items, int max)
{
    int n = 0;
    for (;;) {
        char *comma = strchr(s, ',');
        if (comma)
            *comma = '\0';
        if (n == max)
            return -1;
        items[n] = trim(s);
        if (!items[n][0])
            return -2;
        n++;
        if (!comma)
            return n;
        s = comma + 1;
    }
}

static lf_result parse_bool(parser *p, const char *where, const char *v, bool *out)
{
    static const char *const yes[] = {"on", "true", "yes", "1"};
    static const char *const no[] = {"off", "false", "no", "0"};
    for (size_t i = 0; i < LF_ARRAY_LEN(yes); i++) {
        if (ieq(v, yes[i])) {
            *out = true;
            return LF_SUCCESS;
        }
        if (ieq(v, no[i])) {
            *out = false;
            return LF_SUCCESS;
        }
    }
    return FAIL(p, "%s: expected on or off, got '%s'", where, v);
}

static lf_result parse_source(parser *p, const char *where, char *v, bool from_file,
                              lf_terrain_desc *t)
{
    for (int i = 1; i < (int)LF_ARRAY_LEN(source_names); i++) {
        if (ieq(v, source_names[i])) {
            t->source = (lf_terrain_source)i;
            return LF_SUCCESS;
        }
    }
    /* Allow a quoted path, e.g. one with spaces. */
    size_t n = strlen(v);
    if (n >= 2 && v[0] == '"' && v[n - 1] == '"') {
        v[n - 1] = '\0';
        v++;
    }
    /* A name without a dot is a misspelt built-in; any file name with an
     * extension is left to lf_terrain_build, which knows what it reads. */
    const char *base = strrchr(v, '/');
    const char *dot = strrchr(base ? base + 1 : v, '.');
    if (!dot || !dot[1] || (!lf_have_gdal() && !lf_ends_with_ci(v, ".png") &&
                            !lf_ends_with_ci(v, ".asc") && !lf_ends_with_ci(v, ".tif") &&
                            !lf_ends_with_ci(v, ".tiff")))
        return FAIL(p, "%s: unknown terrain source '%s' (expected flat, plane, volcano, "
                       "or a .png, .asc or .tif file)", where, v);
    /* Scene-file paths are relative to the scene file; --set paths to the cwd. */
    int w;
    if (from_file && v[0] != '/' && p->dir[0])
        w = snprintf(t->path, sizeof t->path, "%s/%s", p->dir, v);
    else
        w = snprintf(t->path, sizeof t->path, "%s", v);
    if (w < 0 || (size_t)w >= sizeof t->path)
        return FAIL(p, "%s: path too long (limit %d bytes)", where, LF_PATH_MAX - 1);
    t->source = LF_TERRAIN_FILE;
    return LF_SUCCESS;
}

/* One "a:b" item of a list (what: its form for the error, "t_s:rate_m3s"). */
static lf_result parse_pair(parser *p, const char *where, char *item, const char *what, double *a, double *b)
{
    char *colon = strchr(item, ':');
    if (!colon)
        return FAIL(p, "%s: expected %s, got '%s'", where, what, item);
    *colon = '\0';
    lf_result r = number_or_fail(p, where, trim(item), false, a);
    return r ? r : number_or_fail(p, where, trim(colon + 1), false, b);
}

static lf_result parse_rate_table(parser *p, const char *where, char *v, lf_vent_desc *vent)
{
    char *items[LF_MAX_RATE_POINTS];
    int n = split_commas(v, items, LF_MAX_RATE_POINTS);
    if (n == -1)
        return FAIL(p, "%s: more than %d points", where, LF_MAX_RATE_POINTS);
    if (n < 0)
        return FAIL(p, "%s: empty entry (expected t_s:rate_m3s, ...)", where);
    for (int i = 0; i < n; i++) {
        double t, q;
        lf_result r = parse_pair(p, where, items[i], "t_s:rate_m3s", &t, &q);
        if (r)
            return r;
        if (i > 0 && !(t > vent->rate_t_s[i - 1]))
            return FAIL(p, "%s: times must increase (%g after %g)", where, t,
                        vent->rate_t_s[i - 1]);
        vent->rate_t_s[i] = t;
        vent->rate_q_m3s[i] = q;
    }
    vent->n_rate_points = n;
    return LF_SUCCESS;
}

static lf_result parse_points(parser *p, const char *where, char *v, lf_ensemble_desc *e)
{
    char *items[LF_MAX_ENSEMBLE_VENTS];
    int n = split_commas(v, items, LF_MAX_ENSEMBLE_VENTS);
    if (n == -1)
        return FAIL(p, "%s: more than %d vents", where, LF_MAX_ENSEMBLE_VENTS);
    if (n < 0)
        return FAIL(p, "%s: empty entry (expected x_m:y_m, ...)", where);
    for (int i = 0; i < n; i++) {
        lf_result r = parse_pair(p, where, items[i], "x_m:y_m", &e->vents_m[i][0], &e->vents_m[i][1]);
        if (r)
            return r;
    }
    e->n_vents = n;
    return LF_SUCCESS;
}

/* Map levels "x, x, ...": at most LF_MAX_ENSEMBLE_LEVELS numbers, strictly
 * increasing (the range is lf_scene_validate's). */
static lf_result parse_levels(parser *p, const char *where, char *v, lf_level_list *l)
{
    char *items[LF_MAX_ENSEMBLE_LEVELS];
    int n = split_commas(v, items, LF_MAX_ENSEMBLE_LEVELS);
    if (n == -1)
        return FAIL(p, "%s: more than %d values", where, LF_MAX_ENSEMBLE_LEVELS);
    if (n < 0)
        return FAIL(p, "%s: empty entry in the list", where);
    lf_level_list out = { n, { 0 } };
    for (int i = 0; i < n; i++) {
        lf_result r = number_or_fail(p, where, items[i], false, &out.v[i]);
        if (r)
            return r;
        if (i > 0 && !(out.v[i] > out.v[i - 1]))
            return FAIL(p, "%s: values must increase (%g after %g)", where, out.v[i], out.v[i - 1]);
    }
    *l = out;
    return LF_SUCCESS;
}

/* "x y, x y, ..." (edit.points_m, vent.points_m): at most max pairs, into
 * out[0..*n_out) (untouched on an error). */
#define MAX_XY_PAIRS (LF_MAX_EDIT_POINTS > LF_MAX_FISSURE_POINTS ? LF_MAX_EDIT_POINTS : LF_MAX_FISSURE_POINTS)
static lf_result parse_xy_pairs(parser *p, const char *where, char *v, int max, double (*out)[2], int *n_out)
{
    char *items[MAX_XY_PAIRS];
    int n = split_commas(v, items, max);
    if (n == -1)
        return FAIL(p, "%s: more than %d points", where, max);
    if (n < 0)
        return FAIL(p, "%s: empty entry in the list", where);
    double pts[MAX_XY_PAIRS][2];
    for (int i = 0; i < n; i++) {
        char *a = items[i], *b = a;
        while (*b && !isspace((unsigned char)*b))
            b++;
        if (!*b)
            return FAIL(p, "%s: expected 'x y', got '%s'", where, a);
        *b++ = '\0';
        b = trim(b);
        if (strpbrk(b, " \t"))
            return FAIL(p, "%s: expected 'x y', got '%s %s'", where, a, b);
        lf_result r = number_or_fail(p, where, a, false, &pts[i][0]);
        if (!r)
            r = number_or_fail(p, where, b, false, &pts[i][1]);
        if (r)
            return r;
    }
    memcpy(out, pts, (size_t)n * sizeof pts[0]);
    *n_out = n;
    return LF_SUCCESS;
}

/* "2.5", "uniform 1 5" or "lognormal 3 0.5" (spaces or commas between). */
static lf_result parse_dist(parser *p, const char *where, char *v, lf_distribution *d)
{
    char *tok[4];
    int n = 0;
    for (char *t = strtok(v, " \t,"); t; t = strtok(NULL, " \t,")) {
        if (n == 3)
            return FAIL(p, "%s: expected a number, uniform A B or lognormal MEDIAN SIGMA", where);
        tok[n++] = t;
    }
    lf_distribution out = {LF_DIST_UNIFORM, 0, 0};
    if (n == 1) {
        lf_result r = number_or_fail(p, where, tok[0], false, &out.a);
        if (r)
            return r;
        out.b = out.a; /* a fixed value: uniform over one point */
    } else if (n == 3 && (ieq(tok[0], "uniform") || ieq(tok[0], "lognormal"))) {
        out.kind = ieq(tok[0], "uniform") ? LF_DIST_UNIFORM : LF_DIST_LOGNORMAL;
        lf_result r = number_or_fail(p, where, tok[1], false, &out.a);
        if (!r)
            r = number_or_fail(p, where, tok[2], false, &out.b);
        if (r)
            return r;
    } else {
        return FAIL(p, "%s: expected a number, uniform A B or lognormal MEDIAN SIGMA, got '%s'", where,
                    n ? tok[0] : "");
    }
    *d = out;
    return LF_SUCCESS;
}

static lf_result parse_times(parser *p, const char *where, char *v, lf_run_desc *run)
{
    char *items[LF_MAX_OUTPUT_TIMES];
    int n = split_commas(v, items, LF_MAX_OUTPUT_TIMES);
    if (n == -1)
        return FAIL(p, "%s: more than %d times (use output_every_s)", where,
                    LF_MAX_OUTPUT_TIMES);
    if (n < 0)
        return FAIL(p, "%s: empty entry in the list", where);
    double t[LF_MAX_OUTPUT_TIMES];
    for (int i = 0; i < n; i++) {
        lf_result r = number_or_fail(p, where, items[i], false, &t[i]);
        if (r)
            return r;
        if (i > 0 && !(t[i] > t[i - 1]))
            return FAIL(p, "%s: times must increase (%g after %g)", where, t[i], t[i - 1]);
    }
    memcpy(run->output_times_s, t, (size_t)n * sizeof t[0]);
    run->n_output_times = n;
    run->output_every_s = 0.0; /* an explicit list replaces a period given earlier */
    return LF_SUCCESS;
}

/* A vent's centre: x_m / y_m (terrain-local) or easting_m / northing_m (the
 * terrain's CRS), one pair or the other. */
enum { POS_X = 1, POS_Y = 2, POS_E = 4, POS_N = 8, POS_LOCAL = POS_X | POS_Y, POS_CRS = POS_E | POS_N };

static unsigned pos_bit(const char *key)
{
    return !strcmp(key, "x_m") ? POS_X : !strcmp(key, "y_m") ? POS_Y : !strcmp(key, "easting_m") ? POS_E
         : !strcmp(key, "northing_m") ? POS_N : 0;
}

static const char *pos_key(unsigned bits)
{
    return bits & POS_X ? "x_m" : bits & POS_Y ? "y_m" : bits & POS_E ? "easting_m" : "northing_m";
}

/* Records that key kd of vent base was given; refuses the other pair. */
static lf_result vent_position_key(parser *p, const char *where, const keydef *kd, lf_vent_desc *v)
{
    unsigned bit = pos_bit(kd->key);
    if (!bit)
        return LF_SUCCESS;
    unsigned char *given = &p->vent_pos[v - p->scene->vents]; /* base of an S_VENT key: a vent of the scene */
    unsigned other = *given & (bit & POS_LOCAL ? POS_CRS : POS_LOCAL);
    if (other)
        return FAIL(p, "%s: the vent also has %s: give x_m / y_m (terrain-local) or easting_m / northing_m "
                       "(the terrain's CRS), not both", where, pos_key(other));
    *given |= (unsigned char)bit;
    if (bit & POS_CRS)
        v->crs_position = true;
    return LF_SUCCESS;
}

/* Applies one key=value to base (the section's struct). */
static lf_result apply_value(parser *p, const char *where, int k, char *v, void *base,
                             bool from_file)
{
    const keydef *kd = &keys[k];
    void *field = (char *)base + kd->off;
    if (!v[0])
        return FAIL(p, "%s: missing value", where);
    p->set[k] = true;
    if (kd->sec == S_VENT) {
        lf_result r = vent_position_key(p, where, kd, (lf_vent_desc *)base);
        if (r)
            return r;
    }

    switch (kd->type) {
    case V_NUM:
    case V_NUM_INF:
        return number_or_fail(p, where, v, kd->type == V_NUM_INF, (double *)field);
    case V_BOOL:
        return parse_bool(p, where, v, (bool *)field);
    case V_COUNT: {
        double d;
        lf_result r = number_or_fail(p, where, v, false, &d);
        if (r)
            return r;
        if (d != floor(d) || d < 0 || d > 4294967295.0)
            return FAIL(p, "%s: expected a whole number in [0, 4294967295], got '%s'", where, v);
        *(uint32_t *)field = (uint32_t)d;
        return LF_SUCCESS;
    }
    case V_SIZE2: {
        double d[2];
        int n = 0;
        char *s = v;
        while (*s) {
            while (isspace((unsigned char)*s) || *s == ',')
                s++;
            if (!*s)
                break;
            char *tok = s;
            while (*s && !isspace((unsigned char)*s) && *s != ',')
                s++;
            char save = *s;
            *s = '\0';
            if (n == 2)
                return FAIL(p, "%s: expected two numbers (x y), got '%s ...'", where, v);
            lf_result r = number_or_fail(p, where, tok, false, &d[n++]);
            *s = save;
            if (r)
                return r;
        }
        if (n == 1)
            d[1] = d[0]; /* one number: a square domain */
        ((double *)field)[0] = d[0];
        ((double *)field)[1] = d[1];
        return LF_SUCCESS;
    }
    case V_SOURCE:
        return parse_source(p, where, v, from_file, (lf_terrain_desc *)base);
    case V_VISC:
    case V_VEL:
    case V_INTEG:
    case V_GRIDFMT:
    case V_ESHAPE:
    case V_EOP:
    case V_REPROJ:
    case V_VSHAPE:
    case V_COORD: {
        int n;
        const char *const *names = enum_names(kd->type, &n);
        for (int i = 1; i < n; i++) {
            if (ieq(v, names[i])) {
                if (kd->type == V_ESHAPE)
                    *(lf_edit_shape *)field = (lf_edit_shape)(i - 1);
                else if (kd->type == V_EOP)
                    *(lf_edit_op *)field = (lf_edit_op)(i - 1);
                else if (kd->type == V_VISC)
                    *(lf_viscosity_model *)field = (lf_viscosity_model)i;
                else if (kd->type == V_INTEG)
                    *(lf_integrator *)field = (lf_integrator)i;
                else if (kd->type == V_GRIDFMT)
                    *(lf_grid_format *)field = (lf_grid_format)i;
                else if (kd->type == V_REPROJ)
                    *(lf_reproject *)field = (lf_reproject)i;
                else if (kd->type == V_COORD)
                    *(lf_coordinates *)field = (lf_coordinates)i;
                else if (kd->type == V_VSHAPE)
                    *(lf_vent_shape *)field = (lf_vent_shape)i;
                else
                    *(lf_velocity_model *)field = (lf_velocity_model)i;
                return LF_SUCCESS;
            }
        }
        char list[256];
        join_names(names, n, " or ", list, sizeof list);
        return FAIL(p, "%s: expected %s, got '%s'", where, list, v);
    }
    case V_RATE_TABLE:
        return parse_rate_table(p, where, v, (lf_vent_desc *)base);
    case V_TIMES:
        return parse_times(p, where, v, (lf_run_desc *)base);
    case V_POINTS:
        return parse_points(p, where, v, (lf_ensemble_desc *)base);
    case V_DIST:
        return parse_dist(p, where, v, (lf_distribution *)field);
    case V_LEVELS:
        return parse_levels(p, where, v, (lf_level_list *)field);
    case V_EPOINTS: {
        lf_scene_edit *e = base;
        return parse_xy_pairs(p, where, v, LF_MAX_EDIT_POINTS, e->edit.points_m, &e->edit.n_points);
    }
    case V_VPOINTS: {
        lf_vent_desc *vd = base;
        lf_result r = parse_xy_pairs(p, where, v, LF_MAX_FISSURE_POINTS, vd->points_m, &vd->n_points);
        if (!r)
            vd->crs_points = !strcmp(kd->key, "points_crs_m");
        return r;
    }
    case V_PATH: {
        size_t n = strlen(v);
        if (n >= 2 && v[0] == '"' && v[n - 1] == '"') {
            v[n - 1] = '\0';
            v++;
        }
        int w = from_file && v[0] != '/' && p->dir[0] ? snprintf((char *)field, LF_PATH_MAX, "%s/%s", p->dir, v)
                                                      : snprintf((char *)field, LF_PATH_MAX, "%s", v);
        if (w < 0 || w >= LF_PATH_MAX)
            return FAIL(p, "%s: path too long (limit %d bytes)", where, LF_PATH_MAX - 1);
        return LF_SUCCESS;
    }
    }
    return FAIL(p, "%s: internal error: bad key type", where);
}

static void *section_base(lf_scene *s, int sec, int vent)
{
    switch (sec) {
    case S_TERRAIN: return &s->terrain;
    case S_VENT: return &s->vents[vent];
    case S_LAVA: return &s->lava;
    case S_THERMAL: return &s->thermal;
    case S_NUMERICS: return &s->numerics;
    case S_EFFECTS: return &s->effects;
    case S_RUN: return &s->run;
    case S_HAZARD: return &s->hazard;
    case S_ENSEMBLE: return &s->ensemble;
    case S_EDIT: return &s->edits[vent];
    case S_VCHANGE: return &s->vent_changes[vent];
    case S_INITIAL: return &s->initial;
    }
    return NULL;
}

static int find_named(const named *n, const char *name)
{
    for (int i = 0; i < *n->count; i++)
        if (!strcmp(named_name(n, i), name))
            return i;
    return -1;
}

static int find_vent(const lf_scene *s, const char *name)
{
    for (int i = 0; i < s->n_vents; i++)
        if (!strcmp(s->vents[i].name, name))
            return i;
    return -1;
}

static bool valid_vent_name(const char *name)
{
    if (!name[0] || strlen(name) >= sizeof(((lf_vent_desc *)0)->name))
        return false;
    for (const char *c = name; *c; c++)
        if (!isalnum((unsigned char)*c) && *c != '_' && *c != '-')
            return false;
    return true;
}

/* ---------------------------------------------------------------- hash */

uint64_t lf_fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++)
        h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

uint64_t lf_heightmap_hash(const lf_heightmap *t)
{
    uint64_t h = lf_fnv1a(LF_FNV_OFFSET, &t->nx, sizeof t->nx);
    h = lf_fnv1a(h, &t->ny, sizeof t->ny);
    h = lf_fnv1a(h, &t->cell_m, sizeof t->cell_m);
    return lf_fnv1a(h, t->z, (size_t)t->nx * (size_t)t->ny * sizeof(float));
}

static uint64_t hash_str(uint64_t h, const char *s)
{
    return lf_fnv1a(h, s, strlen(s) + 1);
}

/* One key's value: its name, then its bytes as the key table types them. */
static uint64_t hash_key(uint64_t h, const keydef *kd, const void *base)
{
    const char *field = (const char *)base + kd->off;
    h = hash_str(h, kd->key);
    switch (kd->type) {
    case V_NUM:
    case V_NUM_INF: return lf_fnv1a(h, field, sizeof(double));
    case V_BOOL: { unsigned char b = *(const bool *)field; return lf_fnv1a(h, &b, 1); }
    case V_COUNT: return lf_fnv1a(h, field, sizeof(uint32_t));
    case V_SIZE2: return lf_fnv1a(h, field, 2 * sizeof(double));
    case V_SOURCE: case V_VISC: case V_VEL: case V_INTEG: case V_GRIDFMT: case V_ESHAPE: case V_EOP: case V_REPROJ: case V_COORD: case V_VSHAPE: {
        int32_t e = (int32_t)*(const int *)field; /* every enum of the table is an int-sized C enum */
        return lf_fnv1a(h, &e, sizeof e);
    }
    case V_RATE_TABLE: {
        const lf_vent_desc *v = base;
        h = lf_fnv1a(h, &v->n_rate_points, sizeof v->n_rate_points);
        h = lf_fnv1a(h, v->rate_t_s, (size_t)v->n_rate_points * sizeof(double));
        return lf_fnv1a(h, v->rate_q_m3s, (size_t)v->n_rate_points * sizeof(double));
    }
    case V_TIMES: {
        const lf_run_desc *r = base;
        h = lf_fnv1a(h, &r->n_output_times, sizeof r->n_output_times);
        return lf_fnv1a(h, r->output_times_s, (size_t)r->n_output_times * sizeof(double));
    }
    case V_POINTS: {
        const lf_ensemble_desc *e = base;
        h = lf_fnv1a(h, &e->n_vents, sizeof e->n_vents);
        return lf_fnv1a(h, e->vents_m, (size_t)e->n_vents * 2 * sizeof(double));
    }
    case V_DIST: {
        const lf_distribution *d = (const lf_distribution *)field;
        int32_t k = (int32_t)d->kind;
        h = lf_fnv1a(h, &k, sizeof k);
        h = lf_fnv1a(h, &d->a, sizeof d->a);
        return lf_fnv1a(h, &d->b, sizeof d->b);
    }
    case V_PATH: return hash_str(h, field);
    case V_LEVELS: {
        const lf_level_list *l = (const lf_level_list *)field;
        h = lf_fnv1a(h, &l->n, sizeof l->n);
        return lf_fnv1a(h, l->v, (size_t)l->n * sizeof(double));
    }
    case V_EPOINTS: {
        const lf_scene_edit *e = base;
        h = lf_fnv1a(h, &e->edit.n_points, sizeof e->edit.n_points);
        return lf_fnv1a(h, e->edit.points_m, (size_t)e->edit.n_points * 2 * sizeof(double));
    }
    case V_VPOINTS: {
        const lf_vent_desc *v = base;
        int n = v->n_points < 0 ? 0 : v->n_points > LF_MAX_FISSURE_POINTS ? LF_MAX_FISSURE_POINTS : v->n_points;
        unsigned char crs = v->crs_points;
        h = lf_fnv1a(h, &n, sizeof n);
        h = lf_fnv1a(h, &crs, 1);
        return lf_fnv1a(h, v->points_m, (size_t)n * 2 * sizeof(double));
    }
    }
    return h;
}

uint64_t lf_scene_hash(const lf_scene *s, unsigned flags)
{
    uint64_t h = LF_FNV_OFFSET;
    lf_scene *m = (lf_scene *)s; /* section_base only computes addresses */
    for (int sec = 0; sec < S_COUNT; sec++) {
        if (((flags & LF_SCENE_HASH_NO_RUN) && sec == S_RUN) || ((flags & LF_SCENE_HASH_NO_ENSEMBLE) && sec == S_ENSEMBLE))
            continue;
        if (sec == S_INITIAL && !s->initial.thickness[0])
            continue; /* no initial lava: the hash of a scene without the section */
        named nm = { 0 };
        bool is_named = named_of(m, sec, &nm);
        int copies = sec == S_VENT ? s->n_vents : is_named ? *nm.count : 1;
        h = hash_str(h, section_names[sec]);
        h = lf_fnv1a(h, &copies, sizeof copies);
        for (int c = 0; c < copies; c++) {
            const void *base = section_base(m, sec, c);
            if (sec == S_VENT)
                h = hash_str(h, s->vents[c].name);
            if (is_named)
                h = hash_str(h, named_name(&nm, c));
            for (int k = 0; k < N_KEYS; k++)
                if (keys[k].sec == (enum section)sec)
                    h = hash_key(h, &keys[k], base);
        }
    }
    return h;
}

/* ---------------------------------------------------------------- INI file */

static lf_result parse_section_header(parser *p, char *line)
{
    named nm = { 0 };
    size_t n = strlen(line);
    if (line[n - 1] != ']')
        return FAIL(p, "%s:%d: expected ']' at the end of '%s'", p->file, p->line, line);
    line[n - 1] = '\0';
    char *inner = trim(line + 1);
    char *name = inner;
    while (*name && !isspace((unsigned char)*name))
        name++;
    if (*name)
        *name++ = '\0';
    name = trim(name);

    int sec = find_section(inner);
    if (sec < 0)
        return FAIL(p, "%s:%d: [%s]: unknown section (expected terrain, vent, lava, thermal, "
                       "numerics, effects, run, hazard, ensemble, edit, vent_change or initial)", p->file, p->line, inner);
    if (sec == S_VENT) {
        if (name[0] && !valid_vent_name(name))
            return FAIL(p, "%s:%d: [vent %s]: bad vent name (letters, digits, '_' and '-', "
                           "at most 63)", p->file, p->line, name);
        if (name[0] && find_vent(p->scene, name) >= 0)
            return FAIL(p, "%s:%d: [vent %s]: duplicate vent name", p->file, p->line, name);
        if (p->scene->n_vents == LF_MAX_VENTS)
            return FAIL(p, "%s:%d: [vent%s%s]: too many vents (at most %d)", p->file, p->line,
                        name[0] ? " " : "", name, LF_MAX_VENTS);
        p->vent = p->scene->n_vents++;
        vent_defaults(&p->scene->vents[p->vent], name);
    } else if (named_of(p->scene, sec, &nm)) {
        const char *what = section_names[sec];
        if (name[0] && !valid_vent_name(name))
            return FAIL(p, "%s:%d: [%s %s]: bad %s name (letters, digits, '_' and '-', "
                           "at most 63)", p->file, p->line, what, name, what);
        if (name[0] && find_named(&nm, name) >= 0)
            return FAIL(p, "%s:%d: [%s %s]: duplicate %s name", p->file, p->line, what, name, what);
        if (*nm.count == nm.max)
            return FAIL(p, "%s:%d: [%s%s%s]: too many %s sections (at most %d)", p->file, p->line, what,
                        name[0] ? " " : "", name, what, nm.max);
        p->vent = named_add(&nm, sec, name);
    } else {
        if (name[0])
            return FAIL(p, "%s:%d: [%s %s]: only [vent], [edit] and [vent_change] sections take a name", p->file,
                        p->line, inner, name);
        if (p->section_line[sec])
            return FAIL(p, "%s:%d: [%s]: duplicate section (first at line %d)", p->file,
                        p->line, inner, p->section_line[sec]);
        p->section_line[sec] = p->line;
    }
    p->sec = sec;
    memset(p->key_line, 0, sizeof p->key_line);
    return LF_SUCCESS;
}

static void section_label(const parser *p, char *buf, size_t len)
{
    named nm = { 0 };
    if (p->sec == S_VENT && p->scene->vents[p->vent].name[0])
        snprintf(buf, len, "vent %s", p->scene->vents[p->vent].name);
    else if (named_of(p->scene, p->sec, &nm) && named_name(&nm, p->vent)[0])
        snprintf(buf, len, "%s %s", section_names[p->sec], named_name(&nm, p->vent));
    else
        snprintf(buf, len, "%s", section_names[p->sec]);
}

static lf_result parse_key_line(parser *p, char *line)
{
    char *eq = strchr(line, '=');
    if (!eq)
        return FAIL(p, "%s:%d: expected 'key = value' or '[section]', got '%s'", p->file,
                    p->line, line);
    *eq = '\0';
    char *key = trim(line), *value = trim(eq + 1);
    if (!key[0])
        return FAIL(p, "%s:%d: missing key before '='", p->file, p->line);
    if (p->sec < 0)
        return FAIL(p, "%s:%d: %s: key outside any section", p->file, p->line, key);

    char label[96], where[LINE_MAX_LEN + 256];
    section_label(p, label, sizeof label);
    snprintf(where, sizeof where, "%s:%d: [%s] %s", p->file, p->line, label, key);
    int k = find_key(p->sec, key);
    if (k < 0)
        return FAIL(p, "%s: unknown key", where);
    if (p->key_line[k])
        return FAIL(p, "%s: duplicate key (first at line %d)", where, p->key_line[k]);
    p->key_line[k] = p->line;
    return apply_value(p, where, k, value, section_base(p->scene, p->sec, p->vent), true);
}

static lf_result parse_file(parser *p, const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return lf_fail(p->err, p->err_len, LF_ERROR_IO, "%s: cannot open: %s", path,
                       strerror(errno));

    /* Relative terrain paths resolve against the scene file's directory. */
    const char *slash = strrchr(path, '/');
    if (slash) {
        size_t n = (size_t)(slash - path);
        if (n == 0)
            n = 1; /* "/scene.ini" */
        if (n >= sizeof p->dir)
            n = sizeof p->dir - 1;
        memcpy(p->dir, path, n);
        p->dir[n] = '\0';
    }

    char buf[LINE_MAX_LEN];
    lf_result r = LF_SUCCESS;
    while (!r && fgets(buf, sizeof buf, f)) {
        p->line++;
        size_t n = strlen(buf);
        if (n == sizeof buf - 1 && buf[n - 1] != '\n' && !feof(f)) {
            r = FAIL(p, "%s:%d: line longer than %d bytes", p->file, p->line, LINE_MAX_LEN - 2);
            break;
        }
        /* fgets stopped short of a newline, and not at the end: a NUL byte, which
         * would hide the rest of the line (and split a long one in two). */
        if (n < sizeof buf - 1 && (n == 0 || buf[n - 1] != '\n') && !feof(f)) {
            r = FAIL(p, "%s:%d: NUL byte in the line (not a text file?)", p->file, p->line);
            break;
        }
        char *line = buf;
        if (p->line == 1 && !memcmp(line, "\xEF\xBB\xBF", 3))
            line += 3; /* UTF-8 byte-order mark */
        line[strcspn(line, "#;")] = '\0';
        line = trim(line);
        if (!line[0])
            continue;
        r = line[0] == '[' ? parse_section_header(p, line) : parse_key_line(p, line);
    }
    if (!r && ferror(f))
        r = lf_fail(p->err, p->err_len, LF_ERROR_IO, "%s: read error: %s", path,
                    strerror(errno));
    fclose(f);
    return r;
}

/* ---------------------------------------------------------------- --set overrides */

static lf_result apply_override(parser *p, const char *ov)
{
    named nm = { 0 };
    char buf[LINE_MAX_LEN];
    if (strlen(ov) >= sizeof buf)
        return FAIL(p, "--set: override longer than %d bytes", LINE_MAX_LEN - 1);
    strcpy(buf, ov);
    char *eq = strchr(buf, '=');
    if (!eq)
        return FAIL(p, "--set %s: expected SECTION.KEY=VALUE", trim(buf));
    *eq = '\0';
    char *lhs = trim(buf), *value = trim(eq + 1);

    char where[LINE_MAX_LEN + 16];
    snprintf(where, sizeof where, "--set %s", lhs);
    char *dot1 = strchr(lhs, '.');
    if (!dot1)
        return FAIL(p, "%s: expected SECTION.KEY=VALUE", where);
    *dot1 = '\0';
    char *sec_name = lhs, *key = dot1 + 1, *vent_name = NULL;
    char *dot2 = strchr(key, '.');
    int sec = find_section(sec_name);
    if (sec < 0)
        return FAIL(p, "%s: unknown section '%s'", where, sec_name);
    if (dot2) {
        if (sec != S_VENT && sec != S_EDIT && sec != S_VCHANGE)
            return FAIL(p, "%s: expected SECTION.KEY (only vent.NAME.KEY, edit.NAME.KEY and vent_change.NAME.KEY have three "
                           "parts)", where);
        *dot2 = '\0';
        vent_name = key;
        key = dot2 + 1;
    }
    int k = find_key(sec, key);
    if (k < 0)
        return FAIL(p, "%s: unknown key", where);

    int vent = 0;
    if (sec == S_VENT) {
        if (vent_name) {
            if (!valid_vent_name(vent_name))
                return FAIL(p, "%s: bad vent name '%s'", where, vent_name);
            vent = find_vent(p->scene, vent_name);
        } else {
            vent = p->scene->n_vents ? 0 : -1;
        }
        if (vent < 0) {
            /* Like a new [vent NAME] section: lets --set add vents. */
            if (p->scene->n_vents == LF_MAX_VENTS)
                return FAIL(p, "%s: too many vents (at most %d)", where, LF_MAX_VENTS);
            vent = p->scene->n_vents++;
            vent_defaults(&p->scene->vents[vent], vent_name);
        }
    } else if (named_of(p->scene, sec, &nm)) {
        if (vent_name) {
            if (!valid_vent_name(vent_name))
                return FAIL(p, "%s: bad %s name '%s'", where, section_names[sec], vent_name);
            vent = find_named(&nm, vent_name);
        } else {
            vent = *nm.count ? 0 : -1;
        }
        if (vent < 0) { /* like a new [edit NAME] or [vent_change NAME] section */
            if (*nm.count == nm.max)
                return FAIL(p, "%s: too many %s sections (at most %d)", where, section_names[sec], nm.max);
            vent = named_add(&nm, sec, vent_name);
        }
    }
    return apply_value(p, where, k, value, section_base(p->scene, sec, vent), false);
}

/* ---------------------------------------------------------------- fissures */

double lf_fissure_length(const lf_vent_desc *v)
{
    double len = 0;
    for (int k = 0; k + 1 < v->n_points && k + 1 < LF_MAX_FISSURE_POINTS; k++)
        len += hypot(v->points_m[k + 1][0] - v->points_m[k][0], v->points_m[k + 1][1] - v->points_m[k][1]);
    return len;
}

void lf_fissure_centroid(const lf_vent_desc *v, double c[2])
{
    double len = 0, sx = 0, sy = 0;
    for (int k = 0; k + 1 < v->n_points && k + 1 < LF_MAX_FISSURE_POINTS; k++) {
        const double *a = v->points_m[k], *b = v->points_m[k + 1];
        double l = hypot(b[0] - a[0], b[1] - a[1]);
        len += l;
        sx += l * 0.5 * (a[0] + b[0]);
        sy += l * 0.5 * (a[1] + b[1]);
    }
    c[0] = len > 0 ? sx / len : v->n_points > 0 ? v->points_m[0][0] : 0;
    c[1] = len > 0 ? sy / len : v->n_points > 0 ? v->points_m[0][1] : 0;
}

double lf_fissure_azimuth_deg(const lf_vent_desc *v)
{
    int n = v->n_points > LF_MAX_FISSURE_POINTS ? LF_MAX_FISSURE_POINTS : v->n_points;
    if (n < 2)
        return 0;
    double dx = v->points_m[n - 1][0] - v->points_m[0][0], dy = v->points_m[n - 1][1] - v->points_m[0][1];
    double a = atan2(dx, dy) * 180.0 / M_PI; /* clockwise from north */
    return a < 0 ? a + 360.0 : a;
}

void lf_fissure_place(lf_vent_desc *v, double x, double y, double azimuth_deg, double length_m)
{
    double c[2];
    lf_fissure_centroid(v, c);
    double len = lf_fissure_length(v);
    double turn = isnan(azimuth_deg) ? 0 : (azimuth_deg - lf_fissure_azimuth_deg(v)) * M_PI / 180.0;
    double scale = isnan(length_m) || !(len > 0) ? 1 : length_m / len;
    double ct = cos(turn), st = sin(turn);
    for (int k = 0; k < v->n_points && k < LF_MAX_FISSURE_POINTS; k++) {
        double dx = (v->points_m[k][0] - c[0]) * scale, dy = (v->points_m[k][1] - c[1]) * scale;
        /* clockwise by turn: north turns towards east */
        v->points_m[k][0] = x + dx * ct + dy * st;
        v->points_m[k][1] = y - dx * st + dy * ct;
    }
    lf_fissure_centroid(v, c); /* (x, y) up to rounding: the vent's centre is the polyline's */
    v->x_m = c[0];
    v->y_m = c[1];
}

/* ---------------------------------------------------------------- load */

static void vent_label(const lf_scene *s, int i, char *buf, size_t len);

lf_result lf_scene_load(lf_scene *scene, const char *path, const char *const *overrides,
                        int n_overrides, char *err, size_t err_len)
{
    if (!scene || n_overrides < 0 || (n_overrides > 0 && !overrides))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                       "lf_scene_load: bad arguments");
    if (err && err_len)
        err[0] = '\0';
    lf_scene_defaults(scene);

    parser *p = calloc(1, sizeof *p);
    if (!p)
        return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "out of memory");
    p->scene = scene;
    p->file = path;
    p->sec = -1;
    p->err = err;
    p->err_len = err_len;

    lf_result r = path ? parse_file(p, path) : LF_SUCCESS;
    for (int i = 0; !r && i < n_overrides; i++)
        r = overrides[i] ? apply_override(p, overrides[i])
                         : FAIL(p, "--set: NULL override");

    /* a fissure's centre is its polyline's centroid: no position keys of its own */
    for (int i = 0; !r && i < scene->n_vents; i++) {
        lf_vent_desc *v = &scene->vents[i];
        if (v->shape != LF_VENT_FISSURE)
            continue;
        if (p->vent_pos[i]) {
            char sec[96];
            vent_label(scene, i, sec, sizeof sec);
            r = FAIL(p, "%s: [%s] %s: a fissure's position is its polyline (points_m or points_crs_m), not a centre",
                     path ? path : "--set", sec, pos_key(p->vent_pos[i]));
        } else if (!v->crs_points && v->n_points >= 2) {
            double c[2];
            lf_fissure_centroid(v, c);
            v->x_m = c[0], v->y_m = c[1];
        }
    }
    /* easting_m and northing_m go together (x_m and y_m each have a default) */
    for (int i = 0; !r && i < scene->n_vents; i++) {
        unsigned crs = p->vent_pos[i] & POS_CRS;
        if (crs && crs != POS_CRS) {
            char sec[96];
            vent_label(scene, i, sec, sizeof sec);
            r = FAIL(p, "%s: [%s] %s: missing: easting_m and northing_m go together", path ? path : "--set", sec,
                     crs == POS_E ? "northing_m" : "easting_m");
        }
    }
    if (!r) {
        /* A file terrain with no explicit cell_m / elevation_unit_m takes them from the
         * PNG's JSON sidecar (0 = "not given", see lf_terrain_build), else 1. */
        lf_terrain_desc *t = &scene->terrain;
        if (t->source == LF_TERRAIN_FILE) {
            if (!p->set[key_index(S_TERRAIN, "cell_m")])
                t->cell_m = 0.0;
            if (!p->set[key_index(S_TERRAIN, "elevation_unit_m")])
                t->elevation_unit_m = 0.0;
        }
        /* end_s alone: keep the default output times that fall before it, plus end_s. */
        lf_run_desc *run = &scene->run;
        if (p->set[key_index(S_RUN, "end_s")] && !p->set[key_index(S_RUN, "output_times_s")] &&
            !p->set[key_index(S_RUN, "output_every_s")]) {
            int n = 0;
            for (size_t i = 0; i < LF_ARRAY_LEN(default_output_times); i++)
                if (default_output_times[i] < run->end_s)
                    run->output_times_s[n++] = default_output_times[i];
            run->output_times_s[n++] = run->end_s;
            run->n_output_times = n;
        }
    }
    free(p);
    return r;
}

/* ---------------------------------------------------------------- validate */

typedef struct checker {
    const char *name;
    char *err;
    size_t err_len;
    lf_result r;
} checker;

/* Records the first failure only, so the message names the first bad key. */
static bool check(checker *c, bool ok, const char *sec, const char *key, const char *what,
                  double got)
{
    if (ok || c->r)
        return ok;
    c->r = lf_fail(c->err, c->err_len, LF_ERROR_INVALID_ARGUMENT, "%s: [%s] %s: %s (got %g)",
                   c->name, sec, key, what, got);
    return false;
}

#define POS(c, sec, key, v) check(c, isfinite(v) && (v) > 0, sec, key, "must be > 0", v)
#define NONNEG(c, sec, key, v) check(c, isfinite(v) && (v) >= 0, sec, key, "must be >= 0", v)

/* Largest grid side lf_terrain_build accepts; see terrain.c. */
#define GRID_MAX 16384
/* More outputs than this is surely a typo in output_every_s. */
#define MAX_PERIODIC_OUTPUTS 100000

/* A number as it reads best and back exactly: 0.25, 5000, 16384, 1e5, 1e15. */
static void fmt_num(double v, char *buf, size_t len)
{
    char g[32], e[32];
    snprintf(g, sizeof g, "%g", v);
    for (int prec = 0; prec < 17; prec++) {
        snprintf(e, sizeof e, "%.*e", prec, v);
        if (strtod(e, NULL) == v)
            break;
    }
    /* 1e+15 -> 1e15, 1e-08 -> 1e-8 */
    char *x = strchr(e, 'e');
    if (x)
        snprintf(x + 1, sizeof e - (size_t)(x + 1 - e), "%d", atoi(x + 1));
    char *xg = strchr(g, 'e');
    if (xg)
        snprintf(xg + 1, sizeof g - (size_t)(xg + 1 - g), "%d", atoi(xg + 1));
    snprintf(buf, len, "%s", strlen(e) + 1 < strlen(g) ? e : g);
}

static bool range_ok(const keydef *kd, double v)
{
    if (isnan(v) || (kd->type != V_NUM_INF && isinf(v)))
        return false;
    bool lo = kd->fl & LO_OPEN ? v > kd->lo : v >= kd->lo;
    bool hi = kd->fl & HI_OPEN ? v < kd->hi : v <= kd->hi;
    return lo && hi;
}

/* The valid range of kd as words: for an error about value v (doc = false,
 * "must be > 0"), or for the docs (doc = true, "> 0, ≤ 1e15"). */
static void range_text(const keydef *kd, double v, bool doc, char *buf, size_t len)
{
    char a[32], b[32];
    fmt_num(kd->lo, a, sizeof a);
    fmt_num(kd->hi, b, sizeof b);
    bool has_lo = isfinite(kd->lo), has_hi = isfinite(kd->hi);
    const char *gt = kd->fl & LO_OPEN ? ">" : doc ? "≥" : ">=";
    const char *lt = kd->fl & HI_OPEN ? "<" : doc ? "≤" : "at most";
    char lower[48], upper[48];
    snprintf(lower, sizeof lower, "%s %s", gt, a);
    snprintf(upper, sizeof upper, "%s %s", lt, b);
    if (!doc && kd->type != V_NUM_INF && (isinf(v) || (!has_lo && !has_hi))) {
        snprintf(buf, len, "must be finite");
    } else if (!has_lo && !has_hi) {
        snprintf(buf, len, "%s", doc && kd->type == V_NUM ? "finite" : "");
    } else if (has_lo && has_hi && !(kd->fl & CAP)) {
        snprintf(buf, len, "%sin %c%s, %s%c", doc ? "" : "must be ",
                 kd->fl & LO_OPEN ? '(' : '[', a, b, kd->fl & HI_OPEN ? ')' : ']');
    } else if (doc) {
        if (has_lo && has_hi)
            snprintf(buf, len, "%s, %s", lower, upper);
        else
            snprintf(buf, len, "%s", has_lo ? lower : upper);
    } else {
        bool low = has_lo && !(kd->fl & LO_OPEN ? v > kd->lo : v >= kd->lo);
        snprintf(buf, len, "must be %s", low || !has_hi ? lower : upper);
    }
}

static bool applies(const keydef *kd, lf_terrain_source source)
{
    switch (kd->when) {
    case W_ALWAYS: return true;
    case W_PROCEDURAL: return source != LF_TERRAIN_FILE;
    case W_PLANE: return source == LF_TERRAIN_PLANE;
    case W_FILE: return source == LF_TERRAIN_FILE;
    }
    return true;
}

/* The table's checks of one section: ranges and enum values. */
static void check_section(checker *c, enum section sec, const void *base, const char *label,
                          lf_terrain_source source)
{
    for (int k = 0; !c->r && k < N_KEYS; k++) {
        const keydef *kd = &keys[k];
        if (kd->sec != sec || !applies(kd, source))
            continue;
        const void *field = (const char *)base + kd->off;
        double v[2];
        int nv = 1;
        switch (kd->type) {
        case V_NUM:
        case V_NUM_INF: v[0] = *(const double *)field; break;
        case V_COUNT: v[0] = *(const uint32_t *)field; break;
        case V_SIZE2: v[0] = ((const double *)field)[0]; v[1] = ((const double *)field)[1]; nv = 2; break;
        case V_SOURCE:
        case V_VISC:
        case V_VEL:
        case V_INTEG:
        case V_GRIDFMT:
        case V_ESHAPE:
        case V_EOP:
        case V_REPROJ:
        case V_VSHAPE:
        case V_COORD: {
            int n, e = kd->type == V_SOURCE ? (int)*(const lf_terrain_source *)field
                     : kd->type == V_ESHAPE ? 1 + (int)*(const lf_edit_shape *)field
                     : kd->type == V_EOP ? 1 + (int)*(const lf_edit_op *)field
                     : kd->type == V_VISC ? (int)*(const lf_viscosity_model *)field
                     : kd->type == V_INTEG ? (int)*(const lf_integrator *)field
                     : kd->type == V_GRIDFMT ? (int)*(const lf_grid_format *)field
                     : kd->type == V_REPROJ ? (int)*(const lf_reproject *)field
                     : kd->type == V_COORD ? (int)*(const lf_coordinates *)field
                     : kd->type == V_VSHAPE ? (int)*(const lf_vent_shape *)field
                                          : (int)*(const lf_velocity_model *)field;
            enum_names(kd->type, &n);
            if (kd->type == V_SOURCE)
                n = LF_TERRAIN_FILE + 1;
            check(c, e >= (kd->type == V_ESHAPE || kd->type == V_EOP) && e < n, label, kd->key,
                  kd->type == V_SOURCE ? "unknown terrain source"
                  : kd->type == V_ESHAPE ? "unknown shape"
                  : kd->type == V_EOP ? "unknown op" : "unknown model", e);
            continue;
        }
        default: continue; /* bools; lists are checked in lf_scene_validate */
        }
        for (int i = 0; i < nv; i++) {
            if (!range_ok(kd, v[i])) {
                char what[128];
                range_text(kd, v[i], false, what, sizeof what);
                check(c, false, label, kd->key, what, v[i]);
                break;
            }
        }
    }
}

/* "vent", "vent NAME" or "vent #N": the section of vent i in messages. */
static void vent_label(const lf_scene *s, int i, char *buf, size_t len)
{
    const lf_vent_desc *v = &s->vents[i];
    if (v->name[0])
        snprintf(buf, len, "vent %s", v->name);
    else if (s->n_vents > 1)
        snprintf(buf, len, "vent #%d", i + 1);
    else
        snprintf(buf, len, "vent");
}

static int vent_count(const lf_scene *s)
{
    return s->n_vents < 0 ? 0 : s->n_vents > LF_MAX_VENTS ? LF_MAX_VENTS : s->n_vents;
}

/* Whether the scene gives positions in the terrain's CRS not yet made
 * terrain-local (lf_scene_georeference). */
static bool has_crs_positions(const lf_scene *s)
{
    for (int i = 0; i < vent_count(s); i++)
        if (s->vents[i].crs_position || (s->vents[i].shape == LF_VENT_FISSURE && s->vents[i].crs_points))
            return true;
    return s->ensemble.coordinates == LF_COORDINATES_CRS;
}

/* The velocity models the implicit integrator solves. */
static bool has_implicit(lf_velocity_model vm) { return vm == LF_VELOCITY_LOCAL || vm == LF_VELOCITY_GREEN; }

/* The scene's checks; with hm, also against the heightmap the simulation
 * gets (its nx * cell_m by ny * cell_m), whatever the terrain source. */
static lf_result validate(const lf_scene *s, const lf_heightmap *hm, const char *scene_name,
                          char *err, size_t err_len)
{
    if (!s)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "lf_scene_validate: NULL scene");
    /* Against a heightmap, positions in its CRS are checked where they land:
     * on a copy, made terrain-local as lf_sim_create makes its own. */
    if (hm && has_crs_positions(s)) {
        lf_scene *g = malloc(sizeof *g);
        if (!g)
            return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "out of memory");
        *g = *s;
        lf_result r = lf_scene_georeference(g, hm, scene_name, err, err_len);
        if (!r)
            r = validate(g, hm, scene_name, err, err_len);
        free(g);
        return r;
    }
    checker cc = {scene_name ? scene_name : "scene", err, err_len, LF_SUCCESS}, *c = &cc;

    /* terrain */
    const lf_terrain_desc *t = &s->terrain;
    bool procedural = t->source != LF_TERRAIN_FILE;
    check_section(c, S_TERRAIN, t, "terrain", t->source);
    if (procedural && !c->r) {
        for (int a = 0; a < 2; a++) {
            double n = floor(t->size_m[a] / t->cell_m + 0.5);
            check(c, n >= 2, "terrain", "size_m", "must be at least 2 cells (cell_m)",
                  t->size_m[a]);
            check(c, n <= GRID_MAX, "terrain", "size_m",
                  "must be at most 16384 cells (cell_m)", t->size_m[a]);
        }
    }
    if (!procedural) {
        check(c, t->path[0] != '\0', "terrain", "source", "empty path", 0);
        /* 0 means "from the sidecar, else 1" (see lf_scene_load). */
        NONNEG(c, "terrain", "cell_m", t->cell_m);
    }
    /* The extent vents and spacing must fit: the heightmap's when given, else
     * the procedural terrain's; a file terrain's is known only with hm. */
    bool have_extent = hm || procedural;
    double ext[2] = {0, 0};
    if (hm) {
        ext[0] = hm->nx * hm->cell_m;
        ext[1] = hm->ny * hm->cell_m;
    } else if (procedural) {
        ext[0] = t->size_m[0];
        ext[1] = t->size_m[1];
    }

    /* vents */
    check(c, s->n_vents >= 0 && s->n_vents <= LF_MAX_VENTS, "vent", "count",
          "too many vents", s->n_vents);
    for (int i = 0; !c->r && i < s->n_vents; i++) {
        const lf_vent_desc *v = &s->vents[i];
        char sec[96];
        vent_label(s, i, sec, sizeof sec);
        check_section(c, S_VENT, v, sec, t->source);
        /* flat / plane / volcano have no georeference; a file terrain's is known with hm */
        check(c, !v->crs_position || !procedural, sec, "easting_m",
              "a flat, plane or volcano terrain has no georeference: give x_m and y_m", v->easting_m);
        bool fissure = v->shape == LF_VENT_FISSURE;
        check(c, fissure || v->n_points == 0, sec, "points_m", "only a fissure (shape = fissure) has a polyline",
              v->n_points);
        if (fissure) {
            check(c, v->n_points >= 2 && v->n_points <= LF_MAX_FISSURE_POINTS, sec, "points_m",
                  "a fissure needs 2 to 8 points", v->n_points);
            check(c, !(v->volume_m3 > 0), sec, "volume_m3",
                  "a fissure releases nothing at t = 0: give it rate_m3s or rate_table", v->volume_m3);
            check(c, !v->crs_points || !procedural, sec, "points_crs_m",
                  "a flat, plane or volcano terrain has no georeference: give points_m", 0);
            for (int k = 0; !c->r && k + 1 < v->n_points && k + 1 < LF_MAX_FISSURE_POINTS; k++)
                check(c, hypot(v->points_m[k + 1][0] - v->points_m[k][0], v->points_m[k + 1][1] - v->points_m[k][1]) > 0,
                      sec, "points_m", "a segment of zero length, ending at point", k + 2);
            for (int k = 0; !c->r && have_extent && !v->crs_points && k < v->n_points && k < LF_MAX_FISSURE_POINTS; k++) {
                char what[128];
                snprintf(what, sizeof what, "point %d must be inside the terrain [0, %g] x [0, %g] m", k + 1, ext[0], ext[1]);
                for (int a = 0; a < 2; a++) /* "got" is the coordinate off the terrain */
                    check(c, v->points_m[k][a] >= 0 && v->points_m[k][a] <= ext[a], sec, "points_m", what, v->points_m[k][a]);
            }
            check(c, v->width_m > 0, sec, "width_m", "a fissure needs a width > 0", v->width_m);
            check(c, v->width_m <= fmax(ext[0], ext[1]) || !have_extent, sec, "width_m",
                  "must not exceed the terrain size", v->width_m);
        }
        if (have_extent && !v->crs_position && !(fissure && v->crs_points)) {
            const char *whose = hm ? "of the heightmap" : "of [terrain] size_m";
            char what[128];
            snprintf(what, sizeof what, "must be inside the terrain [0, %g] m %s", ext[0], whose);
            check(c, v->x_m >= 0 && v->x_m <= ext[0], sec, "x_m", what, v->x_m);
            snprintf(what, sizeof what, "must be inside the terrain [0, %g] m %s", ext[1], whose);
            check(c, v->y_m >= 0 && v->y_m <= ext[1], sec, "y_m", what, v->y_m);
            check(c, v->radius_m <= fmax(ext[0], ext[1]), sec, "radius_m",
                  "must not exceed the terrain size", v->radius_m);
        }
        check(c, v->n_rate_points >= 0 && v->n_rate_points <= LF_MAX_RATE_POINTS, sec,
              "rate_table", "too many points", v->n_rate_points);
        for (int j = 0; !c->r && j < v->n_rate_points; j++) {
            NONNEG(c, sec, "rate_table", v->rate_t_s[j]);
            NONNEG(c, sec, "rate_table", v->rate_q_m3s[j]);
            if (j > 0)
                check(c, v->rate_t_s[j] > v->rate_t_s[j - 1], sec, "rate_table",
                      "times must increase", v->rate_t_s[j]);
        }
        check(c, !isnan(v->stop_s) && v->stop_s >= v->start_s, sec, "stop_s",
              "must be >= start_s", v->stop_s);
        if (s->lava.viscosity_model == LF_VISCOSITY_VFT)
            check(c, v->temperature_k > s->lava.vft_c, sec, "temperature_k",
                  "must be above [lava] vft_c for the vft model", v->temperature_k);
    }

    /* lava */
    const lf_lava_desc *l = &s->lava;
    check_section(c, S_LAVA, l, "lava", t->source);
    if (l->viscosity_model != LF_VISCOSITY_VFT)
        check(c, l->viscosity_max_pas >= l->viscosity_pas, "lava", "viscosity_max_pas",
              "must be >= viscosity_pas", l->viscosity_max_pas);

    /* thermal */
    check_section(c, S_THERMAL, &s->thermal, "thermal", t->source);

    /* numerics */
    const lf_numerics_desc *n = &s->numerics;
    check_section(c, S_NUMERICS, n, "numerics", t->source);
    if (have_extent)
        check(c, n->particle_spacing_m <= fmin(ext[0], ext[1]), "numerics",
              "particle_spacing_m", "must not exceed the terrain size", n->particle_spacing_m);
    {
        lf_velocity_model vm = n->velocity_model == LF_VELOCITY_DEFAULT
                                   ? (lf_velocity_model)keys[key_index(S_NUMERICS, "velocity_model")].def
                                   : n->velocity_model;
        check(c, n->integrator != LF_INTEGRATOR_IMPLICIT || has_implicit(vm), "numerics",
              "integrator", "implicit needs velocity_model = local or green", (double)vm);
    }
    check(c, !n->fixed_steps || n->fixed_dt_s > 0, "numerics", "fixed_steps", "needs fixed_dt_s > 0", 1);

    check(c, t->reproject != LF_REPROJECT_UTM || lf_have_gdal(), "terrain", "reproject",
          "utm needs a build with GDAL (meson -Dgdal=enabled)", (double)t->reproject);

    /* effects */
    check_section(c, S_EFFECTS, &s->effects, "effects", t->source);
    check(c, !s->effects.solidify || s->effects.thermal, "effects", "solidify",
          "needs thermal = on", 1);

    /* run */
    const lf_run_desc *run = &s->run;
    check_section(c, S_RUN, run, "run", t->source);
    check(c, run->grid_format != LF_GRID_FORMAT_TIF || lf_have_gdal(), "run", "grid_format",
          "tif needs a build with GDAL (meson -Dgdal=enabled)", (double)run->grid_format);
    if (run->output_every_s > 0) {
        check(c, run->end_s / run->output_every_s <= MAX_PERIODIC_OUTPUTS, "run",
              "output_every_s", "gives more than 100000 outputs", run->output_every_s);
    } else {
        check(c, run->n_output_times >= 1 && run->n_output_times <= LF_MAX_OUTPUT_TIMES, "run",
              "output_times_s", "needs 1 to 256 times (or output_every_s)",
              run->n_output_times);
        for (int i = 0; !c->r && i < run->n_output_times; i++) {
            double ti = run->output_times_s[i];
            check(c, isfinite(ti) && ti >= 0 && ti <= run->end_s, "run", "output_times_s",
                  "must lie in [0, end_s]", ti);
            if (i > 0)
                check(c, ti > run->output_times_s[i - 1], "run", "output_times_s",
                      "times must increase", ti);
        }
    }

    /* hazard */
    check_section(c, S_HAZARD, &s->hazard, "hazard", t->source);
    check(c, (run->stop_when_still[0] > 0) == (run->stop_when_still[1] > 0), "run", "stop_when_still",
          "needs a speed and a duration, both > 0 (or 0 0: off)",
          run->stop_when_still[0] > 0 ? run->stop_when_still[1] : run->stop_when_still[0]);
    if (s->hazard.outputs)
        check(c, run->end_s / s->hazard.interval_s <= 1e6, "hazard", "interval_s",
              "gives more than 1000000 samples up to end_s", s->hazard.interval_s);

    /* ensemble */
    const lf_ensemble_desc *e = &s->ensemble;
    check_section(c, S_ENSEMBLE, e, "ensemble", t->source);
    check_section(c, S_INITIAL, &s->initial, "initial", t->source);
    check(c, e->n_vents >= 0 && e->n_vents <= LF_MAX_ENSEMBLE_VENTS, "ensemble", "vents",
          "too many vents", e->n_vents);
    for (int a = 0; a < 2; a++) {
        check(c, e->grid_n[a] == floor(e->grid_n[a]), "ensemble", "grid_n", "must be whole numbers",
              e->grid_n[a]);
        if (e->grid_n[0] > 0 && e->grid_n[1] > 0)
            check(c, e->grid_max_m[a] >= e->grid_min_m[a], "ensemble", "grid_max_m",
                  "must be >= grid_min_m", e->grid_max_m[a]);
    }
    check(c, (e->grid_n[0] > 0) == (e->grid_n[1] > 0), "ensemble", "grid_n",
          "needs points on both axes (or 0 0)", e->grid_n[0] > 0 ? e->grid_n[1] : e->grid_n[0]);
    if (hm && e->terrain_sigma_m > 0) /* lf_heightmap_perturb's kernel reaches 1.5 L: at most 4096 cells */
        check(c, e->terrain_correlation_m <= 2730 * hm->cell_m, "ensemble", "terrain_correlation_m",
              "must be at most 2730 terrain cells", e->terrain_correlation_m);
    check(c, !e->vent_raster[0] || (e->n_vents == 0 && e->grid_n[0] == 0), "ensemble", "vent_raster",
          "replaces vents and grid_n: give one or the other", e->n_vents);
    check(c, e->coordinates != LF_COORDINATES_CRS || !procedural, "ensemble", "coordinates",
          "crs: a flat, plane or volcano terrain has no georeference", (double)e->coordinates);
    if (have_extent && e->coordinates != LF_COORDINATES_CRS) {
        for (int i = 0; !c->r && i < e->n_vents; i++)
            for (int a = 0; a < 2; a++)
                check(c, e->vents_m[i][a] >= 0 && e->vents_m[i][a] <= ext[a], "ensemble", "vents",
                      "must be inside the terrain", e->vents_m[i][a]);
        if (e->grid_n[0] > 0)
            for (int a = 0; a < 2; a++) {
                check(c, e->grid_min_m[a] >= 0 && e->grid_min_m[a] <= ext[a], "ensemble",
                      "grid_min_m", "must be inside the terrain", e->grid_min_m[a]);
                check(c, e->grid_max_m[a] >= 0 && e->grid_max_m[a] <= ext[a], "ensemble",
                      "grid_max_m", "must be inside the terrain", e->grid_max_m[a]);
            }
    }
    {
        static const char *const names[5] = {"rate_m3s", "duration_s", "viscosity_pas", "fissure_azimuth_deg",
                                             "fissure_length_m"};
        const lf_distribution *d[5] = {&e->rate_m3s, &e->duration_s, &e->viscosity_pas, &e->fissure_azimuth_deg,
                                       &e->fissure_length_m};
        for (int i = 0; i < 5; i++) {
            bool positive = i == 2 || i == 4, signed_ = i == 3;
            if (i >= 3 && d[i]->kind != LF_DIST_FIXED)
                check(c, s->n_vents > 0 && s->vents[0].shape == LF_VENT_FISSURE, "ensemble", names[i],
                      "the first vent is not a fissure (shape = fissure)", 0);
            /* a rate_table is scaled: to its peak, and stretched about start_s to its last point */
            const lf_vent_desc *v0 = s->n_vents > 0 ? &s->vents[0] : NULL;
            if (i < 2 && d[i]->kind != LF_DIST_FIXED && v0 && v0->n_rate_points > 0 &&
                v0->n_rate_points <= LF_MAX_RATE_POINTS) {
                double peak = 0;
                for (int j = 0; j < v0->n_rate_points; j++)
                    peak = fmax(peak, v0->rate_q_m3s[j]);
                if (i == 0)
                    check(c, peak > 0, "ensemble", names[i],
                          "scales the first vent's rate_table to the peak drawn, but its rates are all 0", peak);
                else
                    check(c, v0->rate_t_s[v0->n_rate_points - 1] > v0->start_s, "ensemble", names[i],
                          "stretches the first vent's rate_table about start_s, but its last time is not after start_s",
                          v0->rate_t_s[v0->n_rate_points - 1]);
            }
            if (d[i]->kind == LF_DIST_UNIFORM) {
                check(c, signed_ || (positive ? d[i]->a > 0 : d[i]->a >= 0), "ensemble", names[i],
                      positive ? "values must be > 0" : "values must be >= 0", d[i]->a);
                check(c, d[i]->b >= d[i]->a, "ensemble", names[i], "uniform A B needs B >= A",
                      d[i]->b);
            } else if (d[i]->kind == LF_DIST_LOGNORMAL) {
                check(c, d[i]->a > 0, "ensemble", names[i], "lognormal median must be > 0", d[i]->a);
                check(c, d[i]->b >= 0 && d[i]->b <= 10, "ensemble", names[i],
                      "lognormal sigma must be in [0, 10]", d[i]->b);
            }
        }
    }
    {
        static const char *const names[2] = {"exceed_thickness_m", "arrival_within_s"};
        const lf_level_list *l[2] = {&e->exceed_thickness_m, &e->arrival_within_s};
        for (int i = 0; i < 2; i++) {
            check(c, l[i]->n >= 0 && l[i]->n <= LF_MAX_ENSEMBLE_LEVELS, "ensemble", names[i],
                  "at most 16 values", l[i]->n);
            for (int j = 0; !c->r && j < l[i]->n; j++) {
                NONNEG(c, "ensemble", names[i], l[i]->v[j]);
                if (j > 0) /* the maps are named with %g: two values must not share a name */
                    check(c, lf_level_follows(l[i]->v[j - 1], l[i]->v[j]), "ensemble", names[i],
                          "values must increase and differ in their first 6 digits (the maps' names)",
                          l[i]->v[j]);
            }
        }
    }

    {
        const lf_level_list *l = &e->outline_levels;
        check(c, l->n >= 0 && l->n <= LF_MAX_ENSEMBLE_LEVELS, "ensemble", "outline_levels",
              "at most 16 values", l->n);
        check(c, l->n == 0 || lf_have_gdal(), "ensemble", "outline_levels",
              "the outlines need a build with GDAL (meson -Dgdal=enabled)", l->n);
        for (int j = 0; !c->r && j < l->n; j++) {
            check(c, l->v[j] > 0 && l->v[j] <= 1, "ensemble", "outline_levels",
                  "must be in (0, 1] (a probability)", l->v[j]);
            if (!c->r && j > 0) /* the features are labelled with %g: two values must not share one */
                check(c, lf_level_follows(l->v[j - 1], l->v[j]), "ensemble", "outline_levels",
                      "values must increase and differ in their first 6 digits", l->v[j]);
        }
    }

    /* edits */
    check(c, s->n_edits >= 0 && s->n_edits <= LF_MAX_EDITS, "edit", "count", "too many edits",
          s->n_edits);
    for (int i = 0; !c->r && i < s->n_edits; i++) {
        const lf_scene_edit *ed = &s->edits[i];
        const lf_terrain_edit *te = &ed->edit;
        char sec[96];
        if (ed->name[0])
            snprintf(sec, sizeof sec, "edit %s", ed->name);
        else
            snprintf(sec, sizeof sec, "edit #%d", i + 1);
        check_section(c, S_EDIT, ed, sec, t->source);
        if (c->r)
            break;
        if (te->shape == LF_EDIT_LINE)
            check(c, te->n_points >= 2 && te->n_points <= LF_MAX_EDIT_POINTS, sec, "points_m",
                  "a line needs 2 to 16 points", te->n_points);
        else
            check(c, te->n_points == 1, sec, "points_m",
                  "a disc or box needs exactly one point (its centre)", te->n_points);
        for (int k = 0; !c->r && k < te->n_points && k < LF_MAX_EDIT_POINTS; k++)
            check(c, isfinite(te->points_m[k][0]) && isfinite(te->points_m[k][1]), sec, "points_m",
                  "must be finite", te->points_m[k][0]);
    }

    /* vent changes */
    check(c, s->n_vent_changes >= 0 && s->n_vent_changes <= LF_MAX_VENT_CHANGES, "vent_change", "count",
          "too many vent changes", s->n_vent_changes);
    for (int i = 0; !c->r && i < s->n_vent_changes; i++) {
        const lf_scene_vent_change *vc = &s->vent_changes[i];
        char sec[96];
        if (vc->name[0])
            snprintf(sec, sizeof sec, "vent_change %s", vc->name);
        else
            snprintf(sec, sizeof sec, "vent_change #%d", i + 1);
        check_section(c, S_VCHANGE, vc, sec, t->source);
        check(c, vc->vent < (uint32_t)s->n_vents, sec, "vent", "no such vent (0 is the first)", vc->vent);
        check(c, vc->radius_m < 0 || vc->radius_m > 0, sec, "radius_m", "must be > 0 (or below 0: it stays)", vc->radius_m);
        check(c, vc->temperature_k < 0 || vc->temperature_k > 0, sec, "temperature_k", "must be > 0 (or below 0: it stays)",
              vc->temperature_k);
        if (have_extent) {
            check(c, vc->x_m < 0 || vc->x_m <= ext[0], sec, "x_m", "outside the terrain", vc->x_m);
            check(c, vc->y_m < 0 || vc->y_m <= ext[1], sec, "y_m", "outside the terrain", vc->y_m);
        }
    }
    return c->r;
}

/* The terrain's [lo, lo + extent] on one axis, in its CRS, holds v? (Checked
 * terrain-local, as lf_scene_validate_terrain checks x_m and y_m.) */
static bool crs_inside(double v, double lo, double extent)
{
    double local = v - lo;
    return isfinite(local) && local >= 0 && local <= extent;
}

lf_result lf_scene_georeference(lf_scene *s, const lf_heightmap *hm, const char *scene_name, char *err,
                                size_t err_len)
{
    if (!s || !hm || hm->nx < 1 || hm->ny < 1 || !(hm->cell_m > 0))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "lf_scene_georeference: bad arguments");
    if (!has_crs_positions(s))
        return LF_SUCCESS;
    const char *name = scene_name ? scene_name : "scene";
    /* A corner of 0 0 and no CRS: a procedural terrain, or a file that says
     * nothing of where it lies. Its "easting" would only be x_m renamed. */
    bool georef = hm->xll != 0 || hm->yll != 0 || hm->crs;
    const char *none = "the terrain has no georeference (its south-west corner is 0 0 and it has no CRS)";
    double lo[2] = { hm->xll, hm->yll }, ext[2] = { hm->nx * hm->cell_m, hm->ny * hm->cell_m };
    static const char *const axis[2] = { "easting", "northing" };
    for (int i = 0; i < vent_count(s); i++) {
        lf_vent_desc *v = &s->vents[i];
        if (v->shape == LF_VENT_FISSURE && v->crs_points) {
            char sec[96];
            vent_label(s, i, sec, sizeof sec);
            if (!georef)
                return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: [%s] points_crs_m: %s: give points_m, "
                               "metres from its south-west corner", name, sec, none);
            int np = v->n_points > LF_MAX_FISSURE_POINTS ? LF_MAX_FISSURE_POINTS : v->n_points;
            for (int k = 0; k < np; k++)
                for (int a = 0; a < 2; a++) {
                    if (!crs_inside(v->points_m[k][a], lo[a], ext[a]))
                        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                                       "%s: [%s] points_crs_m: point %d must be inside the terrain, %s [%.10g, %.10g] m "
                                       "in its CRS (got %.10g)", name, sec, k + 1, axis[a], lo[a], lo[a] + ext[a],
                                       v->points_m[k][a]);
                    v->points_m[k][a] -= lo[a];
                }
            v->crs_points = false;
            double c[2];
            lf_fissure_centroid(v, c);
            v->x_m = c[0], v->y_m = c[1];
        }
        if (!v->crs_position)
            continue;
        char sec[96];
        vent_label(s, i, sec, sizeof sec);
        if (!georef)
            return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: [%s] easting_m: %s: give x_m and y_m, "
                           "metres from its south-west corner", name, sec, none);
        double en[2] = { v->easting_m, v->northing_m };
        for (int a = 0; a < 2; a++)
            if (!crs_inside(en[a], lo[a], ext[a]))
                return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                               "%s: [%s] %s_m: must be inside the terrain, %s [%.10g, %.10g] m in its CRS (got %.10g)",
                               name, sec, axis[a], axis[a], lo[a], lo[a] + ext[a], en[a]);
        v->x_m = en[0] - lo[0];
        v->y_m = en[1] - lo[1];
        v->crs_position = false;
        v->easting_m = v->northing_m = 0;
    }
    lf_ensemble_desc *e = &s->ensemble;
    if (e->coordinates == LF_COORDINATES_CRS) {
        if (!georef)
            return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                           "%s: [ensemble] coordinates: crs, but %s: give the candidates terrain-local (local)", name, none);
        int nv = e->n_vents < 0 ? 0 : e->n_vents > LF_MAX_ENSEMBLE_VENTS ? LF_MAX_ENSEMBLE_VENTS : e->n_vents;
        for (int i = 0; i < nv; i++)
            for (int a = 0; a < 2; a++) {
                if (!crs_inside(e->vents_m[i][a], lo[a], ext[a]))
                    return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                                   "%s: [ensemble] vents: candidate %d must be inside the terrain, %s [%.10g, %.10g] m "
                                   "in its CRS (got %.10g)", name, i + 1, axis[a], lo[a], lo[a] + ext[a], e->vents_m[i][a]);
                e->vents_m[i][a] -= lo[a];
            }
        if (e->grid_n[0] > 0 || e->grid_n[1] > 0) {
            double *corner[2] = { e->grid_min_m, e->grid_max_m };
            static const char *const key[2] = { "grid_min_m", "grid_max_m" };
            for (int k = 0; k < 2; k++)
                for (int a = 0; a < 2; a++) {
                    if (!crs_inside(corner[k][a], lo[a], ext[a]))
                        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                                       "%s: [ensemble] %s: must be inside the terrain, %s [%.10g, %.10g] m in its CRS "
                                       "(got %.10g)", name, key[k], axis[a], lo[a], lo[a] + ext[a], corner[k][a]);
                    corner[k][a] -= lo[a];
                }
        }
        e->coordinates = LF_COORDINATES_LOCAL;
    }
    return LF_SUCCESS;
}

lf_result lf_scene_validate(const lf_scene *s, const char *scene_name, char *err,
                            size_t err_len)
{
    return validate(s, NULL, scene_name, err, err_len);
}

lf_result lf_scene_validate_terrain(const lf_scene *s, const lf_heightmap *hm,
                                    const char *scene_name, char *err, size_t err_len)
{
    if (!hm || hm->nx < 1 || hm->ny < 1 || !(hm->cell_m > 0))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                       "lf_scene_validate_terrain: bad heightmap");
    lf_result r = validate(s, hm, scene_name, err, err_len);
    if (r || !s->initial.thickness[0])
        return r;
    /* the initial thickness file: read, and checked against the terrain */
    lf_heightmap g = { 0 };
    if (!(r = lf_initial_thickness_read(s, &g, err, err_len)))
        r = lf_initial_check(&g, hm, s->initial.thickness, NULL, NULL, err, err_len);
    lf_heightmap_free(&g);
    return r;
}

/* ---------------------------------------------------------------- resolve */

void lf_scene_resolve(lf_scene *s)
{
    lf_lava_desc *l = &s->lava;
    lf_numerics_desc *n = &s->numerics;
    if (s->terrain.source == LF_TERRAIN_DEFAULT)
        s->terrain.source = (lf_terrain_source)keys[key_index(S_TERRAIN, "source")].def;
    if (l->viscosity_model == LF_VISCOSITY_DEFAULT)
        l->viscosity_model = (lf_viscosity_model)keys[key_index(S_LAVA, "viscosity_model")].def;
    if (n->velocity_model == LF_VELOCITY_DEFAULT)
        n->velocity_model = (lf_velocity_model)keys[key_index(S_NUMERICS, "velocity_model")].def;
    if (n->integrator == LF_INTEGRATOR_DEFAULT || (n->integrator == LF_INTEGRATOR_AUTO && !has_implicit(n->velocity_model)))
        n->integrator = has_implicit(n->velocity_model) ? (lf_integrator)keys[key_index(S_NUMERICS, "integrator")].def
                                                        : LF_INTEGRATOR_EXPLICIT;
    if (s->terrain.reproject == LF_REPROJECT_DEFAULT)
        s->terrain.reproject = (lf_reproject)keys[key_index(S_TERRAIN, "reproject")].def;
    for (int i = 0; i < vent_count(s); i++)
        if (s->vents[i].shape == LF_VENT_SHAPE_DEFAULT)
            s->vents[i].shape = LF_VENT_DISC;
    if (s->ensemble.coordinates == LF_COORDINATES_DEFAULT)
        s->ensemble.coordinates = (lf_coordinates)keys[key_index(S_ENSEMBLE, "coordinates")].def;
    if (s->run.grid_format == LF_GRID_FORMAT_DEFAULT)
        s->run.grid_format = (lf_grid_format)keys[key_index(S_RUN, "grid_format")].def;
    if (s->initial.temperature_k == 0)
        s->initial.temperature_k = s->n_vents > 0 ? s->vents[0].temperature_k : keys[key_index(S_VENT, "temperature_k")].def;
    if (l->viscosity_ref_k == 0)
        l->viscosity_ref_k = s->n_vents > 0 ? s->vents[0].temperature_k
                                            : keys[key_index(S_VENT, "temperature_k")].def;
}

/* ---------------------------------------------------------------- docs */

static void type_text(const keydef *kd, char *buf, size_t len)
{
    int n;
    const char *const *names = enum_names(kd->type, &n);
    switch (kd->type) {
    case V_NUM: snprintf(buf, len, "number"); break;
    case V_NUM_INF: snprintf(buf, len, "number or `inf`"); break;
    case V_BOOL: snprintf(buf, len, "bool"); break;
    case V_COUNT: snprintf(buf, len, "count"); break;
    case V_SIZE2: snprintf(buf, len, "pair"); break;
    case V_RATE_TABLE: snprintf(buf, len, "table"); break;
    case V_TIMES: snprintf(buf, len, "list"); break;
    case V_POINTS: snprintf(buf, len, "list"); break;
    case V_PATH: snprintf(buf, len, "path"); break;
    case V_DIST: snprintf(buf, len, "distribution"); break;
    case V_EPOINTS: snprintf(buf, len, "list"); break;
    case V_VPOINTS: snprintf(buf, len, "list"); break;
    case V_LEVELS: snprintf(buf, len, "list"); break;
    case V_ESHAPE:
    case V_EOP:
    case V_SOURCE:
    case V_VISC:
    case V_VEL:
    case V_INTEG:
    case V_GRIDFMT:
    case V_REPROJ:
    case V_VSHAPE:
    case V_COORD: {
        size_t used = 0;
        for (int i = 1; i < n && used < len; i++) {
            int w = snprintf(buf + used, len - used, "%s`%s`", i > 1 ? " \\| " : "", names[i]);
            used += w > 0 ? (size_t)w : 0;
        }
        if (kd->type == V_SOURCE && used < len)
            snprintf(buf + used, len - used, " \\| path");
        break;
    }
    }
}

static void default_text(const keydef *kd, char *buf, size_t len)
{
    int n;
    const char *const *names = enum_names(kd->type, &n);
    char a[32];
    fmt_num(kd->def, a, sizeof a);
    if (kd->fl & NO_DEF) {
        snprintf(buf, len, "none");
        return;
    }
    switch (kd->type) {
    case V_NUM: snprintf(buf, len, "`%s`", a); break;
    case V_COUNT: snprintf(buf, len, "`%.0f`", kd->def); break;
    case V_NUM_INF: snprintf(buf, len, "`%s`", isinf(kd->def) ? "inf" : a); break;
    case V_BOOL: snprintf(buf, len, "`%s`", kd->def ? "on" : "off"); break;
    case V_SIZE2: snprintf(buf, len, "`%s %s`", a, a); break;
    case V_SOURCE:
    case V_VISC:
    case V_VEL:
    case V_INTEG:
    case V_GRIDFMT:
    case V_ESHAPE:
    case V_EOP:
    case V_REPROJ:
    case V_VSHAPE:
    case V_COORD: snprintf(buf, len, "`%s`", names[(int)kd->def]); break;
    case V_EPOINTS:
    case V_VPOINTS:
    case V_RATE_TABLE:
    case V_POINTS:
    case V_PATH:
    case V_LEVELS:
    case V_DIST: snprintf(buf, len, "none"); break;
    case V_TIMES: {
        size_t used = snprintf(buf, len, "`");
        for (size_t i = 0; i < LF_ARRAY_LEN(default_output_times) && used < len; i++) {
            fmt_num(default_output_times[i], a, sizeof a);
            int w = snprintf(buf + used, len - used, "%s%s", i ? ", " : "", a);
            used += w > 0 ? (size_t)w : 0;
        }
        if (used < len)
            snprintf(buf + used, len - used, "`");
        break;
    }
    }
}

static const char *const when_text[] = {
    [W_ALWAYS] = "", [W_PROCEDURAL] = "flat / plane / volcano: ", [W_PLANE] = "plane: ",
    [W_FILE] = "a file terrain: ",
};

static const char *const section_headings[S_COUNT] = {
    [S_TERRAIN] = "`[terrain]`",
    [S_VENT] = "`[vent]`, `[vent NAME]`",
    [S_LAVA] = "`[lava]`",
    [S_THERMAL] = "`[thermal]`",
    [S_NUMERICS] = "`[numerics]`",
    [S_EFFECTS] = "`[effects]`",
    [S_RUN] = "`[run]`",
    [S_HAZARD] = "`[hazard]`",
    [S_ENSEMBLE] = "`[ensemble]`",
    [S_EDIT] = "`[edit]`, `[edit NAME]`",
    [S_VCHANGE] = "`[vent_change]`, `[vent_change NAME]`",
    [S_INITIAL] = "`[initial]`",
};

static const char *const section_notes[S_COUNT] = {
    [S_THERMAL] = "Used when `[effects] thermal = on`; checked always.",
    [S_ENSEMBLE] = "Read by `lavaflow ensemble` only ([Ensembles](#ensembles)); checked always.",
    [S_EDIT] = "Repeatable, at most 64: a terrain edit applied when a run reaches `at_s` "
               "([Terrain edits](#terrain-edits)).",
    [S_VCHANGE] = "Repeatable, at most 64: a vent's new state from `at_s` on, as `lf_sim_record_vent` "
                  "sets it (a vent's `rate_table` gives its rate over time; this moves it, switches it "
                  "off or on, or replaces its rate). Recorded frames apply none.",
};

void lf_scene_write_key_tables(FILE *f)
{
    for (int sec = 0; sec < S_COUNT; sec++) {
        fprintf(f, "#### %s\n\n", section_headings[sec]);
        if (section_notes[sec])
            fprintf(f, "%s\n\n", section_notes[sec]);
        fprintf(f, "| key | type | default | unit | meaning | valid |\n");
        fprintf(f, "|---|---|---|---|---|---|\n");
        for (int k = 0; k < N_KEYS; k++) {
            const keydef *kd = &keys[k];
            if ((int)kd->sec != sec)
                continue;
            char type[128], def[96], range[128], valid[512];
            type_text(kd, type, sizeof type);
            default_text(kd, def, sizeof def);
            range[0] = '\0';
            if (kd->type == V_NUM || kd->type == V_NUM_INF || kd->type == V_COUNT ||
                kd->type == V_SIZE2)
                range_text(kd, 0, true, range, sizeof range);
            snprintf(valid, sizeof valid, "%s%s%s%s", range[0] ? when_text[kd->when] : "", range,
                     range[0] && kd->also ? "; " : "", kd->also ? kd->also : "");
            fprintf(f, "| `%s` | %s | %s | %s | %s | %s |\n", kd->key, type, def,
                    kd->unit ? kd->unit : "", kd->doc, valid);
        }
        fprintf(f, "\n");
    }
}

/* The value of key kd's default as a scene file spells it. */
static void ini_value(const keydef *kd, char *buf, size_t len)
{
    default_text(kd, buf, len);
    size_t n = strlen(buf);
    if (n >= 2 && buf[0] == '`' && buf[n - 1] == '`') {
        memmove(buf, buf + 1, n - 2);
        buf[n - 2] = '\0';
    }
}

void lf_scene_write_example(FILE *f)
{
    fprintf(f, "```ini\n");
    for (int sec = 0; sec < S_COUNT; sec++) {
        if (sec)
            fprintf(f, "\n");
        if (sec == S_VCHANGE) { /* none by default: the example shows one, commented out */
            fprintf(f, "; [vent_change stop]         ; repeatable: the first vent off at 600 s\n"
                       "; at_s = 600\n; vent = 0\n; on = off\n");
            continue;
        }
        if (sec == S_EDIT) { /* none by default: the example shows one, commented out */
            fprintf(f, "; [edit wall]                ; repeatable: [edit], [edit wall], [edit trench] ...\n"
                       "; at_s = 120\n; shape = line\n; points_m = 40 10, 40 50\n; width_m = 4\n"
                       "; op = raise\n; height_m = 6\n; falloff_m = 1\n");
            continue;
        }
        if (sec == S_VENT)
            fprintf(f, "%-28s; repeatable: [vent], [vent crater], [vent flank] ...\n", "[vent]");
        else
            fprintf(f, "[%s]\n", section_names[sec]);
        for (int k = 0; k < N_KEYS; k++) {
            const keydef *kd = &keys[k];
            if ((int)kd->sec != sec)
                continue;
            if (kd->type == V_RATE_TABLE) {
                fprintf(f, "; %s = 0:5, 3600:2\n", kd->key);
                continue;
            }
            if (kd->type == V_POINTS) {
                fprintf(f, "; %s = 150:200, 250:200\n", kd->key);
                continue;
            }
            if (kd->type == V_VPOINTS) { /* shape = fissure only */
                fprintf(f, "; %s = %s\n", kd->key, strstr(kd->key, "crs") ? "500150 4100200, 500250 4100220" : "150 200, 250 220");
                continue;
            }
            if (kd->type == V_PATH) {
                fprintf(f, "; %s = %s\n", kd->key, kd->sec == S_INITIAL ? "flow.asc" : "vents.asc");
                continue;
            }
            if (kd->type == V_DIST) {
                fprintf(f, "; %s = uniform 1 5\n", kd->key);
                continue;
            }
            if (kd->type == V_LEVELS) {
                fprintf(f, "; %s = %s\n", kd->key,
                        strstr(kd->key, "thickness") ? "0.5, 2, 5"
                        : strstr(kd->key, "outline") ? "0.1, 0.5, 0.9"
                                                     : "3600, 86400");
                continue;
            }
            if (kd->fl & NO_DEF) { /* instead of x_m, y_m: a vent gives one pair */
                fprintf(f, "; %s = %s\n", kd->key, strcmp(kd->key, "easting_m") ? "5108200" : "557900");
                continue;
            }
            char v[128], line[192];
            ini_value(kd, v, sizeof v);
            snprintf(line, sizeof line, "%s = %s", kd->key, v);
            if (kd->type == V_SOURCE)
                fprintf(f, "%-28s; flat | plane | volcano | PATH.png | PATH.asc | PATH.tif\n", line);
            else
                fprintf(f, "%s\n", line);
        }
    }
    fprintf(f, "```\n");
}
