/* bench_regularizer: time of one regularizer step (vw_veggie_assign with repeated dropout, the loss,
 * vw_veggie_backward, with vw_veggie_stats_get or without) against the Gaussian count and the thread count, on random
 * thin-biased Gaussians. Usage: bench_regularizer [N] [threads]  (defaults 100000, 2). Prints ms per step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/gaussians.h"
#include "core/pool.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 100000, threads = argc > 2 ? atoi(argv[2]) : 2;
    vw_error err;
    vw_catalog c;
    vw_gaussians g;
    if (vw_catalog_builtin(&c, &err) || vw_gaussians_init(&g, n, n, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    unsigned s = 1;
    float *ls = vw_log_scales(&g);
    for (int i = 0; i < 3 * n; i++) {
        s = s * 1664525u + 1013904223u;
        ls[i] = -3.0f + 2.0f * (float)(s >> 8) / (float)(1u << 24);
    }
    vw_assignment a = {0};
    float *grad = calloc((size_t)n * 3, sizeof *grad);
    vw_pool *pool = vw_pool_new(threads);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    vw_veggie_stats st;
    vw_veggie_ctx *x;
    if (vw_assignment_reserve(&a, n, &err) || vw_veggie_ctx_new(&x, &c, &o, n, NULL, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    const int reps = 10;
    for (int mode = 0; mode < 2; mode++) {
        double t0 = now();
        float loss;
        for (int r = 0; r < reps; r++) {
            vw_veggie_assign(&a, &loss, x, &g, pool, NULL);
            vw_veggie_backward(grad, x, &a, &g, pool, NULL);
            if (mode) vw_veggie_stats_get(&st, x);
        }
        printf("N %d, %d threads, %s: %.2f ms per step\n", n, threads, mode ? "with stats" : "no stats",
               1e3 * (now() - t0) / reps);
    }
    printf("(dropout rounds %d, max share %.3f)\n", st.n_rounds, (double)st.max_share);
    vw_pool_free(pool);
    vw_veggie_ctx_free(x);
    vw_assignment_free(&a);
    free(grad);
    vw_gaussians_free(&g);
    vw_catalog_free(&c);
    return 0;
}
