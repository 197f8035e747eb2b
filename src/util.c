/* Error strings, the log callback plumbing and the small numeric helpers. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "util.h"

const char *lf_result_string(lf_result r)
{
    switch (r) {
    case LF_SUCCESS: return "success";
    case LF_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case LF_ERROR_PARSE: return "parse error";
    case LF_ERROR_IO: return "i/o error";
    case LF_ERROR_FORMAT: return "bad file format";
    case LF_ERROR_NO_DEVICE: return "no suitable Vulkan device";
    case LF_ERROR_VULKAN: return "Vulkan error";
    case LF_ERROR_LIMIT: return "limit exceeded";
    case LF_ERROR_OUT_OF_MEMORY: return "out of memory";
    }
    return "unknown result";
}

lf_result lf_fail(char *err, size_t err_len, lf_result r, const char *fmt, ...)
{
    if (err && err_len) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, err_len, fmt, ap);
        va_end(ap);
    }
    return r;
}

void lf_log(const lf_logger *log, lf_log_level level, const char *fmt, ...)
{
    if (!log || !log->fn || level > log->level)
        return;
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    log->fn(log->user, level, buf);
}

uint32_t lf_crc32_update(uint32_t crc, const void *data, size_t n)
{
    /* a nibble at a time: a 16-entry table, constant, so no lazy set-up races */
    static const uint32_t t[16] = { 0x00000000u, 0x1db71064u, 0x3b6e20c8u, 0x26d930acu, 0x76dc4190u, 0x6b6b51f4u,
                                    0x4db26158u, 0x5005713cu, 0xedb88320u, 0xf00f9344u, 0xd6d6a3e8u, 0xcb61b38cu,
                                    0x9b64c2b0u, 0x86d3d2d4u, 0xa00ae278u, 0xbdbdf21cu };
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        crc = t[(crc ^ p[i]) & 0xfu] ^ (crc >> 4);
        crc = t[(crc ^ (p[i] >> 4)) & 0xfu] ^ (crc >> 4);
    }
    return crc;
}

bool lf_ends_with_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (n < m)
        return false;
    for (size_t i = 0; i < m; i++)
        if (tolower((unsigned char)s[n - m + i]) != suffix[i])
            return false;
    return true;
}

uint64_t lf_splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

double lf_box_muller(double u, double v, double *sin_out)
{
    double r = sqrt(-2.0 * log(u)), a = 2.0 * 3.14159265358979323846 * v;
    if (sin_out)
        *sin_out = r * sin(a);
    return r * cos(a);
}

bool lf_level_follows(double prev, double next)
{
    char a[32], b[32];
    snprintf(a, sizeof a, "%g", prev);
    snprintf(b, sizeof b, "%g", next);
    return next > prev && strcmp(a, b) != 0;
}
