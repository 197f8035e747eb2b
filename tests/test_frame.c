/*
 * The drop-in path (lavaflow.h, "drop-in") against the CPU-driven one:
 *  - frames recorded into a host command buffer reach the same state as
 *    lf_sim_advance_to to the same times (clock, ledger, every particle);
 *  - the surface image holds exactly what lf_sim_read_field reads back;
 *  - the image exists only once asked for; moving a vent moves the emission;
 *  - misuse is refused.
 */
#include <string.h>
#include "sim/sim_internal.h"
#include "testsim.h"
#include "testcmd.h"

static lf_context *ctx;
static VkCommandPool pool;

static void scene(run *R)
{
    flat(R, 96, 64, 1.0);
    R->sc.numerics.max_particles = 4000;
    R->sc.vents[0].x_m = 30;
    R->sc.vents[0].rate_m3s = 10;
    R->sc.effects.thermal = true;
    R->sc.effects.solidify = true;
    R->sc.thermal.solidus_k = 1412; /* some of it freezes within the run */
    /* the implicit integrator: lf_sim_advance_to's batches record
     * fewer iterations than a frame, and at this rate a solve runs out of
     * them and is redone (docs/METHOD.md §8); the attempt that ran out must
     * leave no trace for the two paths to agree. (auto would take more than
     * the frames' 64 steps in a frame here.) */
    R->sc.numerics.integrator = LF_INTEGRATOR_IMPLICIT;
    for (int j = 0; j < R->hm.ny; j++)
        for (int i = 0; i < R->hm.nx; i++)
            R->hm.z[j * R->hm.nx + i] = (float)(-0.05 * i); /* 3 degrees down to the east */
}

static int by_id(const void *a, const void *b)
{
    const lf_particle *p = a, *q = b;
    return (p->id > q->id) - (p->id < q->id);
}

static VkCommandBuffer begin(void) { return test_cmd_begin(ctx, pool); }

static void submit(VkCommandBuffer cmd) { test_cmd_submit(ctx, pool, cmd); }

static bool has_surface_buffer(const lf_sim *sim)
{
    lf_buffer_report b[32];
    uint32_t n = lf_sim_buffers(sim, b, 32);
    for (uint32_t k = 0; k < n && k < 32; k++)
        if (!strcmp(b[k].name, "surface_image"))
            return true;
    return false;
}

int main(void)
{
    if (lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) != LF_SUCCESS)
        return 1;
    VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, .queueFamilyIndex = ctx->queue_family };
    REQUIRE(ctx->vk.vkCreateCommandPool(ctx->device, &pci, NULL, &pool) == VK_SUCCESS);

    run A = { 0 }, B = { 0 };
    scene(&A);
    scene(&B);
    REQUIRE(run_start(&A, ctx, LF_VELOCITY_GREEN));
    REQUIRE(run_start(&B, ctx, LF_VELOCITY_GREEN));
    REQUIRE(!has_surface_buffer(B.sim)); /* rendering costs nothing until asked for */

    /* A: the CPU drives; B: frames in a host command buffer, 2 s each. */
    const int frames = 30;
    const double adv = 2.0;
    for (int f = 1; f <= frames; f++) {
        REQUIRE(lf_sim_advance_to(A.sim, f * adv) == LF_SUCCESS);
        VkCommandBuffer cmd = begin();
        REQUIRE(lf_sim_record_frame(B.sim, cmd, &(lf_frame_desc){ .advance_s = adv, .max_steps = 64 }) == LF_SUCCESS);
        submit(cmd);
    }
    REQUIRE(has_surface_buffer(B.sim));
    lf_stats sa, sb, pb;
    uint32_t na = 0, nb = 0;
    REQUIRE(lf_sim_poll(B.sim, &pb) == LF_SUCCESS);
    REQUIRE(lf_sim_read(A.sim, &sa, A.p, A.sc.numerics.max_particles, &na) == LF_SUCCESS);
    REQUIRE(lf_sim_read(B.sim, &sb, B.p, B.sc.numerics.max_particles, &nb) == LF_SUCCESS);
    printf("advance_to: t = %.4f s, %llu steps, %u particles, %.1f m3 solidified, %llu solve iterations, %u refused\n", sa.t_s,
           (unsigned long long)sa.steps, na, sa.solidified_m3, (unsigned long long)sa.implicit_iterations, sa.implicit_retries);
    printf("frames:     t = %.4f s, %llu steps, %u particles, %.1f m3 solidified, %llu solve iterations, %u refused\n", sb.t_s,
           (unsigned long long)sb.steps, nb, sb.solidified_m3, (unsigned long long)sb.implicit_iterations, sb.implicit_retries);
    REQUIRE_FEQ(sb.t_s, frames * adv, 1e-3);
    REQUIRE_FEQ(sa.t_s, sb.t_s, 1e-3);
    REQUIRE(na == nb && na > 50);
    REQUIRE(sa.steps == sb.steps);
    /* the iterations of the attempts that ran out: the redo is what this checks */
    REQUIRE(sa.implicit_iterations > sb.implicit_iterations);
    REQUIRE_FEQ(sa.emitted_m3, sb.emitted_m3, 1e-3);
    REQUIRE_FEQ(sa.solidified_m3, sb.solidified_m3, 1e-3);
    REQUIRE(sb.solidified_m3 > 0);
    /* poll: the same counters without a read-back */
    REQUIRE(pb.particles == nb && pb.steps == sb.steps);
    REQUIRE_FEQ(pb.t_s, sb.t_s, 0);
    REQUIRE_FEQ(pb.lava_m3, sb.lava_m3, 1e-3 * sb.lava_m3);
    double worst = 0;
    if (na == nb) {
        qsort(A.p, na, sizeof *A.p, by_id);
        qsort(B.p, nb, sizeof *B.p, by_id);
        for (uint32_t k = 0; k < na; k++) {
            REQUIRE(A.p[k].id == B.p[k].id);
            double d = hypot(A.p[k].x_m - B.p[k].x_m, A.p[k].y_m - B.p[k].y_m);
            worst = d > worst ? d : worst;
        }
    }
    printf("largest particle distance between the two paths: %.2e m\n", worst);
    REQUIRE(worst < 1e-3);

    /* The surface image against the fields read back through the API. */
    lf_surface_info s;
    REQUIRE(lf_sim_surface(B.sim, &s) == LF_SUCCESS);
    REQUIRE(s.width == (uint32_t)B.hm.nx && s.height == (uint32_t)B.hm.ny && s.format == VK_FORMAT_R32G32B32A32_SFLOAT &&
            s.layout == VK_IMAGE_LAYOUT_GENERAL && s.image && s.view);
    size_t nt = (size_t)s.width * s.height;
    lf_buffer rb;
    REQUIRE(lf_buffer_create(ctx, nt * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, &rb) == LF_SUCCESS);
    VkCommandBuffer cmd = begin();
    REQUIRE(lf_sim_record_surface(B.sim, cmd) == LF_SUCCESS);
    VkBufferImageCopy region = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { s.width, s.height, 1 } };
    ctx->vk.vkCmdCopyImageToBuffer(cmd, (VkImage)(uintptr_t)s.image, VK_IMAGE_LAYOUT_GENERAL, rb.buf, 1, &region);
    VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                           .dstAccessMask = VK_ACCESS_HOST_READ_BIT };
    ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, NULL, 0, NULL);
    submit(cmd);
    float *img = rb.map;
    float *f[4];
    static const lf_field which[4] = { LF_FIELD_TERRAIN, LF_FIELD_THICKNESS, LF_FIELD_TEMPERATURE, LF_FIELD_DEPOSIT };
    for (int c = 0; c < 4; c++) {
        f[c] = malloc(nt * sizeof(float));
        REQUIRE(lf_sim_read_field(B.sim, which[c], f[c]) == LF_SUCCESS);
    }
    size_t bad[4] = { 0 }, lava = 0, deposit = 0;
    for (size_t k = 0; k < nt; k++)
        for (int c = 0; c < 4; c++) {
            float want = c == 2 && isnan(f[2][k]) ? 0.0f : f[c][k];
            float got = img[4 * k + c];
            bad[c] += !(fabsf(got - want) <= 1e-5f * fmaxf(1.0f, fabsf(want)));
            lava += c == 1 && want > 0;
            deposit += c == 3 && want > 0;
        }
    printf("surface image: %zu lava texels, %zu deposit texels; mismatches R %zu, G %zu, B %zu, A %zu\n", lava, deposit, bad[0],
           bad[1], bad[2], bad[3]);
    REQUIRE(lava > 20 && deposit > 0);
    REQUIRE(bad[0] == 0 && bad[1] == 0 && bad[2] == 0 && bad[3] == 0);
    for (int c = 0; c < 4; c++)
        free(f[c]);
    lf_buffer_destroy(ctx, &rb);

    /* Moving the vent moves the emission: particles emitted afterwards start
     * within the vent radius (plus one kernel of spreading) of the new site. */
    REQUIRE(lf_sim_set_vent_position(B.sim, 0, 70, 20) == LF_SUCCESS);
    uint32_t next_id = 0;
    for (uint32_t k = 0; k < nb; k++)
        next_id = B.p[k].id + 1 > next_id ? B.p[k].id + 1 : next_id;
    REQUIRE(lf_sim_advance_to(B.sim, frames * adv + 1.0) == LF_SUCCESS);
    REQUIRE(lf_sim_read(B.sim, NULL, B.p, B.sc.numerics.max_particles, &nb) == LF_SUCCESS);
    uint32_t fresh = 0, near = 0;
    for (uint32_t k = 0; k < nb; k++)
        if (B.p[k].id >= next_id) {
            fresh++;
            near += hypot(B.p[k].x_m - 70, B.p[k].y_m - 20) < 3 + 2.0;
        }
    printf("after the move: %u new particles, %u of them at the new site\n", fresh, near);
    REQUIRE(fresh > 0 && near == fresh);

    /* misuse */
    cmd = begin();
    REQUIRE(lf_sim_record_frame(NULL, cmd, &(lf_frame_desc){ .advance_s = 1 }) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_record_frame(B.sim, NULL, &(lf_frame_desc){ .advance_s = 1 }) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_record_frame(B.sim, cmd, NULL) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_record_frame(B.sim, cmd, &(lf_frame_desc){ .advance_s = -1 }) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_record_frame(B.sim, cmd, &(lf_frame_desc){ .advance_s = NAN }) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_record_surface(NULL, cmd) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_record_surface(B.sim, NULL) == LF_ERROR_INVALID_ARGUMENT);
    submit(cmd); /* nothing recorded */
    REQUIRE(lf_sim_surface(NULL, &s) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_surface(B.sim, NULL) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_poll(NULL, &sb) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_poll(B.sim, NULL) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_set_vent_position(B.sim, 1, 10, 10) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_set_vent_position(B.sim, -1, 10, 10) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_set_vent_position(B.sim, 0, -5, 10) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_set_vent_position(B.sim, 0, 10, 1e9) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_set_vent_position(B.sim, 0, NAN, 10) == LF_ERROR_INVALID_ARGUMENT);
    REQUIRE(lf_sim_set_vent_position(NULL, 0, 10, 10) == LF_ERROR_INVALID_ARGUMENT);

    run_end(&A);
    run_end(&B);
    ctx->vk.vkDestroyCommandPool(ctx->device, pool, NULL);
    uint32_t vm = lf_context_validation_messages(ctx);
    printf("validation messages: %u\n", vm);
    REQUIRE(vm == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
