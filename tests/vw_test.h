/* vw_test.h: the test harness. Each tests/test_<module>.c has a main() that calls VW_RUN(fn) for
 * each test function and returns vw_test_finish(). Checks print both values on failure and go on;
 * REQUIREs stop the current test function. The summary line counts passed and failed checks. */
#ifndef VW_TEST_H
#define VW_TEST_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/alloc.h"
#include "core/status.h"

extern int vw_test_failed_checks;
extern int vw_test_passed_checks;
extern const char *vw_test_current;

void vw_test_fail(const char *file, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
int vw_test_finish(void);
/* A fresh empty folder under the build's tmp dir for this test (e.g. "tmp/test_ply/roundtrip"). */
const char *vw_test_tmpdir(const char *name);
/* Path to a shared dataset (VW_DATA env), or NULL when it is absent. */
const char *vw_test_data(const char *relative);
/* 1 when the file at path holds needle (0 too when it cannot be read). */
int vw_test_file_has(const char *path, const char *needle);
/* The file's bytes with a terminating NUL (free it), or NULL when it cannot be read. */
char *vw_test_read(const char *path);
/* 1 when the two files can be read and hold the same bytes. */
int vw_test_same_file(const char *a, const char *b);
/* Runs `$VW_VEGGIE ARGS` (args are shell words), its stdout and stderr into log; its exit code,
 * or -1 when it did not exit. */
int vw_test_veggie(const char *args, const char *log);

/* A counting allocator: calls and live blocks counted, and every call from the fail_at-th on
 * fails (0: none), to show where a module allocates and that it hands everything back when one
 * of its blocks cannot be had. */
typedef struct vw_test_counting {
    long calls, live;
    long fail_at;
} vw_test_counting;
/* An allocator over c (which must outlive it). */
vw_allocator vw_test_counting_allocator(vw_test_counting *c);

#define VW_RUN(fn)                                                                                                     \
    do {                                                                                                               \
        int before_ = vw_test_failed_checks;                                                                           \
        vw_test_current = #fn;                                                                                         \
        fn();                                                                                                          \
        printf("%s %s\n", vw_test_failed_checks == before_ ? "ok  " : "FAIL", #fn);                                    \
        fflush(stdout);                                                                                                \
    } while (0)

#define VW_CHECK(cond)                                                                                                 \
    ((cond) ? (void)vw_test_passed_checks++ : vw_test_fail(__FILE__, __LINE__, "check failed: %s", #cond))

#define VW_CHECK_INT(a, b)                                                                                             \
    do {                                                                                                               \
        long long a_ = (long long)(a), b_ = (long long)(b);                                                            \
        if (a_ == b_)                                                                                                  \
            vw_test_passed_checks++;                                                                                   \
        else                                                                                                           \
            vw_test_fail(__FILE__, __LINE__, "%s == %s: %lld != %lld", #a, #b, a_, b_);                                \
    } while (0)

#define VW_CHECK_NEAR(a, b, tol)                                                                                       \
    do {                                                                                                               \
        double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                                                 \
        if (fabs(a_ - b_) <= t_)                                                                                       \
            vw_test_passed_checks++;                                                                                   \
        else                                                                                                           \
            vw_test_fail(__FILE__, __LINE__, "%s ~ %s: %.9g vs %.9g (|diff| %.3g > %.3g)", #a, #b, a_, b_,             \
                         fabs(a_ - b_), t_);                                                                           \
    } while (0)

#define VW_CHECK_STR(a, b)                                                                                             \
    do {                                                                                                               \
        const char *a_ = (a), *b_ = (b);                                                                               \
        if (a_ && b_ && strcmp(a_, b_) == 0)                                                                           \
            vw_test_passed_checks++;                                                                                   \
        else                                                                                                           \
            vw_test_fail(__FILE__, __LINE__, "%s == %s: \"%s\" != \"%s\"", #a, #b, a_ ? a_ : "(null)",                 \
                         b_ ? b_ : "(null)");                                                                          \
    } while (0)

/* Status checks: print the error message on failure. */
#define VW_CHECK_OK(expr, errp)                                                                                        \
    do {                                                                                                               \
        vw_status s_ = (expr);                                                                                         \
        if (s_ == VW_OK)                                                                                               \
            vw_test_passed_checks++;                                                                                   \
        else                                                                                                           \
            vw_test_fail(__FILE__, __LINE__, "%s: %s: %s", #expr, vw_status_string(s_), (errp)->msg);                  \
    } while (0)

#define VW_REQUIRE_OK(expr, errp)                                                                                      \
    do {                                                                                                               \
        vw_status s_ = (expr);                                                                                         \
        if (s_ != VW_OK) {                                                                                             \
            vw_test_fail(__FILE__, __LINE__, "%s: %s: %s", #expr, vw_status_string(s_), (errp)->msg);                  \
            return;                                                                                                    \
        }                                                                                                              \
        vw_test_passed_checks++;                                                                                       \
    } while (0)

#define VW_REQUIRE(cond)                                                                                               \
    do {                                                                                                               \
        if (!(cond)) {                                                                                                 \
            vw_test_fail(__FILE__, __LINE__, "required: %s", #cond);                                                   \
            return;                                                                                                    \
        }                                                                                                              \
        vw_test_passed_checks++;                                                                                       \
    } while (0)

/* A failure with a given status whose message contains `needle`. */
#define VW_CHECK_FAILS(expr, errp, code, needle)                                                                       \
    do {                                                                                                               \
        vw_status s_ = (expr);                                                                                         \
        if (s_ == (code) && strstr((errp)->msg, (needle)))                                                             \
            vw_test_passed_checks++;                                                                                   \
        else                                                                                                           \
            vw_test_fail(__FILE__, __LINE__, "%s: expected %s containing \"%s\", got %s: \"%s\"", #expr,               \
                         vw_status_string(code), (needle), vw_status_string(s_), (errp)->msg);                         \
    } while (0)

#endif
