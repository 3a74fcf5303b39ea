/* pool.c: the thread pool (see pool.h).
 *
 * A run publishes its job (function, context, task count) under the mutex with a new generation
 * and wakes the sleeping workers; then the caller itself takes tasks. Tasks are claimed from one
 * 64-bit word that holds the generation in its high half and the next task in its low half, by
 * compare-and-swap: a worker that wakes late, after the caller finished that job alone and moved
 * on, sees another generation in the word and claims nothing (it never touches a stale context).
 * So the caller waits only for tasks that a running worker has claimed, never for a worker that
 * has not woken yet: on a shared machine, where a worker may wait a scheduler tick for a core, the
 * caller does the work instead of sleeping (each run used to wait for every worker to wake and
 * check in, ~20 us a run even when the caller had done all the tasks). Nothing spins: a thread
 * with nothing to claim sleeps on a condition variable.
 */
#include "core/pool.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

struct vw_pool {
    int n_threads;
    pthread_t *threads;
    pthread_mutex_t mutex;
    pthread_cond_t work_cv; /* workers wait here for a new generation */
    pthread_cond_t done_cv; /* the caller waits here for the claimed tasks to finish */
    int quit;
    /* the current job, written under the mutex before the generation is published */
    unsigned generation;
    vw_task_fn fn;
    void *ctx;
    int n_tasks;
    atomic_uint_fast64_t claim; /* generation << 32 | next task */
    atomic_int remaining;       /* tasks of the current job not finished yet */
    int caller_waiting;         /* under the mutex: the caller sleeps on done_cv */
};

typedef struct worker_arg {
    vw_pool *pool;
    int thread;
} worker_arg;

int vw_cpu_count(void) {
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)n : 1;
}

/* Claims the next task of generation gen, or returns -1 when that job has none left (or is over). */
static int claim_task(vw_pool *pool, unsigned gen, int n_tasks) {
    uint_fast64_t v = atomic_load_explicit(&pool->claim, memory_order_acquire);
    for (;;) {
        if ((unsigned)(v >> 32) != gen || (int)(uint32_t)v >= n_tasks) return -1;
        if (atomic_compare_exchange_weak_explicit(&pool->claim, &v, v + 1, memory_order_acq_rel, memory_order_acquire))
            return (int)(uint32_t)v;
    }
}

/* Runs tasks of generation gen until none is left; the thread that finishes the job's last task
 * wakes the caller if it sleeps. */
static void run_tasks(vw_pool *pool, unsigned gen, vw_task_fn fn, void *ctx, int n_tasks, int thread) {
    for (int task; (task = claim_task(pool, gen, n_tasks)) >= 0;) {
        fn(ctx, task, thread);
        if (atomic_fetch_sub_explicit(&pool->remaining, 1, memory_order_acq_rel) == 1 && thread != 0) {
            pthread_mutex_lock(&pool->mutex);
            if (pool->caller_waiting) pthread_cond_signal(&pool->done_cv);
            pthread_mutex_unlock(&pool->mutex);
        }
    }
}

static void *worker_main(void *p) {
    worker_arg arg = *(worker_arg *)p;
    free(p);
    vw_pool *pool = arg.pool;
    unsigned seen = 0;
    pthread_mutex_lock(&pool->mutex);
    for (;;) {
        while (!pool->quit && pool->generation == seen)
            pthread_cond_wait(&pool->work_cv, &pool->mutex);
        if (pool->quit) break;
        seen = pool->generation;
        vw_task_fn fn = pool->fn;
        void *ctx = pool->ctx;
        int n_tasks = pool->n_tasks;
        pthread_mutex_unlock(&pool->mutex);
        run_tasks(pool, seen, fn, ctx, n_tasks, arg.thread);
        pthread_mutex_lock(&pool->mutex);
    }
    pthread_mutex_unlock(&pool->mutex);
    return NULL;
}

vw_pool *vw_pool_new(int n_threads) {
    if (n_threads <= 0) n_threads = vw_cpu_count();
    vw_pool *pool = calloc(1, sizeof *pool);
    if (!pool) return NULL;
    pool->n_threads = n_threads;
    pthread_mutex_init(&pool->mutex, NULL);
    pthread_cond_init(&pool->work_cv, NULL);
    pthread_cond_init(&pool->done_cv, NULL);
    atomic_init(&pool->claim, 0);
    atomic_init(&pool->remaining, 0);
    pool->threads = calloc((size_t)n_threads, sizeof *pool->threads);
    if (!pool->threads) {
        vw_pool_free(pool);
        return NULL;
    }
    for (int i = 1; i < n_threads; i++) {
        worker_arg *arg = malloc(sizeof *arg);
        if (!arg) {
            pool->n_threads = i;
            vw_pool_free(pool);
            return NULL;
        }
        arg->pool = pool;
        arg->thread = i;
        if (pthread_create(&pool->threads[i], NULL, worker_main, arg) != 0) {
            free(arg);
            pool->n_threads = i;
            vw_pool_free(pool);
            return NULL;
        }
    }
    return pool;
}

void vw_pool_free(vw_pool *pool) {
    if (!pool) return;
    pthread_mutex_lock(&pool->mutex);
    pool->quit = 1;
    pthread_cond_broadcast(&pool->work_cv);
    pthread_mutex_unlock(&pool->mutex);
    for (int i = 1; i < pool->n_threads; i++)
        pthread_join(pool->threads[i], NULL);
    pthread_mutex_destroy(&pool->mutex);
    pthread_cond_destroy(&pool->work_cv);
    pthread_cond_destroy(&pool->done_cv);
    free(pool->threads);
    free(pool);
}

int vw_pool_threads(const vw_pool *pool) {
    return pool ? pool->n_threads : 1;
}

void vw_pool_run(vw_pool *pool, int n_tasks, vw_task_fn fn, void *ctx) {
    if (n_tasks <= 0) return;
    if (!pool || pool->n_threads == 1 || n_tasks == 1) {
        for (int t = 0; t < n_tasks; t++)
            fn(ctx, t, 0);
        return;
    }
    pthread_mutex_lock(&pool->mutex);
    unsigned gen = ++pool->generation;
    pool->fn = fn;
    pool->ctx = ctx;
    pool->n_tasks = n_tasks;
    atomic_store_explicit(&pool->remaining, n_tasks, memory_order_relaxed);
    atomic_store_explicit(&pool->claim, (uint_fast64_t)gen << 32, memory_order_release);
    pthread_cond_broadcast(&pool->work_cv);
    pthread_mutex_unlock(&pool->mutex);

    run_tasks(pool, gen, fn, ctx, n_tasks, 0);

    /* every task is claimed now; wait for those a worker still runs */
    if (atomic_load_explicit(&pool->remaining, memory_order_acquire) == 0) return;
    pthread_mutex_lock(&pool->mutex);
    pool->caller_waiting = 1;
    while (atomic_load_explicit(&pool->remaining, memory_order_acquire) > 0)
        pthread_cond_wait(&pool->done_cv, &pool->mutex);
    pool->caller_waiting = 0;
    pthread_mutex_unlock(&pool->mutex);
}
