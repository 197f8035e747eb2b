/*
 * Scene files: the INI parser, --set overrides, defaults and the sanity checks.
 * The key set, defaults and error format are fixed, and documented, in
 * docs/FORMATS.md; the key table below is the one source of truth.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

#define LINE_MAX_LEN 4096

/* ---------------------------------------------------------------- defaults */

static void vent_defaults(lf_vent_desc *v, const char *name)
{
    memset(v, 0, sizeof *v);
    snprintf(v->name, sizeof v->name, "%s", name ? name : "");
    v->x_m = 200.0;
    v->y_m = 200.0;
    v->radius_m = 5.0;
    v->start_s = 0.0;
    v->stop_s = INFINITY;
    v->temperature_k = 1420.0;
}

static const double default_output_times[] = {600.0, 1800.0, 3600.0};

void lf_scene_defaults(lf_scene *s)
{
    if (!s)
        return; /* the library never crashes on a NULL argument */
    memset(s, 0, sizeof *s);
    s->terrain.source = LF_TERRAIN_VOLCANO;
    s->terrain.size_m[0] = 400.0;
    s->terrain.size_m[1] = 400.0;
    s->terrain.cell_m = 1.0;
    s->terrain.elevation_unit_m = 1.0;

    s->lava.density_kgm3 = 2700.0;
    s->lava.viscosity_model = LF_VISCOSITY_CONSTANT;
    s->lava.viscosity_pas = 1000.0;
    s->lava.viscosity_b_per_k = 0.04;
    s->lava.vft_a = -4.7;
    s->lava.vft_b = 5429.7;
    s->lava.vft_c = 595.5;
    s->lava.viscosity_max_pas = 1e9;
    s->lava.yield_strength_pa = 0.0;

    s->thermal.ambient_k = 300.0;
    s->thermal.ground_k = 300.0;
    s->thermal.specific_heat_jkgk = 1150.0;
    s->thermal.emissivity = 0.95;
    s->thermal.convection_wm2k = 20.0;
    s->thermal.ground_conductivity_wmk = 2.0;
    s->thermal.lava_conductivity_wmk = 1.5;
    s->thermal.solidus_k = 1270.0;

    s->numerics.particle_spacing_m = 1.0;
    s->numerics.particle_height_m = 1.0;
    s->numerics.kernel_radius_factor = 2.0;
    s->numerics.kernel_growth_max = 8.0;
    s->numerics.velocity_model = LF_VELOCITY_GREEN;
    s->numerics.shape_factor = 2.5;
    s->numerics.cfl = 0.25;
    s->numerics.max_dt_s = 10.0;
    s->numerics.max_particles = 1000000;

    s->run.end_s = 3600.0;
    s->run.n_output_times = (int)LF_ARRAY_LEN(default_output_times);
    for (int i = 0; i < s->run.n_output_times; i++)
        s->run.output_times_s[i] = default_output_times[i];
    s->run.output_every_s = 0.0;
}

/* ---------------------------------------------------------------- key table */

enum section { S_TERRAIN, S_VENT, S_LAVA, S_THERMAL, S_NUMERICS, S_EFFECTS, S_RUN, S_COUNT };
static const char *const section_names[S_COUNT] = {
    "terrain", "vent", "lava", "thermal", "numerics", "effects", "run",
};

enum vtype {
    V_NUM,        /* finite double */
    V_NUM_INF,    /* double, +inf allowed (stop_s) */
    V_BOOL,
    V_COUNT,      /* uint32_t */
    V_SIZE2,      /* double[2] */
    V_SOURCE,     /* terrain.source */
    V_VISC,       /* lf_viscosity_model */
    V_VEL,        /* lf_velocity_model */
    V_RATE_TABLE, /* the vent's rate table */
    V_TIMES,      /* run.output_times_s */
};

typedef struct keydef {
    enum section sec;
    const char *key;
    enum vtype type;
    size_t off; /* offset into the section's struct */
} keydef;

#define KT(f, t) {S_TERRAIN, #f, t, offsetof(lf_terrain_desc, f)}
#define KV(f, t) {S_VENT, #f, t, offsetof(lf_vent_desc, f)}
#define KL(f, t) {S_LAVA, #f, t, offsetof(lf_lava_desc, f)}
#define KH(f, t) {S_THERMAL, #f, t, offsetof(lf_thermal_desc, f)}
#define KN(f, t) {S_NUMERICS, #f, t, offsetof(lf_numerics_desc, f)}
#define KE(f, t) {S_EFFECTS, #f, t, offsetof(lf_effects_desc, f)}
#define KR(f, t) {S_RUN, #f, t, offsetof(lf_run_desc, f)}

static const keydef keys[] = {
    {S_TERRAIN, "source", V_SOURCE, offsetof(lf_terrain_desc, source)},
    KT(size_m, V_SIZE2),
    KT(cell_m, V_NUM),
    KT(slope_deg, V_NUM),
    KT(downhill_azimuth_deg, V_NUM),
    KT(elevation_unit_m, V_NUM),
    KT(elevation_offset_m, V_NUM),

    KV(x_m, V_NUM),
    KV(y_m, V_NUM),
    KV(radius_m, V_NUM),
    KV(volume_m3, V_NUM),
    KV(rate_m3s, V_NUM),
    {S_VENT, "rate_table", V_RATE_TABLE, 0},
    KV(start_s, V_NUM),
    KV(stop_s, V_NUM_INF),
    KV(temperature_k, V_NUM),

    KL(density_kgm3, V_NUM),
    KL(viscosity_model, V_VISC),
    KL(viscosity_pas, V_NUM),
    KL(viscosity_b_per_k, V_NUM),
    KL(viscosity_ref_k, V_NUM),
    KL(vft_a, V_NUM),
    KL(vft_b, V_NUM),
    KL(vft_c, V_NUM),
    KL(viscosity_max_pas, V_NUM),
    KL(yield_strength_pa, V_NUM),

    KH(ambient_k, V_NUM),
    KH(ground_k, V_NUM),
    KH(specific_heat_jkgk, V_NUM),
    KH(emissivity, V_NUM),
    KH(convection_wm2k, V_NUM),
    KH(ground_conductivity_wmk, V_NUM),
    KH(lava_conductivity_wmk, V_NUM),
    KH(solidus_k, V_NUM),

    KN(particle_spacing_m, V_NUM),
    KN(particle_height_m, V_NUM),
    KN(kernel_radius_factor, V_NUM),
    KN(kernel_growth_max, V_NUM),
    KN(velocity_model, V_VEL),
    KN(shape_factor, V_NUM),
    KN(cfl, V_NUM),
    KN(max_dt_s, V_NUM),
    KN(fixed_dt_s, V_NUM),
    KN(max_particles, V_COUNT),

    KE(thermal, V_BOOL),
    KE(solidify, V_BOOL),

    KR(end_s, V_NUM),
    {S_RUN, "output_times_s", V_TIMES, 0},
    KR(output_every_s, V_NUM),
};
#define N_KEYS ((int)LF_ARRAY_LEN(keys))

static int find_section(const char *name)
{
    for (int i = 0; i < S_COUNT; i++)
        if (!strcmp(name, section_names[i]))
            return i;
    return -1;
}

static int find_key(int sec, const char *key)
{
    for (int i = 0; i < N_KEYS; i++)
        if ((int)keys[i].sec == sec && !strcmp(keys[i].key, key))
            return i;
    return -1;
}

static int key_index(int sec, const char *key)
{
    int k = find_key(sec, key);
    return k < 0 ? 0 : k; /* only used with names from the table */
}

/* ---------------------------------------------------------------- parser state */

typedef struct parser {
    lf_scene *scene;
    const char *file;        /* as the user spelled it, for messages */
    char dir[LF_PATH_MAX];   /* directory that relative paths resolve against; "" = cwd */
    int line;
    int section_line[S_COUNT]; /* first line of each non-vent section, 0 = not seen */
    int sec, vent;             /* current section and vent index */
    int key_line[N_KEYS];      /* line of each key in the current section instance */
    bool set[N_KEYS];          /* key given anywhere (file or --set) */
    char *err;
    size_t err_len;
} parser;

/* ---------------------------------------------------------------- string helpers */

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

static bool ieq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return false;
    return *a == *b;
}

static bool ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && ieq(s + n - m, suffix);
}

/* 0: ok, 1: not a number, 2: not finite (or NaN). */
static int parse_number(const char *s, bool allow_inf, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0')
        return 1;
    if (isnan(v) || (isinf(v) && (!allow_inf || v < 0)))
        return 2;
    *out = v;
    return 0;
}

/* ---------------------------------------------------------------- value parsing */

/* `where` is "FILE:LINE: [section] key" or "--set section.key". */
#define FAIL(p, ...) lf_fail((p)->err, (p)->err_len, LF_ERROR_PARSE, __VA_ARGS__)

static lf_result number_or_fail(parser *p, const char *where, const char *s, bool allow_inf,
                                double *out)
{
    int r = parse_number(s, allow_inf, out);
    if (r == 1)
        return FAIL(p, "%s: not a number: '%s'", where, s);
    if (r == 2)
        return FAIL(p, "%s: must be a finite number: '%s'", where, s);
    return LF_SUCCESS;
}

/* Splits s in place at commas into at most max trimmed items; empty items are an error. */
static int split_commas(char *s, char **items, int max)
{
    int n = 0;
    for (;;) {
        char *comma = strchr(s, ',');
        if (comma)
            *comma = '\0';
        if (n == max)
            return -1;
        items[n] = trim(s);
        if (!items[n][0])
            return -2;
        n++;
        if (!comma)
            return n;
        s = comma + 1;
    }
}

static lf_result parse_bool(parser *p, const char *where, const char *v, bool *out)
{
    static const char *const yes[] = {"on", "true", "yes", "1"};
    static const char *const no[] = {"off", "false", "no", "0"};
    for (size_t i = 0; i < LF_ARRAY_LEN(yes); i++) {
        if (ieq(v, yes[i])) {
            *out = true;
            return LF_SUCCESS;
        }
        if (ieq(v, no[i])) {
            *out = false;
            return LF_SUCCESS;
        }
    }
    return FAIL(p, "%s: expected on or off, got '%s'", where, v);
}

static lf_result parse_source(parser *p, const char *where, char *v, bool from_file,
                              lf_terrain_desc *t)
{
    if (ieq(v, "flat")) {
        t->source = LF_TERRAIN_FLAT;
        return LF_SUCCESS;
    }
    if (ieq(v, "plane")) {
        t->source = LF_TERRAIN_PLANE;
        return LF_SUCCESS;
    }
    if (ieq(v, "volcano")) {
        t->source = LF_TERRAIN_VOLCANO;
        return LF_SUCCESS;
    }
    /* Allow a quoted path, e.g. one with spaces. */
    size_t n = strlen(v);
    if (n >= 2 && v[0] == '"' && v[n - 1] == '"') {
        v[n - 1] = '\0';
        v++;
    }
    if (!ends_with_ci(v, ".png") && !ends_with_ci(v, ".asc"))
        return FAIL(p, "%s: unknown terrain source '%s' (expected flat, plane, volcano, "
                       "or a .png or .asc file)", where, v);
    /* Scene-file paths are relative to the scene file; --set paths to the cwd. */
    int w;
    if (from_file && v[0] != '/' && p->dir[0])
        w = snprintf(t->path, sizeof t->path, "%s/%s", p->dir, v);
    else
        w = snprintf(t->path, sizeof t->path, "%s", v);
    if (w < 0 || (size_t)w >= sizeof t->path)
        return FAIL(p, "%s: path too long (limit %d bytes)", where, LF_PATH_MAX - 1);
    t->source = LF_TERRAIN_FILE;
    return LF_SUCCESS;
}

static lf_result parse_rate_table(parser *p, const char *where, char *v, lf_vent_desc *vent)
{
    char *items[LF_MAX_RATE_POINTS];
    int n = split_commas(v, items, LF_MAX_RATE_POINTS);
    if (n == -1)
        return FAIL(p, "%s: more than %d points", where, LF_MAX_RATE_POINTS);
    if (n < 0)
        return FAIL(p, "%s: empty entry (expected t_s:rate_m3s, ...)", where);
    for (int i = 0; i < n; i++) {
        char *colon = strchr(items[i], ':');
        if (!colon)
            return FAIL(p, "%s: expected t_s:rate_m3s, got '%s'", where, items[i]);
        *colon = '\0';
        double t, q;
        lf_result r = number_or_fail(p, where, trim(items[i]), false, &t);
        if (!r)
            r = number_or_fail(p, where, trim(colon + 1), false, &q);
        if (r)
            return r;
        if (i > 0 && !(t > vent->rate_t_s[i - 1]))
            return FAIL(p, "%s: times must increase (%g after %g)", where, t,
                        vent->rate_t_s[i - 1]);
        vent->rate_t_s[i] = t;
        vent->rate_q_m3s[i] = q;
    }
    vent->n_rate_points = n;
    return LF_SUCCESS;
}

static lf_result parse_times(parser *p, const char *where, char *v, lf_run_desc *run)
{
    char *items[LF_MAX_OUTPUT_TIMES];
    int n = split_commas(v, items, LF_MAX_OUTPUT_TIMES);
    if (n == -1)
        return FAIL(p, "%s: more than %d times (use output_every_s)", where,
                    LF_MAX_OUTPUT_TIMES);
    if (n < 0)
        return FAIL(p, "%s: empty entry in the list", where);
    double t[LF_MAX_OUTPUT_TIMES];
    for (int i = 0; i < n; i++) {
        lf_result r = number_or_fail(p, where, items[i], false, &t[i]);
        if (r)
            return r;
        if (i > 0 && !(t[i] > t[i - 1]))
            return FAIL(p, "%s: times must increase (%g after %g)", where, t[i], t[i - 1]);
    }
    memcpy(run->output_times_s, t, (size_t)n * sizeof t[0]);
    run->n_output_times = n;
    run->output_every_s = 0.0; /* an explicit list replaces a period given earlier */
    return LF_SUCCESS;
}

/* Applies one key=value to base (the section's struct). */
static lf_result apply_value(parser *p, const char *where, int k, char *v, void *base,
                             bool from_file)
{
    const keydef *kd = &keys[k];
    void *field = (char *)base + kd->off;
    if (!v[0])
        return FAIL(p, "%s: missing value", where);
    p->set[k] = true;

    switch (kd->type) {
    case V_NUM:
    case V_NUM_INF:
        return number_or_fail(p, where, v, kd->type == V_NUM_INF, (double *)field);
    case V_BOOL:
        return parse_bool(p, where, v, (bool *)field);
    case V_COUNT: {
        double d;
        lf_result r = number_or_fail(p, where, v, false, &d);
        if (r)
            return r;
        if (d != floor(d) || d < 0 || d > 4294967295.0)
            return FAIL(p, "%s: expected a whole number in [0, 4294967295], got '%s'", where, v);
        *(uint32_t *)field = (uint32_t)d;
        return LF_SUCCESS;
    }
    case V_SIZE2: {
        double d[2];
        int n = 0;
        char *s = v;
        while (*s) {
            while (isspace((unsigned char)*s) || *s == ',')
                s++;
            if (!*s)
                break;
            char *tok = s;
            while (*s && !isspace((unsigned char)*s) && *s != ',')
                s++;
            char save = *s;
            *s = '\0';
            if (n == 2)
                return FAIL(p, "%s: expected two numbers (x y), got '%s ...'", where, v);
            lf_result r = number_or_fail(p, where, tok, false, &d[n++]);
            *s = save;
            if (r)
                return r;
        }
        if (n == 1)
            d[1] = d[0]; /* one number: a square domain */
        ((double *)field)[0] = d[0];
        ((double *)field)[1] = d[1];
        return LF_SUCCESS;
    }
    case V_SOURCE:
        return parse_source(p, where, v, from_file, (lf_terrain_desc *)base);
    case V_VISC: {
        lf_viscosity_model *m = field;
        if (ieq(v, "constant"))
            *m = LF_VISCOSITY_CONSTANT;
        else if (ieq(v, "exponential"))
            *m = LF_VISCOSITY_EXPONENTIAL;
        else if (ieq(v, "vft"))
            *m = LF_VISCOSITY_VFT;
        else
            return FAIL(p, "%s: expected constant, exponential or vft, got '%s'", where, v);
        return LF_SUCCESS;
    }
    case V_VEL: {
        lf_velocity_model *m = field;
        if (ieq(v, "local"))
            *m = LF_VELOCITY_LOCAL;
        else if (ieq(v, "green"))
            *m = LF_VELOCITY_GREEN;
        else if (ieq(v, "green_series"))
            *m = LF_VELOCITY_GREEN_SERIES;
        else if (ieq(v, "explicit"))
            *m = LF_VELOCITY_EXPLICIT;
        else
            return FAIL(p, "%s: expected local, green, green_series or explicit, got '%s'",
                        where, v);
        return LF_SUCCESS;
    }
    case V_RATE_TABLE:
        return parse_rate_table(p, where, v, (lf_vent_desc *)base);
    case V_TIMES:
        return parse_times(p, where, v, (lf_run_desc *)base);
    }
    return FAIL(p, "%s: internal error: bad key type", where);
}

static void *section_base(lf_scene *s, int sec, int vent)
{
    switch (sec) {
    case S_TERRAIN: return &s->terrain;
    case S_VENT: return &s->vents[vent];
    case S_LAVA: return &s->lava;
    case S_THERMAL: return &s->thermal;
    case S_NUMERICS: return &s->numerics;
    case S_EFFECTS: return &s->effects;
    case S_RUN: return &s->run;
    }
    return NULL;
}

static int find_vent(const lf_scene *s, const char *name)
{
    for (int i = 0; i < s->n_vents; i++)
        if (!strcmp(s->vents[i].name, name))
            return i;
    return -1;
}

static bool valid_vent_name(const char *name)
{
    if (!name[0] || strlen(name) >= sizeof(((lf_vent_desc *)0)->name))
        return false;
    for (const char *c = name; *c; c++)
        if (!isalnum((unsigned char)*c) && *c != '_' && *c != '-')
            return false;
    return true;
}

/* ---------------------------------------------------------------- INI file */

static lf_result parse_section_header(parser *p, char *line)
{
    size_t n = strlen(line);
    if (line[n - 1] != ']')
        return FAIL(p, "%s:%d: expected ']' at the end of '%s'", p->file, p->line, line);
    line[n - 1] = '\0';
    char *inner = trim(line + 1);
    char *name = inner;
    while (*name && !isspace((unsigned char)*name))
        name++;
    if (*name)
        *name++ = '\0';
    name = trim(name);

    int sec = find_section(inner);
    if (sec < 0)
        return FAIL(p, "%s:%d: [%s]: unknown section (expected terrain, vent, lava, thermal, "
                       "numerics, effects or run)", p->file, p->line, inner);
    if (sec == S_VENT) {
        if (name[0] && !valid_vent_name(name))
            return FAIL(p, "%s:%d: [vent %s]: bad vent name (letters, digits, '_' and '-', "
                           "at most 63)", p->file, p->line, name);
        if (name[0] && find_vent(p->scene, name) >= 0)
            return FAIL(p, "%s:%d: [vent %s]: duplicate vent name", p->file, p->line, name);
        if (p->scene->n_vents == LF_MAX_VENTS)
            return FAIL(p, "%s:%d: [vent%s%s]: too many vents (at most %d)", p->file, p->line,
                        name[0] ? " " : "", name, LF_MAX_VENTS);
        p->vent = p->scene->n_vents++;
        vent_defaults(&p->scene->vents[p->vent], name);
    } else {
        if (name[0])
            return FAIL(p, "%s:%d: [%s %s]: only [vent] sections take a name", p->file,
                        p->line, inner, name);
        if (p->section_line[sec])
            return FAIL(p, "%s:%d: [%s]: duplicate section (first at line %d)", p->file,
                        p->line, inner, p->section_line[sec]);
        p->section_line[sec] = p->line;
    }
    p->sec = sec;
    memset(p->key_line, 0, sizeof p->key_line);
    return LF_SUCCESS;
}

static void section_label(const parser *p, char *buf, size_t len)
{
    if (p->sec == S_VENT && p->scene->vents[p->vent].name[0])
        snprintf(buf, len, "vent %s", p->scene->vents[p->vent].name);
    else
        snprintf(buf, len, "%s", section_names[p->sec]);
}

static lf_result parse_key_line(parser *p, char *line)
{
    char *eq = strchr(line, '=');
    if (!eq)
        return FAIL(p, "%s:%d: expected 'key = value' or '[section]', got '%s'", p->file,
                    p->line, line);
    *eq = '\0';
    char *key = trim(line), *value = trim(eq + 1);
    if (!key[0])
        return FAIL(p, "%s:%d: missing key before '='", p->file, p->line);
    if (p->sec < 0)
        return FAIL(p, "%s:%d: %s: key outside any section", p->file, p->line, key);

    char label[96], where[LINE_MAX_LEN + 256];
    section_label(p, label, sizeof label);
    snprintf(where, sizeof where, "%s:%d: [%s] %s", p->file, p->line, label, key);
    int k = find_key(p->sec, key);
    if (k < 0)
        return FAIL(p, "%s: unknown key", where);
    if (p->key_line[k])
        return FAIL(p, "%s: duplicate key (first at line %d)", where, p->key_line[k]);
    p->key_line[k] = p->line;
    return apply_value(p, where, k, value, section_base(p->scene, p->sec, p->vent), true);
}

static lf_result parse_file(parser *p, const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return lf_fail(p->err, p->err_len, LF_ERROR_IO, "%s: cannot open: %s", path,
                       strerror(errno));

    /* Relative terrain paths resolve against the scene file's directory. */
    const char *slash = strrchr(path, '/');
    if (slash) {
        size_t n = (size_t)(slash - path);
        if (n == 0)
            n = 1; /* "/scene.ini" */
        if (n >= sizeof p->dir)
            n = sizeof p->dir - 1;
        memcpy(p->dir, path, n);
        p->dir[n] = '\0';
    }

    char buf[LINE_MAX_LEN];
    lf_result r = LF_SUCCESS;
    while (!r && fgets(buf, sizeof buf, f)) {
        p->line++;
        size_t n = strlen(buf);
        if (n == sizeof buf - 1 && buf[n - 1] != '\n' && !feof(f)) {
            r = FAIL(p, "%s:%d: line longer than %d bytes", p->file, p->line, LINE_MAX_LEN - 2);
            break;
        }
        /* fgets stopped short of a newline, and not at the end: a NUL byte, which
         * would hide the rest of the line (and split a long one in two). */
        if (n < sizeof buf - 1 && (n == 0 || buf[n - 1] != '\n') && !feof(f)) {
            r = FAIL(p, "%s:%d: NUL byte in the line (not a text file?)", p->file, p->line);
            break;
        }
        char *line = buf;
        if (p->line == 1 && !memcmp(line, "\xEF\xBB\xBF", 3))
            line += 3; /* UTF-8 byte-order mark */
        line[strcspn(line, "#;")] = '\0';
        line = trim(line);
        if (!line[0])
            continue;
        r = line[0] == '[' ? parse_section_header(p, line) : parse_key_line(p, line);
    }
    if (!r && ferror(f))
        r = lf_fail(p->err, p->err_len, LF_ERROR_IO, "%s: read error: %s", path,
                    strerror(errno));
    fclose(f);
    return r;
}

/* ---------------------------------------------------------------- --set overrides */

static lf_result apply_override(parser *p, const char *ov)
{
    char buf[LINE_MAX_LEN];
    if (strlen(ov) >= sizeof buf)
        return FAIL(p, "--set: override longer than %d bytes", LINE_MAX_LEN - 1);
    strcpy(buf, ov);
    char *eq = strchr(buf, '=');
    if (!eq)
        return FAIL(p, "--set %s: expected SECTION.KEY=VALUE", trim(buf));
    *eq = '\0';
    char *lhs = trim(buf), *value = trim(eq + 1);

    char where[LINE_MAX_LEN + 16];
    snprintf(where, sizeof where, "--set %s", lhs);
    char *dot1 = strchr(lhs, '.');
    if (!dot1)
        return FAIL(p, "%s: expected SECTION.KEY=VALUE", where);
    *dot1 = '\0';
    char *sec_name = lhs, *key = dot1 + 1, *vent_name = NULL;
    char *dot2 = strchr(key, '.');
    int sec = find_section(sec_name);
    if (sec < 0)
        return FAIL(p, "%s: unknown section '%s'", where, sec_name);
    if (dot2) {
        if (sec != S_VENT)
            return FAIL(p, "%s: expected SECTION.KEY (only vent.NAME.KEY has three parts)", where);
        *dot2 = '\0';
        vent_name = key;
        key = dot2 + 1;
    }
    int k = find_key(sec, key);
    if (k < 0)
        return FAIL(p, "%s: unknown key", where);

    int vent = 0;
    if (sec == S_VENT) {
        if (vent_name) {
            if (!valid_vent_name(vent_name))
                return FAIL(p, "%s: bad vent name '%s'", where, vent_name);
            vent = find_vent(p->scene, vent_name);
        } else {
            vent = p->scene->n_vents ? 0 : -1;
        }
        if (vent < 0) {
            /* Like a new [vent NAME] section: lets --set add vents. */
            if (p->scene->n_vents == LF_MAX_VENTS)
                return FAIL(p, "%s: too many vents (at most %d)", where, LF_MAX_VENTS);
            vent = p->scene->n_vents++;
            vent_defaults(&p->scene->vents[vent], vent_name);
        }
    }
    return apply_value(p, where, k, value, section_base(p->scene, sec, vent), false);
}

/* ---------------------------------------------------------------- load */

lf_result lf_scene_load(lf_scene *scene, const char *path, const char *const *overrides,
                        int n_overrides, char *err, size_t err_len)
{
    if (!scene || n_overrides < 0 || (n_overrides > 0 && !overrides))
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT,
                       "lf_scene_load: bad arguments");
    if (err && err_len)
        err[0] = '\0';
    lf_scene_defaults(scene);

    parser *p = calloc(1, sizeof *p);
    if (!p)
        return lf_fail(err, err_len, LF_ERROR_OUT_OF_MEMORY, "out of memory");
    p->scene = scene;
    p->file = path;
    p->sec = -1;
    p->err = err;
    p->err_len = err_len;

    lf_result r = path ? parse_file(p, path) : LF_SUCCESS;
    for (int i = 0; !r && i < n_overrides; i++)
        r = overrides[i] ? apply_override(p, overrides[i])
                         : FAIL(p, "--set: NULL override");

    if (!r) {
        /* A file terrain with no explicit cell_m / elevation_unit_m takes them from the
         * PNG's JSON sidecar (0 = "not given", see lf_terrain_build), else 1. */
        lf_terrain_desc *t = &scene->terrain;
        if (t->source == LF_TERRAIN_FILE) {
            if (!p->set[key_index(S_TERRAIN, "cell_m")])
                t->cell_m = 0.0;
            if (!p->set[key_index(S_TERRAIN, "elevation_unit_m")])
                t->elevation_unit_m = 0.0;
        }
        /* end_s alone: keep the default output times that fall before it, plus end_s. */
        lf_run_desc *run = &scene->run;
        if (p->set[key_index(S_RUN, "end_s")] && !p->set[key_index(S_RUN, "output_times_s")] &&
            !p->set[key_index(S_RUN, "output_every_s")]) {
            int n = 0;
            for (size_t i = 0; i < LF_ARRAY_LEN(default_output_times); i++)
                if (default_output_times[i] < run->end_s)
                    run->output_times_s[n++] = default_output_times[i];
            run->output_times_s[n++] = run->end_s;
            run->n_output_times = n;
        }
    }
    free(p);
    return r;
}

/* ---------------------------------------------------------------- validate */

typedef struct checker {
    const char *name;
    char *err;
    size_t err_len;
    lf_result r;
} checker;

/* Records the first failure only, so the message names the first bad key. */
static bool check(checker *c, bool ok, const char *sec, const char *key, const char *what,
                  double got)
{
    if (ok || c->r)
        return ok;
    c->r = lf_fail(c->err, c->err_len, LF_ERROR_INVALID_ARGUMENT, "%s: [%s] %s: %s (got %g)",
                   c->name, sec, key, what, got);
    return false;
}

#define POS(c, sec, key, v) check(c, isfinite(v) && (v) > 0, sec, key, "must be > 0", v)
#define NONNEG(c, sec, key, v) check(c, isfinite(v) && (v) >= 0, sec, key, "must be >= 0", v)
#define FINITE(c, sec, key, v) check(c, isfinite(v), sec, key, "must be finite", v)
#define AT_MOST(c, sec, key, v, max) \
    check(c, (v) <= (max), sec, key, "must be at most " #max, v)

/* Largest grid side lf_terrain_build accepts; see terrain.c. */
#define GRID_MAX 16384
/* More outputs than this is surely a typo in output_every_s. */
#define MAX_PERIODIC_OUTPUTS 100000

lf_result lf_scene_validate(const lf_scene *s, const char *scene_name, char *err,
                            size_t err_len)
{
    if (!s)
        return lf_fail(err, err_len, LF_ERROR_INVALID_ARGUMENT, "lf_scene_validate: NULL scene");
    checker cc = {scene_name ? scene_name : "scene", err, err_len, LF_SUCCESS}, *c = &cc;

    /* terrain */
    const lf_terrain_desc *t = &s->terrain;
    bool procedural = t->source != LF_TERRAIN_FILE;
    check(c, t->source >= LF_TERRAIN_DEFAULT && t->source <= LF_TERRAIN_FILE, "terrain",
          "source", "unknown terrain source", (double)t->source);
    if (procedural) {
        POS(c, "terrain", "size_m", t->size_m[0]);
        POS(c, "terrain", "size_m", t->size_m[1]);
        POS(c, "terrain", "cell_m", t->cell_m);
        if (!c->r) {
            for (int a = 0; a < 2; a++) {
                double n = floor(t->size_m[a] / t->cell_m + 0.5);
                check(c, n >= 2, "terrain", "size_m", "must be at least 2 cells (cell_m)",
                      t->size_m[a]);
                check(c, n <= GRID_MAX, "terrain", "size_m",
                      "must be at most 16384 cells (cell_m)", t->size_m[a]);
            }
        }
        if (t->source == LF_TERRAIN_PLANE) {
            check(c, isfinite(t->slope_deg) && t->slope_deg >= 0 && t->slope_deg < 90,
                  "terrain", "slope_deg", "must be in [0, 90)", t->slope_deg);
            FINITE(c, "terrain", "downhill_azimuth_deg", t->downhill_azimuth_deg);
        }
    } else {
        check(c, t->path[0] != '\0', "terrain", "source", "empty path", 0);
        /* 0 means "from the sidecar, else 1" (see lf_scene_load). */
        NONNEG(c, "terrain", "cell_m", t->cell_m);
        check(c, isfinite(t->elevation_unit_m) && t->elevation_unit_m >= 0, "terrain",
              "elevation_unit_m", "must be >= 0", t->elevation_unit_m);
        FINITE(c, "terrain", "elevation_offset_m", t->elevation_offset_m);
    }

    /* vents */
    check(c, s->n_vents >= 0 && s->n_vents <= LF_MAX_VENTS, "vent", "count",
          "too many vents", s->n_vents);
    for (int i = 0; !c->r && i < s->n_vents; i++) {
        const lf_vent_desc *v = &s->vents[i];
        char sec[96];
        if (v->name[0])
            snprintf(sec, sizeof sec, "vent %s", v->name);
        else if (s->n_vents > 1)
            snprintf(sec, sizeof sec, "vent #%d", i + 1);
        else
            snprintf(sec, sizeof sec, "vent");
        FINITE(c, sec, "x_m", v->x_m);
        FINITE(c, sec, "y_m", v->y_m);
        if (procedural) {
            check(c, v->x_m >= 0 && v->x_m <= t->size_m[0], sec, "x_m",
                  "must be inside the terrain [0, size_m x]", v->x_m);
            check(c, v->y_m >= 0 && v->y_m <= t->size_m[1], sec, "y_m",
                  "must be inside the terrain [0, size_m y]", v->y_m);
            check(c, v->radius_m <= fmax(t->size_m[0], t->size_m[1]), sec, "radius_m",
                  "must not exceed the terrain size", v->radius_m);
        }
        POS(c, sec, "radius_m", v->radius_m);
        NONNEG(c, sec, "volume_m3", v->volume_m3);
        NONNEG(c, sec, "rate_m3s", v->rate_m3s);
        check(c, v->n_rate_points >= 0 && v->n_rate_points <= LF_MAX_RATE_POINTS, sec,
              "rate_table", "too many points", v->n_rate_points);
        for (int j = 0; !c->r && j < v->n_rate_points; j++) {
            NONNEG(c, sec, "rate_table", v->rate_t_s[j]);
            NONNEG(c, sec, "rate_table", v->rate_q_m3s[j]);
            if (j > 0)
                check(c, v->rate_t_s[j] > v->rate_t_s[j - 1], sec, "rate_table",
                      "times must increase", v->rate_t_s[j]);
        }
        NONNEG(c, sec, "start_s", v->start_s);
        check(c, !isnan(v->stop_s) && v->stop_s >= v->start_s, sec, "stop_s",
              "must be >= start_s", v->stop_s);
        POS(c, sec, "temperature_k", v->temperature_k);
        AT_MOST(c, sec, "temperature_k", v->temperature_k, 5000);
        if (s->lava.viscosity_model == LF_VISCOSITY_VFT)
            check(c, v->temperature_k > s->lava.vft_c, sec, "temperature_k",
                  "must be above [lava] vft_c for the vft model", v->temperature_k);
    }

    /* lava */
    const lf_lava_desc *l = &s->lava;
    check(c, l->viscosity_model >= LF_VISCOSITY_DEFAULT && l->viscosity_model <= LF_VISCOSITY_VFT,
          "lava", "viscosity_model", "unknown model", (double)l->viscosity_model);
    POS(c, "lava", "density_kgm3", l->density_kgm3);
    AT_MOST(c, "lava", "density_kgm3", l->density_kgm3, 1e5);
    POS(c, "lava", "viscosity_pas", l->viscosity_pas);
    AT_MOST(c, "lava", "viscosity_pas", l->viscosity_pas, 1e15);
    NONNEG(c, "lava", "viscosity_b_per_k", l->viscosity_b_per_k);
    AT_MOST(c, "lava", "viscosity_b_per_k", l->viscosity_b_per_k, 10);
    NONNEG(c, "lava", "viscosity_ref_k", l->viscosity_ref_k);
    AT_MOST(c, "lava", "viscosity_ref_k", l->viscosity_ref_k, 5000);
    FINITE(c, "lava", "vft_a", l->vft_a);
    FINITE(c, "lava", "vft_b", l->vft_b);
    NONNEG(c, "lava", "vft_c", l->vft_c);
    POS(c, "lava", "viscosity_max_pas", l->viscosity_max_pas);
    AT_MOST(c, "lava", "viscosity_max_pas", l->viscosity_max_pas, 1e20);
    if (l->viscosity_model != LF_VISCOSITY_VFT)
        check(c, l->viscosity_max_pas >= l->viscosity_pas, "lava", "viscosity_max_pas",
              "must be >= viscosity_pas", l->viscosity_max_pas);
    NONNEG(c, "lava", "yield_strength_pa", l->yield_strength_pa);
    AT_MOST(c, "lava", "yield_strength_pa", l->yield_strength_pa, 1e9);

    /* thermal */
    const lf_thermal_desc *h = &s->thermal;
    NONNEG(c, "thermal", "ambient_k", h->ambient_k); /* 0 K: the radiative closed form */
    AT_MOST(c, "thermal", "ambient_k", h->ambient_k, 5000);
    NONNEG(c, "thermal", "ground_k", h->ground_k);
    AT_MOST(c, "thermal", "ground_k", h->ground_k, 5000);
    POS(c, "thermal", "specific_heat_jkgk", h->specific_heat_jkgk);
    check(c, h->emissivity >= 0 && h->emissivity <= 1, "thermal", "emissivity",
          "must be in [0, 1]", h->emissivity);
    NONNEG(c, "thermal", "convection_wm2k", h->convection_wm2k);
    AT_MOST(c, "thermal", "convection_wm2k", h->convection_wm2k, 1e6);
    NONNEG(c, "thermal", "ground_conductivity_wmk", h->ground_conductivity_wmk);
    AT_MOST(c, "thermal", "ground_conductivity_wmk", h->ground_conductivity_wmk, 1e4);
    NONNEG(c, "thermal", "lava_conductivity_wmk", h->lava_conductivity_wmk);
    AT_MOST(c, "thermal", "lava_conductivity_wmk", h->lava_conductivity_wmk, 1e4);
    POS(c, "thermal", "solidus_k", h->solidus_k);
    AT_MOST(c, "thermal", "solidus_k", h->solidus_k, 5000);

    /* numerics */
    const lf_numerics_desc *n = &s->numerics;
    POS(c, "numerics", "particle_spacing_m", n->particle_spacing_m);
    if (procedural)
        check(c, n->particle_spacing_m <= fmin(t->size_m[0], t->size_m[1]), "numerics",
              "particle_spacing_m", "must not exceed the terrain size", n->particle_spacing_m);
    POS(c, "numerics", "particle_height_m", n->particle_height_m);
    AT_MOST(c, "numerics", "particle_height_m", n->particle_height_m, 1000);
    POS(c, "numerics", "kernel_radius_factor", n->kernel_radius_factor);
    AT_MOST(c, "numerics", "kernel_radius_factor", n->kernel_radius_factor, 100);
    check(c, isfinite(n->kernel_growth_max) && n->kernel_growth_max >= 1, "numerics",
          "kernel_growth_max", "must be >= 1", n->kernel_growth_max);
    AT_MOST(c, "numerics", "kernel_growth_max", n->kernel_growth_max, 100);
    check(c, n->velocity_model >= LF_VELOCITY_DEFAULT && n->velocity_model <= LF_VELOCITY_EXPLICIT,
          "numerics", "velocity_model", "unknown model", (double)n->velocity_model);
    POS(c, "numerics", "shape_factor", n->shape_factor);
    AT_MOST(c, "numerics", "shape_factor", n->shape_factor, 100);
    check(c, isfinite(n->cfl) && n->cfl > 0 && n->cfl <= 1, "numerics", "cfl",
          "must be in (0, 1]", n->cfl);
    POS(c, "numerics", "max_dt_s", n->max_dt_s);
    NONNEG(c, "numerics", "fixed_dt_s", n->fixed_dt_s);
    check(c, n->max_particles >= 1, "numerics", "max_particles", "must be >= 1",
          (double)n->max_particles);

    /* effects */
    check(c, !s->effects.solidify || s->effects.thermal, "effects", "solidify",
          "needs thermal = on", 1);

    /* run */
    const lf_run_desc *run = &s->run;
    NONNEG(c, "run", "end_s", run->end_s);
    NONNEG(c, "run", "output_every_s", run->output_every_s);
    if (run->output_every_s > 0) {
        check(c, run->end_s / run->output_every_s <= MAX_PERIODIC_OUTPUTS, "run",
              "output_every_s", "gives more than 100000 outputs", run->output_every_s);
    } else {
        check(c, run->n_output_times >= 1 && run->n_output_times <= LF_MAX_OUTPUT_TIMES, "run",
              "output_times_s", "needs 1 to 256 times (or output_every_s)",
              run->n_output_times);
        for (int i = 0; !c->r && i < run->n_output_times; i++) {
            double ti = run->output_times_s[i];
            check(c, isfinite(ti) && ti >= 0 && ti <= run->end_s, "run", "output_times_s",
                  "must lie in [0, end_s]", ti);
            if (i > 0)
                check(c, ti > run->output_times_s[i - 1], "run", "output_times_s",
                      "times must increase", ti);
        }
    }
    return c->r;
}
