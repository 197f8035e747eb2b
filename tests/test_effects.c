/* The pass graph follows the scene's effects (issue 7): for isothermal,
 * thermal and thermal + solidify scenes the step's pass list, the dispatch
 * counts and the pipelines are exactly the expected ones, and a disabled
 * effect allocates no memory beyond a 16-byte placeholder binding. */
#include <string.h>
#include "sim/sim_internal.h"
#include "testsim.h"

static const char *const core[] = { "step_begin", "grid_key", "scan_reduce", "scan_top", "scan_down", "grid_scatter",
                                    "grid_cell_sort", "grid_reorder", "thickness", "gradient", "velocity", "step_end" };

static void check_effects(lf_context *ctx, bool thermal, bool solidify)
{
    run R;
    flat(&R, 60, 60, 1.0);
    R.sc.effects.thermal = thermal;
    R.sc.effects.solidify = solidify;
    R.sc.vents[0].rate_m3s = 1;
    REQUIRE(run_start(&R, ctx, LF_VELOCITY_GREEN));
    REQUIRE(lf_sim_advance_to(R.sim, 20) == LF_SUCCESS);
    lf_stats s;
    uint32_t np;
    REQUIRE(lf_sim_read(R.sim, &s, NULL, 0, &np) == LF_SUCCESS);
    REQUIRE(s.steps > 0);

    /* the expected list, in order */
    const char *want[24];
    int n = 0;
    for (size_t i = 0; i < sizeof core / sizeof core[0]; i++)
        want[n++] = core[i];
    if (thermal)
        want[n++] = "heat";
    if (solidify) {
        want[n++] = "solidify_plan";
        want[n++] = "deposit";
        want[n++] = "terrain_gradient";
    }
    want[n++] = "advect";
    want[n++] = "emit";
    lf_pass_report p[32];
    uint32_t got = lf_sim_passes(R.sim, p, 32);
    REQUIRE(got == (uint32_t)n);
    for (int i = 0; i < n && i < (int)got; i++) {
        REQUIRE(!strcmp(p[i].name, want[i]));
        uint32_t per = !strcmp(want[i], "thickness") ? 2 : 1;
        REQUIRE(p[i].per_step == per);
        REQUIRE(p[i].dispatches == per * s.steps);
    }
    /* pipelines: the step's passes plus field (outputs); terrain_gradient
     * (creation) and nothing else */
    int pipes = 0;
    for (int i = 0; i < LF_PASS_COUNT; i++)
        pipes += R.sim->pipe[i] != VK_NULL_HANDLE;
    REQUIRE(pipes == n + 1 + !solidify);
    REQUIRE((R.sim->pipe[LF_PASS_HEAT] != VK_NULL_HANDLE) == thermal);
    REQUIRE((R.sim->pipe[LF_PASS_DEPOSIT] != VK_NULL_HANDLE) == solidify);
    /* memory: the deposit grid exists only with solidify */
    lf_buffer_report b[32];
    uint32_t nb = lf_sim_buffers(R.sim, b, 32);
    bool found = false;
    for (uint32_t i = 0; i < nb && i < 32; i++)
        if (!strcmp(b[i].name, "deposit")) {
            found = true;
            REQUIRE(b[i].bytes == (solidify ? 60u * 60u * 4u : 16u));
        }
    REQUIRE(found);
    printf("thermal %s, solidify %s: %d passes, %d pipelines, %llu steps\n", thermal ? "on" : "off", solidify ? "on" : "off", n,
           pipes, (unsigned long long)s.steps);
    run_end(&R);
}

int main(void)
{
    lf_context *ctx = NULL;
    REQUIRE(lf_context_create(&(lf_context_desc){ .log = log_cb, .validation = true }, &ctx) == LF_SUCCESS);
    if (!ctx)
        return TEST_SUMMARY();
    check_effects(ctx, false, false);
    check_effects(ctx, true, false);
    check_effects(ctx, true, true);
    REQUIRE(lf_context_validation_messages(ctx) == 0);
    lf_context_destroy(&ctx);
    return TEST_SUMMARY();
}
