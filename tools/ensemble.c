/*
 * lavaflow ensemble: many runs of one scene over sampled vents, rates,
 * durations and viscosities, merged into hazard maps.
 *
 *   lavaflow ensemble SCENE.ini --out DIR [--members N] [--seed S] [--jobs J] [--concurrent K]
 *                     [--chunk K/C] [--set SECTION.KEY=VALUE]... [--quiet]
 *   lavaflow ensemble SCENE.ini --dry-run [--members N] [--seed S] [--chunk K/C] [--set ...]
 *   lavaflow ensemble --merge DIR [--members N] [--outline-levels P,P,...] [--quiet]
 *
 * --dry-run prints the members' drawn parameters and runs nothing.
 * --jobs J runs the members in J worker processes; --concurrent K runs them
 * K at a time on each process's context, in lockstep (lf_sim_advance_many);
 * neither changes a result. --chunk K/C runs only chunk K of C (the members
 * from K*N/C up to (K+1)*N/C, rounded down) and merges nothing: one array
 * task of a batch system (tools/slurm/), whose maps a later --merge DIR
 * builds.
 *
 * Member k (from 0) runs the base scene with its first vent moved and its
 * parameters drawn from the [ensemble] section (docs/FORMATS.md,
 * "Ensembles") by a random stream of its own, splitmix64 seeded from the
 * seed and k, so a member's parameters depend on nothing else. Its hazard
 * rasters go to DIR/members/NNNN/, each written under a temporary name and
 * renamed into place; then scene.hash (the hash of its resolved scene and
 * of lavaflow's version); its member.csv row is written last and marks the
 * folder complete. A second run over DIR skips the complete members (after
 * checking that their parameters are the ones this scene and seed give, and
 * recomputing those whose scene.hash is another's), so an interrupted
 * ensemble resumes. The maps are then merged from members 0 to N-1's
 * rasters, read one member at a time in member order (memory O(cells): per
 * cell counters, and a histogram of the arrival times with a bin per
 * distinct time, exact for the median): probability.asc (members
 * inundating / members), probability_stderr.asc (its binomial standard
 * error), arrival_p50.asc (the median arrival over the members that arrive,
 * NODATA where none does), p_thickness_gt_X.asc and p_arrival_le_T.asc for
 * the [ensemble] levels, outlines.geojson for its outline_levels (the
 * polygons of probability >= each level, through GDAL: tools/geotiff_write.c),
 * members.csv and maps.txt (members merged of
 * requested, seed, scene hash; a GeoTIFF map holds them as metadata). The
 * undocumented --merge-reference merges in memory instead, every member's
 * rasters at once (the merge before it streamed): the test's reference for
 * the streaming merge, which must give the same bytes. Signals stop
 * the ensemble as they stop `lavaflow run`: at the next piece boundary, with
 * one line and exit status 128 + the signal number; the members in progress
 * are redone on resume.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "lavaflow/lavaflow.h"
#include "output.h"
#include "io/scene.h"
#include "ensemble.h"
#include "tool_common.h"
#include "tool_signals.h"
#include "util.h"

#define PIECES 20 /* a member advances in end_s / PIECES pieces: the signal check points */
#define MARKER "member.csv"
#define HASH_FILE "scene.hash" /* the hash of the member's resolved scene, written before the marker */
#define COUNT_FILE "ensemble.txt" /* DIR's member count, for --merge */
#define MAX_CONCURRENT 16 /* --concurrent's largest K */
#define CSV_HEADER                                                                                                   \
    "member,vent_x_m,vent_y_m,rate_m3s,duration_s,viscosity_pas,fissure_azimuth_deg,fissure_length_m,volume_m3,"      \
    "inundated_m2,end_s,wall_s\n"

static const char ensemble_usage[] =
    "usage: lavaflow ensemble SCENE.ini --out DIR [--members N] [--seed S] [--jobs J] [--concurrent K]\n"
    "                         [--chunk K/C] [--set SECTION.KEY=VALUE]... [--quiet]\n"
    "       lavaflow ensemble SCENE.ini --dry-run [--members N] [--seed S] [--chunk K/C] [--set ...]\n"
    "       lavaflow ensemble --merge DIR [--members N] [--outline-levels P,P,...] [--quiet]\n"
    "\n"
    "Runs the members of the scene's [ensemble] section (one run each, its hazard rasters\n"
    "in DIR/members/NNNN/), skipping members a previous run over DIR completed, then merges\n"
    "them into DIR/probability.asc, probability_stderr.asc, arrival_p50.asc, the [ensemble]\n"
    "exceed_thickness_m and arrival_within_s maps and outline_levels outlines (outlines.geojson),\n"
    "members.csv and maps.txt. --merge rebuilds the maps from the complete members among the\n"
    "ensemble's members 0 to N-1 (N: the last run's --members, kept in DIR/ensemble.txt, or\n"
    "--members N); a partial merge says so.\n"
    "\n"
    "  --out DIR              ensemble directory (created if needed)\n"
    "  --members N            = --set ensemble.members=N (with --merge: merge members 0 to N-1)\n"
    "  --seed S               = --set ensemble.seed=S\n"
    "  --jobs J               run the members in J worker processes (default 1)\n"
    "  --concurrent K         run K members at once on each process's device (1 to 16, default 1)\n"
    "  --outline-levels P,... with --merge: outlines.geojson at these levels instead of the\n"
    "                         run's [ensemble] outline_levels\n"
    "  --chunk K/C            run only chunk K (0 to C-1) of C equal chunks of the members\n"
    "                         and merge nothing (one task of a batch array; then --merge DIR)\n"
    "  --set SECTION.KEY=VAL  override one scene key\n"
    "  --dry-run              print the members' drawn parameters (members.csv's first columns)\n"
    "                         to stdout, after every check; run and write nothing\n"
    "  --quiet                no progress lines\n"
    "\n"
    "Scene keys and file formats: docs/FORMATS.md\n";

/* ---------------------------------------------------------------- sampling */

/* Uniform in [0, 1), 53 bits. */
static double uniform01(uint64_t *s)
{
    return (double)(lf_splitmix64(s) >> 11) * 0x1.0p-53;
}

/* One draw of d from two uniforms (always both, so that every parameter
 * takes the same place in the stream whatever the distributions); FIXED
 * returns base. */
static double draw(const lf_distribution *d, double base, uint64_t *s)
{
    double u1 = uniform01(s), u2 = uniform01(s);
    switch (d->kind) {
    case LF_DIST_FIXED: return base;
    case LF_DIST_UNIFORM: return d->a + (d->b - d->a) * u1;
    case LF_DIST_LOGNORMAL: {
        double n = lf_box_muller(1.0 - u1, u2, NULL);
        return d->a * exp(d->b * n);
    }
    }
    return base;
}

typedef struct member_params {
    uint32_t k; /* the member */
    double x, y, rate, duration, viscosity;
    double azimuth, length; /* the first vent a fissure: its azimuth and length; else 0 */
} member_params;

static uint32_t n_candidates(const lf_ensemble_desc *e)
{
    uint32_t grid = e->grid_n[0] > 0 ? (uint32_t)e->grid_n[0] * (uint32_t)e->grid_n[1] : 0;
    return (uint32_t)e->n_vents + grid;
}

static void candidate(const lf_ensemble_desc *e, uint32_t c, double *x, double *y)
{
    if (c < (uint32_t)e->n_vents) {
        *x = e->vents_m[c][0], *y = e->vents_m[c][1];
        return;
    }
    c -= (uint32_t)e->n_vents;
    uint32_t nx = (uint32_t)e->grid_n[0], ny = (uint32_t)e->grid_n[1], i = c % nx, j = c / nx;
    *x = nx > 1 ? e->grid_min_m[0] + (e->grid_max_m[0] - e->grid_min_m[0]) * i / (nx - 1) : e->grid_min_m[0];
    *y = ny > 1 ? e->grid_min_m[1] + (e->grid_max_m[1] - e->grid_min_m[1]) * j / (ny - 1) : e->grid_min_m[1];
}

/* [ensemble] vent_raster: the cumulative weights of its cells, row 0 south. */
typedef struct vent_cdf {
    int nx, ny;
    double cell;
    double *cum; /* cum[c]: the weights of cells 0..c */
} vent_cdf;

/* The cell whose share of the weights holds u in [0, 1). */
static size_t cdf_cell(const vent_cdf *v, double u)
{
    size_t n = (size_t)v->nx * v->ny, lo = 0, hi = n - 1;
    double target = u * v->cum[n - 1];
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (v->cum[mid] > target)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

/* Member k's parameters: the draws of its own stream, in a fixed order
 * (vent, rate, duration, viscosity, with a vent raster the vent's place in
 * its cell, then a fissure's azimuth and length). */
static member_params sample_member(const lf_scene *base, const vent_cdf *raster, uint32_t k)
{
    const lf_ensemble_desc *e = &base->ensemble;
    const lf_vent_desc *v = &base->vents[0];
    uint64_t s = ((uint64_t)e->seed << 32) | k;
    s = lf_splitmix64(&s); /* decorrelates the streams of neighbouring members */
    double rate = v->rate_m3s, duration = v->stop_s - v->start_s; /* a rate_table: its peak, its last point */
    if (v->n_rate_points > 0) {
        rate = 0;
        for (int i = 0; i < v->n_rate_points; i++)
            rate = fmax(rate, v->rate_q_m3s[i]);
        if (e->duration_s.kind != LF_DIST_FIXED)
            duration = v->rate_t_s[v->n_rate_points - 1] - v->start_s;
    }
    member_params m = { k, v->x_m, v->y_m, rate, duration, base->lava.viscosity_pas, 0, 0 };
    double u = uniform01(&s);
    uint32_t nc = n_candidates(e);
    if (nc) {
        uint32_t c = (uint32_t)(u * nc);
        candidate(e, c < nc ? c : nc - 1, &m.x, &m.y);
    }
    m.rate = draw(&e->rate_m3s, m.rate, &s);
    m.duration = draw(&e->duration_s, m.duration, &s);
    m.viscosity = draw(&e->viscosity_pas, m.viscosity, &s);
    if (raster && raster->cum) {
        size_t c = cdf_cell(raster, u);
        double jx = uniform01(&s), jy = uniform01(&s);
        m.x = ((double)(c % (size_t)raster->nx) + jx) * raster->cell;
        m.y = ((double)(c / (size_t)raster->nx) + jy) * raster->cell;
    }
    if (v->shape == LF_VENT_FISSURE) {
        m.azimuth = draw(&e->fissure_azimuth_deg, lf_fissure_azimuth_deg(v), &s);
        m.length = draw(&e->fissure_length_m, lf_fissure_length(v), &s);
    }
    return m;
}

static void member_scene(const lf_scene *base, const member_params *m, lf_scene *out)
{
    *out = *base;
    lf_vent_desc *v = &out->vents[0];
    if (v->shape == LF_VENT_FISSURE) /* the polyline moved to the centre drawn, turned and scaled */
        lf_fissure_place(v, m->x, m->y, base->ensemble.fissure_azimuth_deg.kind != LF_DIST_FIXED ? m->azimuth : NAN,
                         base->ensemble.fissure_length_m.kind != LF_DIST_FIXED ? m->length : NAN);
    else
        v->x_m = m->x, v->y_m = m->y;
    /* A rate_table keeps its shape: the rate drawn is its peak, the duration
     * drawn stretches its times about start_s so that its last point lands
     * at start_s + duration (lf_scene_validate: a peak > 0, a last point
     * after start_s). */
    double peak = 0;
    for (int i = 0; i < v->n_rate_points; i++)
        peak = fmax(peak, v->rate_q_m3s[i]);
    if (base->ensemble.rate_m3s.kind != LF_DIST_FIXED) {
        if (v->n_rate_points > 0) {
            for (int i = 0; i < v->n_rate_points; i++)
                v->rate_q_m3s[i] *= m->rate / peak;
        } else {
            v->rate_m3s = m->rate;
        }
    }
    if (base->ensemble.duration_s.kind != LF_DIST_FIXED) {
        if (v->n_rate_points > 0) {
            double span = v->rate_t_s[v->n_rate_points - 1] - v->start_s;
            for (int i = 0; i < v->n_rate_points; i++)
                v->rate_t_s[i] = v->start_s + (v->rate_t_s[i] - v->start_s) * (m->duration / span);
        }
        v->stop_s = v->start_s + m->duration;
    }
    if (base->ensemble.viscosity_pas.kind != LF_DIST_FIXED) {
        out->lava.viscosity_pas = m->viscosity;
        if (out->lava.viscosity_max_pas < m->viscosity)
            out->lava.viscosity_max_pas = m->viscosity;
    }
    out->hazard.outputs = true;
}

/* The parameter part of a member.csv row: what a resumed ensemble compares. */
static void params_text(uint32_t k, const member_params *m, char *buf, size_t len)
{
    snprintf(buf, len, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", k, m->x, m->y, m->rate, m->duration, m->viscosity,
             m->azimuth, m->length);
}

/* Member k's seed of its terrain perturbation ([ensemble] terrain_sigma_m):
 * a stream apart from its parameters', so adding the perturbation changes no
 * parameter drawn. */
static uint64_t terrain_seed(const lf_ensemble_desc *e, uint32_t k)
{
    uint64_t s = (((uint64_t)e->seed << 32) | k) ^ 0x7465727261696e00ull; /* "terrain" */
    return lf_splitmix64(&s);
}

/* A member's scene.hash line (no newline): FNV-1a over this lavaflow's
 * version line, the hash of the member's resolved scene (lf_scene_hash, the
 * [ensemble] section left out: it only chose the member's vent and
 * parameters, which the scene holds) and the terrain's hash, then the
 * version. */
static void member_hash(const lf_scene *base, const member_params *m, uint64_t terrain, char *buf, size_t len)
{
    static lf_scene sc; /* large: off the stack */
    member_scene(base, m, &sc);
    lf_scene_resolve(&sc);
    char version[64];
    int n = snprintf(version, sizeof version, "lavaflow %d.%d.%d\n", LF_VERSION_MAJOR, LF_VERSION_MINOR, LF_VERSION_PATCH);
    uint64_t scene = lf_scene_hash(&sc, LF_SCENE_HASH_NO_ENSEMBLE);
    uint64_t h = lf_fnv1a(LF_FNV_OFFSET, version, (size_t)n);
    h = lf_fnv1a(h, &scene, sizeof scene);
    h = lf_fnv1a(h, &terrain, sizeof terrain);
    const lf_ensemble_desc *e = &base->ensemble;
    if (e->terrain_sigma_m > 0) { /* the member's own terrain: the perturbation's arguments */
        uint64_t ts = terrain_seed(e, m->k);
        h = lf_fnv1a(h, &e->terrain_sigma_m, sizeof e->terrain_sigma_m);
        h = lf_fnv1a(h, &e->terrain_correlation_m, sizeof e->terrain_correlation_m);
        h = lf_fnv1a(h, &ts, sizeof ts);
    }
    snprintf(buf, len, "%016llx lavaflow %d.%d.%d", (unsigned long long)h, LF_VERSION_MAJOR, LF_VERSION_MINOR,
             LF_VERSION_PATCH);
}

/* ---------------------------------------------------------------- state */

typedef struct ens {
    const char *scene_path;
    const char *dir;
    const char **sets;
    int n_sets;
    bool quiet;
    char err[2048];
    tool_log log;
    lf_scene scene;
    lf_heightmap terrain;
    lf_outdir out;    /* DIR */
    lf_outdir member; /* DIR/members/NNNN */
    vent_cdf raster;  /* [ensemble] vent_raster, or cum = NULL */
    uint32_t jobs;    /* --jobs: worker processes */
    uint32_t chunk, n_chunks; /* --chunk K/C, or 0/0 */
    bool quiet_fail;  /* a worker printed the error line */
    lf_context *ctx;
    uint32_t concurrent;      /* --concurrent: members in flight on the context */
    lf_sim *sims[MAX_CONCURRENT]; /* theirs */
    float *grid;
    size_t cells;
    uint64_t terrain_hash; /* lf_heightmap_hash(&terrain) */
    bool merge_reference;  /* --merge-reference: the in-memory merge (the test's reference) */
    bool dry_run;          /* --dry-run: the members' parameters to stdout, nothing run or written */
    bool outline_set;      /* --merge --outline-levels: outline these levels instead of ensemble.txt's */
    lf_level_list outline;
} ens;

static int lib_fail(ens *E, lf_result r, const char *what)
{
    tool_lib_error(&E->log, r, what, E->err, sizeof E->err);
    return 1;
}

static void member_dir(const ens *E, uint32_t k, char *buf, size_t len)
{
    snprintf(buf, len, "%s/members/%04u", E->dir, k);
}

/* The marker's row (without its newline) into row, or false when the member
 * is not complete. */
static bool read_marker(const char *mdir, char *row, size_t len)
{
    char path[LF_PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/" MARKER, mdir);
    FILE *f = fopen(path, "r");
    if (!f)
        return false;
    char line[1024];
    bool ok = fgets(line, sizeof line, f) && !strcmp(line, CSV_HEADER) && fgets(row, (int)len, f);
    fclose(f);
    if (ok) {
        size_t n = strlen(row);
        ok = n > 0 && row[n - 1] == '\n';
        if (ok)
            row[n - 1] = '\0';
    }
    return ok;
}

/* A member raster BASE.asc, or BASE.tif with [run] grid_format = tif. */
static int write_member_grid(ens *E, const char *base)
{
    char name[64];
    snprintf(name, sizeof name, "%s.%s", base, E->scene.run.grid_format == LF_GRID_FORMAT_TIF ? "tif" : "asc");
    const lf_heightmap *hm = &E->terrain;
    lf_georef g = lf_heightmap_georef(hm);
    return lf_grid_write(&E->member, name, E->grid, hm->nx, hm->ny, &g, E->err, sizeof E->err) ? 1 : 0;
}

static int read_member_field(ens *E, lf_sim *sim, lf_field field, const char *what)
{
    lf_result r = lf_sim_read_field(sim, field, E->grid);
    if (r)
        return lib_fail(E, r, what);
    for (size_t k = 0; k < E->cells; k++)
        if (isnan(E->terrain.z[k]))
            E->grid[k] = NAN;
    return 0;
}

/* Writes member k's rasters and then its marker from its finished
 * simulation, which it destroys. 0, or 1 on an error. */
static int write_member(ens *E, uint32_t k, const member_params *m, lf_sim **sim, double wall0)
{
    char mdir[LF_PATH_MAX + 32];
    member_dir(E, k, mdir, sizeof mdir);
    lf_stats st;
    lf_result r = lf_sim_read(*sim, &st, NULL, 0, NULL);
    if (r)
        return lib_fail(E, r, "reading the simulation state");
    if (lf_outdir_open(&E->member, mdir, E->err, sizeof E->err))
        return 1;
    tool_signal_dirs[1] = &E->member;
    if (read_member_field(E, *sim, LF_FIELD_ARRIVAL, "reading the arrival times") ||
        write_member_grid(E, "arrival_s") ||
        read_member_field(E, *sim, LF_FIELD_MAX_THICKNESS, "reading the maximum thickness") ||
        write_member_grid(E, "max_thickness_m") ||
        read_member_field(E, *sim, LF_FIELD_INUNDATED, "reading the inundation") || write_member_grid(E, "inundated"))
        return 1;
    double area = 0;
    for (size_t c = 0; c < E->cells; c++)
        area += E->grid[c] == 1.0f;
    area *= E->terrain.cell_m * E->terrain.cell_m;
    lf_sim_destroy(sim);
    char params[512], hash[128];
    params_text(k, m, params, sizeof params);
    member_hash(&E->scene, m, E->terrain_hash, hash, sizeof hash);
    FILE *f = lf_outdir_create(&E->member, HASH_FILE, false, E->err, sizeof E->err);
    if (!f)
        return 1;
    fprintf(f, "%s\n", hash);
    if (lf_outdir_close(&E->member, f, HASH_FILE, E->err, sizeof E->err))
        return 1;
    f = lf_outdir_create(&E->member, MARKER, false, E->err, sizeof E->err);
    if (!f)
        return 1;
    fprintf(f, CSV_HEADER "%s,%.9g,%.9g,%.9g,%.3f\n", params, st.emitted_m3, area, st.t_s, tool_now_s() - wall0);
    if (lf_outdir_close(&E->member, f, MARKER, E->err, sizeof E->err))
        return 1;
    tool_signal_dirs[1] = NULL;
    lf_outdir_finish(&E->member, NULL);
    return 0;
}

/* Runs the n members ks[] (n <= --concurrent) together on the context, in
 * lockstep (lf_sim_advance_many), into their folders, in order. 0, 1 on an
 * error, -1 when a signal stopped them (all incomplete). */
static int run_group(ens *E, const uint32_t *ks, const member_params *ms, uint32_t n)
{
    double wall0 = tool_now_s(), end = E->scene.run.end_s; /* every member ends at the scene's end_s */
    for (uint32_t i = 0; i < n; i++) {
        lf_scene sc;
        member_scene(&E->scene, &ms[i], &sc);
        char name[64];
        snprintf(name, sizeof name, "%s: member %u", E->scene_path, ks[i]);
        if (lf_scene_validate_terrain(&sc, &E->terrain, name, E->err, sizeof E->err))
            return 1;
        const lf_heightmap *terrain = &E->terrain;
        lf_heightmap own = E->terrain; /* [ensemble] terrain_sigma_m: the member's perturbed copy */
        const lf_ensemble_desc *e = &E->scene.ensemble;
        if (e->terrain_sigma_m > 0) {
            own.z = malloc(E->cells * sizeof *own.z);
            if (own.z)
                memcpy(own.z, E->terrain.z, E->cells * sizeof *own.z);
            lf_result r = own.z ? lf_heightmap_perturb(&own, e->terrain_sigma_m, e->terrain_correlation_m,
                                                      terrain_seed(e, ks[i]))
                                : LF_ERROR_OUT_OF_MEMORY;
            if (r) {
                free(own.z);
                return lib_fail(E, r, "perturbing a member's terrain");
            }
            terrain = &own;
        }
        lf_result r = lf_sim_create(E->ctx, &(lf_sim_desc){ .scene = &sc, .terrain = terrain }, &E->sims[i]);
        if (terrain == &own)
            free(own.z);
        if (r)
            return lib_fail(E, r, "creating a member's simulation");
    }
    tool_flush_pending(&E->log);
    double t[MAX_CONCURRENT];
    for (int p = 1; p <= PIECES; p++) {
        if (tool_got_signal)
            return -1;
        for (uint32_t i = 0; i < n; i++)
            t[i] = p == PIECES ? end : end * p / PIECES;
        lf_result r = lf_sim_advance_many(E->sims, n, t);
        if (r)
            return lib_fail(E, r, "simulation");
        tool_flush_pending(&E->log);
    }
    for (uint32_t i = 0; i < n; i++)
        if (write_member(E, ks[i], &ms[i], &E->sims[i], wall0))
            return 1;
    return 0;
}

static void destroy_sims(ens *E)
{
    for (uint32_t i = 0; i < MAX_CONCURRENT; i++)
        lf_sim_destroy(&E->sims[i]);
}

/* ---------------------------------------------------------------- merge */

/* What a merge needs beside the members' folders, and what the maps record:
 * from the scene in a run, from DIR/ensemble.txt with --merge. */
typedef struct merge_info {
    uint32_t N;        /* members requested: 0 to N-1 */
    bool known;        /* seed and hash known (an ensemble.txt of an older lavaflow has neither) */
    uint32_t seed;
    char hash[20];     /* the ensemble's scene hash, 16 hex digits */
    lf_level_list thick, arrival; /* [ensemble] exceed_thickness_m, arrival_within_s */
    lf_level_list outline;        /* [ensemble] outline_levels */
} merge_info;

/* The ensemble's scene hash (16 hex digits, into buf): FNV-1a over the line
 * `lavaflow VERSION`, the hash of the resolved base scene (every section,
 * [ensemble] included, its `members` left out: the maps record it apart) and
 * the terrain's hash, as a member's scene.hash is built. */
static void ensemble_hash(const ens *E, char *buf, size_t len)
{
    static lf_scene sc; /* large: off the stack */
    sc = E->scene;
    sc.ensemble.members = 0;
    lf_scene_resolve(&sc);
    char version[64];
    int n = snprintf(version, sizeof version, "lavaflow %d.%d.%d\n", LF_VERSION_MAJOR, LF_VERSION_MINOR, LF_VERSION_PATCH);
    uint64_t scene = lf_scene_hash(&sc, 0);
    uint64_t h = lf_fnv1a(LF_FNV_OFFSET, version, (size_t)n);
    h = lf_fnv1a(h, &scene, sizeof scene);
    h = lf_fnv1a(h, &E->terrain_hash, sizeof E->terrain_hash);
    snprintf(buf, len, "%016llx", (unsigned long long)h);
}

typedef struct done_member {
    uint32_t k;
    char row[1024];
} done_member;

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* A member raster BASE.EXT of nx x ny cells (NODATA as NAN). */
static int read_raster(ens *E, const char *mdir, const char *base, const char *ext, int nx, int ny, lf_heightmap *hm)
{
    lf_terrain_desc d = { .source = LF_TERRAIN_FILE };
    snprintf(d.path, sizeof d.path, "%s/%s.%s", mdir, base, ext);
    if (lf_terrain_build(&d, hm, E->err, sizeof E->err))
        return 1;
    if (nx && (hm->nx != nx || hm->ny != ny)) {
        snprintf(E->err, sizeof E->err, "%s: %d x %d cells, not the %d x %d of the other members", d.path, hm->nx,
                 hm->ny, nx, ny);
        return 1;
    }
    return 0;
}

/* The metadata of every map: the map's name, the members merged and
 * requested, and where known the seed and the scene hash. */
typedef struct map_meta {
    char item[7][96];
    const char *list[8];
} map_meta;

static void fill_meta(map_meta *mm, const char *map, const merge_info *info, uint32_t merged)
{
    int n = 0;
    snprintf(mm->item[n++], sizeof mm->item[0], "LAVAFLOW_MAP=%s", map);
    snprintf(mm->item[n++], sizeof mm->item[0], "LAVAFLOW_MEMBERS_MERGED=%u", merged);
    snprintf(mm->item[n++], sizeof mm->item[0], "LAVAFLOW_MEMBERS_REQUESTED=%u", info->N);
    if (info->known) {
        snprintf(mm->item[n++], sizeof mm->item[0], "LAVAFLOW_SEED=%u", info->seed);
        snprintf(mm->item[n++], sizeof mm->item[0], "LAVAFLOW_SCENE_HASH=%s", info->hash);
    }
    snprintf(mm->item[n++], sizeof mm->item[0], "LAVAFLOW_VERSION=%d.%d.%d", LF_VERSION_MAJOR, LF_VERSION_MINOR,
             LF_VERSION_PATCH);
    for (int i = 0; i < n; i++)
        mm->list[i] = mm->item[i];
    mm->list[n] = NULL;
}

/* A map BASE.EXT on the members' grid, with their georeference and CRS and
 * (a GeoTIFF) the merge's metadata. */
static int write_map(ens *E, const char *base, const char *ext, const float *grid, const lf_heightmap *geo,
                     const merge_info *info, uint32_t merged)
{
    char name[96];
    snprintf(name, sizeof name, "%s.%s", base, ext);
    map_meta mm;
    fill_meta(&mm, base, info, merged);
    lf_georef g = lf_heightmap_georef(geo);
    g.metadata = mm.list;
    return lf_grid_write(&E->out, name, grid, geo->nx, geo->ny, &g, E->err, sizeof E->err) ? 1 : 0;
}

/* The streaming merge's per-cell histogram of the arrival times: one bin per
 * distinct arrival value met (the hazard's sample times: a member's arrival
 * is the time of the sample that first saw the lava), each bin a cells-sized
 * array of counters (16-bit when the members fit), made when its value is
 * first met. The bins are kept sorted by value. */
typedef struct arrival_hist {
    size_t cells;
    bool wide;       /* 32-bit counters (more than 65535 members) */
    uint32_t n_bins, cap;
    float *value;    /* value[b], sorted ascending */
    void **count;    /* count[b][c] */
    uint32_t last;   /* the bin of the last value looked up */
} arrival_hist;

static void hist_free(arrival_hist *h)
{
    for (uint32_t b = 0; b < h->n_bins; b++)
        free(h->count[b]);
    free(h->value);
    free(h->count);
    *h = (arrival_hist){ 0 };
}

/* The bin of value v, made if new; UINT32_MAX when out of memory. */
static uint32_t hist_bin(arrival_hist *h, float v)
{
    if (h->last < h->n_bins && h->value[h->last] == v)
        return h->last;
    uint32_t lo = 0, hi = h->n_bins;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (h->value[mid] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < h->n_bins && h->value[lo] == v)
        return h->last = lo;
    if (h->n_bins == h->cap) {
        uint32_t cap = h->cap ? 2 * h->cap : 64;
        float *nv = realloc(h->value, cap * sizeof *nv);
        if (nv)
            h->value = nv;
        void **nc = nv ? realloc(h->count, cap * sizeof *nc) : NULL;
        if (!nc)
            return UINT32_MAX;
        h->count = nc;
        h->cap = cap;
    }
    void *slab = calloc(h->cells, h->wide ? sizeof(uint32_t) : sizeof(uint16_t));
    if (!slab)
        return UINT32_MAX;
    memmove(h->value + lo + 1, h->value + lo, (h->n_bins - lo) * sizeof *h->value);
    memmove(h->count + lo + 1, h->count + lo, (h->n_bins - lo) * sizeof *h->count);
    h->value[lo] = v;
    h->count[lo] = slab;
    h->n_bins++;
    return h->last = lo;
}

static uint32_t hist_get(const arrival_hist *h, uint32_t b, size_t c)
{
    return h->wide ? ((const uint32_t *)h->count[b])[c] : ((const uint16_t *)h->count[b])[c];
}

/* What both merges give: per cell, the inundating members, the arriving
 * members and the median arrival, and per level the members beyond it. */
typedef struct merge_acc {
    size_t cells;
    uint32_t n;                 /* members merged */
    uint32_t *inundated;        /* [c] */
    uint32_t *arrived;          /* [c] (streaming only) */
    uint32_t *thick[LF_MAX_ENSEMBLE_LEVELS], *within[LF_MAX_ENSEMBLE_LEVELS]; /* [c] */
    float *p50;                 /* [c] */
    /* the streaming merge */
    arrival_hist hist;
    /* the in-memory reference: every member's rasters */
    float *arr, *thk;           /* [c * n + i] */
} merge_acc;

static void acc_free(merge_acc *a)
{
    free(a->inundated);
    free(a->arrived);
    for (int l = 0; l < LF_MAX_ENSEMBLE_LEVELS; l++)
        free(a->thick[l]), free(a->within[l]);
    free(a->p50);
    hist_free(&a->hist);
    free(a->arr);
    free(a->thk);
    *a = (merge_acc){ 0 };
}

static bool acc_alloc(merge_acc *a, const merge_info *info, size_t cells, uint32_t n, bool reference)
{
    a->cells = cells, a->n = n;
    bool ok = (a->inundated = calloc(cells, sizeof(uint32_t))) && (a->p50 = malloc(cells * sizeof(float)));
    for (int l = 0; ok && l < info->thick.n; l++)
        ok = (a->thick[l] = calloc(cells, sizeof(uint32_t))) != NULL;
    for (int l = 0; ok && l < info->arrival.n; l++)
        ok = (a->within[l] = calloc(cells, sizeof(uint32_t))) != NULL;
    if (ok && reference) {
        ok = (a->arr = malloc(cells * n * sizeof(float))) != NULL;
        if (ok && info->thick.n)
            ok = (a->thk = malloc(cells * n * sizeof(float))) != NULL;
    } else if (ok) {
        ok = (a->arrived = calloc(cells, sizeof(uint32_t))) != NULL;
        a->hist = (arrival_hist){ .cells = cells, .wide = n > 65535 };
    }
    return ok;
}

/* Adds member i's rasters to the streaming accumulators. 0, or 1 when out
 * of memory. */
static int acc_stream(merge_acc *a, const merge_info *info, const float *in, const float *arr, const float *thk)
{
    for (size_t c = 0; c < a->cells; c++) {
        a->inundated[c] += in[c] == 1.0f;
        for (int l = 0; l < info->thick.n; l++)
            a->thick[l][c] += thk[c] > (float)info->thick.v[l];
        if (isnan(arr[c]))
            continue;
        for (int l = 0; l < info->arrival.n; l++)
            a->within[l][c] += arr[c] <= (float)info->arrival.v[l];
        a->arrived[c]++;
        uint32_t b = hist_bin(&a->hist, arr[c]);
        if (b == UINT32_MAX)
            return 1;
        if (a->hist.wide)
            ((uint32_t *)a->hist.count[b])[c]++;
        else
            ((uint16_t *)a->hist.count[b])[c]++;
    }
    return 0;
}

/* The median from the histogram: walking the bins up in value, the
 * arriving members' values of rank (m - 1) / 2 and m / 2 (from 0) at each
 * cell are the first bins where the cumulative count exceeds those ranks;
 * their mean for an even m, as the reference's sorted list gives. */
static int stream_median(merge_acc *a)
{
    size_t cells = a->cells;
    uint32_t *cum = calloc(cells, sizeof *cum);
    float *hi = malloc(cells * sizeof *hi);
    if (!cum || !hi) {
        free(cum);
        free(hi);
        return 1;
    }
    for (size_t c = 0; c < cells; c++)
        a->p50[c] = hi[c] = NAN;
    for (uint32_t b = 0; b < a->hist.n_bins; b++) {
        float v = a->hist.value[b];
        for (size_t c = 0; c < cells; c++) {
            uint32_t m = a->arrived[c];
            if (!m || !isnan(hi[c]))
                continue;
            cum[c] += hist_get(&a->hist, b, c);
            if (isnan(a->p50[c]) && cum[c] > (m - 1) / 2)
                a->p50[c] = v;
            if (cum[c] > m / 2)
                hi[c] = v;
        }
    }
    for (size_t c = 0; c < cells; c++)
        if (a->arrived[c] && a->arrived[c] % 2 == 0)
            a->p50[c] = (float)(0.5 * ((double)a->p50[c] + (double)hi[c]));
    free(cum);
    free(hi);
    return 0;
}

/* The in-memory reference (--merge-reference, for the test that the
 * streaming merge gives the same maps): every member's arrival and thickness
 * kept, counted and sorted per cell, as the merge did before it streamed. */
static int reference_finish(merge_acc *a, const merge_info *info)
{
    uint32_t n = a->n;
    float *vals = malloc((size_t)n * sizeof *vals);
    if (!vals)
        return 1;
    for (size_t c = 0; c < a->cells; c++) {
        const float *ac = a->arr + c * n, *tc = a->thk ? a->thk + c * n : NULL;
        size_t m = 0;
        for (uint32_t i = 0; i < n; i++) {
            for (int l = 0; l < info->thick.n; l++)
                a->thick[l][c] += tc[i] > (float)info->thick.v[l];
            for (int l = 0; l < info->arrival.n; l++)
                a->within[l][c] += !isnan(ac[i]) && ac[i] <= (float)info->arrival.v[l];
            if (!isnan(ac[i]))
                vals[m++] = ac[i];
        }
        if (m == 0) {
            a->p50[c] = NAN;
            continue;
        }
        qsort(vals, m, sizeof *vals, cmp_float);
        a->p50[c] = m % 2 ? vals[m / 2] : (float)(0.5 * ((double)vals[m / 2 - 1] + (double)vals[m / 2]));
    }
    free(vals);
    return 0;
}

/* A map's name with its level: p_thickness_gt_0.5, p_arrival_le_3600. */
static void level_name(char *buf, size_t len, const char *stem, double v)
{
    snprintf(buf, len, "%s%g", stem, v);
}

/* DIR/maps.txt: the maps' metadata as lines (an .asc map has no place for
 * them), the incomplete members named. */
static int write_maps_txt(ens *E, const merge_info *info, uint32_t merged, const char *missing)
{
    FILE *f = lf_outdir_create(&E->out, "maps.txt", true, E->err, sizeof E->err);
    if (!f)
        return 1;
    fprintf(f, "members_merged %u\nmembers_requested %u\n", merged, info->N);
    if (info->known)
        fprintf(f, "seed %u\nscene_hash %s\n", info->seed, info->hash);
    fprintf(f, "lavaflow %d.%d.%d\n", LF_VERSION_MAJOR, LF_VERSION_MINOR, LF_VERSION_PATCH);
    if (missing[0])
        fprintf(f, "incomplete %s\n", missing);
    return lf_outdir_close(&E->out, f, "maps.txt", E->err, sizeof E->err) ? 1 : 0;
}

/* Merges the complete members among 0..N-1 of DIR/members into the maps,
 * members.csv and maps.txt, reading one member at a time (memory: a few
 * cells-sized arrays per map, and the arrival histogram's one per distinct
 * arrival time), or with reference every member's rasters at once. missing
 * gets the incomplete members' numbers (the first 8). */
static int merge(ens *E, const merge_info *info, bool reference, uint32_t *n_merged, char *missing, size_t mlen)
{
    uint32_t N = info->N;
    char mroot[LF_PATH_MAX + 16];
    snprintf(mroot, sizeof mroot, "%s/members", E->dir);
    done_member *done = malloc((size_t)N * sizeof *done);
    if (!done) {
        snprintf(E->err, sizeof E->err, "out of memory");
        return 1;
    }
    uint32_t n = 0, n_missing = 0;
    missing[0] = '\0';
    for (uint32_t k = 0; k < N; k++) {
        char mdir[LF_PATH_MAX + 32];
        member_dir(E, k, mdir, sizeof mdir);
        if (read_marker(mdir, done[n].row, sizeof done[n].row)) {
            done[n++].k = k;
            continue;
        }
        size_t ml = strlen(missing);
        if (n_missing < 8)
            snprintf(missing + ml, mlen - ml, "%s%u", n_missing ? ", " : "", k);
        else if (n_missing == 8)
            snprintf(missing + ml, mlen - ml, ", ...");
        n_missing++;
    }
    if (n == 0) {
        free(done);
        snprintf(E->err, sizeof E->err, "%s: no complete member among members 0 to %u to merge", mroot, N - 1);
        return 1;
    }

    lf_heightmap geo = { 0 }, a = { 0 }, in = { 0 }, th = { 0 };
    const char *ext = "asc"; /* the maps' format: the first member's */
    merge_acc acc = { 0 };
    float *out = NULL;
    size_t cells = 0;
    int rc = 0;
    bool oom = false;
    for (uint32_t i = 0; i < n && !rc; i++) {
        char mdir[LF_PATH_MAX + 32];
        member_dir(E, done[i].k, mdir, sizeof mdir);
        char probe[LF_PATH_MAX + 64];
        snprintf(probe, sizeof probe, "%s/inundated.tif", mdir);
        const char *mext = access(probe, F_OK) == 0 ? "tif" : "asc"; /* as grid_format wrote it */
        if (i == 0)
            ext = mext;
        rc = read_raster(E, mdir, "inundated", mext, geo.nx, geo.ny, &in) ||
             read_raster(E, mdir, "arrival_s", mext, in.nx, in.ny, &a) ||
             (info->thick.n && read_raster(E, mdir, "max_thickness_m", mext, in.nx, in.ny, &th));
        if (!rc && i == 0) {
            geo = in; /* geo takes the first member's grid and CRS: in owns neither now */
            in.z = NULL;
            in.crs = NULL;
            cells = (size_t)geo.nx * geo.ny;
            out = malloc(cells * sizeof *out);
            rc = oom = !out || !acc_alloc(&acc, info, cells, n, reference);
        }
        const float *inz = i == 0 ? geo.z : in.z;
        if (!rc && !reference) {
            rc = oom = acc_stream(&acc, info, inz, a.z, th.z) != 0;
        } else if (!rc) {
            for (size_t c = 0; c < cells; c++) {
                acc.inundated[c] += inz[c] == 1.0f;
                acc.arr[c * n + i] = a.z[c];
                if (acc.thk)
                    acc.thk[c * n + i] = th.z[c];
            }
        }
        lf_heightmap_free(&in);
        lf_heightmap_free(&a);
        lf_heightmap_free(&th);
    }
    if (!rc)
        rc = oom = reference ? reference_finish(&acc, info) != 0 : stream_median(&acc) != 0;
    if (oom)
        snprintf(E->err, sizeof E->err, "out of memory merging %u members of %zu cells%s", n, cells,
                 reference ? " in memory" : "");
    /* the maps, one at a time through out: NODATA outside the terrain's data */
    int n_maps = 3 + info->thick.n + info->arrival.n;
    for (int m = 0; m < n_maps && !rc; m++) {
        char name[64];
        const uint32_t *count = acc.inundated;
        if (m == 2) {
            snprintf(name, sizeof name, "arrival_p50");
        } else if (m < 2) {
            snprintf(name, sizeof name, m ? "probability_stderr" : "probability");
        } else if (m - 3 < info->thick.n) {
            level_name(name, sizeof name, "p_thickness_gt_", info->thick.v[m - 3]);
            count = acc.thick[m - 3];
        } else {
            level_name(name, sizeof name, "p_arrival_le_", info->arrival.v[m - 3 - info->thick.n]);
            count = acc.within[m - 3 - info->thick.n];
        }
        for (size_t c = 0; c < cells; c++) {
            double p = (double)count[c] / (double)n;
            out[c] = isnan(geo.z[c]) ? NAN : m == 2 ? acc.p50[c] : m == 1 ? (float)sqrt(p * (1.0 - p) / n) : (float)p;
        }
        rc = write_map(E, name, ext, out, &geo, info, n);
        if (!rc && m == 0 && info->outline.n) { /* the outlines of the probability map, as written */
            lf_georef g = lf_heightmap_georef(&geo);
            rc = lf_outlines_write(&E->out, "outlines.geojson", out, geo.nx, geo.ny, &g, &info->outline, E->err,
                                   sizeof E->err) != LF_SUCCESS;
        }
    }
    if (!rc) {
        FILE *f = lf_outdir_create(&E->out, "members.csv", true, E->err, sizeof E->err);
        rc = !f;
        if (f) {
            fputs(CSV_HEADER, f);
            for (size_t i = 0; i < n; i++)
                fprintf(f, "%s\n", done[i].row);
            rc = lf_outdir_close(&E->out, f, "members.csv", E->err, sizeof E->err) != LF_SUCCESS;
        }
    }
    if (!rc)
        rc = write_maps_txt(E, info, n, missing);
    lf_heightmap_free(&geo);
    acc_free(&acc);
    free(out);
    free(done);
    *n_merged = n;
    return rc;
}

/* The merge's last line: a partial merge names the members it lacks (they
 * are often the expensive ones, high rate or deep ponding, so the map then
 * understates the hazard). Printed with --quiet too when partial. */
static void merged_line(const ens *E, uint32_t merged, uint32_t N, const char *missing)
{
    if (merged < N)
        fprintf(stderr, "lavaflow: merged %u members into %s: a partial map, %u of the %u requested (incomplete: %s)\n",
                merged, E->dir, merged, N, missing);
    else if (!E->quiet)
        fprintf(stderr, "lavaflow: merged %u members into %s\n", merged, E->dir);
}

/* ---------------------------------------------------------------- the ensemble */

/* [ensemble] vent_raster: weights >= 0 (NODATA counts as 0), not all 0, on
 * the terrain's grid, or (a build with GDAL) on a grid and CRS of its own,
 * resampled onto the terrain's (lf_raster_resample: `average`, area-weighted,
 * where the cells shrink, the covering cell's value, `near`, where they grow
 * or stay, so each terrain cell's weight is the raster's density there). */
static int load_vent_raster(ens *E)
{
    const char *path = E->scene.ensemble.vent_raster;
    lf_heightmap hm = { 0 };
    const lf_heightmap *t = &E->terrain;
    int rc = tool_raster_onto_terrain(path, t, "[ensemble] vent_raster", &hm, E->err, sizeof E->err);
    size_t n = (size_t)t->nx * t->ny;
    E->raster = (vent_cdf){ t->nx, t->ny, t->cell_m, rc ? NULL : malloc(n * sizeof(double)) };
    if (!rc && !E->raster.cum) {
        snprintf(E->err, sizeof E->err, "out of memory");
        rc = 1;
    }
    double sum = 0;
    for (size_t c = 0; !rc && c < n; c++) {
        float w = hm.z[c];
        if (!isnan(w) && !(w >= 0 && isfinite(w))) {
            snprintf(E->err, sizeof E->err, "%s: [ensemble] vent_raster: weight %g at cell (%zu, %zu) is not >= 0", path,
                     (double)w, c % (size_t)t->nx, c / (size_t)t->nx);
            rc = 1;
        }
        sum += isnan(w) ? 0 : w;
        E->raster.cum[c] = sum;
    }
    if (!rc && !(sum > 0)) {
        snprintf(E->err, sizeof E->err, "%s: [ensemble] vent_raster: every weight on the terrain is 0", path);
        rc = 1;
    }
    lf_heightmap_free(&hm);
    return rc;
}

/* The first line of DIR/members/NNNN/scene.hash (no newline) into buf, or
 * false when there is none. */
static bool read_hash(const char *mdir, char *buf, size_t len)
{
    char path[LF_PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/" HASH_FILE, mdir);
    FILE *f = fopen(path, "r");
    if (!f)
        return false;
    bool ok = fgets(buf, (int)len, f) != NULL;
    fclose(f);
    size_t n = ok ? strlen(buf) : 0;
    if (n && buf[n - 1] == '\n')
        buf[n - 1] = '\0';
    return ok;
}

/* Marks the members already complete in DIR, after checking that their
 * parameters are the ones this scene and seed give (a mismatch is an error)
 * and that their scene.hash is this scene's and this lavaflow's. A member of
 * lo..end-1 computed with another scene or version loses its marker, to be
 * recomputed, and one line names those members. */
static int check_complete(ens *E, uint32_t N, uint32_t lo, uint32_t end, bool *done, uint32_t *n_done)
{
    uint32_t n_stale = 0;
    char stale[200] = "";
    for (uint32_t k = 0; k < N; k++) {
        member_params m = sample_member(&E->scene, &E->raster, k);
        char mdir[LF_PATH_MAX + 32], row[1024], params[512], want[128], have[128];
        member_dir(E, k, mdir, sizeof mdir);
        params_text(k, &m, params, sizeof params);
        if (!read_marker(mdir, row, sizeof row))
            continue;
        size_t pl = strlen(params);
        if (strncmp(row, params, pl) || row[pl] != ',') {
            snprintf(E->err, sizeof E->err,
                     "%s/" MARKER ": made with other parameters (%.200s) than this scene and seed give (%.200s)", mdir, row,
                     params);
            return 1;
        }
        member_hash(&E->scene, &m, E->terrain_hash, want, sizeof want);
        if (!read_hash(mdir, have, sizeof have) || strcmp(have, want)) {
            if (k < lo || k >= end)
                continue; /* another chunk's: that chunk recomputes it */
            char path[LF_PATH_MAX + 64];
            snprintf(path, sizeof path, "%s/" MARKER, mdir);
            if (unlink(path) && errno != ENOENT) {
                snprintf(E->err, sizeof E->err, "%s: cannot remove the stale marker: %s", path, strerror(errno));
                return 1;
            }
            size_t sl = strlen(stale);
            if (n_stale < 8)
                snprintf(stale + sl, sizeof stale - sl, "%s%u", n_stale ? ", " : "", k);
            else if (n_stale == 8)
                snprintf(stale + sl, sizeof stale - sl, ", ...");
            n_stale++;
            continue;
        }
        done[k] = true;
        ++*n_done;
    }
    if (n_stale) {
        fprintf(stderr,
                "lavaflow: %u member%s in %s/members computed with another scene or lavaflow version (member%s %s): "
                "recomputing\n",
                n_stale, n_stale > 1 ? "s" : "", E->dir, n_stale > 1 ? "s" : "", stale);
    }
    return 0;
}

/* A level list as ensemble.txt holds it: "x, x, ...", each the shortest of
 * %.15g, %.16g and %.17g that reads back exactly. */
static void levels_text(const lf_level_list *l, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < l->n && used < len; i++) {
        char num[40];
        for (int prec = 15; prec <= 17; prec++) {
            snprintf(num, sizeof num, "%.*g", prec, l->v[i]);
            if (strtod(num, NULL) == l->v[i])
                break;
        }
        int w = snprintf(buf + used, len - used, "%s%s", i ? ", " : "", num);
        used += w > 0 ? (size_t)w : 0;
    }
}

/* DIR/ensemble.txt: "members N", the member count --merge DIR merges, then
 * what the merge needs and the maps record: "seed S", "scene_hash H" and,
 * where given, "exceed_thickness_m x, ...", "arrival_within_s T, ..." and
 * "outline_levels p, ...". */
static int write_count(ens *E, const merge_info *info)
{
    FILE *f = lf_outdir_create(&E->out, COUNT_FILE, true, E->err, sizeof E->err);
    if (!f)
        return 1;
    fprintf(f, "members %u\nseed %u\nscene_hash %s\n", info->N, info->seed, info->hash);
    char buf[LF_MAX_ENSEMBLE_LEVELS * 32];
    if (info->thick.n) {
        levels_text(&info->thick, buf, sizeof buf);
        fprintf(f, "exceed_thickness_m %s\n", buf);
    }
    if (info->arrival.n) {
        levels_text(&info->arrival, buf, sizeof buf);
        fprintf(f, "arrival_within_s %s\n", buf);
    }
    if (info->outline.n) {
        levels_text(&info->outline, buf, sizeof buf);
        fprintf(f, "outline_levels %s\n", buf);
    }
    return lf_outdir_close(&E->out, f, COUNT_FILE, E->err, sizeof E->err) ? 1 : 0;
}

/* "x, x, ..." into l: increasing numbers, at most LF_MAX_ENSEMBLE_LEVELS. */
static bool parse_levels_line(const char *s, lf_level_list *l)
{
    l->n = 0;
    for (;;) {
        char *end;
        errno = 0;
        double v = strtod(s, &end);
        if (end == s || errno || !isfinite(v) || l->n == LF_MAX_ENSEMBLE_LEVELS || (l->n && !(v > l->v[l->n - 1])))
            return false;
        l->v[l->n++] = v;
        s = end;
        if (*s == '\0')
            return true;
        if (s[0] != ',' || s[1] != ' ')
            return false;
        s += 2;
    }
}

/* DIR/ensemble.txt into info (its first line alone is an older lavaflow's:
 * no seed, hash or levels). want_count: the file must exist (no --members). */
static int read_count(ens *E, merge_info *info, bool want_count)
{
    char path[LF_PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/" COUNT_FILE, E->dir);
    FILE *f = fopen(path, "r");
    if (!f) {
        if (!want_count && errno == ENOENT)
            return 0;
        snprintf(E->err, sizeof E->err, "%s: cannot open: %s (an ensemble run writes it; or give --members N)", path,
                 strerror(errno));
        return 1;
    }
    char line[LF_MAX_ENSEMBLE_LEVELS * 40];
    int rc = 0, ln = 0;
    bool seed = false, hash = false;
    while (!rc && fgets(line, sizeof line, f)) {
        ln++;
        size_t len = strlen(line);
        char *sp = strchr(line, ' ');
        unsigned long long v = 0;
        char *end = NULL;
        if (!len || line[len - 1] != '\n' || !sp) {
            rc = 1;
            break;
        }
        line[len - 1] = '\0';
        *sp++ = '\0';
        if (ln == 1) {
            v = strtoull(sp, &end, 10);
            rc = strcmp(line, "members") || *end || !isdigit((unsigned char)sp[0]) || v < 1 || v > 0xffffffffu;
            if (!rc && want_count)
                info->N = (uint32_t)v;
        } else if (!strcmp(line, "seed")) {
            v = strtoull(sp, &end, 10);
            rc = *end || !isdigit((unsigned char)sp[0]) || v > 0xffffffffu;
            info->seed = (uint32_t)v, seed = true;
        } else if (!strcmp(line, "scene_hash")) {
            rc = strlen(sp) != 16 || strspn(sp, "0123456789abcdef") != 16;
            if (!rc)
                memcpy(info->hash, sp, 17), hash = true;
        } else if (!strcmp(line, "exceed_thickness_m")) {
            rc = !parse_levels_line(sp, &info->thick);
        } else if (!strcmp(line, "arrival_within_s")) {
            rc = !parse_levels_line(sp, &info->arrival);
        } else if (!strcmp(line, "outline_levels")) {
            rc = !parse_levels_line(sp, &info->outline) || !lf_have_gdal();
        } else {
            rc = 1;
        }
    }
    fclose(f);
    if (rc || ln == 0) {
        snprintf(E->err, sizeof E->err,
                 "%s: line %d: not 'members N' then 'seed S', 'scene_hash H', 'exceed_thickness_m X, ...', "
                 "'arrival_within_s T, ...' or 'outline_levels P, ...' (with GDAL)",
                 path, ln ? ln : 1);
        return 1;
    }
    info->known = seed && hash;
    return 0;
}

static void progress_line(uint32_t n_done, uint32_t N, uint32_t skipped, double wall0)
{
    uint32_t ran = n_done - skipped;
    double el = tool_now_s() - wall0, rate = el > 0 ? 60.0 * ran / el : 0;
    fprintf(stderr, "lavaflow: members %u/%u done (%u resumed), %.1f members/min, ETA %.0f s\n", n_done, N, skipped,
            rate, rate > 0 ? 60.0 * (N - n_done) / rate : 0.0);
}

/* The line of an interrupted ensemble; when ("during", "after") names the
 * members ks[0..n) then in flight. */
static void interrupted_line(ens *E, const char *when, const uint32_t *ks, uint32_t n, uint32_t n_done, uint32_t N)
{
    char what[256] = "";
    if (when) {
        int w = snprintf(what, sizeof what, " %s member%s %u", when, n > 1 ? "s" : "", ks[0]);
        for (uint32_t i = 1; i < n && w > 0 && (size_t)w < sizeof what; i++)
            w += snprintf(what + w, sizeof what - (size_t)w, i + 1 < n ? ", %u" : " and %u", ks[i]);
    }
    snprintf(E->err, sizeof E->err,
             "interrupted by %s%s; %u of %u members complete in %s (run it again to resume, or lavaflow ensemble "
             "--merge %s)",
             tool_signal_name(tool_got_signal), what, n_done, N, E->dir, E->dir);
}

/* Runs the incomplete members first, first + stride, ... below end (of
 * the n members from lo to end) in this process, on one Vulkan context. 0, 1
 * on an error, 128 + the signal number when one stopped it (E->err then
 * holds the line). */
static int run_members(ens *E, uint32_t lo, uint32_t end, const bool *done, uint32_t first, uint32_t stride,
                       uint32_t skipped, bool progress)
{
    uint32_t ran = 0, N = end - lo;
    double wall0 = tool_now_s();
    uint32_t K = E->concurrent ? E->concurrent : 1, ks[MAX_CONCURRENT];
    member_params ms[MAX_CONCURRENT];
    for (uint32_t k = first;;) {
        uint32_t n = 0; /* the next group: up to K incomplete members */
        for (; k < end && n < K; k += stride)
            if (!done[k]) {
                ms[n] = sample_member(&E->scene, &E->raster, k);
                ks[n++] = k;
            }
        if (n == 0)
            break;
        if (!E->ctx) {
            lf_context_desc cd = { .log = tool_log_cb, .log_user = &E->log, .log_level = LF_LOG_WARN };
            tool_context_env(&cd);
            tool_lavapipe_threads();
            lf_result r = lf_context_create(&cd, &E->ctx);
            if (r)
                return lib_fail(E, r, "Vulkan");
            tool_flush_pending(&E->log);
        }
        int s = run_group(E, ks, ms, n);
        if (s < 0 || (s == 0 && tool_got_signal)) {
            interrupted_line(E, s < 0 ? "during" : "after", ks, n, skipped + ran + (s == 0 ? n : 0), N);
            return 128 + tool_got_signal;
        }
        if (s)
            return 1;
        for (uint32_t i = 0; i < n; i++) {
            ran++;
            if (progress)
                progress_line(skipped + ran, N, skipped, wall0);
        }
    }
    return 0;
}

/* --jobs J: J worker processes, worker j running members lo + j,
 * lo + j + J, ... below end, each on a Vulkan context of its own (one device
 * shared in time, or lavapipe's threads). The parent prints the progress
 * from the markers, passes a signal on to the workers and waits for them. 0,
 * or the status to exit with: a worker that failed has printed its one line. */
static int run_workers(ens *E, uint32_t lo, uint32_t end, bool *done, uint32_t skipped)
{
    uint32_t N = end - lo;
    uint32_t J = E->jobs;
    pid_t *pid = calloc(J, sizeof *pid);
    if (!pid) {
        snprintf(E->err, sizeof E->err, "out of memory");
        return 1;
    }
    fflush(stdout);
    fflush(stderr);
    for (uint32_t j = 0; j < J; j++) {
        pid[j] = fork();
        if (pid[j] < 0) {
            snprintf(E->err, sizeof E->err, "--jobs: cannot start a worker: %s", strerror(errno));
            for (uint32_t i = 0; i < j; i++)
                kill(pid[i], SIGTERM);
            while (wait(NULL) > 0) {
            }
            free(pid);
            return 1;
        }
        if (pid[j] == 0) {
            tool_signal_dirs[0] = NULL; /* DIR is the parent's */
            int st = run_members(E, lo, end, done, lo + j, J, 0, false);
            if (st && st < 128)
                fprintf(stderr, "lavaflow: %s\n", E->err[0] ? E->err : "failed");
            uint32_t vmsgs = E->ctx ? lf_context_validation_messages(E->ctx) : 0;
            if (vmsgs)
                fprintf(stderr, "lavaflow: warning: %u Vulkan validation messages\n", vmsgs);
            fflush(stderr);
            lf_outdir_abort(&E->member);
            destroy_sims(E);
            lf_context_destroy(&E->ctx);
            _exit(st > 255 ? 1 : st);
        }
    }
    uint32_t n_done = skipped, live = J;
    int status = 0;
    bool forwarded = false;
    double wall0 = tool_now_s();
    for (bool last = false; !last;) {
        last = live == 0; /* one more look at the markers after the last worker ended */
        int ws;
        pid_t w = last ? 0 : waitpid(-1, &ws, WNOHANG);
        if (w < 0 && errno == ECHILD)
            live = 0;
        if (w > 0) {
            live--;
            int code = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
            if (code && !status) {
                status = code;
                for (uint32_t j = 0; j < J && code < 128; j++) /* an error stops the other workers */
                    if (pid[j] != w)
                        kill(pid[j], SIGTERM);
            }
            continue;
        }
        if (tool_got_signal && !forwarded) {
            for (uint32_t j = 0; j < J; j++)
                kill(pid[j], tool_got_signal);
            forwarded = true;
        }
        uint32_t before = n_done;
        for (uint32_t k = lo; k < end; k++) {
            char mdir[LF_PATH_MAX + 32], path[LF_PATH_MAX + 64];
            if (done[k])
                continue;
            member_dir(E, k, mdir, sizeof mdir);
            snprintf(path, sizeof path, "%s/" MARKER, mdir);
            if (access(path, F_OK) == 0) {
                done[k] = true;
                n_done++;
            }
        }
        if (!E->quiet)
            for (uint32_t d = before + 1; d <= n_done; d++)
                progress_line(d, N, skipped, wall0);
        struct timespec ts = { 0, 100000000 };
        if (!last && live)
            nanosleep(&ts, NULL);
    }
    free(pid);
    n_done = 0;
    for (uint32_t k = lo; k < end; k++) {
        char mdir[LF_PATH_MAX + 32], row[1024];
        member_dir(E, k, mdir, sizeof mdir);
        n_done += read_marker(mdir, row, sizeof row);
    }
    if (tool_got_signal) {
        interrupted_line(E, NULL, NULL, 0, n_done, N);
        return 128 + tool_got_signal;
    }
    if (status) {
        E->quiet_fail = true;
        return status;
    }
    if (n_done != N) {
        snprintf(E->err, sizeof E->err, "--jobs: %u of %u members complete after the workers ended", n_done, N);
        return 1;
    }
    return 0;
}

static int run_ensemble(ens *E)
{
    tool_catch_signals();
    if (tool_load_scene(E->scene_path, E->sets, E->n_sets, &E->scene, &E->terrain, E->err, sizeof E->err))
        return 1;
    if (E->scene.n_vents < 1) {
        snprintf(E->err, sizeof E->err, "%s: [ensemble] needs a [vent] to move and sample", E->scene_path);
        return 1;
    }
    E->scene.hazard.outputs = true;
    if (E->scene.ensemble.vent_raster[0] && load_vent_raster(E))
        return 1;
    uint32_t N = E->scene.ensemble.members, lo = 0, end = N;
    if (E->n_chunks > N) {
        snprintf(E->err, sizeof E->err, "--chunk %u/%u: more chunks than the %u members", E->chunk, E->n_chunks, N);
        return 1;
    }
    if (E->n_chunks) {
        lo = (uint32_t)((uint64_t)E->chunk * N / E->n_chunks);
        end = (uint32_t)((uint64_t)(E->chunk + 1) * N / E->n_chunks);
    }
    /* every member's scene is checked before anything runs */
    for (uint32_t k = 0; k < N; k++) {
        member_params m = sample_member(&E->scene, &E->raster, k);
        lf_scene sc;
        member_scene(&E->scene, &m, &sc);
        char name[LF_PATH_MAX + 32];
        snprintf(name, sizeof name, "%s: member %u", E->scene_path, k);
        if (lf_scene_validate_terrain(&sc, &E->terrain, name, E->err, sizeof E->err))
            return 1;
    }
    if (E->dry_run) { /* the members' parameter columns of members.csv, nothing run or written */
        static const char head[] = CSV_HEADER;
        int cols = 0;
        size_t n = 0;
        while (head[n] && cols < 8)
            cols += head[n++] == ',';
        printf("%.*s\n", (int)n - 1, head);
        for (uint32_t k = lo; k < end; k++) {
            member_params m = sample_member(&E->scene, &E->raster, k);
            char params[512];
            params_text(k, &m, params, sizeof params);
            printf("%s\n", params);
        }
        return fflush(stdout) ? 1 : 0;
    }
    E->cells = (size_t)E->terrain.nx * E->terrain.ny;
    E->terrain_hash = lf_heightmap_hash(&E->terrain);
    E->grid = malloc(E->cells * sizeof *E->grid);
    if (!E->grid) {
        snprintf(E->err, sizeof E->err, "out of memory");
        return 1;
    }
    char mroot[LF_PATH_MAX + 16];
    snprintf(mroot, sizeof mroot, "%s/members", E->dir);
    if (lf_outdir_open(&E->out, mroot, E->err, sizeof E->err))
        return 1;
    lf_outdir_finish(&E->out, NULL);
    if (lf_outdir_open(&E->out, E->dir, E->err, sizeof E->err))
        return 1;
    tool_signal_dirs[0] = &E->out;

    bool *done = calloc(N, sizeof *done);
    if (!done) {
        snprintf(E->err, sizeof E->err, "out of memory");
        return 1;
    }
    uint32_t skipped = 0;
    merge_info info = { .N = N, .known = true, .seed = E->scene.ensemble.seed,
                        .thick = E->scene.ensemble.exceed_thickness_m, .arrival = E->scene.ensemble.arrival_within_s,
                        .outline = E->scene.ensemble.outline_levels };
    ensemble_hash(E, info.hash, sizeof info.hash);
    int st = check_complete(E, N, lo, end, done, &skipped);
    if (!st)
        st = write_count(E, &info);
    if (E->n_chunks) { /* the members complete in this chunk */
        skipped = 0;
        for (uint32_t k = lo; k < end; k++)
            skipped += done[k];
    }
    if (!st && E->jobs > 1)
        st = run_workers(E, lo, end, done, skipped);
    else if (!st)
        st = run_members(E, lo, end, done, lo, 1, skipped, !E->quiet);
    free(done);
    if (st)
        return st;
    if (E->n_chunks) {
        tool_signal_dirs[0] = NULL;
        lf_outdir_finish(&E->out, NULL);
        if (!E->quiet)
            fprintf(stderr, "lavaflow: chunk %u/%u: members %u to %u of %u complete in %s (lavaflow ensemble --merge %s "
                            "makes the maps)\n",
                    E->chunk, E->n_chunks, lo, end - 1, N, E->dir, E->dir);
        return 0;
    }
    uint32_t merged = 0;
    char missing[128];
    if (merge(E, &info, E->merge_reference, &merged, missing, sizeof missing))
        return 1;
    uint32_t vmsgs = E->ctx ? lf_context_validation_messages(E->ctx) : 0;
    if (vmsgs)
        fprintf(stderr, "lavaflow: warning: %u Vulkan validation messages\n", vmsgs);
    tool_signal_dirs[0] = NULL;
    lf_outdir_finish(&E->out, NULL);
    merged_line(E, merged, N, missing);
    return 0;
}

/* --outline-levels P,P,...: tool_parse_levels's list, each a probability in
 * (0, 1] (as the scene key's). */
static bool parse_outline_option(const char *v, lf_level_list *l)
{
    l->n = tool_parse_levels(v, l->v, LF_MAX_ENSEMBLE_LEVELS);
    for (int k = 0; k < l->n; k++)
        if (!(l->v[k] > 0 && l->v[k] <= 1))
            return false;
    return l->n > 0;
}

/* --merge DIR [--members N]: members 0..N-1, N from DIR/ensemble.txt unless
 * given; the seed, scene hash and map levels from DIR/ensemble.txt, where
 * there is one, the outline levels from --outline-levels where given. */
static int merge_only(ens *E, const char *members)
{
    tool_catch_signals();
    merge_info info = { 0 };
    if (members && atol(members) < 1) {
        snprintf(E->err, sizeof E->err, "--members %s: must be at least 1", members);
        return 1;
    }
    if (read_count(E, &info, !members))
        return 1;
    if (members)
        info.N = (uint32_t)atol(members);
    if (E->outline_set)
        info.outline = E->outline; /* this merge's levels, not the run's */
    if (lf_outdir_open(&E->out, E->dir, E->err, sizeof E->err))
        return 1;
    tool_signal_dirs[0] = &E->out;
    uint32_t merged = 0;
    char missing[128];
    if (merge(E, &info, E->merge_reference, &merged, missing, sizeof missing))
        return 1;
    tool_signal_dirs[0] = NULL;
    lf_outdir_finish(&E->out, NULL);
    merged_line(E, merged, info.N, missing);
    return 0;
}

static int usage_error(const char *fmt, const char *arg)
{
    return tool_usage_error("lavaflow", "lavaflow ensemble --help", fmt, arg);
}

static bool whole_number(const char *v)
{
    if (!*v)
        return false;
    for (const char *c = v; *c; c++)
        if (*c < '0' || *c > '9')
            return false;
    return strlen(v) <= 10;
}

int lavaflow_ensemble(int argc, char **argv)
{
    static ens E; /* large (the scene): off the stack */
    E.log.prefix = "lavaflow";
    const char *merge_dir = NULL;
    /* --members and --seed become --set overrides after the user's own */
    E.sets = calloc((size_t)argc + 2, sizeof *E.sets);
    if (!E.sets) {
        fputs("lavaflow: out of memory\n", stderr);
        return 1;
    }
    const char *members = NULL, *seed = NULL;
    int status = 0;
    for (int i = 2; i < argc && !status; i++) {
        const char *a = argv[i], *v = NULL;
        int m;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(ensemble_usage, stdout);
            free(E.sets);
            return 0;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            E.quiet = true;
        } else if (!strcmp(a, "--merge-reference")) { /* undocumented: the in-memory merge, the test's reference */
            E.merge_reference = true;
        } else if (!strcmp(a, "--dry-run")) {
            E.dry_run = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--out", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs a directory", "--out");
            E.dir = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--merge", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs a directory", "--merge");
            merge_dir = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--outline-levels", &v)) != 0) {
            if (m < 0 || !parse_outline_option(v, &E.outline))
                status = usage_error("--outline-levels needs P,P,... (at most 16 probabilities in (0, 1], increasing), "
                                     "not '%s'", m < 0 ? "" : v);
            else if (!lf_have_gdal())
                status = usage_error("%s", "--outline-levels: the outlines need a build with GDAL (meson -Dgdal=enabled)");
            E.outline_set = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--set", &v)) != 0) {
            if (m < 0 || !v[0])
                status = usage_error("%s needs SECTION.KEY=VALUE", "--set");
            else
                E.sets[E.n_sets++] = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--members", &v)) != 0) {
            if (m < 0 || !whole_number(v))
                status = usage_error("--members needs a whole number, not '%s'", m < 0 ? "" : v);
            members = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--jobs", &v)) != 0) {
            if (m < 0 || !whole_number(v) || atol(v) < 1 || atol(v) > 64)
                status = usage_error("--jobs needs a whole number of workers, 1 to 64, not '%s'", m < 0 ? "" : v);
            else
                E.jobs = (uint32_t)atol(v);
        } else if ((m = tool_option_value(argc, argv, &i, "--concurrent", &v)) != 0) {
            if (m < 0 || !whole_number(v) || atol(v) < 1 || atol(v) > MAX_CONCURRENT)
                status = usage_error("--concurrent needs a whole number of members, 1 to 16, not '%s'", m < 0 ? "" : v);
            else
                E.concurrent = (uint32_t)atol(v);
        } else if ((m = tool_option_value(argc, argv, &i, "--chunk", &v)) != 0) {
            const char *slash = m < 0 ? NULL : strchr(v, '/');
            char kbuf[16] = "";
            if (slash && (size_t)(slash - v) < sizeof kbuf)
                memcpy(kbuf, v, (size_t)(slash - v));
            if (!slash || !whole_number(kbuf) || !whole_number(slash + 1) || atol(slash + 1) < 1 ||
                atol(slash + 1) > 100000 || atol(kbuf) >= atol(slash + 1))
                status = usage_error("--chunk needs K/C, chunk K of C, 0 <= K < C <= 100000, not '%s'", m < 0 ? "" : v);
            else
                E.chunk = (uint32_t)atol(kbuf), E.n_chunks = (uint32_t)atol(slash + 1);
        } else if ((m = tool_option_value(argc, argv, &i, "--seed", &v)) != 0) {
            if (m < 0 || !whole_number(v))
                status = usage_error("--seed needs a whole number, not '%s'", m < 0 ? "" : v);
            seed = v;
        } else if (a[0] == '-' && a[1]) {
            status = usage_error("unknown option '%s'", a);
        } else if (!E.scene_path) {
            E.scene_path = a;
        } else {
            status = usage_error("unexpected argument '%s'", a);
        }
    }
    if (!status && !merge_dir && E.outline_set)
        status = usage_error("%s", "--outline-levels goes with --merge DIR (a run takes [ensemble] outline_levels)");
    if (!status && merge_dir && (E.scene_path || E.dir || seed || E.n_sets || E.jobs || E.n_chunks || E.concurrent))
        status = usage_error("%s", "--merge DIR takes no scene, --out, --seed, --set, --jobs, --concurrent or --chunk");
    if (!status && !merge_dir && !E.scene_path)
        status = usage_error("%s", "ensemble: missing SCENE.ini");
    if (!status && !merge_dir && !E.dir && !E.dry_run)
        status = usage_error("%s", "ensemble: missing --out DIR");
    if (!status && merge_dir && E.dry_run)
        status = usage_error("%s", "--dry-run does not go with --merge");
    if (status) {
        free(E.sets);
        return status;
    }
    static char set_members[48], set_seed[48];
    if (members) {
        snprintf(set_members, sizeof set_members, "ensemble.members=%s", members);
        E.sets[E.n_sets++] = set_members;
    }
    if (seed) {
        snprintf(set_seed, sizeof set_seed, "ensemble.seed=%s", seed);
        E.sets[E.n_sets++] = set_seed;
    }

    if (merge_dir) {
        E.dir = merge_dir;
        status = merge_only(&E, members);
    } else {
        status = run_ensemble(&E);
    }
    E.log.silent = status != 0;
    tool_signal_dirs[0] = tool_signal_dirs[1] = NULL;
    lf_outdir_abort(&E.member);
    lf_outdir_abort(&E.out);
    destroy_sims(&E);
    lf_context_destroy(&E.ctx);
    lf_heightmap_free(&E.terrain);
    free(E.grid);
    free(E.raster.cum);
    if (status && !E.quiet_fail)
        fprintf(stderr, "lavaflow: %s\n", E.err[0] ? E.err : "failed");
    free(E.sets);
    return status;
}
