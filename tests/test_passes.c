/* The pass table (src/sim/passes.def) against the SPIR-V the library embeds
 * (lf_pass_table[id].spv): every compute shader in shaders/sim/ has exactly
 * one row, and each row's read and write lists are exactly what its module
 * does to each binding, as tests/spirv_access.c reflects it (loads, stores,
 * atomics and image reads and writes, through access chains and helper
 * functions). The barriers that record_calls derives from the lists use
 * writes and reads | writes, so those are the two sets compared:
 *   - a binding the module writes must be listed as written;
 *   - a binding it reads must be listed (as read, or written: a write may
 *     also read);
 *   - a binding listed as written must be written, and one listed at all
 *     must be touched (a wider list only costs barriers, but it is a list
 *     that says something the shader does not do).
 *
 *   test_passes SOURCE_ROOT
 * The two planted defects, each for a should_fail test: the guard run on a
 * wrong row must report exactly that defect, and only then exits 1 (any
 * other outcome, a plant naming no listed write included, exits 0 so the
 * should_fail test fails and says why):
 *   test_passes SOURCE_ROOT --plant-missing-write PASS:BUFFER
 *       the table with BUFFER dropped from PASS's writes
 *   test_passes SOURCE_ROOT --helper-write-row
 *       tests/data/helper_write.comp, which writes aux in a helper
 *       function, against a row that does not list aux */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include "sim/passes.h"
#include "spirv_access.h"
#include "util.h"
#include "testutil.h"
#include "access_kinds.spv.h" /* lf_spv_test_<name>, built from tests/data/<name>.comp */
#include "helper_write.spv.h"

typedef struct buffer_name {
    const char *id; /* as LF_RW names it */
    unsigned bit;
} buffer_name;

/* From src/sim/buffers.def, one row per binding of set 0, and the surface image (set 1). */
static const buffer_name buffers[] = {
#define LF_BUFFER(ID, name, bytes, flags, type, member, qualifiers) { #ID, LF_B_##ID },
#include "sim/buffers.def"
#undef LF_BUFFER
    { "IMAGE", LF_RW_IMAGE_BIT },
};
#define N_SET0 ((unsigned)LF_ARRAY_LEN(buffers) - 1u)

static const char *bit_name(unsigned bit)
{
    for (size_t k = 0; k < LF_ARRAY_LEN(buffers); k++)
        if (buffers[k].bit == bit)
            return buffers[k].id;
    return "?";
}

static void print_bits(const char *what, uint32_t bits)
{
    for (unsigned b = 0; b < 32; b++)
        if (bits & (1u << b))
            fprintf(stderr, " %s%s", what, bit_name(b));
}

/* The module's reads and writes as LF_RW bits: set 0 binding b is LF_B b,
 * set 1 is the image. Returns false, saying why, for a module that does not
 * reflect or binds something else. */
static bool reflect_bits(const char *name, const uint32_t *spv, size_t size, uint32_t *reads, uint32_t *writes)
{
    spv_access a;
    char err[256];
    *reads = *writes = 0;
    if (spv_access_reflect(spv, size / 4, &a, err, sizeof err) != 0) {
        fprintf(stderr, "%s: SPIR-V not reflected: %s\n", name, err);
        return false;
    }
    for (int k = 0; k < a.n; k++) {
        const spv_binding_access *b = &a.b[k];
        unsigned bit;
        if (b->set == 0 && b->binding < N_SET0 && b->storage == 12 /* StorageBuffer */)
            bit = b->binding;
        else if (b->set == 1 && b->storage == 0 /* UniformConstant: a storage image */)
            bit = LF_RW_IMAGE_BIT;
        else {
            fprintf(stderr, "%s: set %u binding %u (storage class %u) is no buffer of src/sim/buffers.def nor the image\n",
                    name, b->set, b->binding, b->storage);
            return false;
        }
        if (b->access & SPV_ACCESS_READ)
            *reads |= 1u << bit;
        if (b->access & SPV_ACCESS_WRITE)
            *writes |= 1u << bit;
    }
    return true;
}

/* A row against its module: what the row misses, and what it lists that
 * the module does not do. */
typedef struct row_diff {
    uint32_t unlisted_writes; /* written, not listed as written */
    uint32_t unlisted_reads;  /* read, not listed at all */
    uint32_t unwritten;       /* listed as written, never written */
    uint32_t untouched;       /* listed as read only, neither read nor written */
} row_diff;

static bool diff_clean(const row_diff *d)
{
    return !(d->unlisted_writes | d->unlisted_reads | d->unwritten | d->untouched);
}

/* Checks one row, printing its line and any difference; false when the
 * module does not reflect. */
static bool check_row(const lf_pass_info *pi, row_diff *d)
{
    uint32_t r, w;
    memset(d, 0, sizeof *d);
    if (!reflect_bits(pi->name, pi->spv, pi->spv_size, &r, &w))
        return false;
    uint32_t listed = pi->reads | pi->writes;
    d->unlisted_writes = w & ~pi->writes;
    d->unlisted_reads = r & ~listed & ~w;
    d->unwritten = pi->writes & ~w;
    d->untouched = (pi->reads & ~pi->writes) & ~(r | w);
    printf("%-17s reads %2d, writes %2d buffers (SPIR-V: touches %2d, writes %2d)\n", pi->name,
           __builtin_popcount(listed), __builtin_popcount(pi->writes), __builtin_popcount(r | w),
           __builtin_popcount(w));
    if (!diff_clean(d)) {
        fprintf(stderr, "%s: the row misses", pi->name);
        print_bits("write ", d->unlisted_writes);
        print_bits("read ", d->unlisted_reads);
        if (!(d->unlisted_writes | d->unlisted_reads))
            fprintf(stderr, " nothing");
        fprintf(stderr, "; it lists what the shader does not do:");
        print_bits("write ", d->unwritten);
        print_bits("read ", d->untouched);
        if (!(d->unwritten | d->untouched))
            fprintf(stderr, " nothing");
        fprintf(stderr, "\n");
    }
    return true;
}

/* Checks every row of `table`; returns the number of rows that differ or
 * do not reflect, and the difference of row `watch` in *watched. */
static int check_table(const lf_pass_info *table, int watch, row_diff *watched)
{
    int bad = 0;
    for (int id = 0; id < LF_PASS_COUNT; id++) {
        row_diff d;
        bool ok = check_row(&table[id], &d);
        REQUIRE(ok);
        REQUIRE(diff_clean(&d));
        bad += !ok || !diff_clean(&d);
        if (id == watch)
            *watched = d;
        /* every row runs somewhere, at least once */
        REQUIRE(table[id].calls >= 1 && table[id].seq != 0);
    }
    return bad;
}

/* The test-only pass tests/data/helper_write.comp: reads state, writes aux
 * (in a helper, two calls deep) and the image (through a parameter). */
static lf_pass_info helper_write_row(uint32_t reads, uint32_t writes)
{
    return (lf_pass_info){ .name = "helper_write", .spv = lf_spv_test_helper_write,
                           .spv_size = sizeof lf_spv_test_helper_write, .dispatch = LF_DISPATCH_DIRECT_ONE,
                           .seq = LF_SEQ_STEP, .calls = 1, .reads = reads, .writes = writes };
}

static int find_buffer(const char *id)
{
    for (size_t k = 0; k < LF_ARRAY_LEN(buffers); k++)
        if (!strcmp(buffers[k].id, id))
            return (int)buffers[k].bit;
    return -1;
}

/* A planted defect's verdict: 1 (the should_fail outcome) when the guard
 * reported exactly the planted unlisted write and nothing else in that row. */
static int planted_verdict(const char *what, const row_diff *d, uint32_t planted)
{
    bool exact = d->unlisted_writes == planted && !d->unlisted_reads && !d->unwritten && !d->untouched;
    fprintf(stderr, "%s: the guard %s\n", what,
            exact ? "reports the planted missing write, and only it: exit 1 as should_fail expects"
                  : "does not report exactly the planted missing write: exit 0, so the should_fail test fails");
    return exact ? 1 : 0;
}

/* The table with one buffer dropped from one row's writes. */
static int plant_missing_write(const char *arg)
{
    static lf_pass_info table[LF_PASS_COUNT];
    memcpy(table, lf_pass_table, sizeof table);
    const char *colon = strchr(arg, ':');
    int id = -1, bit = colon ? find_buffer(colon + 1) : -1;
    for (int k = 0; colon && k < LF_PASS_COUNT; k++)
        if (strlen(table[k].name) == (size_t)(colon - arg) && !strncmp(table[k].name, arg, (size_t)(colon - arg)))
            id = k;
    if (id < 0 || bit < 0 || !(table[id].writes & (1u << bit))) {
        fprintf(stderr, "--plant-missing-write %s: not PASS:BUFFER of a pass that lists BUFFER as written: "
                        "exit 0, so the should_fail test fails\n", arg);
        return 0;
    }
    table[id].writes &= ~(1u << bit);
    table[id].reads |= 1u << bit; /* still listed, as read: only the write is missing */
    fprintf(stderr, "planted: %s without %s in its writes\n", table[id].name, bit_name((unsigned)bit));
    row_diff d = { 0 };
    int bad = check_table(table, id, &d);
    if (bad != 1)
        fprintf(stderr, "%d rows differ, not the planted one alone\n", bad);
    return bad == 1 ? planted_verdict("--plant-missing-write", &d, 1u << bit) : 0;
}

/* tests/data/helper_write.comp against a row that lists aux as read only. */
static int helper_write_wrong_row(void)
{
    lf_pass_info row = helper_write_row(LF_RW(STATE, AUX), LF_RW(IMAGE));
    row_diff d;
    if (!check_row(&row, &d))
        return 0;
    return planted_verdict("--helper-write-row", &d, LF_RW(AUX));
}

/* The reflector and the guard on the test-only passes, whose expectations
 * are their sources: helper_write reads state, writes aux and the image and
 * nothing else; access_kinds as its comment lists. */
static void check_reflector(void)
{
    uint32_t r, w;
    REQUIRE(reflect_bits("helper_write", lf_spv_test_helper_write, sizeof lf_spv_test_helper_write, &r, &w));
    REQUIRE((r | w) == LF_RW(STATE, AUX, IMAGE));
    REQUIRE(w == LF_RW(AUX, IMAGE));
    REQUIRE(r == LF_RW(STATE));
    lf_pass_info row = helper_write_row(LF_RW(STATE), LF_RW(AUX, IMAGE));
    row_diff d;
    REQUIRE(check_row(&row, &d));
    REQUIRE(diff_clean(&d)); /* the right row passes */
    /* each kind of access, as tests/data/access_kinds.comp's comment lists them */
    spv_access a;
    char err[256];
    REQUIRE(spv_access_reflect(lf_spv_test_access_kinds, sizeof lf_spv_test_access_kinds / 4, &a, err, sizeof err) == 0);
    static const struct { unsigned binding, access; } kinds[] = {
        { LF_B_BLOCK_SUMS, 0 },
        { LF_B_KEYS, SPV_ACCESS_READ },
        { LF_B_TILE_FLAG, SPV_ACCESS_WRITE },
        { LF_B_CELL_COUNT, SPV_ACCESS_READ | SPV_ACCESS_WRITE },
        { LF_B_SORTED_IDX, SPV_ACCESS_READ | SPV_ACCESS_WRITE },
        { LF_B_STATE, SPV_ACCESS_READ },
    };
    for (size_t k = 0; k < LF_ARRAY_LEN(kinds); k++) {
        int found = -1;
        for (int b = 0; b < a.n; b++)
            if (a.b[b].set == 0 && a.b[b].binding == kinds[k].binding)
                found = b;
        REQUIRE(found >= 0 && a.b[found].access == kinds[k].access);
        if (found < 0 || a.b[found].access != kinds[k].access)
            fprintf(stderr, "access_kinds: binding %s: access %u, want %u\n", bit_name(kinds[k].binding),
                    found < 0 ? 99u : a.b[found].access, kinds[k].access);
    }
    REQUIRE(reflect_bits("access_kinds", lf_spv_test_access_kinds, sizeof lf_spv_test_access_kinds, &r, &w));
    REQUIRE((r | w) == LF_RW(STATE, KEYS, TILE_FLAG, CELL_COUNT, SORTED_IDX)); /* nothing else */
    /* a malformed module is refused, not read as touching nothing */
    REQUIRE(spv_access_reflect(lf_spv_test_helper_write, 4, &a, err, sizeof err) != 0);
    static uint32_t bad[sizeof lf_spv_test_helper_write / 4];
    memcpy(bad, lf_spv_test_helper_write, sizeof bad);
    bad[5] = (bad[5] & 0xffffu) | 0xffff0000u; /* the first instruction overruns the module */
    REQUIRE(spv_access_reflect(bad, LF_ARRAY_LEN(bad), &a, err, sizeof err) != 0);
}

int main(int argc, char **argv)
{
    if (argc == 4 && !strcmp(argv[2], "--plant-missing-write"))
        return plant_missing_write(argv[3]);
    if (argc == 3 && !strcmp(argv[2], "--helper-write-row"))
        return helper_write_wrong_row();
    if (argc != 2) {
        fprintf(stderr, "usage: test_passes SOURCE_ROOT [--plant-missing-write PASS:BUFFER | --helper-write-row]\n");
        return 2;
    }
    check_reflector();
    row_diff unused;
    check_table(lf_pass_table, -1, &unused);
    /* every shader has a row */
    char path[4096];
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
    return TEST_SUMMARY();
}
