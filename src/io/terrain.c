/*
 * Terrain heightmaps: the procedural ones (flat, plane, volcano) and the file
 * loaders (PNG 8/16-bit grey via stb_image, with an optional JSON sidecar; ESRI
 * ASCII grid; with GDAL, GeoTIFF and any single-band raster GDAL reads, in
 * geotiff.c). Every loader returns row 0 = SOUTH (files store north first).
 */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/geotiff.h"
#include "io/scene.h"
#include "util.h"

#define STBI_ONLY_PNG
#define STBI_NO_STDIO /* we read the file ourselves, to bound its size and check the signature */
#define STBI_FAILURE_USERMSG
#define STB_IMAGE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#endif
#include "stb_image.h"
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define GRID_MIN 2
#define GRID_MAX 16384
#define PNG_FILE_MAX (1u << 30)
#define SIDECAR_MAX (64 * 1024)

void lf_heightmap_free(lf_heightmap *hm)
{
    if (!hm)
        return;
    free(hm->z);
    free(hm->crs);
    memset(hm, 0, sizeof *hm);
}

lf_result lf_raster_resample(const char *path, const lf_heightmap *onto, lf_heightmap *out, char *err,
                             size_t err_len)
{
    if (!path || !onto || !out || onto->nx < 1 || onto->ny < 1 || !(onto->cell_m > 0))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "lf_raster_resample: bad arguments");
#ifdef LF_HAVE_GDAL
    return lf_gdal_resample(path, onto, out, err, err_len);
#else
    memset(out, 0, sizeof *out);
    return lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: resampling a raster onto the terrain's grid needs a build "
                   "with GDAL (meson -Dgdal=enabled)", path);
#endif
}

lf_result lf_heightmap_perturb(lf_heightmap *hm, double sigma_m, double correlation_m, uint64_t seed)
{
    if (!hm || !hm->z || hm->nx < 1 || hm->ny < 1 || !(hm->cell_m > 0) || !(sigma_m >= 0) || !isfinite(sigma_m) ||
        !(correlation_m > 0) || !isfinite(correlation_m))
        return LF_ERROR_INVALID_ARGUMENT;
    if (sigma_m == 0)
        return LF_SUCCESS;
    /* Gaussian kernel g(d) = exp(-d^2 / (2 s^2)), s = L / 2: white noise
     * convolved with it has the correlation exp(-r^2 / (4 s^2)) = exp(-(r/L)^2)
     * and the variance sum g^2 = (sum over one axis of g^2)^2 (separable) */
    double s = 0.5 * correlation_m / hm->cell_m; /* in cells */
    int R = (int)ceil(3 * s);
    if (R > 4096)
        return LF_ERROR_INVALID_ARGUMENT;
    double *g = malloc((size_t)(2 * R + 1) * sizeof *g), g2 = 0;
    size_t W = (size_t)hm->nx + 2 * (size_t)R, H = (size_t)hm->ny + 2 * (size_t)R;
    float *noise = g ? malloc(W * H * sizeof *noise) : NULL, *rows = noise ? malloc((size_t)hm->nx * H * sizeof *rows) : NULL;
    if (!rows) {
        free(g);
        free(noise);
        return LF_ERROR_OUT_OF_MEMORY;
    }
    for (int k = -R; k <= R; k++) {
        g[k + R] = s > 0 ? exp(-0.5 * k * k / (s * s)) : (k == 0);
        g2 += g[k + R] * g[k + R];
    }
    uint64_t st = seed;
    for (size_t c = 0; c < W * H; c += 2) { /* Box-Muller: two normals per pair of uniforms */
        double u1 = ((double)(lf_splitmix64(&st) >> 11) + 0.5) * 0x1.0p-53;
        double u2 = (double)(lf_splitmix64(&st) >> 11) * 0x1.0p-53;
        double n1, n0 = lf_box_muller(u1, u2, &n1);
        noise[c] = (float)n0;
        if (c + 1 < W * H)
            noise[c + 1] = (float)n1;
    }
    for (size_t j = 0; j < H; j++) /* along x: the terrain's columns, every padded row */
        for (int i = 0; i < hm->nx; i++) {
            double acc = 0;
            for (int k = 0; k <= 2 * R; k++)
                acc += g[k] * noise[j * W + (size_t)i + (size_t)k];
            rows[j * (size_t)hm->nx + (size_t)i] = (float)acc;
        }
    double scale = sigma_m / g2;
    for (int j = 0; j < hm->ny; j++) /* along y */
        for (int i = 0; i < hm->nx; i++) {
            double acc = 0;
            for (int k = 0; k <= 2 * R; k++)
                acc += g[k] * rows[((size_t)j + (size_t)k) * (size_t)hm->nx + (size_t)i];
            float *z = &hm->z[(size_t)j * hm->nx + i];
            if (!isnan(*z))
                *z = (float)(*z + scale * acc);
        }
    free(g);
    free(noise);
    free(rows);
    return LF_SUCCESS;
}

bool lf_have_gdal(void)
{
#ifdef LF_HAVE_GDAL
    return true;
#else
    return false;
#endif
}

static lf_result alloc_grid(lf_heightmap *hm, int nx, int ny, double cell, const char *what,
                            char *err, size_t err_len)
{
    if (nx < GRID_MIN || ny < GRID_MIN || nx > GRID_MAX || ny > GRID_MAX)
        return lf_fail(err, err_len, LF_ERROR_LIMIT,
                       "%s: grid %d x %d outside the supported %d..%d cells per side", what, nx,
                       ny, GRID_MIN, GRID_MAX);
    memset(hm, 0, sizeof *hm);
    hm->z = malloc((size_t)nx * (size_t)ny * sizeof *hm->z);
    if (!hm->z)
        return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory for %d x %d grid",
                       what, nx, ny);
    hm->nx = nx;
    hm->ny = ny;
    hm->cell_m = cell;
    return LF_SUCCESS;
}

/* ---------------------------------------------------------------- procedural */

static lf_result procedural_grid(const lf_terrain_desc *d, lf_heightmap *hm, char *err,
                                 size_t err_len)
{
    double cell = d->cell_m;
    if (!(cell > 0) || !isfinite(cell) || !(d->size_m[0] > 0) || !(d->size_m[1] > 0) ||
        !isfinite(d->size_m[0]) || !isfinite(d->size_m[1]))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                       "terrain: size_m and cell_m must be positive and finite");
    double fx = floor(d->size_m[0] / cell + 0.5), fy = floor(d->size_m[1] / cell + 0.5);
    if (fx < GRID_MIN || fy < GRID_MIN || fx > GRID_MAX || fy > GRID_MAX)
        return lf_fail(err, err_len, LF_ERROR_LIMIT,
                       "terrain: size_m / cell_m gives %.0f x %.0f cells, outside %d..%d", fx, fy,
                       GRID_MIN, GRID_MAX);
    return alloc_grid(hm, (int)fx, (int)fy, cell, "terrain", err, err_len);
}

static void build_plane(const lf_terrain_desc *d, lf_heightmap *hm)
{
    double g = tan(d->slope_deg * M_PI / 180.0);
    double az = d->downhill_azimuth_deg * M_PI / 180.0;
    double gx = -g * cos(az), gy = -g * sin(az);
    /* The minimum of a plane over the grid is at one of the corner cells. */
    double xs[2] = {0.5 * hm->cell_m, (hm->nx - 0.5) * hm->cell_m};
    double ys[2] = {0.5 * hm->cell_m, (hm->ny - 0.5) * hm->cell_m};
    double zmin = INFINITY;
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            zmin = fmin(zmin, gx * xs[a] + gy * ys[b]);
    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            double x = (i + 0.5) * hm->cell_m, y = (j + 0.5) * hm->cell_m;
            hm->z[(size_t)j * hm->nx + i] = (float)(gx * x + gy * y - zmin);
        }
}

static double smoothstep(double e0, double e1, double x)
{
    double t = (x - e0) / (e1 - e0);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3 - 2 * t);
}

/*
 * The built-in volcano, designed for the default 400 m domain and scaled with
 * min(size): a Gaussian cone 120 m high (max flank slope ~38 deg), a summit
 * crater made by a Gaussian dip (rim ~16 m from the centre, ~5.6 m deep, so the
 * default vent of radius 5 at the centre sits inside it), and five radial
 * gullies 2-3 m deep on the flanks at fixed, uneven azimuths so flows pick
 * distinct paths. All analytic: deterministic and smooth.
 */
static void build_volcano(lf_heightmap *hm)
{
    double w = hm->nx * hm->cell_m, h = hm->ny * hm->cell_m;
    double s = fmin(w, h) / 400.0;
    double cx = 0.5 * w, cy = 0.5 * h;
    double height = 120.0 * s, len = 132.0 * s;
    double crater_depth = 8.0 * s, crater_sigma = 10.0 * s;
    double gully_depth = 3.0 * s;
    static const double gully_deg[] = {20.0, 95.0, 160.0, 230.0, 300.0};

    for (int j = 0; j < hm->ny; j++)
        for (int i = 0; i < hm->nx; i++) {
            double x = (i + 0.5) * hm->cell_m - cx, y = (j + 0.5) * hm->cell_m - cy;
            double r2 = x * x + y * y, r = sqrt(r2);
            double z = height * exp(-r2 / (len * len));
            z -= crater_depth * exp(-r2 / (crater_sigma * crater_sigma));
            /* Gullies start below the crater rim and fade on the lower flanks. */
            double env = smoothstep(0.15 * len, 0.45 * len, r) * exp(-r2 / (2.56 * len * len));
            if (env > 0) {
                double theta = atan2(y, x), width = 4.0 * s + 0.05 * r;
                for (size_t k = 0; k < LF_ARRAY_LEN(gully_deg); k++) {
                    double dt = remainder(theta - gully_deg[k] * M_PI / 180.0, 2.0 * M_PI);
                    double lateral = r * dt / width;
                    z -= gully_depth * env * exp(-lateral * lateral);
                }
            }
            hm->z[(size_t)j * hm->nx + i] = (float)z;
        }
}

/* ---------------------------------------------------------------- file helpers */

static lf_result read_file(const char *path, size_t max, unsigned char **data, size_t *len,
                           char *err, size_t err_len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = malloc(cap);
    lf_result r = buf ? LF_SUCCESS
                      : lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", path);
    while (!r) {
        if (n == cap) {
            if (cap >= max) {
                r = lf_fail(err, err_len, LF_ERROR_LIMIT, "%s: file larger than %zu bytes",
                            path, max);
                break;
            }
            unsigned char *nb = realloc(buf, cap * 2);
            if (!nb) {
                r = lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", path);
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f))
                r = lf_fail(err, err_len, LF_ERROR_IO, "%s: read error: %s", path,
                            strerror(errno));
            break;
        }
    }
    fclose(f);
    if (r) {
        free(buf);
        return r;
    }
    *data = buf;
    *len = n;
    return LF_SUCCESS;
}

/* Finds "key": NUMBER in a flat JSON object. Not a general JSON parser: the
 * sidecar is a flat object of numbers and strings, and anything else just
 * means the key is not found. */
static bool json_number(const char *text, const char *key, double *out)
{
    size_t klen = strlen(key);
    for (const char *p = strchr(text, '"'); p; p = strchr(p + 1, '"')) {
        if (strncmp(p + 1, key, klen) || p[1 + klen] != '"')
            continue;
        const char *q = p + 2 + klen;
        while (isspace((unsigned char)*q))
            q++;
        if (*q != ':')
            continue;
        char *end;
        double v = strtod(q + 1, &end);
        if (end == q + 1 || !isfinite(v))
            return false;
        *out = v;
        return true;
    }
    return false;
}

typedef struct sidecar {
    bool found;
    double cell_m, unit_m, offset_m, west, south, width, height, epsg;
    bool has_cell, has_unit, has_offset, has_west, has_south, has_width, has_height, has_epsg;
} sidecar;

/* foo.png -> foo.json, if it exists. A sidecar that exists but cannot be read is an error. */
static lf_result read_sidecar(const char *png_path, sidecar *sc, char *err, size_t err_len)
{
    memset(sc, 0, sizeof *sc);
    char path[LF_PATH_MAX + 8];
    size_t n = strlen(png_path);
    if (n < 4 || n + 1 > sizeof path)
        return LF_SUCCESS;
    memcpy(path, png_path, n - 4);
    strcpy(path + n - 4, ".json");
    FILE *probe = fopen(path, "rb");
    if (!probe)
        return LF_SUCCESS;
    fclose(probe);

    unsigned char *data;
    size_t len;
    lf_result r = read_file(path, SIDECAR_MAX, &data, &len, err, err_len);
    if (r)
        return r;
    char *text = malloc(len + 1);
    if (!text) {
        free(data);
        return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", path);
    }
    memcpy(text, data, len);
    text[len] = '\0';
    free(data);
    sc->found = true;
    sc->has_cell = json_number(text, "cell_size_m", &sc->cell_m);
    sc->has_unit = json_number(text, "height_unit_m", &sc->unit_m);
    sc->has_offset = json_number(text, "elevation_offset_m", &sc->offset_m);
    sc->has_west = json_number(text, "west_easting_m", &sc->west);
    sc->has_south = json_number(text, "south_northing_m", &sc->south);
    sc->has_width = json_number(text, "width", &sc->width);
    sc->has_height = json_number(text, "height", &sc->height);
    sc->has_epsg = json_number(text, "epsg", &sc->epsg);
    free(text);
    if (sc->has_epsg && !(sc->epsg == floor(sc->epsg) && sc->epsg >= 1 && sc->epsg < 1e9))
        return lf_fail(err, err_len, LF_ERROR_FORMAT,
                       "%s: epsg must be a whole EPSG code (got %g)", path, sc->epsg);
    if ((sc->has_cell && !(sc->cell_m > 0)) || (sc->has_unit && !(sc->unit_m > 0)))
        return lf_fail(err, err_len, LF_ERROR_FORMAT,
                       "%s: cell_size_m and height_unit_m must be > 0", path);
    return LF_SUCCESS;
}

/* ---------------------------------------------------------------- PNG */

/* stb_image fails some paths without a reason (NULL): those where its int
 * size arithmetic overflows. glibc would print "(null)", and %s of NULL is UB. */
static const char *png_failure_reason(void)
{
    const char *s = stbi_failure_reason();
    return s ? s : "too large to decode";
}

static lf_result load_png(const lf_terrain_desc *d, lf_heightmap *hm, char *err, size_t err_len)
{
    const char *path = d->path;
    sidecar sc;
    lf_result r = read_sidecar(path, &sc, err, err_len);
    if (r)
        return r;

    unsigned char *data;
    size_t len;
    r = read_file(path, PNG_FILE_MAX, &data, &len, err, err_len);
    if (r)
        return r;
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    int w, h, comp;
    if (len < 8 || memcmp(data, sig, 8)) {
        free(data);
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: not a valid PNG: no PNG signature",
                       path);
    }
    /* stb_image silently widens 1/2/4-bit samples to 0..255: a heightmap that
     * coarse is surely a mistake. IHDR must be the first chunk; byte 24 is the
     * bit depth. (A file with no IHDR there is left to stb_image to reject.) */
    if (len >= 33 && !memcmp(data + 12, "IHDR", 4) && data[24] != 8 && data[24] != 16) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                    "%s: unsupported PNG bit depth %d (a heightmap must be 8 or 16-bit)", path,
                    data[24]);
        free(data);
        return r;
    }
    if (!stbi_info_from_memory(data, (int)len, &w, &h, &comp)) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: not a valid PNG: %s", path,
                    png_failure_reason());
        free(data);
        return r;
    }
    if (w < GRID_MIN || h < GRID_MIN || w > GRID_MAX || h > GRID_MAX) {
        free(data);
        return lf_fail(err, err_len, LF_ERROR_LIMIT,
                       "%s: grid %d x %d outside the supported %d..%d cells per side", path, w,
                       h, GRID_MIN, GRID_MAX);
    }
    if (sc.has_width && sc.has_height && (sc.width != w || sc.height != h)) {
        free(data);
        return lf_fail(err, err_len, LF_ERROR_FORMAT,
                       "%s: image is %d x %d but its .json sidecar says %g x %g", path, w, h,
                       sc.width, sc.height);
    }

    bool is16 = stbi_is_16_bit_from_memory(data, (int)len);
    /* stb_image sizes its scanline buffer in an int: past 2 GiB (16384 x 16384
     * RGBA at 16 bits) it would pass a negative size to malloc. */
    if ((double)w * h * comp * (is16 ? 2 : 1) + h > (double)INT_MAX) {
        free(data);
        return lf_fail(err, err_len, LF_ERROR_LIMIT,
                       "%s: %d x %d pixels of %d channels at %d bits: too large to decode", path,
                       w, h, comp, is16 ? 16 : 8);
    }
    void *pix = is16 ? (void *)stbi_load_16_from_memory(data, (int)len, &w, &h, &comp, 0)
                     : (void *)stbi_load_from_memory(data, (int)len, &w, &h, &comp, 0);
    free(data);
    if (!pix)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: not a valid PNG: %s", path,
                       png_failure_reason());

    /* Grey (+alpha) is used as is; RGB(A) only if every pixel is grey, as some
     * tools save greyscale DEMs that way. Alpha is ignored. */
    size_t npix = (size_t)w * (size_t)h;
    if (comp >= 3) {
        for (size_t k = 0; k < npix; k++) {
            unsigned a, b, c;
            if (is16) {
                const stbi_us *p = (const stbi_us *)pix + k * comp;
                a = p[0], b = p[1], c = p[2];
            } else {
                const stbi_uc *p = (const stbi_uc *)pix + k * comp;
                a = p[0], b = p[1], c = p[2];
            }
            if (a != b || b != c) {
                stbi_image_free(pix);
                return lf_fail(err, err_len, LF_ERROR_FORMAT,
                               "%s: colour image: a heightmap must be greyscale", path);
            }
        }
    }

    double cell = d->cell_m > 0 ? d->cell_m : sc.has_cell ? sc.cell_m : 1.0;
    double unit = d->elevation_unit_m > 0 ? d->elevation_unit_m : sc.has_unit ? sc.unit_m : 1.0;
    double offset = d->elevation_offset_m != 0 ? d->elevation_offset_m : sc.has_offset ? sc.offset_m : 0.0;
    r = alloc_grid(hm, w, h, cell, path, err, err_len);
    if (r) {
        stbi_image_free(pix);
        return r;
    }
    for (int j = 0; j < h; j++) {
        size_t src_row = (size_t)(h - 1 - j) * (size_t)w; /* PNG row 0 is north */
        for (int i = 0; i < w; i++) {
            size_t k = (src_row + (size_t)i) * (size_t)comp;
            double g = is16 ? ((const stbi_us *)pix)[k] : ((const stbi_uc *)pix)[k];
            hm->z[(size_t)j * w + i] = (float)(offset + unit * g);
        }
    }
    stbi_image_free(pix);
    hm->xll = sc.has_west ? sc.west : 0.0;
    hm->yll = sc.has_south ? sc.south : 0.0;
    if (sc.has_epsg) {
        hm->crs = malloc(24);
        if (!hm->crs) {
            lf_heightmap_free(hm);
            return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "%s: out of memory", path);
        }
        snprintf(hm->crs, 24, "EPSG:%.0f", sc.epsg);
    }
    hm->png_unit_m = unit;
    hm->png_offset_m = offset;
    return LF_SUCCESS;
}

/* ---------------------------------------------------------------- ESRI ASCII grid */

typedef struct tokenizer {
    FILE *f;
    int line;
    char tok[64];
    bool too_long;
} tokenizer;

/* Next whitespace-separated token; false at end of file. */
static bool next_token(tokenizer *t)
{
    int c;
    do {
        c = getc(t->f);
        if (c == '\n')
            t->line++;
    } while (c != EOF && isspace(c));
    if (c == EOF)
        return false;
    size_t n = 0;
    t->too_long = false;
    while (c != EOF && !isspace(c)) {
        if (n + 1 < sizeof t->tok)
            t->tok[n++] = (char)c;
        else
            t->too_long = true;
        c = getc(t->f);
    }
    if (c == '\n')
        ungetc(c, t->f); /* count it on the next call, so errors name this token's line */
    t->tok[n] = '\0';
    return true;
}

static bool token_number(const tokenizer *t, double *out)
{
    if (t->too_long)
        return false;
    char *end;
    double v = strtod(t->tok, &end);
    if (end == t->tok || *end || !isfinite(v))
        return false;
    *out = v;
    return true;
}

enum { H_NCOLS, H_NROWS, H_XLLCORNER, H_XLLCENTER, H_YLLCORNER, H_YLLCENTER, H_CELLSIZE,
       H_NODATA, H_COUNT };

static lf_result load_asc(const char *path, lf_heightmap *hm, char *err, size_t err_len)
{
    static const char *const names[H_COUNT] = {"ncols", "nrows", "xllcorner", "xllcenter",
                                               "yllcorner", "yllcenter", "cellsize",
                                               "nodata_value"};
    FILE *f = fopen(path, "r");
    if (!f)
        return lf_fail(err, err_len, LF_ERROR_IO, "%s: cannot open: %s", path, strerror(errno));
    tokenizer t = {f, 1, {0}, false};
    double hv[H_COUNT] = {0};
    bool have[H_COUNT] = {0};
    lf_result r = LF_SUCCESS;
    bool more;

    /* Header: "key value" pairs until the first numeric token. */
    while ((more = next_token(&t)) && isalpha((unsigned char)t.tok[0])) {
        int k = -1;
        for (int i = 0; i < H_COUNT; i++) {
            size_t a = 0;
            while (t.tok[a] && names[i][a] && tolower((unsigned char)t.tok[a]) == names[i][a])
                a++;
            if (!t.tok[a] && !names[i][a])
                k = i;
        }
        if (k < 0) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s:%d: unknown header key '%s'", path,
                        t.line, t.tok);
            goto done;
        }
        int key_line = t.line;
        if (!next_token(&t) || !token_number(&t, &hv[k])) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s:%d: %s: expected a number", path,
                        key_line, names[k]);
            goto done;
        }
        have[k] = true;
    }

    const char *missing = !have[H_NCOLS] ? "ncols" : !have[H_NROWS] ? "nrows"
                        : !have[H_CELLSIZE] ? "cellsize"
                        : !have[H_XLLCORNER] && !have[H_XLLCENTER] ? "xllcorner"
                        : !have[H_YLLCORNER] && !have[H_YLLCENTER] ? "yllcorner" : NULL;
    if (missing) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s:%d: missing header key %s", path, t.line,
                    missing);
        goto done;
    }
    double cell = hv[H_CELLSIZE];
    if (!(cell > 0)) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: cellsize must be > 0 (got %g)", path,
                    cell);
        goto done;
    }
    if (hv[H_NCOLS] != floor(hv[H_NCOLS]) || hv[H_NROWS] != floor(hv[H_NROWS]) ||
        hv[H_NCOLS] < GRID_MIN || hv[H_NROWS] < GRID_MIN || hv[H_NCOLS] > GRID_MAX ||
        hv[H_NROWS] > GRID_MAX) {
        r = lf_fail(err, err_len, LF_ERROR_LIMIT,
                    "%s: grid %g x %g must be whole numbers in %d..%d", path, hv[H_NCOLS],
                    hv[H_NROWS], GRID_MIN, GRID_MAX);
        goto done;
    }
    int nx = (int)hv[H_NCOLS], ny = (int)hv[H_NROWS];
    r = alloc_grid(hm, nx, ny, cell, path, err, err_len);
    if (r)
        goto done;
    hm->xll = have[H_XLLCORNER] ? hv[H_XLLCORNER] : hv[H_XLLCENTER] - 0.5 * cell;
    hm->yll = have[H_YLLCORNER] ? hv[H_YLLCORNER] : hv[H_YLLCENTER] - 0.5 * cell;

    size_t total = (size_t)nx * (size_t)ny;
    for (size_t k = 0; k < total; k++) {
        if (k > 0)
            more = next_token(&t);
        if (!more) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                        "%s:%d: truncated: expected %zu values, got %zu", path, t.line, total, k);
            goto fail;
        }
        double v;
        if (!token_number(&t, &v)) {
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s:%d: not a number: '%s%s'", path,
                        t.line, t.tok, t.too_long ? "..." : "");
            goto fail;
        }
        bool nodata = have[H_NODATA] && v == hv[H_NODATA];
        if (!nodata && fabs(v) > FLT_MAX) { /* would be an infinite height */
            r = lf_fail(err, err_len, LF_ERROR_FORMAT, "%s:%d: %s: outside the float range",
                        path, t.line, t.tok);
            goto fail;
        }
        size_t row = k / (size_t)nx, col = k % (size_t)nx; /* file row 0 is north */
        hm->z[((size_t)ny - 1 - row) * (size_t)nx + col] = nodata ? NAN : (float)v;
    }
    if (next_token(&t)) {
        r = lf_fail(err, err_len, LF_ERROR_FORMAT,
                    "%s:%d: more than ncols x nrows = %zu values", path, t.line, total);
        goto fail;
    }
    if (ferror(f)) {
        r = lf_fail(err, err_len, LF_ERROR_IO, "%s: read error: %s", path, strerror(errno));
        goto fail;
    }
    goto done;
fail:
    lf_heightmap_free(hm);
done:
    fclose(f);
    return r;
}

/* ---------------------------------------------------------------- entry point */

#ifdef LF_HAVE_GDAL
/* An .asc DEM's CRS from the .prj beside it (PATH with .asc replaced, in
 * either case), when there is one. */
static lf_result asc_prj(const char *path, lf_heightmap *hm, char *err, size_t err_len)
{
    char prj[LF_PATH_MAX + 8];
    size_t n = strlen(path);
    if (n < 4 || n >= sizeof prj)
        return LF_SUCCESS;
    memcpy(prj, path, n - 4);
    const char *const exts[] = {".prj", ".PRJ"};
    for (int i = 0; i < 2; i++) {
        snprintf(prj + n - 4, sizeof prj - (n - 4), "%s", exts[i]);
        FILE *f = fopen(prj, "rb");
        if (!f)
            continue;
        fclose(f);
        return lf_gdal_read_prj(prj, &hm->crs, err, err_len);
    }
    return LF_SUCCESS;
}

/* A file DEM in a geographic CRS: refused naming it, or with reproject = utm
 * read again through GDAL, warped. A PNG can only be refused. */
static lf_result check_geographic(const lf_terrain_desc *desc, lf_heightmap *hm, char *err,
                                  size_t err_len)
{
    int geo = lf_gdal_crs_is_geographic(hm->crs);
    if (geo == 0)
        return LF_SUCCESS;
    if (geo < 0)
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: CRS '%s' not understood", desc->path,
                       hm->crs);
    if (lf_ends_with_ci(desc->path, ".png"))
        return lf_fail(err, err_len, LF_ERROR_FORMAT,
                       "%s: CRS %s (the sidecar's epsg) is geographic (cells in degrees, not "
                       "metres): give the DEM in a projected CRS (reproject = utm needs a DEM "
                       "GDAL reads with its CRS, e.g. a GeoTIFF)", desc->path, hm->crs);
    lf_heightmap_free(hm);
    return lf_gdal_read_dem(desc->path, desc->cell_m > 0 ? desc->cell_m : 1.0, GRID_MIN,
                            GRID_MAX, desc->reproject, hm, err, err_len);
}

/* Whether the file name (after the last '/') has an extension. */
static bool has_extension(const char *path)
{
    const char *base = strrchr(path, '/');
    const char *dot = strrchr(base ? base + 1 : path, '.');
    return dot && dot[1];
}
#endif

lf_result lf_terrain_build(const lf_terrain_desc *desc, lf_heightmap *out, char *err,
                           size_t err_len)
{
    if (!desc || !out)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "lf_terrain_build: NULL argument");
    memset(out, 0, sizeof *out);
    lf_result r;
    switch (desc->source) {
    case LF_TERRAIN_FLAT:
        r = procedural_grid(desc, out, err, err_len);
        if (!r)
            memset(out->z, 0, (size_t)out->nx * (size_t)out->ny * sizeof *out->z);
        return r;
    case LF_TERRAIN_PLANE:
        if (!(desc->slope_deg >= 0 && desc->slope_deg < 90) || !isfinite(desc->downhill_azimuth_deg))
            return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                           "terrain: slope_deg must be in [0, 90) and the azimuth finite");
        r = procedural_grid(desc, out, err, err_len);
        if (!r)
            build_plane(desc, out);
        return r;
    case LF_TERRAIN_DEFAULT:
    case LF_TERRAIN_VOLCANO:
        r = procedural_grid(desc, out, err, err_len);
        if (!r)
            build_volcano(out);
        return r;
    case LF_TERRAIN_FILE:
#ifdef LF_HAVE_GDAL
        if (lf_ends_with_ci(desc->path, ".png") || lf_ends_with_ci(desc->path, ".asc")) {
            bool png = lf_ends_with_ci(desc->path, ".png");
            r = png ? load_png(desc, out, err, err_len) : load_asc(desc->path, out, err, err_len);
            if (!r && !png)
                r = asc_prj(desc->path, out, err, err_len);
            if (!r)
                r = check_geographic(desc, out, err, err_len);
            if (r)
                lf_heightmap_free(out);
            return r;
        }
        if (has_extension(desc->path))
            return lf_gdal_read_dem(desc->path, desc->cell_m > 0 ? desc->cell_m : 1.0, GRID_MIN,
                                    GRID_MAX, desc->reproject, out, err, err_len);
        return lf_fail(err, err_len, LF_ERROR_FORMAT,
                       "%s: unknown terrain file type (no extension)", desc->path);
#else
        if (lf_ends_with_ci(desc->path, ".png"))
            return load_png(desc, out, err, err_len);
        if (lf_ends_with_ci(desc->path, ".asc"))
            return load_asc(desc->path, out, err, err_len);
        if (lf_ends_with_ci(desc->path, ".tif") || lf_ends_with_ci(desc->path, ".tiff"))
            return lf_fail(err, err_len, LF_ERROR_FORMAT,
                           "%s: GeoTIFF needs a build with GDAL (meson -Dgdal=enabled)",
                           desc->path);
        return lf_fail(err, err_len, LF_ERROR_FORMAT,
                       "%s: unknown terrain file type (expected .png or .asc; other rasters "
                       "need a build with GDAL)", desc->path);
#endif
    }
    return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "terrain: unknown source %d",
                   (int)desc->source);
}

lf_result lf_initial_thickness_read(const lf_scene *scene, lf_heightmap *out, char *err, size_t err_len)
{
    if (!scene || !out)
        return LF_ERROR_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    const char *path = scene->initial.thickness;
    if (!path[0])
        return LF_SUCCESS;
    lf_terrain_desc d = { .source = LF_TERRAIN_FILE };
    snprintf(d.path, sizeof d.path, "%s", path);
    char why[512] = "";
    lf_result r = lf_terrain_build(&d, out, why, sizeof why);
    if (r) {
        lf_heightmap_free(out);
        return lf_fail(err, err_len, r, "[initial] thickness: %s", why);
    }
    return LF_SUCCESS;
}

lf_result lf_initial_check(const lf_heightmap *g, const lf_heightmap *t, const char *name, double *volume, double *area,
                           char *err, size_t err_len)
{
    double c = g->cell_m, ox = g->xll - t->xll, oy = g->yll - t->yll, W = t->nx * t->cell_m, H = t->ny * t->cell_m;
    double V = 0, A = 0, tol = 1e-9 * fmax(W, H);
    if (!g->z || g->nx < 1 || g->ny < 1 || !(c > 0 && isfinite(c)))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "%s: [initial] thickness: an empty grid or a cell size not > 0",
                       name);
    for (int j = 0; j < g->ny; j++)
        for (int i = 0; i < g->nx; i++) {
            float h = g->z[(size_t)j * g->nx + i];
            if (isnan(h) || h == 0)
                continue;
            double x0 = ox + i * c, y0 = oy + j * c;
            const char *bad = !(h > 0 && isfinite(h)) ? "is not >= 0"
                              : x0 < -tol || y0 < -tol || x0 + c > W + tol || y0 + c > H + tol ? "lies outside the terrain"
                                                                                                : NULL;
            if (bad) /* row 0 is the south edge; files count rows from the north */
                return lf_fail(err, err_len, LF_ERROR_FORMAT,
                               "%s: [initial] thickness: %g m at column %d, row %d (from the north; x %g..%g m, y %g..%g m "
                               "on the terrain, which is %g x %g m) %s",
                               name, (double)h, i + 1, g->ny - j, x0, x0 + c, y0, y0 + c, W, H, bad);
            V += h * c * c;
            A += c * c;
        }
    if (!(V > 0))
        return lf_fail(err, err_len, LF_ERROR_FORMAT, "%s: [initial] thickness: no cell holds lava (every value is 0 or NODATA)",
                       name);
    if (volume)
        *volume = V;
    if (area)
        *area = A;
    return LF_SUCCESS;
}
