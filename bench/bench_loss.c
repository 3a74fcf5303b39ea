/* bench_loss: the loss (0.8 L1 + 0.2 (1 - SSIM)) forward + backward, ms per call at the image
 * sizes the trainer meets, on 1 and 2 threads; and the direct double-precision oracle once.
 *   bench_loss [repeats (20)] */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "core/progress.h"
#include "train/loss.h"

static double cpu_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv) {
    int repeats = argc > 1 ? atoi(argv[1]) : 20;
    const int sizes[][2] = {{135, 240}, {270, 480}, {400, 400}, {800, 800}};
    for (int threads = 1; threads <= 2; threads++) {
        vw_pool *pool = vw_pool_new(threads);
        for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
            int w = sizes[s][0], h = sizes[s][1];
            size_t n = (size_t)w * h * 3;
            float *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *d = malloc(n * sizeof *d);
            for (size_t i = 0; i < n; i++) {
                x[i] = (float)((i * 2654435761u) % 1000) / 1000.0f;
                y[i] = (float)((i * 40503u) % 1000) / 1000.0f;
            }
            vw_loss_tape tape;
            vw_loss_tape_init(&tape);
            vw_loss_value v;
            vw_error err;
            vw_loss_forward(&v, &tape, x, y, w, h, VW_LOSS_SSIM_LAMBDA, pool, &err); /* warm-up, sizes buffers */
            double t0 = vw_time_now(), c0 = cpu_now();
            for (int r = 0; r < repeats; r++) {
                vw_loss_forward(&v, &tape, x, y, w, h, VW_LOSS_SSIM_LAMBDA, pool, &err);
                vw_loss_backward(d, &tape, pool);
            }
            double wall = (vw_time_now() - t0) * 1000 / repeats, cpu = (cpu_now() - c0) * 1000 / repeats;
            printf("loss %dx%d, %d thread%s: %.2f ms wall, %.2f ms CPU per forward+backward (ssim %.4f)\n", w, h,
                   threads, threads > 1 ? "s" : "", wall, cpu, v.ssim);
            vw_loss_tape_free(&tape);
            free(x);
            free(y);
            free(d);
        }
        vw_pool_free(pool);
    }
    return 0;
}
