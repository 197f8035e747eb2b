/* The Vulkan context: created headless (own instance and device, device
 * chosen by lf_context_desc.device) or imported from a host engine's VkDevice. */
#include <ctype.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vk/vk.h"

const char *lf_vk_result_string(VkResult r)
{
    switch (r) {
#define LF_VKR(name) \
    case name:       \
        return #name;
        LF_VKR(VK_SUCCESS)
        LF_VKR(VK_NOT_READY)
        LF_VKR(VK_TIMEOUT)
        LF_VKR(VK_EVENT_SET)
        LF_VKR(VK_EVENT_RESET)
        LF_VKR(VK_INCOMPLETE)
        LF_VKR(VK_ERROR_OUT_OF_HOST_MEMORY)
        LF_VKR(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        LF_VKR(VK_ERROR_INITIALIZATION_FAILED)
        LF_VKR(VK_ERROR_DEVICE_LOST)
        LF_VKR(VK_ERROR_MEMORY_MAP_FAILED)
        LF_VKR(VK_ERROR_LAYER_NOT_PRESENT)
        LF_VKR(VK_ERROR_EXTENSION_NOT_PRESENT)
        LF_VKR(VK_ERROR_FEATURE_NOT_PRESENT)
        LF_VKR(VK_ERROR_INCOMPATIBLE_DRIVER)
        LF_VKR(VK_ERROR_TOO_MANY_OBJECTS)
        LF_VKR(VK_ERROR_FORMAT_NOT_SUPPORTED)
        LF_VKR(VK_ERROR_FRAGMENTED_POOL)
        LF_VKR(VK_ERROR_UNKNOWN)
        LF_VKR(VK_ERROR_OUT_OF_POOL_MEMORY)
        LF_VKR(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        LF_VKR(VK_ERROR_FRAGMENTATION)
        LF_VKR(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        LF_VKR(VK_ERROR_SURFACE_LOST_KHR)
        LF_VKR(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
        LF_VKR(VK_SUBOPTIMAL_KHR)
        LF_VKR(VK_ERROR_OUT_OF_DATE_KHR)
        LF_VKR(VK_ERROR_VALIDATION_FAILED_EXT)
#undef LF_VKR
    default:
        break;
    }
    static _Thread_local char buf[32];
    snprintf(buf, sizeof buf, "VkResult %d", (int)r);
    return buf;
}

static VKAPI_ATTR VkBool32 VKAPI_CALL debug_cb(VkDebugUtilsMessageSeverityFlagBitsEXT sev,
                                               VkDebugUtilsMessageTypeFlagsEXT type,
                                               const VkDebugUtilsMessengerCallbackDataEXT *data,
                                               void *user)
{
    lf_context *ctx = user;
    if (sev & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)) {
        ctx->validation_messages++;
        lf_log(&ctx->log, LF_LOG_ERROR, "validation: %s", data->pMessage);
    }
    return VK_FALSE;
}

static bool has_layer(lf_context *ctx, const char *name)
{
    uint32_t n = 0;
    ctx->vk.vkEnumerateInstanceLayerProperties(&n, NULL);
    VkLayerProperties *p = calloc(n ? n : 1, sizeof *p);
    bool found = false;
    if (p && ctx->vk.vkEnumerateInstanceLayerProperties(&n, p) >= 0)
        for (uint32_t i = 0; i < n; i++)
            found |= strcmp(p[i].layerName, name) == 0;
    free(p);
    return found;
}

static bool contains_ci(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (; *hay; hay++) {
        size_t k = 0;
        while (k < n && hay[k] && tolower((unsigned char)hay[k]) == tolower((unsigned char)needle[k]))
            k++;
        if (k == n)
            return true;
    }
    return n == 0;
}

static int compute_family(lf_context *ctx, VkPhysicalDevice pd)
{
    uint32_t n = 0;
    ctx->vk.vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, NULL);
    VkQueueFamilyProperties q[16];
    if (n > 16)
        n = 16;
    ctx->vk.vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, q);
    int best = -1;
    for (uint32_t i = 0; i < n; i++) {
        if (!(q[i].queueFlags & VK_QUEUE_COMPUTE_BIT))
            continue;
        /* prefer a graphics+compute family so the renderer can share it */
        if (best < 0 || (q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT))
            best = (int)i;
        if (q[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)
            break;
    }
    return best;
}

static int type_rank(VkPhysicalDeviceType t)
{
    switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
    }
}

static lf_result pick_device(lf_context *ctx, const char *want)
{
    uint32_t n = 0;
    if (ctx->vk.vkEnumeratePhysicalDevices(ctx->instance, &n, NULL) != VK_SUCCESS || n == 0) {
        lf_log(&ctx->log, LF_LOG_ERROR, "no Vulkan device found (is mesa-vulkan-drivers installed?)");
        return LF_ERROR_NO_DEVICE;
    }
    VkPhysicalDevice pds[16];
    if (n > 16)
        n = 16;
    ctx->vk.vkEnumeratePhysicalDevices(ctx->instance, &n, pds);
    int chosen = -1, best_rank = -1;
    char *end = NULL;
    long idx = want && *want ? strtol(want, &end, 10) : -1;
    bool by_index = want && *want && end && *end == '\0';
    for (uint32_t i = 0; i < n; i++) {
        VkPhysicalDeviceProperties p;
        ctx->vk.vkGetPhysicalDeviceProperties(pds[i], &p);
        if (compute_family(ctx, pds[i]) < 0 || p.apiVersion < VK_API_VERSION_1_1)
            continue;
        if (want && *want) {
            if ((by_index && idx == (long)i) || (!by_index && contains_ci(p.deviceName, want))) {
                chosen = (int)i;
                break;
            }
            continue;
        }
        if (type_rank(p.deviceType) > best_rank) {
            best_rank = type_rank(p.deviceType);
            chosen = (int)i;
        }
    }
    if (chosen < 0) {
        lf_log(&ctx->log, LF_LOG_ERROR, want && *want ? "device '%s' matches no Vulkan 1.1 compute device"
                                                       : "no Vulkan 1.1 device with a compute queue%s", want ? want : "");
        return LF_ERROR_NO_DEVICE;
    }
    ctx->phys = pds[chosen];
    ctx->queue_family = (uint32_t)compute_family(ctx, ctx->phys);
    return LF_SUCCESS;
}

/* Opens this context's own handle on the Vulkan loader. */
static bool open_loader(lf_context *ctx)
{
    ctx->loader = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!ctx->loader)
        ctx->loader = dlopen("libvulkan.so", RTLD_NOW | RTLD_LOCAL);
    if (!ctx->loader)
        return false;
    ctx->vk.vkGetInstanceProcAddr = (PFN_vkGetInstanceProcAddr)dlsym(ctx->loader, "vkGetInstanceProcAddr");
    if (!ctx->vk.vkGetInstanceProcAddr)
        return false;
#define LF_VK_LOAD(name) ctx->vk.name = (PFN_##name)ctx->vk.vkGetInstanceProcAddr(NULL, #name);
    LF_VK_LOADER_FNS(LF_VK_LOAD)
#undef LF_VK_LOAD
    return ctx->vk.vkCreateInstance != NULL;
}

static void load_instance(lf_context *ctx)
{
#define LF_VK_LOAD(name) ctx->vk.name = (PFN_##name)ctx->vk.vkGetInstanceProcAddr(ctx->instance, #name);
    LF_VK_INSTANCE_FNS(LF_VK_LOAD)
#undef LF_VK_LOAD
}

/* Device-level entry points come from vkGetDeviceProcAddr, so they dispatch
 * straight to this device's driver (and layers), whatever else the process loads. */
static void load_device(lf_context *ctx)
{
#define LF_VK_LOAD(name) ctx->vk.name = (PFN_##name)ctx->vk.vkGetDeviceProcAddr(ctx->device, #name);
    LF_VK_DEVICE_FNS(LF_VK_LOAD)
#undef LF_VK_LOAD
}

static lf_result finish_setup(lf_context *ctx)
{
    lf_result res = LF_SUCCESS;
    ctx->vk.vkGetPhysicalDeviceProperties(ctx->phys, &ctx->props);
    ctx->vk.vkGetPhysicalDeviceMemoryProperties(ctx->phys, &ctx->mem);
    uint32_t n = 0;
    ctx->vk.vkGetPhysicalDeviceQueueFamilyProperties(ctx->phys, &n, NULL);
    VkQueueFamilyProperties q[16];
    if (n > 16)
        n = 16;
    ctx->vk.vkGetPhysicalDeviceQueueFamilyProperties(ctx->phys, &n, q);
    ctx->timestamps = ctx->queue_family < n && q[ctx->queue_family].timestampValidBits > 0;
    VkCommandPoolCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO,
        .flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT,
        .queueFamilyIndex = ctx->queue_family,
    };
    /* the command pool, like an own instance and device, with the driver's
     * allocator (lf_context_desc.allocator: lavapipe frees command memory of
     * the callbacks it was given with free()) */
    VK_CHECK(ctx, ctx->vk.vkCreateCommandPool(ctx->device, &pci, NULL, &ctx->pool));
    if (!ctx->pipeline_cache) {
        VkPipelineCacheCreateInfo cci = { .sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO,
                                          .initialDataSize = ctx->cache_seed_size, .pInitialData = ctx->cache_seed };
        VK_CHECK(ctx, ctx->vk.vkCreatePipelineCache(ctx->device, &cci, ctx->alloc, &ctx->pipeline_cache));
        ctx->own_cache = true;
    }
    lf_log(&ctx->log, LF_LOG_INFO, "device: %s", ctx->props.deviceName);
fail:
    return res;
}

lf_result lf_context_create(const lf_context_desc *desc, lf_context **out)
{
    if (out)
        *out = NULL; /* on every failure, so that lf_context_destroy(out) is safe */
    if (!desc || !out)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result res = LF_SUCCESS;
    lf_context *ctx = calloc(1, sizeof *ctx);
    if (!ctx)
        return LF_ERROR_OUT_OF_MEMORY;
    ctx->log = (lf_logger){ desc->log, desc->log_user, desc->log_level };
    if (desc->allocator) {
        ctx->alloc_copy = *(const VkAllocationCallbacks *)desc->allocator;
        ctx->alloc = &ctx->alloc_copy;
    }
    ctx->pipeline_cache = (VkPipelineCache)desc->pipeline_cache;
    /* a cache's data is only a seed: a driver ignores data it did not write */
    ctx->cache_seed = desc->pipeline_cache_data;
    ctx->cache_seed_size = desc->pipeline_cache_data ? desc->pipeline_cache_size : 0;

    if (desc->import) {
        const lf_vulkan_import *im = desc->import;
        if (!im->instance || !im->physical_device || !im->device || !im->get_instance_proc_addr) {
            lf_log(&ctx->log, LF_LOG_ERROR, "lf_vulkan_import: instance, physical_device, device and get_instance_proc_addr are required");
            free(ctx);
            return LF_ERROR_INVALID_ARGUMENT;
        }
        ctx->vk.vkGetInstanceProcAddr = (PFN_vkGetInstanceProcAddr)im->get_instance_proc_addr;
        ctx->instance = (VkInstance)im->instance;
        ctx->phys = (VkPhysicalDevice)im->physical_device;
        ctx->device = (VkDevice)im->device;
        ctx->queue_family = im->queue_family;
        load_instance(ctx);
        load_device(ctx);
        ctx->vk.vkGetDeviceQueue(ctx->device, im->queue_family, im->queue_index, &ctx->queue);
        ctx->queue_index = im->queue_index;
        ctx->rendering = im->dynamic_rendering;
        res = finish_setup(ctx);
        if (res != LF_SUCCESS)
            goto fail;
        *out = ctx;
        return LF_SUCCESS;
    }

    ctx->own = true;
    if (!open_loader(ctx)) {
        lf_log(&ctx->log, LF_LOG_ERROR, "cannot load the Vulkan loader (libvulkan.so.1)");
        lf_context_destroy(&ctx);
        return LF_ERROR_NO_DEVICE;
    }
    bool validation = desc->validation;
    const char *layer = "VK_LAYER_KHRONOS_validation";
    if (validation && !has_layer(ctx, layer)) {
        lf_log(&ctx->log, LF_LOG_ERROR, "validation requested but %s is not installed (vulkan-validationlayers)", layer);
        lf_context_destroy(&ctx);
        return LF_ERROR_NO_DEVICE;
    }
    const char *exts[17];
    uint32_t n_exts = 0;
    if (desc->n_instance_extensions > 16) {
        lf_log(&ctx->log, LF_LOG_ERROR, "lf_context_desc: at most 16 instance_extensions");
        lf_context_destroy(&ctx);
        return LF_ERROR_INVALID_ARGUMENT;
    }
    for (uint32_t i = 0; i < desc->n_instance_extensions; i++)
        exts[n_exts++] = desc->instance_extensions[i];
    if (validation)
        exts[n_exts++] = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    uint32_t loader_version = VK_API_VERSION_1_1;
    if (ctx->vk.vkEnumerateInstanceVersion)
        ctx->vk.vkEnumerateInstanceVersion(&loader_version);
    VkApplicationInfo app = {
        .sType = VK_STRUCTURE_TYPE_APPLICATION_INFO,
        .pApplicationName = "lavaflow",
        .pEngineName = "lavaflow",
        .apiVersion = loader_version >= VK_API_VERSION_1_3 ? VK_API_VERSION_1_3 : VK_API_VERSION_1_1,
    };
    VkInstanceCreateInfo ici = {
        .sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO,
        .pApplicationInfo = &app,
        .enabledLayerCount = validation ? 1 : 0,
        .ppEnabledLayerNames = &layer,
        .enabledExtensionCount = n_exts,
        .ppEnabledExtensionNames = exts,
    };
    VK_CHECK(ctx, ctx->vk.vkCreateInstance(&ici, NULL, &ctx->instance));
    load_instance(ctx);
    if (validation) {
        VkDebugUtilsMessengerCreateInfoEXT mci = {
            .sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT,
            .messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT,
            .messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT,
            .pfnUserCallback = debug_cb,
            .pUserData = ctx,
        };
        VK_CHECK(ctx, ctx->vk.vkCreateDebugUtilsMessengerEXT(ctx->instance, &mci, ctx->alloc, &ctx->messenger));
    }
    res = pick_device(ctx, desc->device);
    if (res != LF_SUCCESS)
        goto fail;
    float prio = 1.0f;
    VkDeviceQueueCreateInfo qci = {
        .sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO,
        .queueFamilyIndex = ctx->queue_family,
        .queueCount = 1,
        .pQueuePriorities = &prio,
    };
    /* Dynamic rendering (core in 1.3) for the built-in renderer; compute
     * alone needs nothing beyond 1.1. */
    VkPhysicalDeviceProperties pp;
    ctx->vk.vkGetPhysicalDeviceProperties(ctx->phys, &pp);
    VkPhysicalDeviceVulkan13Features f13 = { .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES };
    VkPhysicalDeviceFeatures2 f2 = { .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, .pNext = &f13 };
    if (pp.apiVersion >= VK_API_VERSION_1_3 && app.apiVersion >= VK_API_VERSION_1_3)
        ctx->vk.vkGetPhysicalDeviceFeatures2(ctx->phys, &f2);
    VkPhysicalDeviceVulkan13Features want13 = { .sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES,
                                                .dynamicRendering = f13.dynamicRendering };
    ctx->rendering = f13.dynamicRendering == VK_TRUE;
    const char *dev_exts[] = { VK_KHR_SWAPCHAIN_EXTENSION_NAME };
    VkDeviceCreateInfo dci = {
        .sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO,
        .pNext = ctx->rendering ? &want13 : NULL,
        .queueCreateInfoCount = 1,
        .pQueueCreateInfos = &qci,
        .enabledExtensionCount = desc->present ? 1 : 0,
        .ppEnabledExtensionNames = dev_exts,
    };
    VK_CHECK(ctx, ctx->vk.vkCreateDevice(ctx->phys, &dci, NULL, &ctx->device));
    load_device(ctx);
    ctx->vk.vkGetDeviceQueue(ctx->device, ctx->queue_family, 0, &ctx->queue);
    res = finish_setup(ctx);
    if (res != LF_SUCCESS)
        goto fail;
    *out = ctx;
    return LF_SUCCESS;
fail:
    lf_context_destroy(&ctx);
    return res;
}

void lf_context_destroy(lf_context **pctx)
{
    if (!pctx || !*pctx)
        return;
    lf_context *ctx = *pctx;
    if (ctx->device) {
        ctx->vk.vkDeviceWaitIdle(ctx->device);
        if (ctx->pool)
            ctx->vk.vkDestroyCommandPool(ctx->device, ctx->pool, NULL);
        if (ctx->own_cache)
            ctx->vk.vkDestroyPipelineCache(ctx->device, ctx->pipeline_cache, ctx->alloc);
    }
    if (ctx->own) {
        if (ctx->device)
            ctx->vk.vkDestroyDevice(ctx->device, NULL);
        if (ctx->messenger)
            ctx->vk.vkDestroyDebugUtilsMessengerEXT(ctx->instance, ctx->messenger, ctx->alloc);
        if (ctx->instance)
            ctx->vk.vkDestroyInstance(ctx->instance, NULL);
    }
    if (ctx->loader)
        dlclose(ctx->loader);
    free(ctx);
    *pctx = NULL;
}

const char *lf_context_device_name(const lf_context *ctx)
{
    return ctx ? ctx->props.deviceName : "";
}

lf_result lf_context_pipeline_cache_data(const lf_context *ctx, void *data, size_t *size)
{
    if (!ctx || !size || !ctx->pipeline_cache)
        return LF_ERROR_INVALID_ARGUMENT;
    VkResult r = ctx->vk.vkGetPipelineCacheData(ctx->device, ctx->pipeline_cache, size, data);
    if (r == VK_INCOMPLETE)
        return LF_ERROR_LIMIT; /* *size bytes were written: the buffer was too small */
    return r == VK_SUCCESS ? LF_SUCCESS : LF_ERROR_VULKAN;
}

uint32_t lf_context_validation_messages(const lf_context *ctx)
{
    return ctx ? ctx->validation_messages : 0;
}

void lf_context_vulkan(const lf_context *ctx, lf_vulkan_import *out)
{
    if (!out)
        return;
    memset(out, 0, sizeof *out);
    if (!ctx)
        return;
    *out = (lf_vulkan_import){
        .instance = ctx->instance,
        .physical_device = ctx->phys,
        .device = ctx->device,
        .queue_family = ctx->queue_family,
        .queue_index = ctx->queue_index,
        .get_instance_proc_addr = (void *)ctx->vk.vkGetInstanceProcAddr,
        .dynamic_rendering = ctx->rendering,
    };
}
