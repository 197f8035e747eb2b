/* Internals of lf_sim, shared by its parts and with the tests (GPU pass vs
 * CPU reference) and the benchmark: run any list of passes on uploaded
 * inputs, read any buffer.
 *
 * The parts of lf_sim, one concern each:
 *   graph.c      the pass sequences, barriers and recording
 *   params.c     the scene as GPU parameters and vents, the NODATA fill
 *   resources.c  buffers, pipelines, transfers, creation and destruction
 *   advance.c    the batches and the advance scheduler
 *   readback.c   the output refresh, reads and reports
 *   state.c      save and restore
 *   frame.c      the drop-in path: recording into a host's command buffer
 *   edit.c       terrain edits, recorded into a host's command buffer */
#ifndef LF_SIM_INTERNAL_H
#define LF_SIM_INTERNAL_H

#include "vk/vk.h"
#include "sim/passes.h"

/* dispatches in one step, every effect on, the implicit solve's iterations
 * included (imp_iter and imp_scalar, one each per iteration) */
#define LF_MAX_STEP_CALLS (32 + 2 * LF_MAX_IMPLICIT_ITERATIONS)

/* Bytes of one slot of the query ring (lf_shared.h, LF_B_QUERY). */
#define LF_QUERY_SLOT_BYTES ((VkDeviceSize)LF_QUERY_SLOT_FLOATS * 4)

/* src/sim/buffers.def flags */
#define LF_BUF_INDIRECT 1u /* indirect arguments */
#define LF_BUF_HOST 2u     /* host-mapped */
#define LF_BUF_SOLIDIFY 4u /* allocated only with the solidify effect */
#define LF_BUF_IMPLICIT 8u /* allocated only with the implicit integrator */
#define LF_BUF_HAZARD 16u  /* allocated only with hazard outputs */
#define LF_BUF_TRANSIENT 32u /* a recording's parameters or results, read by no step: not in saved states */

/* Scheduled scene actions (src/sim/advance.c): lf_sim_advance_to stops at
 * each one's time and applies it there. */
typedef enum lf_action_kind {
    LF_ACTION_TERRAIN_EDIT, /* scene.edits[index] */
    LF_ACTION_VENT_CHANGE,  /* scene.vent_changes[index] */
} lf_action_kind;

typedef struct lf_action {
    double t_s;
    lf_action_kind kind;
    int index;
} lf_action;

/* One dispatch of a pass, with its push-constant argument. */
typedef struct lf_pass_call {
    lf_pass_id id;
    uint32_t arg;
} lf_pass_call;

struct lf_sim {
    lf_context *ctx;
    lf_scene scene;
    lf_heightmap terrain; /* owned copy; NODATA filled */
    SimParams params;
    uint32_t n_gpu_vents;
    uint32_t query_slots;     /* lf_sim_desc.frames_in_flight */
    uint32_t max_vents;       /* lf_sim_desc.max_vents, resolved: scene vents and added ones */
    bool vent_on[LF_MAX_VENTS]; /* lf_vent_state.on, per vent */
    double vent_rate[LF_MAX_VENTS]; /* lf_vent_state.rate_m3s, per vent (< 0: its schedule) */
    int gpu_vent_scene[LF_MAX_GPU_VENTS]; /* GPU vent -> scene vent (-1: the initial lava) */
    Particle *init_p;         /* the initial lava's particles until creation uploads them (NULL: none) */
    uint32_t init_n;          /* their count */
    double init_v0;           /* their volume each */
    double init_box[4];       /* their box: x0, y0, x1, y1 */

    lf_buffer buf[LF_NUM_BINDINGS]; /* buf[LF_B_P_IN] and buf[LF_B_P_OUT] are particle buffers A and B */
    lf_buffer staging;
    VkDescriptorSetLayout dsl;
    VkPipelineLayout layout;
    VkPipeline pipe[LF_PASS_COUNT];
    VkDescriptorPool dpool;
    VkDescriptorSet set[2];   /* set[s]: P_IN = buffer s, P_OUT = buffer 1 - s */
    VkDescriptorSetLayout surface_dsl; /* set 1: the surface and flow images (surface pass only) */
    VkDescriptorSet surface_set;
    lf_image surface;         /* created on first use (src/sim/frame.c) */
    lf_image flow;            /* the flow image, created with the surface image */
    lf_pass_call step[LF_MAX_STEP_CALLS]; /* one step, built from the effects (lf_sim_build_step) */
    int n_step;
    lf_pass_call bstep[LF_MAX_STEP_CALLS]; /* the batches' step: the implicit solve's iterations cut to imp_budget */
    int n_bstep;
    uint32_t imp_budget;      /* implicit: iterations recorded per step in the batches (<= imp_max_iter) */
    bool narrow_barriers;     /* barriers from the table's read/write lists (else one after every dispatch) */
    bool profile;             /* batches write a timestamp before the step and after each pass */
    VkQueryPool queries;      /* batch_steps * (n_step + 1) timestamps (n_bstep <= n_step) */
    double prof_ns[LF_PASS_COUNT];     /* GPU time per pass, summed over active steps */
    uint64_t prof_calls[LF_PASS_COUNT]; /* its dispatches recorded in those steps */
    uint32_t prof_step0;      /* state.steps at creation or lf_sim_profile_reset */
    VkCommandBuffer batch[2]; /* pre-recorded batches starting on set[s] */
    uint32_t batch_steps;
    int parity;               /* the set the next step uses */

    SimState state;           /* as of the last read-back */
    bool refreshed;           /* particles/field below match the state */
    uint64_t hazard_k;        /* hazard outputs: the next sample is at hazard_k * hazard.interval_s */
    lf_action *actions;       /* the scene's timed actions, sorted by time, then kind, then index */
    int n_actions;
    int next_action;          /* the first not yet applied */
    bool surface_fresh;       /* as recorded: the surface image and sorted particles match the state */
    bool field_fresh;         /* as recorded: the field (and flow) match the state (the last refresh's) */
    uint32_t query_n[LF_MAX_QUERY_SLOTS]; /* points of the last query recorded per ring slot */
    float query_xy[2 * LF_MAX_QUERY_POINTS]; /* the points of the query being recorded, as floats */
    Particle *host_p;
    float *host_hl;           /* (h, l) per particle from the refresh */
    float *host_field;
    double t_reached;         /* the latest time lf_sim_advance_to reached, as asked (saved with the state) */
    uint64_t scene_hash;      /* lf_scene_hash (LF_SCENE_HASH_SIMULATION) and */
    uint64_t terrain_hash;    /* lf_heightmap_hash at creation: what a saved state must match */
};


/* Records calls[0..n) into cmd with a barrier after each, on set s; mode is
 * the push constant's LF_MODE_* (lf_shared.h). */
void lf_sim_record(lf_sim *sim, VkCommandBuffer cmd, int s, const lf_pass_call *calls, int n, uint32_t mode);
/* lf_sim_record, with query0 >= 0: a timestamp into sim->queries before the
 * first call (query0) and after each one (graph.c). */
void lf_sim_record_timed(lf_sim *sim, VkCommandBuffer cmd, int s, const lf_pass_call *calls, int n, uint32_t mode, int query0);
/* Records one full simulation step on set s. */
void lf_sim_record_step(lf_sim *sim, VkCommandBuffer cmd, int s);
/* One-shot: runs the passes on set[parity] and waits. */
lf_result lf_sim_run(lf_sim *sim, const lf_pass_call *calls, int n, uint32_t mode);

/* The pass sequences, built from the pass table (src/sim/passes.def) for the
 * effects in p; each returns its number of calls (at most
 * LF_MAX_STEP_CALLS). The sort starts every step and refresh; a step is the
 * sort and the step's passes; the refresh (LF_MODE_REFRESH, after the sort) writes
 * thickness into scratch, the active tiles, the field and, when `drawn`, the
 * surface image. */
int lf_sim_build_sort(const SimParams *p, lf_pass_call *out);
int lf_sim_build_step(const SimParams *p, lf_pass_call *out);
/* lf_sim_build_step with the implicit solve's iterations cut to iters (the batches'). */
int lf_sim_build_step_iters(const SimParams *p, uint32_t iters, lf_pass_call *out);
int lf_sim_build_refresh(const SimParams *p, bool drawn, lf_pass_call *out);
/* A terrain edit's calls (LF_SEQ_EDIT rows, in every scene). */
int lf_sim_build_edit(const SimParams *p, lf_pass_call *out);
/* Records the output refresh (sort, the refresh calls, and the surface pass
 * once the image exists) and flips the parity. */
void lf_sim_record_refresh(lf_sim *sim, VkCommandBuffer cmd);
/* Active-tile grid size (LF_TILE x LF_TILE texels per tile). */
uint32_t lf_sim_tiles(const SimParams *p);
/* Creates the pass's pipeline if it has none (passes of unused effects have none). */
lf_result lf_sim_create_pipeline(lf_sim *sim, lf_pass_id id);
lf_result lf_sim_upload(lf_sim *sim, int binding, VkDeviceSize offset, VkDeviceSize size, const void *src);
lf_result lf_sim_download(lf_sim *sim, int binding, VkDeviceSize offset, VkDeviceSize size, void *dst);
/* Reads SimState into sim->state. */
lf_result lf_sim_read_state(lf_sim *sim);
/* params.c: fills sim->params and the GPU vents from sim->scene and sim->terrain. */
lf_result lf_sim_setup_params(lf_sim *sim);
/* The initial lava's particles (sim->init_p) from the thickness grid given,
 * or (NULL) the scene's [initial] thickness file. */
lf_result lf_sim_initial_particles(lf_sim *sim, const lf_heightmap *given);
/* params.c: fills NODATA holes by repeated averaging of valid neighbours
 * (LF_ERROR_FORMAT when every cell is NODATA). */
lf_result lf_sim_fill_nodata(lf_heightmap *hm);
/* advance.c: the scene's timed actions (its [edit] and [vent_change] sections), sorted by time. */
lf_result lf_sim_build_actions(lf_sim *sim);
/* edit.c: the GPU form of an edit, its texel box clipped to the terrain;
 * false when the edit is invalid (*why says so) or its box is empty (*why NULL). */
bool lf_sim_edit_gpu(const SimParams *p, const lf_terrain_edit *e, LfEdit *out, const char **why);
/* advance.c: allocates and records the two pre-recorded batches of steps;
 * _steps records them again with the step cut to sim->imp_budget iterations. */
lf_result lf_sim_record_batches(lf_sim *sim);
lf_result lf_sim_record_batch_steps(lf_sim *sim);
/* resources.c: the bytes of binding b's buffer (src/sim/buffers.def) for a
 * particle capacity np, whether or not its effect allocates it, and its
 * LF_BUF_* flags. */
VkDeviceSize lf_sim_buffer_bytes(const SimParams *p, int b, VkDeviceSize np);
uint32_t lf_sim_buffer_flags(int b);
/* resources.c: host <-> buffer copy, direct for mapped buffers, else chunked
 * through the staging buffer (submits and waits). */
lf_result lf_sim_transfer(lf_sim *sim, lf_buffer *b, VkDeviceSize offset, VkDeviceSize size, void *host, bool up);
/* params.c: lf_sim_record_vent into a command buffer of its own, submitted
 * and waited for (lf_sim_set_vent_position, the scene's [vent_change]s). */
lf_result lf_sim_vent_change(lf_sim *sim, int vent, const lf_vent_state *state);
/* params.c: scene vent v as lf_sim_record_add_vent adds it (no schedule of its own). */
void lf_sim_init_added_vent(lf_sim *sim, int v);
/* readback.c: the counters of lf_sim_poll from a SimState. */
void lf_sim_stats_from_state(const lf_sim *sim, const SimState *st, lf_stats *stats);
/* frame.c: the next refresh rewrites every tile of the surface image. */
lf_result lf_sim_surface_reset(lf_sim *sim);
/* The buffer bound at `binding` for set s (P_IN/P_OUT depend on s). */
lf_buffer *lf_sim_binding_buffer(lf_sim *sim, int binding, int s);

#endif
