/* The thickness rasters hold the lava (issue 28, item 4): on each case the
 * gridded thickness (lf_sim_read_field LF_FIELD_THICKNESS, the CLI's
 * thickness_T) and the surface image's thickness channel integrate,
 * sum h cell^2, to the live lava's volume, the particles' sum V, within
 * 0.1 %. The independent expectation is the conservation law: the
 * particles' volumes, read back, against the grid. The hazard maximum, a
 * maximum over the run's samples of that field, is at least the thickness
 * everywhere (its sum is printed: it exceeds the volume as the lava moves).
 *   default SCENE.ini: the built-in scene (volcano, cooling, solidifying), to 300 s
 *   volume: test_validation's constant-volume release on flat ground
 *   edge: a flow on a plane that runs off the map's edge, sampled while it
 *         straddles it and after
 *   footprint: a release at rest against its exact footprint (a disc): the
 *         area with more than 1 cm of lava is the disc's within one
 *         terrain cell along the edge
 *   usage: test_raster [default SCENE.ini|volume|edge|footprint]   */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim/sim_internal.h"
#include "testsim.h"
#include "testcmd.h"

static lf_context *ctx;
static VkCommandPool pool;

static VkCommandBuffer begin(void) { return test_cmd_begin(ctx, pool); }

static void submit(VkCommandBuffer cmd) { test_cmd_submit(ctx, pool, cmd); }

static double grid_sum(const float *g, size_t n, size_t stride, double cell)
{
    double s = 0;
    for (size_t k = 0; k < n; k++)
        s += g[k * stride];
    return s * cell * cell;
}

/* The surface image's thickness channel (G), rebuilt after the last
 * advance, into out (nx * ny floats). */
static void surface_thickness(run *R, float *out)
{
    size_t nt = (size_t)R->hm.nx * R->hm.ny;
    lf_surface_info si;
    REQUIRE(lf_sim_surface(R->sim, &si) == LF_SUCCESS);
    lf_buffer rb;
    REQUIRE(lf_buffer_create(ctx, nt * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, &rb) == LF_SUCCESS);
    VkCommandBuffer cmd = begin();
    REQUIRE(lf_sim_record_surface(R->sim, cmd) == LF_SUCCESS);
    VkBufferImageCopy region = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
                                 .imageExtent = { (uint32_t)R->hm.nx, (uint32_t)R->hm.ny, 1 } };
    ctx->vk.vkCmdCopyImageToBuffer(cmd, (VkImage)(uintptr_t)si.image, VK_IMAGE_LAYOUT_GENERAL, rb.buf, 1, &region);
    VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                           .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
    ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
    submit(cmd);
    const float *img = rb.map;
    for (size_t k = 0; k < nt; k++)
        out[k] = img[4 * k + 1];
    lf_buffer_destroy(ctx, &rb);
}

/* Advances to each time and checks the rasters against the particles' sum.
 * Returns the live volume at the last time. */
static double check_times(run *R, const double *t, int n, bool hazard)
{
    size_t nt = (size_t)R->hm.nx * R->hm.ny;
    double c = R->hm.cell_m, live = 0;
    float *img = malloc(nt * sizeof(float)), *hz = malloc(nt * sizeof(float));
    for (int k = 0; k < n; k++) {
        REQUIRE(lf_sim_advance_to(R->sim, t[k]) == LF_SUCCESS);
        lf_stats s;
        uint32_t np = 0;
        REQUIRE(lf_sim_read(R->sim, &s, R->p, R->sc.numerics.max_particles, &np) == LF_SUCCESS);
        live = 0;
        for (uint32_t i = 0; i < np; i++)
            live += R->p[i].volume_m3;
        REQUIRE_REL(live, s.emitted_m3 - s.outflow_m3 - s.solidified_m3, 1e-6); /* the particles against the GPU ledger */
        REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_THICKNESS, R->field) == LF_SUCCESS);
        double grid = grid_sum(R->field, nt, 1, c);
        surface_thickness(R, img);
        double surf = grid_sum(img, nt, 1, c);
        printf("  t = %6.1f s: %u particles, live %.4f m3 (outflow %.4g, solidified %.4g): thickness %.4f m3 (%+.4f %%), "
               "surface image %.4f m3 (%+.4f %%)",
               s.t_s, np, live, s.outflow_m3, s.solidified_m3, grid, 100 * (grid / live - 1), surf, 100 * (surf / live - 1));
        REQUIRE(live > 0);
        REQUIRE(fabs(grid / live - 1) < 1e-3); /* false for NaN */
        REQUIRE(fabs(surf / live - 1) < 1e-3);
        if (hazard) {
            REQUIRE(lf_sim_read_field(R->sim, LF_FIELD_MAX_THICKNESS, hz) == LF_SUCCESS);
            double below = 0;
            for (size_t i = 0; i < nt; i++)
                below = fmax(below, R->field[i] - fmax(hz[i], 0.0f));
            double hsum = 0;
            for (size_t i = 0; i < nt; i++)
                hsum += fmax(hz[i], 0.0f);
            hsum *= c * c;
            printf(", hazard maximum %.4f m3 (%+.4f %%)", hsum, 100 * (hsum / live - 1));
            REQUIRE(below <= 0); /* the maximum is at least the thickness */
        }
        printf("\n");
    }
    free(img), free(hz);
    return live;
}

static void case_default(const char *path)
{
    run R;
    memset(&R, 0, sizeof R);
    char err[256];
    REQUIRE(lf_scene_load(&R.sc, path, (const char *const[]){ "hazard.outputs=on" }, 1, err, sizeof err) == LF_SUCCESS);
    REQUIRE(lf_terrain_build(&R.sc.terrain, &R.hm, err, sizeof err) == LF_SUCCESS);
    free(R.hm.crs);
    R.hm.crs = NULL;
    REQUIRE(run_start(&R, ctx, R.sc.numerics.velocity_model));
    static const double t[] = { 60, 300 };
    check_times(&R, t, 2, true);
    run_end(&R);
}

static void case_volume(void)
{
    run R;
    flat(&R, 80, 80, 1.0);
    R.sc.vents[0].volume_m3 = 400;
    R.sc.vents[0].radius_m = 7;
    R.sc.numerics.particle_spacing_m = 0.5;
    R.sc.hazard.outputs = true;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    static const double t[] = { 1, 50, 200 };
    check_times(&R, t, 3, true);
    run_end(&R);
}

/* A 6 degree plane falling towards +x, 60 x 30 m; the vent 8 m from the low
 * edge: the lava reaches the edge and leaves through it. */
static void case_edge(void)
{
    run R;
    flat(&R, 60, 30, 1.0);
    double s = tan(6 * M_PI / 180);
    for (int j = 0; j < 30; j++)
        for (int i = 0; i < 60; i++)
            R.hm.z[j * 60 + i] = (float)(s * (60 - i - 0.5));
    R.sc.vents[0].x_m = 52, R.sc.vents[0].y_m = 15, R.sc.vents[0].radius_m = 3;
    R.sc.vents[0].rate_m3s = 1.0;
    R.sc.vents[0].stop_s = 60;
    R.sc.lava.viscosity_pas = 300;
    R.sc.numerics.particle_spacing_m = 0.5;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    static const double t[] = { 20, 40, 60, 80 };
    check_times(&R, t, 4, false);
    lf_stats st;
    REQUIRE(lf_sim_read(R.sim, &st, NULL, 0, NULL) == LF_SUCCESS);
    printf("edge: %.4g m3 left the map\n", st.outflow_m3);
    REQUIRE(st.outflow_m3 > 1); /* the case did send lava over the edge */
    run_end(&R);
}

/* A 1 m thick disc of radius 10 m released on flat ground at 1 m particle
 * spacing, read at once (0.01 s, before it spreads a texel): the exact
 * footprint is the disc, pi r^2. The area where the raster has more than
 * 1 cm must match it within one terrain cell along the edge, 2 pi r cell. */
static void case_footprint(void)
{
    run R;
    flat(&R, 60, 60, 1.0);
    double r = 10;
    R.sc.vents[0].radius_m = r;
    R.sc.vents[0].volume_m3 = M_PI * r * r * 1.0;
    R.sc.numerics.particle_spacing_m = 1.0;
    R.sc.lava.viscosity_pas = 1e6;
    R.sc.hazard.outputs = true;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    static const double t[] = { 0.01 };
    check_times(&R, t, 1, true);
    size_t nt = 3600;
    double area = 0, hmax = 0;
    for (size_t k = 0; k < nt; k++) {
        area += R.field[k] > 0.01;
        hmax = fmax(hmax, R.field[k]);
    }
    double exact = M_PI * r * r, band = 2 * M_PI * r * R.hm.cell_m;
    printf("footprint: area above 1 cm %.0f m2, exact %.1f m2, difference %+.1f m2 (one cell along the edge: %.1f m2); "
           "max h %.3f m\n", area, exact, area - exact, band, hmax);
    REQUIRE(fabs(area - exact) <= band);
    run_end(&R);
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "volume";
    printf("raster case %s\n", which);
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, .queueFamilyIndex = ctx->queue_family };
    REQUIRE(ctx->vk.vkCreateCommandPool(ctx->device, &pci, NULL, &pool) == VK_SUCCESS);
    if (!strcmp(which, "default")) {
        REQUIRE(argc > 2);
        if (argc > 2)
            case_default(argv[2]);
    } else if (!strcmp(which, "volume")) {
        case_volume();
    } else if (!strcmp(which, "edge")) {
        case_edge();
    } else if (!strcmp(which, "footprint")) {
        case_footprint();
    } else {
        REQUIRE(!"unknown case");
    }
    ctx->vk.vkDestroyCommandPool(ctx->device, pool, NULL);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
