/*
 * docs/FORMATS.md's key tables and example scene come from the scene key
 * table (src/io/scene.c); this keeps them equal.
 *
 *   scene_keys                 prints both blocks
 *   scene_keys --check FILE    fails unless FILE holds each block as printed,
 *                              between <!-- NAME:begin --> and <!-- NAME:end -->,
 *                              or unless the example loads as the defaults
 *   scene_keys --write FILE    rewrites what FILE holds between the markers
 *                              (`ninja -C BUILD formats-keys` runs it on docs/FORMATS.md)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/scene.h"

typedef struct block {
    const char *name;
    void (*write)(FILE *f);
} block;

static const block blocks[] = {
    {"keys-example", lf_scene_write_example},
    {"keys", lf_scene_write_key_tables},
};
#define N_BLOCKS (sizeof blocks / sizeof blocks[0])

static char *generate(const block *b, size_t *n)
{
    char *text = NULL;
    FILE *m = open_memstream(&text, n);
    if (!m)
        return NULL;
    fputs("\n", m);
    b->write(m);
    fclose(m);
    return text;
}

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *buf = NULL;
    size_t cap = 0;
    *n = 0;
    for (;;) {
        if (*n + 4096 + 1 > cap) {
            cap = (cap + 4096) * 2;
            char *b = realloc(buf, cap);
            if (!b) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = b;
        }
        size_t got = fread(buf + *n, 1, 4096, f);
        *n += got;
        if (got < 4096)
            break;
    }
    fclose(f);
    buf[*n] = '\0';
    return buf;
}

/* Checks or (write) replaces block b in *doc. 0 when it matched or was written. */
static int process(const char *path, char **doc, const block *b, int write)
{
    char begin[64], end[64];
    snprintf(begin, sizeof begin, "<!-- %s:begin -->\n", b->name);
    snprintf(end, sizeof end, "<!-- %s:end -->", b->name);
    char *s = strstr(*doc, begin), *e = s ? strstr(s, end) : NULL;
    if (!s || !e) {
        fprintf(stderr, "scene_keys: %s: no '<!-- %s:begin -->' ... '%s' block\n", path, b->name,
                end);
        return 1;
    }
    s += strlen(begin);
    size_t n;
    char *gen = generate(b, &n);
    if (!gen)
        return 1;
    int rc = 0;
    if (write) {
        size_t head = (size_t)(s - *doc), tail = strlen(e);
        char *out = malloc(head + n + tail + 1);
        if (out) {
            memcpy(out, *doc, head);
            memcpy(out + head, gen, n);
            memcpy(out + head + n, e, tail + 1);
            free(*doc);
            *doc = out;
        }
        rc = !out;
    } else if ((size_t)(e - s) != n || memcmp(s, gen, n)) {
        /* name the first line that differs */
        int line = 1;
        for (const char *p = *doc; p < s; p++)
            line += *p == '\n';
        size_t i = 0;
        while (i < n && s + i < e && s[i] == gen[i]) {
            line += gen[i] == '\n';
            i++;
        }
        const char *want = gen + i;
        while (want > gen && want[-1] != '\n')
            want--;
        fprintf(stderr, "scene_keys: %s:%d: the '%s' block differs from the scene key table "
                        "(src/io/scene.c), which gives '%.*s'; run `ninja -C BUILD formats-keys`\n",
                path, line, b->name, (int)strcspn(want, "\n"), want);
        rc = 1;
    }
    free(gen);
    return rc;
}

/* The example, read back as a scene file, is the defaults plus one default vent. */
static int example_reads_back(void)
{
    size_t n;
    char *gen = generate(&blocks[0], &n);
    const char *t = getenv("TMPDIR");
    char path[512];
    snprintf(path, sizeof path, "%s/lavaflow-scene-keys-XXXXXX", t && *t ? t : "/tmp");
    int fd = gen ? mkstemp(path) : -1;
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        free(gen);
        fprintf(stderr, "scene_keys: cannot write a temporary file\n");
        return 1;
    }
    /* the lines between the ```ini fences */
    const char *body = strchr(strstr(gen, "```ini"), '\n') + 1;
    fwrite(body, 1, (size_t)(strstr(body, "```") - body), f);
    fclose(f);
    static lf_scene from_file, want;
    char err[512];
    const char *one_vent[] = {"vent.x_m=200"};
    lf_result r = lf_scene_load(&from_file, path, NULL, 0, err, sizeof err);
    remove(path);
    free(gen);
    if (r) {
        fprintf(stderr, "scene_keys: the example scene does not load: %s\n", err);
        return 1;
    }
    lf_scene_load(&want, NULL, one_vent, 1, err, sizeof err);
    /* the example writes each default as resolved (integrator = auto for the default green) */
    lf_scene_resolve(&from_file);
    lf_scene_resolve(&want);
    if (memcmp(&from_file, &want, sizeof want)) {
        fprintf(stderr, "scene_keys: the example scene differs from the defaults plus one vent\n");
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 1) {
        for (size_t i = 0; i < N_BLOCKS; i++)
            blocks[i].write(stdout);
        return 0;
    }
    int write = argc == 3 && !strcmp(argv[1], "--write");
    if (argc != 3 || (!write && strcmp(argv[1], "--check"))) {
        fprintf(stderr, "usage: scene_keys [--check|--write FORMATS.md]\n");
        return 2;
    }
    const char *path = argv[2];
    size_t n;
    char *doc = slurp(path, &n);
    if (!doc) {
        fprintf(stderr, "scene_keys: %s: cannot read\n", path);
        return 1;
    }
    int rc = write ? 0 : example_reads_back();
    for (size_t i = 0; i < N_BLOCKS; i++)
        rc |= process(path, &doc, &blocks[i], write);
    if (write && !rc) {
        FILE *f = fopen(path, "wb");
        if (!f || fputs(doc, f) == EOF) {
            fprintf(stderr, "scene_keys: %s: cannot write\n", path);
            rc = 1;
        }
        if (f && fclose(f))
            rc = 1;
    }
    free(doc);
    return rc;
}
