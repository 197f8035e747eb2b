/*
 * lavaflow: real-time lava-flow simulation on Vulkan compute.
 *
 * The one public header. Every public name starts with lf_ / LF_.
 * Units are SI everywhere (m, s, kg, K, Pa s). Horizontal positions are metres
 * in terrain-local coordinates: origin at the terrain's south-west corner,
 * x east, y north.
 *
 * Conventions (libplacebo / sokol style):
 *  - Functions return lf_result; on failure a message goes to the log callback
 *    (and, for the scene/terrain loaders, into the caller's error buffer).
 *  - The library never prints on its own and never exits or aborts on bad input.
 *  - Desc structs are filled with designated initialisers; a zero field means
 *    "default" unless the comment says otherwise.
 *  - lf_*_destroy(&handle) accepts NULL and a NULL handle, and sets it to NULL.
 */
#ifndef LAVAFLOW_H
#define LAVAFLOW_H

#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LF_VERSION_MAJOR 0
#define LF_VERSION_MINOR 1
#define LF_VERSION_PATCH 0

#if defined(_WIN32)
#define LF_API
#else
#define LF_API __attribute__((visibility("default")))
#endif

/* ---------------------------------------------------------------- results */

typedef enum lf_result {
    LF_SUCCESS = 0,
    LF_ERROR_INVALID_ARGUMENT, /* NULL handle, bad parameter value, API misuse */
    LF_ERROR_PARSE,            /* malformed scene file or key */
    LF_ERROR_IO,               /* file missing, unreadable, unwritable */
    LF_ERROR_FORMAT,           /* corrupt or unsupported heightmap */
    LF_ERROR_NO_DEVICE,        /* no Vulkan device, or none matches lf_context_desc.device */
    LF_ERROR_VULKAN,           /* a Vulkan call failed */
    LF_ERROR_LIMIT,            /* request exceeds a device or library limit */
    LF_ERROR_OUT_OF_MEMORY,
} lf_result;

LF_API const char *lf_result_string(lf_result r);

typedef enum lf_log_level {
    LF_LOG_ERROR = 0,
    LF_LOG_WARN,
    LF_LOG_INFO,
    LF_LOG_DEBUG,
} lf_log_level;

/* Called from the thread that called into the library. msg has no newline. */
typedef void (*lf_log_fn)(void *user, lf_log_level level, const char *msg);

/* ---------------------------------------------------------------- scene */

#define LF_MAX_VENTS 16
#define LF_MAX_RATE_POINTS 32
#define LF_MAX_FISSURE_POINTS 8 /* a fissure vent's polyline: at most this many vertices */
#define LF_MAX_OUTPUT_TIMES 256
#define LF_PATH_MAX 1024

typedef enum lf_terrain_source {
    LF_TERRAIN_DEFAULT = 0, /* = LF_TERRAIN_VOLCANO */
    LF_TERRAIN_FLAT,
    LF_TERRAIN_PLANE,
    LF_TERRAIN_VOLCANO,
    LF_TERRAIN_FILE, /* .png (8/16-bit grey), .asc (ESRI ASCII grid), or with GDAL a GeoTIFF
                        or any single-band raster GDAL reads */
} lf_terrain_source;

/* What a file terrain in a geographic (degree) CRS becomes (docs/FORMATS.md,
 * [terrain] reproject). */
typedef enum lf_reproject {
    LF_REPROJECT_DEFAULT = 0, /* = none */
    LF_REPROJECT_NONE,        /* refused: its cells are not metres */
    LF_REPROJECT_UTM,         /* warped through GDAL to the UTM zone of its centre (needs GDAL) */
} lf_reproject;

typedef struct lf_terrain_desc {
    lf_terrain_source source;
    char path[LF_PATH_MAX];      /* LF_TERRAIN_FILE */
    double size_m[2];            /* extent in x, y for flat / plane / volcano */
    double cell_m;               /* grid spacing; PNG: metres per pixel */
    double slope_deg;            /* plane */
    double downhill_azimuth_deg; /* plane: 0 = +x (east), 90 = +y (north) */
    double elevation_unit_m;     /* PNG: metres per grey level */
    double elevation_offset_m;   /* PNG: elevation of grey level 0 */
    lf_reproject reproject;      /* a DEM in a geographic (degree) CRS: refused, or warped to UTM */
} lf_terrain_desc;

/* A vent's shape (docs/FORMATS.md, [vent] shape). */
typedef enum lf_vent_shape {
    LF_VENT_SHAPE_DEFAULT = 0, /* = disc */
    LF_VENT_DISC,              /* a disc of radius_m about (x_m, y_m) */
    LF_VENT_FISSURE,           /* a band of width_m along the polyline points_m: the rate spread by length */
} lf_vent_shape;

typedef struct lf_vent_desc {
    char name[64]; /* "" for a plain [vent] section, else the section's second word */
    double x_m, y_m, radius_m; /* x_m, y_m: terrain-local centre (a fissure: its polyline's centroid) */
    /* A fissure: n_points >= 2 vertices, terrain-local (with crs_points,
     * easting northing in the terrain's CRS until lf_scene_georeference makes
     * them local). Its x_m, y_m are the polyline's length-weighted centroid
     * (lf_scene_load and lf_scene_georeference set them); the simulation
     * emits along points_m - centroid + (x_m, y_m), so moving the centre
     * moves the whole fissure. */
    lf_vent_shape shape;
    int n_points;
    double points_m[LF_MAX_FISSURE_POINTS][2];
    bool crs_points;
    double width_m; /* fissure: full width of the band */
    /* With crs_position, the centre is (easting_m, northing_m) in the terrain's CRS
     * and x_m, y_m are not yet known: lf_scene_georeference sets them (x_m =
     * easting_m - xll, y_m = northing_m - yll) and clears crs_position and these
     * two (to 0), so a resolved scene is the one x_m, y_m would have given. */
    bool crs_position;
    double easting_m, northing_m;
    double volume_m3; /* > 0: released at t = 0 as a uniform cylinder */
    double rate_m3s;  /* constant effusion rate between start_s and stop_s */
    int n_rate_points; /* > 0: piecewise-linear table replaces rate_m3s */
    double rate_t_s[LF_MAX_RATE_POINTS];
    double rate_q_m3s[LF_MAX_RATE_POINTS];
    double start_s, stop_s; /* stop_s may be INFINITY */
    double temperature_k;
} lf_vent_desc;

typedef enum lf_viscosity_model {
    LF_VISCOSITY_DEFAULT = 0, /* = constant */
    LF_VISCOSITY_CONSTANT,
    LF_VISCOSITY_EXPONENTIAL,
    LF_VISCOSITY_VFT,
} lf_viscosity_model;

typedef struct lf_lava_desc {
    double density_kgm3;
    lf_viscosity_model viscosity_model;
    double viscosity_pas;     /* constant value, or value at the eruption temperature */
    double viscosity_b_per_k; /* exponential */
    double viscosity_ref_k;   /* exponential: temperature of viscosity_pas (0 = the first vent's) */
    double vft_a, vft_b, vft_c;
    double viscosity_max_pas;
    double yield_strength_pa;
} lf_lava_desc;

typedef struct lf_thermal_desc {
    double ambient_k, ground_k;
    double specific_heat_jkgk;
    double emissivity;
    double convection_wm2k;
    double ground_conductivity_wmk; /* conduction to the ground */
    double lava_conductivity_wmk;   /* lateral conduction between particles (SPH Laplacian), and the crust's */
    double solidus_k;               /* with solidify on, lava below this joins the terrain */
    bool crust; /* heat leaves the core through conductive boundary layers growing with the lava's age
                   (docs/METHOD.md §5); false: from the depth-averaged temperature, across the whole thickness */
} lf_thermal_desc;

typedef enum lf_velocity_model {
    LF_VELOCITY_DEFAULT = 0, /* = green */
    LF_VELOCITY_LOCAL,        /* lubrication: u = -(rho g h^2 / 3 mu) grad S */
    LF_VELOCITY_GREEN,        /* Shepard-normalised K0 Green's kernel, full K0 */
    LF_VELOCITY_GREEN_SERIES, /* the slides' two-term K0 series ("W_new") */
    LF_VELOCITY_EXPLICIT,     /* inertial shallow water with explicit viscosity */
} lf_velocity_model;

#define LF_MAX_IMPLICIT_ITERATIONS 200 /* numerics.implicit_max_iterations at most */

/* How a step advances the thickness (docs/METHOD.md). */
typedef enum lf_integrator {
    LF_INTEGRATOR_DEFAULT = 0, /* = auto with the local and green velocity models, else explicit */
    LF_INTEGRATOR_EXPLICIT,     /* explicit Euler: dt bounded by the diffusive limit l^2 / D */
    LF_INTEGRATOR_IMPLICIT,     /* the velocity solved implicitly (preconditioned CG on the GPU): dt bounded by the advective CFL only; local and green */
    LF_INTEGRATOR_AUTO,         /* each step explicit or implicit, whichever its bounds make cheaper (chosen on the GPU); local and green */
} lf_integrator;

typedef struct lf_numerics_desc {
    double particle_spacing_m;   /* sets particle volume and the reference kernel radius */
    double particle_height_m;    /* effusion: particle volume = spacing^2 * this */
    double kernel_radius_factor; /* eta: l_i = eta * sqrt(V_i / h_i) */
    double kernel_growth_max;    /* cap: l_i <= this * eta * spacing */
    bool thickness_correction;   /* the thickness sum's own term corrected for its lattice bias (docs/METHOD.md §2) */
    bool well_balanced;          /* a shore's bed slope with the thickness's edge normalisation (docs/METHOD.md §2) */
    lf_velocity_model velocity_model;
    double shape_factor; /* beta */
    double cfl;          /* fraction of the advective and diffusive step bounds */
    double max_dt_s;     /* upper bound on a step */
    double fixed_dt_s;   /* > 0: every step takes this dt, ignoring the bounds (stability studies) */
    bool fixed_steps;    /* with fixed_dt_s: steps are never shortened to land on a target time, so they
                          * do not depend on frame or output times (docs/METHOD.md, "Time stepping") */
    uint32_t max_particles;
    lf_integrator integrator;
    double implicit_tolerance;         /* implicit: relative residual of the velocity solve */
    uint32_t implicit_max_iterations;  /* implicit: CG iterations recorded per step */
    double auto_switch_ratio;          /* auto: a step is explicit when its bound is at least this fraction of the implicit step's */
} lf_numerics_desc;

typedef struct lf_effects_desc {
    bool thermal;
    bool solidify; /* needs thermal */
} lf_effects_desc;

/* The file format of the grid outputs (docs/FORMATS.md, "Outputs"). */
typedef enum lf_grid_format {
    LF_GRID_FORMAT_DEFAULT = 0, /* = asc */
    LF_GRID_FORMAT_ASC,         /* ESRI ASCII grid, NAME.asc */
    LF_GRID_FORMAT_TIF,         /* Float32 GeoTIFF with the terrain's CRS, NAME.tif; needs GDAL */
} lf_grid_format;

typedef struct lf_run_desc {
    double end_s;
    int n_output_times; /* explicit list, sorted ascending */
    double output_times_s[LF_MAX_OUTPUT_TIMES];
    double output_every_s; /* > 0: replaces the list */
    lf_grid_format grid_format;
    /* SPEED_M_S DURATION_S: once no vent emits any more, the run stops when the
     * largest speed has stayed below SPEED_M_S for DURATION_S, end_s the cap
     * (lf_stats.stopped); 0 0: off */
    double stop_when_still[2];
} lf_run_desc;

/* Per-run hazard fields (docs/FORMATS.md, "Hazard outputs"): sampled at
 * every multiple of interval_s and at every read, so an arrival time is the
 * first sample at which the lava was thicker than threshold_m (resolution:
 * interval_s). */
typedef struct lf_hazard_desc {
    bool outputs;       /* the hazard pass and fields (LF_FIELD_ARRIVAL ...); off: none allocated */
    double threshold_m; /* lava thicker than this has arrived */
    double interval_s;  /* sampling period while advancing */
} lf_hazard_desc;

#define LF_MAX_ENSEMBLE_VENTS 256
#define LF_MAX_ENSEMBLE_LEVELS 16

/* A list of map levels ([ensemble] exceed_thickness_m, arrival_within_s,
 * outline_levels):
 * n values, strictly increasing. */
typedef struct lf_level_list {
    int n;
    double v[LF_MAX_ENSEMBLE_LEVELS];
} lf_level_list;

/* A sampled ensemble parameter. FIXED keeps the base scene's value. */
typedef enum lf_distribution_kind {
    LF_DIST_FIXED = 0,
    LF_DIST_UNIFORM,   /* in [a, b] */
    LF_DIST_LOGNORMAL, /* median a, standard deviation b of the natural log */
} lf_distribution_kind;

typedef struct lf_distribution {
    lf_distribution_kind kind;
    double a, b;
} lf_distribution;

/* How [ensemble] vents, grid_min_m and grid_max_m are read. */
typedef enum lf_coordinates {
    LF_COORDINATES_DEFAULT = 0, /* = local */
    LF_COORDINATES_LOCAL,       /* terrain-local metres from the south-west corner */
    LF_COORDINATES_CRS,         /* easting, northing in the terrain's CRS (lf_scene_georeference makes them local) */
} lf_coordinates;

/* `lavaflow ensemble` (docs/FORMATS.md, "Ensembles"): each member moves the
 * scene's first vent to a candidate position and samples its rate, its
 * duration and the lava viscosity. Ignored by lf_sim. */
typedef struct lf_ensemble_desc {
    uint32_t members;
    uint32_t seed;
    int n_vents;                                 /* listed candidate vent positions */
    double vents_m[LF_MAX_ENSEMBLE_VENTS][2];
    double grid_min_m[2], grid_max_m[2];         /* a grid of candidates from min to max ... */
    double grid_n[2];                            /* ... with this many points per axis (0: no grid) */
    lf_coordinates coordinates;                  /* of vents_m, grid_min_m and grid_max_m */
    lf_distribution rate_m3s, duration_s, viscosity_pas;
    lf_distribution fissure_azimuth_deg, fissure_length_m; /* the first vent a fissure: turned and scaled about its centre */
    double terrain_sigma_m, terrain_correlation_m; /* > 0: each member's terrain perturbed (lf_heightmap_perturb) */
    char vent_raster[LF_PATH_MAX];               /* "" or a vent-probability raster (replaces the candidates) */
    lf_level_list exceed_thickness_m;            /* P(max thickness > x) maps, one per x */
    lf_level_list arrival_within_s;              /* P(arrival <= T) maps, one per T */
    lf_level_list outline_levels;                /* iso-probability outlines (P >= level), one per level */
} lf_ensemble_desc;

/* A terrain edit (lf_sim_record_terrain_edit, and the scene's [edit NAME]
 * sections: docs/FORMATS.md, docs/METHOD.md "Terrain edits"). Declared here
 * because lf_scene holds the scene's edits. */
typedef enum lf_edit_shape { LF_EDIT_DISC = 0, LF_EDIT_BOX, LF_EDIT_LINE } lf_edit_shape;
typedef enum lf_edit_op { LF_EDIT_RAISE = 0, LF_EDIT_LOWER, LF_EDIT_SET, LF_EDIT_CARVE, LF_EDIT_BUILD } lf_edit_op;
#define LF_MAX_EDIT_POINTS 16
typedef struct lf_terrain_edit {
    lf_edit_shape shape;
    lf_edit_op op;       /* raise/lower by height_m; set to height_m; carve: lower to height_m where above; build: raise to height_m where below */
    int n_points;        /* line: 2..LF_MAX_EDIT_POINTS vertices; disc and box: 1 (the centre) */
    double points_m[LF_MAX_EDIT_POINTS][2]; /* terrain-local metres */
    double radius_m;     /* disc */
    double width_m;      /* line (full width) and box */
    double length_m, angle_deg; /* box: along-axis length, axis angle from +x (east), counter-clockwise */
    double height_m;     /* raise/lower: amount; set/carve/build: absolute elevation, m */
    double falloff_m;    /* smooth falloff band outside the shape (smoothstep weight 1 -> 0) */
} lf_terrain_edit;

#define LF_MAX_EDITS 64

/* A scene's [edit NAME] section: the edit, applied when lf_sim_advance_to
 * (and so every headless run) reaches at_s. Recorded frames apply none. */
typedef struct lf_scene_edit {
    double at_s;   /* simulated time of the edit, s */
    char name[64];
    lf_terrain_edit edit;
} lf_scene_edit;

#define LF_MAX_VENT_CHANGES 64

/* A scene's [vent_change NAME] section: vent `vent` (scene order) takes a
 * new state when lf_sim_advance_to (and so every headless run) reaches at_s,
 * as lf_sim_record_vent gives it. Values below 0 keep the vent's own
 * (rate_m3s: its current rate or schedule). Recorded frames apply none. */
typedef struct lf_scene_vent_change {
    double at_s;
    char name[64];
    uint32_t vent;
    bool on;
    double x_m, y_m, radius_m, rate_m3s, temperature_k;
} lf_scene_vent_change;

/* Lava present at t = 0 (docs/FORMATS.md, "Initial lava"): a thickness grid,
 * seeded as particles that hold its integral (lf_sim_desc.initial_thickness,
 * or this file, which lf_sim_create reads). */
typedef struct lf_initial_desc {
    char thickness[LF_PATH_MAX]; /* "" or a thickness raster, m (.asc, or what GDAL reads) */
    double temperature_k;        /* 0: the first vent's temperature_k (no vent: that key's default) */
} lf_initial_desc;

typedef struct lf_scene {
    lf_terrain_desc terrain;
    int n_vents;
    lf_vent_desc vents[LF_MAX_VENTS];
    lf_lava_desc lava;
    lf_thermal_desc thermal;
    lf_numerics_desc numerics;
    lf_effects_desc effects;
    lf_run_desc run;
    lf_hazard_desc hazard;
    lf_ensemble_desc ensemble;
    int n_edits;                        /* [edit NAME] sections, in file order */
    lf_scene_edit edits[LF_MAX_EDITS];
    int n_vent_changes;
    lf_scene_vent_change vent_changes[LF_MAX_VENT_CHANGES];
    lf_initial_desc initial;
} lf_scene;

/* Fills *scene with the defaults of the scene key table (docs/FORMATS.md; no
 * vents). Start every scene from it: in lf_scene a zero is a value, checked
 * as such, except the *_DEFAULT enum values, lava.viscosity_ref_k (the first
 * vent's temperature) and a file terrain's cell_m and elevation_unit_m (the
 * sidecar's, else 1). */
LF_API void lf_scene_defaults(lf_scene *scene);

/*
 * Parses an INI scene file, then applies overrides ("section.key=value", as
 * the CLI's --set). path may be NULL to start from defaults plus overrides.
 * On failure writes one line (no newline) such as
 *   "scene.ini:12: [lava] viscosity_pas: not a number: 'abc'" into err.
 */
LF_API lf_result lf_scene_load(lf_scene *scene, const char *path,
                               const char *const *overrides, int n_overrides,
                               char *err, size_t err_len);

/* Checks physical sanity (positive viscosity, vents inside the terrain...). */
LF_API lf_result lf_scene_validate(const lf_scene *scene, const char *scene_name,
                                   char *err, size_t err_len);

/* ---------------------------------------------------------------- terrain */

/* A heightfield with heights at cell centres. Row 0 is the SOUTH edge:
 * z[j * nx + i] is the height at x = (i + 0.5) cell_m, y = (j + 0.5) cell_m.
 * (File formats store north first; the loaders and writers flip.) */
typedef struct lf_heightmap {
    int nx, ny;
    double cell_m;
    double xll, yll; /* georeference of the south-west corner, kept for output only */
    double png_unit_m, png_offset_m; /* a PNG source's grey-level scale (0: not a PNG), for output */
    float *z;        /* nx * ny, owned; NAN marks NODATA */
    char *crs;       /* owned, or NULL (unknown): the CRS of xll, yll, for output only, as OGC
                        WKT (a DEM read through GDAL) or "EPSG:n" (a PNG sidecar's "epsg") */
} lf_heightmap;

/* Builds the scene's terrain (procedural or from file). */
LF_API lf_result lf_terrain_build(const lf_terrain_desc *desc, lf_heightmap *out,
                                  char *err, size_t err_len);
LF_API void lf_heightmap_free(lf_heightmap *hm);

/* A single-band raster of any grid and CRS GDAL reads, resampled onto
 * onto's grid (its corner, cell and size; from the raster's CRS to onto's
 * where both are known): area-weighted averages where the cells shrink (its
 * cells smaller than onto's), the covering cell's value where they grow or
 * stay (its cells at least as large). Cells it does not
 * cover, and its NODATA, are NAN. out (free with lf_heightmap_free) has
 * onto's grid. A build without GDAL returns LF_ERROR_FORMAT, saying so
 * in err. ([ensemble] vent_raster on its own grid.) */
LF_API lf_result lf_raster_resample(const char *path, const lf_heightmap *onto, lf_heightmap *out, char *err,
                                    size_t err_len);

/* DEM uncertainty ([ensemble] terrain_sigma_m, docs/FORMATS.md "Terrain
 * uncertainty in ensembles"): adds to every height of hm a stationary
 * Gaussian random field of mean 0, standard deviation sigma_m and
 * correlation exp(-(r / correlation_m)^2) (so 1/e at the correlation
 * length), white noise from splitmix64(seed) smoothed by a separable
 * Gaussian kernel (standard deviation correlation_m / 2) over a margin of
 * three kernel widths beyond the edges. The same arguments give the same
 * field, bit for bit, on one machine. NODATA stays NODATA. sigma_m 0 leaves
 * hm as it is. LF_ERROR_INVALID_ARGUMENT for a negative or non-finite sigma_m
 * or correlation_m <= 0; LF_ERROR_OUT_OF_MEMORY. */
LF_API lf_result lf_heightmap_perturb(lf_heightmap *hm, double sigma_m, double correlation_m, uint64_t seed);

/* Whether this build reads and writes rasters through GDAL (GeoTIFF and the
 * other formats GDAL reads as terrain; GeoTIFF grid outputs). */
LF_API bool lf_have_gdal(void);

/* lf_scene_validate, with the vents and the particle spacing checked against
 * the heightmap the simulation gets (nx * cell_m by ny * cell_m), whatever the
 * terrain source. lf_sim_create runs it. */
LF_API lf_result lf_scene_validate_terrain(const lf_scene *scene, const lf_heightmap *terrain,
                                           const char *scene_name, char *err, size_t err_len);

/* Turns the positions a scene gives in the terrain's CRS (a vent's easting_m /
 * northing_m, [ensemble] coordinates = crs) into terrain-local metres, x =
 * easting - xll and y = northing - yll, each checked to lie on the terrain; a
 * terrain without a georeference (xll = yll = 0 and no CRS, e.g. flat / plane /
 * volcano) refuses them. Run it once the terrain is built, before
 * lf_scene_validate_terrain and lf_scene_hash; a scene without such positions is
 * left as it is, so a second call changes nothing. lf_sim_create and
 * lf_scene_validate_terrain apply it to their own copy of the scene. */
LF_API lf_result lf_scene_georeference(lf_scene *scene, const lf_heightmap *terrain, const char *scene_name,
                                       char *err, size_t err_len);

/* ---------------------------------------------------------------- context */

typedef struct lf_context lf_context;

/* Host-owned Vulkan objects for the drop-in path. The host keeps ownership;
 * lf_context_destroy never destroys them. The queue family must support compute. */
typedef struct lf_vulkan_import {
    void *instance;        /* VkInstance */
    void *physical_device; /* VkPhysicalDevice */
    void *device;          /* VkDevice */
    uint32_t queue_family;
    uint32_t queue_index;
    void *get_instance_proc_addr; /* PFN_vkGetInstanceProcAddr */
    bool dynamic_rendering; /* the host enabled dynamicRendering (needed only by lf_renderer) */
} lf_vulkan_import;

typedef struct lf_context_desc {
    lf_log_fn log;   /* NULL: silent */
    void *log_user;
    lf_log_level log_level; /* messages up to this level reach log (0 = errors only) */
    bool validation; /* enable VK_LAYER_KHRONOS_validation */
    const char *device; /* index or name substring; NULL: discrete > integrated > CPU */
    const lf_vulkan_import *import; /* NULL: create our own instance and device */
    /* Own instance only: extra instance extensions (e.g. from
     * SDL_Vulkan_GetInstanceExtensions), and VK_KHR_swapchain on the device. */
    const char *const *instance_extensions;
    uint32_t n_instance_extensions; /* at most 16 */
    bool present;
    /* Host integration. allocator: a VkAllocationCallbacks * (copied), used
     * for every Vulkan object lavaflow creates on the device and destroys
     * (buffers, memory, images, pipelines, layouts, pools of descriptors and
     * queries, fences, the pipeline cache; NULL: the driver's). Not for an own
     * instance, device and command pool: drivers allocate command memory
     * from those, and Mesa's lavapipe 22 frees some of it with free() (a crash
     * with any host allocator). pipeline_cache: a VkPipelineCache the host owns, used for
     * every pipeline lavaflow creates (NULL: one of lavaflow's own, seeded with
     * pipeline_cache_data / pipeline_cache_size, e.g. what
     * lf_context_pipeline_cache_data gave an earlier run; a driver ignores
     * data it did not write). */
    const void *allocator;
    void *pipeline_cache;
    const void *pipeline_cache_data;
    size_t pipeline_cache_size;
} lf_context_desc;

LF_API lf_result lf_context_create(const lf_context_desc *desc, lf_context **out);
LF_API void lf_context_destroy(lf_context **ctx);
/* Name of the selected device, valid while ctx lives. */
LF_API const char *lf_context_device_name(const lf_context *ctx);
/* The Vulkan objects in use (created or imported), for a host that draws
 * or presents with the same device. The queue is the one lavaflow submits to. */
LF_API void lf_context_vulkan(const lf_context *ctx, lf_vulkan_import *out);
/* The pipeline cache's data (vkGetPipelineCacheData), to seed a later
 * context with: data NULL sets *size to the bytes needed; otherwise at most
 * *size bytes are written and *size set (LF_ERROR_LIMIT when they do not all
 * fit). The cache holds the pipelines created so far. */
LF_API lf_result lf_context_pipeline_cache_data(const lf_context *ctx, void *data, size_t *size);
/* Number of validation-layer errors and warnings reported so far. */
LF_API uint32_t lf_context_validation_messages(const lf_context *ctx);

/* ---------------------------------------------------------------- simulation */

typedef struct lf_sim lf_sim;

typedef struct lf_sim_desc {
    const lf_scene *scene;         /* copied */
    const lf_heightmap *terrain;   /* copied to the device */
    bool profile; /* time every pass with GPU timestamp queries (lf_sim_passes); ignored where the queue has none */
    bool full_barriers; /* a full barrier after every dispatch instead of the pass table's narrow ones (to measure them) */
    uint32_t frames_in_flight; /* slots of the query and poll ring (lf_sim_record_query), 1..8 (0: 2) */
    uint32_t max_vents; /* vents the simulation may have, the scene's and those lf_sim_record_add_vent adds
                         * (at most LF_MAX_VENTS; 0: the scene's, none added) */
    /* Lava at t = 0: a thickness grid (m; NAN: none) placed on the terrain by
     * its xll, yll against the terrain's, any nx, ny and cell_m; copied. NULL:
     * the scene's [initial] thickness file, read with lf_initial_thickness_read
     * (none: no initial lava). */
    const lf_heightmap *initial_thickness;
} lf_sim_desc;

/* lf_particle.vent of the lava seeded from the initial thickness. */
#define LF_VENT_INITIAL UINT32_MAX

/* Reads the scene's [initial] thickness file into *out (the terrain readers:
 * .asc, or with GDAL a GeoTIFF or what GDAL reads; NAN marks NODATA), with
 * its georeference. "" in the scene: *out is left empty (z NULL) and
 * LF_SUCCESS. On failure one line naming the file into err.
 * lf_scene_validate_terrain and lf_sim_create check the grid against the
 * terrain: values >= 0 or NODATA, lava only on the terrain, not all 0. */
LF_API lf_result lf_initial_thickness_read(const lf_scene *scene, lf_heightmap *out, char *err, size_t err_len);

typedef struct lf_particle {
    float x_m, y_m, volume_m3, thickness_m, temperature_k, u_ms, v_ms, kernel_m;
    uint32_t id, vent; /* vent: the scene vent that emitted it, or LF_VENT_INITIAL */
} lf_particle;

typedef struct lf_stats {
    double t_s;
    uint64_t steps;
    uint32_t particles;
    double lava_m3;       /* sum of live particle volumes */
    double emitted_m3;
    double solidified_m3;
    double outflow_m3;
    double capped_m3;     /* volume not emitted because max_particles was reached */
    double max_thickness_m;
    double max_speed_ms;
    double min_dt_s, last_dt_s;
    /* implicit integrator (0 with explicit): CG iterations over all
     * solves, those of the last solve, and the steps redone at half dt
     * because a solve did not converge or moved a particle too far */
    uint64_t implicit_iterations;
    uint32_t implicit_last_iterations;
    uint32_t implicit_retries;
    /* the steps taken implicitly (implicit: all; auto: those it chose
     * implicit; steps - implicit_steps went explicitly) */
    uint64_t implicit_steps;
    bool stopped; /* [run] stop_when_still ended the run: the lava stopped at t_s */
} lf_stats;

LF_API lf_result lf_sim_create(lf_context *ctx, const lf_sim_desc *desc, lf_sim **out);
LF_API void lf_sim_destroy(lf_sim **sim);

/* Advances the simulation to time t_s (seconds since the start). Submits
 * batches of sub-steps; dt is chosen and applied on the GPU, and the CPU only
 * reads the clock back once per batch. Blocks until done. */
LF_API lf_result lf_sim_advance_to(lf_sim *sim, double t_s);
/* Advances n simulations of one context, sims[i] to t_s[i], together: each
 * round submits a batch of every simulation not yet at its time, then waits
 * for them all, so that several small simulations keep one device busy.
 * Each ends exactly as lf_sim_advance_to(sims[i], t_s[i]) would have left it.
 * Blocks until all are done or one fails (the others then stop between
 * batches, short of their times). LF_ERROR_INVALID_ARGUMENT for n = 0, a
 * NULL or repeated simulation, simulations of different contexts or a bad
 * time. */
LF_API lf_result lf_sim_advance_many(lf_sim *const *sims, uint32_t n, const double *t_s);

/* Reads the state back (blocking). particles may be NULL; *n_particles gets the
 * live count; at most max_particles are written. */
LF_API lf_result lf_sim_read(lf_sim *sim, lf_stats *stats, lf_particle *particles,
                             uint32_t max_particles, uint32_t *n_particles);

/* Gridded fields on the terrain grid (nx * ny floats, row 0 south), built on
 * the GPU by gathers over the neighbour grid. */
typedef enum lf_field {
    LF_FIELD_THICKNESS = 0, /* lava thickness, m (0 where there is no lava) */
    LF_FIELD_TEMPERATURE,   /* lava temperature, K (NAN where there is no lava) */
    LF_FIELD_TERRAIN,       /* current terrain height, m (input + deposit) */
    LF_FIELD_DEPOSIT,       /* solidified lava added to the terrain, m */
    /* hazard.outputs only (LF_ERROR_INVALID_ARGUMENT without), sampled as of now: */
    LF_FIELD_MAX_THICKNESS, /* largest thickness sampled so far, m */
    LF_FIELD_ARRIVAL,       /* first sample time with thickness > hazard.threshold_m, s (NAN: none yet) */
    LF_FIELD_INUNDATED,     /* 1 where the lava has arrived, else 0 */
} lf_field;
LF_API lf_result lf_sim_read_field(lf_sim *sim, lf_field field, float *out);
/* = lf_sim_read_field(sim, LF_FIELD_THICKNESS, out) */
LF_API lf_result lf_sim_read_thickness(lf_sim *sim, float *out);

/* The passes of one step, in order of first dispatch; a pass dispatched
 * twice per step is one entry. With lf_sim_desc.profile, gpu_ms is the GPU
 * time spent in it (timestamp queries around each dispatch, summed over the
 * active steps since creation or lf_sim_profile_reset). Returns the number of
 * passes and fills at most max entries. */
typedef struct lf_pass_report {
    const char *name;    /* the shader, e.g. "velocity" */
    uint32_t per_step;   /* dispatches of it in one step (the implicit solve's iterations: as recorded
                          * now, or with profile the mean over the profiled steps, since the recorded
                          * iterations follow the solves' needs) */
    uint64_t dispatches; /* dispatches recorded in active steps so far */
    double gpu_ms;
} lf_pass_report;
LF_API uint32_t lf_sim_passes(const lf_sim *sim, lf_pass_report *out, uint32_t max);
/* True when the simulation records timestamps (profile requested and supported). */
LF_API bool lf_sim_profiling(const lf_sim *sim);
LF_API void lf_sim_profile_reset(lf_sim *sim);

/* Device memory the simulation holds, one entry per buffer. Returns the count. */
typedef struct lf_buffer_report {
    const char *name;
    uint64_t bytes;
} lf_buffer_report;
LF_API uint32_t lf_sim_buffers(const lf_sim *sim, lf_buffer_report *out, uint32_t max);

/* Current simulated time and step count without a device round trip (as of the
 * last batch). */
LF_API double lf_sim_time(const lf_sim *sim);
/* The latest time that lf_sim_advance_to / _many was asked for and reached,
 * exactly as given (lf_sim_time is the GPU's float clock, which may stand a
 * rounding short of it); 0 before any; after lf_sim_load, the saved one. */
LF_API double lf_sim_time_reached(const lf_sim *sim);

/* Moves vent `vent` (scene order) to (x_m, y_m), terrain-local metres. Takes
 * effect from the next step; emission already under way continues there.
 * Submits and waits; lf_sim_record_vent records the same into a frame. */
LF_API lf_result lf_sim_set_vent_position(lf_sim *sim, int vent, double x_m, double y_m);

/* Terrain edits (the types are above lf_scene). */
/* Records the edit into cmd (no submit): only the edited region is recomputed.
 * The edit changes the terrain (LF_FIELD_TERRAIN, terrain_final, the surface
 * image's R from the next surface refresh) and its gradient where the shape
 * and its falloff band reach; lava stays on the new surface and the deposit
 * is untouched. An edit wholly outside the terrain records nothing.
 * LF_ERROR_INVALID_ARGUMENT for a bad shape, op, point count or a negative or
 * non-finite size. Order it against lavaflow's other recorded work as
 * recorded: it waits for earlier commands of cmd and later ones wait for it. */
LF_API lf_result lf_sim_record_terrain_edit(lf_sim *sim, void *cmd, const lf_terrain_edit *edit);
/* lf_sim_record_terrain_edit into a command buffer of its own, submitted and
 * waited for: this call SUBMITS (for headless tools, not for a frame loop). */
LF_API lf_result lf_sim_terrain_edit(lf_sim *sim, const lf_terrain_edit *edit);

/* A vent's run-time state (lf_sim_vent_state, lf_sim_record_vent). */
typedef struct lf_vent_state {
    bool on;              /* off: emits nothing; its emitted lava stays and stays in the ledger */
    double x_m, y_m;      /* centre, terrain-local metres (inside the terrain) */
    double radius_m;      /* > 0 */
    double rate_m3s;      /* constant effusion rate from now on, >= 0; < 0: the vent's own schedule
                           * (the scene's rate_m3s or rate_table between start_s and stop_s) */
    double temperature_k; /* > 0 */
} lf_vent_state;
/* The state of vent `vent` (scene order, then the added ones) as last set. */
LF_API lf_result lf_sim_vent_state(const lf_sim *sim, int vent, lf_vent_state *out);
/* Records the change into cmd (no submit; from the next recorded step). A
 * vent released at t = 0 that has no effusion of its own gets one, if the
 * simulation has room for another GPU vent (16 in all, a scene vent with a
 * release and an effusion taking two) and was created able to emit (an
 * effusive vent, or max_vents above the scene's count). */
LF_API lf_result lf_sim_record_vent(lf_sim *sim, void *cmd, int vent, const lf_vent_state *state);
/* Records a new effusive vent into cmd; *vent gets its index (after the
 * scene's). At most lf_sim_desc.max_vents vents in all. A vent is removed by
 * recording it off. */
LF_API lf_result lf_sim_record_add_vent(lf_sim *sim, void *cmd, const lf_vent_state *state, int *vent);

/* ---------------------------------------------------------------- save and restore
 *
 * A saved state is the whole simulation: particles, terrain with its edits
 * and deposits, temperatures, the clock, every counter and the solvers'
 * state (docs/FORMATS.md, "Saved states": versioned, checksummed). Loading
 * it into a simulation created from the same scene and terrain (on the same
 * device and build) continues bit for bit: a run saved at t1, loaded and
 * advanced to t2 ends byte-identical to the run that went on from t1. The
 * scene's [run] and [ensemble] sections (end_s, output times) may differ; any
 * other key, the terrain, another format version or library version, or a
 * truncated or corrupted state is refused with LF_ERROR_FORMAT and one log
 * line, and the simulation is left as it was. These calls submit and wait:
 * no recorded frame may be pending. */
LF_API lf_result lf_sim_save(lf_sim *sim, const char *path); /* written as PATH.partial, renamed to PATH */
/* Into memory: with data NULL only *size is set (the bytes the state needs);
 * with a capacity below that, LF_ERROR_LIMIT and *size set. */
LF_API lf_result lf_sim_save_memory(lf_sim *sim, void *data, size_t capacity, size_t *size);
LF_API lf_result lf_sim_load(lf_sim *sim, const char *path);
LF_API lf_result lf_sim_load_memory(lf_sim *sim, const void *data, size_t size);

/* ---------------------------------------------------------------- drop-in (game engines)
 *
 * The host owns the device, the queue, the command buffers, submission and
 * presentation. lavaflow records compute work into the host's command buffer
 * and exposes one image the host samples. docs/INTEGRATION.md walks through it.
 *
 * The surface image: one texel per terrain cell, width = nx, height = ny,
 * texel (i, j) at x = (i + 0.5) cell_m, y = (j + 0.5) cell_m (row 0 south).
 *   format VK_FORMAT_R32G32B32A32_SFLOAT,
 *   R = terrain height (m, input + solidified lava), G = lava thickness (m),
 *   B = lava temperature (K; 0 where there is no lava), A = solidified deposit (m).
 * The flow image, the same size and format, texel for texel: R, G = the lava's
 *   depth-averaged velocity u, v (m/s, x east, y north; 0 where there is no
 *   lava), B = A = 0. For a flow map (docs/INTEGRATION.md, "Crust that moves
 *   with the flow").
 *   Layout: always VK_IMAGE_LAYOUT_GENERAL. Usage: STORAGE | SAMPLED | TRANSFER_SRC.
 * They are created on first use (a scene that is never drawn allocates none).
 *
 * Synchronisation, all recorded by lavaflow into the host's command buffer:
 *  - before its first dispatch: a barrier from ALL_COMMANDS (the host's earlier
 *    reads of the image, any access) to COMPUTE_SHADER;
 *  - after its last dispatch: a barrier from COMPUTE_SHADER writes to
 *    VERTEX_SHADER | FRAGMENT_SHADER | TRANSFER reads of the image.
 * The host needs no barrier of its own to sample the image after
 * lf_sim_record_frame / lf_sim_record_surface in the same queue. The recorded
 * commands leave compute pipeline and descriptor bindings changed: rebind yours.
 * Recorded frames must be submitted in the order they were recorded, on the
 * queue family given to lf_context_create, and lf_sim_advance_to / lf_sim_read*
 * must not run while one is pending. */
typedef struct lf_surface_info {
    uint64_t image;       /* VkImage */
    uint64_t view;        /* VkImageView, 2D, colour aspect */
    uint32_t format;      /* VkFormat: VK_FORMAT_R32G32B32A32_SFLOAT */
    uint32_t layout;      /* VkImageLayout: VK_IMAGE_LAYOUT_GENERAL */
    uint32_t width, height;
    double cell_m;        /* texel size in metres */
    uint64_t flow_image;  /* VkImage: the flow image (velocity), same size, format and layout */
    uint64_t flow_view;   /* VkImageView of it */
} lf_surface_info;
LF_API lf_result lf_sim_surface(lf_sim *sim, lf_surface_info *out);

typedef struct lf_frame_desc {
    double advance_s;    /* simulated seconds this frame (the GPU stops at t + advance_s) */
    uint32_t max_steps;  /* sub-steps recorded; steps past the target are idle (0: 16) */
    bool skip_surface;   /* do not rebuild the surface image after the steps */
    uint32_t slot;       /* the host's frame-in-flight index (< frames_in_flight): the frame leaves its
                          * counters in this slot of the ring, for lf_sim_poll_slot */
} lf_frame_desc;
/* Records one frame into cmd (a VkCommandBuffer in the recording state): up
 * to max_steps sub-steps, then the surface image. No CPU round trip: the target
 * time is set on the GPU. */
LF_API lf_result lf_sim_record_frame(lf_sim *sim, void *cmd, const lf_frame_desc *desc);
/* Records only the surface rebuild (for hosts that step with lf_sim_advance_to). */
LF_API lf_result lf_sim_record_surface(lf_sim *sim, void *cmd);
/* The live counters, read from the GPU-written state without waiting:
 * particles, t_s, steps, volumes, dt. Only while no recorded frame is pending
 * (one frame in flight, after its fence); with more, lf_sim_poll_slot. */
LF_API lf_result lf_sim_poll(lf_sim *sim, lf_stats *stats);
/* The same counters as the last frame or query recorded with this slot left
 * them: valid once the host's fence for that frame has signalled, whatever
 * else is in flight. */
LF_API lf_result lf_sim_poll_slot(lf_sim *sim, uint32_t slot, lf_stats *stats);

/* Point queries without a stall. lf_sim_record_query records into cmd the
 * output refresh (unless nothing has stepped since the last one) and a pass
 * that samples, at each of n points (x, y terrain-local metres: xy_m[2k],
 * xy_m[2k + 1]; n <= LF_MAX_QUERY_POINTS), the gridded lava and terrain,
 * bilinearly between the four cell centres around it; the results land in
 * ring slot `slot` (< lf_sim_desc.frames_in_flight), host-visible. At a cell
 * centre a result equals lf_sim_read_field there. lf_sim_query_result reads
 * them once the host's fence for that submission has signalled. A refresh
 * also takes a hazard sample, as every read does. */
#define LF_MAX_QUERY_POINTS 4096
typedef struct lf_query_result {
    float thickness_m;   /* lava thickness (0: none) */
    float surface_m;     /* terrain + thickness */
    float temperature_k; /* the lava's (NAN where there is none) */
    float u_ms, v_ms;    /* the lava's depth-averaged velocity (0 where there is none) */
    float deposit_m;     /* solidified lava added to the terrain (0 without solidify) */
    float terrain_m;     /* terrain height: the input with its edits and deposits */
    float inside;        /* 1 on the terrain; 0 outside it (then every value is 0, temperature NAN) */
} lf_query_result;
LF_API lf_result lf_sim_record_query(lf_sim *sim, void *cmd, const double *xy_m, uint32_t n, uint32_t slot);
/* Copies the results of the last query recorded with this slot into out (at
 * most max); *n gets their number and *t_s (may be NULL) the simulated time
 * they were taken at. */
LF_API lf_result lf_sim_query_result(lf_sim *sim, uint32_t slot, lf_query_result *out, uint32_t max, uint32_t *n,
                                     double *t_s);

/* ---------------------------------------------------------------- rendering
 *
 * The built-in renderer (the viewer, --frames and the README screenshot use
 * it). It samples the surface image and the particle buffer directly: no CPU
 * copy. Needs dynamic rendering (Vulkan 1.3, or VK_KHR_dynamic_rendering
 * enabled on an imported device) and a graphics-capable queue family. */
typedef enum lf_view {
    LF_VIEW_AUTO = 0,     /* temperature with effects.thermal, else thickness */
    LF_VIEW_TEMPERATURE,  /* incandescent when hot, dark crust when cool */
    LF_VIEW_THICKNESS,
    LF_VIEW_PARTICLES,    /* debug: particles as discs over the terrain */
} lf_view;

typedef struct lf_camera {
    double target_m[3];  /* orbit centre: x, y terrain-local, z elevation */
    double yaw_deg;      /* direction from target to eye: 0 = east, 90 = north */
    double pitch_deg;    /* eye elevation above the horizontal, (0, 90) */
    double distance_m;   /* eye to target */
    double fov_y_deg;    /* vertical field of view (0: 45) */
} lf_camera;
/* A camera that frames the whole terrain from the south-east at 35 degrees. */
LF_API void lf_camera_frame_terrain(const lf_sim *sim, lf_camera *cam);
/* Column-major view-projection for Vulkan clip space (y down, depth 0..1),
 * mapping terrain-local (x, y, z) metres. */
LF_API void lf_camera_matrix(const lf_camera *cam, double aspect, float out[16]);

typedef struct lf_renderer lf_renderer;
typedef struct lf_renderer_desc {
    lf_sim *sim;
    uint32_t color_format; /* VkFormat of the targets (0: VK_FORMAT_R8G8B8A8_UNORM) */
    bool profile;          /* timestamp each pass of lf_renderer_snapshot (lf_renderer_profile) */
} lf_renderer_desc;
LF_API lf_result lf_renderer_create(const lf_renderer_desc *desc, lf_renderer **out);
LF_API void lf_renderer_destroy(lf_renderer **r);

typedef struct lf_render_target {
    uint64_t image;      /* VkImage, colour attachment usage */
    uint64_t view;       /* VkImageView of it */
    uint32_t width, height;
    uint32_t old_layout; /* VkImageLayout it is in (UNDEFINED: contents discarded) */
    uint32_t new_layout; /* VkImageLayout to leave it in (e.g. PRESENT_SRC_KHR) */
} lf_render_target;

/* The light the built-in renderer shades with (shaders/common/lf_light.h). */
typedef enum lf_time_of_day {
    LF_TIME_DEFAULT = 0, /* LF_TIME_DAY */
    LF_TIME_DAY,         /* a sun 40 degrees up in the north-west, a blue sky, haze */
    LF_TIME_NIGHT,       /* a faint low moon in the south-west: the lava lights the scene */
} lf_time_of_day;

typedef struct lf_render_desc {
    lf_camera camera;
    lf_view view;
    const char *hud; /* NULL, or ASCII text drawn top-left ('\n' between lines) */
    bool no_glow;    /* true: no glow around hot lava (the temperature view's bloom pass) */
    /* A scale on the scene's radiance before the filmic tone map (the
     * lava's emission and the light the lava, terrain and sky reflect or
     * scatter to the eye; docs/METHOD.md, "Colour pipeline"): in units
     * where the brightest channel of a 1400 K black body is 1, times this,
     * gives the value the tone map takes. 0: LF_EXPOSURE_DEFAULT (1, set in
     * shaders/common/lf_colour.h: 1420 K melt bright orange, from about
     * 1550 K yellow-white, 1250 K deep red, under 1150 K near black); 2
     * shows everything a stop brighter. Negative or not finite:
     * LF_ERROR_INVALID_ARGUMENT. */
    float exposure;
    /* The sun, sky and haze (LF_TIME_DEFAULT: day); another value:
     * LF_ERROR_INVALID_ARGUMENT. In the temperature view of a thermal scene
     * the lava also lights the terrain around it, by day and by night. */
    lf_time_of_day time;
    /* Samples per pixel of the scene pass (sky, terrain, lava, particles),
     * averaged into the target (or the glow path's float images) before the
     * bloom and tone map: 0 (the default) or 4: 4x MSAA, where the device's
     * framebufferColorSampleCounts and framebufferDepthSampleCounts both
     * hold 4, else 1; 1: single-sampled. Another value:
     * LF_ERROR_INVALID_ARGUMENT. The HUD is always single-sampled. */
    uint32_t samples;
    /* Heat haze over hot lava, in the glow's pass (the temperature view of
     * a thermal scene, glow on): the frame shimmers, moving with the
     * simulated time, by up to this many pixels where the glow is
     * brightest, fading with it. 0 (the default): none. Negative, not
     * finite or above 16: LF_ERROR_INVALID_ARGUMENT. */
    float heat_haze;
} lf_render_desc;
/* Records the surface rebuild, then the terrain, lava and (LF_VIEW_PARTICLES)
 * particle passes into cmd, with the layout transitions of target. In the
 * temperature view of a thermal scene, unless no_glow: the terrain and lava
 * into float images (colour, and the lava's emitted radiance, exposed and
 * unclamped), a bloom of the emission, and a tone-map pass that adds it as
 * light to the colour in target through the same filmic curve. The lava's
 * colour is its radiance tone mapped either way, so the glow only adds light. */
LF_API lf_result lf_renderer_record(lf_renderer *r, void *cmd, const lf_render_target *target,
                                    const lf_render_desc *desc);
/* Headless: renders into an offscreen image and reads back width * height
 * RGBA8 pixels, row 0 at the top. Blocks. */
LF_API lf_result lf_renderer_snapshot(lf_renderer *r, const lf_render_desc *desc, uint32_t width,
                                      uint32_t height, uint8_t *rgba);
/* GPU time of the render passes, summed over the snapshots taken with
 * lf_renderer_desc.profile (all 0 without it, or without timestamp support):
 * the surface rebuild, the terrain's light (its shadows and occlusion: all
 * of it on the first frame, then only where the terrain moved), the lava's
 * edges (the particles splatted below the terrain's cell; 0 in the particle
 * view), the scene
 * (sky, terrain, lava or particles: into the
 * target, or the glow path's float images), the glow's bloom, and the
 * tone-map pass with the HUD (or the HUD alone without the glow). */
typedef struct lf_render_profile {
    uint64_t frames;      /* snapshots timed */
    uint64_t glow_frames; /* of which with the glow */
    double surface_ms, light_ms, scene_ms, bloom_ms, final_ms;
    double edge_ms;
} lf_render_profile;
LF_API void lf_renderer_profile(const lf_renderer *r, lf_render_profile *out);
/* A map drawn over the terrain: values[j * nx + i] for terrain cell (i, j),
 * row 0 south like lf_heightmap, each in [0, 1] or NaN (no value). Cells
 * above 0 are coloured by a ramp (pale yellow at 0, orange, red, dark
 * crimson at 1; docs/FORMATS.md, "render-map") at 85 % opacity over the
 * terrain colour, hill-shaded with it; cells at 0 or NaN show the terrain.
 * The map is uploaded once to a device image the terrain shader samples.
 * nx x ny must be the terrain's size; a value outside [0, 1] or a size
 * mismatch is LF_ERROR_INVALID_ARGUMENT (logged, the previous map kept).
 * values NULL removes the map. In a HUD string, bytes 128..159 are cells
 * of the ramp at (byte - 128) / 31 instead of glyphs: a legend. Blocks
 * (waits for the device to idle) and replaces the renderer's descriptor
 * sets: call it while no command buffer recorded by lf_renderer_record is
 * pending or still to be submitted, and not while another thread uses the
 * host's queue. */
LF_API lf_result lf_renderer_set_overlay(lf_renderer *r, const float *values, uint32_t nx, uint32_t ny);
/* The terrain point under pixel (px, py) of a width x height view (false on a miss). */
LF_API bool lf_renderer_pick(const lf_renderer *r, const lf_camera *cam, uint32_t width, uint32_t height,
                             double px, double py, double *x_m, double *y_m);

#ifdef __cplusplus
}
#endif
#endif
