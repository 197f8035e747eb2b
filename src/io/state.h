/* The saved-state file format (docs/FORMATS.md, "Saved states"): a header,
 * numbered sections and a CRC-32 trailer. This part only writes and checks
 * bytes; src/sim/state.c fills the sections from a simulation and uploads
 * them into one. No GPU here, so the parser is fuzzed on its own
 * (tests/fuzz/fuzz_state.c).
 *
 * Layout, little-endian:
 *   0   char[8]  "LFSTATE" and a NUL
 *   8   u32      format version (LF_STATE_VERSION)
 *   12  u32      library version, (major << 16) | (minor << 8) | patch
 *   16  u64      scene hash (lf_scene_hash, LF_SCENE_HASH_SIMULATION)
 *   24  u64      terrain hash (the heights and grid the simulation was created on)
 *   32  f64      simulated time, s (for display)
 *   40  u32      number of sections
 *   44  u32      0
 *   48  sections, each { u32 id, u32 0, u64 size, size bytes }
 *   end u32      CRC-32 of every byte before it */
#ifndef LF_STATE_H
#define LF_STATE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include "lavaflow/lavaflow.h"

#define LF_STATE_VERSION 4u
#define LF_STATE_HEADER_BYTES 48u
#define LF_STATE_MAX_SECTIONS 64
#define LF_STATE_SECTION_HOST 1u      /* the host's part of the state (src/sim/state.c) */
#define LF_STATE_SECTION_BUFFER 0x100u /* + binding: a device buffer's bytes */

typedef struct lf_state_header {
    uint32_t version, lib_version;
    uint64_t scene_hash, terrain_hash;
    double t_s;
} lf_state_header;

typedef struct lf_state_section {
    uint32_t id;
    uint64_t size;
    const uint8_t *data; /* into the parsed bytes */
} lf_state_section;

typedef struct lf_state_view {
    lf_state_header header;
    uint32_t n_sections;
    lf_state_section sections[LF_STATE_MAX_SECTIONS];
} lf_state_view;

/* This build's library version, as the header stores it. */
uint32_t lf_state_lib_version(void);

/* Checks the bytes (magic, versions, section bounds, checksum) and fills
 * *out with views into them. On failure one line (no newline, no file
 * name) goes into err: "not a lavaflow state", "truncated ...", "checksum
 * mismatch ...". */
lf_result lf_state_parse(const void *data, size_t size, lf_state_view *out, char *err, size_t err_len);
/* The section with this id, or NULL. */
const lf_state_section *lf_state_find(const lf_state_view *v, uint32_t id);

/* A growing byte buffer that lf_state_* append to; oom is set (and stays)
 * when a growth fails. */
typedef struct lf_state_writer {
    uint8_t *p;
    size_t n, cap;
    bool oom;
    uint32_t n_sections;
    size_t section_at; /* where the open section's bytes start */
} lf_state_writer;

void lf_state_begin(lf_state_writer *w, const lf_state_header *h);
void lf_state_section_begin(lf_state_writer *w, uint32_t id); /* then lf_state_put_*, then _end */
void lf_state_section_end(lf_state_writer *w);
void lf_state_put(lf_state_writer *w, const void *data, size_t n);
/* Room for n bytes at the end, for the caller to fill before the next put
 * (NULL when the growth failed). */
uint8_t *lf_state_reserve(lf_state_writer *w, size_t n);
void lf_state_put_u32(lf_state_writer *w, uint32_t v);
void lf_state_put_u64(lf_state_writer *w, uint64_t v);
void lf_state_put_f64(lf_state_writer *w, double v);
/* Appends the checksum; LF_ERROR_OUT_OF_MEMORY if any growth failed. */
lf_result lf_state_finish(lf_state_writer *w);

/* Reads little-endian values from a section, in order; ok turns false (and
 * stays false) at the first read past its end. */
typedef struct lf_state_reader {
    const uint8_t *p;
    uint64_t n, at;
    bool ok;
} lf_state_reader;

uint32_t lf_state_get_u32(lf_state_reader *r);
uint64_t lf_state_get_u64(lf_state_reader *r);
double lf_state_get_f64(lf_state_reader *r);

#endif
