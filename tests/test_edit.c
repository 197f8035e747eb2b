/* Terrain edits on lavapipe, each case against an independent expectation:
 *   wall    a wall built across a flowing channel at t1 (a scene [edit],
 *           applied by lf_sim_advance_to) stops the lava: no particle and no
 *           thickness beyond it at the end, where a control run without the
 *           wall gets past; the ledger is exact
 *   trench  a diagonal trench cut into a plane captures a flow: the flow's
 *           centroid moves sideways along the trench's direction, a control
 *           run's does not
 *   raise   terrain raised under standing lava (recorded into a host command
 *           buffer): the field's terrain and the surface image equal the CPU
 *           reference of the edit, every particle stays in the domain and
 *           finite, the ledger is exact, and the lava drains off the new
 *           bump (its terrain gradient was recomputed) where a control pool
 *           stays
 *   cli     a scene with [edit] sections run through the CLI: terrain_final.asc
 *           is the CPU reference of the edits, in time order, applied to the
 *           initial terrain (isothermal: no deposit); an edit after end_s is not
 *   usage: test_edit wall|trench|raise|cli [LAVAFLOW] */
#include <string.h>
#include "ref/ref.h"
#include "sim/sim_internal.h"
#include "testsim.h"
#include "testcmd.h"

static lf_context *ctx;
static VkCommandPool pool;

/* emitted = live + outflow + solidified, as particle counts times volume
 * (lf_stats is counts x v0 in double): the live volume summed over the
 * particles read back equals it to float rounding of each V. */
static void ledger(const lf_stats *s)
{
    REQUIRE_REL(s->emitted_m3, s->lava_m3 + s->solidified_m3 + s->outflow_m3, 1e-6);
}

/* A plane sloping down towards +x at slope_deg, cell 1 m, as testsim's flat. */
static void plane(run *R, int nx, int ny, double slope_deg)
{
    flat(R, nx, ny, 1.0);
    double s = tan(slope_deg * M_PI / 180);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++)
            R->hm.z[j * nx + i] = (float)(s * (nx - i - 0.5));
}

/* ---- wall ---- */

static void wall_run(bool with_wall, double *beyond_h, uint32_t *beyond_p, double *front_x)
{
    run R;
    plane(&R, 100, 40, 8);
    /* a channel along x at y = 20, 10 m wide, banks rising 0.5 m per m */
    for (int j = 0; j < 40; j++)
        for (int i = 0; i < 100; i++) {
            double d = fabs(j + 0.5 - 20) - 5;
            if (d > 0)
                R.hm.z[j * 100 + i] += (float)(0.5 * d);
        }
    R.sc.vents[0].x_m = 8, R.sc.vents[0].y_m = 20, R.sc.vents[0].radius_m = 3;
    R.sc.vents[0].rate_m3s = 2.0;
    R.sc.lava.viscosity_pas = 200;
    R.sc.numerics.particle_spacing_m = 1.0;
    if (with_wall) {
        R.sc.n_edits = 1;
        R.sc.edits[0] = (lf_scene_edit){ .at_s = 40, .name = "wall",
                                         .edit = { .shape = LF_EDIT_LINE, .op = LF_EDIT_RAISE, .n_points = 2,
                                                   .points_m = { { 60, 0 }, { 60, 40 } }, .width_m = 4, .height_m = 6,
                                                   .falloff_m = 1 } };
    }
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    lf_stats s;
    uint32_t np = 0;
    REQUIRE(lf_sim_advance_to(R.sim, 40) == LF_SUCCESS);
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    double fx = 0;
    for (uint32_t i = 0; i < np; i++)
        fx = fmax(fx, R.p[i].x_m);
    printf("  %s: t = 40 s (the wall's time), front at x = %.1f m, %u particles\n", with_wall ? "wall" : "control", fx, np);
    REQUIRE(fx < 57 && fx > 25); /* flowing, and short of the wall */
    REQUIRE(lf_sim_advance_to(R.sim, 150) == LF_SUCCESS);
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
    *beyond_p = 0;
    *beyond_h = 0;
    *front_x = 0;
    for (uint32_t i = 0; i < np; i++) {
        *beyond_p += R.p[i].x_m > 63; /* the wall's far foot: 60 + 2 + 1 m of falloff */
        *front_x = fmax(*front_x, R.p[i].x_m);
    }
    for (int j = 0; j < 40; j++)
        for (int i = 63; i < 100; i++)
            *beyond_h = fmax(*beyond_h, R.field[j * 100 + i]);
    printf("  %s: t = 150 s, front at x = %.1f m, %u particles beyond x = 63 m, thickest there %.3g m, outflow %.3g m3\n",
           with_wall ? "wall" : "control", *front_x, *beyond_p, *beyond_h, s.outflow_m3);
    REQUIRE(s.emitted_m3 > 150);
    ledger(&s);
    run_end(&R);
}

static void case_wall(void)
{
    double h_wall, h_ctrl, fx_wall, fx_ctrl;
    uint32_t p_wall, p_ctrl;
    wall_run(false, &h_ctrl, &p_ctrl, &fx_ctrl);
    wall_run(true, &h_wall, &p_wall, &fx_wall);
    REQUIRE(p_ctrl > 50 && h_ctrl > 0.05); /* without the wall the lava gets past */
    REQUIRE(p_wall == 0);
    REQUIRE(h_wall == 0);
}

/* ---- trench ---- */

static void trench_run(bool with_trench, double *cx, double *cy, double *dir)
{
    run R;
    plane(&R, 110, 70, 5);
    R.sc.vents[0].x_m = 12, R.sc.vents[0].y_m = 20, R.sc.vents[0].radius_m = 3;
    R.sc.vents[0].rate_m3s = 1.0;
    R.sc.lava.viscosity_pas = 300;
    R.sc.numerics.particle_spacing_m = 1.0;
    double ang = 25 * M_PI / 180;
    *dir = tan(ang);
    if (with_trench) {
        R.sc.n_edits = 1;
        R.sc.edits[0] = (lf_scene_edit){ .at_s = 0, .name = "trench",
                                         .edit = { .shape = LF_EDIT_LINE, .op = LF_EDIT_LOWER, .n_points = 2,
                                                   .points_m = { { 12, 20 }, { 12 + 95 * cos(ang), 20 + 95 * sin(ang) } },
                                                   .width_m = 6, .height_m = 2, .falloff_m = 1.5 } };
    }
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    REQUIRE(lf_sim_advance_to(R.sim, 120) == LF_SUCCESS);
    lf_stats s;
    uint32_t np = 0;
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    double sx = 0, sy = 0, sv = 0;
    for (uint32_t i = 0; i < np; i++) {
        sx += R.p[i].volume_m3 * R.p[i].x_m;
        sy += R.p[i].volume_m3 * R.p[i].y_m;
        sv += R.p[i].volume_m3;
    }
    *cx = sx / sv, *cy = sy / sv;
    printf("  %s: %u particles, centroid (%.2f, %.2f) m: %.2f m downhill of the vent, %+.2f m sideways\n",
           with_trench ? "trench" : "control", np, *cx, *cy, *cx - 12, *cy - 20);
    REQUIRE(np > 100);
    ledger(&s);
    run_end(&R);
}

static void case_trench(void)
{
    double cx0, cy0, cx1, cy1, dir;
    trench_run(false, &cx0, &cy0, &dir);
    trench_run(true, &cx1, &cy1, &dir);
    double along = cx1 - 12, side = cy1 - 20;
    printf("  trench: sideways / downhill %.3f, the trench's tan(25 deg) %.3f; control %.3f\n", side / along, dir,
           (cy0 - 20) / (cx0 - 12));
    REQUIRE(cx0 - 12 > 10 && along > 10);                /* both flowed */
    REQUIRE(fabs(cy0 - 20) < 0.05 * (cx0 - 12));         /* the control goes straight down */
    REQUIRE(side / along > 0.7 * dir && side / along < 1.3 * dir); /* the trench's direction */
}

/* ---- raise ---- */

static VkCommandBuffer begin(void) { return test_cmd_begin(ctx, pool); }

static void submit(VkCommandBuffer cmd) { test_cmd_submit(ctx, pool, cmd); }

/* Mean thickness over the texels within r of the centre. */
static double mean_h(const run *R, double x0, double y0, double r)
{
    double s = 0;
    int n = 0;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            if (hypot(i + 0.5 - x0, j + 0.5 - y0) < r) {
                s += R->field[j * R->hm.nx + i];
                n++;
            }
    return n ? s / n : 0;
}

static double raise_run(bool edit)
{
    run R;
    flat(&R, 60, 60, 1.0);
    R.sc.vents[0].radius_m = 12;
    R.sc.vents[0].volume_m3 = M_PI * 144 * 1.0; /* a 1 m pool */
    R.sc.lava.viscosity_pas = 2e4;
    R.sc.numerics.particle_spacing_m = 1.0;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_LOCAL));
    REQUIRE(lf_sim_advance_to(R.sim, 5) == LF_SUCCESS);
    lf_terrain_edit e = { .shape = LF_EDIT_DISC, .op = LF_EDIT_RAISE, .n_points = 1, .points_m = { { 30, 30 } },
                          .radius_m = 4, .height_m = 3, .falloff_m = 3 };
    size_t nt = 3600;
    float *want = malloc(nt * sizeof(float)), *got = malloc(nt * sizeof(float));
    memcpy(want, R.hm.z, nt * sizeof(float));
    if (edit) {
        /* into a host command buffer, with the surface after it */
        lf_surface_info si;
        REQUIRE(lf_sim_surface(R.sim, &si) == LF_SUCCESS);
        lf_buffer rb;
        REQUIRE(lf_buffer_create(ctx, nt * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, &rb) == LF_SUCCESS);
        VkCommandBuffer cmd = begin();
        REQUIRE(lf_sim_record_terrain_edit(R.sim, cmd, &e) == LF_SUCCESS);
        REQUIRE(lf_sim_record_surface(R.sim, cmd) == LF_SUCCESS);
        VkBufferImageCopy region = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { 60, 60, 1 } };
        ctx->vk.vkCmdCopyImageToBuffer(cmd, (VkImage)(uintptr_t)si.image, VK_IMAGE_LAYOUT_GENERAL, rb.buf, 1, &region);
        VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                               .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
        ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
        submit(cmd);
        SimParams prm = R.sim->params;
        uint32_t changed = lf_ref_terrain_edit(&prm, &e, want, NULL);
        REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TERRAIN, got) == LF_SUCCESS);
        const float *img = rb.map;
        double dz = 0, di = 0;
        for (size_t k = 0; k < nt; k++) {
            dz = fmax(dz, fabs((double)got[k] - want[k]));
            di = fmax(di, fabs((double)img[4 * k] - want[k]));
        }
        printf("  edit: %u texels raised; terrain vs CPU reference max |dz| %.3g m, surface image R %.3g m\n", changed, dz, di);
        REQUIRE(changed > 100);
        REQUIRE(dz < 1e-5 && di < 1e-5);
        lf_buffer_destroy(ctx, &rb);
    }
    REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
    double h0 = mean_h(&R, 30, 30, 3);
    REQUIRE(lf_sim_advance_to(R.sim, 60) == LF_SUCCESS);
    lf_stats s;
    uint32_t np = 0;
    REQUIRE(lf_sim_read(R.sim, &s, R.p, R.sc.numerics.max_particles, &np) == LF_SUCCESS);
    REQUIRE(lf_sim_read_thickness(R.sim, R.field) == LF_SUCCESS);
    double h1 = mean_h(&R, 30, 30, 3);
    uint32_t bad = 0;
    for (uint32_t i = 0; i < np; i++) {
        const lf_particle *p = &R.p[i];
        bad += !(p->x_m >= 0 && p->x_m <= 60 && p->y_m >= 0 && p->y_m <= 60 && isfinite(p->thickness_m) &&
                 p->thickness_m >= 0 && isfinite(p->u_ms) && isfinite(p->v_ms) && isfinite(p->volume_m3));
    }
    REQUIRE(lf_sim_read_field(R.sim, LF_FIELD_TERRAIN, got) == LF_SUCCESS);
    double dz = 0;
    for (size_t k = 0; k < nt; k++)
        dz = fmax(dz, fabs((double)got[k] - want[k]));
    printf("  %s: %u particles, %u outside the domain or not finite; centre thickness %.3f -> %.3f m; terrain drift %.3g m\n",
           edit ? "raised" : "control", np, bad, h0, h1, dz);
    REQUIRE(np > 300 && bad == 0);
    REQUIRE(dz < 1e-5); /* steps never touch the terrain (isothermal) */
    ledger(&s);
    free(want);
    free(got);
    run_end(&R);
    return h1 / h0;
}

static void case_raise(void)
{
    double ctrl = raise_run(false), raised = raise_run(true);
    printf("  centre thickness kept: raised %.3f, control %.3f\n", raised, ctrl);
    REQUIRE(raised < 0.7 * ctrl); /* it drains off the bump: the gradient saw the edit */
}

/* ---- cli ---- */

static const char cli_scene[] = "[terrain]\nsource = plane\nsize_m = 80 60\ncell_m = 1\nslope_deg = 6\n"
                                "[vent]\nx_m = 15\ny_m = 30\nradius_m = 3\nrate_m3s = 1\n"
                                "[lava]\nviscosity_pas = 3000\n"
                                "[run]\nend_s = 30\noutput_times_s = 30\n"
                                "[edit wall]\nat_s = 10\nshape = line\npoints_m = 40 10, 40 50, 55 55\nwidth_m = 4\n"
                                "op = raise\nheight_m = 3\nfalloff_m = 1\n"
                                "[edit pad]\nat_s = 5\nshape = box\npoints_m = 60 20\nwidth_m = 6\nlength_m = 14\n"
                                "angle_deg = 30\nop = set\nheight_m = 2\nfalloff_m = 2\n"
                                "[edit pit]\nat_s = 30\nshape = disc\npoints_m = 25 45\nradius_m = 4\nop = carve\n"
                                "height_m = 1\nfalloff_m = 3\n"
                                "[edit mound]\nat_s = 0\nshape = disc\npoints_m = 70 50\nradius_m = 3\nop = build\n"
                                "height_m = 9\nfalloff_m = 2.5\n"
                                "[edit late]\nat_s = 31\nshape = disc\npoints_m = 40 30\nradius_m = 10\nop = raise\n"
                                "height_m = 50\n";

static int by_time(const void *a, const void *b)
{
    const lf_scene_edit *x = a, *y = b;
    return (x->at_s > y->at_s) - (x->at_s < y->at_s);
}

static void case_cli(const char *lavaflow)
{
    char dir[128];
    REQUIRE(test_mkdtemp(dir, sizeof dir, "lf_test_edit"));
    char path[512], cmd[2048];
    snprintf(path, sizeof path, "%s/edits.ini", dir);
    FILE *f = fopen(path, "w");
    REQUIRE(f != NULL);
    if (!f)
        return;
    fputs(cli_scene, f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "'%s' run '%s' --out '%s/out' --quiet", lavaflow, path, dir);
    REQUIRE(system(cmd) == 0);
    /* the reference: the scene's terrain, the edits in time order */
    lf_scene sc;
    char err[512];
    REQUIRE(lf_scene_load(&sc, path, NULL, 0, err, sizeof err) == LF_SUCCESS);
    REQUIRE(sc.n_edits == 5);
    lf_heightmap hm;
    REQUIRE(lf_terrain_build(&sc.terrain, &hm, err, sizeof err) == LF_SUCCESS);
    SimParams prm = { .tnx = (uint32_t)hm.nx, .tny = (uint32_t)hm.ny, .tcell = (float)hm.cell_m };
    qsort(sc.edits, (size_t)sc.n_edits, sizeof sc.edits[0], by_time);
    size_t nt = (size_t)hm.nx * hm.ny;
    float *z0 = malloc(nt * sizeof(float));
    memcpy(z0, hm.z, nt * sizeof(float));
    uint32_t changed = 0;
    for (int k = 0; k < sc.n_edits; k++)
        if (sc.edits[k].at_s <= sc.run.end_s)
            changed += lf_ref_terrain_edit(&prm, &sc.edits[k].edit, hm.z, NULL);
    /* terrain_final.asc: six header lines, then rows from the north */
    snprintf(path, sizeof path, "%s/out/terrain_final.asc", dir);
    f = fopen(path, "r");
    REQUIRE(f != NULL);
    double worst = 0, moved = 0;
    size_t n = 0;
    if (f) {
        char line[256];
        for (int k = 0; k < 6; k++)
            REQUIRE(fgets(line, sizeof line, f) != NULL);
        for (int j = hm.ny - 1; j >= 0; j--)
            for (int i = 0; i < hm.nx; i++) {
                double v;
                if (fscanf(f, "%lf", &v) != 1)
                    continue;
                size_t k = (size_t)j * hm.nx + i;
                /* %.6g in the file: 6 significant digits */
                worst = fmax(worst, fabs(v - hm.z[k]) / fmax(1e-5, 1e-6 * fabs(hm.z[k]) + 1e-5));
                moved = fmax(moved, fabs(v - z0[k]));
                n++;
            }
        fclose(f);
    }
    printf("  cli: %zu texels read, %u changed by the reference edits; largest change %.3f m; worst error %.3g of the "
           "file's rounding\n",
           n, changed, moved, worst);
    REQUIRE(n == nt);
    REQUIRE(changed > 200);
    REQUIRE(worst <= 1.0);
    REQUIRE(moved > 2.5 && moved < 40); /* the edits, and not the late one (50 m) */
    free(z0);
    lf_heightmap_free(&hm);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    REQUIRE(system(cmd) == 0);
}

int main(int argc, char **argv)
{
    const char *which = argc > 1 ? argv[1] : "wall";
    printf("edit case %s\n", which);
    if (!strcmp(which, "cli")) {
        REQUIRE(argc > 2);
        if (argc > 2)
            case_cli(argv[2]);
        return TEST_SUMMARY();
    }
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, .queueFamilyIndex = ctx->queue_family };
    REQUIRE(ctx->vk.vkCreateCommandPool(ctx->device, &pci, NULL, &pool) == VK_SUCCESS);
    if (!strcmp(which, "wall"))
        case_wall();
    else if (!strcmp(which, "trench"))
        case_trench();
    else if (!strcmp(which, "raise"))
        case_raise();
    else
        REQUIRE(!"unknown case");
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    ctx->vk.vkDestroyCommandPool(ctx->device, pool, NULL);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
