/*
 * Minimal test macros shared by every test executable: each failed check
 * prints file:line, the expression and the values, and is counted;
 * TEST_SUMMARY() prints the tally and gives main's exit code, which main
 * must return (the compiler warns otherwise, and tests build with -Werror).
 * Exit code 77 (TEST_SKIP) tells meson the test was skipped.
 */
#ifndef LF_TESTUTIL_H
#define LF_TESTUTIL_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#define TEST_SKIP 77

/* lavapipe's thread count is the host's choice (the library leaves the
 * environment alone): the tests take every online core, at most 32, as the
 * tools do (tools/tool_common.h), before main creates a context. */
#if defined(__GNUC__)
__attribute__((constructor)) static void lf_test_lavapipe_threads(void)
{
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (!getenv("LP_NUM_THREADS") && ncpu > 1) {
        char v[16];
        snprintf(v, sizeof v, "%ld", ncpu > 32 ? 32 : ncpu);
        setenv("LP_NUM_THREADS", v, 0);
    }
}
#endif

/* A new folder $TMPDIR/NAME.XXXXXX (TMPDIR unset or empty: /tmp) into buf,
 * made by mkdtemp; false when the name does not fit or mkdtemp fails. */
static inline bool test_mkdtemp(char *buf, size_t len, const char *name)
{
    const char *t = getenv("TMPDIR");
    int n = snprintf(buf, len, "%s/%s.XXXXXX", t && *t ? t : "/tmp", name);
    return n > 0 && (size_t)n < len && mkdtemp(buf) != NULL;
}

static int lf_test_failures;
static int lf_test_checks;

#define REQUIRE(cond)                                                                  \
    do {                                                                               \
        lf_test_checks++;                                                              \
        if (!(cond)) {                                                                 \
            lf_test_failures++;                                                        \
            fprintf(stderr, "%s:%d: FAILED: %s\n", __FILE__, __LINE__, #cond);         \
        }                                                                              \
    } while (0)

/* |a - b| <= eps */
#define REQUIRE_FEQ(a, b, eps)                                                         \
    do {                                                                               \
        double lf_a_ = (double)(a), lf_b_ = (double)(b), lf_e_ = (double)(eps);        \
        lf_test_checks++;                                                              \
        if (!(fabs(lf_a_ - lf_b_) <= lf_e_)) {                                         \
            lf_test_failures++;                                                        \
            fprintf(stderr, "%s:%d: FAILED: %s == %s (+- %g): %.9g vs %.9g\n",         \
                    __FILE__, __LINE__, #a, #b, lf_e_, lf_a_, lf_b_);                  \
        }                                                                              \
    } while (0)

/* |a - b| <= rel * max(|a|, |b|) */
#define REQUIRE_REL(a, b, rel)                                                         \
    do {                                                                               \
        double lf_a_ = (double)(a), lf_b_ = (double)(b), lf_r_ = (double)(rel);        \
        lf_test_checks++;                                                              \
        if (!(fabs(lf_a_ - lf_b_) <= lf_r_ * fmax(fabs(lf_a_), fabs(lf_b_)))) {        \
            lf_test_failures++;                                                        \
            fprintf(stderr, "%s:%d: FAILED: %s == %s (rel %g): %.9g vs %.9g\n",        \
                    __FILE__, __LINE__, #a, #b, lf_r_, lf_a_, lf_b_);                  \
        }                                                                              \
    } while (0)

/* The tally, and main's exit code: 1 if a check failed or none ran (a test
 * that checked nothing has shown nothing), else 0. Its result must be used:
 * `return TEST_SUMMARY();`. */
__attribute__((warn_unused_result)) static inline int lf_test_summary(void)
{
    fprintf(stderr, "%d checks, %d failed\n", lf_test_checks, lf_test_failures);
    if (lf_test_checks == 0)
        fprintf(stderr, "FAILED: no check ran\n");
    return lf_test_failures || lf_test_checks == 0 ? 1 : 0;
}
#define TEST_SUMMARY() lf_test_summary()

/* The shift (sx, sy), within max_shift samples each way, at which b best
 * matches a shifted: argmax over s of the normalised correlation of a(p)
 * with b(p + s) over the w x h images less a margin on every side (margin
 * >= max_shift). Returns that correlation. */
static inline double test_best_shift(const double *a, const double *b, int w, int h, int margin, int max_shift, int *sx,
                                     int *sy)
{
    double best = -2;
    for (int dy = -max_shift; dy <= max_shift; dy++)
        for (int dx = -max_shift; dx <= max_shift; dx++) {
            double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
            int n = 0;
            for (int j = margin; j < h - margin; j++)
                for (int i = margin; i < w - margin; i++) {
                    double x = a[j * w + i], y = b[(j + dy) * w + i + dx];
                    sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y;
                    n++;
                }
            double cov = sab / n - (sa / n) * (sb / n);
            double va = saa / n - (sa / n) * (sa / n), vb = sbb / n - (sb / n) * (sb / n);
            double c = cov / sqrt(fmax(va * vb, 1e-30));
            if (c > best) {
                best = c;
                *sx = dx;
                *sy = dy;
            }
        }
    return best;
}

#endif
