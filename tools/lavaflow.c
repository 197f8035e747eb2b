/*
 * lavaflow: the headless command-line runner.
 *
 *   lavaflow run SCENE.ini [--out DIR] [--set SECTION.KEY=VALUE]... [--quiet]
 *                [--frames DIR [--frame-every S] [--size WxH] [--view V] [--camera auto|Y,P[,Z]]
 *                 [--video FILE.mp4]]
 *
 * The interface is documented in docs/FORMATS.md. Errors end in exactly one
 * line "lavaflow: <message>" on stderr, exit status 1 (2 for usage errors).
 * Each output time's files are written as soon as that time is reached, each
 * under a temporary name renamed into place when complete; bad input is found
 * before anything is written. SIGINT, SIGTERM and SIGHUP stop the run after
 * the current lf_sim_advance_to, keeping the output times completed, with one
 * line naming the last of them and exit status 128 + the signal number.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lavaflow/lavaflow.h"
#include "output.h"
#include "tool_common.h"
#include "tool_signals.h"
#include "ensemble.h"
#include "render_map.h"
#include "compare.h"

#define PROGRESS_CHUNKS 20  /* long segments are advanced in end_s/20 pieces */
#define PROGRESS_EVERY_S 2.0
#define FRAMES_DEFAULT 100   /* --frame-every default: end_s / 100 */
#define FRAME_MAX_SIDE 16384
#define VIDEO_FPS "25"

static const char usage_text[] =
    "usage: lavaflow run SCENE.ini [--out DIR] [--set SECTION.KEY=VALUE]... [--quiet] [--profile]\n"
    "       lavaflow ensemble SCENE.ini --out DIR [--members N] [--seed S] [--set ...]  (lavaflow ensemble --help)\n"
    "       lavaflow render-map SCENE.ini|DEM --map MAP --out FILE.png [...]  (lavaflow render-map --help)\n"
    "       lavaflow compare A B [--threshold M]  (lavaflow compare --help)\n"
    "       lavaflow --help | --version\n"
    "\n"
    "Runs the scene and writes stats.csv, thickness_T.asc and particles_T.csv for each\n"
    "output time T into DIR (default: out/<scene name>); with [effects] thermal = on also\n"
    "temperature_T.asc, with solidify = on deposit_T.asc and terrain_final.asc/.png/.json\n"
    "(terrain_final also with [edit] sections, which the run applies at their at_s),\n"
    "with [hazard] outputs = on arrival_s.asc, max_thickness_m.asc and inundated.asc.\n"
    "With [run] grid_format = tif the grids are GeoTIFFs (.tif) with the terrain's CRS.\n"
    "\n"
    "  --out DIR              output directory (created if needed)\n"
    "  --set SECTION.KEY=VAL  override one scene key, e.g. --set vent.rate_m3s=2,\n"
    "                         --set vent.NAME.x_m=120, --set terrain.source=dem.png\n"
    "  --quiet                no progress lines\n"
    "  --profile              print GPU time and dispatches per pass (timestamp queries)\n"
    "                         and the device memory per buffer at the end; with --frames\n"
    "                         also GPU time per render pass and frame\n"
    "  --frames DIR           render PNG frames DIR/frame_00000.png ... (headless)\n"
    "  --frame-every S        simulated seconds between frames (default end_s/100)\n"
    "  --size WxH             frame size in pixels (default 960x540)\n"
    "  --view V               auto | temperature | thickness | particles (default auto)\n"
    "  --no-glow              no glow around hot lava (the temperature view's bloom pass)\n"
    "  --samples 1|4          samples per pixel of the frames' scene pass (default 4: 4x MSAA where the device has it)\n"
    "  --exposure X           scale on the scene's radiance before the tone map (default 1)\n"
    "  --heat-haze PX         heat haze over hot lava, up to PX pixels (0 to 16; default 0: none; with the glow)\n"
    "  --time day|night       the light: a sun and blue sky (default), or a faint moon\n"
    "                         with the lava lighting the ground around it\n"
    "  --camera YAW,PITCH[,ZOOM]  orbit angles in degrees (default: from the first vent's side,\n"
    "                         35 degrees up) and ZOOM x closer, towards the first vent;\n"
    "                         --camera auto looks across the lava's long axis and fills\n"
    "                         about 60 % of the frame with it (following its growth)\n"
    "  --video FILE.mp4       also encode the frames with ffmpeg (needs --frames)\n"
    "  --save-at T            save the whole state at simulated time T as DIR/state_T.lfstate\n"
    "                         (repeatable; T is also a stop of the run, like an output time)\n"
    "  --resume FILE          continue from a saved state of the same scene: the outputs,\n"
    "                         frames and saves after its time (stats.csv holds those rows only)\n"
    "\n"
    "Environment: LAVAFLOW_DEVICE (device index or name substring),\n"
    "             LAVAFLOW_VALIDATION=1 (Vulkan validation layers),\n"
    "             LAVAFLOW_FULL_BARRIERS=1 (a full barrier after every dispatch).\n"
    "Scene keys and file formats: docs/FORMATS.md\n";

static int usage_error(const char *fmt, const char *arg)
{
    return tool_usage_error("lavaflow", "lavaflow --help", fmt, arg);
}

/* ---------------------------------------------------------------- helpers */

/* The sorted output times: the explicit list, or every k * output_every_s below
 * end_s plus end_s itself. */
static double *output_times(const lf_run_desc *run, int *n_out)
{
    if (run->output_every_s <= 0) {
        double *t = malloc((size_t)(run->n_output_times ? run->n_output_times : 1) * sizeof *t);
        if (t)
            memcpy(t, run->output_times_s, (size_t)run->n_output_times * sizeof *t);
        *n_out = run->n_output_times;
        return t;
    }
    /* Validation bounds end_s / every, so this count is small. */
    size_t cap = (size_t)(run->end_s / run->output_every_s) + 2;
    double *t = malloc(cap * sizeof *t);
    if (!t)
        return NULL;
    int n = 0;
    for (size_t k = 1; (size_t)n + 1 < cap; k++) {
        double tk = (double)k * run->output_every_s;
        if (tk >= run->end_s * (1 - 1e-12))
            break;
        t[n++] = tk;
    }
    t[n++] = run->end_s;
    *n_out = n;
    return t;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void default_out_dir(const char *scene_path, char *buf, size_t len)
{
    const char *base = strrchr(scene_path, '/');
    base = base ? base + 1 : scene_path;
    size_t n = strlen(base);
    if (n > 4 && !strcmp(base + n - 4, ".ini"))
        n -= 4;
    snprintf(buf, len, "out/%.*s", (int)n, base);
}

/* ---------------------------------------------------------------- the run */

typedef struct run_state {
    const char *scene_path;
    const char *out_dir;
    const char **sets;
    int n_sets;
    bool quiet;
    bool no_glow;
    uint32_t samples; /* lf_render_desc.samples (--samples), 0: the default */
    float exposure; /* lf_render_desc.exposure, 0: the default */
    float heat_haze; /* lf_render_desc.heat_haze (--heat-haze), 0: none */
    lf_time_of_day time; /* lf_render_desc.time (--time) */
    bool profile;
    const char *frames_dir; /* NULL: no frames */
    const char *video;      /* NULL: no video */
    double frame_every;     /* 0: end_s / FRAMES_DEFAULT */
    uint32_t frame_w, frame_h;
    lf_view view;
    bool view_set;          /* --view given */
    bool camera_set;        /* --camera given */
    bool camera_auto;       /* --camera auto: each frame frames the lava seen so far */
    double lava_box[4];     /* --camera auto: the lava's bounding box so far (x0 > x1: none yet) */
    float *thick;           /* --camera auto: the thickness read back, nx * ny */
    double cam_yaw, cam_pitch, cam_zoom;

    char err[2048];
    tool_log log;
    lf_scene scene;
    lf_heightmap terrain;
    lf_outdir out;
    lf_context *ctx;
    lf_sim *sim;
    char *stats_text;       /* stats.csv as written so far: header and one row per output time */
    size_t stats_len, stats_cap;
    double last_out;        /* the last output time whose files are all in DIR; < 0: none yet */
    int interrupted;        /* the signal that stopped the run, or 0 */
    double *times;
    int n_times;
    lf_particle *particles;
    uint32_t particle_cap;
    float *grid;
    int n_written;
    bool warned_cap;
    double wall0;
    double t_cur; /* the last target handed to lf_sim_advance_to */
    lf_renderer *renderer;
    lf_outdir frames_out;
    lf_outdir *frames;      /* &frames_out, or &out when both name one directory */
    uint8_t *rgba;
    int n_frames;
    lf_camera camera;       /* the frames' camera: the terrain does not move, so set once */
    double *save_at;        /* --save-at times, sorted */
    int n_save;
    const char *resume;     /* --resume FILE, or NULL */
} run_state;

/* Turns a failed library call into the error message. */
static int lib_fail(run_state *rs, lf_result r, const char *what)
{
    tool_lib_error(&rs->log, r, what, rs->err, sizeof rs->err);
    return 1;
}

static void progress(run_state *rs, const lf_stats *st)
{
    if (rs->quiet)
        return;
    fprintf(stderr, "lavaflow: t=%g/%g s  steps=%llu (implicit %llu)  particles=%u  lava=%.3g m3  wall=%.1f s\n",
            st->t_s, rs->scene.run.end_s, (unsigned long long)st->steps, (unsigned long long)st->implicit_steps,
            st->particles, st->lava_m3, tool_now_s() - rs->wall0);
}

/* Reads a field into rs->grid; where the terrain has no data, neither does
 * the field, except lava: a thickness over a NODATA cell (the simulation runs
 * on the filled terrain) is written, so the raster holds the lava's volume. */
static int read_grid(run_state *rs, lf_field field, const char *what)
{
    lf_result r = lf_sim_read_field(rs->sim, field, rs->grid);
    if (r)
        return lib_fail(rs, r, what);
    bool volume = field == LF_FIELD_THICKNESS || field == LF_FIELD_MAX_THICKNESS;
    size_t cells = (size_t)rs->terrain.nx * (size_t)rs->terrain.ny;
    for (size_t k = 0; k < cells; k++)
        if (isnan(rs->terrain.z[k]) && !(volume && rs->grid[k] > 0))
            rs->grid[k] = NAN;
    return 0;
}

/* rs->grid as PREFIX.EXT, or PREFIX_T.EXT when t >= 0, EXT from run.grid_format. */
static int write_grid(run_state *rs, const char *prefix, double t)
{
    const char *ext = rs->scene.run.grid_format == LF_GRID_FORMAT_TIF ? "tif" : "asc";
    char name[128];
    if (t >= 0)
        snprintf(name, sizeof name, "%s_%g.%s", prefix, t, ext);
    else
        snprintf(name, sizeof name, "%s.%s", prefix, ext);
    const lf_heightmap *hm = &rs->terrain;
    lf_georef g = lf_heightmap_georef(hm);
    return lf_grid_write(&rs->out, name, rs->grid, hm->nx, hm->ny, &g, rs->err, sizeof rs->err) ? 1 : 0;
}

/* The final terrain as terrain_final.asc and as a 16-bit PNG with a .json
 * sidecar that lf_terrain_build reads back: a PNG source's grey scale, else
 * 1 cm steps from the lowest cell (coarser if the relief needs it). */
static int write_final_terrain(run_state *rs)
{
    if (read_grid(rs, LF_FIELD_TERRAIN, "reading the terrain") || write_grid(rs, "terrain_final", -1))
        return 1;
    const lf_heightmap *hm = &rs->terrain;
    size_t cells = (size_t)hm->nx * (size_t)hm->ny;
    double unit = hm->png_unit_m, offset = hm->png_offset_m;
    if (!(unit > 0)) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t k = 0; k < cells; k++)
            if (!isnan(rs->grid[k])) {
                lo = fmin(lo, rs->grid[k]);
                hi = fmax(hi, rs->grid[k]);
            }
        offset = isfinite(lo) ? floor(lo) : 0;
        unit = fmax(0.01, (hi - offset) / 65535.0);
    }
    FILE *f = lf_outdir_create(&rs->out, "terrain_final.png", false, rs->err, sizeof rs->err);
    if (!f)
        return 1;
    lf_result r = lf_write_png16(f, rs->grid, hm->nx, hm->ny, unit, offset);
    if (lf_outdir_close(&rs->out, f, "terrain_final.png", rs->err, sizeof rs->err))
        return 1;
    if (r)
        return lib_fail(rs, r, "writing terrain_final.png");
    f = lf_outdir_create(&rs->out, "terrain_final.json", false, rs->err, sizeof rs->err);
    if (!f)
        return 1;
    fprintf(f,
            "{\n \"width\": %d,\n \"height\": %d,\n \"cell_size_m\": %.17g,\n \"height_unit_m\": %.17g,\n"
            " \"elevation_offset_m\": %.17g,\n \"west_easting_m\": %.17g,\n \"south_northing_m\": %.17g,\n"
            " \"row0\": \"north\",\n",
            hm->nx, hm->ny, hm->cell_m, unit, offset, hm->xll, hm->yll);
    if (hm->crs && !strncmp(hm->crs, "EPSG:", 5)) /* a sidecar's epsg, carried through */
        fprintf(f, " \"epsg\": %s,\n", hm->crs + 5);
    fputs(" \"source\": \"lavaflow terrain_final: elevation = elevation_offset_m + height_unit_m * grey\"\n}\n", f);
    return lf_outdir_close(&rs->out, f, "terrain_final.json", rs->err, sizeof rs->err) ? 1 : 0;
}

/* [hazard] outputs = on: the per-run hazard fields as of the end of the run. */
static int write_hazard(run_state *rs)
{
    return read_grid(rs, LF_FIELD_ARRIVAL, "reading the arrival times") || write_grid(rs, "arrival_s", -1) ||
           read_grid(rs, LF_FIELD_MAX_THICKNESS, "reading the maximum thickness") ||
           write_grid(rs, "max_thickness_m", -1) || read_grid(rs, LF_FIELD_INUNDATED, "reading the inundation") ||
           write_grid(rs, "inundated", -1);
}

/* Appends the row for st to rs->stats_text and writes the whole of stats.csv
 * again under a temporary name, renamed over the last one: a reader never
 * sees a partial row. */
static int write_stats(run_state *rs, const lf_stats *st, double wall)
{
    char *row = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&row, &len);
    if (!m) {
        snprintf(rs->err, sizeof rs->err, "out of memory");
        return 1;
    }
    if (!rs->stats_len)
        lf_write_stats_header(m);
    lf_write_stats_row(m, st, wall);
    if (fclose(m) != 0 || !row) {
        free(row);
        snprintf(rs->err, sizeof rs->err, "out of memory");
        return 1;
    }
    if (rs->stats_len + len + 1 > rs->stats_cap) {
        size_t cap = 2 * (rs->stats_len + len + 1);
        char *p = realloc(rs->stats_text, cap);
        if (!p) {
            free(row);
            snprintf(rs->err, sizeof rs->err, "out of memory");
            return 1;
        }
        rs->stats_text = p;
        rs->stats_cap = cap;
    }
    memcpy(rs->stats_text + rs->stats_len, row, len + 1);
    rs->stats_len += len;
    free(row);
    FILE *f = lf_outdir_create(&rs->out, "stats.csv", true, rs->err, sizeof rs->err);
    if (!f)
        return 1;
    fwrite(rs->stats_text, 1, rs->stats_len, f);
    return lf_outdir_close(&rs->out, f, "stats.csv", rs->err, sizeof rs->err) ? 1 : 0;
}

static int write_output(run_state *rs, double t)
{
    lf_stats st;
    uint32_t n = 0;
    lf_result r = lf_sim_read(rs->sim, &st, NULL, 0, &n);
    if (r)
        return lib_fail(rs, r, "reading the simulation state");
    if (st.particles > rs->particle_cap) {
        free(rs->particles);
        rs->particle_cap = st.particles;
        rs->particles = malloc((size_t)rs->particle_cap * sizeof *rs->particles);
        if (!rs->particles) {
            rs->particle_cap = 0;
            snprintf(rs->err, sizeof rs->err, "out of memory for %u particles", st.particles);
            return 1;
        }
    }
    r = lf_sim_read(rs->sim, &st, rs->particles, rs->particle_cap, &n);
    if (r)
        return lib_fail(rs, r, "reading the particles");
    if (n > rs->particle_cap)
        n = rs->particle_cap;
    double wall = tool_now_s() - rs->wall0;
    tool_flush_pending(&rs->log);

    if (st.capped_m3 > 0 && !rs->warned_cap) {
        fprintf(stderr, "lavaflow: warning: particle cap reached (numerics.max_particles = %u): "
                        "%.3g m3 not emitted by t=%g s\n",
                rs->scene.numerics.max_particles, st.capped_m3, t);
        rs->warned_cap = true;
    }

    if (read_grid(rs, LF_FIELD_THICKNESS, "reading the thickness grid") || write_grid(rs, "thickness", t))
        return 1;
    if (rs->scene.effects.thermal &&
        (read_grid(rs, LF_FIELD_TEMPERATURE, "reading the temperature grid") || write_grid(rs, "temperature", t)))
        return 1;
    if (rs->scene.effects.solidify &&
        (read_grid(rs, LF_FIELD_DEPOSIT, "reading the deposit grid") || write_grid(rs, "deposit", t)))
        return 1;

    char name[128];
    snprintf(name, sizeof name, "particles_%g.csv", t);
    FILE *f = lf_outdir_create(&rs->out, name, false, rs->err, sizeof rs->err);
    if (!f)
        return 1;
    lf_write_particles_csv(f, rs->particles, n);
    if (lf_outdir_close(&rs->out, f, name, rs->err, sizeof rs->err))
        return 1;

    /* stats.csv last: a row in it means that time's files are all in place. */
    if (write_stats(rs, &st, wall))
        return 1;
    rs->last_out = t;
    progress(rs, &st);
    return 0;
}

/* Advances to t, in fixed pieces of end_s / PROGRESS_CHUNKS so that long runs
 * show progress. The pieces do not depend on timing, so runs stay reproducible.
 * 0, 1 on an error, or -1 when a signal stopped the run at a piece boundary
 * (rs->t_cur then holds the time reached). */
static int advance(run_state *rs, double t, double *last_print)
{
    double chunk = rs->scene.run.end_s / PROGRESS_CHUNKS;
    double cur = rs->t_cur;
    while (cur < t) {
        if (tool_got_signal) {
            rs->t_cur = cur;
            return -1;
        }
        double next = t;
        if (chunk > 0) {
            double b = (floor(cur / chunk * (1 + 1e-12)) + 1) * chunk;
            if (b < t * (1 - 1e-12))
                next = b;
        }
        lf_result r = lf_sim_advance_to(rs->sim, next);
        if (r)
            return lib_fail(rs, r, "simulation");
        tool_flush_pending(&rs->log);
        if (next < t && !rs->quiet && tool_now_s() - *last_print > PROGRESS_EVERY_S) {
            lf_stats st;
            uint32_t n;
            r = lf_sim_read(rs->sim, &st, NULL, 0, &n);
            if (r)
                return lib_fail(rs, r, "reading the simulation state");
            progress(rs, &st);
            *last_print = tool_now_s();
        }
        cur = next; /* not lf_sim_time(): a clock kept in float may stop just short */
    }
    rs->t_cur = cur;
    return 0;
}

/* --profile: the pass table with GPU time per pass, then memory per buffer. */
static void print_profile(run_state *rs)
{
    lf_pass_report p[32];
    uint32_t n = lf_sim_passes(rs->sim, p, 32);
    if (n > 32)
        n = 32;
    double total = 0;
    uint64_t steps = 0;
    for (uint32_t i = 0; i < n; i++) {
        total += p[i].gpu_ms;
        if (p[i].per_step)
            steps = p[i].dispatches / p[i].per_step;
    }
    printf("profile: %llu steps on %s%s\n", (unsigned long long)steps, lf_context_device_name(rs->ctx),
           lf_sim_profiling(rs->sim) ? "" : " (no timestamp support: dispatch counts only)");
    printf("%-18s %9s %12s %12s %10s %7s\n", "pass", "per_step", "dispatches", "gpu_ms", "us/step", "share");
    for (uint32_t i = 0; i < n; i++)
        printf("%-18s %9u %12llu %12.3f %10.2f %6.1f%%\n", p[i].name, p[i].per_step,
               (unsigned long long)p[i].dispatches, p[i].gpu_ms, steps ? 1e3 * p[i].gpu_ms / (double)steps : 0,
               total > 0 ? 100 * p[i].gpu_ms / total : 0);
    printf("%-18s %9s %12s %12.3f %10.2f\n", "total", "", "", total, steps ? 1e3 * total / (double)steps : 0);
    lf_buffer_report b[32];
    uint32_t nb = lf_sim_buffers(rs->sim, b, 32);
    uint64_t bytes = 0;
    printf("%-18s %14s\n", "buffer", "bytes");
    for (uint32_t i = 0; i < nb && i < 32; i++) {
        printf("%-18s %14llu\n", b[i].name, (unsigned long long)b[i].bytes);
        bytes += b[i].bytes;
    }
    printf("%-18s %14llu\n", "total", (unsigned long long)bytes);
    if (!rs->renderer)
        return;
    lf_render_profile rp;
    lf_renderer_profile(rs->renderer, &rp);
    double nf = rp.frames ? (double)rp.frames : 1;
    printf("render: %llu frames of %ux%u (%llu with the glow)\n", (unsigned long long)rp.frames, rs->frame_w, rs->frame_h,
           (unsigned long long)rp.glow_frames);
    printf("%-18s %12s %10s\n", "render pass", "gpu_ms", "ms/frame");
    const char *names[6] = { "surface", "terrain light", "lava edges", "scene", "bloom", rp.glow_frames ? "tonemap+hud" : "hud" };
    double v[6] = { rp.surface_ms, rp.light_ms, rp.edge_ms, rp.scene_ms, rp.bloom_ms, rp.final_ms }, sum = 0;
    for (int k = 0; k < 6; k++) {
        printf("%-18s %12.3f %10.3f\n", names[k], v[k], v[k] / nf);
        sum += v[k];
    }
    printf("%-18s %12.3f %10.3f\n", "total", sum, sum / nf);
}

/* --save-at: the whole state as DIR/state_T.lfstate (docs/FORMATS.md, "Saved states"). */
static int write_state(run_state *rs, double t)
{
    size_t size = 0;
    lf_result r = lf_sim_save_memory(rs->sim, NULL, 0, &size);
    void *buf = r ? NULL : malloc(size);
    if (!r && !buf)
        r = LF_ERROR_OUT_OF_MEMORY;
    if (!r)
        r = lf_sim_save_memory(rs->sim, buf, size, &size);
    if (r) {
        free(buf);
        return lib_fail(rs, r, "saving the state");
    }
    char name[128];
    snprintf(name, sizeof name, "state_%g.lfstate", t);
    FILE *f = lf_outdir_create(&rs->out, name, false, rs->err, sizeof rs->err);
    if (f)
        fwrite(buf, 1, size, f);
    free(buf);
    if (!f || lf_outdir_close(&rs->out, f, name, rs->err, sizeof rs->err))
        return 1;
    if (!rs->quiet)
        fprintf(stderr, "lavaflow: t=%g s: saved the state (%zu bytes) as %s\n", t, size, name);
    return 0;
}

/* ---------------------------------------------------------------- frames */

/* Frame k's time: 0, S, 2S, ... up to end_s, and end_s itself last. */
static int frame_count(const run_state *rs)
{
    double end = rs->scene.run.end_s;
    int n = (int)floor(end / rs->frame_every * (1 + 1e-12)) + 1;
    if ((n - 1) * rs->frame_every < end * (1 - 1e-12))
        n++;
    return n;
}

static double frame_time(const run_state *rs, int k)
{
    double t = k * rs->frame_every;
    return t < rs->scene.run.end_s ? t : rs->scene.run.end_s;
}

/* The whole terrain, seen from the side of the first vent (the flow runs
 * away from the centre, so it faces the camera); --camera YAW,PITCH,ZOOM
 * overrides the angles and moves in ZOOM times closer, towards that vent. */
static void frame_camera(const run_state *rs, lf_camera *cam)
{
    lf_camera_frame_terrain(rs->sim, cam);
    const lf_heightmap *hm = &rs->terrain;
    double cx = cam->target_m[0], cy = cam->target_m[1];
    double vx = cx, vy = cy;
    if (rs->scene.n_vents > 0) {
        vx = rs->scene.vents[0].x_m;
        vy = rs->scene.vents[0].y_m;
        if (hypot(vx - cx, vy - cy) > 0.02 * hypot(hm->nx, hm->ny) * hm->cell_m)
            cam->yaw_deg = atan2(vy - cy, vx - cx) * 180 / 3.14159265358979323846;
    }
    if (!rs->camera_set)
        return;
    cam->yaw_deg = rs->cam_yaw;
    cam->pitch_deg = rs->cam_pitch;
    double f = 1 - 1 / rs->cam_zoom;
    cam->distance_m /= rs->cam_zoom;
    cam->target_m[0] = cx + f * (vx - cx);
    cam->target_m[1] = cy + f * (vy - cy);
    int i = (int)(cam->target_m[0] / hm->cell_m), j = (int)(cam->target_m[1] / hm->cell_m);
    if (i >= 0 && j >= 0 && i < hm->nx && j < hm->ny && isfinite(hm->z[(size_t)j * hm->nx + i]))
        cam->target_m[2] += f * (hm->z[(size_t)j * hm->nx + i] - cam->target_m[2]);
}

/* Renders the simulation as it stands into DIR/frame_NNNNN.png, with two HUD
 * lines: the scene, then t / particles / lava. The counters come from
 * lf_sim_poll (lava from the volume ledger): lf_sim_read would force a full
 * refresh and read-back of the particles for every frame. */
static int write_frame(run_state *rs)
{
    lf_stats st;
    lf_result r = lf_sim_poll(rs->sim, &st);
    if (r)
        return lib_fail(rs, r, "reading the simulation state");
    const char *base = strrchr(rs->scene_path, '/');
    base = base ? base + 1 : rs->scene_path;
    char hud[512], scene_name[201];
    tool_hud_text(scene_name, sizeof scene_name, base);
    snprintf(hud, sizeof hud, "%s\nt = %.1f s   particles = %u   lava = %.4g m3", scene_name, st.t_s, st.particles,
             st.lava_m3);
    lf_camera cam = rs->camera;
    if (rs->camera_auto) {
        if ((r = tool_lava_box(rs->sim, &rs->terrain, rs->thick, rs->lava_box)))
            return lib_fail(rs, r, "reading the lava thickness for --camera auto");
        tool_camera_frame_lava(&rs->scene, &rs->terrain, rs->thick, rs->lava_box, (double)rs->frame_w / rs->frame_h, &cam);
    }
    r = lf_renderer_snapshot(rs->renderer, &(lf_render_desc){ .camera = cam, .view = rs->view, .hud = hud, .no_glow = rs->no_glow,
                                                                 .exposure = rs->exposure, .time = rs->time, .samples = rs->samples,
                                                                 .heat_haze = rs->heat_haze },
                             rs->frame_w, rs->frame_h, rs->rgba);
    if (r)
        return lib_fail(rs, r, "rendering a frame");
    tool_flush_pending(&rs->log);
    char name[64];
    snprintf(name, sizeof name, "frame_%05d.png", rs->n_frames);
    FILE *f = lf_outdir_create(rs->frames, name, false, rs->err, sizeof rs->err);
    if (!f)
        return 1;
    int ok = lf_write_png_rgb(f, rs->rgba, (int)rs->frame_w, (int)rs->frame_h) == LF_SUCCESS;
    if (lf_outdir_close(rs->frames, f, name, rs->err, sizeof rs->err))
        return 1;
    if (!ok) {
        snprintf(rs->err, sizeof rs->err, "%s/%s: PNG encoding failed", rs->frames_dir, name);
        return 1;
    }
    rs->n_frames++;
    return 0;
}

/* True when an executable NAME is on PATH. */
static bool on_path(const char *name)
{
    const char *path = getenv("PATH");
    if (!path)
        return false;
    char buf[LF_PATH_MAX + 64];
    while (*path) {
        size_t n = strcspn(path, ":");
        if (n > 0 && n < LF_PATH_MAX) {
            snprintf(buf, sizeof buf, "%.*s/%s", (int)n, path, name);
            if (access(buf, X_OK) == 0)
                return true;
        }
        path += n;
        if (*path == ':')
            path++;
    }
    return false;
}

/* --video: ffmpeg encodes the committed frames into FILE.partial, renamed to
 * FILE only when it succeeded. */
static int encode_video(run_state *rs)
{
    char pattern[LF_PATH_MAX + 32], partial[LF_PATH_MAX + 16];
    snprintf(pattern, sizeof pattern, "%s/frame_%%05d.png", rs->frames_dir);
    snprintf(partial, sizeof partial, "%s.partial", rs->video);
    char *argv[] = { "ffmpeg", "-y", "-loglevel", "error", "-framerate", VIDEO_FPS, "-i", pattern,
                     "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt", "yuv420p",
                     "-f", "mp4", partial, NULL };
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(rs->err, sizeof rs->err, "--video: cannot start ffmpeg: %s", strerror(errno));
        return 1;
    }
    if (pid == 0) {
        execvp("ffmpeg", argv);
        _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        unlink(partial);
        snprintf(rs->err, sizeof rs->err, "--video: ffmpeg failed (status %d) encoding %s", WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                 pattern);
        return 1;
    }
    if (rename(partial, rs->video) != 0) {
        unlink(partial);
        snprintf(rs->err, sizeof rs->err, "%s: cannot write: %s", rs->video, strerror(errno));
        return 1;
    }
    if (!rs->quiet)
        fprintf(stderr, "lavaflow: encoded %d frames into %s\n", rs->n_frames, rs->video);
    return 0;
}

/* Opens the frame directory (sharing the output's staging when both are one). */
static int open_frames(run_state *rs)
{
    if (rs->scene.run.end_s > 0 && rs->frame_every <= 0)
        rs->frame_every = rs->scene.run.end_s / FRAMES_DEFAULT;
    if (rs->frame_every <= 0)
        rs->frame_every = 1; /* end_s = 0: one frame */
    if (rs->scene.run.end_s / rs->frame_every > 100000) {
        snprintf(rs->err, sizeof rs->err, "--frame-every %g: more than 100000 frames for end_s = %g",
                 rs->frame_every, rs->scene.run.end_s);
        return 1;
    }
    struct stat a, b;
    if (stat(rs->out_dir, &a) == 0 && stat(rs->frames_dir, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
        rs->frames = &rs->out;
        return 0;
    }
    if (lf_outdir_open(&rs->frames_out, rs->frames_dir, rs->err, sizeof rs->err))
        return 1;
    rs->frames = &rs->frames_out;
    tool_signal_dirs[1] = rs->frames;
    return 0;
}

/* A signal stopped the run at rs->t_cur, before output time `next`: the one
 * line that says what DIR holds, and exit status 128 + the signal number. */
static int interrupted(run_state *rs, double next)
{
    int sig = tool_got_signal;
    int n = snprintf(rs->err, sizeof rs->err, "interrupted by %s at t = %g s; ", tool_signal_name(sig), rs->t_cur);
    if (n < 0 || (size_t)n >= sizeof rs->err)
        n = 0;
    if (rs->last_out >= 0)
        snprintf(rs->err + n, sizeof rs->err - (size_t)n, "outputs up to t = %g s are complete in %s", rs->last_out,
                 rs->out_dir);
    else
        snprintf(rs->err + n, sizeof rs->err - (size_t)n, "no output time reached (the first is t = %g s), none written to %s",
                 next, rs->out_dir);
    if (rs->frames_dir) {
        size_t m = strlen(rs->err);
        snprintf(rs->err + m, sizeof rs->err - m, "; %d frame%s in %s", rs->n_frames, rs->n_frames == 1 ? "" : "s",
                 rs->frames_dir);
    }
    return 128 + sig;
}

static int run(run_state *rs)
{
    tool_catch_signals();
    if (tool_load_scene(rs->scene_path, rs->sets, rs->n_sets, &rs->scene, &rs->terrain, rs->err, sizeof rs->err))
        return 1;
    if (rs->n_save && rs->save_at[rs->n_save - 1] > rs->scene.run.end_s) {
        snprintf(rs->err, sizeof rs->err, "--save-at %g: after the end of the run (run.end_s = %g)", rs->save_at[rs->n_save - 1],
                 rs->scene.run.end_s);
        return 1;
    }
    rs->times = output_times(&rs->scene.run, &rs->n_times);
    size_t cells = (size_t)rs->terrain.nx * (size_t)rs->terrain.ny;
    rs->grid = malloc(cells * sizeof *rs->grid);
    if (!rs->times || !rs->grid) {
        snprintf(rs->err, sizeof rs->err, "out of memory");
        return 1;
    }

    if (lf_outdir_open(&rs->out, rs->out_dir, rs->err, sizeof rs->err))
        return 1;
    tool_signal_dirs[0] = &rs->out;
    if (rs->frames_dir && open_frames(rs))
        return 1;

    lf_context_desc cd = {.log = tool_log_cb, .log_user = &rs->log, .log_level = LF_LOG_WARN};
    tool_context_env(&cd);
    tool_lavapipe_threads();
    lf_result r = lf_context_create(&cd, &rs->ctx);
    if (r)
        return lib_fail(rs, r, "Vulkan");
    tool_flush_pending(&rs->log);
    r = lf_sim_create(rs->ctx,
                      &(lf_sim_desc){.scene = &rs->scene, .terrain = &rs->terrain, .profile = rs->profile,
                                     .full_barriers = tool_env_true("LAVAFLOW_FULL_BARRIERS")},
                      &rs->sim);
    if (r)
        return lib_fail(rs, r, "creating the simulation");
    tool_flush_pending(&rs->log);
    if (rs->resume) {
        if ((r = lf_sim_load(rs->sim, rs->resume)))
            return lib_fail(rs, r, "--resume");
        rs->t_cur = lf_sim_time_reached(rs->sim);
        if (!rs->quiet)
            fprintf(stderr, "lavaflow: resumed from %s at t=%g s\n", rs->resume, rs->t_cur);
    }
    if (!rs->quiet)
        fprintf(stderr, "lavaflow: %s on %s, terrain %d x %d cells of %g m, %d vent%s\n",
                rs->scene_path, lf_context_device_name(rs->ctx), rs->terrain.nx, rs->terrain.ny,
                rs->terrain.cell_m, rs->scene.n_vents, rs->scene.n_vents == 1 ? "" : "s");

    if (rs->frames_dir) {
        r = lf_renderer_create(&(lf_renderer_desc){ .sim = rs->sim, .profile = rs->profile }, &rs->renderer);
        if (r)
            return lib_fail(rs, r, "--frames: creating the renderer");
        frame_camera(rs, &rs->camera);
        rs->rgba = malloc((size_t)rs->frame_w * rs->frame_h * 4);
        rs->lava_box[0] = 1, rs->lava_box[2] = 0; /* empty */
        if (rs->camera_auto)
            rs->thick = malloc(sizeof(float) * (size_t)rs->terrain.nx * rs->terrain.ny);
        if (!rs->rgba || (rs->camera_auto && !rs->thick)) {
            snprintf(rs->err, sizeof rs->err, "--size %ux%u: out of memory", rs->frame_w, rs->frame_h);
            return 1;
        }
        tool_flush_pending(&rs->log);
    }

    rs->last_out = -1;
    rs->wall0 = tool_now_s();
    double last_print = rs->wall0;
    /* output, frame and save times, in order; a time that is several does
     * each (output, frame, then save); after --resume, those past its time */
    int n_frames = rs->frames_dir ? frame_count(rs) : 0;
    int i = 0, k = 0, s = 0;
    if (rs->resume) {
        double t0 = rs->t_cur;
        while (i < rs->n_times && rs->times[i] <= t0)
            i++;
        while (k < n_frames && frame_time(rs, k) <= t0)
            k++;
        while (s < rs->n_save && rs->save_at[s] <= t0)
            s++;
    }
    while (i < rs->n_times || k < n_frames || s < rs->n_save) {
        double to = i < rs->n_times ? rs->times[i] : INFINITY;
        double tf = k < n_frames ? frame_time(rs, k) : INFINITY;
        double ts = s < rs->n_save ? rs->save_at[s] : INFINITY;
        double t = fmin(fmin(to, tf), ts);
        int a = advance(rs, t, &last_print);
        if (a < 0)
            return interrupted(rs, i < rs->n_times ? rs->times[i] : rs->scene.run.end_s);
        if (a)
            return 1;
        if (to == t) {
            if (write_output(rs, t))
                return 1;
            last_print = tool_now_s();
            i++;
        }
        if (tf == t) {
            if (write_frame(rs))
                return 1;
            k++;
        }
        if (ts == t) {
            if (write_state(rs, t))
                return 1;
            s++;
        }
    }
    if ((rs->scene.effects.solidify || rs->scene.n_edits > 0) && write_final_terrain(rs))
        return 1;
    if (rs->scene.hazard.outputs && write_hazard(rs))
        return 1;
    if (rs->profile)
        print_profile(rs);

    uint32_t vmsgs = lf_context_validation_messages(rs->ctx);
    if (vmsgs)
        fprintf(stderr, "lavaflow: warning: %u Vulkan validation messages\n", vmsgs);
    tool_signal_dirs[0] = NULL;
    lf_outdir_finish(&rs->out, &rs->n_written);
    if (rs->frames == &rs->frames_out) {
        tool_signal_dirs[1] = NULL;
        lf_outdir_finish(&rs->frames_out, NULL);
    }
    if (!rs->quiet) {
        char *full = realpath(rs->out_dir, NULL);
        fprintf(stderr, "lavaflow: wrote %d files to %s\n", rs->n_written,
                full ? full : rs->out_dir);
        free(full);
        if (rs->frames_dir) {
            full = realpath(rs->frames_dir, NULL);
            fprintf(stderr, "lavaflow: wrote %d frames (%ux%u, every %g s) to %s\n", rs->n_frames, rs->frame_w,
                    rs->frame_h, rs->frame_every, full ? full : rs->frames_dir);
            free(full);
        }
    }
    if (rs->video)
        return encode_video(rs);
    return 0;
}

static void run_cleanup(run_state *rs)
{
    tool_signal_dirs[0] = NULL;
    tool_signal_dirs[1] = NULL;
    lf_outdir_abort(&rs->frames_out); /* no-op after lf_outdir_finish, or when never opened */
    lf_outdir_abort(&rs->out);        /* keeps the files written; removes DIR only if empty and ours */
    lf_renderer_destroy(&rs->renderer);
    free(rs->rgba);
    free(rs->thick);
    lf_sim_destroy(&rs->sim);
    lf_context_destroy(&rs->ctx);
    lf_heightmap_free(&rs->terrain);
    free(rs->times);
    free(rs->particles);
    free(rs->grid);
    free(rs->stats_text);
}

/* ---------------------------------------------------------------- main */

int main(int argc, char **argv)
{
    if (argc < 2)
        return usage_error("%s", "missing command");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("lavaflow %d.%d.%d\n", LF_VERSION_MAJOR, LF_VERSION_MINOR, LF_VERSION_PATCH);
        printf("gdal: %s\n", lf_have_gdal() ? "yes" : "no");
        return 0;
    }
    if (!strcmp(argv[1], "ensemble"))
        return lavaflow_ensemble(argc, argv);
    if (!strcmp(argv[1], "render-map"))
        return lavaflow_render_map(argc, argv);
    if (!strcmp(argv[1], "compare"))
        return lavaflow_compare(argc, argv);
    if (strcmp(argv[1], "run"))
        return usage_error("unknown command '%s'", argv[1]);

    static run_state rs; /* large (the scene); static keeps it off the stack */
    rs.log.prefix = "lavaflow";
    rs.sets = calloc((size_t)argc, sizeof *rs.sets);
    rs.save_at = calloc((size_t)argc, sizeof *rs.save_at);
    if (!rs.sets || !rs.save_at) {
        fputs("lavaflow: out of memory\n", stderr);
        return 1;
    }
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *v;
        int m;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage_text, stdout);
            free(rs.sets);
            return 0;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            rs.quiet = true;
        } else if (!strcmp(a, "--profile")) {
            rs.profile = true;
        } else if (!strcmp(a, "--no-glow")) {
            rs.no_glow = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--out", &v)) != 0) {
            if (m < 0 || !v[0])
                return usage_error("%s needs a directory", "--out");
            rs.out_dir = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--set", &v)) != 0) {
            if (m < 0 || !v[0])
                return usage_error("%s needs SECTION.KEY=VALUE", "--set");
            rs.sets[rs.n_sets++] = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--frames", &v)) != 0) {
            if (m < 0 || !v[0])
                return usage_error("%s needs a directory", "--frames");
            rs.frames_dir = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--frame-every", &v)) != 0) {
            char *end = NULL;
            double s = m < 0 ? 0 : strtod(v, &end);
            if (m < 0 || end == v || *end || !(s > 0) || !isfinite(s))
                return usage_error("--frame-every needs a positive number of seconds, not '%s'", m < 0 ? "" : v);
            rs.frame_every = s;
        } else if ((m = tool_option_value(argc, argv, &i, "--exposure", &v)) != 0) {
            char *end = NULL;
            double s = m < 0 ? 0 : strtod(v, &end);
            if (m < 0 || end == v || *end || !(s > 0) || !isfinite(s) || s > 1e6)
                return usage_error("--exposure needs a positive number, not '%s'", m < 0 ? "" : v);
            rs.exposure = (float)s;
        } else if ((m = tool_option_value(argc, argv, &i, "--heat-haze", &v)) != 0) {
            char *end = NULL;
            double s = m < 0 ? -1 : strtod(v, &end);
            if (m < 0 || end == v || *end || !(s >= 0 && s <= 16))
                return usage_error("--heat-haze needs a number of pixels from 0 to 16, not '%s'", m < 0 ? "" : v);
            rs.heat_haze = (float)s;
        } else if ((m = tool_option_value(argc, argv, &i, "--samples", &v)) != 0) {
            if (m < 0 || (strcmp(v, "1") && strcmp(v, "4")))
                return usage_error("--samples needs 1 or 4, not '%s'", m < 0 ? "" : v);
            rs.samples = (uint32_t)atoi(v);
        } else if ((m = tool_option_value(argc, argv, &i, "--time", &v)) != 0) {
            if (!tool_parse_time(m > 0 ? v : NULL, &rs.time))
                return usage_error("--time needs day or night, not '%s'", m < 0 ? "" : v);
        } else if ((m = tool_option_value(argc, argv, &i, "--size", &v)) != 0) {
            if (m < 0 || !tool_parse_size(v, 1, FRAME_MAX_SIDE, &rs.frame_w, &rs.frame_h))
                return usage_error("--size needs WxH, each 1..16384 pixels, not '%s'", m < 0 ? "" : v);
        } else if ((m = tool_option_value(argc, argv, &i, "--view", &v)) != 0) {
            static const char *views[] = { "auto", "temperature", "thickness", "particles" };
            int found = -1;
            for (int k = 0; k < 4 && m > 0; k++)
                if (!strcmp(v, views[k]))
                    found = k;
            if (found < 0)
                return usage_error("--view needs auto, temperature, thickness or particles, not '%s'", m < 0 ? "" : v);
            rs.view = (lf_view)found;
            rs.view_set = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--camera", &v)) != 0 && m > 0 && !strcmp(v, "auto")) {
            rs.camera_auto = true;
        } else if (m != 0) {
            if (m < 0 || !tool_parse_camera(v, &rs.cam_yaw, &rs.cam_pitch, &rs.cam_zoom))
                return usage_error("--camera needs auto or YAW,PITCH[,ZOOM] (degrees; 0 < PITCH < 90; ZOOM 1..1000), "
                                   "not '%s'",
                                   m < 0 ? "" : v);
            rs.camera_set = true;
        } else if ((m = tool_option_value(argc, argv, &i, "--save-at", &v)) != 0) {
            char *end = NULL;
            double s = m < 0 ? 0 : strtod(v, &end);
            if (m < 0 || end == v || *end || !(s >= 0) || !isfinite(s))
                return usage_error("--save-at needs a simulated time in seconds (>= 0), not '%s'", m < 0 ? "" : v);
            rs.save_at[rs.n_save++] = s;
        } else if ((m = tool_option_value(argc, argv, &i, "--resume", &v)) != 0) {
            if (m < 0 || !v[0])
                return usage_error("%s needs a saved state file", "--resume");
            rs.resume = v;
        } else if ((m = tool_option_value(argc, argv, &i, "--video", &v)) != 0) {
            if (m < 0 || !v[0])
                return usage_error("%s needs a file name", "--video");
            rs.video = v;
        } else if (a[0] == '-' && a[1]) {
            return usage_error("unknown option '%s'", a);
        } else if (!rs.scene_path) {
            rs.scene_path = a;
        } else {
            return usage_error("unexpected argument '%s'", a);
        }
    }
    if (!rs.scene_path)
        return usage_error("%s", "run: missing SCENE.ini");
    if (!rs.frames_dir && (rs.video || rs.frame_every > 0 || rs.frame_w || rs.view_set || rs.camera_set || rs.camera_auto))
        return usage_error("%s", "--video, --frame-every, --size, --view and --camera need --frames DIR");
    if (!rs.frame_w) {
        rs.frame_w = 960;
        rs.frame_h = 540;
    }
    if (rs.video && !on_path("ffmpeg")) {
        fputs("lavaflow: --video: ffmpeg not found on PATH (install ffmpeg, or leave out --video)\n", stderr);
        free(rs.sets);
        return 1;
    }

    char out_buf[LF_PATH_MAX];
    if (!rs.out_dir) {
        default_out_dir(rs.scene_path, out_buf, sizeof out_buf);
        rs.out_dir = out_buf;
    }

    qsort(rs.save_at, (size_t)rs.n_save, sizeof *rs.save_at, cmp_double);
    int status = run(&rs);
    rs.log.silent = status != 0;
    run_cleanup(&rs);
    if (status)
        fprintf(stderr, "lavaflow: %s\n", rs.err[0] ? rs.err : "failed");
    free(rs.sets);
    free(rs.save_at);
    return status;
}
