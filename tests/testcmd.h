/* A one-shot command buffer for the tests that record lavaflow's work
 * themselves, as a host does (test_frame, test_edit): begin, then submit and
 * wait. Internal: the context's function table (src/vk/vk.h). */
#ifndef LF_TESTCMD_H
#define LF_TESTCMD_H

#include "vk/vk.h"
#include "testutil.h"

static inline VkCommandBuffer test_cmd_begin(lf_context *ctx, VkCommandPool pool)
{
    VkCommandBuffer cmd;
    VkCommandBufferAllocateInfo ai = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = pool,
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1 };
    ctx->vk.vkAllocateCommandBuffers(ctx->device, &ai, &cmd);
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO };
    ctx->vk.vkBeginCommandBuffer(cmd, &bi);
    return cmd;
}

static inline void test_cmd_submit(lf_context *ctx, VkCommandPool pool, VkCommandBuffer cmd)
{
    ctx->vk.vkEndCommandBuffer(cmd);
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cmd };
    REQUIRE(ctx->vk.vkQueueSubmit(ctx->queue, 1, &si, VK_NULL_HANDLE) == VK_SUCCESS);
    REQUIRE(ctx->vk.vkQueueWaitIdle(ctx->queue) == VK_SUCCESS);
    ctx->vk.vkFreeCommandBuffers(ctx->device, pool, 1, &cmd);
}

#endif
