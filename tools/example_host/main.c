/*
 * lavaflow-example-host: how a game engine drops lavaflow in
 * (docs/INTEGRATION.md follows this file step by step).
 *
 * The host creates its own instance, device, queue, command buffers and
 * render target; it hands them to lavaflow, which records its compute passes
 * into the host's command buffer each frame. The host then samples the
 * surface image in its own fragment shader, submits and waits on its own
 * fence. Two frames are in flight, as in a game: two command buffers, two
 * fences, two render targets, lf_sim_desc.frames_in_flight = 2 and
 * lf_frame_desc.slot = frame % 2. Run headless on any Vulkan 1.3 device
 * (lavapipe in CI):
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
 *
 * Whatever the look, the loop also touches the lava as a game would, every
 * call recorded into the frame's command buffer (no submit): it raises a
 * wall next to the first vent (lf_sim_record_terrain_edit), moves that vent,
 * switches every vent off and on again (lf_sim_record_vent), adds a vent
 * (lf_sim_record_add_vent), and queries a line of points across the flow
 * every frame (lf_sim_record_query into the frame's slot). When a frame's
 * fence has signalled it reads that slot (lf_sim_query_result,
 * lf_sim_poll_slot) and checks the clock, the wall's height and the vents'
 * states; every 10 frames and at the end it waits for both frames, reads
 * the grids with lf_sim_read_field and checks the last query against them at
 * the same simulated time (cell centres and cell corners, to float
 * rounding), then the ledger: nothing emitted while every vent was off, and
 * at least the added vent's rate afterwards.
 *
 * It prints one summary line per check; the exit status is 1 on a failed
 * check or any validation message.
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

#define FRAMES_IN_FLIGHT 2 /* per-frame objects: command buffer, fence, target, read-back */

typedef struct host {
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    VkPhysicalDevice phys;
    VkDevice device;
    uint32_t family;
    VkQueue queue;
    VkCommandPool pool;
    VkCommandBuffer cmd[FRAMES_IN_FLIGHT];
    VkFence fence[FRAMES_IN_FLIGHT]; /* created signalled: no frame pending */
    VkImage target[FRAMES_IN_FLIGHT];
    VkDeviceMemory target_mem[FRAMES_IN_FLIGHT], readback_mem[FRAMES_IN_FLIGHT];
    VkImageView target_view[FRAMES_IN_FLIGHT];
    VkBuffer readback[FRAMES_IN_FLIGHT];
    void *readback_map[FRAMES_IN_FLIGHT];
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
                                       .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = FRAMES_IN_FLIGHT };
    CHECK(vkAllocateCommandBuffers(h->device, &ai, h->cmd));
    VkFenceCreateInfo fci = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, .flags = VK_FENCE_CREATE_SIGNALED_BIT };
    for (int k = 0; k < FRAMES_IN_FLIGHT; k++)
        CHECK(vkCreateFence(h->device, &fci, NULL, &h->fence[k]));
}

/* Per frame in flight: an RGBA8 render target of w x h and a host-visible
 * buffer to read it back (the frame after it may be drawing meanwhile). */
static void host_create_target(host *h, uint32_t w, uint32_t hgt)
{
    for (int k = 0; k < FRAMES_IN_FLIGHT; k++) {
        VkImageCreateInfo ici = { .sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO, .imageType = VK_IMAGE_TYPE_2D,
                                  .format = VK_FORMAT_R8G8B8A8_UNORM, .extent = { w, hgt, 1 }, .mipLevels = 1, .arrayLayers = 1,
                                  .samples = VK_SAMPLE_COUNT_1_BIT, .tiling = VK_IMAGE_TILING_OPTIMAL,
                                  .usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT };
        CHECK(vkCreateImage(h->device, &ici, NULL, &h->target[k]));
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(h->device, h->target[k], &req);
        VkMemoryAllocateInfo mai = { .sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, .allocationSize = req.size,
                                     .memoryTypeIndex = memory_type(h, req.memoryTypeBits, 0) };
        CHECK(vkAllocateMemory(h->device, &mai, NULL, &h->target_mem[k]));
        CHECK(vkBindImageMemory(h->device, h->target[k], h->target_mem[k], 0));
        VkImageViewCreateInfo vci = { .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, .image = h->target[k],
                                      .viewType = VK_IMAGE_VIEW_TYPE_2D, .format = VK_FORMAT_R8G8B8A8_UNORM,
                                      .subresourceRange = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 } };
        CHECK(vkCreateImageView(h->device, &vci, NULL, &h->target_view[k]));
        VkBufferCreateInfo bci = { .sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, .size = (VkDeviceSize)w * hgt * 4,
                                   .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT };
        CHECK(vkCreateBuffer(h->device, &bci, NULL, &h->readback[k]));
        vkGetBufferMemoryRequirements(h->device, h->readback[k], &req);
        mai.allocationSize = req.size;
        mai.memoryTypeIndex = memory_type(h, req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        CHECK(vkAllocateMemory(h->device, &mai, NULL, &h->readback_mem[k]));
        CHECK(vkBindBufferMemory(h->device, h->readback[k], h->readback_mem[k], 0));
        CHECK(vkMapMemory(h->device, h->readback_mem[k], 0, VK_WHOLE_SIZE, 0, &h->readback_map[k]));
    }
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

static void host_pass(host *h, int slot, uint32_t w, uint32_t hgt, const float push[4]);

/* lavaflow's own look (--look lavaflow): its renderer and what to draw. */
typedef struct builtin_look {
    lf_renderer *renderer;
    lf_render_desc desc;
} builtin_look;

/* ---- the game: what it does to the lava, and what it asks it ---- */

#define QUERY_MAX 128

/* The game's actions, by frame (-1: never), and its query points. */
typedef struct game {
    int n_scene_vents;
    int wall_frame, move_frame, off_frame, on_frame, add_frame;
    lf_terrain_edit wall;
    int wall_point;        /* the query point on the wall's centre line (-1: none) */
    double wall_z0;        /* the terrain there as created */
    double move_xy[2];     /* vent 0's new centre */
    lf_vent_state saved[LF_MAX_VENTS]; /* the scene vents' states before they went off */
    lf_vent_state added;
    int added_vent;        /* its index, once added (-1: not yet) */
    uint32_t n_points;     /* a row at cell centres, then a row at cell corners */
    double xy[2 * QUERY_MAX];
} game;

/* What the host keeps of each retired frame (its fence has signalled). */
typedef struct frame_record {
    double t_s, emitted_m3, capped_m3;
} frame_record;

/* The last query results read from each slot, and the checks' tallies. */
typedef struct query_state {
    lf_query_result res[FRAMES_IN_FLIGHT][QUERY_MAX];
    uint32_t n[FRAMES_IN_FLIGHT];
    double t_s[FRAMES_IN_FLIGHT];
    int frame[FRAMES_IN_FLIGHT]; /* the frame whose query is in res (-1: none) */
    frame_record *rec;           /* per frame */
    unsigned retired, grid_checks, grid_points, lava_points; /* lava_points: compared points with lava */
    double worst_rel; /* largest |query - read_field| / max(|both|, 1e-3) over the grid checks */
    double wall_raise; /* terrain gained at the wall point by the end */
} query_state;

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

/* The actions at fixed fractions of the run (none in runs under 10 frames),
 * next to the first vent (the terrain's centre without one): a wall 3 m high
 * across the row east of the vent, six cells away (frame 1/5 of the run);
 * the vent moved four cells north (3/10); every scene vent off (2/5); a
 * 1 m3/s vent added four cells south of it while they are off (1/2); the
 * scene's vents on again (7/10). The query points: the vent's row of cell centres from
 * ten cells west to twenty east, and the row of cell corners just north of
 * it, inside the terrain's interior. */
static void game_plan(game *g, const lf_scene *sc, const lf_heightmap *t, int frames)
{
    memset(g, 0, sizeof *g);
    g->n_scene_vents = sc->n_vents;
    g->added_vent = -1;
    bool acts = frames >= 10;
    g->wall_frame = acts ? frames / 5 : -1;
    g->move_frame = acts && sc->n_vents > 0 ? frames * 3 / 10 : -1;
    g->off_frame = acts ? frames * 2 / 5 : -1;
    g->add_frame = acts ? frames / 2 : -1;
    g->on_frame = acts ? frames * 7 / 10 : -1;
    double c = t->cell_m, vx = t->nx * c / 2, vy = t->ny * c / 2;
    if (sc->n_vents > 0) {
        vx = sc->vents[0].x_m;
        vy = sc->vents[0].y_m;
    }
    int iv = clampi((int)floor(vx / c), 1, t->nx - 2), jv = clampi((int)floor(vy / c), 1, t->ny - 2);
    int iw = clampi(iv + 6, 1, t->nx - 2);
    double xw = (iw + 0.5) * c, yc = (jv + 0.5) * c;
    double y0 = fmax(0.5 * c, yc - 8 * c), y1 = fmin((t->ny - 0.5) * c, yc + 8 * c);
    g->wall = (lf_terrain_edit){ .shape = LF_EDIT_LINE, .op = LF_EDIT_RAISE, .n_points = 2,
                                 .points_m = { { xw, y0 }, { xw, y1 } }, .width_m = 2 * c, .height_m = 3,
                                 .falloff_m = c };
    g->wall_z0 = t->z[(size_t)jv * t->nx + iw];
    g->move_xy[0] = (iv + 0.5) * c;
    g->move_xy[1] = (clampi(jv + 4, 1, t->ny - 2) + 0.5) * c;
    g->added = (lf_vent_state){ .on = true, .x_m = (iv + 0.5) * c, .y_m = (clampi(jv - 4, 1, t->ny - 2) + 0.5) * c,
                                .radius_m = fmax(2 * c, sc->numerics.particle_spacing_m), .rate_m3s = 1,
                                .temperature_k = sc->n_vents > 0 ? sc->vents[0].temperature_k : 1400 };
    g->wall_point = -1;
    int i0 = clampi(iv - 10, 1, t->nx - 2), i1 = clampi(iv + 20, 1, t->nx - 2);
    for (int i = i0; i <= i1 && g->n_points < QUERY_MAX; i++) { /* cell centres */
        if (i == iw)
            g->wall_point = (int)g->n_points;
        g->xy[2 * g->n_points] = (i + 0.5) * c;
        g->xy[2 * g->n_points + 1] = yc;
        g->n_points++;
    }
    for (int i = i0; i < i1 && g->n_points < QUERY_MAX; i++) { /* the corners between four cells */
        g->xy[2 * g->n_points] = (i + 1) * c;
        g->xy[2 * g->n_points + 1] = (jv + 1) * c;
        g->n_points++;
    }
    if (isnan(g->wall_z0))
        g->wall_point = -1; /* NODATA: nothing to compare */
}

static void vent_check(lf_sim *sim, int vent, const lf_vent_state *want, const char *what)
{
    lf_vent_state got;
    if (lf_sim_vent_state(sim, vent, &got) != LF_SUCCESS || got.on != want->on || got.x_m != want->x_m ||
        got.y_m != want->y_m || got.rate_m3s != want->rate_m3s) {
        fprintf(stderr, "example-host: FAILED (vent %d after %s: lf_sim_vent_state does not report the recorded state)\n", vent,
                what);
        exit(1);
    }
}

/* The game's actions for frame f, recorded into cmd before the frame's
 * steps: they act from the frame's first step. */
static void game_record(game *g, lf_sim *sim, VkCommandBuffer cmd, int f)
{
    if (f == g->wall_frame && lf_sim_record_terrain_edit(sim, cmd, &g->wall) != LF_SUCCESS) {
        fprintf(stderr, "example-host: lf_sim_record_terrain_edit failed\n");
        exit(1);
    }
    if (f == g->move_frame) {
        lf_vent_state s;
        lf_sim_vent_state(sim, 0, &s);
        s.x_m = g->move_xy[0];
        s.y_m = g->move_xy[1];
        if (lf_sim_record_vent(sim, cmd, 0, &s) != LF_SUCCESS) {
            fprintf(stderr, "example-host: lf_sim_record_vent (move) failed\n");
            exit(1);
        }
        vent_check(sim, 0, &s, "the move");
    }
    for (int v = 0; v < g->n_scene_vents && (f == g->off_frame || f == g->on_frame); v++) {
        lf_vent_state s;
        if (f == g->off_frame) {
            lf_sim_vent_state(sim, v, &g->saved[v]);
            s = g->saved[v];
            s.on = false;
        } else {
            s = g->saved[v]; /* on again, on its own schedule as before */
        }
        if (lf_sim_record_vent(sim, cmd, v, &s) != LF_SUCCESS) {
            fprintf(stderr, "example-host: lf_sim_record_vent (%s) failed\n", f == g->off_frame ? "off" : "on");
            exit(1);
        }
        vent_check(sim, v, &s, f == g->off_frame ? "switching it off" : "switching it on");
    }
    if (f == g->add_frame) {
        if (lf_sim_record_add_vent(sim, cmd, &g->added, &g->added_vent) != LF_SUCCESS) {
            fprintf(stderr, "example-host: lf_sim_record_add_vent failed\n");
            exit(1);
        }
        vent_check(sim, g->added_vent, &g->added, "adding it");
    }
}

static bool close_to(double a, double b, double rel, double abs_floor)
{
    if (isnan(a) || isnan(b))
        return isnan(a) && isnan(b);
    return fabs(a - b) <= rel * fmax(fabs(a), fabs(b)) + abs_floor;
}

/* Frame `frame` in slot `slot` is done (its fence has signalled): read the
 * slot's query and counters, check the clock and the wall, keep the ledger. */
static void game_retire(game *g, query_state *q, lf_sim *sim, int slot, int frame, double advance_s)
{
    uint32_t n = 0;
    double tq = 0;
    lf_stats st;
    if (lf_sim_query_result(sim, (uint32_t)slot, q->res[slot], QUERY_MAX, &n, &tq) != LF_SUCCESS ||
        lf_sim_poll_slot(sim, (uint32_t)slot, &st) != LF_SUCCESS) {
        fprintf(stderr, "example-host: lf_sim_query_result / lf_sim_poll_slot failed\n");
        exit(1);
    }
    q->n[slot] = n;
    q->t_s[slot] = tq;
    q->frame[slot] = frame;
    q->rec[frame] = (frame_record){ st.t_s, st.emitted_m3, st.capped_m3 };
    q->retired++;
    double expect_t = (frame + 1) * advance_s;
    const char *why = n != g->n_points                                     ? "the query's point count"
                    : tq != st.t_s                                         ? "the query's time differs from lf_sim_poll_slot's"
                    : !close_to(tq, expect_t, 1e-5, 1e-4)                  ? "the query's time is not the frame's"
                                                                           : NULL;
    for (uint32_t k = 0; !why && k < n; k++)
        if (q->res[slot][k].inside != 1)
            why = "a query point inside the terrain reads as outside";
    if (!why && g->wall_point >= 0) {
        const lf_query_result *r = &q->res[slot][g->wall_point];
        double want = g->wall_z0 + (g->wall_frame >= 0 && frame >= g->wall_frame ? g->wall.height_m : 0);
        double got = (double)r->terrain_m - r->deposit_m;
        if (!close_to(got, want, 1e-5, 1e-4)) {
            fprintf(stderr, "example-host: FAILED (frame %d: the terrain on the wall's line is %.5f m without deposits, "
                    "expected %.5f)\n", frame, got, want);
            exit(1);
        }
        q->wall_raise = got - g->wall_z0;
    }
    if (why) {
        fprintf(stderr, "example-host: FAILED (frame %d, slot %d: %s: %u points, t = %.6f s, poll_slot t = %.6f s, expected "
                "%.6f s)\n", frame, slot, why, n, tq, st.t_s, expect_t);
        exit(1);
    }
}

/* Both frames are done: the query of the latest one (slot) against the
 * grids lf_sim_read_field gives now, at the same simulated time. At a cell
 * centre the query is that cell's value; at a corner the mean of its four
 * cells (temperature: of those with lava). */
static void game_check_grids(game *g, query_state *q, lf_sim *sim, const lf_heightmap *t, int slot)
{
    size_t cells = (size_t)t->nx * t->ny;
    float *thick = malloc(4 * cells * sizeof(float));
    if (!thick) {
        fprintf(stderr, "example-host: out of memory\n");
        exit(1);
    }
    float *temp = thick + cells, *terr = temp + cells, *dep = terr + cells;
    lf_stats now;
    if (lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick) || lf_sim_read_field(sim, LF_FIELD_TEMPERATURE, temp) ||
        lf_sim_read_field(sim, LF_FIELD_TERRAIN, terr) || lf_sim_read_field(sim, LF_FIELD_DEPOSIT, dep) ||
        lf_sim_poll(sim, &now)) {
        fprintf(stderr, "example-host: lf_sim_read_field failed\n");
        exit(1);
    }
    if (now.t_s != q->t_s[slot]) {
        fprintf(stderr, "example-host: FAILED (frame %d: the grids are at t = %.6f s, the query at %.6f s)\n", q->frame[slot],
                now.t_s, q->t_s[slot]);
        exit(1);
    }
    double c = t->cell_m;
    for (uint32_t k = 0; k < q->n[slot]; k++) {
        double fx = g->xy[2 * k] / c - 0.5, fy = g->xy[2 * k + 1] / c - 0.5;
        int i0 = (int)floor(fx), j0 = (int)floor(fy);
        double wx = fx - i0, wy = fy - j0;
        double h = 0, b = 0, d = 0, wl = 0, ts = 0;
        for (int cn = 0; cn < 4; cn++) {
            int di = cn & 1, dj = cn >> 1;
            double w = (di ? wx : 1 - wx) * (dj ? wy : 1 - wy);
            size_t i = (size_t)(j0 + dj) * t->nx + (size_t)(i0 + di);
            h += w * thick[i];
            b += w * terr[i];
            d += w * dep[i];
            if (thick[i] > 0 && w > 0) {
                wl += w;
                ts += w * temp[i];
            }
        }
        double want[5] = { h, b + h, wl > 0 ? ts / wl : NAN, d, b };
        const lf_query_result *r = &q->res[slot][k];
        q->lava_points += h > 0;
        double got[5] = { r->thickness_m, r->surface_m, r->temperature_k, r->deposit_m, r->terrain_m };
        static const char *name[5] = { "thickness", "surface", "temperature", "deposit", "terrain" };
        for (int m = 0; m < 5; m++) {
            if (!close_to(got[m], want[m], 1e-5, 1e-6)) {
                fprintf(stderr, "example-host: FAILED (frame %d, t = %.3f s: query point %u at (%.2f, %.2f): %s %.7g, "
                        "lf_sim_read_field gives %.7g)\n", q->frame[slot], q->t_s[slot], k, g->xy[2 * k], g->xy[2 * k + 1],
                        name[m], got[m], want[m]);
                exit(1);
            }
            if (!isnan(want[m]))
                q->worst_rel = fmax(q->worst_rel, fabs(got[m] - want[m]) / fmax(fmax(fabs(got[m]), fabs(want[m])), 1e-3));
        }
    }
    q->grid_checks++;
    q->grid_points += q->n[slot];
    free(thick);
}

/* The ledger over the run: nothing emitted while every scene vent was off
 * and before the vent was added (frames off_frame .. add_frame - 1), then the
 * added vent's rate alone until the scene's vents came on again (frames
 * add_frame .. on_frame - 1), to a particle's volume (emission comes in
 * whole particles). Returns why it failed, or NULL. */
static const char *game_check_ledger(const game *g, const query_state *q, const lf_scene *sc, int frames, double advance_s)
{
    double vp = sc->numerics.particle_spacing_m * sc->numerics.particle_spacing_m * sc->numerics.particle_height_m;
    double off_m3 = 0, added_m3 = 0, added_want = 0;
    int off_end = g->added_vent >= 0 ? g->add_frame : g->on_frame; /* the end of the window with nothing on */
    if (g->off_frame >= 1 && off_end > g->off_frame) {
        const frame_record *a = &q->rec[g->off_frame - 1], *b = &q->rec[off_end - 1];
        off_m3 = (b->emitted_m3 + b->capped_m3) - (a->emitted_m3 + a->capped_m3);
    }
    if (g->add_frame >= 1 && g->added_vent >= 0 && g->on_frame > g->add_frame) {
        const frame_record *a = &q->rec[g->add_frame - 1], *b = &q->rec[g->on_frame - 1];
        added_m3 = (b->emitted_m3 + b->capped_m3) - (a->emitted_m3 + a->capped_m3);
        added_want = g->added.rate_m3s * (g->on_frame - g->add_frame) * advance_s;
    }
    if (g->wall_frame < 0)
        printf("example-host: game: no actions in a run under 10 frames; %u frames retired, %u query checks against "
               "lf_sim_read_field (%u points, %u with lava), worst relative difference %.2g\n", q->retired, q->grid_checks,
               q->grid_points, q->lava_points, q->worst_rel);
    else
        printf("example-host: game: wall raised the terrain by %.3f m (frame %d), vent 0 moved (frame %d), vents off for frames "
           "%d..%d: %.3f m3 emitted, vent %d added (frame %d) emitting alone until frame %d: %.3f m3 (expected %.3f), "
           "%u frames retired, %u query checks against lf_sim_read_field (%u points, %u with lava), worst relative difference "
           "%.2g\n", q->wall_raise, g->wall_frame, g->move_frame, g->off_frame, off_end - 1, off_m3, g->added_vent,
           g->add_frame, g->on_frame - 1, added_m3, added_want, q->retired, q->grid_checks, q->grid_points, q->lava_points,
           q->worst_rel);
    if (q->lava_points == 0)
        return "no query point had lava: the comparison with lf_sim_read_field proved nothing";
    if (off_m3 != 0)
        return "lava emitted while every vent was off";
    if (fabs(added_m3 - added_want) > vp * (1 + 1e-6))
        return "the added vent did not emit at its rate";
    if (g->wall_point >= 0 && g->wall_frame >= 0 && !close_to(q->wall_raise, g->wall.height_m, 1e-4, 1e-4))
        return "the wall did not raise the terrain";
    return NULL;
}

/* One frame into slot's command buffer: the game's actions (game non-NULL),
 * lavaflow's compute (unless advance_s < 0: the same state again), the
 * query, then the host's pass sampling the surface or, with look, lavaflow's
 * renderer into the slot's target, then a copy of the frame for the check.
 * Submitted with the slot's fence, not waited for: the caller waits for the
 * slot's fence before it records into the slot again. */
static void host_frame(host *h, lf_sim *sim, int slot, int f, uint32_t w, uint32_t hgt, const float push[4], double advance_s,
                       const builtin_look *look, game *g)
{
    VkCommandBuffer cmd = h->cmd[slot];
    CHECK(vkResetCommandBuffer(cmd, 0));
    VkCommandBufferBeginInfo bi = { .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                    .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT };
    CHECK(vkBeginCommandBuffer(cmd, &bi));
    /* 0. the game's edits and vent changes, before the steps they act on */
    if (g)
        game_record(g, sim, cmd, f);
    /* 1. lavaflow records its sub-steps and the surface rebuild, with the
     *    barriers that make the image readable by our fragment shader; the
     *    frame's counters land in our slot of lavaflow's ring. */
    if (advance_s >= 0 && lf_sim_record_frame(sim, cmd, &(lf_frame_desc){ .advance_s = advance_s, .max_steps = 32,
                                                                          .slot = (uint32_t)slot }) != LF_SUCCESS) {
        fprintf(stderr, "example-host: lf_sim_record_frame failed\n");
        exit(1);
    }
    /* 1'. the game asks the lava about its points; the answer lands in the
     *     same slot, readable once this frame's fence has signalled */
    if (g && lf_sim_record_query(sim, cmd, g->xy, g->n_points, (uint32_t)slot) != LF_SUCCESS) {
        fprintf(stderr, "example-host: lf_sim_record_query failed\n");
        exit(1);
    }
    if (look) {
        /* 2'. lavaflow's renderer into our target, in our command buffer: the
         *     surface is fresh (no second rebuild); with the glow, its own
         *     float images, bloom and tone map, then the target left ready
         *     for our copy. */
        lf_render_target t = { .image = (uint64_t)(uintptr_t)h->target[slot], .view = (uint64_t)(uintptr_t)h->target_view[slot],
                               .width = w, .height = hgt, .old_layout = VK_IMAGE_LAYOUT_UNDEFINED,
                               .new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL };
        if (lf_renderer_record(look->renderer, cmd, &t, &look->desc) != LF_SUCCESS) {
            fprintf(stderr, "example-host: lf_renderer_record failed\n");
            exit(1);
        }
    } else {
        host_pass(h, slot, w, hgt, push);
    }
    /* 3. read the frame back (a game would present it instead) */
    VkBufferImageCopy region = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { w, hgt, 1 } };
    vkCmdCopyImageToBuffer(cmd, h->target[slot], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, h->readback[slot], 1, &region);
    VkMemoryBarrier2 mb = { .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER_2, .srcStageMask = VK_PIPELINE_STAGE_2_TRANSFER_BIT,
                            .srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT, .dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT,
                            .dstAccessMask = VK_ACCESS_2_HOST_READ_BIT };
    vkCmdPipelineBarrier2(cmd, &(VkDependencyInfo){ .sType = VK_STRUCTURE_TYPE_DEPENDENCY_INFO, .memoryBarrierCount = 1,
                                                    .pMemoryBarriers = &mb });
    CHECK(vkEndCommandBuffer(cmd));
    /* 4. the host submits; it waits on this fence only before reusing the slot */
    VkSubmitInfo si = { .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1, .pCommandBuffers = &cmd };
    CHECK(vkResetFences(h->device, 1, &h->fence[slot]));
    CHECK(vkQueueSubmit(h->queue, 1, &si, h->fence[slot]));
}

static void host_wait(host *h, int slot) { CHECK(vkWaitForFences(h->device, 1, &h->fence[slot], VK_TRUE, UINT64_MAX)); }

/* 2. the host's own render pass, sampling the surface image; the target is
 *    left in TRANSFER_SRC_OPTIMAL for the copy. */
static void host_pass(host *h, int slot, uint32_t w, uint32_t hgt, const float push[4])
{
    VkCommandBuffer cmd = h->cmd[slot];
    image_barrier(cmd, h->target[slot], VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_PIPELINE_STAGE_2_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo ca = { .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO, .imageView = h->target_view[slot],
                                     .imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR,
                                     .storeOp = VK_ATTACHMENT_STORE_OP_STORE };
    VkRenderingInfo ri = { .sType = VK_STRUCTURE_TYPE_RENDERING_INFO, .renderArea = { { 0, 0 }, { w, hgt } }, .layerCount = 1,
                           .colorAttachmentCount = 1, .pColorAttachments = &ca };
    vkCmdBeginRendering(cmd, &ri);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, h->pipeline); /* lavaflow left its compute state bound */
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, h->layout, 0, 1, &h->set, 0, NULL);
    vkCmdPushConstants(cmd, h->layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16, push);
    vkCmdSetViewport(cmd, 0, 1, &(VkViewport){ 0, 0, (float)w, (float)hgt, 0, 1 });
    vkCmdSetScissor(cmd, 0, 1, &(VkRect2D){ { 0, 0 }, { w, hgt } });
    vkCmdDraw(cmd, 3, 1, 0, 0);
    vkCmdEndRendering(cmd);
    image_barrier(cmd, h->target[slot], VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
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
    for (int k = 0; k < FRAMES_IN_FLIGHT; k++) {
        vkDestroyBuffer(h->device, h->readback[k], NULL);
        vkFreeMemory(h->device, h->readback_mem[k], NULL);
        vkDestroyImageView(h->device, h->target_view[k], NULL);
        vkDestroyImage(h->device, h->target[k], NULL);
        vkFreeMemory(h->device, h->target_mem[k], NULL);
        vkDestroyFence(h->device, h->fence[k], NULL);
    }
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
 * and checks that the glow only brightens (the filmic curve of
 * shaders/common/lf_colour.h is increasing, so adding light never darkens,
 * a unit of rounding aside: the glow path keeps the colour in half floats), that there is lava, and that the loop's last frame is the
 * render with the chosen setting, byte for byte. Returns why it failed, or
 * NULL. */
static const char *check_builtin(host *h, int last_slot, lf_sim *sim, builtin_look *look, uint32_t w, uint32_t hgt,
                                 const lf_stats *st)
{
    size_t n = (size_t)w * hgt * 4;
    uint8_t *last = malloc(n), *glow = malloc(n), *plain = malloc(n);
    if (!last || !glow || !plain) {
        free(last);
        free(glow);
        free(plain);
        return "out of memory";
    }
    memcpy(last, h->readback_map[last_slot], n);
    bool chosen = look->desc.no_glow;
    look->desc.no_glow = false;
    host_frame(h, sim, 0, -1, w, hgt, NULL, -1, look, NULL);
    host_wait(h, 0);
    memcpy(glow, h->readback_map[0], n);
    look->desc.no_glow = true;
    host_frame(h, sim, 0, -1, w, hgt, NULL, -1, look, NULL);
    host_wait(h, 0);
    memcpy(plain, h->readback_map[0], n);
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
static const char *check_grid(const host *h, int last_slot, lf_sim *sim, uint32_t w, uint32_t hgt, const lf_stats *st, int frames,
                              double expect_t)
{
    float *thick = malloc(sizeof(float) * w * hgt);
    if (!thick || lf_sim_read_field(sim, LF_FIELD_THICKNESS, thick)) {
        free(thick);
        return "lf_sim_read_field failed";
    }
    const uint8_t *px = h->readback_map[last_slot];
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
    if (lf_terrain_build(&scene.terrain, &terrain, err, sizeof err) ||
        lf_scene_georeference(&scene, &terrain, scene_path ? scene_path : "scene", err, sizeof err)) {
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
        /* a slot of lavaflow's query and counter ring per frame in flight;
         * room for the vent the game adds */
        lf_sim_create(ctx, &(lf_sim_desc){ .scene = &scene, .terrain = &terrain, .frames_in_flight = FRAMES_IN_FLIGHT,
                                           .max_vents = (uint32_t)(scene.n_vents < LF_MAX_VENTS ? scene.n_vents + 1 : LF_MAX_VENTS) },
                      &sim) ||
        lf_sim_surface(sim, &surf)) {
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

    game g;
    game_plan(&g, &scene, &terrain, frames);
    if (scene.n_vents >= LF_MAX_VENTS)
        g.add_frame = -1; /* no room for another vent */
    query_state q = { .frame = { -1, -1 }, .rec = calloc((size_t)frames, sizeof(frame_record)) };
    if (!q.rec) {
        fprintf(stderr, "example-host: out of memory\n");
        return 1;
    }
    int pending[FRAMES_IN_FLIGHT] = { -1, -1 }; /* the frame submitted in each slot and not yet retired */

    /* The render loop: 60 frames a second of game time, the lava 60x faster,
     * two frames in flight: frame f records into slot f % 2 once the frame
     * that last used the slot (f - 2) has signalled its fence. */
    const double advance_s = 60.0 / 60.0;
    for (int f = 0; f < frames; f++) {
        int slot = f % FRAMES_IN_FLIGHT;
        host_wait(&h, slot);
        if (pending[slot] >= 0) {
            game_retire(&g, &q, sim, slot, pending[slot], advance_s);
            pending[slot] = -1;
        }
        host_frame(&h, sim, slot, f, w, hgt, push, advance_s, builtin ? &look : NULL, &g);
        pending[slot] = f;
        if ((f + 1) % 10 == 0 || f + 1 == frames) {
            /* Every 10 frames: both frames done, then the blocking reads
             * (none may run with a frame pending) against the last query. */
            for (int k = 1; k <= FRAMES_IN_FLIGHT; k++) {
                int s2 = (slot + k) % FRAMES_IN_FLIGHT; /* the older frame first */
                host_wait(&h, s2);
                if (pending[s2] >= 0) {
                    game_retire(&g, &q, sim, s2, pending[s2], advance_s);
                    pending[s2] = -1;
                }
            }
            game_check_grids(&g, &q, sim, &terrain, slot);
        }
        if ((f + 1) % 20 == 0 || f + 1 == frames) {
            const frame_record *r = &q.rec[f];
            printf("frame %d: t = %.2f s, %.1f m3 emitted\n", f + 1, r->t_s, r->emitted_m3);
        }
    }

    lf_stats st;
    lf_sim_poll(sim, &st); /* no frame pending */
    double expect_t = frames * advance_s;
    bool clock_ok = fabs(st.t_s - expect_t) <= 1e-3 * expect_t + 1e-3;
    int last_slot = (frames - 1) % FRAMES_IN_FLIGHT;
    const char *failed = game_check_ledger(&g, &q, &scene, frames, advance_s);
    const char *look_failed = builtin ? check_builtin(&h, last_slot, sim, &look, w, hgt, &st)
                                      : check_grid(&h, last_slot, sim, w, hgt, &st, frames, expect_t);
    if (!failed)
        failed = look_failed;
    free(q.rec);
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
