/* The pass table (src/sim/passes.def) against the shaders it names: every
 * compute shader in shaders/sim/ has exactly one row, and each row's read and write
 * lists cover the buffers its shader's source touches, so the barriers that
 * record_calls derives from them cannot miss a dependency. The shader text
 * is the independent expectation: a buffer named in code (comments
 * stripped) must be listed, and one assigned, atomically updated or stored
 * to must be listed as written. Helper functions of sim_common.glsl and
 * bbox.glsl count for the buffers they touch.
 *   test_passes SOURCE_ROOT */
#include <ctype.h>
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include "sim/passes.h"
#include "util.h"
#include "testutil.h"

typedef struct buffer_name {
    const char *glsl; /* the name sim_common.glsl declares */
    unsigned bit;
} buffer_name;

static const buffer_name buffers[] = {
    { "prm", LF_B_PARAMS },         { "st", LF_B_STATE },           { "dispatch_args", LF_B_DISPATCH },
    { "p_in", LF_B_P_IN },          { "p_out", LF_B_P_OUT },        { "keys", LF_B_KEYS },
    { "cell_count", LF_B_CELL_COUNT }, { "cell_start", LF_B_CELL_START }, { "block_sums", LF_B_BLOCK_SUMS },
    { "sorted_idx", LF_B_SORTED_IDX }, { "aux", LF_B_AUX },         { "grad", LF_B_GRAD },
    { "vel", LF_B_VEL },            { "terrain", LF_B_TERRAIN },    { "tgrad", LF_B_TGRAD },
    { "field", LF_B_FIELD },        { "deposit", LF_B_DEPOSIT },    { "tile_flag", LF_B_TILE_FLAG },
    { "tile_list", LF_B_TILE_LIST }, { "nbr", LF_B_NBR },           { "surface_img", LF_RW_IMAGE_BIT },
    { "imp_ur", LF_B_IMP_UR },      { "imp_rq", LF_B_IMP_RQ },      { "imp_pv", LF_B_IMP_PV },
    { "imp_st", LF_B_IMP_ST },      { "imp_m", LF_B_IMP_M },        { "imp_part", LF_B_IMP_PART },
    { "imp_undo", LF_B_IMP_UNDO },  { "hazard", LF_B_HAZARD },
    { "flow", LF_B_FLOW },          { "flow_img", LF_RW_IMAGE_BIT },
    { "edit_prm", LF_B_EDIT },
};

/* What the shared helpers read and write when a pass calls them. */
typedef struct helper {
    const char *call;
    uint32_t reads, writes;
} helper;

static const helper helpers[] = {
    { "FOR_NEIGHBOURS", LF_RW(STATE, CELL_START), 0 },
    { "lv_row_span", LF_RW(STATE, CELL_START), 0 },
    { "lv_empty", LF_RW(STATE, CELL_START), 0 },
    { "level_of", LF_RW(STATE), 0 },
    { "tile_texel", LF_RW(PARAMS, TILE_LIST), 0 },
    { "tile_ntx", LF_RW(PARAMS), 0 },
    { "tile_of", LF_RW(PARAMS), 0 },
    { "texel_range", LF_RW(PARAMS), 0 },
    { "viscosity_at", LF_RW(PARAMS), 0 },
    { "terrain_gradient", LF_RW(PARAMS, TGRAD), 0 },
    { "bbox_grow", 0, LF_RW(STATE) },
    { "bbox_grow_box", 0, LF_RW(STATE) },
    /* implicit.glsl */
    { "imp_reduce", 0, LF_RW(IMP_PART) },
    { "imp_sum_partials", LF_RW(STATE, IMP_PART), 0 },
    { "imp_stop", 0, LF_RW(STATE, DISPATCH) },
    { "imp_yield_factor", LF_RW(PARAMS), 0 },
    { "imp_mobility", LF_RW(PARAMS), 0 },
    { "imp_coef", LF_RW(IMP_M), 0 },
    { "imp_green_self", LF_RW(PARAMS), 0 },
    { "imp_green_pair", LF_RW(P_OUT), 0 },
    { "imp_precond", LF_RW(IMP_M), 0 },
    { "IMP_K", LF_RW(STATE, CELL_START, P_OUT, NBR), 0 },
    { "imp_green_m", LF_RW(PARAMS, P_OUT), 0 },
};

static char *read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = 0;
    fclose(f);
    return s;
}

/* Blanks // and block comments, keeping the line structure. */
static void strip_comments(char *s)
{
    for (char *p = s; *p; p++) {
        if (p[0] == '/' && p[1] == '/')
            while (*p && *p != '\n')
                *p++ = ' ';
        else if (p[0] == '/' && p[1] == '*') {
            for (; *p && !(p[0] == '*' && p[1] == '/'); p++)
                if (*p != '\n')
                    *p = ' ';
            if (*p)
                p[0] = p[1] = ' ';
        }
        if (!*p)
            break;
    }
}

static bool ident_char(char c) { return isalnum((unsigned char)c) || c == '_'; }

/* Skips a balanced [...] at p. */
static const char *skip_index(const char *p)
{
    int depth = 0;
    do {
        if (*p == '[')
            depth++;
        else if (*p == ']')
            depth--;
        p++;
    } while (*p && depth > 0);
    return p;
}

/* Whether the occurrence of a name at p (length n) in text starting at s is
 * written: assigned (after any [..] and .member), or the target of an
 * atomic or imageStore. */
static bool is_write(const char *s, const char *p, size_t n)
{
    const char *q = p + n;
    for (;;) {
        while (*q == ' ' || *q == '\t')
            q++;
        if (*q == '[')
            q = skip_index(q);
        else if (*q == '.' && ident_char(q[1])) {
            q++;
            while (ident_char(*q))
                q++;
        } else
            break;
    }
    while (*q == ' ' || *q == '\t')
        q++;
    if ((q[0] == '=' && q[1] != '=') || (strchr("+-*/|&^", q[0]) && q[0] && q[1] == '='))
        return true;
    /* atomicAdd(name..., imageStore(name... */
    const char *b = p;
    while (b > s && (b[-1] == ' ' || b[-1] == '\t'))
        b--;
    if (b > s && b[-1] == '(') {
        const char *e = b - 1, *a = e;
        while (a > s && ident_char(a[-1]))
            a--;
        if ((e - a >= 6 && !strncmp(a, "atomic", 6)) || (e - a == 10 && !strncmp(a, "imageStore", 10)))
            return true;
    }
    return false;
}

/* The buffers the source names (reads) and writes, as LF_RW bits. */
static void scan_source(const char *s, uint32_t *reads, uint32_t *writes)
{
    *reads = *writes = 0;
    for (const char *p = s; *p; p++) {
        if (!ident_char(*p) || (p > s && ident_char(p[-1])))
            continue;
        size_t n = 0;
        while (ident_char(p[n]))
            n++;
        for (size_t k = 0; k < LF_ARRAY_LEN(buffers); k++)
            if (strlen(buffers[k].glsl) == n && !strncmp(p, buffers[k].glsl, n)) {
                *reads |= 1u << buffers[k].bit;
                if (is_write(s, p, n))
                    *writes |= 1u << buffers[k].bit;
            }
        for (size_t k = 0; k < LF_ARRAY_LEN(helpers); k++)
            if (strlen(helpers[k].call) == n && !strncmp(p, helpers[k].call, n)) {
                *reads |= helpers[k].reads;
                *writes |= helpers[k].writes;
            }
        p += n - 1;
    }
}

static void print_bits(const char *what, uint32_t bits)
{
    for (size_t k = 0; k < LF_ARRAY_LEN(buffers); k++)
        if (bits & (1u << buffers[k].bit))
            fprintf(stderr, " %s%s", what, buffers[k].glsl);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_passes SOURCE_ROOT\n");
        return 1;
    }
    char path[4096];
    /* every row's shader exists and touches only what its row lists */
    for (int id = 0; id < LF_PASS_COUNT; id++) {
        const lf_pass_info *pi = &lf_pass_table[id];
        snprintf(path, sizeof path, "%s/shaders/sim/%s.comp", argv[1], pi->name);
        char *src = read_file(path);
        REQUIRE(src != NULL);
        if (!src) {
            fprintf(stderr, "%s: cannot read\n", path);
            continue;
        }
        strip_comments(src);
        uint32_t r, w;
        scan_source(src, &r, &w);
        uint32_t listed = pi->reads | pi->writes;
        REQUIRE((r & ~listed) == 0);
        REQUIRE((w & ~pi->writes) == 0);
        if ((r & ~listed) || (w & ~pi->writes)) {
            fprintf(stderr, "%s: the row misses", pi->name);
            print_bits("read ", r & ~listed);
            print_bits("write ", w & ~pi->writes);
            fprintf(stderr, "\n");
        }
        /* a pass dispatched indirectly needs a pass that sizes it */
        REQUIRE(pi->calls >= 1 && pi->seq != 0);
        printf("%-17s reads %2d, writes %2d buffers (source: %2d, %2d)\n", pi->name, __builtin_popcount(pi->reads),
               __builtin_popcount(pi->writes), __builtin_popcount(r), __builtin_popcount(w));
        free(src);
    }
    /* every shader has a row */
    snprintf(path, sizeof path, "%s/shaders/sim", argv[1]);
    DIR *d = opendir(path);
    REQUIRE(d != NULL);
    int files = 0;
    for (struct dirent *e; d && (e = readdir(d));) {
        size_t n = strlen(e->d_name);
        if (n < 6 || strcmp(e->d_name + n - 5, ".comp"))
            continue;
        files++;
        int rows = 0;
        for (int id = 0; id < LF_PASS_COUNT; id++)
            rows += strlen(lf_pass_table[id].name) == n - 5 && !strncmp(lf_pass_table[id].name, e->d_name, n - 5);
        REQUIRE(rows == 1);
        if (rows != 1)
            fprintf(stderr, "shaders/sim/%s: %d rows in src/sim/passes.def\n", e->d_name, rows);
    }
    if (d)
        closedir(d);
    REQUIRE(files == LF_PASS_COUNT);
    printf("%d passes, %d shaders\n", LF_PASS_COUNT, files);
    TEST_SUMMARY();
}
