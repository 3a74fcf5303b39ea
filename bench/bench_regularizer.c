/* bench_regularizer: time of one vw_veggie_step (assignment, repeated dropout, loss, gradient,
 * statistics) against the Gaussian count and the thread count, on random thin-biased Gaussians.
 * Usage: bench_regularizer [N] [threads]  (defaults 100000, 2). Prints ms per step. */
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
    int16_t *veg = malloc((size_t)n * sizeof *veg);
    uint8_t *perm = malloc((size_t)n);
    float *grad = calloc((size_t)n * 3, sizeof *grad);
    vw_pool *pool = vw_pool_new(threads);
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    vw_veggie_stats st;
    const int reps = 10;
    for (int mode = 0; mode < 2; mode++) {
        double t0 = now();
        for (int r = 0; r < reps; r++)
            vw_veggie_step(grad, veg, perm, mode ? &st : NULL, &g, &c, &o, pool);
        printf("N %d, %d threads, %s: %.2f ms per step\n", n, threads, mode ? "with stats" : "no stats",
               1e3 * (now() - t0) / reps);
    }
    printf("(dropout rounds %d, max share %.3f)\n", st.n_rounds, (double)st.max_share);
    vw_pool_free(pool);
    free(veg);
    free(perm);
    free(grad);
    vw_gaussians_free(&g);
    vw_catalog_free(&c);
    return 0;
}
