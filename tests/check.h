/* check.h — minimal assertion helpers for the C tests: each failed check prints
 * file:line and the values, counts a failure, and the test exits non-zero. */
#ifndef DF_CHECK_H
#define DF_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures = 0;

#define CHECK(cond, ...)                                                        \
    do {                                                                        \
        if (!(cond)) {                                                          \
            fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);     \
            fprintf(stderr, __VA_ARGS__);                                       \
            fputc('\n', stderr);                                                \
            check_failures++;                                                   \
        }                                                                       \
    } while (0)

/* |a-b| <= rtol*max(|a|,|b|) + atol */
#define CHECK_CLOSE(a, b, rtol, atol)                                                          \
    do {                                                                                       \
        double ca_ = (a), cb_ = (b);                                                           \
        double tol_ = (rtol) * fmax(fabs(ca_), fabs(cb_)) + (atol);                            \
        if (!(fabs(ca_ - cb_) <= tol_)) {                                                      \
            fprintf(stderr, "FAIL %s:%d: %s = %.17g vs %s = %.17g (diff %.3g > tol %.3g)\n",   \
                    __FILE__, __LINE__, #a, ca_, #b, cb_, fabs(ca_ - cb_), tol_);              \
            check_failures++;                                                                  \
        }                                                                                      \
    } while (0)

#define CHECK_DONE(name)                                                     \
    do {                                                                     \
        if (check_failures) {                                                \
            fprintf(stderr, "%s: %d check(s) failed\n", name, check_failures); \
            return 1;                                                        \
        }                                                                    \
        printf("%s: ok\n", name);                                            \
        return 0;                                                            \
    } while (0)

#endif
