/* Writes lf_buffers.glsl, the simulation passes' buffers as GLSL: the
 * LF_B_* binding numbers, LF_NUM_BINDINGS and one std430 block per row of
 * src/sim/buffers.def, so a buffer is declared once, in its row.
 * sim_common.glsl includes the file after lf_shared.h, whose structs the
 * blocks hold. The numbers are lf_shared.h's enum over the same rows, the
 * ones the C side binds.
 *
 *   gen_buffers OUTPUT */
#include <ctype.h>
#include <stdio.h>
#include <string.h>
#include "lf_shared.h"

typedef struct buffer_row {
    const char *id;         /* LF_B_<id> */
    int binding;
    const char *type;       /* the block's member: type and name, */
    const char *member;     /* "[]" ending an array */
    const char *qualifiers; /* "readonly", "coherent" or "" */
} buffer_row;

static const buffer_row rows[] = {
#define LF_BUFFER(ID, name, bytes, flags, type, member, qualifiers) { #ID, LF_B_##ID, #type, #member, qualifiers },
#include "sim/buffers.def"
#undef LF_BUFFER
};

/* The block's name from the ID: CELL_COUNT -> CellCountBuf. */
static void block_name(const char *id, char *out, size_t size)
{
    size_t n = 0;
    int word_start = 1;
    for (const char *c = id; *c && n + 4 < size; c++) {
        if (*c == '_') {
            word_start = 1;
            continue;
        }
        out[n++] = (char)(word_start ? toupper((unsigned char)*c) : tolower((unsigned char)*c));
        word_start = 0;
    }
    memcpy(out + n, "Buf", 4);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gen_buffers OUTPUT\n");
        return 2;
    }
    FILE *f = fopen(argv[1], "w");
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    const int n = (int)(sizeof rows / sizeof rows[0]);
    fprintf(f, "// Generated from src/sim/buffers.def by shaders/gen_buffers.c: edit the rows there.\n"
               "#ifndef LF_BUFFERS_GLSL\n#define LF_BUFFERS_GLSL\n\n");
    for (int k = 0; k < n; k++)
        fprintf(f, "#define LF_B_%s %d\n", rows[k].id, rows[k].binding);
    fprintf(f, "#define LF_NUM_BINDINGS %d\n\n", (int)LF_NUM_BINDINGS);
    for (int k = 0; k < n; k++) {
        char block[64];
        block_name(rows[k].id, block, sizeof block);
        fprintf(f, "layout(std430, binding = LF_B_%s) %s%sbuffer %s { %s %s; };\n", rows[k].id, rows[k].qualifiers,
                rows[k].qualifiers[0] ? " " : "", block, rows[k].type, rows[k].member);
    }
    fprintf(f, "\n#endif\n");
    return fclose(f) == 0 ? 0 : 1;
}
