/*
 * Unit tests of src/io: the scene parser and validator, the terrain builders
 * and loaders (PNG, ESRI ASCII grid), the output directory, and the names
 * that VK_CHECK gives VkResults.
 * Needs no GPU. Every file it writes lives in a fresh mkdtemp directory.
 */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lavaflow/lavaflow.h"
#include "output.h"
#include "vk/vk.h"
#include "io/scene.h"
#include "util.h"
#include "testutil.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#endif
#include "stb_image_write.h"
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

static char tmp[256];
static char err[2048];

/* ---------------------------------------------------------------- helpers */

static const char *tpath(const char *name)
{
    static char buf[8][512];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmp, name);
    return buf[k];
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    REQUIRE(f != NULL);
    if (!f)
        return;
    fputs(text, f);
    fclose(f);
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    REQUIRE(f != NULL);
    if (!f)
        return;
    fwrite(data, 1, n, f);
    fclose(f);
}

static bool exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void remove_tree(const char *path)
{
    DIR *d = opendir(path);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
                continue;
            char sub[1024];
            snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
            remove_tree(sub);
        }
        closedir(d);
        rmdir(path);
    } else {
        unlink(path);
    }
}

static int count_entries(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

/* Loads a scene from text (NULL: no file), returning the result; err has the message. */
static lf_result load_text(lf_scene *s, const char *text, const char *const *ov, int n_ov)
{
    const char *path = NULL;
    if (text) {
        path = tpath("scene.ini");
        write_text(path, text);
    }
    err[0] = '\0';
    return lf_scene_load(s, path, ov, n_ov, err, sizeof err);
}

#define REQUIRE_ERR(call, code, substring)                                          \
    do {                                                                            \
        lf_result r_ = (call);                                                      \
        REQUIRE(r_ == (code));                                                      \
        if (!strstr(err, substring)) {                                              \
            lf_test_failures++;                                                     \
            fprintf(stderr, "%s:%d: FAILED: error '%s' lacks '%s'\n", __FILE__,     \
                    __LINE__, err, substring);                                      \
        }                                                                           \
        REQUIRE(!strchr(err, '\n'));                                                \
    } while (0)

/* ---------------------------------------------------------------- minimal PNG writer */

/* stb_image_write has no 16-bit PNG, so this writes one with stored (uncompressed)
 * deflate blocks: enough for a loader test. */
static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* the chunks through tools/output.c's writer (its CRC-32 is checked against
 * the standard's check value in main) */

/* channels 1 (grey) or 3 (RGB); bits 8 or 16; samples row 0 first (north). */
static void write_png(const char *path, int w, int h, int channels, int bits,
                      const uint16_t *samples)
{
    FILE *f = fopen(path, "wb");
    REQUIRE(f != NULL);
    if (!f)
        return;
    fwrite("\x89PNG\r\n\x1a\n", 1, 8, f);
    unsigned char ihdr[13];
    put32(ihdr, (uint32_t)w);
    put32(ihdr + 4, (uint32_t)h);
    ihdr[8] = (unsigned char)bits;
    ihdr[9] = channels == 1 ? 0 : 2;
    ihdr[10] = ihdr[11] = ihdr[12] = 0;
    lf_png_chunk(f, "IHDR", ihdr, 13);

    size_t bps = (size_t)bits / 8, row = 1 + (size_t)w * channels * bps;
    size_t raw_n = row * (size_t)h;
    unsigned char *raw = malloc(raw_n);
    for (int y = 0; y < h; y++) {
        unsigned char *r = raw + (size_t)y * row;
        r[0] = 0; /* filter: none */
        for (int k = 0; k < w * channels; k++) {
            uint16_t v = samples[(size_t)y * w * channels + k];
            if (bps == 2) {
                r[1 + 2 * k] = (unsigned char)(v >> 8);
                r[2 + 2 * k] = (unsigned char)v;
            } else {
                r[1 + k] = (unsigned char)v;
            }
        }
    }
    /* zlib: header, stored blocks of <= 65535 bytes, adler32 */
    size_t nblocks = raw_n / 65535 + 1;
    size_t z_n = 2 + raw_n + 5 * nblocks + 4;
    unsigned char *z = malloc(z_n), *q = z;
    *q++ = 0x78;
    *q++ = 0x01;
    uint32_t a = 1, b = 0;
    for (size_t off = 0, blk = 0; blk < nblocks; blk++) {
        size_t n = raw_n - off > 65535 ? 65535 : raw_n - off;
        *q++ = blk + 1 == nblocks ? 1 : 0;
        *q++ = (unsigned char)n;
        *q++ = (unsigned char)(n >> 8);
        *q++ = (unsigned char)~n;
        *q++ = (unsigned char)(~n >> 8);
        memcpy(q, raw + off, n);
        for (size_t i = 0; i < n; i++) {
            a = (a + raw[off + i]) % 65521;
            b = (b + a) % 65521;
        }
        q += n;
        off += n;
    }
    put32(q, (b << 16) | a);
    q += 4;
    lf_png_chunk(f, "IDAT", z, (uint32_t)(q - z));
    lf_png_chunk(f, "IEND", NULL, 0);
    fclose(f);
    free(raw);
    free(z);
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)len + 1);
    *n = fread(buf, 1, (size_t)len, f);
    buf[*n] = 0;
    fclose(f);
    return buf;
}

/* ---------------------------------------------------------------- scene tests */

static void test_defaults(void)
{
    lf_scene s;
    REQUIRE(load_text(&s, NULL, NULL, 0) == LF_SUCCESS);
    REQUIRE(s.n_vents == 0);
    REQUIRE(s.terrain.source == LF_TERRAIN_VOLCANO);
    REQUIRE_FEQ(s.terrain.size_m[0], 400, 0);
    REQUIRE_FEQ(s.terrain.size_m[1], 400, 0);
    REQUIRE_FEQ(s.terrain.cell_m, 1, 0);
    REQUIRE_FEQ(s.terrain.elevation_unit_m, 1, 0);
    REQUIRE(s.lava.viscosity_model == LF_VISCOSITY_CONSTANT);
    REQUIRE_FEQ(s.lava.density_kgm3, 2700, 0);
    REQUIRE_FEQ(s.lava.viscosity_pas, 1000, 0);
    REQUIRE_FEQ(s.lava.viscosity_b_per_k, 0.04, 0);
    REQUIRE_FEQ(s.lava.vft_a, -4.7, 0);
    REQUIRE_FEQ(s.lava.vft_b, 5429.7, 0);
    REQUIRE_FEQ(s.lava.vft_c, 595.5, 0);
    REQUIRE_FEQ(s.lava.viscosity_max_pas, 1e9, 0);
    REQUIRE_FEQ(s.thermal.ambient_k, 300, 0);
    REQUIRE_FEQ(s.thermal.ground_k, 300, 0);
    REQUIRE_FEQ(s.thermal.specific_heat_jkgk, 1150, 0);
    REQUIRE_FEQ(s.thermal.emissivity, 0.95, 0);
    REQUIRE_FEQ(s.thermal.convection_wm2k, 20, 0);
    REQUIRE_FEQ(s.thermal.ground_conductivity_wmk, 2, 0);
    REQUIRE_FEQ(s.thermal.solidus_k, 1270, 0);
    REQUIRE_FEQ(s.numerics.particle_spacing_m, 1, 0);
    REQUIRE_FEQ(s.numerics.particle_height_m, 1, 0);
    REQUIRE_FEQ(s.numerics.kernel_radius_factor, 2, 0);
    REQUIRE_FEQ(s.numerics.kernel_growth_max, 8, 0);
    REQUIRE(s.numerics.velocity_model == LF_VELOCITY_GREEN);
    REQUIRE_FEQ(s.numerics.shape_factor, 2.5, 0);
    REQUIRE_FEQ(s.numerics.cfl, 0.25, 0);
    REQUIRE_FEQ(s.numerics.max_dt_s, 10, 0);
    REQUIRE(s.numerics.max_particles == 1000000);
    REQUIRE(!s.effects.thermal && !s.effects.solidify);
    REQUIRE_FEQ(s.run.end_s, 3600, 0);
    REQUIRE(s.run.n_output_times == 3);
    REQUIRE_FEQ(s.run.output_times_s[0], 600, 0);
    REQUIRE_FEQ(s.run.output_times_s[1], 1800, 0);
    REQUIRE_FEQ(s.run.output_times_s[2], 3600, 0);
    REQUIRE_FEQ(s.run.output_every_s, 0, 0);
    /* The defaults and a default vent form a valid scene. */
    const char *ov[] = {"vent.rate_m3s=1"};
    REQUIRE(load_text(&s, NULL, ov, 1) == LF_SUCCESS);
    REQUIRE(s.n_vents == 1);
    REQUIRE_FEQ(s.vents[0].x_m, 200, 0);
    REQUIRE_FEQ(s.vents[0].y_m, 200, 0);
    REQUIRE_FEQ(s.vents[0].radius_m, 5, 0);
    REQUIRE_FEQ(s.vents[0].temperature_k, 1420, 0);
    REQUIRE(isinf(s.vents[0].stop_s));
    REQUIRE(lf_scene_validate(&s, "x.ini", err, sizeof err) == LF_SUCCESS);
}

static void test_every_key(void)
{
    const char *text =
        "\xEF\xBB\xBF# a full scene\r\n"
        "[terrain]\n"
        "source = plane   ; inline comment\n"
        "size_m = 300 200\n"
        "cell_m = 2.0\n"
        "slope_deg = 5\n"
        "downhill_azimuth_deg = 90  # another comment\n"
        "elevation_unit_m = 0.5\n"
        "elevation_offset_m = -3\n"
        "\n"
        "[vent]\n"
        "x_m = 100\n"
        "y_m = 50\n"
        "radius_m = 3\n"
        "volume_m3 = 20\n"
        "rate_m3s = 1.5\n"
        "rate_table = 0:5, 600 : 2,3600:0\n"
        "start_s = 10\n"
        "stop_s = inf\n"
        "temperature_k = 1400\n"
        "[vent crater]\n"
        "x_m = 150\n"
        "stop_s = 900\n"
        "[ vent  flank-2 ]\n"
        "y_m = 20\n"
        "[lava]\n"
        "density_kgm3 = 2500\n"
        "viscosity_model = vft\n"
        "viscosity_pas = 2e3\n"
        "viscosity_b_per_k = 0.02\n"
        "vft_a = -4\n"
        "vft_b = 5000\n"
        "vft_c = 600\n"
        "viscosity_max_pas = 1e8\n"
        "yield_strength_pa = 100\n"
        "[thermal]\n"
        "ambient_k = 290\n"
        "ground_k = 280\n"
        "specific_heat_jkgk = 1200\n"
        "emissivity = 0.9\n"
        "convection_wm2k = 10\n"
        "ground_conductivity_wmk = 1.5\n"
        "solidus_k = 1200\n"
        "[numerics]\n"
        "particle_spacing_m = 0.5\n"
        "particle_height_m = 0.25\n"
        "kernel_radius_factor = 1.5\n"
        "kernel_growth_max = 3\n"
        "velocity_model = green_series\n"
        "shape_factor = 3\n"
        "cfl = 0.5\n"
        "max_dt_s = 2\n"
        "max_particles = 5000\n"
        "[effects]\n"
        "thermal = on\n"
        "solidify = yes\n"
        "[run]\n"
        "end_s = 1200\n"
        "output_times_s = 0, 60.5,1200\n";
    lf_scene s;
    REQUIRE(load_text(&s, text, NULL, 0) == LF_SUCCESS);
    if (err[0])
        fprintf(stderr, "  (%s)\n", err);
    REQUIRE(s.terrain.source == LF_TERRAIN_PLANE);
    REQUIRE_FEQ(s.terrain.size_m[0], 300, 0);
    REQUIRE_FEQ(s.terrain.size_m[1], 200, 0);
    REQUIRE_FEQ(s.terrain.cell_m, 2, 0);
    REQUIRE_FEQ(s.terrain.slope_deg, 5, 0);
    REQUIRE_FEQ(s.terrain.downhill_azimuth_deg, 90, 0);
    REQUIRE_FEQ(s.terrain.elevation_unit_m, 0.5, 0);
    REQUIRE_FEQ(s.terrain.elevation_offset_m, -3, 0);
    REQUIRE(s.n_vents == 3);
    const lf_vent_desc *v = &s.vents[0];
    REQUIRE(!strcmp(v->name, ""));
    REQUIRE_FEQ(v->x_m, 100, 0);
    REQUIRE_FEQ(v->y_m, 50, 0);
    REQUIRE_FEQ(v->radius_m, 3, 0);
    REQUIRE_FEQ(v->volume_m3, 20, 0);
    REQUIRE_FEQ(v->rate_m3s, 1.5, 0);
    REQUIRE(v->n_rate_points == 3);
    REQUIRE_FEQ(v->rate_t_s[1], 600, 0);
    REQUIRE_FEQ(v->rate_q_m3s[1], 2, 0);
    REQUIRE_FEQ(v->rate_t_s[2], 3600, 0);
    REQUIRE_FEQ(v->rate_q_m3s[2], 0, 0);
    REQUIRE_FEQ(v->start_s, 10, 0);
    REQUIRE(isinf(v->stop_s));
    REQUIRE_FEQ(v->temperature_k, 1400, 0);
    REQUIRE(!strcmp(s.vents[1].name, "crater"));
    REQUIRE_FEQ(s.vents[1].x_m, 150, 0);
    REQUIRE_FEQ(s.vents[1].y_m, 200, 0); /* default */
    REQUIRE_FEQ(s.vents[1].stop_s, 900, 0);
    REQUIRE(!strcmp(s.vents[2].name, "flank-2"));
    REQUIRE_FEQ(s.vents[2].y_m, 20, 0);
    REQUIRE_FEQ(s.lava.density_kgm3, 2500, 0);
    REQUIRE(s.lava.viscosity_model == LF_VISCOSITY_VFT);
    REQUIRE_FEQ(s.lava.viscosity_pas, 2000, 0);
    REQUIRE_FEQ(s.lava.viscosity_b_per_k, 0.02, 0);
    REQUIRE_FEQ(s.lava.vft_a, -4, 0);
    REQUIRE_FEQ(s.lava.vft_b, 5000, 0);
    REQUIRE_FEQ(s.lava.vft_c, 600, 0);
    REQUIRE_FEQ(s.lava.viscosity_max_pas, 1e8, 0);
    REQUIRE_FEQ(s.lava.yield_strength_pa, 100, 0);
    REQUIRE_FEQ(s.thermal.ambient_k, 290, 0);
    REQUIRE_FEQ(s.thermal.ground_k, 280, 0);
    REQUIRE_FEQ(s.thermal.specific_heat_jkgk, 1200, 0);
    REQUIRE_FEQ(s.thermal.emissivity, 0.9, 0);
    REQUIRE_FEQ(s.thermal.convection_wm2k, 10, 0);
    REQUIRE_FEQ(s.thermal.ground_conductivity_wmk, 1.5, 0);
    REQUIRE_FEQ(s.thermal.solidus_k, 1200, 0);
    REQUIRE_FEQ(s.numerics.particle_spacing_m, 0.5, 0);
    REQUIRE_FEQ(s.numerics.particle_height_m, 0.25, 0);
    REQUIRE_FEQ(s.numerics.kernel_radius_factor, 1.5, 0);
    REQUIRE_FEQ(s.numerics.kernel_growth_max, 3, 0);
    REQUIRE(s.numerics.velocity_model == LF_VELOCITY_GREEN_SERIES);
    REQUIRE_FEQ(s.numerics.shape_factor, 3, 0);
    REQUIRE_FEQ(s.numerics.cfl, 0.5, 0);
    REQUIRE_FEQ(s.numerics.max_dt_s, 2, 0);
    REQUIRE(s.numerics.max_particles == 5000);
    REQUIRE(s.effects.thermal && s.effects.solidify);
    REQUIRE_FEQ(s.run.end_s, 1200, 0);
    REQUIRE(s.run.n_output_times == 3);
    REQUIRE_FEQ(s.run.output_times_s[0], 0, 0);
    REQUIRE_FEQ(s.run.output_times_s[1], 60.5, 0);
    REQUIRE_FEQ(s.run.output_times_s[2], 1200, 0);
    REQUIRE(lf_scene_validate(&s, "full.ini", err, sizeof err) == LF_SUCCESS);
    if (err[0])
        fprintf(stderr, "  (%s)\n", err);

    /* Enum spellings and booleans. */
    const char *t2 = "[lava]\nviscosity_model = exponential\n[numerics]\nvelocity_model = local\n"
                     "[effects]\nthermal = TRUE\nsolidify = 0\n[run]\noutput_every_s = 600\n";
    REQUIRE(load_text(&s, t2, NULL, 0) == LF_SUCCESS);
    REQUIRE(s.lava.viscosity_model == LF_VISCOSITY_EXPONENTIAL);
    REQUIRE(s.numerics.velocity_model == LF_VELOCITY_LOCAL);
    REQUIRE(s.effects.thermal && !s.effects.solidify);
    REQUIRE_FEQ(s.run.output_every_s, 600, 0);
    const char *t3 = "[numerics]\nvelocity_model = explicit\n[terrain]\nsource = flat\nsize_m = 50\n";
    REQUIRE(load_text(&s, t3, NULL, 0) == LF_SUCCESS);
    REQUIRE(s.numerics.velocity_model == LF_VELOCITY_EXPLICIT);
    REQUIRE(s.terrain.source == LF_TERRAIN_FLAT);
    REQUIRE_FEQ(s.terrain.size_m[1], 50, 0); /* one number: square */
}

static void test_paths_and_derived(void)
{
    lf_scene s;
    char sub[600], scene[700];
    snprintf(sub, sizeof sub, "%s/sub", tmp);
    mkdir(sub, 0777);
    snprintf(scene, sizeof scene, "%s/scene.ini", sub);
    write_text(scene, "[terrain]\nsource = dem.png\n");
    REQUIRE(lf_scene_load(&s, scene, NULL, 0, err, sizeof err) == LF_SUCCESS);
    REQUIRE(s.terrain.source == LF_TERRAIN_FILE);
    char want[800];
    snprintf(want, sizeof want, "%s/dem.png", sub);
    REQUIRE(!strcmp(s.terrain.path, want));
    /* Not given: 0 = from the sidecar, else 1. */
    REQUIRE_FEQ(s.terrain.cell_m, 0, 0);
    REQUIRE_FEQ(s.terrain.elevation_unit_m, 0, 0);

    write_text(scene, "[terrain]\nsource = \"/abs/dem.ASC\"\ncell_m = 2\n");
    REQUIRE(lf_scene_load(&s, scene, NULL, 0, err, sizeof err) == LF_SUCCESS);
    REQUIRE(!strcmp(s.terrain.path, "/abs/dem.ASC"));
    REQUIRE_FEQ(s.terrain.cell_m, 2, 0);

    /* --set paths stay relative to the cwd. */
    const char *ov[] = {"terrain.source=rel/x.asc"};
    REQUIRE(lf_scene_load(&s, scene, ov, 1, err, sizeof err) == LF_SUCCESS);
    REQUIRE(!strcmp(s.terrain.path, "rel/x.asc"));

    /* end_s alone keeps the default times below it, plus end_s. */
    REQUIRE(load_text(&s, "[run]\nend_s = 2000\n", NULL, 0) == LF_SUCCESS);
    REQUIRE(s.run.n_output_times == 3);
    REQUIRE_FEQ(s.run.output_times_s[1], 1800, 0);
    REQUIRE_FEQ(s.run.output_times_s[2], 2000, 0);
    REQUIRE(load_text(&s, "[run]\nend_s = 100\n", NULL, 0) == LF_SUCCESS);
    REQUIRE(s.run.n_output_times == 1);
    REQUIRE_FEQ(s.run.output_times_s[0], 100, 0);
    /* A later explicit list replaces output_every_s. */
    const char *ov2[] = {"run.output_times_s=5,10", "run.end_s=10"};
    REQUIRE(load_text(&s, "[run]\noutput_every_s = 3\n", ov2, 2) == LF_SUCCESS);
    REQUIRE_FEQ(s.run.output_every_s, 0, 0);
    REQUIRE(s.run.n_output_times == 2);
}

static void test_overrides(void)
{
    lf_scene s;
    const char *text = "[vent]\nrate_m3s = 1\n[vent crater]\nx_m = 10\n";
    const char *ov[] = {
        "vent.rate_m3s=2",          "vent.crater.x_m = 20", "numerics.velocity_model=local",
        "terrain.source=flat",      "vent.flank.y_m=7",     "effects.thermal=on",
        "lava.viscosity_pas=1e4",
    };
    REQUIRE(load_text(&s, text, ov, (int)(sizeof ov / sizeof ov[0])) == LF_SUCCESS);
    REQUIRE(s.n_vents == 3);
    REQUIRE_FEQ(s.vents[0].rate_m3s, 2, 0);
    REQUIRE_FEQ(s.vents[1].x_m, 20, 0);
    REQUIRE(!strcmp(s.vents[2].name, "flank"));
    REQUIRE_FEQ(s.vents[2].y_m, 7, 0);
    REQUIRE_FEQ(s.vents[2].x_m, 200, 0);
    REQUIRE(s.numerics.velocity_model == LF_VELOCITY_LOCAL);
    REQUIRE(s.terrain.source == LF_TERRAIN_FLAT);
    REQUIRE(s.effects.thermal);
    REQUIRE_FEQ(s.lava.viscosity_pas, 1e4, 0);

    /* Override errors name --set section.key. */
    const char *bad1[] = {"lava.viscosity_pas=abc"};
    REQUIRE_ERR(load_text(&s, text, bad1, 1), LF_ERROR_PARSE,
                "--set lava.viscosity_pas: not a number: 'abc'");
    const char *bad2[] = {"lava.nosuch=1"};
    REQUIRE_ERR(load_text(&s, NULL, bad2, 1), LF_ERROR_PARSE, "--set lava.nosuch: unknown key");
    const char *bad3[] = {"nosuch.key=1"};
    REQUIRE_ERR(load_text(&s, NULL, bad3, 1), LF_ERROR_PARSE, "--set nosuch.key: unknown section");
    const char *bad4[] = {"lava.viscosity_pas"};
    REQUIRE_ERR(load_text(&s, NULL, bad4, 1), LF_ERROR_PARSE, "expected SECTION.KEY=VALUE");
    const char *bad5[] = {"lava.a.b=1"};
    REQUIRE_ERR(load_text(&s, NULL, bad5, 1), LF_ERROR_PARSE, "--set lava.a.b");
    const char *bad6[] = {"viscosity=1"};
    REQUIRE_ERR(load_text(&s, NULL, bad6, 1), LF_ERROR_PARSE, "--set viscosity");
}

static void test_parse_errors(void)
{
    lf_scene s;
    const char *f = tpath("scene.ini");
    char want[1024];

    REQUIRE_ERR(load_text(&s, "[lava]\n\nviscosity_pas = abc\n", NULL, 0), LF_ERROR_PARSE,
                ":3: [lava] viscosity_pas: not a number: 'abc'");
    snprintf(want, sizeof want, "%s:3: [lava] viscosity_pas: not a number: 'abc'", f);
    REQUIRE(!strcmp(err, want));
    REQUIRE_ERR(load_text(&s, "[lava]\nvisc = 1\n", NULL, 0), LF_ERROR_PARSE,
                ":2: [lava] visc: unknown key");
    REQUIRE_ERR(load_text(&s, "[lavas]\n", NULL, 0), LF_ERROR_PARSE, ":1: [lavas]: unknown section");
    REQUIRE_ERR(load_text(&s, "[lava]\n[run]\n[lava]\n", NULL, 0), LF_ERROR_PARSE,
                ":3: [lava]: duplicate section (first at line 1)");
    REQUIRE_ERR(load_text(&s, "[vent crater]\n[vent]\n[vent crater]\n", NULL, 0), LF_ERROR_PARSE,
                ":3: [vent crater]: duplicate vent name");
    REQUIRE_ERR(load_text(&s, "[lava]\ndensity_kgm3 = 1\ndensity_kgm3 = 2\n", NULL, 0),
                LF_ERROR_PARSE, ":3: [lava] density_kgm3: duplicate key (first at line 2)");
    REQUIRE_ERR(load_text(&s, "x_m = 1\n", NULL, 0), LF_ERROR_PARSE, ":1: x_m: key outside any section");
    REQUIRE_ERR(load_text(&s, "[lava]\njunk\n", NULL, 0), LF_ERROR_PARSE, ":2: expected 'key = value'");
    REQUIRE_ERR(load_text(&s, "[lava\n", NULL, 0), LF_ERROR_PARSE, ":1: expected ']'");
    REQUIRE_ERR(load_text(&s, "[lava x]\n", NULL, 0), LF_ERROR_PARSE, "only [vent], [edit] and [vent_change] sections take a name");
    REQUIRE_ERR(load_text(&s, "[vent a.b]\n", NULL, 0), LF_ERROR_PARSE, "bad vent name");
    REQUIRE_ERR(load_text(&s, "[lava]\nviscosity_pas =\n", NULL, 0), LF_ERROR_PARSE,
                "[lava] viscosity_pas: missing value");
    REQUIRE_ERR(load_text(&s, "[lava]\nviscosity_pas = 12abc\n", NULL, 0), LF_ERROR_PARSE,
                "not a number: '12abc'");
    REQUIRE_ERR(load_text(&s, "[lava]\nviscosity_pas = inf\n", NULL, 0), LF_ERROR_PARSE,
                "[lava] viscosity_pas: must be a finite number: 'inf'");
    REQUIRE_ERR(load_text(&s, "[lava]\nviscosity_pas = nan\n", NULL, 0), LF_ERROR_PARSE,
                "must be a finite number");
    REQUIRE_ERR(load_text(&s, "[vent]\nstop_s = -inf\n", NULL, 0), LF_ERROR_PARSE,
                "[vent] stop_s: must be a finite number");
    REQUIRE_ERR(load_text(&s, "[effects]\nthermal = maybe\n", NULL, 0), LF_ERROR_PARSE,
                "[effects] thermal: expected on or off, got 'maybe'");
    REQUIRE_ERR(load_text(&s, "[lava]\nviscosity_model = honey\n", NULL, 0), LF_ERROR_PARSE,
                "[lava] viscosity_model: expected constant");
    REQUIRE_ERR(load_text(&s, "[numerics]\nvelocity_model = fast\n", NULL, 0), LF_ERROR_PARSE,
                "[numerics] velocity_model: expected local");
    REQUIRE_ERR(load_text(&s, "[numerics]\nmax_particles = 1.5\n", NULL, 0), LF_ERROR_PARSE,
                "[numerics] max_particles: expected a whole number");
    REQUIRE_ERR(load_text(&s, "[terrain]\nsource = vulcano\n", NULL, 0), LF_ERROR_PARSE,
                "[terrain] source: unknown terrain source 'vulcano'");
    REQUIRE_ERR(load_text(&s, "[terrain]\nsize_m = 1 2 3\n", NULL, 0), LF_ERROR_PARSE,
                "[terrain] size_m: expected two numbers");
    REQUIRE_ERR(load_text(&s, "[vent]\nrate_table = 0:1, 10:2, 5:3\n", NULL, 0), LF_ERROR_PARSE,
                "[vent] rate_table: times must increase");
    REQUIRE_ERR(load_text(&s, "[vent]\nrate_table = 0:1, 10\n", NULL, 0), LF_ERROR_PARSE,
                "[vent] rate_table: expected t_s:rate_m3s, got '10'");
    REQUIRE_ERR(load_text(&s, "[vent]\nrate_table = 0:1,,\n", NULL, 0), LF_ERROR_PARSE,
                "[vent] rate_table: empty entry");
    REQUIRE_ERR(load_text(&s, "[vent x]\nrate_table = 0:q\n", NULL, 0), LF_ERROR_PARSE,
                "[vent x] rate_table: not a number: 'q'");
    REQUIRE_ERR(load_text(&s, "[run]\noutput_times_s = 10, 5\n", NULL, 0), LF_ERROR_PARSE,
                "[run] output_times_s: times must increase");

    /* Too many vents. */
    char many[2048] = "";
    for (int i = 0; i <= LF_MAX_VENTS; i++)
        strcat(many, "[vent]\n");
    REQUIRE_ERR(load_text(&s, many, NULL, 0), LF_ERROR_PARSE, ":17: [vent]: too many vents");

    /* An overlong line. */
    size_t n = 5000;
    char *big = malloc(n + 16);
    strcpy(big, "[lava]\n");
    memset(big + 7, 'a', n);
    big[7 + n] = '\0';
    REQUIRE_ERR(load_text(&s, big, NULL, 0), LF_ERROR_PARSE, ":2: line longer than");
    free(big);

    /* Missing file. */
    err[0] = '\0';
    REQUIRE_ERR(lf_scene_load(&s, tpath("nope.ini"), NULL, 0, err, sizeof err), LF_ERROR_IO,
                "nope.ini: cannot open: No such file or directory");

    /* Garbage bytes must not crash. */
    unsigned char junk[512];
    uint32_t x = 12345;
    for (size_t i = 0; i < sizeof junk; i++) {
        x = x * 1103515245u + 12345u;
        junk[i] = (unsigned char)(x >> 16);
    }
    write_bytes(tpath("junk.ini"), junk, sizeof junk);
    REQUIRE(lf_scene_load(&s, tpath("junk.ini"), NULL, 0, err, sizeof err) != LF_SUCCESS);
}

static void test_validate(void)
{
    lf_scene s;
    const char *base[] = {"vent.rate_m3s=1"};
    struct {
        const char *set, *msg;
    } cases[] = {
        {"lava.viscosity_pas=-5", "x.ini: [lava] viscosity_pas: must be > 0 (got -5)"},
        {"lava.viscosity_pas=1e16", "[lava] viscosity_pas: must be at most 1e15"},
        {"lava.density_kgm3=0", "[lava] density_kgm3: must be > 0 (got 0)"},
        {"numerics.cfl=1.5", "[numerics] cfl: must be in (0, 1] (got 1.5)"},
        {"numerics.cfl=0", "[numerics] cfl: must be in (0, 1]"},
        {"numerics.particle_spacing_m=500", "[numerics] particle_spacing_m: must not exceed"},
        {"numerics.particle_spacing_m=0", "[numerics] particle_spacing_m: must be > 0"},
        {"numerics.kernel_radius_factor=-1", "[numerics] kernel_radius_factor: must be > 0"},
        {"numerics.shape_factor=0", "[numerics] shape_factor: must be > 0"},
        {"numerics.max_particles=0", "[numerics] max_particles: must be >= 1"},
        {"numerics.kernel_growth_max=0.5", "[numerics] kernel_growth_max: must be >= 1"},
        {"terrain.cell_m=0", "[terrain] cell_m: must be > 0"},
        {"terrain.size_m=-4 10", "[terrain] size_m: must be > 0 (got -4)"},
        {"terrain.size_m=1 1", "[terrain] size_m: must be at least 2 cells"},
        {"terrain.size_m=20000 10", "[terrain] size_m: must be at most 16384 cells"},
        {"vent.radius_m=0", "[vent] radius_m: must be > 0"},
        {"vent.volume_m3=-1", "[vent] volume_m3: must be >= 0"},
        {"vent.rate_m3s=-1", "[vent] rate_m3s: must be >= 0"},
        {"vent.rate_table=0:-1", "[vent] rate_table: must be >= 0"},
        {"vent.x_m=500", "[vent] x_m: must be inside the terrain"},
        {"vent.temperature_k=0", "[vent] temperature_k: must be > 0"},
        {"vent.stop_s=-1", "[vent] stop_s: must be >= start_s"},
        {"thermal.emissivity=2", "[thermal] emissivity: must be in [0, 1]"},
        {"thermal.ambient_k=-3", "[thermal] ambient_k: must be >= 0"},
        {"effects.solidify=on", "[effects] solidify: needs thermal = on"},
        {"run.end_s=-1", "[run] end_s: must be >= 0"},
        {"run.output_times_s=10,4000", "[run] output_times_s: must lie in [0, end_s] (got 4000)"},
        {"run.output_every_s=0.0001", "[run] output_every_s: gives more than"},
        {"lava.viscosity_max_pas=10", "[lava] viscosity_max_pas: must be >= viscosity_pas"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *ov[] = {base[0], cases[i].set};
        REQUIRE(load_text(&s, NULL, ov, 2) == LF_SUCCESS);
        err[0] = '\0';
        lf_result r = lf_scene_validate(&s, "x.ini", err, sizeof err);
        if (r != LF_ERROR_INVALID_ARGUMENT || !strstr(err, cases[i].msg)) {
            lf_test_failures++;
            fprintf(stderr, "%s:%d: FAILED: --set %s: got %d '%s', want '%s'\n", __FILE__,
                    __LINE__, cases[i].set, (int)r, err, cases[i].msg);
        }
        lf_test_checks++;
    }
    /* Named vents are named in the message; VFT needs the eruption above vft_c. */
    const char *ov[] = {"vent.crater.radius_m=-1"};
    REQUIRE(load_text(&s, NULL, ov, 1) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_validate(&s, "v.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "v.ini: [vent crater] radius_m: must be > 0 (got -1)");
    const char *ov2[] = {"lava.viscosity_model=vft", "vent.temperature_k=500"};
    REQUIRE(load_text(&s, NULL, ov2, 2) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_validate(&s, "v.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "[vent] temperature_k: must be above [lava] vft_c");
    /* inf stop_s and an empty vent list are fine. */
    const char *ov3[] = {"vent.stop_s=inf"};
    REQUIRE(load_text(&s, NULL, ov3, 1) == LF_SUCCESS);
    REQUIRE(lf_scene_validate(&s, NULL, err, sizeof err) == LF_SUCCESS);
    REQUIRE(load_text(&s, NULL, NULL, 0) == LF_SUCCESS);
    REQUIRE(lf_scene_validate(&s, NULL, err, sizeof err) == LF_SUCCESS);
}

/* The vents are checked against the heightmap given, whatever size_m says;
 * lf_scene_resolve turns the zero-means-default values into what they mean. */
static void test_validate_terrain_and_resolve(void)
{
    lf_scene s;
    const char *ov[] = {"terrain.source=flat", "vent.x_m=200", "vent.y_m=50", "vent.rate_m3s=1"};
    REQUIRE(load_text(&s, NULL, ov, 4) == LF_SUCCESS);
    REQUIRE(lf_scene_validate(&s, "x.ini", err, sizeof err) == LF_SUCCESS);
    float z[100 * 100] = {0};
    lf_heightmap small = {.nx = 100, .ny = 100, .cell_m = 1, .z = z};
    REQUIRE_ERR(lf_scene_validate_terrain(&s, &small, "x.ini", err, sizeof err),
                LF_ERROR_INVALID_ARGUMENT,
                "x.ini: [vent] x_m: must be inside the terrain [0, 100] m of the heightmap (got 200)");
    lf_heightmap big = {.nx = 400, .ny = 400, .cell_m = 1, .z = NULL};
    REQUIRE(lf_scene_validate_terrain(&s, &big, "x.ini", err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_scene_validate_terrain(&s, NULL, "x.ini", err, sizeof err) ==
            LF_ERROR_INVALID_ARGUMENT);
    /* A file terrain's vents are checked only once its grid is known. */
    const char *ovf[] = {"terrain.source=dem.asc", "vent.x_m=5000", "vent.rate_m3s=1"};
    REQUIRE(load_text(&s, NULL, ovf, 3) == LF_SUCCESS);
    REQUIRE(lf_scene_validate(&s, "x.ini", err, sizeof err) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_validate_terrain(&s, &big, "x.ini", err, sizeof err),
                LF_ERROR_INVALID_ARGUMENT, "[vent] x_m: must be inside the terrain [0, 400] m");
    /* kernel_growth_max = 1 is valid and kept (no growth). */
    const char *ov1[] = {"numerics.kernel_growth_max=1"};
    REQUIRE(load_text(&s, NULL, ov1, 1) == LF_SUCCESS);
    REQUIRE(lf_scene_validate(&s, "x.ini", err, sizeof err) == LF_SUCCESS);
    lf_scene_resolve(&s);
    REQUIRE_FEQ(s.numerics.kernel_growth_max, 1, 0);

    lf_scene_defaults(&s);
    s.numerics.velocity_model = LF_VELOCITY_DEFAULT;
    s.lava.viscosity_model = LF_VISCOSITY_DEFAULT;
    s.terrain.source = LF_TERRAIN_DEFAULT;
    lf_scene_resolve(&s);
    REQUIRE(s.numerics.velocity_model == LF_VELOCITY_GREEN);
    REQUIRE(s.lava.viscosity_model == LF_VISCOSITY_CONSTANT);
    REQUIRE(s.terrain.source == LF_TERRAIN_VOLCANO);
    REQUIRE_FEQ(s.lava.viscosity_ref_k, 1420, 0); /* no vent: the vent default */
    const char *ovt[] = {"vent.temperature_k=1350"};
    REQUIRE(load_text(&s, NULL, ovt, 1) == LF_SUCCESS);
    lf_scene_resolve(&s);
    REQUIRE_FEQ(s.lava.viscosity_ref_k, 1350, 0); /* 0: the first vent's */
    const char *ovr[] = {"vent.temperature_k=1350", "lava.viscosity_ref_k=1300"};
    REQUIRE(load_text(&s, NULL, ovr, 2) == LF_SUCCESS);
    lf_scene_resolve(&s);
    REQUIRE_FEQ(s.lava.viscosity_ref_k, 1300, 0);
}

/* Vents in the terrain's CRS (easting_m / northing_m, [ensemble] coordinates =
 * crs) become terrain-local by the terrain's corner: the resolved scene, and so
 * its hash, is the one the terrain-local form gives. */
static void test_georeference(void)
{
    static lf_scene crs, local; /* large: off the stack */
    const char *ov_crs[] = {"terrain.source=dem.asc", "vent.easting_m=1016", "vent.northing_m=2030", "vent.rate_m3s=1",
                            "ensemble.coordinates=crs", "ensemble.vents=1016:2030, 1020:2040",
                            "ensemble.grid_min_m=1010 2010", "ensemble.grid_max_m=1030 2040", "ensemble.grid_n=2 2"};
    const char *ov_local[] = {"terrain.source=dem.asc", "vent.x_m=16", "vent.y_m=30", "vent.rate_m3s=1",
                              "ensemble.vents=16:30, 20:40", "ensemble.grid_min_m=10 10", "ensemble.grid_max_m=30 40",
                              "ensemble.grid_n=2 2"};
    REQUIRE(load_text(&crs, NULL, ov_crs, 9) == LF_SUCCESS);
    REQUIRE(load_text(&local, NULL, ov_local, 8) == LF_SUCCESS);
    REQUIRE(crs.vents[0].crs_position && crs.ensemble.coordinates == LF_COORDINATES_CRS);
    REQUIRE(lf_scene_validate(&crs, "x.ini", err, sizeof err) == LF_SUCCESS);
    lf_heightmap hm = {.nx = 40, .ny = 30, .cell_m = 2, .xll = 1000, .yll = 2000};
    REQUIRE(lf_scene_validate_terrain(&crs, &hm, "x.ini", err, sizeof err) == LF_SUCCESS);
    REQUIRE(crs.vents[0].crs_position); /* validation checked a copy */
    REQUIRE(lf_scene_georeference(&crs, &hm, "x.ini", err, sizeof err) == LF_SUCCESS);
    REQUIRE(!crs.vents[0].crs_position && crs.vents[0].x_m == 16 && crs.vents[0].y_m == 30);
    REQUIRE(crs.ensemble.coordinates == LF_COORDINATES_LOCAL && crs.ensemble.vents_m[1][0] == 20 &&
            crs.ensemble.vents_m[1][1] == 40 && crs.ensemble.grid_min_m[0] == 10 && crs.ensemble.grid_max_m[1] == 40);
    REQUIRE(lf_scene_georeference(&crs, &hm, "x.ini", err, sizeof err) == LF_SUCCESS); /* nothing left to do */
    REQUIRE(crs.vents[0].x_m == 16 && crs.ensemble.vents_m[0][0] == 16);
    lf_scene_resolve(&crs);
    lf_scene_resolve(&local);
    REQUIRE(lf_scene_hash(&crs, LF_SCENE_HASH_ALL) == lf_scene_hash(&local, LF_SCENE_HASH_ALL));

    /* one pair or the other, and both of the pair */
    const char *both[] = {"vent.x_m=16", "vent.easting_m=1016", "vent.northing_m=2030"};
    REQUIRE_ERR(load_text(&crs, NULL, both, 3), LF_ERROR_PARSE,
                "--set vent.easting_m: the vent also has x_m: give x_m / y_m (terrain-local) or easting_m / northing_m");
    REQUIRE_ERR(load_text(&crs, "[vent a]\nnorthing_m = 2030\ny_m = 30\n", NULL, 0), LF_ERROR_PARSE,
                "scene.ini:3: [vent a] y_m: the vent also has northing_m");
    const char *half[] = {"vent.easting_m=1016"};
    REQUIRE_ERR(load_text(&crs, NULL, half, 1), LF_ERROR_PARSE,
                "--set: [vent] northing_m: missing: easting_m and northing_m go together");
    /* where they land: on the terrain, which must have a georeference */
    const char *out[] = {"terrain.source=dem.asc", "vent.easting_m=1100", "vent.northing_m=2030"};
    REQUIRE(load_text(&crs, NULL, out, 3) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_validate_terrain(&crs, &hm, "x.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "x.ini: [vent] easting_m: must be inside the terrain, easting [1000, 1080] m in its CRS (got 1100)");
    lf_heightmap plain = {.nx = 40, .ny = 30, .cell_m = 2};
    REQUIRE(load_text(&crs, NULL, ov_crs, 9) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_georeference(&crs, &plain, "x.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "x.ini: [vent] easting_m: the terrain has no georeference");
    crs.vents[0].crs_position = false;
    REQUIRE_ERR(lf_scene_georeference(&crs, &plain, "x.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "x.ini: [ensemble] coordinates: crs, but the terrain has no georeference");
    const char *grid_out[] = {"terrain.source=dem.asc", "ensemble.coordinates=crs", "ensemble.grid_min_m=1010 2010",
                              "ensemble.grid_max_m=1090 2040", "ensemble.grid_n=2 2"};
    REQUIRE(load_text(&crs, NULL, grid_out, 5) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_validate_terrain(&crs, &hm, "x.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "[ensemble] grid_max_m: must be inside the terrain, easting [1000, 1080] m in its CRS (got 1090)");
    const char *flat[] = {"terrain.source=flat", "vent.easting_m=10", "vent.northing_m=10"};
    REQUIRE(load_text(&crs, NULL, flat, 3) == LF_SUCCESS);
    REQUIRE_ERR(lf_scene_validate(&crs, "x.ini", err, sizeof err), LF_ERROR_INVALID_ARGUMENT,
                "x.ini: [vent] easting_m: a flat, plane or volcano terrain has no georeference: give x_m and y_m");
}

/* A fissure's polyline: its centre from points_m (or points_crs_m, made
 * local), and lf_fissure_place's turn and scale about it, against closed
 * forms. */
static void test_fissure(void)
{
    static lf_scene sc, crs; /* large: off the stack */
    const char *ov[] = {"terrain.source=dem.asc", "vent.shape=fissure", "vent.points_m=10 10, 30 10, 30 40",
                        "vent.rate_m3s=1"};
    REQUIRE(load_text(&sc, NULL, ov, 4) == LF_SUCCESS);
    lf_vent_desc *v = &sc.vents[0];
    /* segments of 20 and 30 m, midpoints (20, 10) and (30, 25) */
    REQUIRE(v->shape == LF_VENT_FISSURE && v->n_points == 3 && !v->crs_points);
    REQUIRE_FEQ(lf_fissure_length(v), 50, 1e-12);
    REQUIRE_FEQ(v->x_m, (20 * 20 + 30 * 30) / 50.0, 1e-12);
    REQUIRE_FEQ(v->y_m, (20 * 10 + 30 * 25) / 50.0, 1e-12);
    REQUIRE_FEQ(lf_fissure_azimuth_deg(v), atan2(20, 30) * 180 / M_PI, 1e-9);
    const char *ov_crs[] = {"terrain.source=dem.asc", "vent.shape=fissure", "vent.points_crs_m=1010 2010, 1030 2010, 1030 2040",
                            "vent.rate_m3s=1"};
    REQUIRE(load_text(&crs, NULL, ov_crs, 4) == LF_SUCCESS);
    REQUIRE(crs.vents[0].crs_points);
    lf_heightmap hm = {.nx = 40, .ny = 30, .cell_m = 2, .xll = 1000, .yll = 2000};
    REQUIRE(lf_scene_validate_terrain(&crs, &hm, "x.ini", err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_scene_georeference(&crs, &hm, "x.ini", err, sizeof err) == LF_SUCCESS);
    REQUIRE(!crs.vents[0].crs_points && crs.vents[0].points_m[2][1] == 40 && crs.vents[0].x_m == v->x_m &&
            crs.vents[0].y_m == v->y_m);
    lf_scene_resolve(&sc);
    lf_scene_resolve(&crs);
    REQUIRE(lf_scene_hash(&crs, LF_SCENE_HASH_ALL) == lf_scene_hash(&sc, LF_SCENE_HASH_ALL));
    /* a straight 2-point fissure north-south, turned to 90 degrees (east), 10 m long, centred on (50, 60) */
    lf_vent_desc line = {.shape = LF_VENT_FISSURE, .n_points = 2, .points_m = {{20, 10}, {20, 30}}};
    REQUIRE_FEQ(lf_fissure_azimuth_deg(&line), 0, 1e-12);
    lf_fissure_place(&line, 50, 60, 90, 10);
    REQUIRE_FEQ(line.points_m[0][0], 45, 1e-9);
    REQUIRE_FEQ(line.points_m[0][1], 60, 1e-9);
    REQUIRE_FEQ(line.points_m[1][0], 55, 1e-9);
    REQUIRE_FEQ(line.points_m[1][1], 60, 1e-9);
    REQUIRE_FEQ(line.x_m, 50, 1e-9);
    REQUIRE_FEQ(line.y_m, 60, 1e-9);
    /* the bent one: moved only, then turned by 45 degrees, keeps its length and shape */
    lf_vent_desc bent = *v;
    double az = lf_fissure_azimuth_deg(v);
    lf_fissure_place(&bent, 60, 30, NAN, NAN);
    REQUIRE_FEQ(bent.points_m[1][0] - bent.points_m[0][0], 20, 1e-9);
    REQUIRE_FEQ(bent.x_m, 60, 1e-9);
    lf_fissure_place(&bent, 60, 30, az + 45, NAN);
    REQUIRE_FEQ(lf_fissure_azimuth_deg(&bent), az + 45, 1e-9);
    REQUIRE_FEQ(lf_fissure_length(&bent), 50, 1e-9);
    REQUIRE_FEQ(hypot(bent.points_m[2][0] - bent.points_m[1][0], bent.points_m[2][1] - bent.points_m[1][1]), 30, 1e-9);
}

/* ---------------------------------------------------------------- terrain tests */

/* lf_heightmap_perturb against what it promises: on a 512 x 512 grid of
 * 10 m cells, sigma 2 m and correlation length 100 m, the sample mean near 0,
 * the sample sigma within 10 % of 2 m, and the correlation length fitted
 * from the sample autocorrelation at lags of 5, 10 and 15 cells (along x
 * and y) within 10 % of 100 m (about 800 correlation areas: a few per cent
 * of sampling error); the same seed gives the same field, another seed
 * another, NODATA stays NODATA. */
static void test_perturb(void)
{
    const int n = 512;
    const double cell = 10, sigma = 2, L = 100;
    lf_heightmap a = {.nx = n, .ny = n, .cell_m = cell}, b = a, c = a;
    a.z = calloc((size_t)n * n, sizeof(float));
    b.z = calloc((size_t)n * n, sizeof(float));
    c.z = calloc((size_t)n * n, sizeof(float));
    REQUIRE(a.z && b.z && c.z);
    a.z[7] = b.z[7] = c.z[7] = NAN;
    REQUIRE(lf_heightmap_perturb(&a, sigma, L, 42) == LF_SUCCESS);
    REQUIRE(lf_heightmap_perturb(&b, sigma, L, 42) == LF_SUCCESS);
    REQUIRE(lf_heightmap_perturb(&c, sigma, L, 43) == LF_SUCCESS);
    REQUIRE(isnan(a.z[7]));
    a.z[7] = b.z[7] = c.z[7] = 0;
    REQUIRE(memcmp(a.z, b.z, (size_t)n * n * sizeof(float)) == 0);
    REQUIRE(memcmp(a.z, c.z, (size_t)n * n * sizeof(float)) != 0);
    double sum = 0, sum2 = 0;
    for (int k = 0; k < n * n; k++)
        sum += a.z[k], sum2 += (double)a.z[k] * a.z[k];
    double mean = sum / (n * n), var = sum2 / (n * n) - mean * mean;
    printf("  perturb: sample mean %.3f m, sigma %.3f m (requested %g)\n", mean, sqrt(var), sigma);
    REQUIRE(fabs(mean) < 0.2 * sigma);
    REQUIRE_REL(sqrt(var), sigma, 0.1);
    static const int lags[3] = {5, 10, 15};
    for (int l = 0; l < 3; l++) {
        int d = lags[l];
        double cx = 0, cy = 0;
        long m = 0;
        for (int j = 0; j + d < n; j++)
            for (int i = 0; i + d < n; i++, m++) {
                double z0 = a.z[(size_t)j * n + i] - mean;
                cx += z0 * (a.z[(size_t)j * n + i + d] - mean);
                cy += z0 * (a.z[(size_t)(j + d) * n + i] - mean);
            }
        double rho = 0.5 * (cx + cy) / m / var, r = d * cell, fit = r / sqrt(-log(rho));
        printf("  perturb: lag %g m: correlation %.3f (exp(-(r/L)^2) = %.3f), correlation length fitted %.1f m (requested %g)\n",
               r, rho, exp(-(r / L) * (r / L)), fit, L);
        REQUIRE_REL(fit, L, 0.1);
    }
    REQUIRE(lf_heightmap_perturb(&a, -1, L, 1) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_heightmap_perturb(&a, 1, 0, 1) == LF_ERROR_INVALID_ARGUMENT);
    memcpy(b.z, a.z, (size_t)n * n * sizeof(float));
    REQUIRE(lf_heightmap_perturb(&a, 0, L, 1) == LF_SUCCESS && memcmp(a.z, b.z, (size_t)n * n * sizeof(float)) == 0);
    free(a.z);
    free(b.z);
    free(c.z);
}

static float zat(const lf_heightmap *hm, int i, int j)
{
    return hm->z[(size_t)j * hm->nx + i];
}

static void test_procedural(void)
{
    lf_heightmap hm;
    lf_terrain_desc d = {.source = LF_TERRAIN_FLAT, .size_m = {10.4, 7.6}, .cell_m = 1};
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == LF_SUCCESS);
    REQUIRE(hm.nx == 10 && hm.ny == 8);
    REQUIRE_FEQ(hm.cell_m, 1, 0);
    double maxabs = 0;
    for (int k = 0; k < hm.nx * hm.ny; k++)
        maxabs = fmax(maxabs, fabs(hm.z[k]));
    REQUIRE_FEQ(maxabs, 0, 0);
    lf_heightmap_free(&hm);
    REQUIRE(hm.z == NULL);

    /* plane: constant gradient -tan(slope) along the azimuth, minimum 0 */
    d = (lf_terrain_desc){.source = LF_TERRAIN_PLANE, .size_m = {100, 60}, .cell_m = 2,
                          .slope_deg = 10, .downhill_azimuth_deg = 30};
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == LF_SUCCESS);
    REQUIRE(hm.nx == 50 && hm.ny == 30);
    double g = tan(10 * M_PI / 180);
    double gx = -g * cos(30 * M_PI / 180), gy = -g * sin(30 * M_PI / 180);
    REQUIRE_FEQ((zat(&hm, 11, 7) - zat(&hm, 10, 7)) / 2, gx, 1e-4);
    REQUIRE_FEQ((zat(&hm, 10, 8) - zat(&hm, 10, 7)) / 2, gy, 1e-4);
    REQUIRE_FEQ((zat(&hm, 49, 29) - zat(&hm, 0, 0)) / 2, 49 * gx + 29 * gy, 1e-3);
    float zmin = INFINITY;
    for (int k = 0; k < hm.nx * hm.ny; k++)
        zmin = fminf(zmin, hm.z[k]);
    REQUIRE_FEQ(zmin, 0, 1e-5);
    REQUIRE_FEQ(zat(&hm, 49, 29), 0, 1e-5); /* downhill corner (east-north) is lowest */
    lf_heightmap_free(&hm);

    d.slope_deg = 90;
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) != LF_SUCCESS);
    d = (lf_terrain_desc){.source = LF_TERRAIN_FLAT, .size_m = {1, 1}, .cell_m = 1};
    REQUIRE_ERR(lf_terrain_build(&d, &hm, err, sizeof err), LF_ERROR_LIMIT, "outside 2..16384");
    d.size_m[0] = 20000;
    d.size_m[1] = 10;
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == LF_ERROR_LIMIT);
}

static void test_volcano(void)
{
    lf_scene s;
    lf_scene_defaults(&s);
    lf_heightmap a, b;
    REQUIRE(lf_terrain_build(&s.terrain, &a, err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_terrain_build(&s.terrain, &b, err, sizeof err) == LF_SUCCESS);
    REQUIRE(a.nx == 400 && a.ny == 400);
    REQUIRE(!memcmp(a.z, b.z, (size_t)a.nx * a.ny * sizeof *a.z));
    bool finite = true;
    float zmax = -INFINITY, zmin = INFINITY;
    for (int k = 0; k < a.nx * a.ny; k++) {
        finite &= isfinite(a.z[k]) != 0;
        zmax = fmaxf(zmax, a.z[k]);
        zmin = fminf(zmin, a.z[k]);
    }
    REQUIRE(finite);
    REQUIRE(zmax > 100 && zmax < 125);
    REQUIRE(zmin >= -1 && zmin < 5);
    /* Crater: the centre (default vent) lies a few metres below the rim at r ~ 16 m. */
    float centre = zat(&a, 200, 200), rim = -INFINITY;
    for (int i = 200; i < 240; i++)
        rim = fmaxf(rim, zat(&a, i, 200));
    REQUIRE(rim - centre > 2 && rim - centre < 10);
    int rim_i = 200;
    while (zat(&a, rim_i + 1, 200) > zat(&a, rim_i, 200))
        rim_i++;
    REQUIRE(rim_i - 200 > 8 && rim_i - 200 < 25); /* rim radius ~ 15 m, outside the 5 m vent */
    /* Flanks fall away from the rim to the edge. */
    REQUIRE(zat(&a, 300, 200) < rim - 40);
    REQUIRE(zat(&a, 399, 200) < zat(&a, 300, 200));
    /* Gullies: going around at r = 100 m the height varies by more than a metre. */
    float lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < 360; k++) {
        int i = (int)lround(199.5 + 100 * cos(k * M_PI / 180));
        int j = (int)lround(199.5 + 100 * sin(k * M_PI / 180));
        lo = fminf(lo, zat(&a, i, j));
        hi = fmaxf(hi, zat(&a, i, j));
    }
    REQUIRE(hi - lo > 1);
    lf_heightmap_free(&a);
    lf_heightmap_free(&b);

    /* Scales with the domain. */
    s.terrain.size_m[0] = s.terrain.size_m[1] = 800;
    s.terrain.cell_m = 4;
    REQUIRE(lf_terrain_build(&s.terrain, &a, err, sizeof err) == LF_SUCCESS);
    zmax = -INFINITY;
    for (int k = 0; k < a.nx * a.ny; k++)
        zmax = fmaxf(zmax, a.z[k]);
    REQUIRE(zmax > 200 && zmax < 250);
    lf_heightmap_free(&a);
}

static lf_result load_file(const char *path, double cell, double unit, double offset,
                           lf_heightmap *hm)
{
    lf_terrain_desc d = {.source = LF_TERRAIN_FILE, .cell_m = cell, .elevation_unit_m = unit,
                         .elevation_offset_m = offset};
    snprintf(d.path, sizeof d.path, "%s", path);
    err[0] = '\0';
    return lf_terrain_build(&d, hm, err, sizeof err);
}

static void test_png(void)
{
    enum { W = 5, H = 3 };
    lf_heightmap hm;
    /* 8-bit via stb_image_write (a real, compressed encoder). */
    unsigned char g8[W * H];
    for (int k = 0; k < W * H; k++)
        g8[k] = (unsigned char)(k * 17);
    REQUIRE(stbi_write_png(tpath("g8.png"), W, H, 1, g8, W) != 0);
    REQUIRE(load_file(tpath("g8.png"), 2.0, 0.5, 10, &hm) == LF_SUCCESS);
    REQUIRE(hm.nx == W && hm.ny == H);
    REQUIRE_FEQ(hm.cell_m, 2, 0);
    for (int j = 0; j < H; j++)       /* heightmap row j = PNG row H-1-j */
        for (int i = 0; i < W; i++)
            REQUIRE_FEQ(zat(&hm, i, j), 10 + 0.5 * g8[(H - 1 - j) * W + i], 1e-5);
    lf_heightmap_free(&hm);

    /* 16-bit grey, values above 255 must survive. */
    uint16_t g16[W * H];
    for (int k = 0; k < W * H; k++)
        g16[k] = (uint16_t)(1000 + 4000 * k);
    write_png(tpath("g16.png"), W, H, 1, 16, g16);
    REQUIRE(load_file(tpath("g16.png"), 0, 0, 0, &hm) == LF_SUCCESS);
    REQUIRE_FEQ(hm.cell_m, 1, 0); /* no sidecar: 1 */
    REQUIRE_FEQ(zat(&hm, 0, H - 1), 1000, 0);
    REQUIRE_FEQ(zat(&hm, W - 1, 0), 1000 + 4000 * (W * H - 1), 0);
    lf_heightmap_free(&hm);

    /* Our own 8-bit encoder agrees with stb's. */
    uint16_t g8w[W * H];
    for (int k = 0; k < W * H; k++)
        g8w[k] = g8[k];
    write_png(tpath("g8b.png"), W, H, 1, 8, g8w);
    REQUIRE(load_file(tpath("g8b.png"), 1, 1, 0, &hm) == LF_SUCCESS);
    REQUIRE_FEQ(zat(&hm, 3, 0), g8[2 * W + 3], 0);
    lf_heightmap_free(&hm);

    /* Sidecar: supplies cell size, unit and georeference unless the desc sets them. */
    write_png(tpath("dem.png"), W, H, 1, 16, g16);
    write_text(tpath("dem.json"), "{\n \"width\": 5,\n \"height\": 3,\n \"cell_size_m\": 30.0,\n"
                                  " \"height_unit_m\": 0.1,\n \"west_easting_m\": 557820.0,\n"
                                  " \"south_northing_m\": 5108010.0,\n \"row0\": \"north\"\n}\n");
    REQUIRE(load_file(tpath("dem.png"), 0, 0, 0, &hm) == LF_SUCCESS);
    REQUIRE_FEQ(hm.cell_m, 30, 0);
    REQUIRE_FEQ(zat(&hm, 0, H - 1), 100, 1e-3);
    REQUIRE_FEQ(hm.xll, 557820, 0);
    REQUIRE_FEQ(hm.yll, 5108010, 0);
    lf_heightmap_free(&hm);
    REQUIRE(load_file(tpath("dem.png"), 5, 2, 0, &hm) == LF_SUCCESS);
    REQUIRE_FEQ(hm.cell_m, 5, 0);
    REQUIRE_FEQ(zat(&hm, 0, H - 1), 2000, 0);
    lf_heightmap_free(&hm);
    write_text(tpath("dem.json"), "{\"width\": 6, \"height\": 3}");
    REQUIRE_ERR(load_file(tpath("dem.png"), 0, 0, 0, &hm), LF_ERROR_FORMAT, "sidecar says 6 x 3");

    /* RGB: accepted when grey, rejected when coloured. */
    uint16_t rgb[W * H * 3];
    for (int k = 0; k < W * H; k++)
        rgb[3 * k] = rgb[3 * k + 1] = rgb[3 * k + 2] = (uint16_t)k;
    write_png(tpath("rgb.png"), W, H, 3, 8, rgb);
    REQUIRE(load_file(tpath("rgb.png"), 1, 1, 0, &hm) == LF_SUCCESS);
    REQUIRE_FEQ(zat(&hm, 1, H - 1), 1, 0);
    lf_heightmap_free(&hm);
    rgb[7] = 200;
    write_png(tpath("rgb.png"), W, H, 3, 8, rgb);
    REQUIRE_ERR(load_file(tpath("rgb.png"), 1, 1, 0, &hm), LF_ERROR_FORMAT, "colour image");

    /* Corrupt, truncated, not a PNG, missing, too small. */
    size_t n;
    unsigned char *png = slurp(tpath("g8.png"), &n);
    REQUIRE(png != NULL && n > 40);
    write_bytes(tpath("trunc.png"), png, n / 2);
    REQUIRE_ERR(load_file(tpath("trunc.png"), 1, 1, 0, &hm), LF_ERROR_FORMAT, "trunc.png: not a valid PNG: ");
    memset(png + 33, 0x5a, n - 33 - 12);
    write_bytes(tpath("bad.png"), png, n);
    REQUIRE_ERR(load_file(tpath("bad.png"), 1, 1, 0, &hm), LF_ERROR_FORMAT, "bad.png: not a valid PNG: ");
    free(png);
    write_text(tpath("text.png"), "hello");
    REQUIRE_ERR(load_file(tpath("text.png"), 1, 1, 0, &hm), LF_ERROR_FORMAT, "not a valid PNG");
    write_bytes(tpath("empty.png"), "", 0);
    REQUIRE_ERR(load_file(tpath("empty.png"), 1, 1, 0, &hm), LF_ERROR_FORMAT, "not a valid PNG");
    REQUIRE_ERR(load_file(tpath("missing.png"), 1, 1, 0, &hm), LF_ERROR_IO, "missing.png: cannot open");
    uint16_t one[1] = {0};
    write_png(tpath("one.png"), 1, 1, 1, 8, one);
    REQUIRE_ERR(load_file(tpath("one.png"), 1, 1, 0, &hm), LF_ERROR_LIMIT, "grid 1 x 1");
    REQUIRE(hm.z == NULL);
}

static void test_asc(void)
{
    enum { NX = 4, NY = 3 };
    float z[NX * NY];
    for (int k = 0; k < NX * NY; k++)
        z[k] = 100.25f + (float)k;
    z[5] = NAN;
    FILE *f = fopen(tpath("rt.asc"), "w");
    REQUIRE(f != NULL);
    REQUIRE(lf_write_asc(f, z, NX, NY, 2.5, 1000.5, 2000, LF_NODATA_VALUE) == LF_SUCCESS);
    fclose(f);

    /* The text: header then north row first. */
    size_t n;
    char *text = (char *)slurp(tpath("rt.asc"), &n);
    REQUIRE(text && strstr(text, "ncols         4\nnrows         3\nxllcorner     1000.5\n"
                                 "yllcorner     2000\ncellsize      2.5\nNODATA_value  -9999\n"
                                 "108.25 109.25 110.25 111.25\n"));
    REQUIRE(text && strstr(text, "104.25 -9999 106.25 107.25\n"));
    free(text);

    lf_heightmap hm;
    REQUIRE(load_file(tpath("rt.asc"), 0, 0, 0, &hm) == LF_SUCCESS);
    REQUIRE(hm.nx == NX && hm.ny == NY);
    REQUIRE_FEQ(hm.cell_m, 2.5, 0);
    REQUIRE_FEQ(hm.xll, 1000.5, 0);
    REQUIRE_FEQ(hm.yll, 2000, 0);
    for (int k = 0; k < NX * NY; k++)
        if (k == 5)
            REQUIRE(isnan(hm.z[k]));
        else
            REQUIRE_FEQ(hm.z[k], z[k], 1e-4);
    lf_heightmap_free(&hm);

    /* Case-insensitive keys, xllcenter, no NODATA line, values across lines. */
    write_text(tpath("c.asc"), "NCOLS 2\nNRows 2\nXLLCENTER 1\nyllcenter 1\nCellSize 2\n"
                               "1 2\n3\n 4\n");
    REQUIRE(load_file(tpath("c.asc"), 0, 0, 0, &hm) == LF_SUCCESS);
    REQUIRE_FEQ(hm.xll, 0, 0);
    REQUIRE_FEQ(hm.yll, 0, 0);
    REQUIRE_FEQ(zat(&hm, 0, 1), 1, 0);
    REQUIRE_FEQ(zat(&hm, 1, 0), 4, 0);
    lf_heightmap_free(&hm);

    const char *hdr = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
    char buf[512];
    snprintf(buf, sizeof buf, "%s1 2 3\n4 5\n", hdr);
    write_text(tpath("t.asc"), buf);
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT,
                "t.asc:8: truncated: expected 6 values, got 5");
    REQUIRE(hm.z == NULL);
    snprintf(buf, sizeof buf, "%s1 2 3\n4 x5 6\n", hdr);
    write_text(tpath("t.asc"), buf);
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT,
                "t.asc:7: not a number: 'x5'");
    snprintf(buf, sizeof buf, "%s1 2 3\n4 5 6 7\n", hdr);
    write_text(tpath("t.asc"), buf);
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT, "more than ncols x nrows");
    write_text(tpath("t.asc"), "ncols 3\nnrows 2\nxllcorner 0\ncellsize 1\n1 2 3 4 5 6\n");
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT,
                "missing header key yllcorner");
    write_text(tpath("t.asc"), "ncols 3\nnrows\n");
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT, "t.asc:2: nrows: expected a number");
    write_text(tpath("t.asc"), "ncols 3\nbogus 2\n");
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT, "t.asc:2: unknown header key 'bogus'");
    write_text(tpath("t.asc"), "ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n5\n");
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_LIMIT, "grid 1 x 1");
    write_text(tpath("t.asc"), "ncols 2.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n");
    REQUIRE(load_file(tpath("t.asc"), 0, 0, 0, &hm) == LF_ERROR_LIMIT);
    write_text(tpath("t.asc"), "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2 3 4");
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT, "cellsize must be > 0");
    write_text(tpath("t.asc"), "");
    REQUIRE_ERR(load_file(tpath("t.asc"), 0, 0, 0, &hm), LF_ERROR_FORMAT, "missing header key ncols");
    REQUIRE_ERR(load_file(tpath("none.asc"), 0, 0, 0, &hm), LF_ERROR_IO, "none.asc: cannot open");
}

/* ---------------------------------------------------------------- output tests */

/* Each file appears whole under its name, with no temporary file left; a
 * failed run keeps the files already in place and removes only the empty
 * directories it made. */
static void test_outdir(void)
{
    char dir[600];
    snprintf(dir, sizeof dir, "%s/out/a/b", tmp);
    lf_outdir od;
    REQUIRE(lf_outdir_open(&od, dir, err, sizeof err) == LF_SUCCESS);
    REQUIRE(count_entries(dir) == 0);
    FILE *f = lf_outdir_create(&od, "stats.csv", false, err, sizeof err);
    REQUIRE(f != NULL);
    if (f) {
        REQUIRE(count_entries(dir) == 1); /* the temporary file */
        REQUIRE(!exists(tpath("out/a/b/stats.csv")));
        REQUIRE(lf_outdir_create(&od, "other.csv", false, err, sizeof err) == NULL); /* one at a time */
        REQUIRE(strstr(err, "still open") != NULL);
        lf_write_stats_header(f);
        REQUIRE(lf_outdir_close(&od, f, "stats.csv", err, sizeof err) == LF_SUCCESS);
    }
    REQUIRE(exists(tpath("out/a/b/stats.csv")));
    REQUIRE(count_entries(dir) == 1); /* just stats.csv */
    REQUIRE(lf_outdir_create(&od, "stats.csv", false, err, sizeof err) == NULL);
    REQUIRE(strstr(err, "written twice") != NULL);
    REQUIRE(lf_outdir_create(&od, "a/b", false, err, sizeof err) == NULL);
    REQUIRE(lf_outdir_create(&od, ".hidden", false, err, sizeof err) == NULL);
    /* A rewrite replaces the file in one step and counts once. */
    f = lf_outdir_create(&od, "stats.csv", true, err, sizeof err);
    REQUIRE(f != NULL);
    if (f) {
        fputs("new\n", f);
        REQUIRE(lf_outdir_close(&od, f, "stats.csv", err, sizeof err) == LF_SUCCESS);
    }
    size_t n = 0;
    char *text = (char *)slurp(tpath("out/a/b/stats.csv"), &n);
    REQUIRE(text && n == 4 && !strncmp(text, "new\n", 4));
    free(text);
    /* Abort with a file open: the temporary file goes, the finished one stays. */
    f = lf_outdir_create(&od, "particles_1.csv", false, err, sizeof err);
    REQUIRE(f != NULL);
    REQUIRE(count_entries(dir) == 2);
    lf_outdir_abort(&od);
    REQUIRE(count_entries(dir) == 1);
    REQUIRE(exists(tpath("out/a/b/stats.csv")));
    lf_outdir_abort(&od); /* twice is harmless */

    /* Abort with nothing written removes the directories it created. */
    snprintf(dir, sizeof dir, "%s/empty/c", tmp);
    REQUIRE(lf_outdir_open(&od, dir, err, sizeof err) == LF_SUCCESS);
    f = lf_outdir_create(&od, "stats.csv", false, err, sizeof err);
    REQUIRE(f != NULL);
    lf_outdir_abort(&od);
    REQUIRE(!exists(tpath("empty")));

    /* An existing directory: old files stay, new ones appear, the count is of this run's. */
    snprintf(dir, sizeof dir, "%s/keep", tmp);
    mkdir(dir, 0777);
    write_text(tpath("keep/old.txt"), "old");
    REQUIRE(lf_outdir_open(&od, dir, err, sizeof err) == LF_SUCCESS);
    const char *names[] = {"stats.csv", "particles_600.csv"};
    for (int i = 0; i < 2; i++) {
        f = lf_outdir_create(&od, names[i], false, err, sizeof err);
        REQUIRE(f != NULL);
        if (f) {
            fputs("x\n", f);
            REQUIRE(lf_outdir_close(&od, f, names[i], err, sizeof err) == LF_SUCCESS);
        }
    }
    int nf = 0;
    lf_outdir_finish(&od, &nf);
    REQUIRE(nf == 2);
    REQUIRE(exists(tpath("keep/stats.csv")));
    REQUIRE(exists(tpath("keep/particles_600.csv")));
    REQUIRE(exists(tpath("keep/old.txt")));
    REQUIRE(count_entries(dir) == 3);
    lf_outdir_abort(&od); /* after finish: a no-op */
    REQUIRE(count_entries(dir) == 3);

    /* A write error leaves the old file as it was and no temporary file. */
    if (exists("/dev/full")) {
        REQUIRE(lf_outdir_open(&od, dir, err, sizeof err) == LF_SUCCESS);
        f = lf_outdir_create(&od, "stats.csv", false, err, sizeof err);
        REQUIRE(f != NULL);
        if (f) {
            FILE *full = fopen("/dev/full", "w");
            if (full) { /* swap the stream's descriptor for one that fails on write */
                fflush(f);
                dup2(fileno(full), fileno(f));
                fclose(full);
                fputs("y\n", f);
                fflush(f);
                REQUIRE(lf_outdir_close(&od, f, "stats.csv", err, sizeof err) != LF_SUCCESS);
                REQUIRE(strstr(err, "write error") != NULL);
            } else {
                lf_outdir_close(&od, f, "stats.csv", err, sizeof err);
            }
        }
        lf_outdir_finish(&od, NULL);
        REQUIRE(count_entries(dir) == 3);
        text = (char *)slurp(tpath("keep/stats.csv"), &n);
        REQUIRE(text && n == 2 && !strncmp(text, "x\n", 2));
        free(text);
    }

    /* A file where the directory should be. */
    write_text(tpath("afile"), "x");
    REQUIRE(lf_outdir_open(&od, tpath("afile"), err, sizeof err) != LF_SUCCESS);
    REQUIRE(exists(tpath("afile")));
}

static void test_csv(void)
{
    FILE *f = fopen(tpath("p.csv"), "w");
    REQUIRE(f != NULL);
    if (!f)
        return;
    lf_particle p[2] = {{.x_m = 1.5f, .y_m = 2, .volume_m3 = 0.25f, .thickness_m = 1,
                         .temperature_k = 1400, .u_ms = -0.5f, .v_ms = 0.125f, .id = 7, .vent = 1},
                        {.x_m = 3}};
    REQUIRE(lf_write_particles_csv(f, p, 2) == LF_SUCCESS);
    lf_stats st = {.t_s = 600, .steps = 12345678901ull, .particles = 2, .lava_m3 = 1.25,
                   .emitted_m3 = 1.5, .min_dt_s = 0.01, .implicit_iterations = 5000000000ull,
                   .implicit_last_iterations = 17, .implicit_retries = 3, .implicit_steps = 4000000000ull};
    REQUIRE(lf_write_stats_header(f) == LF_SUCCESS);
    REQUIRE(lf_write_stats_row(f, &st, 3.5) == LF_SUCCESS);
    fclose(f);
    size_t n;
    char *text = (char *)slurp(tpath("p.csv"), &n);
    REQUIRE(text && !strncmp(text, "x_m,y_m,volume_m3,thickness_m,temperature_k,u_ms,v_ms,id,vent\n"
                                   "1.5,2,0.25,1,1400,-0.5,0.125,7,1\n3,0,0,0,0,0,0,0,0\n", 100));
    REQUIRE(text && strstr(text, "t_s,steps,particles,lava_m3,emitted_m3,solidified_m3,outflow_m3,"
                                 "max_thickness_m,max_speed_ms,wall_s,capped_m3,min_dt_s,implicit_iterations,"
                                 "implicit_last_iterations,implicit_retries,implicit_steps\n"
                                 "600,12345678901,2,1.25,1.5,0,0,0,0,3.5,0,0.01,5000000000,17,3,4000000000\n"));
    free(text);
}

/* VK_CHECK's messages name the VkResult. */
static void test_vk_result_names(void)
{
    REQUIRE(!strcmp(lf_vk_result_string(VK_ERROR_DEVICE_LOST), "VK_ERROR_DEVICE_LOST"));
    REQUIRE(!strcmp(lf_vk_result_string(VK_ERROR_OUT_OF_DEVICE_MEMORY), "VK_ERROR_OUT_OF_DEVICE_MEMORY"));
    REQUIRE(!strcmp(lf_vk_result_string(VK_TIMEOUT), "VK_TIMEOUT"));
    REQUIRE(!strcmp(lf_vk_result_string((VkResult)-424242), "VkResult -424242"));
}

int main(void)
{
    if (!test_mkdtemp(tmp, sizeof tmp, "lavaflow-test-io")) {
        fprintf(stderr, "mkdtemp: %s\n", strerror(errno));
        return 1;
    }
    /* the CRC-32 check value of ISO 3309 / the PNG specification */
    REQUIRE((lf_crc32_update(0xffffffffu, "123456789", 9) ^ 0xffffffffu) == 0xcbf43926u);
    test_defaults();
    test_every_key();
    test_paths_and_derived();
    test_overrides();
    test_parse_errors();
    test_validate();
    test_validate_terrain_and_resolve();
    test_georeference();
    test_fissure();
    test_perturb();
    test_procedural();
    test_volcano();
    test_png();
    test_asc();
    test_outdir();
    test_csv();
    test_vk_result_names();
    remove_tree(tmp);
    return TEST_SUMMARY();
}
