/* The saved-state file format: writer and checked parser (src/io/state.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io/state.h"
#include "util.h"

static const char magic[8] = { 'L', 'F', 'S', 'T', 'A', 'T', 'E', '\0' };

uint32_t lf_state_lib_version(void)
{
    return ((uint32_t)LF_VERSION_MAJOR << 16) | ((uint32_t)LF_VERSION_MINOR << 8) | (uint32_t)LF_VERSION_PATCH;
}

/* ---------------------------------------------------------------- writing */

static uint8_t *grow(lf_state_writer *w, size_t n)
{
    if (w->oom)
        return NULL;
    if (w->n + n > w->cap) {
        size_t cap = w->cap ? w->cap : 4096;
        while (cap < w->n + n)
            cap *= 2;
        uint8_t *p = realloc(w->p, cap);
        if (!p) {
            w->oom = true;
            return NULL;
        }
        w->p = p;
        w->cap = cap;
    }
    uint8_t *at = w->p + w->n;
    w->n += n;
    return at;
}

static void le(uint8_t *p, uint64_t v, int bytes)
{
    for (int i = 0; i < bytes; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

uint8_t *lf_state_reserve(lf_state_writer *w, size_t n)
{
    return grow(w, n);
}

void lf_state_put(lf_state_writer *w, const void *data, size_t n)
{
    uint8_t *p = grow(w, n);
    if (p && n)
        memcpy(p, data, n);
}

void lf_state_put_u32(lf_state_writer *w, uint32_t v)
{
    uint8_t *p = grow(w, 4);
    if (p)
        le(p, v, 4);
}

void lf_state_put_u64(lf_state_writer *w, uint64_t v)
{
    uint8_t *p = grow(w, 8);
    if (p)
        le(p, v, 8);
}

void lf_state_put_f64(lf_state_writer *w, double v)
{
    uint64_t b;
    memcpy(&b, &v, 8);
    lf_state_put_u64(w, b);
}

void lf_state_begin(lf_state_writer *w, const lf_state_header *h)
{
    memset(w, 0, sizeof *w);
    lf_state_put(w, magic, sizeof magic);
    lf_state_put_u32(w, LF_STATE_VERSION);
    lf_state_put_u32(w, lf_state_lib_version());
    lf_state_put_u64(w, h->scene_hash);
    lf_state_put_u64(w, h->terrain_hash);
    lf_state_put_f64(w, h->t_s);
    lf_state_put_u32(w, 0); /* the section count, set by lf_state_finish */
    lf_state_put_u32(w, 0);
}

void lf_state_section_begin(lf_state_writer *w, uint32_t id)
{
    lf_state_put_u32(w, id);
    lf_state_put_u32(w, 0);
    lf_state_put_u64(w, 0);
    w->section_at = w->n; /* its size is patched in by _end */
    w->n_sections++;
}

void lf_state_section_end(lf_state_writer *w)
{
    if (!w->oom)
        le(w->p + w->section_at - 8, (uint64_t)(w->n - w->section_at), 8);
}

lf_result lf_state_finish(lf_state_writer *w)
{
    if (!w->oom)
        le(w->p + 40, w->n_sections, 4);
    uint32_t crc = w->oom ? 0 : lf_crc32_update(0xffffffffu, w->p, w->n) ^ 0xffffffffu;
    lf_state_put_u32(w, crc);
    return w->oom ? LF_ERROR_OUT_OF_MEMORY : LF_SUCCESS;
}

/* ---------------------------------------------------------------- reading */

static uint64_t get_le(const uint8_t *p, int bytes)
{
    uint64_t v = 0;
    for (int i = 0; i < bytes; i++)
        v |= (uint64_t)p[i] << (8 * i);
    return v;
}

uint32_t lf_state_get_u32(lf_state_reader *r)
{
    if (!r->ok || r->n - r->at < 4) {
        r->ok = false;
        return 0;
    }
    r->at += 4;
    return (uint32_t)get_le(r->p + r->at - 4, 4);
}

uint64_t lf_state_get_u64(lf_state_reader *r)
{
    if (!r->ok || r->n - r->at < 8) {
        r->ok = false;
        return 0;
    }
    r->at += 8;
    return get_le(r->p + r->at - 8, 8);
}

double lf_state_get_f64(lf_state_reader *r)
{
    uint64_t b = lf_state_get_u64(r);
    double v;
    memcpy(&v, &b, 8);
    return v;
}

lf_result lf_state_parse(const void *data, size_t size, lf_state_view *out, char *err, size_t err_len)
{
    const uint8_t *p = data;
    memset(out, 0, sizeof *out);
    if (!p || size < sizeof magic || memcmp(p, magic, sizeof magic))
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "not a lavaflow state (no LFSTATE header)");
    if (size < LF_STATE_HEADER_BYTES + 4)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "truncated: %zu bytes, shorter than the header", size);
    lf_state_header *h = &out->header;
    h->version = (uint32_t)get_le(p + 8, 4);
    h->lib_version = (uint32_t)get_le(p + 12, 4);
    if (h->version != LF_STATE_VERSION)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "state format version %u; this build reads version %u", h->version,
                       LF_STATE_VERSION);
    uint32_t stored = (uint32_t)get_le(p + size - 4, 4);
    uint32_t crc = lf_crc32_update(0xffffffffu, p, size - 4) ^ 0xffffffffu;
    if (crc != stored)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "checksum mismatch (stored %08x, computed %08x): truncated or corrupted",
                       stored, crc);
    if (h->lib_version != lf_state_lib_version())
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "saved by lavaflow %u.%u.%u; this is %d.%d.%d", h->lib_version >> 16,
                       (h->lib_version >> 8) & 0xff, h->lib_version & 0xff, LF_VERSION_MAJOR, LF_VERSION_MINOR, LF_VERSION_PATCH);
    h->scene_hash = get_le(p + 16, 8);
    h->terrain_hash = get_le(p + 24, 8);
    uint64_t tb = get_le(p + 32, 8);
    memcpy(&h->t_s, &tb, 8);
    uint32_t n = (uint32_t)get_le(p + 40, 4);
    if (n > LF_STATE_MAX_SECTIONS)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%u sections, more than %d", n, LF_STATE_MAX_SECTIONS);
    size_t at = LF_STATE_HEADER_BYTES, end = size - 4;
    for (uint32_t i = 0; i < n; i++) {
        if (end - at < 16)
            return lf_fail(err, err_len, LF_ERROR_FORMAT, "section %u of %u: its header runs past the end", i + 1, n);
        lf_state_section *s = &out->sections[i];
        s->id = (uint32_t)get_le(p + at, 4);
        s->size = get_le(p + at + 8, 8);
        at += 16;
        if (s->size > end - at)
            return lf_fail(err, err_len, LF_ERROR_FORMAT, "section %u of %u: %llu bytes run past the end", i + 1, n,
                           (unsigned long long)s->size);
        for (uint32_t j = 0; j < i; j++)
            if (out->sections[j].id == s->id)
                return lf_fail(err, err_len, LF_ERROR_FORMAT, "section id %#x appears twice", s->id);
        s->data = p + at;
        at += (size_t)s->size;
    }
    if (at != end)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%zu bytes after the last section", end - at);
    out->n_sections = n;
    return LF_SUCCESS;
}

const lf_state_section *lf_state_find(const lf_state_view *v, uint32_t id)
{
    for (uint32_t i = 0; i < v->n_sections; i++)
        if (v->sections[i].id == id)
            return &v->sections[i];
    return NULL;
}
