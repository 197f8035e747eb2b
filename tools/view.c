/*
 * lavaflow-view: the standalone SDL2 viewer.
 *
 *   lavaflow-view SCENE.ini [--set SECTION.KEY=VALUE]... [--validation] [--size WxH]
 *                 [--time day|night] [--time-scale X] [--autotest N] [--script FILE]
 *
 * Owns the window, the swapchain, the per-frame acquire / record / submit /
 * present loop and the input; the library owns the simulation and the
 * rendering. Two frames in flight, as a game host: each frame records into
 * its slot's command buffer the sandbox's queued actions (terrain edits,
 * vent changes), the steps (lf_sim_record_frame), a point query under the
 * cursor (lf_sim_record_query) and the renderer, and nothing in the loop
 * submits but the frame itself. When the slot's fence has signalled, its
 * counters (lf_sim_poll_slot) and query (lf_sim_query_result) feed the HUD.
 * The calls that submit and wait (lf_sim_save / lf_sim_load, the grid reads
 * of F and a script's dump) first wait for both frames. --script replays
 * timed actions through the same functions as the mouse tools.
 * docs/VIEWER.md lists the controls and the script format.
 *
 * Vulkan entry points: the viewer's own calls go through volk (compiled in,
 * tools/meson.build), loaded here for the instance and device the library
 * created; the library calls through its own per-context table.
 */
#include <errno.h>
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
#define FIF 2            /* frames in flight: command buffers, fences, acquire semaphores, lavaflow's ring slots */
#define MAX_QUEUED 64    /* recorded actions (edits, vent changes) waiting for the next frame */
#define STEPS_PER_FRAME 64

static const char usage_text[] =
    "usage: lavaflow-view SCENE.ini [--set SECTION.KEY=VALUE]... [--validation] [--size WxH]\n"
    "                     [--time day|night] [--time-scale X] [--autotest N] [--script FILE]\n"
    "  --set SECTION.KEY=VAL  override one scene key, as for 'lavaflow run'\n"
    "  --validation           enable the Vulkan validation layers (also LAVAFLOW_VALIDATION=1)\n"
    "  --size WxH             initial window size in pixels (default 1280x720)\n"
    "  --samples 1|4          samples per pixel of the scene, as for 'lavaflow run' (default 4: 4x MSAA)\n"
    "  --time day|night       the light, as for 'lavaflow run' (default day)\n"
    "  --time-scale X         simulated seconds per real second at start (default 1)\n"
    "  --autotest N           scripted run of N frames (resizes, minimise, click, every key), then exit\n"
    "  --script FILE          replay timed sandbox actions (docs/VIEWER.md), 1/30 s x time scale a frame\n";

static const char controls_text[] =
    "controls: left-drag orbit | right/middle-drag pan | wheel zoom | left click: the tool\n"
    "          tools: V move vent (click) | W wall, T trench (left-drag a line) | N new vent (click)\n"
    "          Tab next vent | O vent on / off | [ ] wall height / trench depth x0.5 / x2\n"
    "          F5 save the state | F9 load it | Space pause | S or Right: one step (paused)\n"
    "          +/- time scale x2 / x0.5 | 1 auto  2 temperature  3 thickness  4 particles\n"
    "          F frame the lava / the terrain | G glow on / off | R reset camera | Esc or Q quit\n";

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
    VkCommandBuffer cmd[FIF];
    VkSemaphore acquired[FIF];
    VkSemaphore rendered[MAX_IMAGES]; /* per swapchain image: a present may still wait on it */
    VkFence fence[FIF];               /* created signalled */
    uint32_t slot;                    /* the slot the next frame records into */
    bool slot_pending[FIF];           /* submitted, not yet retired */
    bool query_sent[FIF];             /* the slot's frame recorded the cursor query */
    double query_at[FIF][2];

    /* the sandbox */
    int tool;                 /* TOOL_* */
    double edit_height_m;     /* wall height, trench depth */
    int vent_sel;             /* the vent the vent tool moves and O toggles */
    int mouse_x, mouse_y;
    bool mouse_in;
    bool cursor_valid;        /* cursor_q holds the query under the cursor */
    double cursor_xy[2];
    lf_query_result cursor_q;
    struct queued { int kind; lf_terrain_edit edit; int vent; lf_vent_state state; } queued[MAX_QUEUED];
    int n_queued, vents_queued; /* vents_queued: Q_ADD_VENT entries in the queue */
    bool save_pending, load_pending;
    char state_path[LF_PATH_MAX];
    int next_scene_edit;      /* the scene's [edit] sections, recorded at their at_s */
    double t_known;           /* simulated time of the last retired frame */
    uint32_t edits, vents_added, saves, loads;
    /* --script */
    const char *script_path;
    struct script_action *script;
    int n_script, next_script;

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
    lf_time_of_day time_of_day; /* --time: the light (lf_render_desc.time) */
    uint32_t samples;           /* --samples: lf_render_desc.samples, 0: the default (4x MSAA) */
    bool framing_lava;        /* the camera frames the lava (F, tool_camera_frame_lava), not the terrain */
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
        .commandBufferCount = FIF,
    };
    VKV(v, vkAllocateCommandBuffers(v->device, &ai, v->cmd));
    VkSemaphoreCreateInfo si = { .sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO };
    for (int i = 0; i < FIF; i++)
        VKV(v, vkCreateSemaphore(v->device, &si, NULL, &v->acquired[i]));
    for (int i = 0; i < MAX_IMAGES; i++)
        VKV(v, vkCreateSemaphore(v->device, &si, NULL, &v->rendered[i]));
    VkFenceCreateInfo fi = { .sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, .flags = VK_FENCE_CREATE_SIGNALED_BIT };
    for (int i = 0; i < FIF; i++)
        VKV(v, vkCreateFence(v->device, &fi, NULL, &v->fence[i]));
    bool empty;
    if (!create_swapchain(v, &empty))
        return false;
    v->need_recreate = empty;
    return true;
}

static bool init_sim(viewer *v)
{
    /* a ring slot per frame in flight; room for vents the N tool or a script adds */
    lf_sim_desc sd = { .scene = &v->scene, .terrain = &v->terrain, .profile = true, .frames_in_flight = FIF,
                       .max_vents = (uint32_t)(v->scene.n_vents + 4 < LF_MAX_VENTS ? v->scene.n_vents + 4 : LF_MAX_VENTS) };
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
        for (int i = 0; i < FIF; i++) {
            if (v->fence[i])
                vkDestroyFence(v->device, v->fence[i], NULL);
            if (v->acquired[i])
                vkDestroySemaphore(v->device, v->acquired[i], NULL);
        }
        for (int i = 0; i < MAX_IMAGES; i++)
            if (v->rendered[i])
                vkDestroySemaphore(v->device, v->rendered[i], NULL);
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

static void to_pixels(viewer *v, int x, int y, double *px, double *py);

enum { TOOL_VENT, TOOL_WALL, TOOL_TRENCH, TOOL_NEW_VENT };
static const char *const tool_names[] = { "move vent (V)", "wall (W)", "trench (T)", "new vent (N)" };

/* The queued actions (edits, vent changes: the mouse tools, the script, the
 * scene's [edit] sections), recorded before the frame's steps: they act from
 * its first step. No submit. */
enum { Q_EDIT, Q_VENT, Q_ADD_VENT };
static bool record_actions(viewer *v, VkCommandBuffer cmd)
{
    for (int k = 0; k < v->n_queued; k++) {
        struct queued *a = &v->queued[k];
        lf_result r = a->kind == Q_EDIT ? lf_sim_record_terrain_edit(v->sim, cmd, &a->edit)
                    : a->kind == Q_VENT ? lf_sim_record_vent(v->sim, cmd, a->vent, &a->state)
                                        : lf_sim_record_add_vent(v->sim, cmd, &a->state, &a->vent);
        if (r != LF_SUCCESS) {
            char msg[1100];
            tool_lib_error(&v->log, r, a->kind == Q_EDIT ? "terrain edit" : a->kind == Q_VENT ? "vent change" : "new vent",
                           msg, sizeof msg);
            fprintf(stderr, "lavaflow-view: %s\n", msg);
            continue;
        }
        tool_flush_pending(&v->log);
        if (a->kind == Q_EDIT)
            v->edits++;
        if (a->kind == Q_ADD_VENT) {
            v->vents_added++;
            v->vent_sel = a->vent;
            printf("vent %d added at (%.1f, %.1f) m\n", a->vent, a->state.x_m, a->state.y_m);
            fflush(stdout);
        }
    }
    v->n_queued = 0;
    v->vents_queued = 0;
    return true;
}

/* One frame into the slot's command buffer: the queued actions, the steps
 * (advance > 0), the query under the cursor, then the renderer into the
 * swapchain image. Everything is recorded: nothing here submits. */
static bool record_frame(viewer *v, uint32_t image, double advance)
{
    VkCommandBuffer cmd = v->cmd[v->slot];
    VkCommandBufferBeginInfo bi = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
        .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT,
    };
    VKV(v, vkResetCommandBuffer(cmd, 0));
    VKV(v, vkBeginCommandBuffer(cmd, &bi));
    record_actions(v, cmd);
    lf_result r;
    if (advance > 0) {
        lf_frame_desc fd = { .advance_s = advance, .max_steps = STEPS_PER_FRAME, .slot = v->slot };
        if ((r = lf_sim_record_frame(v->sim, cmd, &fd)) != LF_SUCCESS)
            return lib_fail(v, r, "simulation");
    }
    /* the point under the cursor, answered when this frame's fence signals */
    double px, py, wx, wy;
    v->query_sent[v->slot] = false;
    if (v->mouse_in) {
        to_pixels(v, v->mouse_x, v->mouse_y, &px, &py);
        if (lf_renderer_pick(v->renderer, &v->camera, v->sc.extent.width, v->sc.extent.height, px, py, &wx, &wy)) {
            double xy[2] = { wx, wy };
            if ((r = lf_sim_record_query(v->sim, cmd, xy, 1, v->slot)) != LF_SUCCESS)
                return lib_fail(v, r, "point query");
            v->query_sent[v->slot] = true;
            v->query_at[v->slot][0] = wx;
            v->query_at[v->slot][1] = wy;
        }
    }
    lf_render_target t = {
        .image = (uint64_t)(uintptr_t)v->sc.images[image],
        .view = (uint64_t)(uintptr_t)v->sc.views[image],
        .width = v->sc.extent.width,
        .height = v->sc.extent.height,
        .old_layout = VK_IMAGE_LAYOUT_UNDEFINED,
        .new_layout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
    };
    lf_render_desc rd = { .camera = v->camera, .view = v->view, .hud = v->hud, .no_glow = v->no_glow, .time = v->time_of_day,
                         .samples = v->samples };
    r = lf_renderer_record(v->renderer, cmd, &t, &rd); /* rebuilds the surface the steps left stale */
    if (r != LF_SUCCESS)
        return lib_fail(v, r, "lf_renderer_record");
    tool_flush_pending(&v->log);
    VKV(v, vkEndCommandBuffer(cmd));
    return true;
}

/* The frame in slot s is done: its counters and its cursor query. */
static bool retire(viewer *v, uint32_t s)
{
    VKV(v, vkWaitForFences(v->device, 1, &v->fence[s], VK_TRUE, UINT64_MAX));
    if (!v->slot_pending[s])
        return true;
    v->slot_pending[s] = false;
    lf_stats st;
    if (lf_sim_poll_slot(v->sim, s, &st) == LF_SUCCESS && st.steps >= v->stats.steps) {
        v->stats = st;
        v->t_known = st.t_s;
    }
    if (v->query_sent[s]) {
        uint32_t n = 0;
        if (lf_sim_query_result(v->sim, s, &v->cursor_q, 1, &n, NULL) == LF_SUCCESS && n == 1) {
            v->cursor_valid = true;
            v->cursor_xy[0] = v->query_at[s][0];
            v->cursor_xy[1] = v->query_at[s][1];
        }
    } else {
        v->cursor_valid = false;
    }
    return true;
}

/* Both frames done (oldest first): before the calls that submit and wait
 * (save, load, the grid reads of F and dump), which need none pending. */
static bool retire_all(viewer *v)
{
    for (uint32_t k = 0; k < FIF; k++)
        if (!retire(v, (v->slot + k) % FIF))
            return false;
    return true;
}

/* Acquire, record, submit, present. Returns false on a hard error only; an
 * out-of-date swapchain just sets need_recreate. The caller has retired the
 * slot. */
static bool draw_frame(viewer *v, double advance)
{
    uint32_t image = 0;
    VkSemaphore acquired = v->acquired[v->slot];
    VkResult r = vkAcquireNextImageKHR(v->device, v->sc.handle, UINT64_MAX, acquired, VK_NULL_HANDLE, &image);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
        v->need_recreate = true;
        return true; /* the semaphore was not signalled */
    }
    if (r == VK_SUBOPTIMAL_KHR)
        v->need_recreate = true; /* draw this one (the semaphore is signalled), then recreate */
    else if (r != VK_SUCCESS)
        return fail(v, "vkAcquireNextImageKHR: VkResult %d", (int)r);
    if (!record_frame(v, image, advance))
        return false;
    /* The renderer's first write to the image is a colour attachment write
     * (or, for a clear, a transfer): wait for the acquire before both. */
    VkPipelineStageFlags wait = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo si = {
        .sType = VK_STRUCTURE_TYPE_SUBMIT_INFO,
        .waitSemaphoreCount = 1,
        .pWaitSemaphores = &acquired,
        .pWaitDstStageMask = &wait,
        .commandBufferCount = 1,
        .pCommandBuffers = &v->cmd[v->slot],
        .signalSemaphoreCount = 1,
        .pSignalSemaphores = &v->rendered[image],
    };
    VKV(v, vkResetFences(v->device, 1, &v->fence[v->slot]));
    VKV(v, vkQueueSubmit(v->queue, 1, &si, v->fence[v->slot]));
    v->slot_pending[v->slot] = true;
    v->slot = (v->slot + 1) % FIF;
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
    /* v->stats: the counters of the last retired frame (lf_sim_poll_slot) */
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
    char cursor[160] = "cursor: off the terrain";
    if (v->cursor_valid) {
        const lf_query_result *q = &v->cursor_q;
        if (q->thickness_m > 0)
            snprintf(cursor, sizeof cursor, "cursor %.1f %.1f m: lava %.2f m  %.0f K  %.2f m/s", v->cursor_xy[0],
                     v->cursor_xy[1], q->thickness_m, isnan(q->temperature_k) ? 0.0 : q->temperature_k,
                     hypot(q->u_ms, q->v_ms));
        else
            snprintf(cursor, sizeof cursor, "cursor %.1f %.1f m: no lava  ground %.1f m", v->cursor_xy[0], v->cursor_xy[1],
                     q->terrain_m);
    }
    lf_vent_state vs;
    bool has_vent = lf_sim_vent_state(v->sim, v->vent_sel, &vs) == LF_SUCCESS;
    snprintf(v->hud, sizeof v->hud,
             "t %.1f s  particles %u  steps/s %.0f\n"
             "time x%g%s  view %s\n"
             "%s\n"
             "tool %s  height %g m  vent %d %s\n"
             "%s",
             v->stats.t_s, v->stats.particles, v->steps_per_s, v->time_scale, v->paused ? "  PAUSED" : "",
             (const char *[]){ "auto", "temperature", "thickness", "particles" }[v->view], cursor, tool_names[v->tool],
             v->edit_height_m, v->vent_sel, has_vent ? (vs.on ? "on" : "off") : "none", v->pass_text);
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

static bool queue_action(viewer *v, const struct queued *a)
{
    if (v->n_queued == MAX_QUEUED) {
        fprintf(stderr, "lavaflow-view: too many actions in one frame (at most %d): dropped\n", MAX_QUEUED);
        return false;
    }
    v->queued[v->n_queued++] = *a;
    return true;
}

/* Vent `vent` to (x, y) and on; vent == the vent count adds one there (the
 * first vent's radius, rate and temperature, else 3 m, 1 m3/s, 1400 K).
 * Recorded into the next frame. Returns false with a message in msg. */
static bool vent_to(viewer *v, int vent, double x, double y, char *msg, size_t len)
{
    lf_vent_state s;
    int n = 0;
    while (lf_sim_vent_state(v->sim, n, &s) == LF_SUCCESS)
        n++;
    n += v->vents_queued;
    if (vent < 0 || vent > n) {
        snprintf(msg, len, "no vent %d (the simulation has %d; %d adds one)", vent, n, n);
        return false;
    }
    if (!(x >= 0 && y >= 0 && x <= v->terrain.nx * v->terrain.cell_m && y <= v->terrain.ny * v->terrain.cell_m)) {
        snprintf(msg, len, "(%g, %g) m is outside the terrain", x, y);
        return false;
    }
    struct queued a = { .kind = vent == n ? Q_ADD_VENT : Q_VENT, .vent = vent };
    if (vent == n) {
        lf_vent_state first;
        bool has = lf_sim_vent_state(v->sim, 0, &first) == LF_SUCCESS;
        a.state = (lf_vent_state){ .on = true, .x_m = x, .y_m = y, .radius_m = has ? first.radius_m : 3.0,
                                   .rate_m3s = has && first.rate_m3s > 0 ? first.rate_m3s
                                             : v->scene.n_vents > 0 && v->scene.vents[0].rate_m3s > 0 ? v->scene.vents[0].rate_m3s : 1.0,
                                   .temperature_k = has ? first.temperature_k : 1400.0 };
        v->vents_queued++;
    } else if (vent >= n - v->vents_queued) {
        snprintf(msg, len, "vent %d is added in this frame: move it in a later one", vent);
        return false;
    } else {
        lf_sim_vent_state(v->sim, vent, &a.state);
        a.state.on = true;
        a.state.x_m = x;
        a.state.y_m = y;
    }
    return queue_action(v, &a);
}

static bool vent_switch(viewer *v, int vent, bool on, char *msg, size_t len)
{
    struct queued a = { .kind = Q_VENT, .vent = vent };
    if (lf_sim_vent_state(v->sim, vent, &a.state) != LF_SUCCESS) {
        snprintf(msg, len, "no vent %d", vent);
        return false;
    }
    a.state.on = on;
    return queue_action(v, &a);
}

/* A wall (raise) or trench (lower) along (x0, y0)-(x1, y1), width 0: two cells. */
static bool line_edit(viewer *v, bool wall, double x0, double y0, double x1, double y1, double height, double width)
{
    double c = v->terrain.cell_m;
    struct queued a = { .kind = Q_EDIT };
    a.edit = (lf_terrain_edit){ .shape = LF_EDIT_LINE, .op = wall ? LF_EDIT_RAISE : LF_EDIT_LOWER, .n_points = 2,
                                .points_m = { { x0, y0 }, { x1, y1 } }, .width_m = width > 0 ? width : 2 * c,
                                .height_m = height, .falloff_m = c };
    return queue_action(v, &a);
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
    if (v->tool == TOOL_WALL || v->tool == TOOL_TRENCH)
        return; /* they draw with a drag */
    char msg[256];
    int n = 0;
    lf_vent_state s;
    while (lf_sim_vent_state(v->sim, n, &s) == LF_SUCCESS)
        n++;
    if (v->tool == TOOL_VENT && n == 0) {
        printf("click at (%.1f, %.1f) m: the scene has no vent to move (N places one)\n", wx, wy);
        return;
    }
    int vent = v->tool == TOOL_NEW_VENT ? n + v->vents_queued : v->vent_sel;
    if (!vent_to(v, vent, wx, wy, msg, sizeof msg)) {
        fprintf(stderr, "lavaflow-view: cannot place the vent: %s\n", msg);
        return;
    }
    if (v->tool == TOOL_NEW_VENT)
        return; /* record_actions says where it went */
    v->vent_moved = true;
    v->vent_x = wx;
    v->vent_y = wy;
    if (vent < v->scene.n_vents && v->scene.vents[vent].name[0])
        printf("vent %d (%s) moved to (%.1f, %.1f) m\n", vent, v->scene.vents[vent].name, wx, wy);
    else
        printf("vent %d moved to (%.1f, %.1f) m\n", vent, wx, wy);
    fflush(stdout);
}

/* The left drag of the wall and trench tools, from press to release. */
static void drag_edit(viewer *v, int x0, int y0, int x1, int y1)
{
    double p[4], w[4];
    to_pixels(v, x0, y0, &p[0], &p[1]);
    to_pixels(v, x1, y1, &p[2], &p[3]);
    uint32_t ww = v->sc.extent.width, wh = v->sc.extent.height;
    if (!lf_renderer_pick(v->renderer, &v->camera, ww, wh, p[0], p[1], &w[0], &w[1]) ||
        !lf_renderer_pick(v->renderer, &v->camera, ww, wh, p[2], p[3], &w[2], &w[3])) {
        printf("%s: both ends must be on the terrain\n", v->tool == TOOL_WALL ? "wall" : "trench");
        return;
    }
    if (line_edit(v, v->tool == TOOL_WALL, w[0], w[1], w[2], w[3], v->edit_height_m, 0)) {
        printf("%s from (%.1f, %.1f) to (%.1f, %.1f) m, %g m\n", v->tool == TOOL_WALL ? "wall" : "trench", w[0], w[1], w[2], w[3],
               v->edit_height_m);
        fflush(stdout);
    }
}

/* F: from the whole terrain to the lava (tool_camera_frame_lava from the
 * home camera: across its long axis, filling about 60 % of the frame), and
 * back. */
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
    tool_flush_pending(&v->log);
    lf_camera c = v->home;
    tool_camera_frame_lava(&v->scene, hm, thick, box, (double)v->width / (v->height > 0 ? v->height : 1), &c);
    free(thick);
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
    case SDLK_v: v->tool = TOOL_VENT; break;
    case SDLK_w: v->tool = TOOL_WALL; break;
    case SDLK_t: v->tool = TOOL_TRENCH; break;
    case SDLK_n: v->tool = TOOL_NEW_VENT; break;
    case SDLK_TAB: {
        lf_vent_state st;
        int n = 0;
        while (lf_sim_vent_state(v->sim, n, &st) == LF_SUCCESS)
            n++;
        v->vent_sel = n > 0 ? (v->vent_sel + 1) % n : 0;
        break;
    }
    case SDLK_o: {
        lf_vent_state st;
        char msg[128];
        if (lf_sim_vent_state(v->sim, v->vent_sel, &st) != LF_SUCCESS)
            break;
        if (vent_switch(v, v->vent_sel, !st.on, msg, sizeof msg)) {
            printf("vent %d %s\n", v->vent_sel, st.on ? "off" : "on");
            fflush(stdout);
        }
        break;
    }
    case SDLK_LEFTBRACKET: if (v->edit_height_m > 0.25) v->edit_height_m *= 0.5; break;
    case SDLK_RIGHTBRACKET: if (v->edit_height_m < 1000) v->edit_height_m *= 2; break;
    case SDLK_F5: v->save_pending = true; break;
    case SDLK_F9: v->load_pending = true; break;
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
        if (v->tool == TOOL_WALL || v->tool == TOOL_TRENCH)
            return; /* the drag draws the line (on release), the camera stays */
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
            if (v->drag_button == SDL_BUTTON_LEFT && v->dragged && (v->tool == TOOL_WALL || v->tool == TOOL_TRENCH))
                drag_edit(v, v->press_x, v->press_y, e->button.x, e->button.y);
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
    case SDL_MOUSEMOTION:
        v->mouse_x = e->motion.x;
        v->mouse_y = e->motion.y;
        v->mouse_in = true;
        on_motion(v, &e->motion);
        break;
    case SDL_MOUSEWHEEL:
        v->camera.distance_m = fmin(1e7, fmax(1.0, v->camera.distance_m * pow(0.88, e->wheel.y)));
        break;
    case SDL_WINDOWEVENT:
        /* Some servers (Xvfb) resize without making the swapchain out of
         * date: recreate on the event itself. */
        if (e->window.event == SDL_WINDOWEVENT_SIZE_CHANGED || e->window.event == SDL_WINDOWEVENT_RESTORED ||
            e->window.event == SDL_WINDOWEVENT_SHOWN)
            v->need_recreate = true;
        if (e->window.event == SDL_WINDOWEVENT_LEAVE)
            v->mouse_in = false;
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

/* ---------------------------------------------------------------- save, load, dump */

/* lf_sim_save / lf_sim_load submit and wait: no frame may be pending. */
static bool save_state(viewer *v, const char *path, char *msg, size_t len)
{
    if (!retire_all(v))
        return false;
    lf_result r = lf_sim_save(v->sim, path);
    if (r != LF_SUCCESS) {
        tool_lib_error(&v->log, r, path, msg, len);
        return false;
    }
    tool_flush_pending(&v->log);
    v->saves++;
    printf("saved the state at t = %.2f s to %s\n", v->stats.t_s, path);
    fflush(stdout);
    return true;
}

static bool load_state(viewer *v, const char *path, char *msg, size_t len)
{
    if (!retire_all(v))
        return false;
    lf_result r = lf_sim_load(v->sim, path);
    if (r != LF_SUCCESS) {
        tool_lib_error(&v->log, r, path, msg, len);
        return false;
    }
    tool_flush_pending(&v->log);
    lf_sim_poll(v->sim, &v->stats); /* none pending */
    v->t_known = v->stats.t_s;
    v->rate_steps0 = v->stats.steps;
    v->cursor_valid = false;
    /* the scene's edits up to the loaded time are in its terrain */
    v->next_scene_edit = 0;
    while (v->next_scene_edit < v->scene.n_edits && v->scene.edits[v->next_scene_edit].at_s <= v->t_known)
        v->next_scene_edit++;
    v->loads++;
    printf("loaded the state at t = %.2f s from %s\n", v->stats.t_s, path);
    fflush(stdout);
    return true;
}

/* The lava thickness grid as an ESRI ASCII grid (docs/FORMATS.md), north row
 * first, terrain-local coordinates (the corner at 0, 0). Blocking. */
static bool dump_thickness(viewer *v, const char *path, char *msg, size_t len)
{
    if (!retire_all(v))
        return false;
    const lf_heightmap *hm = &v->terrain;
    float *h = malloc(sizeof(float) * (size_t)hm->nx * hm->ny);
    lf_result r = h ? lf_sim_read_field(v->sim, LF_FIELD_THICKNESS, h) : LF_ERROR_OUT_OF_MEMORY;
    if (r != LF_SUCCESS) {
        free(h);
        tool_lib_error(&v->log, r, "reading the thickness", msg, len);
        return false;
    }
    FILE *f = fopen(path, "w");
    if (!f) {
        free(h);
        snprintf(msg, len, "%s: cannot write: %s", path, strerror(errno));
        return false;
    }
    fprintf(f, "ncols %d\nnrows %d\nxllcorner 0\nyllcorner 0\ncellsize %.17g\nNODATA_value -9999\n", hm->nx, hm->ny, hm->cell_m);
    for (int j = hm->ny - 1; j >= 0; j--)
        for (int i = 0; i < hm->nx; i++)
            fprintf(f, "%.9g%c", h[(size_t)j * hm->nx + i], i + 1 < hm->nx ? ' ' : '\n');
    free(h);
    if (fclose(f) != 0) {
        snprintf(msg, len, "%s: cannot write: %s", path, strerror(errno));
        return false;
    }
    printf("wrote the thickness at t = %.2f s to %s\n", v->stats.t_s, path);
    fflush(stdout);
    return true;
}

/* ---------------------------------------------------------------- --script */

enum { S_WALL, S_TRENCH, S_VENT, S_VENT_OFF, S_VENT_ON, S_SAVE, S_LOAD, S_DUMP, S_QUIT };
static const char *const script_words[] = { "wall", "trench", "vent", "vent_off", "vent_on", "save", "load", "dump", "quit" };
static const int script_nums[] = { 5, 5, 3, 1, 1, 0, 0, 0, 0 };  /* numbers after the word (wall, trench: + optional width) */

typedef struct script_action {
    double t_s;
    int kind, line;
    double a[6];
    int n;             /* numbers given */
    char file[LF_PATH_MAX];
} script_action;

static void free_script(viewer *v)
{
    free(v->script);
    v->script = NULL;
    v->n_script = 0;
}

/* Reads the whole script before the window opens: a bad line is one error
 * "FILE:LINE: ..." (err) and exit 1. Format in docs/VIEWER.md. */
static bool load_script(viewer *v, char *err, size_t len)
{
    FILE *f = fopen(v->script_path, "r");
    if (!f) {
        snprintf(err, len, "%s: cannot open: %s", v->script_path, strerror(errno));
        return false;
    }
    char buf[LF_PATH_MAX + 256];
    int line = 0, cap = 0;
    double last_t = 0;
    double W = v->terrain.nx * v->terrain.cell_m, H = v->terrain.ny * v->terrain.cell_m;
    bool ok = true;
    while (ok && fgets(buf, sizeof buf, f)) {
        line++;
        size_t l = strlen(buf);
        if (l == sizeof buf - 1 && buf[l - 1] != '\n') {
            snprintf(err, len, "%s:%d: line too long", v->script_path, line);
            ok = false;
            break;
        }
        char *hash = strchr(buf, '#');
        if (hash)
            *hash = '\0';
        char *tok[10];
        int nt = 0;
        for (char *p = strtok(buf, " \t\r\n"); p; p = strtok(NULL, " \t\r\n"))
            if (nt < 10)
                tok[nt++] = p;
            else
                nt = 11;
        if (nt == 0)
            continue;
        script_action a = { .line = line };
        char *end;
        a.t_s = strtod(tok[0], &end);
        int kind = -1;
        for (int k = 0; nt >= 2 && k < (int)(sizeof script_words / sizeof *script_words); k++)
            if (!strcmp(tok[1], script_words[k]))
                kind = k;
        const char *bad = NULL;
        char why[160] = "";
        if (*end || end == tok[0] || !(a.t_s >= 0 && a.t_s < 1e12))
            bad = "expected a simulated time in seconds (>= 0) first";
        else if (a.t_s < last_t)
            bad = "times must not decrease";
        else if (nt < 2)
            bad = "expected an action after the time";
        else if (kind < 0)
            snprintf(why, sizeof why, "unknown action '%s' (wall, trench, vent, vent_off, vent_on, save, load, dump, quit)", tok[1]);
        if (!bad && !why[0]) {
            a.kind = kind;
            int want = script_nums[kind], given = nt - 2;
            bool file = kind == S_SAVE || kind == S_LOAD || kind == S_DUMP;
            int maxn = kind == S_WALL || kind == S_TRENCH ? want + 1 : want;
            if (file && given != 1)
                snprintf(why, sizeof why, "%s needs one FILE", tok[1]);
            else if (!file && (given < want || given > maxn))
                snprintf(why, sizeof why, "%s needs %s", tok[1],
                         kind == S_WALL     ? "x0 y0 x1 y1 height [width] (m)"
                         : kind == S_TRENCH ? "x0 y0 x1 y1 depth [width] (m)"
                         : kind == S_VENT   ? "N x y (m)"
                         : kind == S_QUIT   ? "nothing more"
                                            : "a vent number N");
            else if (file && snprintf(a.file, sizeof a.file, "%s", tok[2]) >= (int)sizeof a.file)
                snprintf(why, sizeof why, "file name too long");
            for (int k = 0; !file && !why[0] && k < given; k++) {
                a.a[k] = strtod(tok[2 + k], &end);
                if (*end || end == tok[2 + k] || !isfinite(a.a[k]))
                    snprintf(why, sizeof why, "%s: not a number: '%s'", tok[1], tok[2 + k]);
            }
            a.n = file ? 0 : given;
            if (!why[0] && (kind == S_VENT || kind == S_VENT_OFF || kind == S_VENT_ON) &&
                (a.a[0] != floor(a.a[0]) || a.a[0] < 0 || a.a[0] >= LF_MAX_VENTS))
                snprintf(why, sizeof why, "%s: vent number must be an integer in 0..%d", tok[1], LF_MAX_VENTS - 1);
            if (!why[0] && (kind == S_WALL || kind == S_TRENCH)) {
                if (!(a.a[0] >= 0 && a.a[0] <= W && a.a[2] >= 0 && a.a[2] <= W && a.a[1] >= 0 && a.a[1] <= H && a.a[3] >= 0 &&
                      a.a[3] <= H))
                    snprintf(why, sizeof why, "%s: the ends must be inside the %g x %g m terrain", tok[1], W, H);
                else if (!(a.a[4] > 0))
                    snprintf(why, sizeof why, "%s: the %s must be > 0 m", tok[1], kind == S_WALL ? "height" : "depth");
                else if (given == 6 && !(a.a[5] > 0))
                    snprintf(why, sizeof why, "%s: the width must be > 0 m", tok[1]);
            }
            if (!why[0] && kind == S_VENT && !(a.a[1] >= 0 && a.a[1] <= W && a.a[2] >= 0 && a.a[2] <= H))
                snprintf(why, sizeof why, "vent: (%g, %g) m is outside the %g x %g m terrain", a.a[1], a.a[2], W, H);
        }
        if (bad || why[0]) {
            snprintf(err, len, "%s:%d: %s", v->script_path, line, bad ? bad : why);
            ok = false;
            break;
        }
        if (v->n_script == cap) {
            cap = cap ? 2 * cap : 16;
            script_action *n = realloc(v->script, (size_t)cap * sizeof *n);
            if (!n) {
                snprintf(err, len, "%s: out of memory", v->script_path);
                ok = false;
                break;
            }
            v->script = n;
        }
        v->script[v->n_script++] = a;
        last_t = a.t_s;
    }
    if (ok && ferror(f)) {
        snprintf(err, len, "%s: read error", v->script_path);
        ok = false;
    }
    fclose(f);
    return ok;
}

/* The script's actions due by the simulated time of the last retired frame.
 * A failure is the run's error, "FILE:LINE: ...". */
static bool run_script(viewer *v)
{
    while (v->next_script < v->n_script && v->script[v->next_script].t_s <= v->t_known) {
        const script_action *a = &v->script[v->next_script++];
        char msg[1100] = "";
        bool ok = true;
        switch (a->kind) {
        case S_WALL:
        case S_TRENCH:
            ok = line_edit(v, a->kind == S_WALL, a->a[0], a->a[1], a->a[2], a->a[3], a->a[4], a->n > 5 ? a->a[5] : 0);
            if (!ok)
                snprintf(msg, sizeof msg, "too many actions at once");
            else
                printf("script: t = %.2f s: %s from (%g, %g) to (%g, %g) m, %g m\n", v->t_known, script_words[a->kind],
                       a->a[0], a->a[1], a->a[2], a->a[3], a->a[4]);
            break;
        case S_VENT:
            ok = vent_to(v, (int)a->a[0], a->a[1], a->a[2], msg, sizeof msg);
            if (ok)
                printf("script: t = %.2f s: vent %d to (%g, %g) m\n", v->t_known, (int)a->a[0], a->a[1], a->a[2]);
            break;
        case S_VENT_OFF:
        case S_VENT_ON:
            ok = vent_switch(v, (int)a->a[0], a->kind == S_VENT_ON, msg, sizeof msg);
            if (ok)
                printf("script: t = %.2f s: vent %d %s\n", v->t_known, (int)a->a[0], a->kind == S_VENT_ON ? "on" : "off");
            break;
        case S_SAVE: ok = save_state(v, a->file, msg, sizeof msg); break;
        case S_LOAD: ok = load_state(v, a->file, msg, sizeof msg); break;
        case S_DUMP: ok = dump_thickness(v, a->file, msg, sizeof msg); break;
        case S_QUIT: v->quit = true; break;
        }
        fflush(stdout);
        if (v->failed)
            return false;
        if (!ok)
            return fail(v, "%s:%d: %s", v->script_path, a->line, msg);
        if (v->quit)
            break;
    }
    return true;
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
    lf_sim_poll(v->sim, &v->stats); /* nothing in flight yet; then each retired frame's slot */
    v->t_known = v->stats.t_s;
    update_hud(v);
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
        /* Two frames in flight: the one that last used this slot must be
         * done before we record into it again. */
        if (!retire(v, v->slot))
            return false;
        if (v->click_pending) {
            click(v, v->click_x, v->click_y);
            v->click_pending = false;
        }
        if (v->frame_pending) { /* F reads the thickness back: nothing may be pending */
            if (!retire_all(v))
                return false;
            toggle_framing(v);
            v->frame_pending = false;
        }
        if (v->save_pending || v->load_pending) {
            char msg[1100];
            bool save = v->save_pending;
            v->save_pending = v->load_pending = false;
            if (!(save ? save_state(v, v->state_path, msg, sizeof msg) : load_state(v, v->state_path, msg, sizeof msg))) {
                if (v->failed)
                    return false;
                fprintf(stderr, "lavaflow-view: cannot %s the state: %s\n", save ? "save" : "load", msg);
            }
        }
        /* the scene's [edit] sections at their at_s: recorded frames apply none */
        while (v->next_scene_edit < v->scene.n_edits && v->scene.edits[v->next_scene_edit].at_s <= v->t_known) {
            const lf_scene_edit *e = &v->scene.edits[v->next_scene_edit++];
            struct queued a = { .kind = Q_EDIT, .edit = e->edit };
            if (queue_action(v, &a))
                printf("edit %s at t = %.2f s (at_s = %g)\n", e->name, v->t_known, e->at_s);
        }
        if (v->script && !run_script(v))
            return false;
        if (v->quit)
            break;
        double t = tool_now_s();
        double dt = fmin(fmax(t - last, 0.0), 0.1); /* a slow frame does not snowball */
        last = t;
        if (v->script)
            dt = step_dt; /* a script replays the same on any machine: 1/30 s a frame */
        double advance = v->paused ? (v->step_pending ? step_dt * v->time_scale : 0.0) : dt * v->time_scale;
        v->step_pending = false;
        update_hud(v);
        if (!draw_frame(v, advance))
            return false;
    }
    return retire_all(v);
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
        } else if (!strcmp(a, "--samples")) {
            if (!has_next || (strcmp(argv[i + 1], "1") && strcmp(argv[i + 1], "4")))
                return usage_error("%s needs 1 or 4", a);
            v->samples = (uint32_t)atoi(argv[i + 1]);
            i++;
        } else if (!strcmp(a, "--time")) {
            if (!tool_parse_time(has_next ? argv[i + 1] : NULL, &v->time_of_day))
                return usage_error("%s needs day or night", a);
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
        } else if (!strcmp(a, "--script")) {
            if (!has_next)
                return usage_error("%s needs a FILE", a);
            v->script_path = argv[++i];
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
    if (v->script_path && v->autotest)
        return usage_error("%s", "--script and --autotest do not combine");
    v->edit_height_m = 3;
    {
        /* F5 / F9: SCENE.lfstate (the scene's name) in the current directory */
        const char *base = strrchr(v->scene_path, '/');
        base = base ? base + 1 : v->scene_path;
        size_t n = strlen(base);
        if (n > 4 && !strcmp(base + n - 4, ".ini"))
            n -= 4;
        if (n > sizeof v->state_path - 16)
            n = sizeof v->state_path - 16;
        snprintf(v->state_path, sizeof v->state_path, "%.*s.lfstate", (int)n, base);
    }

    /* The scene first: bad input is reported without needing a display. */
    if (tool_load_scene(v->scene_path, v->sets, v->n_sets, &v->scene, &v->terrain, v->err, sizeof v->err)) {
        fprintf(stderr, "lavaflow-view: %s\n", v->err);
        lf_heightmap_free(&v->terrain);
        return 1;
    }
    if (v->script_path && !load_script(v, v->err, sizeof v->err)) {
        fprintf(stderr, "lavaflow-view: %s\n", v->err);
        lf_heightmap_free(&v->terrain);
        free_script(v);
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
    if (ok && v->script) {
        printf("script: %d of %d actions, %u edits, %u vents added, %u saves, %u loads, t = %.2f s, %llu frames drawn, "
               "%u validation messages\n", v->next_script, v->n_script, v->edits, v->vents_added, v->saves, v->loads,
               v->stats.t_s, (unsigned long long)frames, vmsgs);
        fflush(stdout);
    }
    bool scripted = v->script != NULL;
    free_script(v);
    if (!ok) {
        fprintf(stderr, "lavaflow-view: %s\n", v->err[0] ? v->err : "failed");
        return 1;
    }
    if (scripted && vmsgs) {
        fprintf(stderr, "lavaflow-view: script: %u validation messages\n", vmsgs);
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
