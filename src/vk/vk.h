/* Thin Vulkan helpers (niagara style): the context, buffers, one-shot
 * submissions and the VK_CHECK macro. Not an abstraction layer. */
#ifndef LF_VK_H
#define LF_VK_H

#include <volk.h>
#include "util.h"

struct lf_context {
    lf_logger log;
    bool own;            /* we created instance and device */
    VkInstance instance;
    VkPhysicalDevice phys;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family, queue_index;
    bool rendering;      /* dynamicRendering is enabled (the built-in renderer can run) */
    VkDebugUtilsMessengerEXT messenger;
    uint32_t validation_messages;
    VkPhysicalDeviceProperties props;
    VkPhysicalDeviceMemoryProperties mem;
    VkCommandPool pool;
    bool timestamps;     /* the queue family has timestamp bits */
};

/* Logs the failing call with file and line and jumps to the function's
 * single `fail:` label with `res` set; the function declares lf_result res. */
#define VK_CHECK(ctx, call)                                                              \
    do {                                                                                 \
        VkResult vkr_ = (call);                                                          \
        if (vkr_ != VK_SUCCESS) {                                                        \
            lf_log(&(ctx)->log, LF_LOG_ERROR, "%s:%d: %s failed: VkResult %d", __FILE__, \
                   __LINE__, #call, (int)vkr_);                                          \
            res = vkr_ == VK_ERROR_OUT_OF_DEVICE_MEMORY || vkr_ == VK_ERROR_OUT_OF_HOST_MEMORY \
                      ? LF_ERROR_OUT_OF_MEMORY : LF_ERROR_VULKAN;                        \
            goto fail;                                                                   \
        }                                                                                \
    } while (0)

typedef struct lf_buffer {
    VkBuffer buf;
    VkDeviceMemory mem;
    VkDeviceSize size;
    void *map; /* non-NULL for host-visible buffers */
} lf_buffer;

/* host: HOST_VISIBLE | HOST_COHERENT and mapped; else DEVICE_LOCAL preferred. */
lf_result lf_buffer_create(lf_context *ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host,
                           lf_buffer *out);
void lf_buffer_destroy(lf_context *ctx, lf_buffer *b);

/* A 2D image with its own memory and a view (colour or depth aspect from the
 * format), left in `layout` (UNDEFINED: no transition). */
typedef struct lf_image {
    VkImage image;
    VkDeviceMemory mem;
    VkImageView view;
    uint32_t width, height;
} lf_image;
lf_result lf_image_create(lf_context *ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                          VkImageLayout layout, lf_image *out);
void lf_image_destroy(lf_context *ctx, lf_image *img);

/* One-shot command buffers for set-up and read-back. */
lf_result lf_cmd_begin(lf_context *ctx, VkCommandBuffer *cmd);
lf_result lf_cmd_submit_wait(lf_context *ctx, VkCommandBuffer cmd);

/* A global memory barrier. */
void lf_cmd_memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                           VkAccessFlags dst_access);
/* A layout transition (and memory barrier) of a whole one-level image. */
void lf_cmd_image_barrier(VkCommandBuffer cmd, VkImage img, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                          VkPipelineStageFlags src_stage, VkAccessFlags src, VkPipelineStageFlags dst_stage, VkAccessFlags dst);
/* A full compute/transfer -> compute/transfer/indirect/host memory barrier. */
void lf_cmd_barrier(VkCommandBuffer cmd);

#endif
