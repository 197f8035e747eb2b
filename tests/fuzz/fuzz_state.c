/*
 * libFuzzer harness for the saved-state parser (lf_state_parse, src/io/state.c)
 * and the reads of the host section. The first input byte is a switch: odd,
 * the harness writes the right CRC-32 over the rest before parsing, so the
 * fuzzer reaches the header and section checks behind the checksum. Beyond
 * "no crash, leak or UB": every failure comes with a one-line message, and
 * every section of a parsed state lies inside the input.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "io/state.h"
#include "util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    size_t n = size - 1;
    uint8_t *p = malloc(n ? n : 1);
    if (!p)
        return 0;
    memcpy(p, data + 1, n);
    if ((data[0] & 1) && n >= 4) {
        uint32_t crc = lf_crc32_update(0xffffffffu, p, n - 4) ^ 0xffffffffu;
        for (int i = 0; i < 4; i++)
            p[n - 4 + i] = (uint8_t)(crc >> (8 * i));
    }
    lf_state_view *v = malloc(sizeof *v);
    char err[256] = "";
    if (v && lf_state_parse(p, n, v, err, sizeof err) == LF_SUCCESS) {
        for (uint32_t i = 0; i < v->n_sections; i++) {
            const lf_state_section *s = &v->sections[i];
            if (s->data < p || s->data + s->size > p + n)
                abort();
        }
        const lf_state_section *h = lf_state_find(v, LF_STATE_SECTION_HOST);
        if (h) {
            lf_state_reader r = { h->data, h->size, 0, true };
            while (r.ok)
                (void)lf_state_get_u64(&r);
        }
    } else if (v && (!err[0] || strchr(err, '\n'))) {
        abort(); /* a failure without its one line */
    }
    free(v);
    free(p);
    return 0;
}
