/* Buffers, one-shot submissions and barriers. Each buffer owns its memory:
 * the simulation has a couple of dozen, so a sub-allocator would buy nothing. */
#include <string.h>
#include "vk/vk.h"

static int find_memory(const lf_context *ctx, uint32_t bits, VkMemoryPropertyFlags want)
{
    for (uint32_t i = 0; i < ctx->mem.memoryTypeCount; i++)
        if ((bits & (1u << i)) && (ctx->mem.memoryTypes[i].propertyFlags & want) == want)
            return (int)i;
    return -1;
}

lf_result lf_buffer_create(lf_context *ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host,
                           lf_buffer *out)
{
    lf_result res = LF_SUCCESS;
    memset(out, 0, sizeof *out);
    if (size == 0)
        size = 16;
    size = (size + 15) & ~(VkDeviceSize)15;
    VkBufferCreateInfo bci = {
        .sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
        .size = size,
        .usage = usage,
        .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
    };
    VK_CHECK(ctx, ctx->vk.vkCreateBuffer(ctx->device, &bci, ctx->alloc, &out->buf));
    VkMemoryRequirements req;
    ctx->vk.vkGetBufferMemoryRequirements(ctx->device, out->buf, &req);
    int type = host ? find_memory(ctx, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)
                    : find_memory(ctx, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (type < 0 && !host)
        type = find_memory(ctx, req.memoryTypeBits, 0);
    if (type < 0) {
        lf_log(&ctx->log, LF_LOG_ERROR, "no suitable memory type for a %llu-byte buffer", (unsigned long long)size);
        res = LF_ERROR_OUT_OF_MEMORY;
        goto fail;
    }
    VkMemoryAllocateInfo mai = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
        .allocationSize = req.size,
        .memoryTypeIndex = (uint32_t)type,
    };
    VK_CHECK(ctx, ctx->vk.vkAllocateMemory(ctx->device, &mai, ctx->alloc, &out->mem));
    VK_CHECK(ctx, ctx->vk.vkBindBufferMemory(ctx->device, out->buf, out->mem, 0));
    if (host)
        VK_CHECK(ctx, ctx->vk.vkMapMemory(ctx->device, out->mem, 0, VK_WHOLE_SIZE, 0, &out->map));
    out->size = size;
    return LF_SUCCESS;
fail:
    lf_buffer_destroy(ctx, out);
    return res;
}

void lf_buffer_destroy(lf_context *ctx, lf_buffer *b)
{
    if (b->buf)
        ctx->vk.vkDestroyBuffer(ctx->device, b->buf, ctx->alloc);
    if (b->mem)
        ctx->vk.vkFreeMemory(ctx->device, b->mem, ctx->alloc);
    memset(b, 0, sizeof *b);
}

lf_result lf_cmd_begin(lf_context *ctx, VkCommandBuffer *cmd)
{
    lf_result res = LF_SUCCESS;
    VkCommandBufferAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
        .commandPool = ctx->pool,
        .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
        .commandBufferCount = 1,
    };
    VK_CHECK(ctx, ctx->vk.vkAllocateCommandBuffers(ctx->device, &ai, cmd));
    VkCommandBufferBeginInfo bi = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
        .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT,
    };
    VK_CHECK(ctx, ctx->vk.vkBeginCommandBuffer(*cmd, &bi));
fail:
    return res;
}

lf_result lf_cmd_submit_wait(lf_context *ctx, VkCommandBuffer cmd)
{
    lf_result res = LF_SUCCESS;
    VkFence fence = VK_NULL_HANDLE;
    VK_CHECK(ctx, ctx->vk.vkEndCommandBuffer(cmd));
    VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO };
    VK_CHECK(ctx, ctx->vk.vkCreateFence(ctx->device, &fci, ctx->alloc, &fence));
    VkSubmitInfo si = {
        .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO,
        .commandBufferCount = 1,
        .pCommandBuffers = &cmd,
    };
    VK_CHECK(ctx, ctx->vk.vkQueueSubmit(ctx->queue, 1, &si, fence));
    VK_CHECK(ctx, ctx->vk.vkWaitForFences(ctx->device, 1, &fence, VK_TRUE, UINT64_MAX));
fail:
    if (fence)
        ctx->vk.vkDestroyFence(ctx->device, fence, ctx->alloc);
    ctx->vk.vkFreeCommandBuffers(ctx->device, ctx->pool, 1, &cmd);
    return res;
}

void lf_cmd_memory_barrier(const lf_context *ctx, VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                           VkAccessFlags dst_access)
{
    VkMemoryBarrier mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = src_access, .dstAccessMask = dst_access };
    ctx->vk.vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &mb, 0, NULL, 0, NULL);
}

void lf_cmd_image_barrier(const lf_context *ctx, VkCommandBuffer cmd, VkImage img, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                          VkPipelineStageFlags src_stage, VkAccessFlags src, VkPipelineStageFlags dst_stage, VkAccessFlags dst)
{
    VkImageMemoryBarrier b = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
        .srcAccessMask = src,
        .dstAccessMask = dst,
        .oldLayout = from,
        .newLayout = to,
        .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
        .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
        .image = img,
        .subresourceRange = { aspect, 0, 1, 0, 1 },
    };
    ctx->vk.vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, NULL, 0, NULL, 1, &b);
}

void lf_cmd_barrier(const lf_context *ctx, VkCommandBuffer cmd)
{
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT |
                              VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT,
                          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT |
                              VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_HOST_READ_BIT);
}

lf_result lf_image_create(lf_context *ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                          VkImageLayout layout, lf_image *out)
{
    return lf_image_create_ms(ctx, width, height, format, usage, layout, VK_SAMPLE_COUNT_1_BIT, out);
}

lf_result lf_image_create_ms(lf_context *ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                             VkImageLayout layout, VkSampleCountFlagBits samples, lf_image *out)
{
    lf_result res = LF_SUCCESS;
    memset(out, 0, sizeof *out);
    bool depth = format == VK_FORMAT_D32_SFLOAT || format == VK_FORMAT_D16_UNORM || format == VK_FORMAT_D24_UNORM_S8_UINT ||
                 format == VK_FORMAT_D32_SFLOAT_S8_UINT;
    VkImageAspectFlags aspect = depth ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT;
    if (width == 0 || height == 0 || width > ctx->props.limits.maxImageDimension2D ||
        height > ctx->props.limits.maxImageDimension2D) {
        lf_log(&ctx->log, LF_LOG_ERROR, "a %ux%u image exceeds this device's maxImageDimension2D (%u)", width, height,
               ctx->props.limits.maxImageDimension2D);
        return LF_ERROR_LIMIT;
    }
    VkImageCreateInfo ici = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO,
        .imageType = VK_IMAGE_TYPE_2D,
        .format = format,
        .extent = { width, height, 1 },
        .mipLevels = 1,
        .arrayLayers = 1,
        .samples = samples,
        .tiling = VK_IMAGE_TILING_OPTIMAL,
        .usage = usage,
        .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
        .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED,
    };
    VK_CHECK(ctx, ctx->vk.vkCreateImage(ctx->device, &ici, ctx->alloc, &out->image));
    VkMemoryRequirements req;
    ctx->vk.vkGetImageMemoryRequirements(ctx->device, out->image, &req);
    int type = find_memory(ctx, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (type < 0)
        type = find_memory(ctx, req.memoryTypeBits, 0);
    if (type < 0) {
        lf_log(&ctx->log, LF_LOG_ERROR, "no suitable memory type for a %ux%u image", width, height);
        res = LF_ERROR_OUT_OF_MEMORY;
        goto fail;
    }
    VkMemoryAllocateInfo mai = { .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size,
                                 .memoryTypeIndex = (uint32_t)type };
    VK_CHECK(ctx, ctx->vk.vkAllocateMemory(ctx->device, &mai, ctx->alloc, &out->mem));
    VK_CHECK(ctx, ctx->vk.vkBindImageMemory(ctx->device, out->image, out->mem, 0));
    VkImageViewCreateInfo vci = {
        .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
        .image = out->image,
        .viewType = VK_IMAGE_VIEW_TYPE_2D,
        .format = format,
        .subresourceRange = { aspect, 0, 1, 0, 1 },
    };
    VK_CHECK(ctx, ctx->vk.vkCreateImageView(ctx->device, &vci, ctx->alloc, &out->view));
    out->width = width;
    out->height = height;
    if (layout != VK_IMAGE_LAYOUT_UNDEFINED) {
        VkCommandBuffer cmd;
        if ((res = lf_cmd_begin(ctx, &cmd)))
            goto fail;
        lf_cmd_image_barrier(ctx, cmd, out->image, aspect, VK_IMAGE_LAYOUT_UNDEFINED, layout, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                             VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT);
        if ((res = lf_cmd_submit_wait(ctx, cmd)))
            goto fail;
    }
    return LF_SUCCESS;
fail:
    lf_image_destroy(ctx, out);
    return res;
}

void lf_image_destroy(lf_context *ctx, lf_image *img)
{
    if (img->view)
        ctx->vk.vkDestroyImageView(ctx->device, img->view, ctx->alloc);
    if (img->image)
        ctx->vk.vkDestroyImage(ctx->device, img->image, ctx->alloc);
    if (img->mem)
        ctx->vk.vkFreeMemory(ctx->device, img->mem, ctx->alloc);
    memset(img, 0, sizeof *img);
}
