/*
 * The built-in renderer: terrain, sky, lava and debug-particle raster passes
 * and a bitmap-font HUD, all with dynamic rendering into the caller's image
 * (or an offscreen one for snapshots), after a compute pass that keeps the
 * terrain's light (shadows, occlusion, curvature, the deposits' dates:
 * terrain_light.comp, all of it once, then around the tiles whose terrain
 * moved) and blurs the lava's light on the terrain's grid (lava_light.comp),
 * then splats the particles onto the lava's edge image, finer than the
 * terrain's grid (lava_splat.vert, .frag: the lava's edge below the cell);
 * a per-frame uniform block carries the camera and the sun, sky and haze of
 * lf_render_desc.time (shaders/common/lf_light.h). With the glow (the temperature view, unless
 * the host turns it off), the terrain and lava render instead into two float
 * images, the colour and the lava's emitted light; a compute pass blurs the
 * emission at a quarter of the size (bloom.comp) and a full-screen pass adds
 * it to the colour, tone-mapped, in the target (tonemap.frag), under the HUD. Every pass reads the simulation's surface
 * image (and the particle buffer) on the device: no CPU copy. A map overlay
 * (lf_renderer_set_overlay: a [0, 1] raster such as an ensemble's
 * inundation probability) is uploaded once into an image the terrain shader
 * samples, and coloured there. Picking marches
 * a ray over the CPU copy of the terrain.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/camera.h"
#include "sim/sim_view.h"
#include "lf_colour.h"
#include "lf_light.h"
#include "lf_shared.h" /* LF_TILE */

#include "render_terrain_vert.spv.h"
#include "render_terrain_frag.spv.h"
#include "render_lava_frag.spv.h"
#include "render_particles_vert.spv.h"
#include "render_particles_frag.spv.h"
#include "render_hud_vert.spv.h"
#include "render_hud_frag.spv.h"
#include "render_terrain_hdr_frag.spv.h"
#include "render_lava_hdr_frag.spv.h"
#include "render_post_vert.spv.h"
#include "render_tonemap_frag.spv.h"
#include "render_bloom_comp.spv.h"
#include "render_terrain_light_comp.spv.h"
#include "render_sky_frag.spv.h"
#include "render_sky_hdr_frag.spv.h"
#include "render_lava_light_comp.spv.h"
#include "render_lava_splat_vert.spv.h"
#include "render_lava_splat_frag.spv.h"

#define MESH_MAX 512          /* mesh vertices per side: terrains above are decimated */
#define HUD_COLS 120
#define HUD_ROWS 24
#define DEPTH_FORMAT VK_FORMAT_D32_SFLOAT
#define HDR_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT
/* the bloom's weight in tonemap.frag: the share of the blurred radiance added
 * as light (at 0.7 its glare over a bright pool tinted the dark crust plates pink) */
#define GLOW_STRENGTH 0.45f
#define HAZE_WRAP_S 3600.0   /* the heat haze's clock wraps here, so a float keeps its fraction: the shimmer jumps once an hour of simulated time */
#define N_STAMPS 7           /* start, after the surface, the terrain light, the edges, the scene, the bloom, the last pass */
#define LIGHT_FORMAT VK_FORMAT_R32G32B32A32_SFLOAT
#define LAVA_LIGHT_CRUST_COVER 0.85 /* the crust's plates hide this share of the melt's light (lava_light.comp) */
#define EDGE_FORMAT VK_FORMAT_R32G32B32A32_SFLOAT /* the lava's edge image: summed by blending, so float 32 */
#define EDGE_MAX_TEXELS (2048u * 2048u)

/* Matches the push-constant block of shaders/render/render_common.glsl. */
typedef struct PushConsts {
    float mvp[16];
    float grid[4];   /* cell, lava threshold, exposure, view */
    uint32_t dims[4]; /* nx, ny, gx, gy */
    float temps[4];  /* solidus (0: isothermal), ambient, zmin, zmax */
    float hud[4];    /* target width, height, HUD cols, rows */
} PushConsts;
_Static_assert(sizeof(PushConsts) == 128, "push constants: at most the guaranteed 128 bytes");

/* Matches the Light block of shaders/render/render_common.glsl (std140: vec4s). */
typedef struct LightBlock {
    float eye[4];    /* camera, haze extinction */
    float sun[4];    /* unit vector towards the sun, tan of its elevation */
    float sun_rgb[4]; /* w: tan of the sun's angular radius */
    float sky_rgb[4]; /* w: the lava light's gain */
    float haze_rgb[4];
    float zenith_rgb[4];
    float ray_x[4], ray_y[4], ray_z[4];
} LightBlock;
_Static_assert(sizeof(LightBlock) == 144, "std140: nine vec4");

/* Matches the push-constant blocks of shaders/render/terrain_light.comp and lava_light.comp. */
typedef struct LightConsts {
    uint32_t dims[4]; /* nx, ny; terrain: tiles per row, mode (0 all, 1 the refresh's tiles that moved, 2 all but the
                       * deposits' dates); lava: block, pass */
    float v[4];       /* terrain: horizontal direction towards the sun, cell; lava: solidus, draw threshold, crust cover */
} LightConsts;

/* Matches the push-constant block of shaders/render/post_common.glsl. */
typedef struct PostConsts {
    int32_t dims[4]; /* target width, height; bloom width, height */
    float params[4]; /* bloom pass, glow strength; tone map: the heat haze (px), the simulated time (s) */
} PostConsts;

enum { SH_TERRAIN_V, SH_TERRAIN_F, SH_LAVA_F, SH_PART_V, SH_PART_F, SH_HUD_V, SH_HUD_F,
       SH_TERRAIN_HDR_F, SH_LAVA_HDR_F, SH_POST_V, SH_TONEMAP_F, SH_BLOOM_C, SH_LIGHT_C, SH_SKY_F, SH_SKY_HDR_F, SH_LAVA_LIGHT_C,
       SH_SPLAT_V, SH_SPLAT_F, SH_COUNT };

enum { BLEND_NONE, BLEND_ALPHA, BLEND_ADD }; /* make_pipeline's colour blending: none, over, sum */

/* One set of pipelines per colour format (the target's, and RGBA8 for
 * snapshots), and one for the glow path's two float images (hdr: terrain
 * and lava only). */
typedef struct pipeset {
    VkFormat format;
    bool hdr;
    VkSampleCountFlagBits samples; /* the scene's (sky, terrain, lava, particles); the HUD and tone map: 1 */
    VkPipeline sky, terrain, lava, particles, hud, tonemap;
} pipeset;

struct lf_renderer {
    lf_sim *sim;
    lf_sim_view sv; /* what the simulation exposes to the renderer */
    lf_context *ctx;
    VkFormat color_format;
    VkShaderModule mod[SH_COUNT];
    VkDescriptorSetLayout dsl;
    VkPipelineLayout layout;
    VkDescriptorPool dpool;
    VkDescriptorSet set[2]; /* set[s]: the particles of sv.particles[s] */
    pipeset pipes[3];
    /* the glow path: its images (hdr colour, emission, two bloom images), at
     * post_w x post_h, and the set, layout and compute pipeline that read them */
    VkDescriptorSetLayout post_dsl;
    VkPipelineLayout post_layout;
    VkDescriptorSet post_set;
    VkPipeline bloom;
    lf_image hdr, emit, bloom_a, bloom_b;
    uint32_t post_w, post_h;
    /* the terrain's light (terrain_light.comp): the light image the terrain
     * and lava shaders read (binding 8), the terrain it was computed from,
     * and its set, layout and pipeline; light_dir: the sun's horizontal
     * direction it holds (light_ready false: not computed yet) */
    VkDescriptorSetLayout light_dsl;
    VkPipelineLayout light_layout;
    VkDescriptorSet light_set;
    VkPipeline light_pipe;
    lf_image light_img, light_seen;
    bool light_ready;
    float light_dir[2];
    /* the lava's light (lava_light.comp): its emission blurred on blocks of
     * light_block x light_block texels, binding 9 */
    VkPipeline lava_light_pipe;
    lf_image lava_a, lava_b;
    uint32_t light_block;
    /* the lava's edges below the terrain's cell (lava_splat.vert, .frag):
     * the particles' sums on edge_f x edge_f texels per terrain texel,
     * binding 11; edge_f 0: a 1 x 1 placeholder, the lava from the surface
     * image alone (no blendable 32-bit float target, or a terrain too large) */
    VkPipeline splat;
    lf_image edge;
    uint32_t edge_f;
    /* lf_renderer_desc.profile: timestamps around each pass of a snapshot */
    VkQueryPool queries;
    lf_render_profile prof;
    bool last_glow; /* the last frame recorded took the glow path */
    lf_buffer index;        /* the grid mesh's triangles */
    uint32_t gx, gy, n_index;
    lf_buffer hud;          /* HUD_ROWS * HUD_COLS character codes */
    lf_buffer bb;           /* lf_bb_table as LF_BB_N vec4 (the lava shader's uniform buffer) */
    lf_buffer light;        /* LightBlock, written each frame with vkCmdUpdateBuffer */
    uint32_t hud_text[HUD_ROWS * HUD_COLS];
    /* the scene's attachments at the frame's samples per pixel: the depth, and
     * (more than 1) the colour resolved into the target (msc) or the glow
     * path's two float images (msh, mse) at the end of the scene pass */
    lf_image depth, msc, msh, mse;
    VkFormat depth_fmt, msc_fmt, msh_fmt, mse_fmt;
    VkSampleCountFlagBits depth_s, msc_s, msh_s, mse_s;
    lf_image snap;          /* snapshot target, RGBA8 */
    lf_image overlay;       /* R32F, the terrain's size with a map, else 1 x 1 (none) */
    lf_buffer readback;
    float zmin, zmax;
    PFN_vkCmdBeginRendering begin_rendering; /* core 1.3, or the KHR alias on an imported device */
    PFN_vkCmdEndRendering end_rendering;
};

static lf_result fail_log(lf_context *ctx, lf_result r, const char *msg)
{
    lf_log(&ctx->log, LF_LOG_ERROR, "lf_renderer: %s", msg);
    return r;
}

/* lf_render_desc.samples (0: 4) as the scene pass's sample count: 4 where
 * the device's framebuffers take 4 colour and depth samples, else 1. */
static VkSampleCountFlagBits pick_samples(const lf_renderer *r, uint32_t want)
{
    const VkPhysicalDeviceLimits *l = &r->ctx->props.limits;
    VkSampleCountFlags ok = l->framebufferColorSampleCounts & l->framebufferDepthSampleCounts;
    if (want == 1 || !(ok & VK_SAMPLE_COUNT_4_BIT))
        return VK_SAMPLE_COUNT_1_BIT;
    return VK_SAMPLE_COUNT_4_BIT;
}

/* ---------------------------------------------------------------- pipelines */

/* hdr: the two float attachments of the glow path (colour, and the
 * emission: 0 from the terrain); layout: r->layout, or r->post_layout
 * for the tone-map pass. */
static lf_result make_pipeline(lf_renderer *r, VkFormat format, bool hdr, VkSampleCountFlagBits samples, VkPipelineLayout layout,
                               VkShaderModule vs, VkShaderModule fs, int lava, bool depth_test, int blend, VkPipeline *out)
{
    lf_result res = LF_SUCCESS;
    lf_context *ctx = r->ctx;
    VkSpecializationMapEntry me = { 0, 0, sizeof(int32_t) };
    int32_t spec = lava;
    VkSpecializationInfo si = { 1, &me, sizeof spec, &spec };
    VkPipelineShaderStageCreateInfo st[2] = {
        { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_VERTEX_BIT,
          .module = vs, .pName = "main", .pSpecializationInfo = &si },
        { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_FRAGMENT_BIT,
          .module = fs, .pName = "main" },
    };
    VkPipelineVertexInputStateCreateInfo vi = { .sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO };
    VkPipelineInputAssemblyStateCreateInfo ia = { .sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO,
                                                  .topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST };
    VkPipelineViewportStateCreateInfo vp = { .sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO,
                                             .viewportCount = 1, .scissorCount = 1 };
    VkPipelineRasterizationStateCreateInfo rs = { .sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
                                                  .polygonMode = VK_POLYGON_MODE_FILL, .cullMode = VK_CULL_MODE_NONE,
                                                  .frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE, .lineWidth = 1.0f };
    VkPipelineMultisampleStateCreateInfo ms = { .sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
                                                .rasterizationSamples = samples };
    /* reverse Z: nearer is larger; the lava lies on or above the terrain it covers */
    VkPipelineDepthStencilStateCreateInfo ds = { .sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO,
                                                 .depthTestEnable = depth_test, .depthWriteEnable = depth_test,
                                                 .depthCompareOp = VK_COMPARE_OP_GREATER_OR_EQUAL };
    VkPipelineColorBlendAttachmentState ba = {
        .blendEnable = blend != BLEND_NONE,
        .srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA, .dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA,
        .colorBlendOp = VK_BLEND_OP_ADD,
        .srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO, .dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE,
        .alphaBlendOp = VK_BLEND_OP_ADD,
        .colorWriteMask = 0xf,
    };
    if (blend == BLEND_ADD)
        ba.srcColorBlendFactor = ba.dstColorBlendFactor = ba.srcAlphaBlendFactor = ba.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    VkPipelineColorBlendAttachmentState bas[2] = { ba, ba }; /* identical: no independentBlend needed */
    VkFormat formats[2] = { format, format };
    if (hdr)
        formats[0] = formats[1] = HDR_FORMAT;
    VkPipelineColorBlendStateCreateInfo cb = { .sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
                                               .attachmentCount = hdr ? 2 : 1, .pAttachments = bas };
    VkDynamicState dyn[2] = { VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR };
    VkPipelineDynamicStateCreateInfo dy = { .sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO,
                                            .dynamicStateCount = 2, .pDynamicStates = dyn };
    VkPipelineRenderingCreateInfo rci = { .sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO,
                                          .colorAttachmentCount = hdr ? 2 : 1, .pColorAttachmentFormats = formats,
                                          /* the untested passes (HUD, tone map) render without the depth image */
                                          .depthAttachmentFormat = depth_test ? DEPTH_FORMAT : VK_FORMAT_UNDEFINED };
    VkGraphicsPipelineCreateInfo pci = {
        .sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO,
        .pNext = &rci,
        .stageCount = 2, .pStages = st,
        .pVertexInputState = &vi, .pInputAssemblyState = &ia, .pViewportState = &vp,
        .pRasterizationState = &rs, .pMultisampleState = &ms, .pDepthStencilState = &ds,
        .pColorBlendState = &cb, .pDynamicState = &dy,
        .layout = layout,
    };
    VK_CHECK(ctx, ctx->vk.vkCreateGraphicsPipelines(ctx->device, ctx->pipeline_cache, 1, &pci, ctx->alloc, out));
fail:
    return res;
}

static void pipeset_destroy(lf_renderer *r, pipeset *p)
{
    VkPipeline *all[6] = { &p->sky, &p->terrain, &p->lava, &p->particles, &p->hud, &p->tonemap };
    for (int k = 0; k < 6; k++)
        if (*all[k]) {
            r->ctx->vk.vkDestroyPipeline(r->ctx->device, *all[k], r->ctx->alloc);
            *all[k] = VK_NULL_HANDLE;
        }
    p->format = VK_FORMAT_UNDEFINED;
}

/* The pipelines for format (hdr: the glow path's), built on first use (at
 * most two target formats and the glow path's). */
static lf_result get_pipes(lf_renderer *r, VkFormat format, bool hdr, VkSampleCountFlagBits ns, pipeset **out)
{
    for (int k = 0; k < 3; k++)
        if (r->pipes[k].terrain && r->pipes[k].hdr == hdr && r->pipes[k].samples == ns &&
            (hdr || r->pipes[k].format == format)) {
            *out = &r->pipes[k];
            return LF_SUCCESS;
        }
    pipeset *p = &r->pipes[2];
    for (int k = 0; k < 3; k++)
        if (!r->pipes[k].terrain) {
            p = &r->pipes[k];
            break;
        }
    pipeset_destroy(r, p);
    lf_result res;
    VkPipelineLayout l = r->layout;
    VkSampleCountFlagBits one = VK_SAMPLE_COUNT_1_BIT;
    if (hdr) {
        if ((res = make_pipeline(r, format, true, ns, l, r->mod[SH_POST_V], r->mod[SH_SKY_HDR_F], 0, true, BLEND_NONE, &p->sky)) ||
            (res = make_pipeline(r, format, true, ns, l, r->mod[SH_TERRAIN_V], r->mod[SH_TERRAIN_HDR_F], 0, true, BLEND_NONE, &p->terrain)) ||
            (res = make_pipeline(r, format, true, ns, l, r->mod[SH_TERRAIN_V], r->mod[SH_LAVA_HDR_F], 1, true, BLEND_ALPHA, &p->lava))) {
            pipeset_destroy(r, p);
            return res;
        }
    } else if ((res = make_pipeline(r, format, false, ns, l, r->mod[SH_POST_V], r->mod[SH_SKY_F], 0, true, BLEND_NONE, &p->sky)) ||
               (res = make_pipeline(r, format, false, ns, l, r->mod[SH_TERRAIN_V], r->mod[SH_TERRAIN_F], 0, true, BLEND_NONE, &p->terrain)) ||
               (res = make_pipeline(r, format, false, ns, l, r->mod[SH_TERRAIN_V], r->mod[SH_LAVA_F], 1, true, BLEND_ALPHA, &p->lava)) ||
               (res = make_pipeline(r, format, false, ns, l, r->mod[SH_PART_V], r->mod[SH_PART_F], 0, true, BLEND_NONE, &p->particles)) ||
               (res = make_pipeline(r, format, false, one, l, r->mod[SH_HUD_V], r->mod[SH_HUD_F], 0, false, BLEND_ALPHA, &p->hud)) ||
               (res = make_pipeline(r, format, false, one, r->post_layout, r->mod[SH_POST_V], r->mod[SH_TONEMAP_F], 0, false, BLEND_NONE,
                                    &p->tonemap))) {
        pipeset_destroy(r, p);
        return res;
    }
    p->format = format;
    p->hdr = hdr;
    p->samples = ns;
    *out = p;
    return LF_SUCCESS;
}

/* ---------------------------------------------------------------- create / destroy */

static lf_result make_mesh(lf_renderer *r)
{
    uint32_t nx = r->sv.nx, ny = r->sv.ny;
    r->gx = nx < MESH_MAX ? nx : MESH_MAX;
    r->gy = ny < MESH_MAX ? ny : MESH_MAX;
    if (r->gx < 2 || r->gy < 2)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "the terrain needs at least 2 x 2 cells to draw");
    r->n_index = (r->gx - 1) * (r->gy - 1) * 6;
    /* host-visible: written once, and small next to the simulation's buffers */
    lf_result res = lf_buffer_create(r->ctx, (VkDeviceSize)r->n_index * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT, true, &r->index);
    if (res)
        return res;
    uint32_t *ix = r->index.map;
    for (uint32_t j = 0; j + 1 < r->gy; j++)
        for (uint32_t i = 0; i + 1 < r->gx; i++) {
            uint32_t a = j * r->gx + i, b = a + 1, c = a + r->gx, d = c + 1;
            uint32_t q[6] = { a, b, d, a, d, c };
            memcpy(ix, q, sizeof q);
            ix += 6;
        }
    return LF_SUCCESS;
}

static lf_result overlay_image(lf_context *ctx, uint32_t nx, uint32_t ny, lf_image *img);

/* The lava's edge image and its splat pipeline: LF_EDGE_FACTOR texels per
 * terrain texel per side, fewer where that would pass EDGE_MAX_TEXELS or
 * the device's limits; a 1 x 1 placeholder (edge_f 0) where 2 per side do
 * not fit or the device cannot blend into EDGE_FORMAT. */
static lf_result make_edges(lf_renderer *r)
{
    lf_context *ctx = r->ctx;
    const VkPhysicalDeviceLimits *lim = &ctx->props.limits;
    VkFormatProperties fp;
    ctx->vk.vkGetPhysicalDeviceFormatProperties(ctx->phys, EDGE_FORMAT, &fp);
    VkFormatFeatureFlags need = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT | VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
    uint64_t nx = r->sv.nx, ny = r->sv.ny;
    uint32_t f = LF_EDGE_FACTOR;
    while (f >= 2 && (nx * f * ny * f > EDGE_MAX_TEXELS || nx * f > lim->maxFramebufferWidth || ny * f > lim->maxFramebufferHeight ||
                      nx * f > lim->maxImageDimension2D || ny * f > lim->maxImageDimension2D))
        f--;
    r->edge_f = (fp.optimalTilingFeatures & need) == need && f >= 2 ? f : 0;
    if (!r->edge_f)
        return lf_image_create(ctx, 1, 1, EDGE_FORMAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, &r->edge);
    lf_result res = lf_image_create(ctx, (uint32_t)nx * f, (uint32_t)ny * f, EDGE_FORMAT,
                                    VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, &r->edge);
    if (res)
        return res;
    return make_pipeline(r, EDGE_FORMAT, false, VK_SAMPLE_COUNT_1_BIT, r->layout, r->mod[SH_SPLAT_V], r->mod[SH_SPLAT_F], 0, false,
                         BLEND_ADD, &r->splat);
}

lf_result lf_renderer_create(const lf_renderer_desc *desc, lf_renderer **out)
{
    if (out)
        *out = NULL;
    if (!desc || !desc->sim || !out)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_sim *sim = desc->sim;
    lf_context *ctx = lf_sim_context(sim);
    PFN_vkCmdBeginRendering begin = ctx->vk.vkCmdBeginRendering ? ctx->vk.vkCmdBeginRendering : ctx->vk.vkCmdBeginRenderingKHR;
    PFN_vkCmdEndRendering end = ctx->vk.vkCmdEndRendering ? ctx->vk.vkCmdEndRendering : ctx->vk.vkCmdEndRenderingKHR;
    if (!ctx->rendering || !begin || !end)
        return fail_log(ctx, LF_ERROR_NO_DEVICE,
                        "the device has no dynamic rendering (Vulkan 1.3 dynamicRendering, or "
                        "VK_KHR_dynamic_rendering on an imported device); the built-in renderer needs it");
    lf_result res = LF_SUCCESS;
    lf_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return LF_ERROR_OUT_OF_MEMORY;
    r->sim = sim;
    r->ctx = ctx;
    r->begin_rendering = begin;
    r->end_rendering = end;
    r->color_format = desc->color_format ? (VkFormat)desc->color_format : VK_FORMAT_R8G8B8A8_UNORM;
    if ((res = lf_sim_view_get(sim, &r->sv)))
        goto fail;

    lf_terrain_range(r->sv.terrain, &r->zmin, &r->zmax);

    static const struct { const uint32_t *code; size_t size; } spv[SH_COUNT] = {
        { lf_spv_render_terrain_vert, sizeof lf_spv_render_terrain_vert },
        { lf_spv_render_terrain_frag, sizeof lf_spv_render_terrain_frag },
        { lf_spv_render_lava_frag, sizeof lf_spv_render_lava_frag },
        { lf_spv_render_particles_vert, sizeof lf_spv_render_particles_vert },
        { lf_spv_render_particles_frag, sizeof lf_spv_render_particles_frag },
        { lf_spv_render_hud_vert, sizeof lf_spv_render_hud_vert },
        { lf_spv_render_hud_frag, sizeof lf_spv_render_hud_frag },
        { lf_spv_render_terrain_hdr_frag, sizeof lf_spv_render_terrain_hdr_frag },
        { lf_spv_render_lava_hdr_frag, sizeof lf_spv_render_lava_hdr_frag },
        { lf_spv_render_post_vert, sizeof lf_spv_render_post_vert },
        { lf_spv_render_tonemap_frag, sizeof lf_spv_render_tonemap_frag },
        { lf_spv_render_bloom_comp, sizeof lf_spv_render_bloom_comp },
        { lf_spv_render_terrain_light_comp, sizeof lf_spv_render_terrain_light_comp },
        { lf_spv_render_sky_frag, sizeof lf_spv_render_sky_frag },
        { lf_spv_render_sky_hdr_frag, sizeof lf_spv_render_sky_hdr_frag },
        { lf_spv_render_lava_light_comp, sizeof lf_spv_render_lava_light_comp },
        { lf_spv_render_lava_splat_vert, sizeof lf_spv_render_lava_splat_vert },
        { lf_spv_render_lava_splat_frag, sizeof lf_spv_render_lava_splat_frag },
    };
    for (int k = 0; k < SH_COUNT; k++) {
        VkShaderModuleCreateInfo mci = { .sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
                                         .codeSize = spv[k].size, .pCode = spv[k].code };
        VK_CHECK(ctx, ctx->vk.vkCreateShaderModule(ctx->device, &mci, ctx->alloc, &r->mod[k]));
    }

    VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    VkDescriptorSetLayoutBinding b[12] = {
        { 0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, vf, NULL },
        { 1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, NULL },
        { 2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        { 3, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        /* the lava's crust flow map: the flow image and the simulation's clock */
        { 4, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        { 5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        /* the map overlay (lf_renderer_set_overlay) */
        { 6, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        /* the frame's light (LightBlock) */
        { 7, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, vf, NULL },
        /* the terrain's light (terrain_light.comp) */
        { 8, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        /* the lava's light (lava_light.comp) */
        { 9, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        /* the deposits' dates (terrain_light.comp's copy image, B) */
        { 10, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
        /* the lava's edge image (lava_splat.vert, .frag) */
        { 11, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_FRAGMENT_BIT, NULL },
    };
    VkDescriptorSetLayoutCreateInfo dci = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                            .bindingCount = 12, .pBindings = b };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &dci, ctx->alloc, &r->dsl));
    VkPushConstantRange pcr = { vf, 0, sizeof(PushConsts) };
    VkPipelineLayoutCreateInfo lci = { .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                       .pSetLayouts = &r->dsl, .pushConstantRangeCount = 1, .pPushConstantRanges = &pcr };
    VK_CHECK(ctx, ctx->vk.vkCreatePipelineLayout(ctx->device, &lci, ctx->alloc, &r->layout));
    VkDescriptorSetLayoutBinding pb4[4];
    for (uint32_t k = 0; k < 4; k++)
        pb4[k] = (VkDescriptorSetLayoutBinding){ k, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1,
                                                 VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, NULL };
    VkDescriptorSetLayoutCreateInfo pdci = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                             .bindingCount = 4, .pBindings = pb4 };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &pdci, ctx->alloc, &r->post_dsl));
    VkPushConstantRange ppcr = { VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(PostConsts) };
    VkPipelineLayoutCreateInfo plci = { .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                        .pSetLayouts = &r->post_dsl, .pushConstantRangeCount = 1, .pPushConstantRanges = &ppcr };
    VK_CHECK(ctx, ctx->vk.vkCreatePipelineLayout(ctx->device, &plci, ctx->alloc, &r->post_layout));
    VkComputePipelineCreateInfo cpci = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = { .sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_COMPUTE_BIT,
                   .module = r->mod[SH_BLOOM_C], .pName = "main" },
        .layout = r->post_layout,
    };
    VK_CHECK(ctx, ctx->vk.vkCreateComputePipelines(ctx->device, ctx->pipeline_cache, 1, &cpci, ctx->alloc, &r->bloom));
    /* surface, light image, its terrain, tile list (terrain_light.comp); lava light a, b, black body (lava_light.comp); the state */
    VkDescriptorSetLayoutBinding lb4[8] = {
        { 0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 2, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 4, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 5, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 6, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL },
        { 7, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL }, /* SimState: the deposits' dates */
    };
    VkDescriptorSetLayoutCreateInfo ldci = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                             .bindingCount = 8, .pBindings = lb4 };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorSetLayout(ctx->device, &ldci, ctx->alloc, &r->light_dsl));
    VkPushConstantRange lpcr = { VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(LightConsts) };
    VkPipelineLayoutCreateInfo llci = { .sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO, .setLayoutCount = 1,
                                        .pSetLayouts = &r->light_dsl, .pushConstantRangeCount = 1, .pPushConstantRanges = &lpcr };
    VK_CHECK(ctx, ctx->vk.vkCreatePipelineLayout(ctx->device, &llci, ctx->alloc, &r->light_layout));
    cpci.stage.module = r->mod[SH_LIGHT_C];
    cpci.layout = r->light_layout;
    VK_CHECK(ctx, ctx->vk.vkCreateComputePipelines(ctx->device, ctx->pipeline_cache, 1, &cpci, ctx->alloc, &r->light_pipe));
    cpci.stage.module = r->mod[SH_LAVA_LIGHT_C];
    VK_CHECK(ctx, ctx->vk.vkCreateComputePipelines(ctx->device, ctx->pipeline_cache, 1, &cpci, ctx->alloc, &r->lava_light_pipe));
    VkDescriptorPoolSize ps[3] = { { VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 26 }, { VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 8 },
                                   { VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 5 } };
    VkDescriptorPoolCreateInfo pci = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 4,
                                       .poolSizeCount = 3, .pPoolSizes = ps };
    VK_CHECK(ctx, ctx->vk.vkCreateDescriptorPool(ctx->device, &pci, ctx->alloc, &r->dpool));
    VkDescriptorSetLayout dsls[2] = { r->dsl, r->dsl };
    VkDescriptorSetAllocateInfo dai = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                        .descriptorPool = r->dpool, .descriptorSetCount = 2, .pSetLayouts = dsls };
    VK_CHECK(ctx, ctx->vk.vkAllocateDescriptorSets(ctx->device, &dai, r->set));
    VkDescriptorSetAllocateInfo pdai = { .sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                         .descriptorPool = r->dpool, .descriptorSetCount = 1, .pSetLayouts = &r->post_dsl };
    VK_CHECK(ctx, ctx->vk.vkAllocateDescriptorSets(ctx->device, &pdai, &r->post_set));
    pdai.pSetLayouts = &r->light_dsl;
    VK_CHECK(ctx, ctx->vk.vkAllocateDescriptorSets(ctx->device, &pdai, &r->light_set));

    if ((res = lf_buffer_create(ctx, sizeof r->hud_text, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                false, &r->hud)))
        goto fail;
    if ((res = make_mesh(r)))
        goto fail;
    /* host-visible and written once: std140 puts each node in a vec4 */
    if ((res = lf_buffer_create(ctx, sizeof lf_bb_table, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true, &r->bb)))
        goto fail;
    memcpy(r->bb.map, lf_bb_table, sizeof lf_bb_table);
    if ((res = lf_buffer_create(ctx, sizeof(LightBlock), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                false, &r->light)))
        goto fail;
    if ((res = overlay_image(ctx, 0, 0, &r->overlay)))
        goto fail;
    if ((res = lf_image_create(ctx, r->sv.nx, r->sv.ny, LIGHT_FORMAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL,
                               &r->light_img)) ||
        (res = lf_image_create(ctx, r->sv.nx, r->sv.ny, VK_FORMAT_R32G32B32A32_SFLOAT, VK_IMAGE_USAGE_STORAGE_BIT,
                               VK_IMAGE_LAYOUT_GENERAL, &r->light_seen)))
        goto fail;
    {
        uint32_t side = r->sv.nx > r->sv.ny ? r->sv.nx : r->sv.ny;
        r->light_block = (side + LF_LAVA_LIGHT_BLOCKS - 1) / LF_LAVA_LIGHT_BLOCKS;
        uint32_t bw = (r->sv.nx + r->light_block - 1) / r->light_block, bh = (r->sv.ny + r->light_block - 1) / r->light_block;
        if ((res = lf_image_create(ctx, bw, bh, HDR_FORMAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, &r->lava_a)) ||
            (res = lf_image_create(ctx, bw, bh, HDR_FORMAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_GENERAL, &r->lava_b)))
            goto fail;
    }
    if ((res = make_edges(r)))
        goto fail;
    {
        VkDescriptorImageInfo li[3] = { { VK_NULL_HANDLE, r->sv.surface, VK_IMAGE_LAYOUT_GENERAL },
                                        { VK_NULL_HANDLE, r->light_img.view, VK_IMAGE_LAYOUT_GENERAL },
                                        { VK_NULL_HANDLE, r->light_seen.view, VK_IMAGE_LAYOUT_GENERAL } };
        VkDescriptorImageInfo la[2] = { { VK_NULL_HANDLE, r->lava_a.view, VK_IMAGE_LAYOUT_GENERAL },
                                        { VK_NULL_HANDLE, r->lava_b.view, VK_IMAGE_LAYOUT_GENERAL } };
        VkDescriptorBufferInfo tl = { r->sv.tile_list, 0, VK_WHOLE_SIZE }, bbi = { r->bb.buf, 0, VK_WHOLE_SIZE };
        VkDescriptorBufferInfo sti = { r->sv.state, 0, VK_WHOLE_SIZE };
        VkWriteDescriptorSet lw[8];
        for (uint32_t k = 0; k < 8; k++) {
            VkDescriptorType ty = k == 3 || k == 7 ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                  : k == 6         ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
                                                   : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
            lw[k] = (VkWriteDescriptorSet){ .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->light_set, .dstBinding = k,
                                            .descriptorCount = 1, .descriptorType = ty,
                                            .pImageInfo = k < 3 ? &li[k] : k == 4 || k == 5 ? &la[k - 4] : NULL,
                                            .pBufferInfo = k == 3 ? &tl : k == 6 ? &bbi : k == 7 ? &sti : NULL };
        }
        ctx->vk.vkUpdateDescriptorSets(ctx->device, 8, lw, 0, NULL);
    }

    for (int s = 0; s < 2; s++) {
        VkDescriptorImageInfo ii = { VK_NULL_HANDLE, r->sv.surface, VK_IMAGE_LAYOUT_GENERAL };
        VkDescriptorBufferInfo pb = { r->sv.particles[s], 0, VK_WHOLE_SIZE };
        VkDescriptorBufferInfo hb = { r->hud.buf, 0, VK_WHOLE_SIZE };
        VkDescriptorBufferInfo bb = { r->bb.buf, 0, VK_WHOLE_SIZE };
        VkDescriptorImageInfo fi = { VK_NULL_HANDLE, r->sv.flow, VK_IMAGE_LAYOUT_GENERAL };
        VkDescriptorBufferInfo sb = { r->sv.state, 0, VK_WHOLE_SIZE };
        VkDescriptorImageInfo oi = { VK_NULL_HANDLE, r->overlay.view, VK_IMAGE_LAYOUT_GENERAL };
        VkDescriptorBufferInfo lb = { r->light.buf, 0, VK_WHOLE_SIZE };
        VkDescriptorImageInfo lt = { VK_NULL_HANDLE, r->light_img.view, VK_IMAGE_LAYOUT_GENERAL };
        VkDescriptorImageInfo lli = { VK_NULL_HANDLE, r->lava_a.view, VK_IMAGE_LAYOUT_GENERAL };
        VkDescriptorImageInfo dsi = { VK_NULL_HANDLE, r->light_seen.view, VK_IMAGE_LAYOUT_GENERAL };
        VkDescriptorImageInfo edi = { VK_NULL_HANDLE, r->edge.view, VK_IMAGE_LAYOUT_GENERAL };
        VkWriteDescriptorSet w[12] = {
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 0, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &ii },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 1, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &pb },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 2, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &hb },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 3, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, .pBufferInfo = &bb },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 4, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &fi },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 5, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, .pBufferInfo = &sb },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 6, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &oi },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 7, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, .pBufferInfo = &lb },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 8, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &lt },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 9, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &lli },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 10, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &dsi },
            { .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 11, .descriptorCount = 1,
              .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &edi },
        };
        ctx->vk.vkUpdateDescriptorSets(ctx->device, 12, w, 0, NULL);
    }
    if (desc->profile && ctx->timestamps) {
        VkQueryPoolCreateInfo qi = { .sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO, .queryType = VK_QUERY_TYPE_TIMESTAMP,
                                     .queryCount = N_STAMPS };
        VK_CHECK(ctx, ctx->vk.vkCreateQueryPool(ctx->device, &qi, ctx->alloc, &r->queries));
    }
    pipeset *p;
    if ((res = get_pipes(r, r->color_format, false, pick_samples(r, 0), &p)))
        goto fail;
    *out = r;
    return LF_SUCCESS;
fail:
    lf_renderer_destroy(&r);
    return res;
}

void lf_renderer_destroy(lf_renderer **pr)
{
    if (!pr || !*pr)
        return;
    lf_renderer *r = *pr;
    VkDevice dev = r->ctx->device;
    r->ctx->vk.vkDeviceWaitIdle(dev);
    for (int k = 0; k < 3; k++)
        pipeset_destroy(r, &r->pipes[k]);
    if (r->bloom)
        r->ctx->vk.vkDestroyPipeline(dev, r->bloom, r->ctx->alloc);
    if (r->light_pipe)
        r->ctx->vk.vkDestroyPipeline(dev, r->light_pipe, r->ctx->alloc);
    if (r->light_layout)
        r->ctx->vk.vkDestroyPipelineLayout(dev, r->light_layout, r->ctx->alloc);
    if (r->light_dsl)
        r->ctx->vk.vkDestroyDescriptorSetLayout(dev, r->light_dsl, r->ctx->alloc);
    if (r->lava_light_pipe)
        r->ctx->vk.vkDestroyPipeline(dev, r->lava_light_pipe, r->ctx->alloc);
    if (r->splat)
        r->ctx->vk.vkDestroyPipeline(dev, r->splat, r->ctx->alloc);
    lf_image_destroy(r->ctx, &r->edge);
    lf_image_destroy(r->ctx, &r->light_img);
    lf_image_destroy(r->ctx, &r->light_seen);
    lf_image_destroy(r->ctx, &r->lava_a);
    lf_image_destroy(r->ctx, &r->lava_b);
    if (r->queries)
        r->ctx->vk.vkDestroyQueryPool(dev, r->queries, r->ctx->alloc);
    if (r->post_layout)
        r->ctx->vk.vkDestroyPipelineLayout(dev, r->post_layout, r->ctx->alloc);
    if (r->post_dsl)
        r->ctx->vk.vkDestroyDescriptorSetLayout(dev, r->post_dsl, r->ctx->alloc);
    lf_image_destroy(r->ctx, &r->hdr);
    lf_image_destroy(r->ctx, &r->emit);
    lf_image_destroy(r->ctx, &r->bloom_a);
    lf_image_destroy(r->ctx, &r->bloom_b);
    for (int k = 0; k < SH_COUNT; k++)
        if (r->mod[k])
            r->ctx->vk.vkDestroyShaderModule(dev, r->mod[k], r->ctx->alloc);
    if (r->dpool)
        r->ctx->vk.vkDestroyDescriptorPool(dev, r->dpool, r->ctx->alloc);
    if (r->layout)
        r->ctx->vk.vkDestroyPipelineLayout(dev, r->layout, r->ctx->alloc);
    if (r->dsl)
        r->ctx->vk.vkDestroyDescriptorSetLayout(dev, r->dsl, r->ctx->alloc);
    lf_buffer_destroy(r->ctx, &r->index);
    lf_buffer_destroy(r->ctx, &r->hud);
    lf_buffer_destroy(r->ctx, &r->bb);
    lf_buffer_destroy(r->ctx, &r->light);
    lf_buffer_destroy(r->ctx, &r->readback);
    lf_image_destroy(r->ctx, &r->depth);
    lf_image_destroy(r->ctx, &r->msc);
    lf_image_destroy(r->ctx, &r->msh);
    lf_image_destroy(r->ctx, &r->mse);
    lf_image_destroy(r->ctx, &r->snap);
    lf_image_destroy(r->ctx, &r->overlay);
    free(r);
    *pr = NULL;
}

/* ---------------------------------------------------------------- recording */

/* Lays the HUD text out in cells; returns the rows and sets *cols (0 rows: no HUD). */
static uint32_t hud_layout(lf_renderer *r, const char *text, uint32_t *cols)
{
    memset(r->hud_text, 0, sizeof r->hud_text);
    *cols = 0;
    if (!text || !text[0])
        return 0;
    uint32_t row = 0, col = 0, widest = 0;
    for (const char *c = text; *c && row < HUD_ROWS; c++) {
        if (*c == '\n') {
            row++, col = 0;
            continue;
        }
        if (col < HUD_COLS) {
            unsigned char ch = (unsigned char)*c;
            /* 128..159: a cell of the map overlay's ramp (hud.frag) */
            r->hud_text[row * HUD_COLS + col] = (ch >= 32 && ch <= 126) || (ch >= 128 && ch < 160) ? ch : '?';
            col++;
            if (col > widest)
                widest = col;
        }
    }
    uint32_t rows = row + (col > 0 && row < HUD_ROWS ? 1 : 0);
    if (rows > HUD_ROWS)
        rows = HUD_ROWS;
    /* repack with the used width as the row stride (what the shader reads) */
    if (widest == 0)
        return 0;
    for (uint32_t j = 0; j < rows; j++)
        memmove(&r->hud_text[j * widest], &r->hud_text[j * HUD_COLS], widest * sizeof(uint32_t));
    *cols = widest;
    return rows;
}

/* An attachment of the scene pass at w x h, format fmt, ns samples per pixel (made again when any differs). */
static lf_result ensure_attachment(lf_renderer *r, lf_image *img, VkFormat *have_fmt, VkSampleCountFlagBits *have_s, uint32_t w,
                                   uint32_t h, VkFormat fmt, VkImageUsageFlags usage, VkSampleCountFlagBits ns)
{
    if (img->image && img->width == w && img->height == h && *have_fmt == fmt && *have_s == ns)
        return LF_SUCCESS;
    if (img->image) {
        r->ctx->vk.vkDeviceWaitIdle(r->ctx->device); /* frames in flight may still use it */
        lf_image_destroy(r->ctx, img);
    }
    lf_result res = lf_image_create_ms(r->ctx, w, h, fmt, usage, VK_IMAGE_LAYOUT_UNDEFINED, ns, img);
    if (res == LF_SUCCESS)
        *have_fmt = fmt, *have_s = ns;
    return res;
}

/* The glow path's images at w x h (the bloom's at 1 / LF_BLOOM_DOWN), and the set that names them. */
static lf_result ensure_post(lf_renderer *r, uint32_t w, uint32_t h)
{
    if (r->hdr.image && r->post_w == w && r->post_h == h)
        return LF_SUCCESS;
    lf_context *ctx = r->ctx;
    if (r->hdr.image)
        ctx->vk.vkDeviceWaitIdle(ctx->device); /* frames in flight may still use them */
    lf_image *all[4] = { &r->hdr, &r->emit, &r->bloom_a, &r->bloom_b };
    for (int k = 0; k < 4; k++)
        lf_image_destroy(ctx, all[k]);
    r->post_w = r->post_h = 0;
    uint32_t bw = (w + LF_BLOOM_DOWN - 1) / LF_BLOOM_DOWN, bh = (h + LF_BLOOM_DOWN - 1) / LF_BLOOM_DOWN;
    VkImageUsageFlags att = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_STORAGE_BIT;
    lf_result res;
    if ((res = lf_image_create(ctx, w, h, HDR_FORMAT, att, VK_IMAGE_LAYOUT_UNDEFINED, &r->hdr)) ||
        (res = lf_image_create(ctx, w, h, HDR_FORMAT, att, VK_IMAGE_LAYOUT_UNDEFINED, &r->emit)) ||
        (res = lf_image_create(ctx, bw, bh, HDR_FORMAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_UNDEFINED, &r->bloom_a)) ||
        (res = lf_image_create(ctx, bw, bh, HDR_FORMAT, VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_LAYOUT_UNDEFINED, &r->bloom_b))) {
        for (int k = 0; k < 4; k++)
            lf_image_destroy(ctx, all[k]);
        return res;
    }
    VkDescriptorImageInfo ii[4];
    VkWriteDescriptorSet wr[4];
    for (uint32_t k = 0; k < 4; k++) {
        ii[k] = (VkDescriptorImageInfo){ VK_NULL_HANDLE, all[k]->view, VK_IMAGE_LAYOUT_GENERAL };
        wr[k] = (VkWriteDescriptorSet){ .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->post_set, .dstBinding = k,
                                        .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                                        .pImageInfo = &ii[k] };
    }
    ctx->vk.vkUpdateDescriptorSets(ctx->device, 4, wr, 0, NULL);
    r->post_w = w, r->post_h = h;
    return LF_SUCCESS;
}

/* The glow: the emission reduced, blurred in x, then in y (bloom.comp), for the tone-map pass's fragment reads. */
static void record_bloom(lf_renderer *r, VkCommandBuffer cmd)
{
    const lf_context *ctx = r->ctx;
    uint32_t bw = r->bloom_a.width, bh = r->bloom_a.height;
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, r->bloom);
    ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, r->post_layout, 0, 1, &r->post_set, 0, NULL);
    for (int pass = 0; pass < 3; pass++) {
        PostConsts pc = { { (int32_t)r->post_w, (int32_t)r->post_h, (int32_t)bw, (int32_t)bh }, { (float)pass, GLOW_STRENGTH } };
        ctx->vk.vkCmdPushConstants(cmd, r->post_layout, VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof pc, &pc);
        ctx->vk.vkCmdDispatch(cmd, (bw + 7) / 8, (bh + 7) / 8, 1);
        lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                              pass < 2 ? VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT : VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                              VK_ACCESS_SHADER_READ_BIT);
    }
}

/* The preset of lf_light.h for time (LF_TIME_DEFAULT: day). */
typedef struct light_preset {
    double az_deg, elev_deg, extinction;
    float sun[3], sky[3], haze[3], zenith[3];
} light_preset;

static light_preset preset_of(lf_time_of_day time)
{
    if (time == LF_TIME_NIGHT)
        return (light_preset){ LF_NIGHT_SUN_AZ_DEG, LF_NIGHT_SUN_ELEV_DEG, LF_NIGHT_EXTINCTION,
                               { LF_NIGHT_SUN_R, LF_NIGHT_SUN_G, LF_NIGHT_SUN_B }, { LF_NIGHT_SKY_R, LF_NIGHT_SKY_G, LF_NIGHT_SKY_B },
                               { LF_NIGHT_HAZE_R, LF_NIGHT_HAZE_G, LF_NIGHT_HAZE_B },
                               { LF_NIGHT_ZENITH_R, LF_NIGHT_ZENITH_G, LF_NIGHT_ZENITH_B } };
    return (light_preset){ LF_DAY_SUN_AZ_DEG, LF_DAY_SUN_ELEV_DEG, LF_DAY_EXTINCTION, { LF_DAY_SUN_R, LF_DAY_SUN_G, LF_DAY_SUN_B },
                           { LF_DAY_SKY_R, LF_DAY_SKY_G, LF_DAY_SKY_B }, { LF_DAY_HAZE_R, LF_DAY_HAZE_G, LF_DAY_HAZE_B },
                           { LF_DAY_ZENITH_R, LF_DAY_ZENITH_G, LF_DAY_ZENITH_B } };
}

/* The terrain's light (terrain_light.comp), after the surface refresh:
 * all of it on the first frame and when the sun moves, else only around
 * the tiles of the refresh whose terrain moved; then visible to the
 * fragment shaders. */
static void record_light(lf_renderer *r, VkCommandBuffer cmd, const lf_render_desc *desc, bool lava_light)
{
    const lf_context *ctx = r->ctx;
    double az = preset_of(desc->time).az_deg * M_PI / 180.0;
    float dir[2] = { (float)cos(az), (float)sin(az) };
    bool all = !r->light_ready || dir[0] != r->light_dir[0] || dir[1] != r->light_dir[1];
    uint32_t nx = r->sv.nx, ny = r->sv.ny;
    LightConsts lc = { { nx, ny, (nx + LF_TILE - 1) / LF_TILE, !r->light_ready ? 0u : all ? 2u : 1u },
                       { dir[0], dir[1], (float)r->sv.terrain->cell_m, 0 } };
    /* the refresh's writes (surface image, tile list, dispatch count) and the last frame's fragment reads of the light image */
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                          VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
    ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, r->light_pipe);
    ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, r->light_layout, 0, 1, &r->light_set, 0, NULL);
    ctx->vk.vkCmdPushConstants(cmd, r->light_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof lc, &lc);
    if (all)
        ctx->vk.vkCmdDispatch(cmd, (nx + LF_TILE - 1) / LF_TILE, (ny + LF_TILE - 1) / LF_TILE, 1);
    else
        ctx->vk.vkCmdDispatchIndirect(cmd, r->sv.tile_dispatch, r->sv.tile_dispatch_offset);
    if (lava_light) {
        /* the lava's light: gathered into blocks, blurred in x, then in y */
        uint32_t bw = r->lava_a.width, bh = r->lava_a.height;
        ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, r->lava_light_pipe);
        for (uint32_t pass = 0; pass < 3; pass++) {
            LightConsts lv = { { nx, ny, r->light_block, pass },
                               { r->sv.solidus_k, (float)LF_LAVA_THRESHOLD_M, (float)LAVA_LIGHT_CRUST_COVER, 0 } };
            ctx->vk.vkCmdPushConstants(cmd, r->light_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof lv, &lv);
            ctx->vk.vkCmdDispatch(cmd, (bw + 7) / 8, (bh + 7) / 8, 1);
            if (pass < 2)
                lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
        }
    }
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                          VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    r->light_ready = true;
    r->light_dir[0] = dir[0], r->light_dir[1] = dir[1];
}

/* The frame's LightBlock: the camera of desc for a w x h target, the
 * preset of desc->time, the lava light's gain (lava_light: on) and block. */
static void light_block(const lf_renderer *r, const lf_render_desc *desc, uint32_t w, uint32_t h, bool lava_light,
                        LightBlock *lb)
{
    memset(lb, 0, sizeof *lb);
    lf_cam_frame f;
    lf_camera_frame(&desc->camera, &f);
    light_preset ps = preset_of(desc->time);
    double aspect = (double)w / h, deg = M_PI / 180.0;
    double az = ps.az_deg * deg, el = ps.elev_deg * deg;
    for (int k = 0; k < 3; k++) {
        lb->eye[k] = (float)f.eye[k];
        lb->sun_rgb[k] = ps.sun[k];
        lb->sky_rgb[k] = ps.sky[k];
        lb->haze_rgb[k] = ps.haze[k];
        lb->zenith_rgb[k] = ps.zenith[k];
        lb->ray_x[k] = (float)(f.tan_half_fov * aspect * f.right[k]);
        lb->ray_y[k] = (float)(-f.tan_half_fov * f.up[k]);
        lb->ray_z[k] = (float)f.fwd[k];
    }
    lb->eye[3] = (float)ps.extinction;
    lb->sun[0] = (float)(cos(el) * cos(az));
    lb->sun[1] = (float)(cos(el) * sin(az));
    lb->sun[2] = (float)sin(el);
    lb->sun[3] = (float)tan(el);
    lb->sun_rgb[3] = (float)tan(LF_SUN_DISC_DEG * deg);
    lb->sky_rgb[3] = lava_light ? (float)LF_LAVA_LIGHT_GAIN : 0.0f;
    lb->haze_rgb[3] = (float)r->light_block;
}

/* The lava's edge image: cleared, then every particle of the sorted buffer
 * particles[current] splatted onto it (lava_splat.vert, .frag: additive
 * blending, in the particles' order, so the same sums every frame), between
 * the last frame's fragment reads and this frame's. */
static void record_edges(lf_renderer *r, VkCommandBuffer cmd, uint32_t current)
{
    const lf_context *ctx = r->ctx;
    uint32_t w = r->edge.width, h = r->edge.height;
    lf_cmd_image_barrier(ctx, cmd, r->edge.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL,
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo ca = {
        .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
        .imageView = r->edge.view,
        .imageLayout = VK_IMAGE_LAYOUT_GENERAL,
        .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR, .storeOp = VK_ATTACHMENT_STORE_OP_STORE,
    };
    VkRenderingInfo ri = {
        .sType = VK_STRUCTURE_TYPE_RENDERING_INFO,
        .renderArea = { { 0, 0 }, { w, h } },
        .layerCount = 1,
        .colorAttachmentCount = 1, .pColorAttachments = &ca,
    };
    r->begin_rendering(cmd, &ri);
    VkViewport vp = { 0, 0, (float)w, (float)h, 0, 1 };
    VkRect2D sc = { { 0, 0 }, { w, h } };
    ctx->vk.vkCmdSetViewport(cmd, 0, 1, &vp);
    ctx->vk.vkCmdSetScissor(cmd, 0, 1, &sc);
    /* terrain-local metres onto the image: x over [0, nx cell] to clip [-1, 1],
     * y likewise (clip -1 is row 0, the south row, as in the surface image) */
    double cell = r->sv.terrain->cell_m, sx = 2.0 / (r->sv.nx * cell), sy = 2.0 / (r->sv.ny * cell);
    PushConsts pc = { .mvp = { (float)sx, 0, 0, 0, 0, (float)sy, 0, 0, 0, 0, 1, 0, -1, -1, 0, 1 },
                      .grid = { (float)(cell / r->edge_f), 0, 0, 0 } };
    VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->splat);
    ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->layout, 0, 1, &r->set[current], 0, NULL);
    ctx->vk.vkCmdPushConstants(cmd, r->layout, vf, 0, sizeof pc, &pc);
    ctx->vk.vkCmdDrawIndirect(cmd, r->sv.draw, r->sv.draw_offset, 1, sizeof(VkDrawIndirectCommand));
    r->end_rendering(cmd);
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                          VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
}

/* Timestamp k, when profiling a snapshot (stamp: the caller's flag). */
static void stamp(lf_renderer *r, VkCommandBuffer cmd, bool on, uint32_t k)
{
    if (on)
        r->ctx->vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, r->queries, k);
}

static lf_result record(lf_renderer *r, VkCommandBuffer cmd, const lf_render_target *t, const lf_render_desc *desc,
                        VkFormat format, bool timed)
{
    lf_result res;
    const lf_sim_view *sv = &r->sv;
    uint32_t current;
    pipeset *p, *scene;
    lf_view view = desc->view;
    if (view == LF_VIEW_AUTO)
        view = sv->thermal ? LF_VIEW_TEMPERATURE : LF_VIEW_THICKNESS;
    /* only hot lava glows: the other views, and a scene without thermal effects, draw straight into the target */
    bool glow = !desc->no_glow && view == LF_VIEW_TEMPERATURE && sv->thermal;
    VkSampleCountFlagBits ns = pick_samples(r, desc->samples);
    bool ms = ns != VK_SAMPLE_COUNT_1_BIT;
    if ((res = get_pipes(r, format, false, ns, &p)) ||
        (res = ensure_attachment(r, &r->depth, &r->depth_fmt, &r->depth_s, t->width, t->height, DEPTH_FORMAT,
                                 VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, ns)))
        return res;
    scene = p;
    r->last_glow = glow;
    if (glow && ((res = get_pipes(r, format, true, ns, &scene)) || (res = ensure_post(r, t->width, t->height))))
        return res;
    if (ms && !glow &&
        (res = ensure_attachment(r, &r->msc, &r->msc_fmt, &r->msc_s, t->width, t->height, format,
                                 VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, ns)))
        return res;
    if (ms && glow &&
        ((res = ensure_attachment(r, &r->msh, &r->msh_fmt, &r->msh_s, t->width, t->height, HDR_FORMAT,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, ns)) ||
         (res = ensure_attachment(r, &r->mse, &r->mse_fmt, &r->mse_s, t->width, t->height, HDR_FORMAT,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, ns))))
        return res;
    if (timed) {
        r->ctx->vk.vkCmdResetQueryPool(cmd, r->queries, 0, N_STAMPS);
        r->ctx->vk.vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, r->queries, 0);
    }
    /* the surface image, the sorted particles and the draw count, with a
     * barrier to vertex/fragment/indirect reads (recorded by the simulation) */
    if ((res = lf_sim_view_record(r->sim, cmd, &current)))
        return res;
    stamp(r, cmd, timed, 1);
    record_light(r, cmd, desc, view == LF_VIEW_TEMPERATURE && sv->thermal);
    stamp(r, cmd, timed, 2);
    if (view != LF_VIEW_PARTICLES && r->edge_f)
        record_edges(r, cmd, current);
    stamp(r, cmd, timed, 3);

    uint32_t cols = 0, rows = hud_layout(r, desc->hud, &cols);
    if (rows) {
        /* the previous frame's HUD reads come before this write (same queue) */
        VkBufferMemoryBarrier hb = { .sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER,
                                     .srcAccessMask = VK_ACCESS_SHADER_READ_BIT, .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                     .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                     .buffer = r->hud.buf, .size = VK_WHOLE_SIZE };
        r->ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, NULL, 1, &hb, 0, NULL);
        r->ctx->vk.vkCmdUpdateBuffer(cmd, r->hud.buf, 0, (VkDeviceSize)rows * cols * sizeof(uint32_t), r->hud_text);
        hb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        hb.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        r->ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0, NULL, 1, &hb, 0, NULL);
    }

    {
        /* the frame's light: the previous frame's uniform reads come before this write (same queue) */
        LightBlock lb;
        light_block(r, desc, t->width, t->height, view == LF_VIEW_TEMPERATURE && sv->thermal, &lb);
        VkBufferMemoryBarrier bb = { .sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER,
                                     .srcAccessMask = VK_ACCESS_UNIFORM_READ_BIT, .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                     .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                     .buffer = r->light.buf, .size = VK_WHOLE_SIZE };
        VkPipelineStageFlags shaders = VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
        r->ctx->vk.vkCmdPipelineBarrier(cmd, shaders, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, NULL, 1, &bb, 0, NULL);
        r->ctx->vk.vkCmdUpdateBuffer(cmd, r->light.buf, 0, sizeof lb, &lb);
        bb.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        bb.dstAccessMask = VK_ACCESS_UNIFORM_READ_BIT;
        r->ctx->vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, shaders, 0, 0, NULL, 1, &bb, 0, NULL);
    }

    VkImage target = (VkImage)(uintptr_t)t->image;
    VkImageLayout old = (VkImageLayout)t->old_layout;
    /* whatever last touched the target (a present, a copy, the acquire's
     * semaphore wait at COLOR_ATTACHMENT_OUTPUT) before the clear */
    lf_cmd_image_barrier(r->ctx, cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, old, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, old == VK_IMAGE_LAYOUT_UNDEFINED ? 0 : VK_ACCESS_MEMORY_WRITE_BIT,
                         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    /* the depth image's contents are discarded each frame; the barrier orders
     * this frame's depth writes after the previous frame's */
    lf_cmd_image_barrier(r->ctx, cmd, r->depth.image, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                         VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                         VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                         VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                         VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                         VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);

    VkRenderingAttachmentInfo ca[2] = { {
        .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
        .imageView = (VkImageView)(uintptr_t)t->view,
        .imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
        .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR, .storeOp = VK_ATTACHMENT_STORE_OP_STORE,
        .clearValue.color.float32 = { 0.53f, 0.66f, 0.80f, 1.0f }, /* sky */
    } };
    if (glow) {
        /* the float images: the previous frame's reads (bloom, tone map) before this frame's writes; contents discarded */
        VkImage post[4] = { r->hdr.image, r->emit.image, r->bloom_a.image, r->bloom_b.image };
        for (int k = 0; k < 4; k++)
            lf_cmd_image_barrier(r->ctx, cmd, post[k], VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
                                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT,
                                 k < 2 ? VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT : VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                 k < 2 ? VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT
                                       : VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
        ca[0].imageView = r->hdr.view;
        ca[0].imageLayout = VK_IMAGE_LAYOUT_GENERAL;
        ca[1] = ca[0];
        ca[1].imageView = r->emit.view;
        ca[1].clearValue.color = (VkClearColorValue){ { 0, 0, 0, 0 } };
    }
    if (ms) {
        /* the multisampled colour, discarded each frame, resolved (averaged) into
         * the target or the float images at the end of the scene pass */
        VkImage msi[2] = { glow ? r->msh.image : r->msc.image, r->mse.image };
        VkImageView msv[2] = { glow ? r->msh.view : r->msc.view, r->mse.view };
        for (uint32_t k = 0; k < (glow ? 2u : 1u); k++) {
            lf_cmd_image_barrier(r->ctx, cmd, msi[k], VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                                 VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                                 VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                                 VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
            ca[k].resolveMode = VK_RESOLVE_MODE_AVERAGE_BIT;
            ca[k].resolveImageView = ca[k].imageView;
            ca[k].resolveImageLayout = ca[k].imageLayout;
            ca[k].imageView = msv[k];
            ca[k].imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
            ca[k].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        }
    }
    VkRenderingAttachmentInfo da = {
        .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
        .imageView = r->depth.view,
        .imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
        .loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR, .storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE,
        .clearValue.depthStencil = { 0.0f, 0 }, /* reverse Z: 0 is infinitely far */
    };
    VkRenderingInfo ri = {
        .sType = VK_STRUCTURE_TYPE_RENDERING_INFO,
        .renderArea = { { 0, 0 }, { t->width, t->height } },
        .layerCount = 1,
        .colorAttachmentCount = glow ? 2 : 1, .pColorAttachments = ca,
        .pDepthAttachment = &da,
    };
    r->begin_rendering(cmd, &ri);
    VkViewport vp = { 0, 0, (float)t->width, (float)t->height, 0, 1 };
    VkRect2D sc = { { 0, 0 }, { t->width, t->height } };
    r->ctx->vk.vkCmdSetViewport(cmd, 0, 1, &vp);
    r->ctx->vk.vkCmdSetScissor(cmd, 0, 1, &sc);

    PushConsts pc = {
        .grid = { (float)sv->terrain->cell_m, (float)LF_LAVA_THRESHOLD_M,
                  (desc->exposure > 0.0f ? desc->exposure : (float)LF_EXPOSURE_DEFAULT) *
                      (desc->time == LF_TIME_NIGHT ? (float)LF_NIGHT_EXPOSURE : 1.0f),
                  (float)view },
        .dims = { sv->nx, sv->ny, r->gx, r->gy },
        .temps = { sv->thermal ? sv->solidus_k : 0.0f, sv->ambient_k, r->zmin, r->zmax },
        .hud = { (float)t->width, (float)t->height, (float)cols, (float)rows },
    };
    lf_camera_matrix(&desc->camera, (double)t->width / t->height, pc.mvp);
    VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    r->ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->layout, 0, 1, &r->set[current], 0, NULL);
    r->ctx->vk.vkCmdPushConstants(cmd, r->layout, vf, 0, sizeof pc, &pc);
    r->ctx->vk.vkCmdBindIndexBuffer(cmd, r->index.buf, 0, VK_INDEX_TYPE_UINT32);

    r->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, scene->terrain);
    r->ctx->vk.vkCmdDrawIndexed(cmd, r->n_index, 1, 0, 0, 0);
    /* the sky at depth 0 (infinitely far): only where the terrain left the cleared depth */
    r->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, scene->sky);
    r->ctx->vk.vkCmdDraw(cmd, 3, 1, 0, 0);
    if (view == LF_VIEW_PARTICLES) {
        r->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->particles);
        r->ctx->vk.vkCmdDrawIndirect(cmd, sv->draw, sv->draw_offset, 1, sizeof(VkDrawIndirectCommand));
    } else {
        r->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, scene->lava);
        r->ctx->vk.vkCmdDrawIndexed(cmd, r->n_index, 1, 0, 0, 0);
    }
    r->end_rendering(cmd);
    stamp(r, cmd, timed, 4);
    if (glow)
        record_bloom(r, cmd);
    stamp(r, cmd, timed, 5);
    if (glow || rows) {
        /* the last pass, into the target, single-sampled and without depth:
         * the tone map (the glow path), then the HUD over what is there */
        if (!glow)
            lf_cmd_memory_barrier(r->ctx, cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                                  VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
        VkRenderingAttachmentInfo la = {
            .sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO,
            .imageView = (VkImageView)(uintptr_t)t->view,
            .imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
            .loadOp = glow ? VK_ATTACHMENT_LOAD_OP_DONT_CARE : VK_ATTACHMENT_LOAD_OP_LOAD,
            .storeOp = VK_ATTACHMENT_STORE_OP_STORE,
        };
        VkRenderingInfo li = {
            .sType = VK_STRUCTURE_TYPE_RENDERING_INFO,
            .renderArea = { { 0, 0 }, { t->width, t->height } },
            .layerCount = 1,
            .colorAttachmentCount = 1, .pColorAttachments = &la,
        };
        r->begin_rendering(cmd, &li);
        r->ctx->vk.vkCmdSetViewport(cmd, 0, 1, &vp);
        r->ctx->vk.vkCmdSetScissor(cmd, 0, 1, &sc);
        if (glow) {
            /* the haze's clock: the simulated time, wrapped so a float keeps its fraction */
            double t = fmod(lf_sim_time(r->sim), HAZE_WRAP_S);
            PostConsts pp = { { (int32_t)r->post_w, (int32_t)r->post_h, (int32_t)r->bloom_a.width, (int32_t)r->bloom_a.height },
                              { 0, GLOW_STRENGTH, desc->heat_haze, (float)t } };
            r->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->tonemap);
            r->ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->post_layout, 0, 1, &r->post_set, 0, NULL);
            r->ctx->vk.vkCmdPushConstants(cmd, r->post_layout, VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                          sizeof pp, &pp);
            r->ctx->vk.vkCmdDraw(cmd, 3, 1, 0, 0);
            if (rows) {
                r->ctx->vk.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->layout, 0, 1, &r->set[current], 0, NULL);
                r->ctx->vk.vkCmdPushConstants(cmd, r->layout, vf, 0, sizeof pc, &pc);
            }
        }
        if (rows) {
            r->ctx->vk.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->hud);
            r->ctx->vk.vkCmdDraw(cmd, 6, 1, 0, 0);
        }
        r->end_rendering(cmd);
    }
    stamp(r, cmd, timed, 6);

    VkImageLayout to = (VkImageLayout)t->new_layout;
    if (to == VK_IMAGE_LAYOUT_PRESENT_SRC_KHR)
        /* presentation waits on a semaphore: no access to make visible */
        lf_cmd_image_barrier(r->ctx, cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, to,
                             VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                             VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
    else
        lf_cmd_image_barrier(r->ctx, cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, to,
                             VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                             VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT);
    return LF_SUCCESS;
}

static lf_result check_args(lf_renderer *r, const lf_render_desc *desc, uint32_t w, uint32_t h)
{
    if (!r)
        return LF_ERROR_INVALID_ARGUMENT;
    if (!desc || w == 0 || h == 0)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "NULL render desc or a zero-sized target");
    if ((unsigned)desc->view > LF_VIEW_PARTICLES)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "unknown lf_view");
    if (!(desc->exposure >= 0.0f) || !isfinite(desc->exposure))
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "lf_render_desc.exposure: negative or not finite");
    if ((unsigned)desc->time > LF_TIME_NIGHT)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "unknown lf_render_desc.time");
    if (!(desc->heat_haze >= 0.0f && desc->heat_haze <= 16.0f))
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "lf_render_desc.heat_haze: 0 to 16 pixels");
    if (desc->samples != 0 && desc->samples != 1 && desc->samples != 4)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "lf_render_desc.samples: 0 (4), 1 or 4");
    uint32_t maxd = r->ctx->props.limits.maxImageDimension2D;
    if (w > maxd || h > maxd)
        return fail_log(r->ctx, LF_ERROR_LIMIT, "the target exceeds this device's maxImageDimension2D");
    return LF_SUCCESS;
}

lf_result lf_renderer_record(lf_renderer *r, void *cmd, const lf_render_target *target, const lf_render_desc *desc)
{
    lf_result res = check_args(r, desc, target ? target->width : 0, target ? target->height : 0);
    if (res)
        return res;
    if (!cmd || !target->image || !target->view)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "lf_renderer_record: NULL command buffer or target");
    return record(r, (VkCommandBuffer)cmd, target, desc, r->color_format, false);
}

lf_result lf_renderer_snapshot(lf_renderer *r, const lf_render_desc *desc, uint32_t width, uint32_t height, uint8_t *rgba)
{
    lf_result res = check_args(r, desc, width, height);
    if (res)
        return res;
    if (!rgba)
        return fail_log(r->ctx, LF_ERROR_INVALID_ARGUMENT, "lf_renderer_snapshot: NULL pixel buffer");
    lf_context *ctx = r->ctx;
    VkDeviceSize bytes = (VkDeviceSize)width * height * 4;
    if (!r->snap.image || r->snap.width != width || r->snap.height != height) {
        lf_image_destroy(ctx, &r->snap);
        lf_buffer_destroy(ctx, &r->readback);
        if ((res = lf_image_create(ctx, width, height, VK_FORMAT_R8G8B8A8_UNORM,
                                   VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                   VK_IMAGE_LAYOUT_UNDEFINED, &r->snap)) ||
            (res = lf_buffer_create(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true, &r->readback))) {
            lf_image_destroy(ctx, &r->snap);
            return res;
        }
    }
    VkCommandBuffer cmd;
    if ((res = lf_cmd_begin(ctx, &cmd)))
        return res;
    lf_render_target t = {
        .image = (uint64_t)(uintptr_t)r->snap.image, .view = (uint64_t)(uintptr_t)r->snap.view,
        .width = width, .height = height,
        .old_layout = VK_IMAGE_LAYOUT_UNDEFINED, .new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
    };
    bool timed = r->queries != VK_NULL_HANDLE;
    if ((res = record(r, cmd, &t, desc, VK_FORMAT_R8G8B8A8_UNORM, timed))) {
        ctx->vk.vkEndCommandBuffer(cmd);
        ctx->vk.vkFreeCommandBuffers(ctx->device, ctx->pool, 1, &cmd);
        return res;
    }
    VkBufferImageCopy copy = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 },
                               .imageExtent = { width, height, 1 } };
    ctx->vk.vkCmdCopyImageToBuffer(cmd, r->snap.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, r->readback.buf, 1, &copy);
    lf_cmd_memory_barrier(ctx, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                          VK_ACCESS_HOST_READ_BIT);
    if ((res = lf_cmd_submit_wait(ctx, cmd)))
        return res;
    memcpy(rgba, r->readback.map, (size_t)bytes); /* image row 0 is the top of the view */
    uint64_t ts[N_STAMPS];
    if (timed && ctx->vk.vkGetQueryPoolResults(ctx->device, r->queries, 0, N_STAMPS, sizeof ts, ts, sizeof ts[0],
                                               VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT) == VK_SUCCESS) {
        double ms = ctx->props.limits.timestampPeriod * 1e-6;
        r->prof.frames++;
        r->prof.glow_frames += r->last_glow;
        r->prof.surface_ms += (double)(ts[1] - ts[0]) * ms;
        r->prof.light_ms += (double)(ts[2] - ts[1]) * ms;
        r->prof.edge_ms += (double)(ts[3] - ts[2]) * ms;
        r->prof.scene_ms += (double)(ts[4] - ts[3]) * ms;
        r->prof.bloom_ms += (double)(ts[5] - ts[4]) * ms;
        r->prof.final_ms += (double)(ts[6] - ts[5]) * ms;
    }
    return LF_SUCCESS;
}

void lf_renderer_profile(const lf_renderer *r, lf_render_profile *out)
{
    if (!out)
        return;
    memset(out, 0, sizeof *out);
    if (r)
        *out = r->prof;
}

/* ---------------------------------------------------------------- map overlay */

/* The overlay image of an nx x ny map, to be filled by a copy; nx = 0: no
 * map, a 1 x 1 placeholder the shader tells from a map by its size (never
 * read), ready in the general layout. */
static lf_result overlay_image(lf_context *ctx, uint32_t nx, uint32_t ny, lf_image *img)
{
    return lf_image_create(ctx, nx ? nx : 1, nx ? ny : 1, VK_FORMAT_R32_SFLOAT,
                           VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                           nx ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_GENERAL, img);
}

/* Points both descriptor sets' binding 6 at img. */
static void bind_overlay(lf_renderer *r, const lf_image *img)
{
    VkDescriptorImageInfo oi = { VK_NULL_HANDLE, img->view, VK_IMAGE_LAYOUT_GENERAL };
    VkWriteDescriptorSet w[2];
    for (int s = 0; s < 2; s++)
        w[s] = (VkWriteDescriptorSet){ .sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->set[s], .dstBinding = 6,
                                       .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, .pImageInfo = &oi };
    r->ctx->vk.vkUpdateDescriptorSets(r->ctx->device, 2, w, 0, NULL);
}

lf_result lf_renderer_set_overlay(lf_renderer *r, const float *values, uint32_t nx, uint32_t ny)
{
    if (!r)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_context *ctx = r->ctx;
    if (values && (nx != r->sv.nx || ny != r->sv.ny)) {
        lf_log(&ctx->log, LF_LOG_ERROR, "lf_renderer_set_overlay: a %u x %u map over a %u x %u terrain", nx, ny, r->sv.nx,
               r->sv.ny);
        return LF_ERROR_INVALID_ARGUMENT;
    }
    size_t n = values ? (size_t)nx * ny : 1;
    for (size_t k = 0; values && k < n; k++)
        if (!isnan(values[k]) && !(values[k] >= 0.0f && values[k] <= 1.0f)) {
            lf_log(&ctx->log, LF_LOG_ERROR, "lf_renderer_set_overlay: value %g at column %zu, row %zu is outside [0, 1]",
                   (double)values[k], k % nx, k / nx);
            return LF_ERROR_INVALID_ARGUMENT;
        }
    lf_image img;
    lf_buffer staging = { 0 };
    VkCommandBuffer cmd;
    lf_result res = overlay_image(ctx, values ? nx : 0, ny, &img);
    if (res)
        return res;
    if (values) {
        if ((res = lf_buffer_create(ctx, n * sizeof(float), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true, &staging)))
            goto fail;
        float *dst = staging.map;
        for (size_t k = 0; k < n; k++)
            dst[k] = isnan(values[k]) ? -1.0f : values[k]; /* no value: below 0, never drawn (no NaN in the shader) */
        if ((res = lf_cmd_begin(ctx, &cmd)))
            goto fail;
        lf_cmd_image_barrier(ctx, cmd, img.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                             VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                             VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
        VkBufferImageCopy copy = { .imageSubresource = { VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1 }, .imageExtent = { nx, ny, 1 } };
        ctx->vk.vkCmdCopyBufferToImage(cmd, staging.buf, img.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        /* row 0 of the image is the south row, as in the surface image */
        lf_cmd_image_barrier(ctx, cmd, img.image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                             VK_IMAGE_LAYOUT_GENERAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                             VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
        if ((res = lf_cmd_submit_wait(ctx, cmd)))
            goto fail;
        lf_buffer_destroy(ctx, &staging);
    }
    ctx->vk.vkDeviceWaitIdle(ctx->device); /* frames in flight may still read the old image */
    bind_overlay(r, &img);
    lf_image_destroy(ctx, &r->overlay);
    r->overlay = img;
    return LF_SUCCESS;
fail:
    lf_buffer_destroy(ctx, &staging);
    lf_image_destroy(ctx, &img);
    return res;
}

/* ---------------------------------------------------------------- picking */

/* Bilinear terrain height at (x, y) metres, clamped to the texel centres. */
static double terrain_at(const lf_heightmap *hm, double x, double y)
{
    double fx = x / hm->cell_m - 0.5, fy = y / hm->cell_m - 0.5;
    fx = fx < 0 ? 0 : fx > hm->nx - 1 ? hm->nx - 1 : fx;
    fy = fy < 0 ? 0 : fy > hm->ny - 1 ? hm->ny - 1 : fy;
    int i = (int)fx, j = (int)fy;
    int i1 = i + 1 < hm->nx ? i + 1 : i, j1 = j + 1 < hm->ny ? j + 1 : j;
    double u = fx - i, v = fy - j;
    const float *z = hm->z;
    double a = z[j * hm->nx + i], b = z[j * hm->nx + i1], c = z[j1 * hm->nx + i], d = z[j1 * hm->nx + i1];
    return (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * c + u * d);
}

bool lf_renderer_pick(const lf_renderer *r, const lf_camera *cam, uint32_t width, uint32_t height, double px, double py,
                      double *x_m, double *y_m)
{
    if (!r || !cam || width == 0 || height == 0 || !isfinite(px) || !isfinite(py))
        return false;
    const lf_heightmap *hm = r->sv.terrain;
    lf_cam_frame f;
    lf_camera_frame(cam, &f);
    double aspect = (double)width / height;
    double nx = 2.0 * px / width - 1.0, ny = 2.0 * py / height - 1.0;
    double dir[3];
    for (int k = 0; k < 3; k++)
        dir[k] = f.fwd[k] + nx * f.tan_half_fov * aspect * f.right[k] - ny * f.tan_half_fov * f.up[k];
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int k = 0; k < 3; k++)
        dir[k] /= len;
    /* clip the ray to the terrain's box (slabs), then march in half cells */
    double lo[3] = { 0, 0, r->zmin - 1 }, hi[3] = { hm->nx * hm->cell_m, hm->ny * hm->cell_m, r->zmax + 1 };
    double t0 = 0, t1 = f.far_m;
    for (int k = 0; k < 3; k++) {
        if (fabs(dir[k]) < 1e-12) {
            if (f.eye[k] < lo[k] || f.eye[k] > hi[k])
                return false;
            continue;
        }
        double a = (lo[k] - f.eye[k]) / dir[k], b = (hi[k] - f.eye[k]) / dir[k];
        if (a > b) {
            double s = a;
            a = b, b = s;
        }
        t0 = fmax(t0, a);
        t1 = fmin(t1, b);
    }
    if (t0 > t1)
        return false;
    double step = 0.5 * hm->cell_m, prev = t0;
    for (double t = t0; t <= t1 + step; t += step) {
        double tt = fmin(t, t1);
        double x = f.eye[0] + tt * dir[0], y = f.eye[1] + tt * dir[1], z = f.eye[2] + tt * dir[2];
        if (z <= terrain_at(hm, x, y)) {
            double a = prev, b = tt; /* the crossing lies in [a, b]: bisect */
            for (int it = 0; it < 30; it++) {
                double m = 0.5 * (a + b);
                double mx = f.eye[0] + m * dir[0], my = f.eye[1] + m * dir[1], mz = f.eye[2] + m * dir[2];
                if (mz <= terrain_at(hm, mx, my))
                    b = m;
                else
                    a = m;
            }
            if (x_m)
                *x_m = f.eye[0] + b * dir[0];
            if (y_m)
                *y_m = f.eye[1] + b * dir[1];
            return true;
        }
        prev = tt;
        if (tt >= t1)
            break;
    }
    return false;
}
