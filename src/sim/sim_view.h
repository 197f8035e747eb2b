/* What the built-in renderer (src/render) reads of a simulation: the
 * buffers it binds, the draw arguments, the terrain and the scene values its
 * shaders shade with, and the recording of the surface refresh. The renderer
 * sees the simulation only through this, never through struct lf_sim. */
#ifndef LF_SIM_VIEW_H
#define LF_SIM_VIEW_H

#include "vk/vk.h"

typedef struct lf_sim_view {
    lf_context *ctx;
    const lf_heightmap *terrain; /* the simulated terrain (NODATA filled), valid while the sim lives */
    uint32_t nx, ny;             /* surface image size in texels */
    VkImageView surface;         /* the surface image (lf_sim_surface), GENERAL layout */
    VkImageView flow;            /* the flow image (lf_surface_info.flow_view), GENERAL layout */
    VkBuffer particles[2];       /* the two particle buffers: one holds the current, sorted particles */
    VkBuffer draw;               /* a VkDrawIndirectCommand, one vertex per particle */
    VkDeviceSize draw_offset;
    VkBuffer state;              /* the simulation's SimState (its clock t), a storage buffer */
    /* the tiles (LF_TILE x LF_TILE texels, index ty * ceil(nx / LF_TILE) + tx)
     * the last surface refresh rewrote: the only ones whose texels can have
     * changed since the one before */
    VkBuffer tile_list;          /* uint per listed tile */
    VkBuffer tile_dispatch;      /* a VkDispatchIndirectCommand: (listed tiles, 1, 1) */
    VkDeviceSize tile_dispatch_offset;
    bool thermal;                /* the thermal effect is on */
    float solidus_k, ambient_k;
} lf_sim_view;

/* The context and the simulated terrain, with no side effect. */
lf_context *lf_sim_context(const lf_sim *sim);
const lf_heightmap *lf_sim_terrain(const lf_sim *sim);

/* Fills *out; creates the surface image on first use (as lf_sim_surface). */
lf_result lf_sim_view_get(lf_sim *sim, lf_sim_view *out);

/* Records the surface refresh and the barrier towards vertex, fragment and
 * indirect reads (as lf_sim_record_surface). *current is the index into
 * particles[] of the buffer that holds the sorted particles once the
 * recorded work has run. */
lf_result lf_sim_view_record(lf_sim *sim, VkCommandBuffer cmd, uint32_t *current);

#endif
