/* bench_pool: what one vw_pool_run costs at the sizes a training step meets (a step makes about a
 * dozen runs of 16 to 64 tasks, each a few microseconds to a millisecond): microseconds per run,
 * wall and process CPU, for empty tasks and for tasks of a fixed amount of arithmetic, against
 * the same tasks run serially on the caller.
 *   bench_pool [runs (20000)] [threads (2)] */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "core/pool.h"
#include "core/progress.h"

static double cpu_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct work_ctx {
    int iters;      /* arithmetic per task */
    float out[256]; /* one slot per task: nothing is shared */
} work_ctx;

static void work_task(void *p, int task, int thread) {
    work_ctx *c = p;
    float x = (float)task;
    for (int i = 0; i < c->iters; i++)
        x = x * 0.999f + 1.0f;
    c->out[task & 255] = x;
}

static void measure(vw_pool *pool, int runs, int tasks, int iters, const char *label) {
    work_ctx c = {.iters = iters};
    double w0 = vw_time_now(), c0 = cpu_now();
    for (int r = 0; r < runs; r++)
        vw_pool_run(pool, tasks, work_task, &c);
    double wall = (vw_time_now() - w0) * 1e6 / runs, cpu = (cpu_now() - c0) * 1e6 / runs;
    printf("  %-8s %3d tasks x %6d iterations: %8.2f us wall, %8.2f us CPU per run\n", label, tasks, iters, wall, cpu);
}

int main(int argc, char **argv) {
    int runs = argc > 1 ? atoi(argv[1]) : 20000, threads = argc > 2 ? atoi(argv[2]) : 2;
    if (runs < 1 || threads < 1) {
        fprintf(stderr, "usage: bench_pool [runs] [threads]\n");
        return 2;
    }
    vw_pool *pool = vw_pool_new(threads);
    if (!pool) return 1;
    const int shapes[][2] = {{2, 0}, {16, 0}, {16, 500}, {64, 500}, {16, 5000}};
    printf("vw_pool_run, %d threads, %d runs each:\n", vw_pool_threads(pool), runs);
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; s++) {
        int n = shapes[s][1] >= 5000 ? runs / 10 : runs;
        measure(NULL, n, shapes[s][0], shapes[s][1], "serial");
        measure(pool, n, shapes[s][0], shapes[s][1], "pool");
    }
    vw_pool_free(pool);
    return 0;
}
