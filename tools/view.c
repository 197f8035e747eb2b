/*
 * lavaflow-view: the standalone SDL2 viewer.
 *
 *   lavaflow-view SCENE.ini [--set SECTION.KEY=VALUE]... [--validation] [--size WxH]
 *                 [--time-scale X] [--autotest N]
 *
 * Owns the window, the swapchain, the per-frame acquire / record / submit /
 * present loop and the input; the library owns the simulation and the
 * rendering (lf_renderer_record into our command buffer). One frame in
 * flight: lf_sim_advance_to submits to the same queue and must not run while
 * a recorded frame that rebuilds the surface image is pending, so each frame
 * waits for the previous one's fence before stepping. docs/VIEWER.md lists
 * the controls.
 *
 * Vulkan entry points: the viewer's own calls go through volk (compiled in,
 * tools/meson.build), loaded here for the instance and device the library
 * created; the library calls through its own per-context table.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <volk.h>
#include <SDL.h>
#include <SDL_vulkan.h>

#include "lavaflow/lavaflow.h"
#include "tool_common.h"

#define MAX_IMAGES 8
#define MAX_SETS 256
#define HUD_PASSES 4
#define MAX_PASSES 64

static const char usage_text[] =
    "usage: lavaflow-view SCENE.ini [--set SECTION.KEY=VALUE]... [--validation] [--size WxH]\n"
    "                     [--time-scale X] [--autotest N]\n"
    "  --set SECTION.KEY=VAL  override one scene key, as for 'lavaflow run'\n"
    "  --validation           enable the Vulkan validation layers (also LAVAFLOW_VALIDATION=1)\n"
    "  --size WxH             initial window size in pixels (default 1280x720)\n"
    "  --time-scale X         simulated seconds per real second at start (default 1)\n"
    "  --autotest N           scripted run of N frames (resizes, minimise, click, every key), then exit\n";

static const char controls_text[] =
    "controls: left-drag orbit | right/middle-drag pan | wheel zoom | left click: move vent 0 here\n"
    "          Space pause | S or Right: one step (paused) | +/- time scale x2 / x0.5\n"
    "          1 auto  2 temperature  3 thickness  4 particles | F frame the lava / the terrain\n"
    "          G glow on / off | R reset camera | Esc or Q quit\n";

/* ---------------------------------------------------------------- state */

typedef struct swapchain {
    VkSwapchainKHR handle;
    VkFormat format;
    VkColorSpaceKHR color_space;
    VkExtent2D extent;
    uint32_t n_images;
    VkImage images[MAX_IMAGES];
    VkImageView views[MAX_IMAGES];
} swapchain;

typedef struct viewer {
    /* options */
    const char *scene_path;
    const char *sets[MAX_SETS];
    int n_sets;
    bool validation;
    int width, height;
    double time_scale;
    int autotest; /* frames; 0: interactive */

    char err[1024];
    tool_log log; /* as in the CLI, but validation messages are shown (and counted) at once */
    lf_scene scene;
    lf_heightmap terrain;

    SDL_Window *window;
    bool sdl_up;
    lf_context *ctx;
    lf_sim *sim;
    lf_renderer *renderer;

    VkInstance instance;
    VkPhysicalDevice phys;
    VkDevice device;
    VkQueue queue;
    uint32_t queue_family;
    VkSurfaceKHR surface;
    swapchain sc;
    VkCommandPool pool;
    VkCommandBuffer cmd;
    VkSemaphore acquired;
    VkSemaphore rendered[MAX_IMAGES]; /* per swapchain image: a present may still wait on it */
    VkFence fence;

    /* interaction */
    lf_camera camera, home;
    lf_view view;
    bool paused, step_pending, need_recreate, quit;
    int drag_button;          /* SDL button held, 0: none */
    int press_x, press_y;     /* where the left button went down */
    bool dragged;             /* moved beyond the click threshold */
    bool click_pending;       /* a click to handle once the last frame is done */
    int click_x, click_y;

    /* counters */
    uint32_t recreations;
    uint64_t frames_drawn;
    bool vent_moved;
    double vent_x, vent_y;
    bool seen_minimised;
    bool camera_moved;        /* autotest: the drags and the wheel moved the camera */
    bool frame_pending;       /* F: toggle the framing once the last frame is done */
    bool no_glow;             /* G: no glow around hot lava */
    bool framing_lava;        /* the camera frames the lava's bounding box (F), not the terrain */
    bool lava_framed;         /* autotest: F framed the lava, closer than the whole terrain */
    uint32_t clicks;          /* clicks handled */
    bool used_hide;           /* autotest: hid the window because nothing minimised it */
    uint32_t frames_skipped;  /* loop iterations with nothing to draw into */
    bool failed;

    /* HUD */
    lf_stats stats;
    double rate_t0;
    uint64_t rate_steps0;
    uint32_t rate_frames;
    double steps_per_s;
    char pass_text[256];
    char hud[512];
} viewer;

static bool fail(viewer *v, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->err, sizeof v->err, fmt, ap);
    va_end(ap);
    v->failed = true;
    return false;
}

/* A failed library call: "WHAT: <held library message or the result's name>". */
static bool lib_fail(viewer *v, lf_result r, const char *what)
{
    tool_lib_error(&v->log, r, what, v->err, sizeof v->err);
    v->failed = true;
    return false;
}

#define VKV(v, call)                                                                    \
    do {                                                                                \
        VkResult vkv_res_ = (call);                                                     \
        if (vkv_res_ != VK_SUCCESS)                                                     \
            return fail((v), "%s failed: VkResult %d (%s:%d)", #call, (int)vkv_res_,     \
                        __FILE__, __LINE__);                                            \
    } while (0)

/* ---------------------------------------------------------------- swapchain */

static void destroy_views(viewer *v)
{
    for (uint32_t i = 0; i < v->sc.n_images; i++) {
        if (v->sc.views[i])
            vkDestroyImageView(v->device, v->sc.views[i], NULL);
        v->sc.views[i] = VK_NULL_HANDLE;
    }
    v->sc.n_images = 0;
}

static bool choose_format(viewer *v)
{
    uint32_t n = 0;
    VKV(v, vkGetPhysicalDeviceSurfaceFormatsKHR(v->phys, v->surface, &n, NULL));
    if (n == 0)
        return fail(v, "the window surface offers no formats");
    VkSurfaceFormatKHR f[64];
    if (n > 64)
        n = 64;
    VkResult r = vkGetPhysicalDeviceSurfaceFormatsKHR(v->phys, v->surface, &n, f);
    if (r != VK_SUCCESS && r != VK_INCOMPLETE)
        return fail(v, "vkGetPhysicalDeviceSurfaceFormatsKHR: VkResult %d", (int)r);
    /* The renderer writes display-ready colour, so a UNORM target. */
    const VkFormat prefer[] = { VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM };
    for (size_t p = 0; p < sizeof prefer / sizeof *prefer; p++)
        for (uint32_t i = 0; i < n; i++)
            if (f[i].format == prefer[p] && f[i].colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
                v->sc.format = f[i].format;
                v->sc.color_space = f[i].colorSpace;
                return true;
            }
    v->sc.format = f[0].format == VK_FORMAT_UNDEFINED ? VK_FORMAT_B8G8R8A8_UNORM : f[0].format;
    v->sc.color_space = f[0].colorSpace;
    return true;
}

/* (Re)creates the swapchain for the window's current size. Sets *empty when
 * the surface has a zero extent (minimised): nothing to draw into. */
static bool create_swapchain(viewer *v, bool *empty)
{
    *empty = false;
    VkSurfaceCapabilitiesKHR caps;
    VKV(v, vkGetPhysicalDeviceSurfaceCapabilitiesKHR(v->phys, v->surface, &caps));
    VkExtent2D ext = caps.currentExtent;
    if (ext.width == UINT32_MAX) {
        int w, h;
        SDL_Vulkan_GetDrawableSize(v->window, &w, &h);
        ext.width = (uint32_t)(w < 0 ? 0 : w);
        ext.height = (uint32_t)(h < 0 ? 0 : h);
        if (ext.width < caps.minImageExtent.width) ext.width = caps.minImageExtent.width;
        if (ext.height < caps.minImageExtent.height) ext.height = caps.minImageExtent.height;
        if (ext.width > caps.maxImageExtent.width) ext.width = caps.maxImageExtent.width;
        if (ext.height > caps.maxImageExtent.height) ext.height = caps.maxImageExtent.height;
    }
    if (ext.width == 0 || ext.height == 0) {
        *empty = true;
        return true;
    }
    VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    if (!(caps.supportedUsageFlags & usage))
        return fail(v, "the window surface does not support colour-attachment images");
    usage |= caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    uint32_t n_min = caps.minImageCount + 1;
    if (caps.maxImageCount && n_min > caps.maxImageCount)
        n_min = caps.maxImageCount;
    if (n_min > MAX_IMAGES)
        n_min = MAX_IMAGES;
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    if (!(caps.supportedCompositeAlpha & alpha))
        alpha = (VkCompositeAlphaFlagBitsKHR)(caps.supportedCompositeAlpha & -caps.supportedCompositeAlpha);
    VkSwapchainKHR old = v->sc.handle;
    VkSwapchainCreateInfoKHR ci = {
        .sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR,
        .surface = v->surface,
        .minImageCount = n_min,
        .imageFormat = v->sc.format,
        .imageColorSpace = v->sc.color_space,
        .imageExtent = ext,
        .imageArrayLayers = 1,
        .imageUsage = usage,
        .imageSharingMode = VK_SHARING_MODE_EXCLUSIVE,
        .preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                            ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR : caps.currentTransform,
        .compositeAlpha = alpha,
        .presentMode = VK_PRESENT_MODE_FIFO_KHR, /* always supported */
        .clipped = VK_TRUE,
        .oldSwapchain = old,
    };
    destroy_views(v);
    VkSwapchainKHR sc = VK_NULL_HANDLE;
    VkResult r = vkCreateSwapchainKHR(v->device, &ci, NULL, &sc);
    if (old)
        vkDestroySwapchainKHR(v->device, old, NULL);
    v->sc.handle = sc;
    if (r != VK_SUCCESS)
        return fail(v, "vkCreateSwapchainKHR (%ux%u): VkResult %d", ext.width, ext.height, (int)r);
    v->sc.extent = ext;
    uint32_t n = 0;
    VKV(v, vkGetSwapchainImagesKHR(v->device, sc, &n, NULL));
    if (n > MAX_IMAGES)
        return fail(v, "the swapchain has %u images (at most %d handled)", n, MAX_IMAGES);
    VKV(v, vkGetSwapchainImagesKHR(v->device, sc, &n, v->sc.images));
    for (uint32_t i = 0; i < n; i++) {
        VkImageViewCreateInfo vci = {
            .sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO,
            .image = v->sc.images[i],
            .viewType = VK_IMAGE_VIEW_TYPE_2D,
            .format = v->sc.format,
            .subresourceRange = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1 },
        };
        VKV(v, vkCreateImageView(v->device, &vci, NULL, &v->sc.views[i]));
        v->sc.n_images = i + 1;
    }
    return true;
}

static bool recreate_swapchain(viewer *v, bool *empty)
{
    vkDeviceWaitIdle(v->device);
    if (!create_swapchain(v, empty))
        return false;
    if (!*empty) {
        v->recreations++;
        v->need_recreate = false;
        if (v->autotest)
            printf("swapchain recreated: %ux%u\n", v->sc.extent.width, v->sc.extent.height);
    }
    return true;
}

/* ---------------------------------------------------------------- Vulkan set-up */

static bool init_vulkan(viewer *v)
{
    unsigned n_ext = 0;
    if (!SDL_Vulkan_GetInstanceExtensions(v->window, &n_ext, NULL))
        return fail(v, "SDL_Vulkan_GetInstanceExtensions: %s", SDL_GetError());
    const char *exts[16];
    if (n_ext > 16)
        return fail(v, "SDL needs %u instance extensions (at most 16 handled)", n_ext);
    if (!SDL_Vulkan_GetInstanceExtensions(v->window, &n_ext, exts))
        return fail(v, "SDL_Vulkan_GetInstanceExtensions: %s", SDL_GetError());
    lf_context_desc cd = {
        .log = tool_log_cb,
        .log_user = &v->log,
        .log_level = LF_LOG_WARN,
        .validation = v->validation,
        .instance_extensions = exts,
        .n_instance_extensions = n_ext,
        .present = true,
    };
    tool_context_env(&cd);
    tool_lavapipe_threads();
    lf_result r = lf_context_create(&cd, &v->ctx);
    if (r != LF_SUCCESS)
        return lib_fail(v, r, NULL);
    tool_flush_pending(&v->log);
    lf_vulkan_import imp;
    lf_context_vulkan(v->ctx, &imp);
    volkInitializeCustom((PFN_vkGetInstanceProcAddr)imp.get_instance_proc_addr);
    volkLoadInstance((VkInstance)imp.instance);
    volkLoadDevice((VkDevice)imp.device);
    v->instance = imp.instance;
    v->phys = imp.physical_device;
    v->device = imp.device;
    v->queue_family = imp.queue_family;
    vkGetDeviceQueue(v->device, imp.queue_family, imp.queue_index, &v->queue);
    /* dynamic rendering: lf_renderer_create (init_sim) checks it */

    if (!SDL_Vulkan_CreateSurface(v->window, v->instance, &v->surface))
        return fail(v, "SDL_Vulkan_CreateSurface: %s", SDL_GetError());
    VkBool32 ok = VK_FALSE;
    VKV(v, vkGetPhysicalDeviceSurfaceSupportKHR(v->phys, v->queue_family, v->surface, &ok));
    if (!ok)
        return fail(v, "device '%s': queue family %u cannot present to this window",
                    lf_context_device_name(v->ctx), v->queue_family);
    if (!choose_format(v))
        return false;

    VkCommandPoolCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
        .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
        .queueFamilyIndex = v->queue_family,
    };
    VKV(v, vkCreateCommandPool(v->device, &pci, NULL, &v->pool));
    VkCommandBufferAllocateInfo ai = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
        .commandPool = v->pool,
        .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
        .commandBufferCount = 1,
    };
    VKV(v, vkAllocateCommandBuffers(v->device, &ai, &v->cmd));
    VkSemaphoreCreateInfo si = { .sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO };
    VKV(v, vkCreateSemaphore(v->device, &si, NULL, &v->acquired));
    for (int i = 0; i < MAX_IMAGES; i++)
        VKV(v, vkCreateSemaphore(v->device, &si, NULL, &v->rendered[i]));
    VkFenceCreateInfo fi = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, .flags = VK_FENCE_CREATE_SIGNALED_BIT };
    VKV(v, vkCreateFence(v->device, &fi, NULL, &v->fence));
    bool empty;
    if (!create_swapchain(v, &empty))
        return false;
    v->need_recreate = empty;
    return true;
}

static bool init_sim(viewer *v)
{
    lf_sim_desc sd = { .scene = &v->scene, .terrain = &v->terrain, .profile = true };
    lf_result r = lf_sim_create(v->ctx, &sd, &v->sim);
    if (r != LF_SUCCESS)
        return lib_fail(v, r, v->scene_path);
    tool_flush_pending(&v->log);
    lf_renderer_desc rd = { .sim = v->sim, .color_format = (uint32_t)v->sc.format };
    r = lf_renderer_create(&rd, &v->renderer);
    if (r != LF_SUCCESS)
        return lib_fail(v, r, "renderer");
    tool_flush_pending(&v->log);
    lf_camera_frame_terrain(v->sim, &v->home);
    v->camera = v->home;
    return true;
}

static void shutdown_all(viewer *v)
{
    if (v->device)
        vkDeviceWaitIdle(v->device);
    lf_renderer_destroy(&v->renderer);
    if (v->device) {
        destroy_views(v);
        if (v->sc.handle)
            vkDestroySwapchainKHR(v->device, v->sc.handle, NULL);
        v->sc.handle = VK_NULL_HANDLE;
        if (v->fence)
            vkDestroyFence(v->device, v->fence, NULL);
        for (int i = 0; i < MAX_IMAGES; i++)
            if (v->rendered[i])
                vkDestroySemaphore(v->device, v->rendered[i], NULL);
        if (v->acquired)
            vkDestroySemaphore(v->device, v->acquired, NULL);
        if (v->pool)
            vkDestroyCommandPool(v->device, v->pool, NULL);
    }
    if (v->surface)
        vkDestroySurfaceKHR(v->instance, v->surface, NULL);
    v->surface = VK_NULL_HANDLE;
    lf_sim_destroy(&v->sim);
    lf_context_destroy(&v->ctx);
    v->device = VK_NULL_HANDLE;
    if (v->window)
        SDL_DestroyWindow(v->window);
    v->window = NULL;
    if (v->sdl_up)
        SDL_Quit();
    v->sdl_up = false;
    lf_heightmap_free(&v->terrain);
}

/* ---------------------------------------------------------------- frame */

static bool record_frame(viewer *v, uint32_t image)
{
    VkCommandBufferBeginInfo bi = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
        .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT,
    };
    VKV(v, vkResetCommandBuffer(v->cmd, 0));
    VKV(v, vkBeginCommandBuffer(v->cmd, &bi));
    lf_render_target t = {
        .image = (uint64_t)(uintptr_t)v->sc.images[image],
        .view = (uint64_t)(uintptr_t)v->sc.views[image],
        .width = v->sc.extent.width,
        .height = v->sc.extent.height,
        .old_layout = VK_IMAGE_LAYOUT_UNDEFINED,
        .new_layout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
    };
    lf_render_desc rd = { .camera = v->camera, .view = v->view, .hud = v->hud, .no_glow = v->no_glow };
    lf_result r = lf_renderer_record(v->renderer, v->cmd, &t, &rd);
    if (r != LF_SUCCESS)
        return lib_fail(v, r, "lf_renderer_record");
    tool_flush_pending(&v->log);
    VKV(v, vkEndCommandBuffer(v->cmd));
    return true;
}

/* Acquire, record, submit, present. Returns false on a hard error only; an
 * out-of-date swapchain just sets need_recreate. */
static bool draw_frame(viewer *v)
{
    uint32_t image = 0;
    VkResult r = vkAcquireNextImageKHR(v->device, v->sc.handle, UINT64_MAX, v->acquired, VK_NULL_HANDLE, &image);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
        v->need_recreate = true;
        return true; /* the semaphore was not signalled */
    }
    if (r == VK_SUBOPTIMAL_KHR)
        v->need_recreate = true; /* draw this one (the semaphore is signalled), then recreate */
    else if (r != VK_SUCCESS)
        return fail(v, "vkAcquireNextImageKHR: VkResult %d", (int)r);
    if (!record_frame(v, image))
        return false;
    /* The renderer's first write to the image is a colour attachment write
     * (or, for a clear, a transfer): wait for the acquire before both. */
    VkPipelineStageFlags wait = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo si = {
        .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO,
        .waitSemaphoreCount = 1,
        .pWaitSemaphores = &v->acquired,
        .pWaitDstStageMask = &wait,
        .commandBufferCount = 1,
        .pCommandBuffers = &v->cmd,
        .signalSemaphoreCount = 1,
        .pSignalSemaphores = &v->rendered[image],
    };
    VKV(v, vkResetFences(v->device, 1, &v->fence));
    VKV(v, vkQueueSubmit(v->queue, 1, &si, v->fence));
    VkPresentInfoKHR pi = {
        .sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR,
        .waitSemaphoreCount = 1,
        .pWaitSemaphores = &v->rendered[image],
        .swapchainCount = 1,
        .pSwapchains = &v->sc.handle,
        .pImageIndices = &image,
    };
    r = vkQueuePresentKHR(v->queue, &pi);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
        v->need_recreate = true;
    else if (r != VK_SUCCESS)
        return fail(v, "vkQueuePresentKHR: VkResult %d", (int)r);
    v->frames_drawn++;
    return true;
}

/* ---------------------------------------------------------------- HUD */

static int cmp_pass(const void *a, const void *b)
{
    double x = ((const lf_pass_report *)a)->gpu_ms, y = ((const lf_pass_report *)b)->gpu_ms;
    return (x < y) - (x > y);
}

static void update_hud(viewer *v)
{
    lf_sim_poll(v->sim, &v->stats);
    double t = tool_now_s();
    v->rate_frames++;
    if (t - v->rate_t0 >= 1.0) {
        double span = t - v->rate_t0;
        v->steps_per_s = (double)(v->stats.steps - v->rate_steps0) / span;
        /* GPU ms per pass, averaged over the frames of the last second */
        lf_pass_report p[MAX_PASSES];
        uint32_t n = lf_sim_passes(v->sim, p, MAX_PASSES);
        if (n > MAX_PASSES)
            n = MAX_PASSES;
        qsort(p, n, sizeof *p, cmp_pass);
        size_t k = 0;
        v->pass_text[0] = '\0';
        if (lf_sim_profiling(v->sim)) {
            for (uint32_t i = 0; i < n && i < HUD_PASSES && k < sizeof v->pass_text; i++)
                k += (size_t)snprintf(v->pass_text + k, sizeof v->pass_text - k, "%s%s %.2f", i ? "  " : "",
                                      p[i].name, p[i].gpu_ms / (double)v->rate_frames);
            if (k < sizeof v->pass_text)
                snprintf(v->pass_text + k, sizeof v->pass_text - k, "%s", n ? " ms/frame" : "no passes");
            lf_sim_profile_reset(v->sim);
        } else {
            snprintf(v->pass_text, sizeof v->pass_text, "no GPU timestamps on this queue");
        }
        v->rate_t0 = t;
        v->rate_steps0 = v->stats.steps;
        v->rate_frames = 0;
    }
    snprintf(v->hud, sizeof v->hud,
             "t %.1f s  particles %u  steps/s %.0f\n"
             "time x%g%s  view %s\n"
             "%s",
             v->stats.t_s, v->stats.particles, v->steps_per_s, v->time_scale, v->paused ? "  PAUSED" : "",
             (const char *[]){ "auto", "temperature", "thickness", "particles" }[v->view], v->pass_text);
}

/* ---------------------------------------------------------------- input */

/* Window coordinates (SDL points) to swapchain pixels. */
static void to_pixels(viewer *v, int x, int y, double *px, double *py)
{
    int ww, wh;
    SDL_GetWindowSize(v->window, &ww, &wh);
    *px = ww > 0 ? (x + 0.5) * v->sc.extent.width / ww : x;
    *py = wh > 0 ? (y + 0.5) * v->sc.extent.height / wh : y;
}

static void click(viewer *v, int x, int y)
{
    double px, py, wx, wy;
    v->clicks++;
    to_pixels(v, x, y, &px, &py);
    if (!lf_renderer_pick(v->renderer, &v->camera, v->sc.extent.width, v->sc.extent.height, px, py, &wx, &wy)) {
        printf("click at (%d, %d): not on the terrain\n", x, y);
        return;
    }
    if (v->scene.n_vents == 0) {
        printf("click at (%.1f, %.1f) m: the scene has no vent to move\n", wx, wy);
        return;
    }
    lf_result r = lf_sim_set_vent_position(v->sim, 0, wx, wy);
    if (r != LF_SUCCESS) {
        char msg[1100];
        tool_lib_error(&v->log, r, "cannot move the vent", msg, sizeof msg);
        fprintf(stderr, "lavaflow-view: %s\n", msg);
        return;
    }
    tool_flush_pending(&v->log);
    v->vent_moved = true;
    v->vent_x = wx;
    v->vent_y = wy;
    if (v->scene.vents[0].name[0])
        printf("vent 0 (%s) moved to (%.1f, %.1f) m\n", v->scene.vents[0].name, wx, wy);
    else
        printf("vent 0 moved to (%.1f, %.1f) m\n", wx, wy);
    fflush(stdout);
}

/* F: from the whole terrain to the lava's bounding box (from the home
 * camera's angles), and back. */
static void toggle_framing(viewer *v)
{
    if (v->framing_lava) {
        v->camera = v->home;
        v->framing_lava = false;
        return;
    }
    const lf_heightmap *hm = &v->terrain;
    float *thick = malloc(sizeof(float) * (size_t)hm->nx * hm->ny);
    double box[4] = { 1, 1, 0, 0 }; /* empty */
    lf_result r = thick ? tool_lava_box(v->sim, hm, thick, box) : LF_ERROR_OUT_OF_MEMORY;
    if (r != LF_SUCCESS) {
        free(thick);
        char msg[1100];
        tool_lib_error(&v->log, r, "cannot read the lava thickness to frame it", msg, sizeof msg);
        fprintf(stderr, "lavaflow-view: %s\n", msg);
        return;
    }
    free(thick);
    tool_flush_pending(&v->log);
    lf_camera c = v->home;
    tool_camera_frame_box(&v->scene, hm, box, &c);
    v->camera = c;
    v->framing_lava = true;
}

static void set_view(viewer *v, lf_view view)
{
    v->view = view;
}

static void on_key(viewer *v, SDL_Keycode k)
{
    switch (k) {
    case SDLK_ESCAPE: case SDLK_q: v->quit = true; break;
    case SDLK_SPACE: v->paused = !v->paused; break;
    case SDLK_s: case SDLK_RIGHT: if (v->paused) v->step_pending = true; break;
    case SDLK_PLUS: case SDLK_EQUALS: case SDLK_KP_PLUS:
        if (v->time_scale < 1e6) v->time_scale *= 2;
        break;
    case SDLK_MINUS: case SDLK_KP_MINUS:
        if (v->time_scale > 1e-3) v->time_scale *= 0.5;
        break;
    case SDLK_1: case SDLK_KP_1: set_view(v, LF_VIEW_AUTO); break;
    case SDLK_2: case SDLK_KP_2: set_view(v, LF_VIEW_TEMPERATURE); break;
    case SDLK_3: case SDLK_KP_3: set_view(v, LF_VIEW_THICKNESS); break;
    case SDLK_4: case SDLK_KP_4: set_view(v, LF_VIEW_PARTICLES); break;
    case SDLK_r: v->camera = v->home; v->framing_lava = false; break;
    case SDLK_f: v->frame_pending = true; break;
    case SDLK_g: v->no_glow = !v->no_glow; break;
    default: break;
    }
}

static void on_motion(viewer *v, const SDL_MouseMotionEvent *m)
{
    if (!v->drag_button)
        return;
    if (v->drag_button == SDL_BUTTON_LEFT) {
        int dx = m->x - v->press_x, dy = m->y - v->press_y;
        if (!v->dragged && dx * dx + dy * dy < 16)
            return; /* still a click */
        v->dragged = true;
        v->camera.yaw_deg = fmod(v->camera.yaw_deg - 0.3 * m->xrel + 360.0, 360.0);
        v->camera.pitch_deg = fmin(89.0, fmax(3.0, v->camera.pitch_deg + 0.3 * m->yrel));
        return;
    }
    /* Pan in the ground plane, so the point under the cursor roughly stays
     * there: metres per pixel at the target distance. */
    int wh;
    SDL_GetWindowSize(v->window, NULL, &wh);
    double fov = v->camera.fov_y_deg > 0 ? v->camera.fov_y_deg : 45.0;
    double s = 2.0 * v->camera.distance_m * tan(0.5 * fov * M_PI / 180.0) / (wh > 0 ? wh : 1);
    double yaw = v->camera.yaw_deg * M_PI / 180.0;
    double fx = -cos(yaw), fy = -sin(yaw); /* forward (eye to target) on the ground */
    double rx = -sin(yaw), ry = cos(yaw);  /* screen right on the ground */
    double fscale = s / fmax(0.2, sin(v->camera.pitch_deg * M_PI / 180.0));
    v->camera.target_m[0] += -rx * s * m->xrel + fx * fscale * m->yrel;
    v->camera.target_m[1] += -ry * s * m->xrel + fy * fscale * m->yrel;
}

static void on_event(viewer *v, const SDL_Event *e)
{
    switch (e->type) {
    case SDL_QUIT: v->quit = true; break;
    case SDL_KEYDOWN: on_key(v, e->key.keysym.sym); break;
    case SDL_MOUSEBUTTONDOWN:
        if (!v->drag_button) {
            v->drag_button = e->button.button;
            v->press_x = e->button.x;
            v->press_y = e->button.y;
            v->dragged = false;
        }
        break;
    case SDL_MOUSEBUTTONUP:
        if (e->button.button == v->drag_button) {
            if (v->drag_button == SDL_BUTTON_LEFT && !v->dragged) {
                /* handled after the fence wait: moving the vent writes a
                 * buffer the pending frame may read */
                v->click_pending = true;
                v->click_x = e->button.x;
                v->click_y = e->button.y;
            }
            v->drag_button = 0;
        }
        break;
    case SDL_MOUSEMOTION: on_motion(v, &e->motion); break;
    case SDL_MOUSEWHEEL:
        v->camera.distance_m = fmin(1e7, fmax(1.0, v->camera.distance_m * pow(0.88, e->wheel.y)));
        break;
    case SDL_WINDOWEVENT:
        /* Some servers (Xvfb) resize without making the swapchain out of
         * date: recreate on the event itself. */
        if (e->window.event == SDL_WINDOWEVENT_SIZE_CHANGED || e->window.event == SDL_WINDOWEVENT_RESTORED ||
            e->window.event == SDL_WINDOWEVENT_SHOWN)
            v->need_recreate = true;
        break;
    default: break;
    }
}

/* ---------------------------------------------------------------- autotest */

static void push_key(SDL_Keycode k)
{
    SDL_Event e = { .type = SDL_KEYDOWN };
    e.key.state = SDL_PRESSED;
    e.key.keysym.sym = k;
    SDL_PushEvent(&e);
}

/* A drag with button b from (x, y) by (dx, dy) in four moves. */
static void push_drag(int b, int x, int y, int dx, int dy)
{
    SDL_Event e = { .type = SDL_MOUSEBUTTONDOWN };
    e.button.button = (Uint8)b;
    e.button.state = SDL_PRESSED;
    e.button.x = x;
    e.button.y = y;
    SDL_PushEvent(&e);
    for (int i = 1; i <= 4; i++) {
        SDL_Event m = { .type = SDL_MOUSEMOTION };
        m.motion.state = SDL_BUTTON(b);
        m.motion.x = x + dx * i / 4;
        m.motion.y = y + dy * i / 4;
        m.motion.xrel = dx / 4;
        m.motion.yrel = dy / 4;
        SDL_PushEvent(&m);
    }
    e.type = SDL_MOUSEBUTTONUP;
    e.button.state = SDL_RELEASED;
    e.button.x = x + dx;
    e.button.y = y + dy;
    SDL_PushEvent(&e);
}

static void push_wheel(int y)
{
    SDL_Event e = { .type = SDL_MOUSEWHEEL };
    e.wheel.y = y;
    SDL_PushEvent(&e);
}

static void push_click(int x, int y)
{
    SDL_Event e = { .type = SDL_MOUSEBUTTONDOWN };
    e.button.button = SDL_BUTTON_LEFT;
    e.button.state = SDL_PRESSED;
    e.button.x = x;
    e.button.y = y;
    SDL_PushEvent(&e);
    e.type = SDL_MOUSEBUTTONUP;
    e.button.state = SDL_RELEASED;
    SDL_PushEvent(&e);
}

/* The script, by frame: each action goes through the same event handlers as
 * a user's input (pushed SDL events) or the same window calls. */
static void autotest_step(viewer *v, int frame)
{
    int n = v->autotest;
    int at[12];
    for (int i = 0; i < 12; i++)
        at[i] = 1 + (n - 2) * i / 12;
    if (frame == at[0]) {
        SDL_SetWindowSize(v->window, v->width * 3 / 4, v->height * 3 / 4);
    } else if (frame == at[1]) {
        int w, h;
        SDL_GetWindowSize(v->window, &w, &h);
        push_click(w / 2, h / 2);
    } else if (frame == at[2]) {
        SDL_SetWindowSize(v->window, v->width + 64, v->height + 48);
    } else if (frame == at[3]) {
        SDL_MinimizeWindow(v->window);
    } else if (frame == at[3] + 1 && !(SDL_GetWindowFlags(v->window) & SDL_WINDOW_MINIMIZED)) {
        /* No window manager (Xvfb) to iconify it: unmap it instead, which
         * is what iconifying does to an X11 window. */
        SDL_HideWindow(v->window);
        v->used_hide = true;
    } else if (frame == at[4]) {
        if (SDL_GetWindowFlags(v->window) & SDL_WINDOW_HIDDEN)
            SDL_ShowWindow(v->window);
        SDL_RestoreWindow(v->window);
    } else if (frame == at[5]) {
        push_key(SDLK_2);
        push_key(SDLK_PLUS);
        push_key(SDLK_g); /* the temperature view without the glow until at[6] */
    } else if (frame == at[6]) {
        push_key(SDLK_g);
        push_key(SDLK_3);
        push_key(SDLK_MINUS);
    } else if (frame == at[7]) {
        push_key(SDLK_4);
        push_key(SDLK_SPACE);
    } else if (frame == at[8]) {
        push_key(SDLK_s);
    } else if (frame == at[9]) {
        push_key(SDLK_RIGHT);
        push_key(SDLK_SPACE);
    } else if (frame == at[10]) {
        push_key(SDLK_1);
        SDL_SetWindowSize(v->window, v->width, v->height);
    } else if (frame == at[11]) {
        /* drags must move the camera and never the vent */
        push_drag(SDL_BUTTON_LEFT, 40, 40, 60, 20);
        push_drag(SDL_BUTTON_RIGHT, 40, 40, -30, 30);
        push_drag(SDL_BUTTON_MIDDLE, 40, 40, 10, -10);
        push_wheel(2);
    } else if (frame == at[11] + 1) {
        lf_camera c = v->camera, h = v->home;
        v->camera_moved = c.yaw_deg != h.yaw_deg && c.pitch_deg != h.pitch_deg && c.distance_m != h.distance_m &&
                          (c.target_m[0] != h.target_m[0] || c.target_m[1] != h.target_m[1]);
        push_key(SDLK_r);
    } else if (frame == at[11] + 2) {
        push_key(SDLK_f);
    } else if (frame == at[11] + 3) {
        v->lava_framed = v->framing_lava && v->camera.distance_m < v->home.distance_m;
        push_key(SDLK_f);
    }
}

/* ---------------------------------------------------------------- main loop */

/* Minimised or hidden (unmapped): nothing on screen to draw into. */
static bool minimised(viewer *v)
{
    return (SDL_GetWindowFlags(v->window) & (SDL_WINDOW_MINIMIZED | SDL_WINDOW_HIDDEN)) != 0;
}

static bool run(viewer *v)
{
    const double step_dt = 1.0 / 30.0; /* real seconds per S-key step */
    double last = tool_now_s();
    v->rate_t0 = last;
    update_hud(v); /* polls the counters */
    v->rate_steps0 = v->stats.steps;
    for (int frame = 0; !v->quit; frame++) {
        if (v->autotest && frame >= v->autotest)
            break;
        if (v->autotest)
            autotest_step(v, frame);
        SDL_Event e;
        while (SDL_PollEvent(&e))
            on_event(v, &e);
        if (v->quit)
            break;
        /* Minimised or zero-sized: draw nothing and block on events. The
         * simulation waits too (it advances per drawn frame). */
        bool empty = false;
        if (!minimised(v) && v->need_recreate && !recreate_swapchain(v, &empty))
            return false;
        if (minimised(v) || empty) {
            v->frames_skipped++;
            if (SDL_GetWindowFlags(v->window) & SDL_WINDOW_MINIMIZED)
                v->seen_minimised = true;
            if (SDL_WaitEventTimeout(&e, v->autotest ? 20 : 500))
                on_event(v, &e);
            last = tool_now_s();
            continue;
        }
        /* One frame in flight: the last one must be done before the sim runs. */
        VKV(v, vkWaitForFences(v->device, 1, &v->fence, VK_TRUE, UINT64_MAX));
        if (v->click_pending) {
            click(v, v->click_x, v->click_y);
            v->click_pending = false;
        }
        if (v->frame_pending) {
            toggle_framing(v);
            v->frame_pending = false;
        }
        double t = tool_now_s();
        double dt = fmin(fmax(t - last, 0.0), 0.1); /* a slow frame does not snowball */
        last = t;
        double advance = v->paused ? (v->step_pending ? step_dt * v->time_scale : 0.0) : dt * v->time_scale;
        v->step_pending = false;
        if (advance > 0) {
            lf_result r = lf_sim_advance_to(v->sim, lf_sim_time(v->sim) + advance);
            if (r != LF_SUCCESS)
                return lib_fail(v, r, "simulation");
            tool_flush_pending(&v->log);
        }
        update_hud(v);
        if (!draw_frame(v))
            return false;
    }
    return true;
}

/* ---------------------------------------------------------------- main */

static int usage_error(const char *fmt, const char *arg)
{
    fputs("lavaflow-view: ", stderr);
    fprintf(stderr, fmt, arg);
    fputs(" (see --help)\n", stderr);
    return 1;
}

int main(int argc, char **argv)
{
    static viewer vs; /* large (the scene); static keeps it off the stack */
    viewer *v = &vs;
    v->log.prefix = "lavaflow-view";
    v->log.validation_at_once = true;
    v->width = 1280;
    v->height = 720;
    v->time_scale = 1.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        bool has_next = i + 1 < argc;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage_text, stdout);
            fputs(controls_text, stdout);
            return 0;
        } else if (!strcmp(a, "--validation")) {
            v->validation = true;
        } else if (!strcmp(a, "--set")) {
            if (!has_next || !strchr(argv[i + 1], '='))
                return usage_error("%s needs SECTION.KEY=VALUE", a);
            if (v->n_sets == MAX_SETS)
                return usage_error("too many %s options", a);
            v->sets[v->n_sets++] = argv[++i];
        } else if (!strcmp(a, "--size")) {
            uint32_t w, h;
            if (!has_next || !tool_parse_size(argv[i + 1], 64, 16384, &w, &h))
                return usage_error("%s needs WxH, 64 to 16384 each, e.g. 1280x720", a);
            v->width = (int)w;
            v->height = (int)h;
            i++;
        } else if (!strcmp(a, "--time-scale")) {
            char *end = NULL;
            double x = has_next ? strtod(argv[i + 1], &end) : 0;
            if (!has_next || end == argv[i + 1] || *end || !(x > 0) || x > 1e6)
                return usage_error("%s needs a number in (0, 1e6]", a);
            v->time_scale = x;
            i++;
        } else if (!strcmp(a, "--autotest")) {
            char *end = NULL;
            long n = has_next ? strtol(argv[i + 1], &end, 10) : 0;
            if (!has_next || end == argv[i + 1] || *end || n < 20 || n > 100000)
                return usage_error("%s needs a frame count, at least 20", a);
            v->autotest = (int)n;
            i++;
        } else if (a[0] == '-' && a[1]) {
            return usage_error("unknown option '%s'", a);
        } else if (!v->scene_path) {
            v->scene_path = a;
        } else {
            return usage_error("unexpected argument '%s'", a);
        }
    }
    if (!v->scene_path)
        return usage_error("%s", "missing SCENE.ini");

    /* The scene first: bad input is reported without needing a display. */
    if (tool_load_scene(v->scene_path, v->sets, v->n_sets, &v->scene, &v->terrain, v->err, sizeof v->err)) {
        fprintf(stderr, "lavaflow-view: %s\n", v->err);
        lf_heightmap_free(&v->terrain);
        return 1;
    }

    bool ok = false;
#if defined(__unix__) && !defined(__APPLE__)
    /* Without a display SDL falls back to its offscreen driver (after
     * libwayland prints its own complaint), which cannot host Vulkan. */
    if (!getenv("SDL_VIDEODRIVER") && !getenv("DISPLAY") && !getenv("WAYLAND_DISPLAY")) {
        fail(v, "cannot open a window: no display (DISPLAY and WAYLAND_DISPLAY are unset)");
        goto done;
    }
#endif
    if (SDL_Init(SDL_INIT_VIDEO) != 0) {
        fail(v, "cannot open a window: %s", SDL_GetError());
        goto done;
    }
    v->sdl_up = true;
    char title[LF_PATH_MAX + 32];
    snprintf(title, sizeof title, "lavaflow-view: %s", v->scene_path);
    v->window = SDL_CreateWindow(title, SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, v->width, v->height,
                                 SDL_WINDOW_VULKAN | SDL_WINDOW_RESIZABLE | SDL_WINDOW_ALLOW_HIGHDPI);
    if (!v->window) {
        fail(v, "cannot open a Vulkan window: %s", SDL_GetError());
        goto done;
    }
    if (!init_vulkan(v) || !init_sim(v))
        goto done;
    printf("lavaflow-view: %s on %s, %ux%u\n", v->scene_path, lf_context_device_name(v->ctx),
           v->sc.extent.width, v->sc.extent.height);
    fputs(controls_text, stdout);
    fflush(stdout);
    ok = run(v);
done:;
    /* Shut down before the summary, so messages raised while destroying
     * (leaked objects) are counted too. */
    uint32_t vmsgs = lf_context_validation_messages(v->ctx);
    uint64_t frames = v->frames_drawn;
    shutdown_all(v);
    if (v->log.validation > vmsgs)
        vmsgs = v->log.validation;
    if (ok && v->autotest) {
        printf("autotest: %d frames, %llu drawn, %u swapchain recreations, ", v->autotest,
               (unsigned long long)frames, v->recreations);
        if (v->vent_moved)
            printf("vent moved to (%.1f, %.1f), ", v->vent_x, v->vent_y);
        else
            printf("vent not moved, ");
        printf("%s, %u frames not drawn, %u validation messages\n",
               v->seen_minimised ? "minimised" : v->used_hide ? "hidden (no window manager to minimise)" : "not minimised",
               v->frames_skipped, vmsgs);
        printf("autotest: hud: ");
        for (const char *c = v->hud; *c; c++)
            putchar(*c == '\n' ? '|' : *c);
        putchar('\n');
        fflush(stdout);
    }
    if (!ok) {
        fprintf(stderr, "lavaflow-view: %s\n", v->err[0] ? v->err : "failed");
        return 1;
    }
    if (v->autotest) {
        if (vmsgs) {
            fprintf(stderr, "lavaflow-view: autotest: %u validation messages\n", vmsgs);
            return 1;
        }
        if (!v->vent_moved || v->clicks != 1 || !v->camera_moved || !v->lava_framed || v->recreations < 2 ||
            frames == 0 || v->frames_skipped == 0) {
            fprintf(stderr, "lavaflow-view: autotest: incomplete (vent %s, %u clicks for 1, camera %s, lava %s, "
                    "%u recreations, %llu frames drawn, %u while minimised)\n", v->vent_moved ? "moved" : "not moved",
                    v->clicks, v->camera_moved ? "moved" : "not moved", v->lava_framed ? "framed" : "not framed",
                    v->recreations,
                    (unsigned long long)frames, v->frames_skipped);
            return 1;
        }
    }
    return 0;
}
