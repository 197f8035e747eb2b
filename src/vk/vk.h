/* Thin Vulkan helpers (niagara style): the context, buffers, one-shot
 * submissions and the VK_CHECK macro. Not an abstraction layer. */
#ifndef LF_VK_H
#define LF_VK_H

/* Built with VK_NO_PROTOTYPES and without volk: no vk* function is
 * declared here, so every Vulkan call goes through a context's table
 * (ctx->vk.vkFoo) and a bare vkFoo( does not compile. */
#ifndef VK_NO_PROTOTYPES
#define VK_NO_PROTOTYPES
#endif
#include <vulkan/vulkan.h>
#include "util.h"

/* The entry points lavaflow calls, loaded per context by src/vk/context.c:
 * through vkGetInstanceProcAddr(NULL, ...) (loader), (instance, ...) and
 * vkGetDeviceProcAddr(device, ...). Nothing is process-global. */
#define LF_VK_LOADER_FNS(X) X(vkCreateInstance) X(vkEnumerateInstanceLayerProperties) X(vkEnumerateInstanceVersion)
#define LF_VK_INSTANCE_FNS(X)                                                                         \
    X(vkDestroyInstance) X(vkEnumeratePhysicalDevices) X(vkGetPhysicalDeviceProperties)               \
    X(vkGetPhysicalDeviceMemoryProperties) X(vkGetPhysicalDeviceQueueFamilyProperties)                \
    X(vkGetPhysicalDeviceFeatures2) X(vkGetPhysicalDeviceFormatProperties) X(vkCreateDevice) X(vkGetDeviceProcAddr)                          \
    X(vkCreateDebugUtilsMessengerEXT) X(vkDestroyDebugUtilsMessengerEXT)
#define LF_VK_DEVICE_FNS(X)                                                                           \
    X(vkGetDeviceQueue) X(vkDestroyDevice) X(vkDeviceWaitIdle) X(vkQueueSubmit) X(vkQueueWaitIdle)    \
    X(vkCreateCommandPool) X(vkDestroyCommandPool) X(vkAllocateCommandBuffers) X(vkFreeCommandBuffers) \
    X(vkBeginCommandBuffer) X(vkEndCommandBuffer) X(vkResetCommandBuffer) X(vkCreateFence) X(vkDestroyFence) X(vkResetFences)  \
    X(vkWaitForFences) X(vkCreateBuffer) X(vkDestroyBuffer) X(vkGetBufferMemoryRequirements)          \
    X(vkAllocateMemory) X(vkFreeMemory) X(vkBindBufferMemory) X(vkMapMemory) X(vkCreateImage)         \
    X(vkDestroyImage) X(vkGetImageMemoryRequirements) X(vkBindImageMemory) X(vkCreateImageView)       \
    X(vkDestroyImageView) X(vkCreateShaderModule) X(vkDestroyShaderModule)                            \
    X(vkCreateComputePipelines) X(vkCreateGraphicsPipelines) X(vkDestroyPipeline) X(vkCreatePipelineCache) \
    X(vkDestroyPipelineCache) X(vkGetPipelineCacheData)                                               \
    X(vkCreateDescriptorSetLayout) X(vkDestroyDescriptorSetLayout) X(vkCreatePipelineLayout)          \
    X(vkDestroyPipelineLayout) X(vkCreateDescriptorPool) X(vkDestroyDescriptorPool)                   \
    X(vkAllocateDescriptorSets) X(vkUpdateDescriptorSets) X(vkCreateQueryPool) X(vkDestroyQueryPool)  \
    X(vkGetQueryPoolResults) X(vkCmdResetQueryPool) X(vkCmdWriteTimestamp) X(vkCmdPipelineBarrier)    \
    X(vkCmdBindDescriptorSets) X(vkCmdBindPipeline) X(vkCmdPushConstants) X(vkCmdDispatch)            \
    X(vkCmdDispatchIndirect) X(vkCmdCopyBuffer) X(vkCmdFillBuffer) X(vkCmdUpdateBuffer)               \
    X(vkCmdCopyImageToBuffer) X(vkCmdCopyBufferToImage) X(vkCmdSetViewport) X(vkCmdSetScissor)        \
    X(vkCmdBindIndexBuffer) X(vkCmdDraw) X(vkCmdDrawIndexed) X(vkCmdDrawIndirect)                    \
    X(vkCmdBeginRendering) X(vkCmdEndRendering) X(vkCmdBeginRenderingKHR) X(vkCmdEndRenderingKHR)

/* An entry point the driver lacks (an extension, a 1.3 function) is NULL. */
typedef struct lf_vk_table {
    PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr;
#define LF_VK_MEMBER(name) PFN_##name name;
    LF_VK_LOADER_FNS(LF_VK_MEMBER)
    LF_VK_INSTANCE_FNS(LF_VK_MEMBER)
    LF_VK_DEVICE_FNS(LF_VK_MEMBER)
#undef LF_VK_MEMBER
} lf_vk_table;

struct lf_context {
    lf_logger log;
    lf_vk_table vk;      /* this context's entry points */
    void *loader;        /* dlopen handle of libvulkan (own instance only) */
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
    const VkAllocationCallbacks *alloc; /* the host's (lf_context_desc.allocator) or NULL: every object lavaflow creates */
    VkAllocationCallbacks alloc_copy;   /* what alloc points at */
    VkPipelineCache pipeline_cache;     /* every pipeline's: the host's, or lavaflow's own */
    bool own_cache;                     /* we created pipeline_cache */
    const void *cache_seed;             /* lf_context_desc.pipeline_cache_data, during creation only */
    size_t cache_seed_size;
};

/* The VkResult's name ("VK_ERROR_DEVICE_LOST"), or "VkResult N" (in a
 * thread-local buffer) for a code it does not know. */
const char *lf_vk_result_string(VkResult r);

/* Logs the failing call with file, line and the VkResult's name, and jumps to
 * the function's single `fail:` label with `res` set; the function declares
 * lf_result res. */
#define VK_CHECK(ctx, call)                                                              \
    do {                                                                                 \
        VkResult vkr_ = (call);                                                          \
        if (vkr_ != VK_SUCCESS) {                                                        \
            lf_log(&(ctx)->log, LF_LOG_ERROR, "%s:%d: %s failed: %s", __FILE__, __LINE__, \
                   #call, lf_vk_result_string(vkr_));                                    \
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
/* The same with `samples` per pixel (a multisampled attachment). */
lf_result lf_image_create_ms(lf_context *ctx, uint32_t width, uint32_t height, VkFormat format, VkImageUsageFlags usage,
                             VkImageLayout layout, VkSampleCountFlagBits samples, lf_image *out);
void lf_image_destroy(lf_context *ctx, lf_image *img);

/* One-shot command buffers for set-up and read-back. */
lf_result lf_cmd_begin(lf_context *ctx, VkCommandBuffer *cmd);
lf_result lf_cmd_submit_wait(lf_context *ctx, VkCommandBuffer cmd);

/* A global memory barrier. */
void lf_cmd_memory_barrier(const lf_context *ctx, VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                           VkAccessFlags dst_access);
/* A layout transition (and memory barrier) of a whole one-level image. */
void lf_cmd_image_barrier(const lf_context *ctx, VkCommandBuffer cmd, VkImage img, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                          VkPipelineStageFlags src_stage, VkAccessFlags src, VkPipelineStageFlags dst_stage, VkAccessFlags dst);
/* A full compute/transfer -> compute/transfer/indirect/host memory barrier. */
void lf_cmd_barrier(const lf_context *ctx, VkCommandBuffer cmd);

#endif
