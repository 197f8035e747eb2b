/* Error strings and the log callback plumbing. */
#include <stdio.h>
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
