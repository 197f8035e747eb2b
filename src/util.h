/* Small helpers shared by every part of the library: error strings and logging. */
#ifndef LF_UTIL_H
#define LF_UTIL_H

#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include "lavaflow/lavaflow.h"

#define LF_ARRAY_LEN(a) (sizeof(a) / sizeof((a)[0]))

/* snprintf into err (if non-NULL) and return r, so callers can write
 * `return lf_fail(err, len, LF_ERROR_PARSE, "%s:%d: ...", ...);` */
lf_result lf_fail(char *err, size_t err_len, lf_result r, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

typedef struct lf_logger {
    lf_log_fn fn;
    void *user;
    lf_log_level level;
} lf_logger;

void lf_log(const lf_logger *log, lf_log_level level, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* CRC-32 (ISO 3309, polynomial 0xEDB88320, as PNG and zlib use): start from
 * 0xffffffff, feed the bytes, and complete the value with ^ 0xffffffff. */
uint32_t lf_crc32_update(uint32_t crc, const void *data, size_t n);

/* splitmix64 (Steele, Lea and Flood 2014): advances the state *s and
 * returns the stream's next 64 bits. The ensemble's parameter draws and the
 * DEM perturbation's noise (lf_heightmap_perturb). */
uint64_t lf_splitmix64(uint64_t *s);

/* Box-Muller: from a uniform u in (0, 1] and v in [0, 1), the standard
 * normal sqrt(-2 ln u) cos(2 pi v), and where sin_out is not NULL its
 * independent partner sqrt(-2 ln u) sin(2 pi v) there. */
double lf_box_muller(double u, double v, double *sin_out);

/* Whether next may follow prev in a list of map levels ([ensemble]
 * exceed_thickness_m, arrival_within_s, outline_levels; the tools'
 * --contours and --outline-levels, tool_parse_levels): greater, and
 * differing from it in its %g, the form the maps and features are named and
 * labelled with. */
bool lf_level_follows(double prev, double next);

/* Whether s ends in suffix (lower case), ignoring the case of s: file
 * extensions. */
bool lf_ends_with_ci(const char *s, const char *suffix);

#endif
