/*
 * Output files: the output directory, whose files are each written under a
 * temporary name and renamed into place when complete, and the ASC / CSV
 * writers.
 */
#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geotiff_write.h"
#include "output.h"
#include "util.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#endif
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include "stb_image_write.h"
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

static char *dup_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* mkdir -p, remembering what it created so that abort can undo it. */
static lf_result make_dirs(lf_outdir *od, const char *dir, char *err, size_t err_len)
{
    char path[LF_PATH_MAX];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof path)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: bad output directory name",
                       dir);
    memcpy(path, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (path[i] != '/' && path[i] != '\0')
            continue;
        char save = path[i];
        path[i] = '\0';
        if (mkdir(path, 0777) == 0) {
            if (od->n_created < LF_OUTDIR_MAX_CREATED)
                od->created[od->n_created++] = dup_string(path);
        } else if (errno != EEXIST) {
            return lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot create directory: %s", path,
                           strerror(errno));
        }
        path[i] = save;
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return lf_fail(err, err_len, LF_ERROR_IO, "%s: not a directory", dir);
    return LF_SUCCESS;
}

static void outdir_free(lf_outdir *od)
{
    for (int i = 0; i < od->n_files; i++)
        free(od->files[i]);
    free(od->files);
    for (int i = 0; i < od->n_created; i++)
        free(od->created[i]);
    memset(od, 0, sizeof *od);
}

lf_result lf_outdir_open(lf_outdir *od, const char *dir, char *err, size_t err_len)
{
    memset(od, 0, sizeof *od);
    if (!dir || strlen(dir) >= sizeof od->dir)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "output directory name too long");
    strcpy(od->dir, dir);
    lf_result r = make_dirs(od, dir, err, err_len);
    if (r)
        lf_outdir_abort(od);
    return r;
}

static int find_file(const lf_outdir *od, const char *name)
{
    for (int i = 0; i < od->n_files; i++)
        if (!strcmp(od->files[i], name))
            return i;
    return -1;
}

const char *lf_outdir_reserve(lf_outdir *od, const char *name, bool rewrite, char *err,
                              size_t err_len)
{
    if (!od->dir[0] || !name[0] || strchr(name, '/') || name[0] == '.') {
        lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: bad output file name", name);
        return NULL;
    }
    if (od->open || od->tmp_open) {
        lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s/%s: another output file is still open", od->dir, name);
        return NULL;
    }
    if (!rewrite && find_file(od, name) >= 0) {
        lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                "%s/%s: written twice (output times too close to tell apart with %%g?)", od->dir, name);
        return NULL;
    }
    int w = snprintf(od->tmp, sizeof od->tmp, "%s/.%s.tmp.%ld", od->dir, name, (long)getpid());
    if (w < 0 || (size_t)w >= sizeof od->tmp) {
        lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: output path too long", name);
        return NULL;
    }
    od->tmp_open = 1; /* from here a signal may unlink it, whoever creates it */
    return od->tmp;
}

FILE *lf_outdir_create(lf_outdir *od, const char *name, bool rewrite, char *err, size_t err_len)
{
    if (!lf_outdir_reserve(od, name, rewrite, err, err_len))
        return NULL;
    FILE *f = fopen(od->tmp, "w");
    if (!f) {
        od->tmp_open = 0;
        lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot create: %s", od->tmp, strerror(errno));
        return NULL;
    }
    od->open = f;
    return f;
}

lf_result lf_outdir_close(lf_outdir *od, FILE *f, const char *name, char *err, size_t err_len)
{
    if (!f || f != od->open)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s/%s: not the open output file", od->dir, name);
    bool bad = ferror(f) != 0;
    int e = errno;
    if (fclose(f) != 0 && !bad) {
        bad = true;
        e = errno;
    }
    od->open = NULL;
    if (bad) {
        od->tmp_open = 0;
        unlink(od->tmp);
        return lf_fail(err, err_len, LF_ERROR_IO, "%s/%s: write error: %s", od->dir, name, strerror(e));
    }
    return lf_outdir_commit(od, name, true, err, err_len);
}

lf_result lf_outdir_commit(lf_outdir *od, const char *name, bool ok, char *err, size_t err_len)
{
    if (!od->tmp_open || od->open)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s/%s: not the reserved output file", od->dir, name);
    if (!ok) {
        od->tmp_open = 0;
        unlink(od->tmp);
        return LF_SUCCESS;
    }
    int e;
    char to[LF_PATH_MAX + 320];
    snprintf(to, sizeof to, "%s/%s", od->dir, name);
    int i = find_file(od, name);
    char *copy = i < 0 ? dup_string(name) : NULL;
    if (i < 0 && od->n_files == od->cap_files && copy) {
        int cap = od->cap_files ? 2 * od->cap_files : 16;
        char **nf = realloc(od->files, (size_t)cap * sizeof *nf);
        if (nf) {
            od->files = nf;
            od->cap_files = cap;
        } else {
            free(copy);
            copy = NULL;
        }
    }
    if (i < 0 && !copy) {
        od->tmp_open = 0;
        unlink(od->tmp);
        return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "out of memory");
    }
    if (rename(od->tmp, to) != 0) {
        e = errno;
        od->tmp_open = 0;
        unlink(od->tmp);
        free(copy);
        return lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot move into place: %s", to, strerror(e));
    }
    od->tmp_open = 0;
    if (copy)
        od->files[od->n_files++] = copy;
    return LF_SUCCESS;
}

void lf_outdir_unlink_tmp(lf_outdir *od)
{
    if (od && od->tmp_open)
        unlink(od->tmp);
}

void lf_outdir_finish(lf_outdir *od, int *n_files)
{
    if (n_files)
        *n_files = od->n_files;
    if (od->open) { /* a caller's bug: never leave the temporary file behind */
        fclose(od->open);
        od->open = NULL;
    }
    if (od->tmp_open) {
        od->tmp_open = 0;
        unlink(od->tmp);
    }
    outdir_free(od);
}

void lf_outdir_abort(lf_outdir *od)
{
    if (!od)
        return;
    if (od->open) {
        fclose(od->open);
        od->open = NULL;
    }
    if (od->tmp_open) {
        od->tmp_open = 0;
        unlink(od->tmp);
    }
    /* Only the directories we made, newest first; rmdir fails harmlessly if not empty. */
    for (int i = od->n_created - 1; i >= 0; i--)
        rmdir(od->created[i]);
    outdir_free(od);
}

/* ---------------------------------------------------------------- writers */

lf_georef lf_heightmap_georef(const lf_heightmap *hm)
{
    return (lf_georef){.xll = hm->xll, .yll = hm->yll, .cell_m = hm->cell_m, .crs = hm->crs};
}

bool lf_grid_name_is_tif(const char *name)
{
    return lf_ends_with_ci(name, ".tif") || lf_ends_with_ci(name, ".tiff");
}

#ifdef LF_HAVE_GDAL
/* A file GDAL writes: its temporary name in the folder (NULL: refused), and
 * in what the name its messages give, DIR/NAME. */
static const char *reserve_for_gdal(lf_outdir *od, const char *name, char *what, size_t what_len, char *err,
                                    size_t err_len)
{
    const char *tmp = lf_outdir_reserve(od, name, false, err, err_len);
    if (tmp)
        snprintf(what, what_len, "%s/%s", od->dir, name);
    return tmp;
}

/* Renames the reserved file into place after the writer's result r, or
 * removes it; the writer's own error stays in err. */
static lf_result commit_gdal(lf_outdir *od, const char *name, lf_result r, char *err, size_t err_len)
{
    lf_result c = lf_outdir_commit(od, name, r == LF_SUCCESS, r ? NULL : err, r ? 0 : err_len);
    return r ? r : c;
}
#endif

lf_result lf_grid_write(lf_outdir *od, const char *name, const float *z, int nx, int ny,
                        const lf_georef *g, char *err, size_t err_len)
{
    if (!lf_grid_name_is_tif(name)) {
#ifdef LF_HAVE_GDAL
        /* NAME.prj first (ESRI WKT, as GIS software reads beside an .asc): the
         * grid is never there without its CRS */
        if (g->crs && g->crs[0]) {
            char prj[300], what[LF_PATH_MAX + 320], *wkt = NULL;
            const char *dot = strrchr(name, '.');
            size_t stem = dot ? (size_t)(dot - name) : strlen(name);
            snprintf(prj, sizeof prj, "%.*s.prj", (int)(stem < 200 ? stem : 200), name);
            snprintf(what, sizeof what, "%s/%s", od->dir, prj);
            lf_result r = lf_gdal_esri_wkt(g->crs, what, &wkt, err, err_len);
            FILE *f = r ? NULL : lf_outdir_create(od, prj, false, err, err_len);
            if (f) {
                fputs(wkt, f);
                fputc('\n', f);
                r = lf_outdir_close(od, f, prj, err, err_len);
            } else if (!r) {
                r = LF_ERROR_IO;
            }
            free(wkt);
            if (r)
                return r;
        }
#endif
        FILE *f = lf_outdir_create(od, name, false, err, err_len);
        if (!f)
            return LF_ERROR_IO;
        lf_write_asc(f, z, nx, ny, g->cell_m, g->xll, g->yll, LF_NODATA_VALUE);
        return lf_outdir_close(od, f, name, err, err_len);
    }
#ifdef LF_HAVE_GDAL
    char what[LF_PATH_MAX + 320];
    const char *tmp = reserve_for_gdal(od, name, what, sizeof what, err, err_len);
    if (!tmp)
        return LF_ERROR_INVALID_ARGUMENT;
    return commit_gdal(od, name, lf_gdal_write_tif(tmp, what, z, nx, ny, g->cell_m, g->xll, g->yll, LF_NODATA_VALUE,
                                                   g->crs, g->metadata, err, err_len),
                       err, err_len);
#else
    (void)z, (void)nx, (void)ny, (void)g;
    return lf_fail(err, err_len, LF_ERROR_FORMAT,
                   "%s/%s: GeoTIFF needs a build with GDAL (meson -Dgdal=enabled)", od->dir, name);
#endif
}

lf_result lf_outlines_write(lf_outdir *od, const char *name, const float *p, int nx, int ny,
                            const lf_georef *g, const lf_level_list *levels, char *err, size_t err_len)
{
#ifdef LF_HAVE_GDAL
    char what[LF_PATH_MAX + 320];
    const char *tmp = reserve_for_gdal(od, name, what, sizeof what, err, err_len);
    if (!tmp)
        return LF_ERROR_INVALID_ARGUMENT;
    return commit_gdal(od, name, lf_gdal_write_outlines(tmp, what, p, nx, ny, g->cell_m, g->xll, g->yll, g->crs,
                                                        levels->v, levels->n, err, err_len),
                       err, err_len);
#else
    (void)p, (void)nx, (void)ny, (void)g, (void)levels;
    return lf_fail(err, err_len, LF_ERROR_FORMAT,
                   "%s/%s: iso-probability outlines need a build with GDAL (meson -Dgdal=enabled)", od->dir, name);
#endif
}

static lf_result stream_result(FILE *f)
{
    return ferror(f) ? LF_ERROR_IO : LF_SUCCESS;
}

lf_result lf_write_asc(FILE *f, const float *grid, int nx, int ny, double cell, double xll,
                       double yll, double nodata)
{
    fprintf(f, "ncols         %d\n", nx);
    fprintf(f, "nrows         %d\n", ny);
    fprintf(f, "xllcorner     %.10g\n", xll);
    fprintf(f, "yllcorner     %.10g\n", yll);
    fprintf(f, "cellsize      %.10g\n", cell);
    fprintf(f, "NODATA_value  %.10g\n", nodata);
    for (int j = ny - 1; j >= 0 && !ferror(f); j--) {
        const float *row = grid + (size_t)j * (size_t)nx;
        for (int i = 0; i < nx; i++) {
            double v = isfinite(row[i]) ? (double)row[i] : nodata;
            fprintf(f, i ? " %.6g" : "%.6g", v);
        }
        fputc('\n', f);
    }
    return stream_result(f);
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8), p[3] = (unsigned char)v;
}

void lf_png_chunk(FILE *f, const char *type, const unsigned char *data, uint32_t len)
{
    unsigned char b[8];
    put_be32(b, len);
    memcpy(b + 4, type, 4);
    fwrite(b, 1, 8, f);
    if (len)
        fwrite(data, 1, len, f);
    uint32_t crc = lf_crc32_update(0xffffffffu, type, 4);
    crc = lf_crc32_update(crc, data, len) ^ 0xffffffffu;
    put_be32(b, crc);
    fwrite(b, 1, 4, f);
}

static void png_write(void *ctx, void *data, int size)
{
    fwrite(data, 1, (size_t)size, (FILE *)ctx);
}

lf_result lf_write_png_rgb(FILE *f, uint8_t *rgba, int w, int h)
{
    size_t px = (size_t)w * (size_t)h;
    for (size_t k = 0; k < px; k++) /* RGBA -> RGB in place: the image is opaque */
        memmove(rgba + 3 * k, rgba + 4 * k, 3);
    if (!stbi_write_png_to_func(png_write, f, w, h, 3, rgba, w * 3))
        return LF_ERROR_IO;
    return stream_result(f);
}

/* stb_image_write only writes 8-bit PNGs; its zlib stream is reused here. */
lf_result lf_write_png16(FILE *f, const float *grid, int nx, int ny, double unit_m, double offset_m)
{
    size_t row = 1 + 2 * (size_t)nx, n = row * (size_t)ny;
    if (!(unit_m > 0) || n > INT32_MAX)
        return LF_ERROR_INVALID_ARGUMENT;
    unsigned char *raw = malloc(n);
    if (!raw)
        return LF_ERROR_OUT_OF_MEMORY;
    for (int j = 0; j < ny; j++) {
        unsigned char *r = raw + (size_t)j * row;
        const float *src = grid + (size_t)(ny - 1 - j) * nx; /* PNG row 0 is north */
        r[0] = 0; /* filter: none */
        for (int i = 0; i < nx; i++) {
            double g = isnan(src[i]) ? 0 : floor((src[i] - offset_m) / unit_m + 0.5);
            unsigned v = g < 0 ? 0 : g > 65535 ? 65535 : (unsigned)g;
            r[1 + 2 * i] = (unsigned char)(v >> 8);
            r[2 + 2 * i] = (unsigned char)v;
        }
    }
    int zlen = 0;
    unsigned char *z = stbi_zlib_compress(raw, (int)n, &zlen, 6);
    free(raw);
    if (!z)
        return LF_ERROR_OUT_OF_MEMORY;
    static const unsigned char sig[8] = { 0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n' };
    unsigned char ihdr[13];
    put_be32(ihdr, (uint32_t)nx);
    put_be32(ihdr + 4, (uint32_t)ny);
    ihdr[8] = 16; /* bit depth */
    ihdr[9] = 0;  /* greyscale */
    ihdr[10] = ihdr[11] = ihdr[12] = 0;
    fwrite(sig, 1, 8, f);
    lf_png_chunk(f, "IHDR", ihdr, 13);
    lf_png_chunk(f, "IDAT", z, (uint32_t)zlen);
    lf_png_chunk(f, "IEND", NULL, 0);
    STBIW_FREE(z);
    return stream_result(f);
}

lf_result lf_write_stats_header(FILE *f)
{
    fputs("t_s,steps,particles,lava_m3,emitted_m3,solidified_m3,outflow_m3,max_thickness_m,"
          "max_speed_ms,wall_s,capped_m3,min_dt_s,implicit_iterations,implicit_last_iterations,"
          "implicit_retries,implicit_steps\n", f);
    return stream_result(f);
}

lf_result lf_write_stats_row(FILE *f, const lf_stats *s, double wall_s)
{
    fprintf(f, "%.9g,%" PRIu64 ",%" PRIu32 ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%" PRIu64 ",%" PRIu32 ",%" PRIu32
               ",%" PRIu64 "\n",
            s->t_s, s->steps, s->particles, s->lava_m3, s->emitted_m3, s->solidified_m3,
            s->outflow_m3, s->max_thickness_m, s->max_speed_ms, wall_s, s->capped_m3,
            s->min_dt_s, s->implicit_iterations, s->implicit_last_iterations, s->implicit_retries,
            s->implicit_steps);
    return stream_result(f);
}

lf_result lf_write_particles_csv(FILE *f, const lf_particle *p, uint32_t n)
{
    fputs("x_m,y_m,volume_m3,thickness_m,temperature_k,u_ms,v_ms,id,vent\n", f);
    for (uint32_t i = 0; i < n && !ferror(f); i++)
        fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%" PRIu32 ",%" PRIu32 "\n",
                (double)p[i].x_m, (double)p[i].y_m, (double)p[i].volume_m3,
                (double)p[i].thickness_m, (double)p[i].temperature_k, (double)p[i].u_ms,
                (double)p[i].v_ms, p[i].id, p[i].vent);
    return stream_result(f);
}
