/*
 * Public-API misuse: every lf_ function that takes a handle or a pointer
 * rejects NULL with LF_ERROR_INVALID_ARGUMENT (or does nothing, for the
 * destroys and getters), destroys are safe twice and set the handle to NULL,
 * and the loaders cope with NULL error buffers.
 *
 *   test_api          no device needed (suite unit)
 *   test_api --gpu    also with a real context and simulation (suite gpu), and
 *                     the host integration: the host's allocation callbacks
 *                     serve the objects lavaflow creates on the device (the
 *                     simulation's among them, all freed by the destroys) and
 *                     a second context accepts the pipeline cache's data as
 *                     its seed (lavapipe's cache holds only its header)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vulkan/vulkan.h> /* VkAllocationCallbacks only: the test calls no Vulkan function */
#include "lavaflow/lavaflow.h"
#include "testutil.h"

#define INVALID LF_ERROR_INVALID_ARGUMENT

static char err[1024];

/* err must hold a message naming `what`. */
static int err_has(const char *what)
{
    return err[0] && strstr(err, what) && !strchr(err, '\n');
}

static void test_results(void)
{
    for (int r = LF_SUCCESS; r <= LF_ERROR_OUT_OF_MEMORY; r++)
        REQUIRE(strcmp(lf_result_string((lf_result)r), "unknown result") != 0);
    REQUIRE(strcmp(lf_result_string((lf_result)-1), "unknown result") == 0);
    REQUIRE(strcmp(lf_result_string((lf_result)1000), "unknown result") == 0);
}

static void test_scene_misuse(void)
{
    static lf_scene s;
    const char *ov[] = {"lava.viscosity_pas=50"};

    lf_scene_defaults(NULL); /* a no-op, not a crash */

    REQUIRE(lf_scene_load(NULL, NULL, NULL, 0, err, sizeof err) == INVALID);
    REQUIRE(err_has("lf_scene_load"));
    REQUIRE(lf_scene_load(NULL, "x.ini", ov, 1, NULL, 0) == INVALID);
    REQUIRE(lf_scene_load(&s, NULL, NULL, 1, err, sizeof err) == INVALID); /* n > 0, no array */
    REQUIRE(lf_scene_load(&s, NULL, ov, -1, err, sizeof err) == INVALID);
    const char *null_ov[] = {NULL};
    REQUIRE(lf_scene_load(&s, NULL, null_ov, 1, err, sizeof err) == LF_ERROR_PARSE);
    REQUIRE(err_has("NULL override"));

    /* No path: the defaults plus the overrides. */
    REQUIRE(lf_scene_load(&s, NULL, NULL, 0, err, sizeof err) == LF_SUCCESS);
    REQUIRE(err[0] == '\0');
    REQUIRE(lf_scene_load(&s, NULL, ov, 1, err, sizeof err) == LF_SUCCESS);
    REQUIRE_FEQ(s.lava.viscosity_pas, 50, 0);

    /* A NULL or empty error buffer is never written. */
    REQUIRE(lf_scene_load(&s, "/nonexistent/scene.ini", NULL, 0, NULL, 0) == LF_ERROR_IO);
    err[0] = 'x';
    REQUIRE(lf_scene_load(&s, "/nonexistent/scene.ini", NULL, 0, err, 0) == LF_ERROR_IO);
    REQUIRE(err[0] == 'x');
    /* A tiny buffer gets a truncated, terminated message. */
    char small[8];
    memset(small, 'x', sizeof small);
    REQUIRE(lf_scene_load(&s, "/nonexistent/scene.ini", NULL, 0, small, sizeof small) == LF_ERROR_IO);
    REQUIRE(memchr(small, '\0', sizeof small) != NULL);

    REQUIRE(lf_scene_validate(NULL, "s.ini", err, sizeof err) == INVALID);
    REQUIRE(lf_scene_validate(NULL, NULL, NULL, 0) == INVALID);
    lf_scene_defaults(&s);
    REQUIRE(lf_scene_validate(&s, NULL, NULL, 0) == LF_SUCCESS); /* NULL name and buffer */
    s.lava.viscosity_pas = -1;
    REQUIRE(lf_scene_validate(&s, NULL, err, sizeof err) == INVALID);
    REQUIRE(err_has("scene: [lava] viscosity_pas"));
    /* Out-of-range enums (a caller filling the struct by hand). */
    lf_scene_defaults(&s);
    s.numerics.velocity_model = (lf_velocity_model)99;
    REQUIRE(lf_scene_validate(&s, "s", err, sizeof err) == INVALID);
    REQUIRE(err_has("velocity_model"));
    lf_scene_defaults(&s);
    s.n_vents = LF_MAX_VENTS + 1;
    REQUIRE(lf_scene_validate(&s, "s", err, sizeof err) == INVALID);
    lf_scene_defaults(&s);
    s.n_vents = -1;
    REQUIRE(lf_scene_validate(&s, "s", err, sizeof err) == INVALID);
}

static void test_terrain_misuse(void)
{
    static lf_terrain_desc d;
    lf_heightmap hm;
    memset(&hm, 0x5a, sizeof hm);
    REQUIRE(lf_terrain_build(NULL, &hm, err, sizeof err) == INVALID);
    REQUIRE(lf_terrain_build(&d, NULL, err, sizeof err) == INVALID);
    REQUIRE(lf_terrain_build(NULL, NULL, NULL, 0) == INVALID);

    d.source = (lf_terrain_source)99;
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == INVALID);
    REQUIRE(hm.z == NULL);
    d.source = LF_TERRAIN_FILE; /* empty path */
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == LF_ERROR_FORMAT);
    REQUIRE(hm.z == NULL);
    d.source = LF_TERRAIN_FLAT; /* zero size and cell */
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == INVALID);
    REQUIRE(hm.z == NULL);
    d.size_m[0] = d.size_m[1] = 10;
    d.cell_m = NAN;
    REQUIRE(lf_terrain_build(&d, &hm, err, sizeof err) == INVALID);
    d.cell_m = 1;
    REQUIRE(lf_terrain_build(&d, &hm, NULL, 0) == LF_SUCCESS);
    REQUIRE(hm.z != NULL && hm.nx == 10 && hm.ny == 10);

    /* Freeing twice, and freeing NULL, are safe. */
    lf_heightmap_free(&hm);
    REQUIRE(hm.z == NULL && hm.nx == 0);
    lf_heightmap_free(&hm);
    lf_heightmap_free(NULL);
}

static void test_handles_without_device(void)
{
    lf_context *ctx = (lf_context *)&ctx; /* garbage the calls must overwrite */
    REQUIRE(lf_context_create(NULL, &ctx) == INVALID);
    REQUIRE(ctx == NULL); /* a failed create leaves a handle destroy accepts */
    REQUIRE(lf_context_create(&(lf_context_desc){0}, NULL) == INVALID);
    /* A drop-in import with missing objects is refused before touching Vulkan. */
    lf_vulkan_import im = {0};
    ctx = (lf_context *)&ctx;
    REQUIRE(lf_context_create(&(lf_context_desc){.import = &im}, &ctx) == INVALID);
    REQUIRE(ctx == NULL);

    lf_context_destroy(NULL);
    lf_context_destroy(&ctx); /* ctx == NULL */
    REQUIRE(ctx == NULL);
    REQUIRE(lf_context_device_name(NULL) != NULL);
    REQUIRE(lf_context_validation_messages(NULL) == 0);

    lf_sim *sim = NULL;
    static lf_scene scene;
    lf_scene_defaults(&scene);
    float z[4] = {0};
    lf_heightmap hm = {.nx = 2, .ny = 2, .cell_m = 1, .z = z};
    REQUIRE(lf_sim_create(NULL, &(lf_sim_desc){.scene = &scene, .terrain = &hm}, &sim) == INVALID);
    REQUIRE(sim == NULL);
    lf_sim_destroy(NULL);
    lf_sim_destroy(&sim);
    REQUIRE(sim == NULL);
    REQUIRE(lf_sim_advance_to(NULL, 1.0) == INVALID);
    lf_sim *none[1] = {NULL};
    REQUIRE(lf_sim_advance_many(none, 1, (const double[]){1.0}) == INVALID);
    lf_stats st;
    lf_particle p[1];
    uint32_t n = 7;
    REQUIRE(lf_sim_read(NULL, &st, p, 1, &n) == INVALID);
    REQUIRE(n == 7);
    float grid[4];
    REQUIRE(lf_sim_read_thickness(NULL, grid) == INVALID);
    REQUIRE(lf_sim_time(NULL) == 0.0);
}

static char last_error[1024];
static void keep_error(void *user, lf_log_level level, const char *msg)
{
    if (level == LF_LOG_ERROR)
        snprintf(last_error, sizeof last_error, "%s", msg);
}

/* Largest kernel radius of the particles after a volume release has spread
 * for 20 s on flat ground, with numerics.kernel_growth_max = growth. */
static double max_kernel_after_spread(lf_context *ctx, const char *growth)
{
    static lf_scene scene;
    const char *ov[] = {"terrain.source=flat", "terrain.size_m=40", "vent.x_m=20", "vent.y_m=20",
                        "vent.radius_m=4", "vent.volume_m3=20", "lava.viscosity_pas=100",
                        "numerics.max_particles=4000", growth};
    REQUIRE(lf_scene_load(&scene, NULL, ov, (int)(sizeof ov / sizeof ov[0]), err, sizeof err) ==
            LF_SUCCESS);
    lf_heightmap hm;
    REQUIRE(lf_terrain_build(&scene.terrain, &hm, err, sizeof err) == LF_SUCCESS);
    lf_sim *sim = NULL;
    double lmax = -1;
    static lf_particle p[4000];
    uint32_t n = 0;
    if (lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene, .terrain = &hm}, &sim) == LF_SUCCESS &&
        lf_sim_advance_to(sim, 20.0) == LF_SUCCESS &&
        lf_sim_read(sim, NULL, p, 4000, &n) == LF_SUCCESS) {
        for (uint32_t i = 0; i < n && i < 4000; i++)
            lmax = fmax(lmax, p[i].kernel_m);
    }
    REQUIRE(n > 0);
    lf_sim_destroy(&sim);
    lf_heightmap_free(&hm);
    return lmax;
}

/* kernel_growth_max is used as given: 1 caps every kernel at eta * spacing
 * (2 m here), where 8 lets a spreading release's kernels grow past it. */
static void test_kernel_growth_max(lf_context *ctx)
{
    double l8 = max_kernel_after_spread(ctx, "numerics.kernel_growth_max=8");
    double l1 = max_kernel_after_spread(ctx, "numerics.kernel_growth_max=1");
    printf("kernel_growth_max: largest kernel %.4f m with 8, %.4f m with 1 (eta * spacing = 2 m)\n",
           l8, l1);
    REQUIRE(l8 > 2.1);
    REQUIRE(l1 > 0 && l1 <= 2.0 * (1 + 1e-5));
}

/* The vents are checked against the heightmap the simulation gets, not the
 * scene's terrain.size_m: a vent inside size_m but outside the grid fails
 * with one line naming the key. */
static void test_vent_outside_heightmap(lf_context *ctx)
{
    static lf_scene scene;
    const char *ov[] = {"terrain.source=flat", "terrain.size_m=400", "vent.x_m=200",
                        "vent.y_m=50", "vent.rate_m3s=1", "numerics.max_particles=2000"};
    REQUIRE(lf_scene_load(&scene, NULL, ov, (int)(sizeof ov / sizeof ov[0]), err, sizeof err) ==
            LF_SUCCESS);
    REQUIRE(lf_scene_validate(&scene, "api", err, sizeof err) == LF_SUCCESS);
    lf_terrain_desc small = scene.terrain;
    small.size_m[0] = small.size_m[1] = 100;
    lf_heightmap hm;
    REQUIRE(lf_terrain_build(&small, &hm, err, sizeof err) == LF_SUCCESS);
    lf_sim *sim = NULL;
    last_error[0] = '\0';
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene, .terrain = &hm}, &sim) == INVALID);
    REQUIRE(sim == NULL);
    REQUIRE(strstr(last_error, "[vent] x_m") && strstr(last_error, "100") &&
            !strchr(last_error, '\n'));
    if (sim)
        lf_sim_destroy(&sim);
    lf_heightmap_free(&hm);
}

/* With a device: bad arguments next to real handles, and double destroys. */
static void test_with_device(void)
{
    lf_context *ctx = NULL;
    lf_result r = lf_context_create(&(lf_context_desc){.validation = true, .log = keep_error}, &ctx);
    REQUIRE(r == LF_SUCCESS && ctx != NULL);
    if (r)
        return;
    REQUIRE(lf_context_device_name(ctx)[0] != '\0');

    static lf_scene scene;
    const char *ov[] = {"terrain.source=flat", "terrain.size_m=32", "vent.x_m=16",
                        "vent.y_m=16", "vent.radius_m=2", "vent.volume_m3=20",
                        "numerics.max_particles=2000"};
    REQUIRE(lf_scene_load(&scene, NULL, ov, (int)(sizeof ov / sizeof ov[0]), err, sizeof err) ==
            LF_SUCCESS);
    REQUIRE(lf_scene_validate(&scene, "api", err, sizeof err) == LF_SUCCESS);
    lf_heightmap hm;
    REQUIRE(lf_terrain_build(&scene.terrain, &hm, err, sizeof err) == LF_SUCCESS);

    lf_sim *sim = NULL;
    REQUIRE(lf_sim_create(ctx, NULL, &sim) == INVALID);
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene}, &sim) == INVALID);
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.terrain = &hm}, &sim) == INVALID);
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene, .terrain = &hm}, NULL) == INVALID);
    lf_heightmap no_z = hm;
    no_z.z = NULL;
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene, .terrain = &no_z}, &sim) == INVALID);
    lf_heightmap thin = hm;
    thin.ny = 1;
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene, .terrain = &thin}, &sim) == INVALID);
    REQUIRE(sim == NULL);

    r = lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene, .terrain = &hm}, &sim);
    REQUIRE(r == LF_SUCCESS && sim != NULL);
    lf_heightmap_free(&hm); /* the simulation keeps its own copy */
    if (!r) {
        REQUIRE(lf_sim_advance_to(sim, -1.0) == INVALID);
        REQUIRE(lf_sim_advance_to(sim, NAN) == INVALID);
        REQUIRE(lf_sim_advance_to(sim, INFINITY) == INVALID);
        REQUIRE(lf_sim_advance_to(sim, 1.0) == LF_SUCCESS);
        REQUIRE(lf_sim_advance_to(sim, 0.5) == LF_SUCCESS); /* the past: nothing to do */
        REQUIRE(lf_sim_time(sim) >= 1.0 - 1e-4);
        REQUIRE(lf_sim_read_thickness(sim, NULL) == INVALID);
        uint32_t n = 0;
        REQUIRE(lf_sim_read(sim, NULL, NULL, 0, &n) == LF_SUCCESS); /* count only */
        REQUIRE(n > 0);
        lf_stats st;
        REQUIRE(lf_sim_read(sim, &st, NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE(st.particles == n);
    }
    lf_sim_destroy(&sim);
    REQUIRE(sim == NULL);
    lf_sim_destroy(&sim);
    test_kernel_growth_max(ctx);
    test_vent_outside_heightmap(ctx);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    REQUIRE(ctx == NULL);
    lf_context_destroy(&ctx);
}

/* Two contexts at once, each with its own instance, device and entry-point
 * table: both simulations run interleaved, the first context is destroyed
 * while the second lives on, and each conserves the released volume (20 m3). */
static void test_two_contexts(void)
{
    static lf_scene scene;
    const char *ov[] = {"terrain.source=flat", "terrain.size_m=32", "vent.x_m=16",
                        "vent.y_m=16", "vent.radius_m=2", "vent.volume_m3=20",
                        "numerics.max_particles=2000"};
    REQUIRE(lf_scene_load(&scene, NULL, ov, (int)(sizeof ov / sizeof ov[0]), err, sizeof err) ==
            LF_SUCCESS);
    lf_heightmap hm;
    REQUIRE(lf_terrain_build(&scene.terrain, &hm, err, sizeof err) == LF_SUCCESS);
    lf_context *ctx[2] = {NULL, NULL};
    lf_sim *sim[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        REQUIRE(lf_context_create(&(lf_context_desc){.validation = true, .log = keep_error},
                                  &ctx[k]) == LF_SUCCESS);
        if (ctx[k])
            REQUIRE(lf_sim_create(ctx[k], &(lf_sim_desc){.scene = &scene, .terrain = &hm},
                                  &sim[k]) == LF_SUCCESS);
    }
    lf_heightmap_free(&hm);
    if (!sim[0] || !sim[1])
        goto done;
    lf_stats st[2];
    for (int k = 0; k < 2; k++)
        REQUIRE(lf_sim_advance_to(sim[k], 1.0) == LF_SUCCESS);
    for (int k = 0; k < 2; k++) {
        REQUIRE(lf_sim_read(sim[k], &st[k], NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE(st[k].particles > 0 && fabs(st[k].lava_m3 - 20.0) < 20.0 * 1e-4);
    }
    REQUIRE(lf_context_validation_messages(ctx[0]) == 0);
    lf_sim_destroy(&sim[0]);
    lf_context_destroy(&ctx[0]);
    REQUIRE(lf_sim_advance_to(sim[1], 2.0) == LF_SUCCESS);
    REQUIRE(lf_sim_read(sim[1], &st[1], NULL, 0, NULL) == LF_SUCCESS);
    REQUIRE(st[1].t_s >= 2.0 - 1e-4 && fabs(st[1].lava_m3 - 20.0) < 20.0 * 1e-4);
    REQUIRE(lf_context_validation_messages(ctx[1]) == 0);
done:
    for (int k = 0; k < 2; k++) {
        lf_sim_destroy(&sim[k]);
        lf_context_destroy(&ctx[k]);
    }
}

/* lf_sim_advance_many: three different simulations of one context (one
 * with hazard samples every 0.25 s) advanced together, to different times,
 * end exactly where each advanced alone does: the same step count, clock and
 * particles, and bit-identical thickness and arrival grids; then misuse. */
static void test_advance_many(void)
{
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){.validation = true, .log = keep_error}, &ctx) == LF_SUCCESS);
    if (!ctx)
        return;
    static lf_scene scene[3];
    const char *ov[3][8] = {
        {"terrain.source=flat", "terrain.size_m=32", "vent.x_m=16", "vent.y_m=16", "vent.radius_m=2",
         "vent.volume_m3=20", "numerics.max_particles=2000", "hazard.outputs=on"},
        {"terrain.source=plane", "terrain.size_m=32", "vent.x_m=10", "vent.y_m=12", "vent.radius_m=2",
         "vent.rate_m3s=8", "numerics.max_particles=2000", "hazard.interval_s=0.25"},
        {"terrain.source=flat", "terrain.size_m=40", "vent.x_m=20", "vent.y_m=18", "vent.radius_m=3",
         "vent.volume_m3=40", "numerics.max_particles=4000", "lava.viscosity_pas=500"},
    };
    const double t[3] = {1.0, 1.5, 0.75};
    lf_heightmap hm[3] = {{0}};
    lf_sim *alone[3] = {NULL}, *many[3] = {NULL};
    for (int k = 0; k < 3; k++) {
        REQUIRE(lf_scene_load(&scene[k], NULL, ov[k], 8, err, sizeof err) == LF_SUCCESS);
        REQUIRE(lf_terrain_build(&scene[k].terrain, &hm[k], err, sizeof err) == LF_SUCCESS);
        scene[k].hazard.outputs = k < 2;
        REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene[k], .terrain = &hm[k]}, &alone[k]) == LF_SUCCESS);
        REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){.scene = &scene[k], .terrain = &hm[k]}, &many[k]) == LF_SUCCESS);
    }
    if (!alone[0] || !alone[1] || !alone[2] || !many[0] || !many[1] || !many[2])
        goto done;
    for (int k = 0; k < 3; k++)
        REQUIRE(lf_sim_advance_to(alone[k], t[k]) == LF_SUCCESS);
    REQUIRE(lf_sim_advance_many(many, 3, t) == LF_SUCCESS);
    for (int k = 0; k < 3; k++) {
        lf_stats a, m;
        REQUIRE(lf_sim_read(alone[k], &a, NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE(lf_sim_read(many[k], &m, NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE(a.steps == m.steps && a.t_s == m.t_s && a.particles == m.particles && a.particles > 0);
        REQUIRE(a.t_s >= t[k] - 1e-4);
        size_t cells = (size_t)hm[k].nx * hm[k].ny;
        float *ga = malloc(cells * sizeof *ga), *gm = malloc(cells * sizeof *gm);
        REQUIRE(ga && gm);
        if (ga && gm) {
            REQUIRE(lf_sim_read_thickness(alone[k], ga) == LF_SUCCESS);
            REQUIRE(lf_sim_read_thickness(many[k], gm) == LF_SUCCESS);
            REQUIRE(memcmp(ga, gm, cells * sizeof *ga) == 0);
            if (k < 2) {
                REQUIRE(lf_sim_read_field(alone[k], LF_FIELD_ARRIVAL, ga) == LF_SUCCESS);
                REQUIRE(lf_sim_read_field(many[k], LF_FIELD_ARRIVAL, gm) == LF_SUCCESS);
                REQUIRE(memcmp(ga, gm, cells * sizeof *ga) == 0);
            }
        }
        free(ga);
        free(gm);
    }
    lf_sim *twice[2] = {many[0], many[0]}, *with_null[2] = {many[0], NULL};
    const double t2[2] = {2.0, 2.0}, bad[2] = {2.0, NAN};
    REQUIRE(lf_sim_advance_many(many, 0, t) == INVALID);
    REQUIRE(lf_sim_advance_many(NULL, 1, t) == INVALID);
    REQUIRE(lf_sim_advance_many(many, 1, NULL) == INVALID);
    REQUIRE(lf_sim_advance_many(twice, 2, t2) == INVALID);
    REQUIRE(lf_sim_advance_many(with_null, 2, t2) == INVALID);
    REQUIRE(lf_sim_advance_many(many, 2, bad) == INVALID);
    REQUIRE(lf_sim_advance_many(many, 2, t) == LF_SUCCESS); /* the past: nothing to do */
    REQUIRE(lf_context_validation_messages(ctx) == 0);
done:
    for (int k = 0; k < 3; k++) {
        lf_sim_destroy(&alone[k]);
        lf_sim_destroy(&many[k]);
        lf_heightmap_free(&hm[k]);
    }
    lf_context_destroy(&ctx);
}

/* The host's allocator: each block has a header of `align` bytes holding its
 * size, so reallocation can copy; counts of live and total allocations. */
typedef struct host_alloc {
    long live, total;
} host_alloc;

static void *VKAPI_CALL ha_alloc(void *user, size_t size, size_t align, VkSystemAllocationScope scope)
{
    host_alloc *h = user;
    size_t a = align < 16 ? 16 : align;
    void *p = NULL;
    if (size == 0 || posix_memalign(&p, a, a + size))
        return NULL;
    ((size_t *)((char *)p + a))[-1] = size;
    ((size_t *)((char *)p + a))[-2] = a;
    h->live++, h->total++;
    return (char *)p + a;
}

static void VKAPI_CALL ha_free(void *user, void *mem)
{
    if (!mem)
        return;
    host_alloc *h = user;
    size_t a = ((size_t *)mem)[-2];
    h->live--;
    free((char *)mem - a);
}

static void *VKAPI_CALL ha_realloc(void *user, void *old, size_t size, size_t align, VkSystemAllocationScope scope)
{
    if (!old)
        return ha_alloc(user, size, align, scope);
    if (size == 0) {
        ha_free(user, old);
        return NULL;
    }
    void *p = ha_alloc(user, size, align, scope);
    if (p) {
        size_t was = ((size_t *)old)[-1];
        memcpy(p, old, was < size ? was : size);
        ha_free(user, old);
    }
    return p;
}

static void test_host_integration(void)
{
    host_alloc h = { 0, 0 };
    VkAllocationCallbacks cb = { .pUserData = &h, .pfnAllocation = ha_alloc, .pfnReallocation = ha_realloc, .pfnFree = ha_free };
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .validation = true, .log = keep_error, .allocator = &cb }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return;
    long with_context = h.live; /* the context's own: its pipeline cache, the debug messenger */
    const char *ov[] = { "terrain.source=flat", "terrain.size_m=32", "vent.x_m=16", "vent.y_m=16", "vent.radius_m=2",
                         "vent.volume_m3=20", "numerics.max_particles=2000" };
    static lf_scene sc;
    lf_heightmap hm = { 0 };
    REQUIRE(lf_scene_load(&sc, NULL, ov, 7, err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_terrain_build(&sc.terrain, &hm, err, sizeof err) == LF_SUCCESS);
    lf_sim *sim = NULL;
    REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &sim) == LF_SUCCESS);
    REQUIRE(lf_sim_advance_to(sim, 0.5) == LF_SUCCESS);
    lf_stats s1;
    REQUIRE(lf_sim_read(sim, &s1, NULL, 0, NULL) == LF_SUCCESS);
    long during = h.live;
    size_t size = 0;
    REQUIRE(lf_context_pipeline_cache_data(ctx, NULL, &size) == LF_SUCCESS);
    void *data = size ? malloc(size) : NULL;
    REQUIRE(size > 0 && data);
    REQUIRE(lf_context_pipeline_cache_data(ctx, data, &size) == LF_SUCCESS);
    size_t small = size / 2;
    if (size > 1)
        REQUIRE(lf_context_pipeline_cache_data(ctx, data, &small) == LF_ERROR_LIMIT);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_sim_destroy(&sim);
    lf_context_destroy(&ctx);
    printf("host allocator: %ld allocations, %ld live with a simulation, %ld after the destroys; pipeline cache %zu bytes\n",
           h.total, during, h.live, size);
    REQUIRE(during > with_context); /* the simulation's objects came through the callbacks too */
    REQUIRE(h.live == 0);
    /* a second context seeded with the first one's cache data is created and runs the simulation alike */
    REQUIRE(lf_context_create(&(lf_context_desc){ .validation = true, .log = keep_error, .pipeline_cache_data = data,
                                                 .pipeline_cache_size = size },
                              &ctx) == LF_SUCCESS);
    lf_stats s2 = { 0 };
    if (ctx) {
        REQUIRE(lf_sim_create(ctx, &(lf_sim_desc){ .scene = &sc, .terrain = &hm }, &sim) == LF_SUCCESS);
        REQUIRE(lf_sim_advance_to(sim, 0.5) == LF_SUCCESS);
        REQUIRE(lf_sim_read(sim, &s2, NULL, 0, NULL) == LF_SUCCESS);
        REQUIRE(lf_context_validation_messages(ctx) == 0);
    }
    REQUIRE(s2.steps == s1.steps && s2.particles == s1.particles && s2.max_thickness_m == s1.max_thickness_m);
    REQUIRE(lf_context_pipeline_cache_data(NULL, NULL, &size) == INVALID);
    lf_sim_destroy(&sim);
    lf_context_destroy(&ctx);
    free(data);
    lf_heightmap_free(&hm);
}

int main(int argc, char **argv)
{
    int gpu = argc > 1 && !strcmp(argv[1], "--gpu");
    test_results();
    test_scene_misuse();
    test_terrain_misuse();
    test_handles_without_device();
    if (gpu) {
        test_with_device();
        test_two_contexts();
        test_advance_many();
        test_host_integration();
    }
    return TEST_SUMMARY();
}
