/* lf_sim's save and restore (lavaflow.h, "save and restore"; the format in
 * src/io/state.h and docs/FORMATS.md). A state is every device buffer the
 * simulation holds (the per-particle ones up to the particles in use) plus
 * the host's part: the set parity, the time reached, the hazard sample
 * clock, the next scheduled scene action (those before it are applied), the
 * implicit solve's recorded iterations, the GPU vents and every vent's state
 * (the added ones included).
 * Loading it into a simulation created from the same scene and terrain puts
 * every byte the steps read back where it was, so the run continues bit for
 * bit. Both directions submit and wait. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io/scene.h"
#include "io/state.h"
#include "sim/sim_internal.h"

#define HOST_SECTION_VERSION 3u /* the layout of put_host, docs/FORMATS.md "Saved states" */

/* Whether a state holds buffer b: every allocated one but the transient
 * (LF_BUF_TRANSIENT: the edit parameters, the query ring). */
static bool saved(const lf_sim *sim, int b)
{
    return sim->buf[b].buf && !(lf_sim_buffer_flags(b) & LF_BUF_TRANSIENT);
}

/* What a state holds of buffer b: all of it, but of a per-particle buffer
 * only the particles in use (count_all: live, dead and new of the last step);
 * the rest is never read before a step writes it. */
static VkDeviceSize saved_bytes(const lf_sim *sim, int b, uint32_t count_all)
{
    VkDeviceSize full = lf_sim_buffer_bytes(&sim->params, b, sim->params.max_particles);
    VkDeviceSize part = lf_sim_buffer_bytes(&sim->params, b, count_all);
    return part < full ? part : full;
}

static void put_host(lf_sim *sim, lf_state_writer *w)
{
    lf_state_section_begin(w, LF_STATE_SECTION_HOST);
    lf_state_put_u32(w, HOST_SECTION_VERSION);
    lf_state_put_u32(w, (uint32_t)sim->parity);
    lf_state_put_f64(w, sim->t_reached);
    lf_state_put_u64(w, sim->hazard_k);
    lf_state_put_u32(w, sim->imp_budget);
    lf_state_put_u32(w, sim->n_gpu_vents);
    for (int g = 0; g < LF_MAX_GPU_VENTS; g++)
        lf_state_put_u32(w, (uint32_t)sim->gpu_vent_scene[g]);
    /* the vents as lf_sim_vent_state reports them, the added ones included */
    lf_state_put_u32(w, (uint32_t)sim->scene.n_vents);
    for (int v = 0; v < sim->scene.n_vents; v++) {
        const lf_vent_desc *d = &sim->scene.vents[v];
        lf_state_put_f64(w, d->x_m);
        lf_state_put_f64(w, d->y_m);
        lf_state_put_f64(w, d->radius_m);
        lf_state_put_f64(w, d->temperature_k);
        lf_state_put_f64(w, sim->vent_rate[v]);
        lf_state_put_u32(w, sim->vent_on[v]);
    }
    lf_state_put_u32(w, (uint32_t)sim->next_action); /* the actions before it are applied (in the terrain buffer) */
    lf_state_section_end(w);
}

/* The bytes of the state: the header, the host section, a section per saved
 * buffer and the checksum (lf_sim_read_state first: count_all). */
static size_t state_bytes(lf_sim *sim)
{
    lf_state_writer host;
    lf_state_begin(&host, &(lf_state_header){ 0 });
    put_host(sim, &host);
    size_t n = host.n + 4;
    free(host.p);
    for (int b = 0; b < LF_NUM_BINDINGS; b++)
        if (saved(sim, b))
            n += 16 + (size_t)saved_bytes(sim, b, sim->state.count_all);
    return n;
}

/* The state as bytes in w (malloc'd; the caller frees w->p); each buffer's
 * bytes go from the device straight into the writer's room for them. */
static lf_result build(lf_sim *sim, lf_state_writer *w)
{
    lf_state_begin(w, &(lf_state_header){ .scene_hash = sim->scene_hash, .terrain_hash = sim->terrain_hash, .t_s = sim->t_reached });
    put_host(sim, w);
    lf_result r = LF_SUCCESS;
    for (int b = 0; b < LF_NUM_BINDINGS && !r; b++) {
        if (!saved(sim, b))
            continue;
        VkDeviceSize n = saved_bytes(sim, b, sim->state.count_all);
        lf_state_section_begin(w, LF_STATE_SECTION_BUFFER + (uint32_t)b);
        uint8_t *room = lf_state_reserve(w, (size_t)n);
        if (!room)
            return LF_ERROR_OUT_OF_MEMORY;
        r = lf_sim_transfer(sim, &sim->buf[b], 0, n, room, false);
        lf_state_section_end(w);
    }
    if (r)
        return r;
    return lf_state_finish(w);
}

lf_result lf_sim_save_memory(lf_sim *sim, void *data, size_t capacity, size_t *size)
{
    if (!sim || !size)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_result r = lf_sim_read_state(sim);
    if (r)
        return r;
    /* the size needs no read-back of the buffers */
    *size = state_bytes(sim);
    if (!data)
        return LF_SUCCESS;
    if (capacity < *size) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "lf_sim_save_memory: the state needs %zu bytes, the buffer has %zu", *size, capacity);
        return LF_ERROR_LIMIT;
    }
    lf_state_writer w;
    if (!(r = build(sim, &w)))
        memcpy(data, w.p, w.n);
    free(w.p);
    return r;
}

lf_result lf_sim_save(lf_sim *sim, const char *path)
{
    if (!sim || !path)
        return LF_ERROR_INVALID_ARGUMENT;
    lf_state_writer w;
    lf_result r = lf_sim_read_state(sim);
    if (r || (r = build(sim, &w))) {
        if (!r)
            free(w.p);
        return r;
    }
    /* written under a temporary name and renamed: never a half-written state */
    char tmp[LF_PATH_MAX + 16];
    snprintf(tmp, sizeof tmp, "%s.partial", path);
    FILE *f = fopen(tmp, "wb");
    bool ok = f && fwrite(w.p, 1, w.n, f) == w.n;
    ok = f && fclose(f) == 0 && ok;
    free(w.p);
    if (!ok || rename(tmp, path) != 0) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: cannot write: %s", path, strerror(errno));
        if (f)
            remove(tmp);
        return LF_ERROR_IO;
    }
    return LF_SUCCESS;
}

/* Checks the parsed state against this simulation before anything is
 * touched, so a refused state leaves the simulation as it was. */
static lf_result check(lf_sim *sim, const lf_state_view *v, uint32_t *count_all, char *err, size_t len)
{
    if (v->header.scene_hash != sim->scene_hash)
        return lf_fail(err, len, LF_ERROR_FORMAT, "saved from another scene (scene hash %016llx, this simulation's %016llx)",
                       (unsigned long long)v->header.scene_hash, (unsigned long long)sim->scene_hash);
    if (v->header.terrain_hash != sim->terrain_hash)
        return lf_fail(err, len, LF_ERROR_FORMAT, "saved on another terrain (terrain hash %016llx, this simulation's %016llx)",
                       (unsigned long long)v->header.terrain_hash, (unsigned long long)sim->terrain_hash);
    const lf_state_section *st = lf_state_find(v, LF_STATE_SECTION_BUFFER + LF_B_STATE);
    if (!st || st->size != sizeof(SimState))
        return lf_fail(err, len, LF_ERROR_FORMAT, "no simulation state section of %zu bytes", sizeof(SimState));
    SimState s;
    memcpy(&s, st->data, sizeof s);
    if (s.count_all > sim->params.max_particles || s.count > s.count_all)
        return lf_fail(err, len, LF_ERROR_FORMAT, "%u particles, more than this simulation's max_particles (%u)", s.count_all,
                       sim->params.max_particles);
    *count_all = s.count_all;
    uint32_t n_buffers = 0;
    for (int b = 0; b < LF_NUM_BINDINGS; b++) {
        const lf_state_section *sec = lf_state_find(v, LF_STATE_SECTION_BUFFER + (uint32_t)b);
        if (!saved(sim, b)) {
            if (sec)
                return lf_fail(err, len, LF_ERROR_FORMAT, "holds buffer %d, which this simulation does not save", b);
            continue;
        }
        VkDeviceSize want = saved_bytes(sim, b, s.count_all);
        if (!sec || sec->size != want)
            return lf_fail(err, len, LF_ERROR_FORMAT, "buffer %d: %llu bytes where this simulation needs %llu", b,
                           sec ? (unsigned long long)sec->size : 0ull, (unsigned long long)want);
        n_buffers++;
    }
    if (!lf_state_find(v, LF_STATE_SECTION_HOST))
        return lf_fail(err, len, LF_ERROR_FORMAT, "no host section");
    if (v->n_sections != n_buffers + 1)
        return lf_fail(err, len, LF_ERROR_FORMAT, "%u sections where this simulation has %u", v->n_sections, n_buffers + 1);
    return LF_SUCCESS;
}

static lf_result read_host(lf_sim *sim, const lf_state_section *sec, char *err, size_t len)
{
    lf_state_reader r = { sec->data, sec->size, 0, true };
    uint32_t version = lf_state_get_u32(&r);
    uint32_t parity = lf_state_get_u32(&r);
    double t_reached = lf_state_get_f64(&r);
    uint64_t hazard_k = lf_state_get_u64(&r);
    uint32_t budget = lf_state_get_u32(&r);
    uint32_t n_gpu = lf_state_get_u32(&r);
    int gpu_scene[LF_MAX_GPU_VENTS];
    for (int g = 0; g < LF_MAX_GPU_VENTS; g++)
        gpu_scene[g] = (int)lf_state_get_u32(&r);
    uint32_t n_vents = lf_state_get_u32(&r);
    if (!r.ok || version != HOST_SECTION_VERSION || parity > 1 || n_gpu > LF_MAX_GPU_VENTS || budget < 1 ||
        budget > sim->params.imp_max_iter)
        return lf_fail(err, len, LF_ERROR_FORMAT, "the host section is malformed");
    if (n_vents < (uint32_t)sim->scene.n_vents || n_vents > sim->max_vents)
        return lf_fail(err, len, LF_ERROR_FORMAT, "%u vents; this simulation has %d and room for %u (lf_sim_desc.max_vents)", n_vents,
                       sim->scene.n_vents, sim->max_vents);
    double vent[LF_MAX_VENTS][5];
    uint32_t on[LF_MAX_VENTS];
    for (uint32_t v = 0; v < n_vents; v++) {
        for (int k = 0; k < 5; k++)
            vent[v][k] = lf_state_get_f64(&r);
        on[v] = lf_state_get_u32(&r);
    }
    uint32_t next_action = lf_state_get_u32(&r);
    if (!r.ok || r.at != r.n || next_action > (uint32_t)sim->n_actions)
        return lf_fail(err, len, LF_ERROR_FORMAT, "the host section is malformed");
    sim->parity = (int)parity;
    sim->t_reached = t_reached;
    sim->hazard_k = hazard_k;
    sim->next_action = (int)next_action;
    sim->imp_budget = budget;
    sim->n_gpu_vents = n_gpu;
    memcpy(sim->gpu_vent_scene, gpu_scene, sizeof gpu_scene);
    for (uint32_t v = (uint32_t)sim->scene.n_vents; v < n_vents; v++)
        lf_sim_init_added_vent(sim, (int)v);
    sim->scene.n_vents = (int)n_vents;
    for (uint32_t v = 0; v < n_vents; v++) {
        lf_vent_desc *d = &sim->scene.vents[v];
        d->x_m = vent[v][0], d->y_m = vent[v][1], d->radius_m = vent[v][2], d->temperature_k = vent[v][3];
        sim->vent_rate[v] = vent[v][4];
        sim->vent_on[v] = on[v] != 0;
    }
    return LF_SUCCESS;
}

/* name: the file's, or "lf_sim_load_memory", which starts the error line */
static lf_result load(lf_sim *sim, const void *data, size_t size, const char *name)
{
    char err[256];
    lf_state_view *v = malloc(sizeof *v);
    if (!v)
        return LF_ERROR_OUT_OF_MEMORY;
    uint32_t count_all = 0;
    lf_result r = lf_state_parse(data, size, v, err, sizeof err);
    if (!r)
        r = check(sim, v, &count_all, err, sizeof err);
    if (!r)
        r = read_host(sim, lf_state_find(v, LF_STATE_SECTION_HOST), err, sizeof err);
    if (r) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: %s", name, err);
        free(v);
        return r;
    }
    /* From here the simulation takes the state's values. */
    for (int b = 0; b < LF_NUM_BINDINGS && !r; b++) {
        const lf_state_section *sec = lf_state_find(v, LF_STATE_SECTION_BUFFER + (uint32_t)b);
        if (sec && sec->size)
            r = lf_sim_transfer(sim, &sim->buf[b], 0, sec->size, (void *)sec->data, true);
        if (b == LF_B_PARAMS) /* the host's copy: check() saw the section is one SimParams */
            memcpy(&sim->params, sec->data, sizeof sim->params);
    }
    free(v);
    if (!r)
        r = lf_sim_read_state(sim);
    if (!r)
        r = lf_sim_record_batch_steps(sim);
    if (!r && sim->surface.image)
        r = lf_sim_surface_reset(sim);
    sim->refreshed = false;
    sim->surface_fresh = false;
    sim->field_fresh = false;
    return r;
}

lf_result lf_sim_load_memory(lf_sim *sim, const void *data, size_t size)
{
    if (!sim || (!data && size))
        return LF_ERROR_INVALID_ARGUMENT;
    return load(sim, data, size, "lf_sim_load_memory");
}

lf_result lf_sim_load(lf_sim *sim, const char *path)
{
    if (!sim || !path)
        return LF_ERROR_INVALID_ARGUMENT;
    FILE *f = fopen(path, "rb");
    if (!f) {
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: cannot open: %s", path, strerror(errno));
        return LF_ERROR_IO;
    }
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n == cap) {
            size_t c = cap ? 2 * cap : 1u << 20;
            char *p = realloc(buf, c);
            if (!p) {
                free(buf);
                fclose(f);
                return LF_ERROR_OUT_OF_MEMORY;
            }
            buf = p;
            cap = c;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    bool bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        lf_log(&sim->ctx->log, LF_LOG_ERROR, "%s: read error", path);
        return LF_ERROR_IO;
    }
    lf_result r = load(sim, buf, n, path);
    free(buf);
    return r;
}
