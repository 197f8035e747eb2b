/*
 * lavaflow-example-host: how a game engine drops lavaflow in
 * (docs/INTEGRATION.md follows this file step by step).
 *
 * The host creates its own instance, device, queue, command buffers and
 * render target; it hands them to lavaflow, which records its compute passes
 * into the host's command buffer each frame. The host then samples the
 * surface image in its own fragment shader, submits and waits on its own
 * fence. Run headless on any Vulkan 1.3 device (lavapipe in CI):
 *
 *   lavaflow-example-host [--frames N] [--look host|lavaflow] [--no-glow] [--validation] [SCENE.ini]
 *
 * With no scene it builds one in code (a vent on a tilted plane). With
 * `--look host` (the default) it checks its own last frame against
 * lavaflow's thickness grid read back through the API, pixel by pixel.
 * With `--look lavaflow` each frame is lavaflow's built-in look instead,
 * recorded by lf_renderer_record into the same command buffer and target:
 * the black-body lava, its crust and, in a thermal scene, the glow (bloom
 * and tone map), which the host switches off with `--no-glow`
 * (lf_render_desc.no_glow). It then renders the last state again with and
 * without the glow and checks that the glow only brightens, brightens the
 * lava's surroundings, and that the loop's frames used the chosen setting.
 * It prints one summary line; the exit status is 1 on a failed check or
 * any validation message.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <volk.h>
#include "lavaflow/lavaflow.h"
#include "host_vert.spv.h"
#include "host_frag.spv.h"

#define CHECK(call)                                                                   \
    do {                                                                              \
        VkResult r_ = (call);                                                         \
        if (r_ != VK_SUCCESS) {                                                       \
            fprintf(stderr, "example-host: %s failed: VkResult %d\n", #call, (int)r_); \
            exit(1);                                                                  \
        }                                                                             \
    } while (0)

static unsigned validation_messages;

static VKAPI_ATTR VkBool32 VKAPI_CALL on_validation(VkDebugUtilsMessageSeverityFlagBitsEXT sev, VkDebugUtilsMessageTypeFlagsEXT type,
                                                    const VkDebugUtilsMessengerCallbackDataEXT *d, void *user)
{
    fprintf(stderr, "example-host: validation: %s\n", d->pMessage);
    validation_messages++;
    return VK_FALSE;
}

static void on_log(void *user, lf_log_level level, const char *msg) { fprintf(stderr, "lavaflow: %s\n", msg); }

/* ---- the host's own Vulkan set-up (a game has all of this already) ---- */

typedef struct host {
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    VkPhysicalDevice phys;
    VkDevice device;
    uint32_t family;
    VkQueue queue;
    VkCommandPool pool;
    VkCommandBuffer cmd;
    VkFence fence;
    VkImage target;
    VkDeviceMemory target_mem, readback_mem;
    VkImageView target_view;
    VkBuffer readback;
    void *readback_map;
    VkSampler sampler;
    VkDescriptorSetLayout dsl;
    VkDescriptorPool dpool;
    VkDescriptorSet set;
    VkPipelineLayout layout;
    VkPipeline pipeline;
} host;

static uint32_t memory_type(const host *h, uint32_t bits, VkMemoryPropertyFlags want)
{
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(h->phys, &mp);
    for (uint32_t i = 0; i < mp.memoryTypeCount; i++)
        if ((bits & (1u << i)) && (mp.memoryTypes[i].propertyFlags & want) == want)
            return i;
    fprintf(stderr, "example-host: no memory type\n");
    exit(1);
}

static void host_create_device(host *h, bool validation)
{
    CHECK(volkInitialize());
    const char *layer = "VK_LAYER_KHRONOS_validation", *ext = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkApplicationInfo app = { .sType = VK_STRUCTURE_TYPE_APPLICATION_INFO, .pApplicationName = "example-host",
                              .apiVersion = VK_API_VERSION_1_3 };
    VkInstanceCreateInfo ici = { .sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, .pApplicationInfo = &app,
                                 .enabledLayerCount = validation, .ppEnabledLayerNames = &layer,
                                 .enabledExtensionCount = validation, .ppEnabledExtensionNames = &ext };
    CHECK(vkCreateInstance(&ici, NULL, &h->instance));
    volkLoadInstance(h->instance);
    if (validation) {
        VkDebugUtilsMessengerCreateInfoEXT mci = {
            .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
            .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
            .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT,
            .pfnUserCallback = on_validation,
        };
        CHECK(vkCreateDebugUtilsMessengerEXT(h->instance, &mci, NULL, &h->messenger));
    }
    uint32_t n = 1;
    VkResult er = vkEnumeratePhysicalDevices(h->instance, &n, &h->phys);
    if ((er != VK_SUCCESS && er != VK_INCOMPLETE) || n == 0) {
        fprintf(stderr, "example-host: no Vulkan device\n");
        exit(1);
    }
    VkQueueFamilyProperties qf[16];
    uint32_t nq = 16;
    vkGetPhysicalDeviceQueueFamilyProperties(h->phys, &nq, qf);
    h->family = UINT32_MAX;
    for (uint32_t i = 0; i < nq && h->family == UINT32_MAX; i++)
        if ((qf[i].queueFlags & (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT)) == (VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT))
            h->family = i; /* lavaflow needs compute on the queue it records for */
    if (h->family == UINT32_MAX) {
        fprintf(stderr, "example-host: no graphics + compute queue family\n");
        exit(1);
    }
    float prio = 1;
    VkDeviceQueueCreateInfo qci = { .sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, .queueFamilyIndex = h->family,
                                    .queueCount = 1, .pQueuePriorities = &prio };
    VkPhysicalDeviceVulkan13Features f13 = { .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES,
                                             .synchronization2 = VK_TRUE, .dynamicRendering = VK_TRUE };
    VkDeviceCreateInfo dci = { .sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, .pNext = &f13, .queueCreateInfoCount = 1,
                               .pQueueCreateInfos = &qci };
    CHECK(vkCreateDevice(h->phys, &dci, NULL, &h->device));
    volkLoadDevice(h->device);
    vkGetDeviceQueue(h->device, h->family, 0, &h->queue);
    VkCommandPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
                                    .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, .queueFamilyIndex = h->family };
    CHECK(vkCreateCommandPool(h->device, &pci, NULL, &h->pool));
    VkCommandBufferAllocateInfo ai = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, .commandPool = h->pool,
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1 };
    CHECK(vkAllocateCommandBuffers(h->device, &ai, &h->cmd));
    VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO };
    CHECK(vkCreateFence(h->device, &fci, NULL, &h->fence));
}

/* An RGBA8 render target of w x h and a host-visible buffer to read it back. */
static void host_create_target(host *h, uint32_t w, uint32_t hgt)
{
    VkImageCreateInfo ici = { .sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO, .imageType = VK_IMAGE_TYPE_2D,
                              .format = VK_FORMAT_R8G8B8A8_UNORM, .extent = { w, hgt, 1 }, .mipLevels = 1, .arrayLayers = 1,
                              .samples = VK_SAMPLE_COUNT_1_BIT, .tiling = VK_IMAGE_TILING_OPTIMAL,
                              .usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT };
    CHECK(vkCreateImage(h->device, &ici, NULL, &h->target));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(h->device, h->target, &req);
    VkMemoryAllocateInfo mai = { .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size,
                                 .memoryTypeIndex = memory_type(h, req.memoryTypeBits, 0) };
    CHECK(vkAllocateMemory(h->device, &mai, NULL, &h->target_mem));
    CHECK(vkBindImageMemory(h->device, h->target, h->target_mem, 0));
    VkImageViewCreateInfo vci = { .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, .image = h->target,
                                  .viewType = VK_IMAGE_VIEW_TYPE_2D, .format = VK_FORMAT_R8G8B8A8_UNORM,
                                  .subresourceRange = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 } };
    CHECK(vkCreateImageView(h->device, &vci, NULL, &h->target_view));
    VkBufferCreateInfo bci = { .sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, .size = (VkDeviceSize)w * hgt * 4,
                               .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT };
    CHECK(vkCreateBuffer(h->device, &bci, NULL, &h->readback));
    vkGetBufferMemoryRequirements(h->device, h->readback, &req);
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = memory_type(h, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    CHECK(vkAllocateMemory(h->device, &mai, NULL, &h->readback_mem));
    CHECK(vkBindBufferMemory(h->device, h->readback, h->readback_mem, 0));
    CHECK(vkMapMemory(h->device, h->readback_mem, 0, VK_WHOLE_SIZE, 0, &h->readback_map));
}

/* The host's pipeline: a full-screen triangle whose fragment shader samples
 * lavaflow's surface image through the host's own sampler and descriptor set. */
static void host_create_pipeline(host *h, const lf_surface_info *surf)
{
    VkSamplerCreateInfo sci = { .sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO, .magFilter = VK_FILTER_NEAREST,
                                .minFilter = VK_FILTER_NEAREST, .addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                .addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                                .addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE };
    CHECK(vkCreateSampler(h->device, &sci, NULL, &h->sampler));
    VkDescriptorSetLayoutBinding b = { 0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL };
    VkDescriptorSetLayoutCreateInfo dli = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, .bindingCount = 1,
                                            .pBindings = &b };
    CHECK(vkCreateDescriptorSetLayout(h->device, &dli, NULL, &h->dsl));
    VkDescriptorPoolSize ps = { VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1 };
    VkDescriptorPoolCreateInfo dpi = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 1,
                                       .poolSizeCount = 1, .pPoolSizes = &ps };
    CHECK(vkCreateDescriptorPool(h->device, &dpi, NULL, &h->dpool));
    VkDescriptorSetAllocateInfo dai = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO, .descriptorPool = h->dpool,
                                        .descriptorSetCount = 1, .pSetLayouts = &h->dsl };
    CHECK(vkAllocateDescriptorSets(h->device, &dai, &h->set));
    /* The surface image lives in VK_IMAGE_LAYOUT_GENERAL for its whole life. */
    VkDescriptorImageInfo ii = { h->sampler, (VkImageView)(uintptr_t)surf->view, (VkImageLayout)surf->layout };
    VkWriteDescriptorSet w = { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = h->set, .dstBinding = 0,
                               .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, .pImageInfo = &ii };
    vkUpdateDescriptorSets(h->device, 1, &w, 0, NULL);

    VkPushConstantRange pcr = { VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16 };
    VkPipelineLayoutCreateInfo pli = { .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                       .pSetLayouts = &h->dsl, .pushConstantRangeCount = 1, .pPushConstantRanges = &pcr };
    CHECK(vkCreatePipelineLayout(h->device, &pli, NULL, &h->layout));
    VkShaderModule vs, fs;
    VkShaderModuleCreateInfo smi = { .sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO, .codeSize = sizeof spv_host_vert,
                                     .pCode = spv_host_vert };
    CHECK(vkCreateShaderModule(h->device, &smi, NULL, &vs));
    smi.codeSize = sizeof spv_host_frag;
    smi.pCode = spv_host_frag;
    CHECK(vkCreateShaderModule(h->device, &smi, NULL, &fs));
    VkPipelineShaderStageCreateInfo stages[2] = {
        { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_VERTEX_BIT, .module = vs, .pName = "main" },
        { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_FRAGMENT_BIT, .module = fs, .pName = "main" },
    };
    VkPipelineVertexInputStateCreateInfo vi = { .sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO };
    VkPipelineInputAssemblyStateCreateInfo ia = { .sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO,
                                                  .topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST };
    VkPipelineViewportStateCreateInfo vp = { .sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO, .viewportCount = 1,
                                             .scissorCount = 1 };
    VkPipelineRasterizationStateCreateInfo rs = { .sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
                                                  .polygonMode = VK_POLYGON_MODE_FILL, .cullMode = VK_CULL_MODE_NONE, .lineWidth = 1 };
    VkPipelineMultisampleStateCreateInfo ms = { .sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
                                                .rasterizationSamples = VK_SAMPLE_COUNT_1_BIT };
    VkPipelineColorBlendAttachmentState cba = { .colorWriteMask = 0xf };
    VkPipelineColorBlendStateCreateInfo cb = { .sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
                                               .attachmentCount = 1, .pAttachments = &cba };
    VkDynamicState dyn[2] = { VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR };
    VkPipelineDynamicStateCreateInfo ds = { .sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO, .dynamicStateCount = 2,
                                            .pDynamicStates = dyn };
    VkFormat fmt = VK_FORMAT_R8G8B8A8_UNORM;
    VkPipelineRenderingCreateInfo rci = { .sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO, .colorAttachmentCount = 1,
                                          .pColorAttachmentFormats = &fmt };
    VkGraphicsPipelineCreateInfo gpi = { .sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, .pNext = &rci, .stageCount = 2,
                                         .pStages = stages, .pVertexInputState = &vi, .pInputAssemblyState = &ia,
                                         .pViewportState = &vp, .pRasterizationState = &rs, .pMultisampleState = &ms,
                                         .pColorBlendState = &cb, .pDynamicState = &ds, .layout = h->layout };
    CHECK(vkCreateGraphicsPipelines(h->device, VK_NULL_HANDLE, 1, &gpi, NULL, &h->pipeline));
    vkDestroyShaderModule(h->device, vs, NULL);
    vkDestroyShaderModule(h->device, fs, NULL);
}

static void image_barrier(VkCommandBuffer cmd, VkImage img, VkImageLayout from, VkImageLayout to, VkPipelineStageFlags2 src,
                          VkAccessFlags2 src_access, VkPipelineStageFlags2 dst, VkAccessFlags2 dst_access)
{
    VkImageMemoryBarrier2 b = { .sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2, .srcStageMask = src, .srcAccessMask = src_access,
                                .dstStageMask = dst, .dstAccessMask = dst_access, .oldLayout = from, .newLayout = to,
                                .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                .image = img, .subresourceRange = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 } };
    VkDependencyInfo di = { .sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO, .imageMemoryBarrierCount = 1, .pImageMemoryBarriers = &b };
    vkCmdPipelineBarrier2(cmd, &di);
}

static void host_pass(host *h, uint32_t w, uint32_t hgt, const float push[4]);

/* lavaflow's own look (--look lavaflow): its renderer and what to draw. */
typedef struct builtin_look {
    lf_renderer *renderer;
    lf_render_desc desc;
} builtin_look;

/* One frame: lavaflow's compute (unless advance_s < 0: the same state
 * again), then the host's pass sampling the surface or, with look, lavaflow's
 * renderer into the same target, then a copy of the frame for the check. */
static void host_frame(host *h, lf_sim *sim, uint32_t w, uint32_t hgt, const float push[4], double advance_s,
                       const builtin_look *look)
{
    CHECK(vkResetCommandBuffer(h->cmd, 0));
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                    .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT };
    CHECK(vkBeginCommandBuffer(h->cmd, &bi));
    /* 1. lavaflow records its sub-steps and the surface rebuild, with the
     *    barriers that make the image readable by our fragment shader. */
    if (advance_s >= 0 && lf_sim_record_frame(sim, h->cmd, &(lf_frame_desc){ .advance_s = advance_s, .max_steps = 32 }) != LF_SUCCESS) {
        fprintf(stderr, "example-host: lf_sim_record_frame failed\n");
        exit(1);
    }
    if (look) {
        /* 2'. lavaflow's renderer into our target, in our command buffer: the
         *     surface is fresh (no second rebuild); with the glow, its own
         *     float images, bloom and tone map, then the target left ready
         *     for our copy. */
        lf_render_target t = { .image = (uint64_t)(uintptr_t)h->target, .view = (uint64_t)(uintptr_t)h->target_view,
                               .width = w, .height = hgt, .old_layout = VK_IMAGE_LAYOUT_UNDEFINED,
                               .new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL };
        if (lf_renderer_record(look->renderer, h->cmd, &t, &look->desc) != LF_SUCCESS) {
            fprintf(stderr, "example-host: lf_renderer_record failed\n");
            exit(1);
        }
    } else {
        host_pass(h, w, hgt, push);
    }
    /* 3. read the frame back (a game would present it instead) */
    VkBufferImageCopy region = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { w, hgt, 1 } };
    vkCmdCopyImageToBuffer(h->cmd, h->target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, h->readback, 1, &region);
    VkMemoryBarrier2 mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2, .srcStageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                            .srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT, .dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT,
                            .dstAccessMask = VK_ACCESS_2_HOST_READ_BIT };
    vkCmdPipelineBarrier2(h->cmd, &(VkDependencyInfo){ .sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO, .memoryBarrierCount = 1,
                                                       .pMemoryBarriers = &mb });
    CHECK(vkEndCommandBuffer(h->cmd));
    /* 4. the host submits and synchronises */
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &h->cmd };
    CHECK(vkResetFences(h->device, 1, &h->fence));
    CHECK(vkQueueSubmit(h->queue, 1, &si, h->fence));
    CHECK(vkWaitForFences(h->device, 1, &h->fence, VK_TRUE, UINT64_MAX));
}

/* 2. the host's own render pass, sampling the surface image; the target is
 *    left in TRANSFER_SRC_OPTIMAL for the copy. */
static void host_pass(host *h, uint32_t w, uint32_t hgt, const float push[4])
{
    image_barrier(h->cmd, h->target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo ca = { .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO, .imageView = h->target_view,
                                     .imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR,
                                     .storeOp = VK_ATTACHMENT_STORE_OP_STORE };
    VkRenderingInfo ri = { .sType = VK_STRUCTURE_TYPE_RENDERING_INFO, .renderArea = { { 0, 0 }, { w, hgt } }, .layerCount = 1,
                           .colorAttachmentCount = 1, .pColorAttachments = &ca };
    vkCmdBeginRendering(h->cmd, &ri);
    vkCmdBindPipeline(h->cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, h->pipeline); /* lavaflow left its compute state bound */
    vkCmdBindDescriptorSets(h->cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, h->layout, 0, 1, &h->set, 0, NULL);
    vkCmdPushConstants(h->cmd, h->layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16, push);
    vkCmdSetViewport(h->cmd, 0, 1, &(VkViewport){ 0, 0, (float)w, (float)hgt, 0, 1 });
    vkCmdSetScissor(h->cmd, 0, 1, &(VkRect2D){ { 0, 0 }, { w, hgt } });
    vkCmdDraw(h->cmd, 3, 1, 0, 0);
    vkCmdEndRendering(h->cmd);
    image_barrier(h->cmd, h->target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
}

static void host_destroy(host *h)
{
    vkDeviceWaitIdle(h->device);
    vkDestroyPipeline(h->device, h->pipeline, NULL);
    vkDestroyPipelineLayout(h->device, h->layout, NULL);
    vkDestroyDescriptorPool(h->device, h->dpool, NULL);
    vkDestroyDescriptorSetLayout(h->device, h->dsl, NULL);
    vkDestroySampler(h->device, h->sampler, NULL);
    vkDestroyBuffer(h->device, h->readback, NULL);
    vkFreeMemory(h->device, h->readback_mem, NULL);
    vkDestroyImageView(h->device, h->target_view, NULL);
    vkDestroyImage(h->device, h->target, NULL);
    vkFreeMemory(h->device, h->target_mem, NULL);
    vkDestroyFence(h->device, h->fence, NULL);
    vkDestroyCommandPool(h->device, h->pool, NULL);
    vkDestroyDevice(h->device, NULL);
    if (h->messenger)
        vkDestroyDebugUtilsMessengerEXT(h->instance, h->messenger, NULL);
    vkDestroyInstance(h->instance, NULL);
}

/* A scene built in code, as a game would: a 2 m3/s vent on a 4-degree plane,
 * south of the centre line, so a north-south flip of the image would show. */
static void builtin_scene(lf_scene *sc)
{
    lf_scene_defaults(sc);
    sc->terrain.source = LF_TERRAIN_PLANE;
    sc->terrain.size_m[0] = 160;
    sc->terrain.size_m[1] = 120;
    sc->terrain.cell_m = 1;
    sc->terrain.slope_deg = 4;
    sc->lava.viscosity_pas = 2000;
    sc->effects.thermal = true;
    sc->n_vents = 1;
    sc->vents[0] = (lf_vent_desc){ .x_m = 40, .y_m = 35, .radius_m = 3, .rate_m3s = 2, .stop_s = INFINITY, .temperature_k = 1420 };
}

/* --look lavaflow: renders the last frame again with the glow on and off
 * and checks that the glow only brightens (the tone map 1 - (1 - c) e^-g
 * never darkens, a unit of rounding aside: the glow path keeps the colour in
 * half floats), that there is lava, and that the loop's last frame is the
 * render with the chosen setting, byte for byte. Returns why it failed, or
 * NULL. */
static const char *check_builtin(host *h, lf_sim *sim, builtin_look *look, uint32_t w, uint32_t hgt, const lf_stats *st)
{
    size_t n = (size_t)w * hgt * 4;
    uint8_t *last = malloc(n), *glow = malloc(n), *plain = malloc(n);
    if (!last || !glow || !plain) {
        free(last);
        free(glow);
        free(plain);
        return "out of memory";
    }
    memcpy(last, h->readback_map, n);
    bool chosen = look->desc.no_glow;
    look->desc.no_glow = false;
    host_frame(h, sim, w, hgt, NULL, -1, look);
    memcpy(glow, h->readback_map, n);
    look->desc.no_glow = true;
    host_frame(h, sim, w, hgt, NULL, -1, look);
    memcpy(plain, h->readback_map, n);
    unsigned darker = 0, brighter = 0, lava = 0;
    for (size_t p = 0; p < n; p += 4) {
        for (int c = 0; c < 3; c++)
            darker += glow[p + c] + 1 < plain[p + c];
        brighter += glow[p] >= plain[p] + 8;
        lava += plain[p] > plain[p + 1] + 40; /* orange to red: the lava itself */
    }
    bool same = memcmp(last, chosen ? plain : glow, n) == 0;
    free(last);
    free(glow);
    free(plain);
    printf("example-host: lavaflow's look, %s: t = %.3f s, %u particles, %u lava pixels, %u pixels brighter with the glow, "
           "%u darker, last frame %s the %s render, %u validation messages\n", chosen ? "no glow" : "glow", st->t_s, st->particles,
           lava, brighter, darker, same ? "equals" : "differs from", chosen ? "no-glow" : "glow", validation_messages);
    return lava == 0 ? "no lava" : brighter == 0 ? "the glow brightened nothing" : darker ? "the glow darkened pixels"
         : !same ? "the loop ignored --no-glow" : NULL;
}

/* The host's own look: its last frame, pixel by pixel, against the
 * thickness grid lavaflow reads back through its own API. Returns why it
 * failed, or NULL. */
static const char *check_grid(const host *h, lf_sim *sim, uint32_t w, uint32_t hgt, const lf_stats *st, int frames,
                              double expect_t)
{
    float *thick = malloc(sizeof(float) * w * hgt);
    if (!thick || lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick)) {
        free(thick);
        return "lf_sim_read_field failed";
    }
    const uint8_t *px = h->readback_map;
    unsigned lava = 0, mismatch = 0;
    for (uint32_t y = 0; y < hgt; y++)
        for (uint32_t x = 0; x < w; x++) {
            const uint8_t *p = px + 4 * ((size_t)y * w + x);
            bool red = p[0] > p[1];
            bool has = thick[(hgt - 1 - y) * w + x] > 0;
            lava += has;
            mismatch += red != has;
        }
    free(thick);
    printf("example-host: %d frames, t = %.3f s (expected %.3f), %u particles, %u lava texels, %u mismatched pixels, "
           "%u validation messages\n", frames, st->t_s, expect_t, st->particles, lava, mismatch, validation_messages);
    return lava == 0 ? "no lava" : mismatch ? "frame differs from the thickness grid" : NULL;
}

int main(int argc, char **argv)
{
    int frames = 60;
    bool validation = getenv("LAVAFLOW_VALIDATION") && strcmp(getenv("LAVAFLOW_VALIDATION"), "0") != 0;
    const char *scene_path = NULL;
    bool builtin = false, no_glow = false;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--frames") && i + 1 < argc) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 1000000) {
                fprintf(stderr, "example-host: --frames: expected a count >= 1, got '%s'\n", argv[i]);
                return 1;
            }
            frames = (int)v;
        } else if (!strcmp(argv[i], "--look") && i + 1 < argc) {
            i++;
            if (strcmp(argv[i], "host") && strcmp(argv[i], "lavaflow")) {
                fprintf(stderr, "example-host: --look: expected host or lavaflow, got '%s'\n", argv[i]);
                return 1;
            }
            builtin = !strcmp(argv[i], "lavaflow");
        } else if (!strcmp(argv[i], "--no-glow")) {
            no_glow = true;
        } else if (!strcmp(argv[i], "--validation")) {
            validation = true;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "usage: lavaflow-example-host [--frames N] [--look host|lavaflow] [--no-glow] [--validation] [SCENE.ini]\n");
            return 1;
        } else {
            scene_path = argv[i];
        }
    }
    lf_scene scene;
    char err[512];
    if (scene_path) {
        if (lf_scene_load(&scene, scene_path, NULL, 0, err, sizeof err) || lf_scene_validate(&scene, scene_path, err, sizeof err)) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
    } else {
        builtin_scene(&scene);
    }
    lf_heightmap terrain;
    if (lf_terrain_build(&scene.terrain, &terrain, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }

    host h = { 0 };
    host_create_device(&h, validation);
    /* Hand our objects to lavaflow: it creates no instance, device or queue. */
    lf_vulkan_import imp = { .instance = h.instance, .physical_device = h.phys, .device = h.device, .queue_family = h.family,
                             .queue_index = 0, .get_instance_proc_addr = (void *)vkGetInstanceProcAddr,
                             .dynamic_rendering = true /* we enabled it: lavaflow's renderer (--look lavaflow) needs it */ };
    lf_context *ctx = NULL;
    lf_sim *sim = NULL;
    lf_surface_info surf;
    if (lf_context_create(&(lf_context_desc){ .log = on_log, .import = &imp }, &ctx) ||
        lf_sim_create(ctx, &(lf_sim_desc){ .scene = &scene, .terrain = &terrain }, &sim) || lf_sim_surface(sim, &surf)) {
        fprintf(stderr, "example-host: lavaflow set-up failed\n");
        return 1;
    }
    uint32_t w = surf.width, hgt = surf.height;
    host_create_target(&h, w, hgt);
    host_create_pipeline(&h, &surf);
    float zmin = INFINITY, zmax = -INFINITY;
    for (int k = 0; k < terrain.nx * terrain.ny; k++) {
        zmin = fminf(zmin, terrain.z[k]);
        zmax = fmaxf(zmax, terrain.z[k]);
    }
    const float push[4] = { zmin, zmax, (float)hgt, 0 };
    builtin_look look = { .desc = { .view = LF_VIEW_AUTO, .no_glow = no_glow } };
    if (builtin) {
        if (lf_renderer_create(&(lf_renderer_desc){ .sim = sim }, &look.renderer)) {
            fprintf(stderr, "example-host: lf_renderer_create failed\n");
            return 1;
        }
        lf_camera_frame_terrain(sim, &look.desc.camera);
        if (scene.n_vents > 0) { /* closer: the first vent from the south-east, where the lava is */
            int i = (int)(scene.vents[0].x_m / terrain.cell_m), j = (int)(scene.vents[0].y_m / terrain.cell_m);
            i = i < 0 ? 0 : i >= terrain.nx ? terrain.nx - 1 : i;
            j = j < 0 ? 0 : j >= terrain.ny ? terrain.ny - 1 : j;
            float z = terrain.z[(size_t)j * terrain.nx + i];
            look.desc.camera = (lf_camera){ .target_m = { scene.vents[0].x_m, scene.vents[0].y_m, isnan(z) ? zmin : z },
                                            .yaw_deg = -45, .pitch_deg = 50, .distance_m = 80 };
        }
    }

    /* The render loop: 60 frames a second of game time, the lava 60x faster. */
    const double advance_s = 60.0 / 60.0;
    for (int f = 0; f < frames; f++) {
        host_frame(&h, sim, w, hgt, push, advance_s, builtin ? &look : NULL);
        if ((f + 1) % 20 == 0 || f + 1 == frames) {
            lf_stats st;
            lf_sim_poll(sim, &st); /* counters as of the frame our fence just saw */
            printf("frame %d: t = %.2f s, %u particles, %llu steps\n", f + 1, st.t_s, st.particles, (unsigned long long)st.steps);
        }
    }

    lf_stats st;
    lf_sim_poll(sim, &st);
    double expect_t = frames * advance_s;
    bool clock_ok = fabs(st.t_s - expect_t) <= 1e-3 * expect_t + 1e-3;
    const char *failed = builtin ? check_builtin(&h, sim, &look, w, hgt, &st) : check_grid(&h, sim, w, hgt, &st, frames, expect_t);
    lf_renderer_destroy(&look.renderer);
    lf_sim_destroy(&sim);
    lf_context_destroy(&ctx);
    lf_heightmap_free(&terrain);
    host_destroy(&h);
    if (!failed && !clock_ok)
        failed = "simulated time is off";
    if (!failed && validation_messages) /* counted through the teardown too */
        failed = "validation messages";
    if (failed)
        fprintf(stderr, "example-host: FAILED (%s)\n", failed);
    return failed ? 1 : 0;
}
